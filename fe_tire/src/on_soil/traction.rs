//! Traction on soil (kk,soil, a_soil, Rr,soil, fr,soil; Slade 2009, §5–§6) and steady steering on soil
//! (kf,soil, kM,soil) by quasi-static Lagrangian rolling over a soil strip.
//!
//! **Status**: on the Cam-clay dense sand (the soil file's default) the towed wheel
//! settles after ≈ 0.3 m and both tests give their keys to `regenerate --soil-rolling`;
//! on the associative Drucker–Prager cone the wheel ploughs without a steady state (the soil
//! dilates into a growing bow wave, SOIL.md "Known limitations").
//!
//! Route (the cheaper and more robust of the two ways to roll over soil): the soil block stays put and the
//! hub is towed along x over a long block, instead of moving the soil under a fixed hub —
//! the rig already has the towing spring, and a moving block would need every soil boundary
//! condition to translate. The rim is a rigid body free to spin about the axle (free rolling:
//! no torque; driven: a constant torque), pressed through the stiff spring of
//! `sinkage::Z_STIFFNESS` from a driven node (displacement control: the node is lowered until
//! the soil carries the test load ±`LOAD_TOL`, `press_to_load`), then held by the soft
//! `SUSPENSION` carrying the same force (`soften_vertical`) whose driven node is moved before
//! each roll increment by the load error over its stiffness (the load held within ≈ 1 %;
//! keeping the hub height let it fall by 18 %), towed in x through a stiff spring from a node
//! moved at the towing speed. Pseudo-time: t 0 → 1 gravity, then one stage per pressing
//! step, then the roll in increments of travel.
//! Quasi-static: no inertia, rate-independent soil; the speed sets only the kinematics.
//!
//! Measured over the last `STEADY_FRACTION` of the roll (least squares against the travel):
//! the motion resistance `−Fx`, the rolled angle per travel `dθ/dx`; free rolling (no torque):
//! `Rr,soil = dx/dθ`, `fr,soil = −Fx/Fz`, `a_soil` = half the x extent of the active contact
//! nodes (projected contact length); driven cases, which continue the free roll from
//! `branch_increment` with their torque applied there: slip `κ = dθ/dx / (dθ/dx)_free − 1`
//! (SAE: wheel speed over travel speed, `Rr,soil` from the free roll over the same window),
//! `kk,soil` = slope of ΔFx(κ) = Fx − Fx_free at κ = 0 (the free-rolling point included:
//! `identify::secant` with one driven case, `identify::slope` over more).
//!
//! Steering: the full model, the hub towed along x and pushed along y by stiff springs from a
//! node moved along the direction of travel at slip angle α (`x = s cos α`, `y = −s sin α`,
//! so the wheel, heading +x, slides toward −y and the soil pushes it toward +y: Fy > 0 for
//! α > 0), free rolling, at +α and at −α; Fy and Mz (contact moment about the vertical through
//! the hub) taken as the odd part of the pair at the same travel, `ΔF = (F(+α) − F(−α)) / 2`:
//! it removes what does not change sign with α (the crossed belts' ply steer, the settling both
//! rolls share) without a straight roll, whose symmetric state buckles the sidewall against the
//! rut wall (SOIL.md); the rolls half the traction plan (`steering_plan`); ΔFy's steady value
//! by the stretched string ([`string_fit`]: within the plan ΔFy does not reach
//! it); `kf,soil = ΔFy∞/α1`,
//! `kM,soil = −ΔMz/α1` (Quick: α1 = 1° only).

use super::rig::{self, RigSpec, RimFreedom, Sample, SoilRig};
use super::sinkage::{block_spec, settle, stage_error, tolerance};
use crate::soil::file::{Soil, SoilModel};
use crate::tire::{FeTire, Fidelity, RATED_LOAD, TestOptions, Tire3d, Tire3dOptions};
use crate::vtest::progress;
use crate::vtest::record::{RunStats, VirtualTestResult, curve, new_result};
use fe_engine::error::{FeError, Result};
use fe_engine::model::Amplitude;
use ring_model::identify;
use ring_model::params::SoilParams;
use ring_model::virtual_tests::config::ScenarioConfig;

/// Stiffness of the suspension spring (full tire), N/m: of the order of the tire-on-soil
/// stiffness, so that a sinkage change of 1 cm while rolling changes the load by ≈ 1 kN.
pub const SUSPENSION: f64 = 1e5;
/// Relative tolerance of the load before rolling.
pub const LOAD_TOL: f64 = 0.02;
/// Fraction of the roll (at its end) over which the steady values are fitted.
pub const STEADY_FRACTION: f64 = 0.4;
/// Largest change of a roll's force over the steady window, relative to its mean there, for
/// the roll to count as steady (the change is the least-squares trend times the window).
pub const STEADY_TOLERANCE: f64 = 0.05;

/// Change of `y` over the window `x` by its least-squares trend, relative to its mean:
/// `slope · (x_last − x_first) / mean y` (`None` with fewer than two points or a zero mean),
/// positive when |y| grows. A steady state has ≈ 0; a force growing linearly from 0.6 F to F
/// over the window (either sign), 0.5.
pub fn window_change(x: &[f64], y: &[f64]) -> Option<f64> {
    let slope = identify::slope(x, y, f64::NEG_INFINITY, f64::INFINITY)?;
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let span = x.last()? - x.first()?;
    (mean != 0.0).then(|| slope * span / mean)
}

/// Rolled travel and increments: (travel m, increments), by fidelity unless the rig options
/// give them ([`super::rig::RigOptions::roll`]).
pub fn roll_plan(opts: &TestOptions) -> (f64, usize) {
    if let Some(v) = opts.soil_rig.roll {
        return v;
    }
    // the towed wheel on dense sand (Cam-clay) settles after ≈ 0.3 m (sinkage 72 mm pressed,
    // 102.5 mm from 0.30 m on, SOIL.md): the steady window, the last 40 %, must lie beyond it
    match opts.fidelity {
        Fidelity::Quick => (0.48, 32),
        Fidelity::Full | Fidelity::Fine => (0.60, 60),
    }
}

/// The steering rolls' plan (travel m, increments), by fidelity unless the rig options give
/// one: half the traction plan at the same increment length (Quick 0.24 m in 16).
///
/// Why shorter: ΔFy and ΔMz are the odd part of the ±α pair, so the soil's settling under the
/// towed wheel (≈ 0.3 m, which sets the traction plan) cancels; what the roll must cover is
/// ΔFy's build-up, which the stretched string extrapolates ([`string_fit`]).
/// Measured (SOIL.md; Cam-clay dense sand, 18.9 kN, ±1°): the fit over 0.144–0.24 m
/// gives ΔFy∞ 518 N, over 0.207–0.345 m 544 N (−5 %), while the +1° roll stalled at 0.345 m
/// of the 0.48 m plan, the full-model rolls advancing 3–7 mm per minute on 2 cores.
pub fn steering_plan(opts: &TestOptions) -> (f64, usize) {
    let (travel, n_inc) = roll_plan(opts);
    if opts.soil_rig.roll.is_some() {
        return (travel, n_inc);
    }
    (0.5 * travel, n_inc / 2)
}

/// Driving torques of the traction cases as a fraction of `Fz · R0` (free rolling first), by
/// fidelity unless the rig options give them ([`super::rig::RigOptions::torques`]).
pub fn torque_fractions(opts: &TestOptions) -> Vec<f64> {
    if let Some(t) = &opts.soil_rig.torques {
        return t.clone();
    }
    match opts.fidelity {
        Fidelity::Quick => vec![0.0, 0.1],
        Fidelity::Full | Fidelity::Fine => vec![0.0, 0.05, 0.1],
    }
}

/// One converged increment of a roll, read at the hub (full-tire values).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RollSample {
    /// Travel of the hub along the heading since the roll's start, m.
    pub travel: f64,
    /// Longitudinal force on the hub, N.
    pub fx: f64,
    /// Lateral force on the hub, N.
    pub fy: f64,
    /// Vertical force on the hub, the settled tire's weight included (`Pressed::w0`), N.
    pub fz: f64,
    /// Aligning moment about the vertical, N m.
    pub mz: f64,
    /// Rolled angle of the rim since the roll's start, rad.
    pub theta: f64,
}

/// Steady state of one roll.
#[derive(Clone, Debug, Default)]
pub struct Roll {
    pub fx: f64,
    pub fy: f64,
    pub fz: f64,
    pub mz: f64,
    /// Rolled angle per travel, rad/m.
    pub dtheta_dx: f64,
    pub half_length: f64,
    pub sinkage: f64,
    /// Smallest and largest vertical load during the roll, N.
    pub fz_range: (f64, f64),
    /// Every converged increment.
    pub history: Vec<RollSample>,
    pub stats: RunStats,
    /// The deformed state at the end of the roll (`TestOptions::out_dir`).
    pub vtk: Option<std::path::PathBuf>,
    /// Travel at the first and the last increment of the steady window, m.
    pub window: (f64, f64),
    /// Where and why the roll ended before its plan (`PARTIAL_FRACTION`), if it did.
    pub stopped: Option<String>,
    /// [`window_change`] of Fx and of Fy over the steady window (`None`: not measurable,
    /// e.g. Fy ≡ 0 in the straight roll).
    pub fx_change: Option<f64>,
    pub fy_change: Option<f64>,
    /// Where the roll continued from checkpoint files of an earlier run, if it did
    /// (`soil::checkpoint`; [`roll_case`] adds its pressed rig's).
    pub resumed: Vec<String>,
}

impl Roll {
    /// Least-squares dθ/dx (rad/m) and mean Fx (N) of the record over the travel `[x0, x1]`
    /// (`None` with fewer than two increments there): a driven roll's free-rolling reference
    /// over its own window.
    pub fn over(&self, (x0, x1): (f64, f64)) -> Option<(f64, f64)> {
        let tail: Vec<&RollSample> = self
            .history
            .iter()
            .filter(|h| h.travel >= x0 - 1e-12 && h.travel <= x1 + 1e-12)
            .collect();
        let xs: Vec<f64> = tail.iter().map(|h| h.travel).collect();
        let th: Vec<f64> = tail.iter().map(|h| h.theta).collect();
        let slope = identify::slope(&xs, &th, f64::NEG_INFINITY, f64::INFINITY)?;
        Some((slope, tail.iter().map(|h| h.fx).sum::<f64>() / tail.len() as f64))
    }

    /// A note when Fx (and, steering, Fy) still changes by more than [`STEADY_TOLERANCE`]
    /// over the steady window: the values are then that window's means, not a steady state.
    pub fn unsteady_note(&self, case: &str, lateral: bool) -> Option<String> {
        let mut parts = Vec::new();
        for (name, ch, on) in [("Fx", self.fx_change, true), ("Fy", self.fy_change, lateral)] {
            if let (true, Some(c)) = (on, ch)
                && c.abs() > STEADY_TOLERANCE
            {
                parts.push(format!("{name} changes by {:+.0} % of its mean", 100.0 * c));
            }
        }
        (!parts.is_empty()).then(|| {
            format!(
                "{case}: NOT STEADY over the last {:.0} % of the travel ({}; a steady state changes by < {:.0} %): the values are that window's means, not steady-state values",
                STEADY_FRACTION * 100.0,
                parts.join(", "),
                STEADY_TOLERANCE * 100.0
            )
        })
    }
}

/// How a rolling case is set up.
#[derive(Clone, Debug)]
pub struct RollCase {
    /// Driving torque (full tire), N m.
    pub torque: f64,
    /// Slip angle, rad (steering; needs the full model).
    pub alpha: f64,
    pub half: bool,
}

pub(crate) fn drv_index(r: &SoilRig, c: usize) -> Result<usize> {
    r.sim
        .model
        .dirichlet
        .iter()
        .position(|d| d.nodes == [r.info.driver_node] && d.component == c)
        .ok_or_else(|| FeError::InvalidModel(format!("rig: no driven node in component {c}")))
}

/// The driven node of Dirichlet `d` holds `v` from time `t` on (later table points dropped).
fn hold_from(r: &mut SoilRig, d: usize, t: f64, v: f64) -> Result<()> {
    match &mut r.sim.model.dirichlet[d].amplitude {
        Amplitude::Table(tab) => {
            tab.retain(|p| p.0 < t);
            tab.push((t, v));
            Ok(())
        }
        _ => Err(FeError::InvalidModel("rig: a driven node has no table".into())),
    }
}

fn push_table(r: &mut SoilRig, d: usize, t: f64, v: f64) {
    if let Amplitude::Table(tab) = &mut r.sim.model.dirichlet[d].amplitude {
        tab.push((t, v));
    }
}

/// Tighter tolerance of the Newton polish of a loaded state (relative). Why: through a stiff
/// spring the residual the 1e-3 tolerance allows on every node adds up over the patch: the
/// spindle lateral test's spring carried 5028 N against the soil's 4698 N at 1e-3, and both
/// 4190 N after Newton was continued to 1e-4 at the same driven node (8 µm of hub travel in
/// the 1e8 N/m spring).
pub(crate) const POLISH_TOL: f64 = 1e-4;

/// Continues Newton at the current load (a pseudo-time increment of 1e-9, no cutback) to the
/// relative tolerance `tol`; false (the state unchanged) if it does not get there.
pub(crate) fn polish(r: &mut SoilRig, tol: f64) -> bool {
    let step = |r: &mut SoilRig, tol: f64| {
        let (t, h) = (r.sim.state.time, 1e-9);
        r.sim
            .solve_static(
                &fe_engine::solver::StaticStep {
                    t_end: t + h,
                    dt: h,
                    dt_min: h,
                    dt_max: h,
                    max_iterations: 30,
                    tolerance: tol,
                    line_search: true,
                },
                |_| Ok(()),
            )
            .is_ok()
    };
    let ok = step(r, tol);
    if !ok {
        // the failed attempt left its contact states: one increment at the loose tolerance
        // (converged at its first evaluation) evaluates them again at the kept state
        step(r, 1e-3);
    }
    ok
}

/// How `drive_to_force` moves a component of the rig's driven node.
pub(crate) struct Drive<'a> {
    /// Component of the driven node (0 x, 1 y, 2 z).
    pub component: usize,
    /// +1 if moving the node along +component raises the force, −1 otherwise.
    pub sign: f64,
    /// Target force, N, and the accepted band (relative).
    pub target: f64,
    pub band: f64,
    /// The force of a converged state.
    pub measure: &'a dyn Fn(&fe_engine::Simulation) -> f64,
    /// First step (along `sign`), largest step toward the target, largest sub-increment, m.
    pub first: f64,
    pub max_step: f64,
    pub sub_len: f64,
    /// Sub-increments of the first step, m (≤ `sub_len`; shorter where the onset of the
    /// loading takes the contact patch from stick to slip at once).
    pub first_sub_len: f64,
    /// A floor of the tangent estimate, N/m.
    pub k_floor: f64,
    /// Newton continued to this tolerance after each step, before the force is read
    /// (`polish`).
    pub polish: Option<f64>,
}

/// Moves a component of the driven node until `d.measure` is within `d.band` of `d.target`,
/// from below. Each step aims at `APPROACH` of the remaining force (at least at
/// `1 − band/2` of the target) on the local tangent of the force vs driven-node curve (from
/// the last sub-increments), at most `d.max_step`; the part of a step predicted to stay below
/// 85 % of the target goes in sub-increments of `d.sub_len`, the rest in sub-increments that
/// add ≈ 2/3 of the band's width at 1.5× the tangent, and the step stops at the first
/// sub-increment inside the band. A polished drive (the spindle lateral test on soil) takes
/// whole steps in `d.sub_len` sub-increments: the unpolished readings in between are off by up
/// to ≈ 15 %, so the fine stage's stop decided nothing there and cost 25 of the lateral stage's
/// ≈ 45 increments. Why: the curves are not smooth (dense sand, full model:
/// ≈ 355 kN/m from 21 to 26 kN vertically, then ≈ 550 kN/m; secant steps overshot 30 kN by
/// 15–19 % and the 5 kN lateral force by 11 %), and an overshoot preloads the plastic soil,
/// whose elastic unloading is ≈ 3× stiffer (the way back up once fell to 13 kN). Calls
/// `on_step(driven node, force)` after each step; returns the number of steps.
pub(crate) fn drive_to_force(
    r: &mut SoilRig,
    test: &str,
    what: &str,
    d: &Drive,
    tol: f64,
    mut on_step: impl FnMut(f64, f64),
) -> Result<usize> {
    const APPROACH: f64 = 0.9;
    let idx = drv_index(r, d.component)?;
    let dof = 3 * r.info.driver_node + d.component;
    let load = d.target;
    let band = |f: f64| (f - load).abs() <= d.band * load;
    let mut z = r.sim.state.u[dof];
    // (driven node, force) of every converged increment, from the start
    let mut path: Vec<(f64, f64)> = vec![(z, (d.measure)(&r.sim))];
    // (driven node, force) at the start and the end of every step
    let mut ends = path.clone();
    let mut step = d.sign * d.first;
    let mut kk: Option<f64> = None;
    for k in 0..40 {
        let z_end = z + step;
        let f_start = path.last().map_or(0.0, |p| p.1);
        let toward = step * d.sign > 0.0;
        // (coarse only for the first step: no tangent yet)
        // (and none for a polished drive: its sub-increments' readings are too rough for the
        // fine stage's stop to mean anything, the polished step ends decide)
        let (coarse, fine_len) = match kk {
            Some(kk) if toward && d.polish.is_none() => (
                ((0.85 * load - f_start) / kk).max(0.0).min(step.abs()),
                (2.0 * d.band * load / (1.5 * kk)).min(d.sub_len),
            ),
            _ => (step.abs(), d.sub_len),
        };
        // past the far side of the band along the step's direction; not checked when the step
        // ends are polished: the sub-increments' readings are then off by up to ≈ 15 %, and a
        // false overshoot changed the 18.9 kN lateral stage's path (kl_tot_soil +4.5 %)
        let beyond = move |f: f64| {
            if toward {
                f > load * (1.0 + d.band)
            } else {
                f < load * (1.0 - d.band)
            }
        };
        let beyond: Option<&dyn Fn(f64) -> bool> = if d.polish.is_none() { Some(&beyond) } else { None };
        let driven = StageDrive {
            idx,
            dof,
            tol,
            inside: &band,
            beyond,
            measure: d.measure,
        };
        let stage = |r: &mut SoilRig, z: f64, target: f64, len: f64, path: &mut Vec<(f64, f64)>| {
            drive_stage(r, &driven, z, target, len, path)
                .map_err(|e| stage_error(test, &format!("{what}, step {}", k + 1), e))
        };
        let sub = if k == 0 { d.first_sub_len } else { d.sub_len };
        let (z1, stop) = stage(r, z, z + step.signum() * coarse, sub, &mut path)?;
        z = z1;
        if stop == StageStop::End {
            z = stage(r, z, z_end, fine_len, &mut path)?.0;
        }
        if let Some(pt) = d.polish {
            polish(r, pt);
        }
        let f = (d.measure)(&r.sim);
        ends.push((z, f));
        on_step(z, f);
        if band(f) {
            return Ok(k + 1);
        }
        // local tangent: back to the latest point at least a third of a sub-increment away;
        // when polishing, the secant of the last two (polished) step ends: the unpolished
        // sub-increments' forces are off by up to ≈ 15 % through a stiff spring
        let pts = if d.polish.is_some() { &ends } else { &path };
        let (zl, fl) = *pts.last().unwrap();
        let (z0, f0) = pts
            .iter()
            .rev()
            .find(|p| (p.0 - zl).abs() >= d.sub_len / 3.0)
            .copied()
            .unwrap_or(pts[0]);
        let dzl = (zl - z0) * d.sign;
        let kt = if dzl.abs() > 1e-9 {
            ((fl - f0) / dzl).max(d.k_floor)
        } else {
            d.k_floor
        };
        kk = Some(kt);
        // below the target: APPROACH of the remainder, at least to the lower half of the band;
        // above it: a third of the excess back on the loading tangent (the elastic unloading
        // is ≈ 3× stiffer)
        let df = if f < load {
            (APPROACH * (load - f)).max(load * (1.0 - 0.5 * d.band) - f)
        } else {
            (load - f) / 3.0
        };
        step = d.sign * (df / kt).clamp(-d.max_step / 3.0, d.max_step);
    }
    Err(FeError::InvalidModel(format!(
        "{test} ({what}): {load:.0} N not reached in 40 steps (last {:.0} N)",
        (d.measure)(&r.sim)
    )))
}

/// How a stage of `drive_to_force` ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum StageStop {
    /// At the stage's target.
    End,
    /// At the first converged sub-increment whose force is inside the band.
    Inside,
    /// Past the band in a sub-increment already halved four times.
    Beyond,
}

/// What a stage of `drive_to_force` drives and how it reads and judges the force.
struct StageDrive<'a> {
    /// Index of the Dirichlet condition whose amplitude table moves the driven node.
    idx: usize,
    /// The driven DOF, `3 node + component`, an index into the displacement vector.
    dof: usize,
    /// Newton tolerance of the sub-increments.
    tol: f64,
    /// The force is in the band: the stage stops.
    inside: &'a dyn Fn(f64) -> bool,
    /// The force is past the band: the sub-increment is undone and halved (`None`: never).
    beyond: Option<&'a dyn Fn(f64) -> bool>,
    /// The force the stage drives, read from the converged state.
    measure: &'a dyn Fn(&fe_engine::Simulation) -> f64,
}

/// One stage of `drive_to_force`: the driven DOF `s.dof` (amplitude table of Dirichlet `s.idx`)
/// from `z` to `target` in sub-increments of `len`, stopped at the first converged one whose
/// force is `s.inside`. With `s.beyond` given, a sub-increment that carries the force past the
/// band is undone (`Simulation::checkpoint`) and taken in halves, down to 1/16; past the band at that size
/// the stage stops there. Why: the force–travel curve can stiffen within a step (30 kN on dense
/// sand, full model: ≈ 160 → 740 kN/m between 77 and 91 mm of travel) and one 5 mm
/// sub-increment then jumped from 26.5 kN to 37.6 kN, preloading the plastic soil. Returns
/// where the node ended and why.
fn drive_stage(
    r: &mut SoilRig,
    s: &StageDrive,
    z: f64,
    target: f64,
    len: f64,
    path: &mut Vec<(f64, f64)>,
) -> Result<(f64, StageStop)> {
    let StageDrive {
        idx,
        dof,
        tol,
        inside,
        beyond,
        measure,
    } = *s;
    if (target - z).abs() < 1e-12 {
        return Ok((z, StageStop::End));
    }
    let t0 = r.sim.state.time;
    let t = t0 + 1.0;
    push_table(r, idx, t, target);
    let sub = (((target - z).abs() / len).ceil() as usize).max(1);
    let h = (t - t0) / sub as f64;
    // (end time, length) of the sub-increments still to do, the next one last
    let mut pending: Vec<(f64, f64)> = (1..=sub)
        .rev()
        .map(|k| (if k == sub { t } else { t0 + h * k as f64 }, h))
        .collect();
    while let Some((tk, hk)) = pending.pop() {
        // a checkpoint only where an overshoot can be undone
        let retry = beyond.is_some() && hk > h / 16.0 * 1.0001;
        let cp = retry.then(|| r.sim.checkpoint());
        let n_path = path.len();
        let (mut reached, mut over) = (false, false);
        let res = r.sim.solve_static(&crate::soil::plate::chunk_step(tk, hk, tol), |s| {
            let f = measure(s);
            path.push((s.state.u[dof], f));
            reached = inside(f);
            over = !reached && beyond.is_some_and(|b| b(f));
            if reached || over {
                Err(FeError::InvalidModel("the stage stops here".into()))
            } else {
                Ok(())
            }
        });
        match res {
            Ok(_) => {}
            Err(_) if reached || (over && !retry) => {
                // the driven node stays where it is
                let (tn, zn) = (r.sim.state.time, r.sim.state.u[dof]);
                hold_from(r, idx, tn, zn)?;
                return Ok((zn, if reached { StageStop::Inside } else { StageStop::Beyond }));
            }
            Err(_) if over => {
                // (retry: the checkpoint exists)
                if let Some(cp) = &cp {
                    r.sim.restore(cp)?;
                }
                path.truncate(n_path);
                let tm = r.sim.state.time;
                pending.push((tk, 0.5 * hk));
                pending.push((tm + 0.5 * (tk - tm), 0.5 * hk));
            }
            Err(e) => return Err(e),
        }
    }
    Ok((target, StageStop::End))
}

/// Presses a rig built with the stiff vertical spring (`sinkage::Z_STIFFNESS`) to `load`
/// (`press_to_load`), then holds it on the soft `SUSPENSION` carrying the same force
/// (`soften_vertical`): displacement control where it is robust, an almost constant vertical
/// load for the stages after it. Returns the pressed state's sample.
pub(crate) fn press_and_hold(
    r: &mut SoilRig,
    test: &str,
    load: f64,
    w0: f64,
    dz: f64,
    tol: f64,
    opts: &TestOptions,
) -> Result<Sample> {
    let s = press_to_load(r, test, load, w0, dz, tol, opts)?;
    soften_vertical(r, SUSPENSION)?;
    Ok(s)
}

/// Lowers the stiff vertical spring's driven node until the soil carries `load` (±LOAD_TOL)
/// above the weight `w0`, from below (`drive_to_force`), steps of at most `dz`.
fn press_to_load(
    r: &mut SoilRig,
    test: &str,
    load: f64,
    w0: f64,
    dz: f64,
    tol: f64,
    opts: &TestOptions,
) -> Result<Sample> {
    let info = r.info.clone();
    let measure = |s: &fe_engine::Simulation| info.sample(s).force[2] - w0;
    let d = Drive {
        component: 2,
        sign: -1.0,
        target: load,
        band: LOAD_TOL,
        measure: &measure,
        // well below any test load: the spring's stretch for the load plus a guess of the
        // tire's deflection and sinkage
        first: load / super::sinkage::Z_STIFFNESS + dz,
        max_step: dz,
        // ≈ 5 mm at the hub
        sub_len: 0.005,
        first_sub_len: 0.005,
        k_floor: 0.2 * SUSPENSION,
        polish: None,
    };
    drive_to_force(r, test, "pressing", &d, tol, |z, f| {
        progress(
            opts,
            test,
            &format!("vertical driven node {:.1} mm: Fz {:.0} N", z * 1e3, f),
        );
    })?;
    let s = info.sample(&r.sim);
    progress(
        opts,
        test,
        &format!(
            "pressed: Fz {:.0} N, sinkage {:.1} mm",
            s.force[2] - w0,
            s.sinkage * 1e3
        ),
    );
    Ok(s)
}

/// Replaces the vertical spring of the (converged, pressed) rig by one of stiffness `k_new`
/// (full tire) carrying the same force: the driven node is moved so that `k (z_drv − z_hub)`
/// is unchanged, so the state stays in equilibrium. Pressing is robust through the stiff
/// spring (displacement control), while the following stages want the soft suspension (an
/// almost constant vertical load while the hub moves).
fn soften_vertical(r: &mut SoilRig, k_new: f64) -> Result<()> {
    let dz_i = drv_index(r, 2)?;
    let (ts, hub, drv) = (r.info.tow_spring, r.info.hub_node, r.info.driver_node);
    let k_new = k_new * if r.info.half { 0.5 } else { 1.0 };
    let k_old = r.sim.model.springs[ts].stiffness[2];
    let u = &mut r.sim.state.u;
    let z_drv = u[3 * hub + 2] + k_old / k_new * (u[3 * drv + 2] - u[3 * hub + 2]);
    u[3 * drv + 2] = z_drv;
    r.sim.model.springs[ts].stiffness[2] = k_new;
    let t = r.sim.state.time;
    hold_from(r, dz_i, t, z_drv)
}

/// A rolling rig pressed to the test load and held by the suspension (`press_rig`), with a
/// checkpoint of that state: every roll (`roll_on`) starts from it.
pub struct Pressed {
    pub rig: SoilRig,
    /// Contact force of the settled tire (its weight), N.
    pub w0: f64,
    /// The pressed state and the model as it was then (tables, springs, loads).
    pub checkpoint: fe_engine::Checkpoint,
    pub model: fe_engine::Model,
    /// Work and wall time of building and pressing.
    pub stats: RunStats,
    /// The rig's slip angle, rad (the towing direction of every roll on it).
    pub alpha: f64,
    /// The rig's checkpoint files (`None` without `TestOptions::checkpoints`).
    saving: Option<Saving>,
    /// Where the pressed state came from, if from an earlier run's checkpoint.
    resumed: Option<String>,
}

/// A pressed rig's checkpoint files: the key its stages' names start with and the
/// fingerprint every file of it carries (`soil::checkpoint`).
#[derive(Clone)]
struct Saving {
    dirs: crate::vtest::checkpoint::Checkpoints,
    key: String,
    fingerprint: String,
}

/// The pressed rig as stored (`Pressed` less the rig, which is built again).
#[derive(serde::Serialize, serde::Deserialize)]
struct PressedFile {
    w0: f64,
    stats: RunStats,
    top_settled: Vec<f64>,
    far_level: f64,
    loading: fe_engine::model::Loading,
    state: fe_engine::Checkpoint,
}

/// A roll as stored after a converged increment of its plan (or where it stopped).
#[derive(serde::Serialize, serde::Deserialize)]
struct RollFile {
    /// Increments of the plan done.
    k: usize,
    stopped: Option<String>,
    rec: RollRecord,
    stats: fe_engine::simulation::Stats,
    wall_time_s: f64,
    loading: fe_engine::model::Loading,
    state: fe_engine::Checkpoint,
}

impl Pressed {
    fn roll_key(&self, torque: f64) -> Option<String> {
        self.saving
            .as_ref()
            .map(|s| format!("{}_roll_torque{torque:.0}Nm", s.key))
    }

    fn branch_key(&self) -> Option<String> {
        self.saving.as_ref().map(|s| format!("{}_branch", s.key))
    }

    /// The roll stored as stage `key` by this run, put into the rig (state, loading, work so
    /// far): its file, or `None` if there is none.
    fn resume_roll(&mut self, key: &str, opts: &TestOptions, test: &str) -> Result<Option<RollFile>> {
        let Some(s) = &self.saving else { return Ok(None) };
        let mut skipped = Vec::new();
        let found = s.dirs.load::<RollFile>(key, &s.fingerprint, &mut skipped)?;
        for why in skipped {
            progress(opts, test, &format!("checkpoint not used: {why}"));
        }
        let Some((f, path)) = found else { return Ok(None) };
        let sim = &mut self.rig.sim;
        sim.model = self.model.clone();
        sim.model.set_loading(&f.loading).map_err(|e| {
            stage_error(
                test,
                "resuming",
                FeError::InvalidModel(format!("{}: {e}", path.display())),
            )
        })?;
        sim.fits(&f.state).map_err(|e| {
            stage_error(
                test,
                "resuming",
                FeError::InvalidModel(format!("{}: {e}", path.display())),
            )
        })?;
        sim.restore(&f.state).map_err(|e| stage_error(test, "resuming", e))?;
        sim.stats = f.stats.clone();
        progress(
            opts,
            test,
            &format!(
                "continuing from {} (increment {} of the plan, {:.3} m)",
                path.display(),
                f.k,
                f.rec.hist.last().map_or(0.0, |h| h.travel)
            ),
        );
        Ok(Some(f))
    }
}

/// Writes a roll's state (after `k` increments of the plan) as stage `key` of `saving`.
fn save_roll(
    saving: &Option<Saving>,
    sim: &fe_engine::Simulation,
    key: &str,
    k: usize,
    stopped: Option<&str>,
    rec: &RollRecord,
    t0: std::time::Instant,
) -> Result<()> {
    let Some(s) = saving else { return Ok(()) };
    let file = RollFile {
        k,
        stopped: stopped.map(str::to_string),
        rec: rec.clone(),
        stats: sim.stats.clone(),
        wall_time_s: t0.elapsed().as_secs_f64(),
        loading: sim.model.loading(),
        state: sim.checkpoint(),
    };
    s.dirs.save(key, &s.fingerprint, &file).map(|_| ())
}

/// The checkpoint identity of a rolling rig (`Saving`): stages are named
/// `<test>_<soil>_<load>N_<half|full>_alpha<α>deg_…`; the fingerprint holds the run's tag
/// (commit, tire and soil fingerprints), everything in `opts` that changes the rig or its
/// solution, and the rig's size.
fn saving(
    opts: &TestOptions,
    soil: &Soil,
    model: SoilModel,
    case: &RollCase,
    test: &str,
    r: &SoilRig,
) -> Option<Saving> {
    let dirs = opts.checkpoints.clone()?;
    let id = test.split(',').next().unwrap_or(test).trim();
    let key = format!(
        "{id}_{}_{:.0}N_{}_alpha{:+.3}deg",
        soil.name,
        opts.load,
        if case.half { "half" } else { "full" },
        case.alpha.to_degrees()
    );
    let fingerprint = format!(
        "{}; {key}; load {} N; {} fidelity; {}; rig {:?}; non-symmetric solve {}; dt {:?}; {} equations, {} nodes, {} elements",
        dirs.tag,
        opts.load,
        opts.fidelity.name(),
        model.name(),
        opts.soil_rig,
        rolling_solver(opts).name(),
        opts.dt,
        r.sim.n_equations(),
        r.sim.model.mesh.n_nodes(),
        r.sim.model.mesh.n_elements()
    );
    Some(Saving { dirs, key, fingerprint })
}

/// Depth of the rolling rigs' fine zone at `load`: `block_spec`'s `depth_fine` up to
/// the thesis's load ([`RATED_LOAD`], where it was sized), in proportion to the load above it,
///
/// `d(Fz) = d₀ · max(1, Fz / 18.911 kN)`.
///
/// Why: the rolling rut grows in proportion to the load (Quick Cam-clay dense sand: 50.8,
/// 102.8, 149–167 mm at 10, 18.911, 30 kN, i.e. 5.1–5.6 mm/kN), and the fine zone must hold
/// the rut and the plastic zone under it. At 18.911 kN the 0.16 m zone is ≈ 1.55 ruts deep and
/// the rolls go through; at 30 kN it was ≈ 1 rut deep and an element inverted at 0.249 m,
/// while 0.28 m (≈ 1.8 ruts) rolled the whole plan (SOIL.md). The rule keeps the meshes of the
/// loads it was proved at and gives 30 kN 0.254 m (≈ 1.6 ruts). The static tests' soil is not
/// changed: their sinkage is ≈ 0.7 of the rut.
pub fn rolling_fine_depth(depth_at_rated: f64, load: f64) -> f64 {
    depth_at_rated * (load / RATED_LOAD).max(1.0)
}

/// How far the tire's fine hoop window reaches ahead of the bottom beyond the angle the wheel
/// rolls over the plan, degrees: the soil climbs the tire's front face, ahead of the contact
/// patch's front (half length on soil ≈ 0.26 m, ≈ 28° of the 0.546 m radius).
const WINDOW_AHEAD_MARGIN_DEG: f64 = 30.0;

/// The rolling rig's tire and spec for `case`: the fine hoop window reaching ahead over the
/// rolled angle, the soil block over the roll (its fine zone deepened for the load and, for a
/// steered roll, widened by the hub's lateral travel), the rim spinning, towed in x (and y when
/// steered), pressed through the stiff vertical spring.
fn rolling_rig(tire: &FeTire, opts: &TestOptions, case: &RollCase) -> Result<(Tire3d, RigSpec)> {
    let (travel, _) = roll_plan(opts);
    let r0 = tire.r0;
    let ahead = (travel / r0).to_degrees() + WINDOW_AHEAD_MARGIN_DEG;
    let t3 = tire.model_3d(&Tire3dOptions {
        window_ahead_deg: ahead,
        window_behind_deg: 15.0,
        ..Default::default()
    })?;
    let steer = case.alpha != 0.0 || !case.half;
    let (ca, sa) = (case.alpha.cos(), case.alpha.sin());
    let y_end = -travel * sa;
    let mut block = block_spec(
        opts.fidelity,
        [-0.8, travel * ca + 0.8],
        [-0.4, travel * ca + 0.4],
        case.half,
    );
    block.depth_fine = opts
        .soil_rig
        .fine_depth
        .unwrap_or_else(|| rolling_fine_depth(block.depth_fine, opts.load))
        .min(block.depth);
    if steer {
        block.half_width_fine = block.half_width_fine.max(super::sinkage::FINE_HALF_WIDTH + y_end.abs());
        // the full model's soil as the half model's mirrored (a node line on the mid-plane):
        // with one uniform fine zone across (no mid-plane line, a node line at y = ±0.18 m by
        // the shoulder) the straight roll failed 7 mm in, contact nodes chattering between
        // stick and slip (SOIL.md)
        block.mid_line = true;
    }
    let freedom = RimFreedom {
        tow_x: Some(Amplitude::Table(vec![(0.0, 0.0)])),
        tow_y: if steer {
            Some(Amplitude::Table(vec![(0.0, 0.0)]))
        } else {
            None
        },
        tow_z: Some(Amplitude::Table(vec![(0.0, 0.0), (1.0, 0.0)])),
        z_stiffness: super::sinkage::Z_STIFFNESS,
        spin: true,
        mass: tire.desc.rim_mass,
        inertia: 0.0,
        free_y: false,
    };
    let spec = RigSpec {
        torque: case.torque,
        torque_amplitude: Amplitude::Table(vec![(0.0, 0.0), (1.0, 0.0), (1.0 + 1e-9, 0.0)]),
        nonsymmetric: rolling_solver(opts),
        ..RigSpec::new(block, freedom, opts)
    };
    Ok((t3, spec))
}

/// The pressed state of an earlier run's checkpoint, when `s` has one for this case: restored
/// into `r` (loading, state, the settled surface); its tire weight, the pressing's counters
/// and the note naming the file.
fn resume_pressed(
    r: &mut SoilRig,
    s: &Saving,
    opts: &TestOptions,
    test: &str,
) -> Result<Option<(f64, RunStats, String)>> {
    let key = format!("{}_pressed", s.key);
    let mut skipped = Vec::new();
    let found = s.dirs.load::<PressedFile>(&key, &s.fingerprint, &mut skipped)?;
    for why in skipped {
        progress(opts, test, &format!("checkpoint not used: {why}"));
    }
    if let Some((f, path)) = found {
        let at = |e: FeError| {
            stage_error(
                test,
                "resuming",
                FeError::InvalidModel(format!("{}: {e}", path.display())),
            )
        };
        r.sim.model.set_loading(&f.loading).map_err(at)?;
        r.sim.fits(&f.state).map_err(|e| at(FeError::InvalidModel(e)))?;
        if f.top_settled.len() != r.info.top_nodes.len() {
            return Err(at(FeError::InvalidModel(format!(
                "{} settled surface nodes stored, the rig has {}",
                f.top_settled.len(),
                r.info.top_nodes.len()
            ))));
        }
        r.sim.restore(&f.state).map_err(|e| stage_error(test, "resuming", e))?;
        r.info.top_settled = f.top_settled;
        r.info.far_level = f.far_level;
        // the note (kept in results.json) names the file, not this machine's directory
        let name = path
            .file_name()
            .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        let resumed = format!(
            "the pressed state from an earlier run's checkpoint {name} (pressed in {:.0} s)",
            f.stats.wall_time_s
        );
        progress(
            opts,
            test,
            &format!(
                "pressed: {resumed}, in {}",
                path.parent().map_or_else(String::new, |d| d.display().to_string())
            ),
        );
        return Ok(Some((f.w0, f.stats, resumed)));
    }
    Ok(None)
}

/// Builds the rolling rig for `case` (see the module documentation), presses it to the load
/// and swaps the pressing spring for the suspension. A steered roll widens the soil's fine
/// zone ([`super::sinkage::FINE_HALF_WIDTH`] either side of the start) by the hub's lateral
/// travel.
pub fn press_rig(
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
    case: &RollCase,
    test: &str,
) -> Result<Pressed> {
    let t0 = std::time::Instant::now();
    let tol = tolerance(opts.fidelity);
    let (t3, spec) = rolling_rig(tire, opts, case)?;
    let mut r = rig::build(&t3, soil, model, &spec)?;
    let saving = saving(opts, soil, model, case, test, &r);
    if let Some(s) = &saving
        && let Some((w0, stats, resumed)) = resume_pressed(&mut r, s, opts, test)?
    {
        return Ok(Pressed {
            checkpoint: r.sim.checkpoint(),
            model: r.sim.model.clone(),
            rig: r,
            w0,
            stats,
            alpha: case.alpha,
            saving,
            resumed: Some(resumed),
        });
    }
    settle(&mut r).map_err(|e| stage_error(test, "gravity", e))?;
    let w0 = r.sample().force[2];
    let dz = super::sinkage::travel_step(opts.fidelity);
    // the roll under an almost constant vertical load (as the spindle lateral test)
    let pressed = press_and_hold(&mut r, test, opts.load, w0, dz, tol, opts)?;
    progress(
        opts,
        test,
        &format!(
            "pressed: Fz {:.0} N, sinkage {:.1} mm ({:.1} s)",
            pressed.force[2],
            pressed.sinkage * 1e3,
            t0.elapsed().as_secs_f64()
        ),
    );
    if let Some(k) = r.info.spin_spring {
        r.sim.model.springs[k].stiffness = [0.0; 3];
    }
    let stats = RunStats::from_sim(&r.sim, t0.elapsed().as_secs_f64());
    r.sim.stats = Default::default();
    if let Some(s) = &saving {
        let file = PressedFile {
            w0,
            stats: stats.clone(),
            top_settled: r.info.top_settled.clone(),
            far_level: r.info.far_level,
            loading: r.sim.model.loading(),
            state: r.sim.checkpoint(),
        };
        s.dirs.save(&format!("{}_pressed", s.key), &s.fingerprint, &file)?;
    }
    Ok(Pressed {
        checkpoint: r.sim.checkpoint(),
        model: r.sim.model.clone(),
        rig: r,
        w0,
        stats,
        alpha: case.alpha,
        saving,
        resumed: None,
    })
}

/// Builds the rolling rig, presses it to the load and rolls it (see the module documentation).
pub fn roll_case(
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
    case: &RollCase,
    test: &str,
) -> Result<Roll> {
    let mut p = press_rig(tire, soil, model, opts, case, test)?;
    let mut roll = roll_on(&mut p, opts, case.torque, test)?;
    let mut stats = p.stats.clone();
    stats.add(&roll.stats);
    roll.stats = stats;
    roll.resumed.splice(0..0, p.resumed);
    Ok(roll)
}

/// Share of the plan a roll must have covered for a solver failure to end it early instead of
/// failing the test: the steady window is then the part of the last `STEADY_FRACTION` that was
/// rolled (at least half of it), and the roll says where and why it stopped (`Roll::stopped`).
/// Why: the driven Cam-clay roll on dense sand ran steady from 0.25 m (Fx −3028…−3089 N,
/// sinkage 97.1–97.8 mm) and then stopped at 0.345 m of 0.48 m, an element of the Quick soil
/// mesh inverting (SOIL.md): its steady part is a measurement, the rest of the plan adds none.
pub const PARTIAL_FRACTION: f64 = 0.8;

/// Share of the plan the free roll runs ahead of the steady window before the driven cases
/// branch from it (`roll_branching`, `roll_from`). Why: the slip after the torque is applied
/// relaxes over the longitudinal relaxation length kk,soil / kbx ≈ 23.6 kN / 802 kN/m
/// ≈ 0.03 m (corrected set), so a lead of 0.2 of the plan (Quick 0.096 m, Full 0.12 m) leaves
/// ≈ e⁻³ of the step at the window's start; a driven roll from rest repeats the free roll's
/// settling (≈ 0.3 m on Cam-clay dense sand) at the cost of a whole roll.
pub const BRANCH_LEAD: f64 = 0.2;

/// The increment of an `n_inc`-increment plan after which the driven cases branch from the
/// free roll.
pub fn branch_increment(n_inc: usize) -> usize {
    ((1.0 - STEADY_FRACTION - BRANCH_LEAD) * n_inc as f64 + 1e-9).floor() as usize
}

/// What a roll has recorded so far.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
struct RollRecord {
    /// Every converged increment.
    hist: Vec<RollSample>,
    samples: Vec<Sample>,
    /// The suspension's driven node (vertical), m.
    z_drv: f64,
    /// Pseudo-time of the roll's start (the pressed state) and the rim's coordinates there.
    t_start: f64,
    q0: [f64; 4],
}

/// A point of a roll to continue from (`roll_branching`): the state after `k` of the plan's
/// increments, the model as it was then (its driven-node tables) and the roll's record so far.
pub struct RollPoint {
    checkpoint: fe_engine::Checkpoint,
    model: fe_engine::Model,
    k: usize,
    rec: RollRecord,
}

impl RollPoint {
    /// Travel of the hub at the point, m.
    pub fn travel(&self) -> f64 {
        self.rec.hist.last().map_or(0.0, |h| h.travel)
    }
}

/// The driving torque (full tire, N m) on from pseudo-time `t_on`, ramped over half an
/// increment of an `n_inc`-increment plan.
fn set_torque(r: &mut SoilRig, torque: f64, t_on: f64, n_inc: usize) {
    if let Some(ti) = r.info.torque_index {
        let share = if r.info.half { 0.5 } else { 1.0 };
        if let fe_engine::model::Load::RigidBody { amplitude, force, .. } = &mut r.sim.model.loads[ti] {
            force[3] = torque * share;
            *amplitude = Amplitude::Table(vec![(0.0, 0.0), (t_on, 0.0), (t_on + 0.5 / n_inc as f64, 1.0)]);
        }
    }
}

/// Restores the pressed state (any earlier roll undone) and sets up the roll: towing tables
/// over the plan, the torque from the start.
fn start_roll(p: &mut Pressed, opts: &TestOptions, torque: f64) -> Result<RollRecord> {
    let (travel, n_inc) = roll_plan(opts);
    p.rig.sim.model = p.model.clone();
    p.rig.sim.restore(&p.checkpoint)?;
    p.rig.sim.stats = Default::default();
    let r = &mut p.rig;
    let steer = r
        .sim
        .model
        .dirichlet
        .get(drv_index(r, 1)?)
        .is_some_and(|d| d.value != 0.0);
    let (ca, sa) = (p.alpha.cos(), p.alpha.sin());
    // rolling: tow (x, y) linear in time
    let t_start = r.sim.state.time;
    let dx_i = drv_index(r, 0)?;
    push_table(r, dx_i, t_start, 0.0);
    push_table(r, dx_i, t_start + 1.0, travel * ca);
    if steer {
        let dy_i = drv_index(r, 1)?;
        push_table(r, dy_i, t_start, 0.0);
        push_table(r, dy_i, t_start + 1.0, -travel * sa);
    }
    set_torque(r, torque, t_start, n_inc);
    let zdof = 3 * r.info.driver_node + 2;
    Ok(RollRecord {
        hist: Vec::new(),
        samples: Vec::new(),
        z_drv: r.sim.state.u[zdof],
        t_start,
        q0: r.sim.state.q[r.info.body],
    })
}

/// What `record_increment` reads a roll's increments with: the same for every increment.
struct RollReading<'a> {
    info: &'a rig::RigInfo,
    /// (cos α, sin α) of the heading α: the travel is measured along it.
    dir: (f64, f64),
    /// Contact force of the settled tire, its weight (`Pressed::w0`), N: not part of Fz.
    w0: f64,
    opts: &'a TestOptions,
    test: &'a str,
}

/// Half length along the travel of the soil surface the verbose diagnosis follows under the
/// hub, m: inside the contact patch on soil (half length ≈ 0.26 m), where the tread holds the
/// soil.
const DRAG_PROBE_HALF_LENGTH: f64 = 0.1;

/// Half width of that surface, m: inside the tread (half width 0.158 m of the 315 mm tire,
/// Slade 2009, Table 2.1), clear of the soil the shoulders push aside.
const DRAG_PROBE_HALF_WIDTH: f64 = 0.12;

/// Records a converged increment of a roll (and, verbose, prints the diagnosis).
fn record_increment(s: &fe_engine::Simulation, reading: &RollReading, rec: &mut RollRecord, prev_ux: &mut Vec<f64>) {
    let RollReading {
        info,
        dir: (ca, sa),
        w0,
        opts,
        test,
    } = *reading;
    let body = info.body;
    let smp = info.sample(s);
    let q = s.state.q[body];
    let q0 = rec.q0;
    let along = (q[0] - q0[0]) * ca - (q[1] - q0[1]) * sa;
    let th = q[3] - q0[3];
    let hist = &mut rec.hist;
    let local = match hist.last() {
        Some(h) if along - h.travel > 1e-9 => (th - h.theta) / (along - h.travel),
        _ => f64::NAN,
    };
    if opts.verbose {
        // diagnosis: the soil surface's forward motion under the hub (|x − x_hub| <
        // DRAG_PROBE_HALF_LENGTH, |y| < DRAG_PROBE_HALF_WIDTH) per travel, and the sliding
        // share of the active contact nodes
        let center_x = s.model.rigid_bodies[body].center[0];
        let ux: Vec<f64> = info.top_nodes.iter().map(|&n| s.state.u[3 * n]).collect();
        let dx_tr = along - hist.last().map_or(0.0, |h| h.travel);
        let (mut sum, mut cnt) = (0.0, 0);
        for (k, &n) in info.top_nodes.iter().enumerate() {
            let x = s.model.mesh.nodes[n];
            if (x[0] + ux[k] - (center_x + q[0])).abs() < DRAG_PROBE_HALF_LENGTH
                && x[1].abs() < DRAG_PROBE_HALF_WIDTH
                && k < prev_ux.len()
            {
                sum += ux[k] - prev_ux[k];
                cnt += 1;
            }
        }
        *prev_ux = ux;
        let soil_drag = if cnt > 0 && dx_tr > 1e-9 {
            sum / cnt as f64 / dx_tr
        } else {
            f64::NAN
        };
        let st = s.contact_state(info.contact);
        let (act, sl) = st.iter().fold((0, 0), |a, c| {
            (a.0 + c.active as usize, a.1 + (c.active && c.sliding) as usize)
        });
        progress(
            opts,
            test,
            &format!(
                "roll x {:.4} m: Fx {:.0} N, Fy {:.0} N, Mz {:.1} N m, Fz {:.0} N, θ {:.4} rad (local dθ/dx {:.3} rad/m), sinkage {:.1} mm, contact x {:.3}…{:.3} m; soil under the hub dx/dtravel {:.3}, sliding {sl}/{act}",
                along,
                smp.force[0],
                smp.force[1],
                smp.mz,
                smp.force[2] - w0,
                th,
                local,
                smp.sinkage * 1e3,
                smp.x_rear,
                smp.x_front,
                soil_drag
            ),
        );
        if hist.len() % 6 == 5 {
            progress(
                opts,
                test,
                &format!(
                    "contact by angle ahead of the bottom:\n    {}",
                    contact_breakdown(info, s)
                ),
            );
            let rut: Vec<String> = info
                .rut_profile(s)
                .iter()
                .filter(|p| (p.0 - q[0]).abs() < 0.8)
                .map(|p| format!("{:.2}:{:+.0}", p.0 - q[0], p.1 * 1e3))
                .collect();
            progress(opts, test, &format!("rut (x − x_hub m: dz mm) {}", rut.join(" ")));
            let (vr, vh) = surface_volume(info, s);
            progress(
                opts,
                test,
                &format!(
                    "soil surface volume change: rut {:.2} l, heave {:.2} l, net {:+.2} l",
                    vr * 1e3,
                    vh * 1e3,
                    (vr + vh) * 1e3
                ),
            );
        }
    }
    hist.push(RollSample {
        travel: along,
        fx: smp.force[0],
        fy: smp.force[1],
        fz: smp.force[2],
        mz: smp.mz,
        theta: th,
    });
    rec.samples.push(smp);
}

/// The part of a roll's plan one call of `advance` rolls, and where it saves.
struct Leg<'a> {
    /// Increments of the plan already done (the roll continues after them).
    k_from: usize,
    /// The increment after which the point is kept (`RollPoint`), if any.
    keep_at: Option<usize>,
    /// The roll's checkpoint stage, if checkpoints are written.
    key: Option<&'a str>,
    /// The roll's start (less the wall time of an earlier run's part of it).
    t0: std::time::Instant,
}

/// Rolls increments `k_from + 1 ..= n_inc` of the plan, recording each converged one in
/// `rec`, and keeps the point after increment `keep_at` (when it is reached). A solver
/// failure after `PARTIAL_FRACTION` of the plan ends the roll (at its last converged
/// state; the reason returned) instead of failing the test.
///
/// With checkpoints (`Pressed::saving`) the roll's state is written as stage `key` after every
/// converged increment and where it stopped, and the kept point as the branch stage; `t0` is
/// the roll's start (less the wall time of an earlier run's part of it).
fn advance(
    p: &mut Pressed,
    opts: &TestOptions,
    rec: &mut RollRecord,
    leg: &Leg,
    test: &str,
) -> Result<(Option<RollPoint>, Option<String>)> {
    let Leg {
        k_from,
        keep_at,
        key,
        t0,
    } = *leg;
    let (travel, n_inc) = roll_plan(opts);
    let tol = tolerance(opts.fidelity);
    let (w0, dir) = (p.w0, (p.alpha.cos(), p.alpha.sin()));
    let (saving, branch_key) = (p.saving.clone(), p.branch_key());
    let r = &mut p.rig;
    let info = r.info.clone();
    let t_end = rec.t_start + 1.0;
    let mut prev_ux: Vec<f64> = if opts.verbose {
        info.top_nodes.iter().map(|&n| r.sim.state.u[3 * n]).collect()
    } else {
        Vec::new()
    };
    // the load held during the roll: before each increment the suspension's driven node is
    // moved by the load error over the spring's stiffness (the sinkage changes by centimetres
    // while rolling: 1e5 N/m alone lets the load fall by ≈ 1.6 kN)
    let dz_i = drv_index(r, 2)?;
    let reading = RollReading {
        info: &info,
        dir,
        w0,
        opts,
        test,
    };
    let mut kept = None;
    for k in k_from + 1..=n_inc {
        let tk = if k == n_inc {
            t_end
        } else {
            rec.t_start + k as f64 / n_inc as f64
        };
        let f_now = info.sample(&r.sim).force[2] - w0;
        rec.z_drv -= (opts.load - f_now) / SUSPENSION;
        push_table(r, dz_i, tk, rec.z_drv);
        let solved = crate::soil::plate::solve_chunked(&mut r.sim, tk, 1, tol, |s| {
            record_increment(s, &reading, rec, &mut prev_ux);
            Ok(())
        });
        if let Err(e) = solved {
            // (the state stays at the last converged (sub-)increment, each one recorded)
            let reached = rec.hist.last().map_or(0.0, |h| h.travel);
            if reached < PARTIAL_FRACTION * travel {
                return Err(stage_error(test, "rolling", e));
            }
            let why = format!("stopped at {reached:.3} m of the {travel} m plan (increment {k} of {n_inc}: {e})");
            progress(opts, test, &why);
            if let Some(key) = key {
                save_roll(&saving, &r.sim, key, k, Some(&why), rec, t0)?;
            }
            return Ok((kept, Some(why)));
        }
        if Some(k) == keep_at {
            kept = Some(RollPoint {
                checkpoint: r.sim.checkpoint(),
                model: r.sim.model.clone(),
                k,
                rec: rec.clone(),
            });
            if let Some(bk) = &branch_key {
                save_roll(&saving, &r.sim, bk, k, None, rec, t0)?;
            }
        }
        if let Some(key) = key {
            save_roll(&saving, &r.sim, key, k, None, rec, t0)?;
        }
    }
    Ok((kept, None))
}

/// The steady values of a recorded roll (the window: the last `STEADY_FRACTION` of the
/// plan, or the part of it rolled) and its deformed state's VTK file.
fn finish(
    p: &mut Pressed,
    opts: &TestOptions,
    rec: RollRecord,
    torque: f64,
    stopped: Option<String>,
    t0: std::time::Instant,
    test: &str,
) -> Result<Roll> {
    let (travel, n_inc) = roll_plan(opts);
    let w0 = p.w0;
    let r = &mut p.rig;
    let RollRecord { hist, samples, .. } = rec;
    let n = hist.len();
    // the steady window by travel (cutbacks add increments where the roll is hard), from the
    // plan's (1 − STEADY_FRACTION) less a quarter increment: the hub lags the towing node by
    // the tow spring's stretch (≈ 0.1 mm), which must not drop the window's first increment
    // in one roll and keep it in another
    let from_x = (1.0 - STEADY_FRACTION) * travel - 0.25 * travel / n_inc as f64;
    let from = hist
        .iter()
        .position(|h| h.travel >= from_x - 1e-12)
        .unwrap_or(0)
        .min(n.saturating_sub(2));
    let tail = &hist[from..];
    let col = |f: fn(&RollSample) -> f64| -> Vec<f64> { tail.iter().map(f).collect() };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let xs = col(|h| h.travel);
    let dtheta_dx = identify::slope(&xs, &col(|h| h.theta), f64::NEG_INFINITY, f64::INFINITY)
        .ok_or_else(|| FeError::InvalidModel(format!("{test} (rolling): too few increments for the steady fit")))?;
    // forces in the wheel's frame (heading +x, the rim does not steer): as measured
    let tail_s = &samples[from..];
    let half_length = tail_s.iter().map(|s| 0.5 * (s.x_front - s.x_rear)).sum::<f64>() / tail_s.len() as f64;
    let sinkage = tail_s.iter().map(|s| s.sinkage).sum::<f64>() / tail_s.len() as f64;
    // named by the rig (traction's half model, steering's full one) and the case, e.g.
    // `roll_half_alpha0deg_torque1033Nm_end`
    let model = if r.info.half { "half" } else { "full" };
    let vtk = crate::vtest::vtk(
        opts,
        &r.sim,
        &format!(
            "roll_{model}_alpha{:.0}deg_torque{torque:.0}Nm_end",
            p.alpha.to_degrees()
        ),
    )?;
    let stats = RunStats::from_sim(&r.sim, t0.elapsed().as_secs_f64());
    Ok(Roll {
        fx: mean(&col(|h| h.fx)),
        fy: mean(&col(|h| h.fy)),
        fz: mean(&col(|h| h.fz)) - w0,
        mz: mean(&col(|h| h.mz)),
        dtheta_dx,
        half_length,
        sinkage,
        fz_range: hist.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, h| {
            (a.0.min(h.fz - w0), a.1.max(h.fz - w0))
        }),
        fx_change: window_change(&xs, &col(|h| h.fx)),
        fy_change: window_change(&xs, &col(|h| h.fy)),
        window: (xs[0], *xs.last().unwrap()),
        stopped,
        history: hist,
        stats,
        vtk,
        resumed: Vec::new(),
    })
}

/// The roll of stage `key` continued from this run's checkpoint file (record, increments
/// done, where it stopped, start time less the earlier wall time, where it came from), or
/// `None` to start it.
type Resumed = (RollRecord, usize, Option<String>, std::time::Instant, String);

fn resume(p: &mut Pressed, key: Option<&str>, opts: &TestOptions, test: &str) -> Result<Option<Resumed>> {
    let Some(key) = key else { return Ok(None) };
    Ok(p.resume_roll(key, opts, test)?.map(|f| {
        let t0 = std::time::Instant::now()
            .checked_sub(std::time::Duration::from_secs_f64(f.wall_time_s))
            .unwrap_or_else(std::time::Instant::now);
        let at = f.rec.hist.last().map_or(0.0, |h| h.travel);
        (
            f.rec,
            f.k,
            f.stopped,
            t0,
            format!(
                "continued at {at:.3} m (increment {}) from an earlier run's checkpoint",
                f.k
            ),
        )
    }))
}

/// One roll of a pressed rig from its pressed state (the checkpoint; any earlier roll is
/// undone) at the driving torque `torque` (full tire, N m); `Roll::stats` counts the roll only.
/// With checkpoints a roll of this run that was cut short continues from its file.
pub fn roll_on(p: &mut Pressed, opts: &TestOptions, torque: f64, test: &str) -> Result<Roll> {
    Ok(roll_with(p, None, opts, torque, None, test)?.0)
}

/// As [`roll_on`], keeping the point after increment `branch_at` of the plan for
/// [`roll_from`] (`None` if the roll stopped before it). A roll continued from a checkpoint
/// past that point takes the point from its branch file.
pub fn roll_branching(
    p: &mut Pressed,
    opts: &TestOptions,
    torque: f64,
    branch_at: usize,
    test: &str,
) -> Result<(Roll, Option<RollPoint>)> {
    roll_with(p, None, opts, torque, Some(branch_at), test)
}

/// The rest of the plan from `point` (a roll of the same rig, `roll_branching`) at the
/// driving torque `torque` (full tire, N m), applied at the point; the roll's record starts
/// with the first roll's up to the point. `Roll::stats` counts the continuation only. With
/// checkpoints a continuation of this run that was cut short continues from its file.
pub fn roll_from(p: &mut Pressed, point: &RollPoint, opts: &TestOptions, torque: f64, test: &str) -> Result<Roll> {
    Ok(roll_with(p, Some(point), opts, torque, None, test)?.0)
}

/// A roll from the pressed state (`from` `None`) or from a point of an earlier roll, keeping
/// the point after increment `branch_at`: continued from this run's checkpoint file of the
/// roll if there is one, else started.
fn roll_with(
    p: &mut Pressed,
    from: Option<&RollPoint>,
    opts: &TestOptions,
    torque: f64,
    branch_at: Option<usize>,
    test: &str,
) -> Result<(Roll, Option<RollPoint>)> {
    let (_, n_inc) = roll_plan(opts);
    let key = p.roll_key(torque);
    let (mut rec, k_from, stopped, t0, continued) = match resume(p, key.as_deref(), opts, test)? {
        Some((rec, k, s, t0, note)) => (rec, k, s, t0, Some(note)),
        None => {
            let rec = match from {
                None => start_roll(p, opts, torque)?,
                Some(point) => {
                    p.rig.sim.model = point.model.clone();
                    p.rig.sim.restore(&point.checkpoint)?;
                    p.rig.sim.stats = Default::default();
                    let t_on = p.rig.sim.state.time;
                    set_torque(&mut p.rig, torque, t_on, n_inc);
                    point.rec.clone()
                }
            };
            (rec, from.map_or(0, |pt| pt.k), None, std::time::Instant::now(), None)
        }
    };
    // a roll continued past its branch point: the point from its branch file
    let mut point = None;
    if let (Some(b), Some(bk), Some(s)) = (branch_at.filter(|&b| k_from >= b), p.branch_key(), p.saving.as_ref()) {
        let (f, path) = s.dirs.load::<RollFile>(&bk, &s.fingerprint, &mut Vec::new())?.ok_or_else(|| FeError::InvalidModel(format!("{test} (resuming): the roll's checkpoint is past its branch point (increment {b}) but there is no branch file of this run in {}", s.dirs.write.display())))?;
        let mut model = p.model.clone();
        model
            .set_loading(&f.loading)
            .and_then(|_| p.rig.sim.fits(&f.state).map_err(FeError::InvalidModel))
            .map_err(|e| {
                stage_error(
                    test,
                    "resuming",
                    FeError::InvalidModel(format!("{}: {e}", path.display())),
                )
            })?;
        point = Some(RollPoint {
            checkpoint: f.state,
            model,
            k: f.k,
            rec: f.rec,
        });
    }
    let stopped = match stopped {
        Some(s) => Some(s),
        None => {
            let leg = Leg {
                k_from,
                keep_at: branch_at.filter(|&b| k_from < b),
                key: key.as_deref(),
                t0,
            };
            let (kept, s) = advance(p, opts, &mut rec, &leg, test)?;
            point = point.or(kept);
            s
        }
    };
    let mut roll = finish(p, opts, rec, torque, stopped, t0, test)?;
    roll.resumed.extend(continued);
    Ok((roll, point))
}

/// Diagnosis: the contact forces on the tire by the angle of the node ahead of the bottom
/// (bins of 15°, negative behind), normal and tangential parts: Fx, Fz and the moment about
/// the axle `M_y = z Fx − x Fz` (positive drives forward rolling), full-tire values.
fn contact_breakdown(info: &rig::RigInfo, s: &fe_engine::Simulation) -> String {
    let sc = info.scale();
    let q = s.state.q[info.body];
    let c = &s.model.contacts[info.contact];
    let st = s.contact_state(info.contact);
    let mut bins: std::collections::BTreeMap<i64, [f64; 7]> = Default::default();
    for (k, &n) in c.slave_nodes.iter().enumerate() {
        if !st[k].active {
            continue;
        }
        let a = c.slave_areas[k];
        let x = s.position(n);
        let (dx, dz) = (x[0] - q[0], x[2] - q[2]);
        let ang = dx.atan2(-dz).to_degrees();
        let b = (ang / 15.0).floor() as i64;
        let fnrm: Vec<f64> = (0..3).map(|i| a * st[k].pressure * st[k].normal[i] * sc).collect();
        let ftan: Vec<f64> = (0..3).map(|i| -a * st[k].traction[i] * sc).collect();
        let e = bins.entry(b).or_default();
        e[0] += fnrm[0];
        e[1] += fnrm[2];
        e[2] += dz * fnrm[0] - dx * fnrm[2];
        e[3] += ftan[0];
        e[4] += ftan[2];
        e[5] += dz * ftan[0] - dx * ftan[2];
        e[6] += 1.0;
    }
    bins.iter()
        .map(|(b, e)| {
            format!(
                "[{}°,{}°) n {}: normal Fx {:.0} Fz {:.0} My {:.0}; friction Fx {:.0} Fz {:.0} My {:.0}",
                b * 15,
                b * 15 + 15,
                e[6],
                e[0],
                e[1],
                e[2],
                e[3],
                e[4],
                e[5]
            )
        })
        .collect::<Vec<_>>()
        .join("\n    ")
}

/// Diagnosis: the soil surface's volume change since the settled state (full tire), m³: the
/// integral of its vertical displacement over the top faces, split into the rut (below the
/// settled surface) and the heave (above). With rollers on the sides and a fixed base, the net
/// value is the block's volume change.
fn surface_volume(info: &rig::RigInfo, s: &fe_engine::Simulation) -> (f64, f64) {
    let Ok(faces) = s.model.mesh.surface("soil_top") else {
        return (f64::NAN, f64::NAN);
    };
    let (mut rut, mut heave) = (0.0, 0.0);
    for f in faces {
        let x: Vec<[f64; 3]> = f.iter().map(|&n| s.model.mesh.nodes[n]).collect();
        let mut area = 0.0;
        for i in 0..x.len() {
            let (a, b) = (x[i], x[(i + 1) % x.len()]);
            area += 0.5 * (a[0] * b[1] - b[0] * a[1]);
        }
        let dz = f
            .iter()
            .map(|&n| {
                let k = info.top_nodes.binary_search(&n).unwrap_or(0);
                s.state.u[3 * n + 2] - info.top_settled[k]
            })
            .sum::<f64>()
            / f.len() as f64;
        let v = area.abs() * dz * info.scale();
        if v < 0.0 { rut += v } else { heave += v }
    }
    (rut, heave)
}

fn roll_curves(res: &mut VirtualTestResult, label: &str, c: &Roll) {
    let pts = |f: fn(&RollSample) -> f64| -> Vec<(f64, f64)> { c.history.iter().map(|h| (h.travel, f(h))).collect() };
    res.curves.push(curve(
        &format!("{label}: Fx vs travel"),
        "travel_m",
        "fx_N",
        &pts(|h| h.fx),
    ));
    res.curves.push(curve(
        &format!("{label}: Fz vs travel"),
        "travel_m",
        "fz_N",
        &pts(|h| h.fz),
    ));
    res.curves.push(curve(
        &format!("{label}: rolled angle vs travel"),
        "travel_m",
        "theta_rad",
        &pts(|h| h.theta),
    ));
}

/// The linear solver of the rolling rigs' non-symmetric tangents: the chosen one, else
/// [`super::ROLLING_NONSYMMETRIC`].
pub fn rolling_solver(opts: &TestOptions) -> fe_engine::NonsymmetricSolve {
    opts.nonsymmetric.unwrap_or(super::ROLLING_NONSYMMETRIC)
}

fn solver_text(opts: &TestOptions) -> String {
    let (travel, n) = roll_plan(opts);
    format!(
        "quasi-static Lagrangian rolling (static Newton, line search, cutback, tolerance {:.0e}; non-symmetric tangents by `{}`): the hub towed {travel} m in {n} increments over the soil strip, rim free to spin (torque-controlled), pressed to the load ±{:.0} % through a {:.0e} N/m vertical spring, then rolled on a {SUSPENSION:.0e} N/m suspension spring carrying the same force, its driven node corrected by the load error before each increment; steady values fitted over the last {:.0} % of the travel; node-to-segment contact, Coulomb friction",
        tolerance(opts.fidelity),
        rolling_solver(opts).name(),
        LOAD_TOL * 100.0,
        super::sinkage::Z_STIFFNESS,
        STEADY_FRACTION * 100.0
    )
}

/// The traction test's rolls: the rig pressed once; the first case (free rolling) rolls the
/// whole plan from the pressed state, the driven ones (torque fractions `fr` of `Fz R0`)
/// continue it from increment `k_branch` with their torque applied there. The pressed rig, the
/// rolls and the branch point.
fn traction_rolls(
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
    fr: &[f64],
    k_branch: usize,
) -> Result<(Pressed, Vec<Roll>, Option<RollPoint>)> {
    const TEST: &str = super::SoilTest::TractionSoil.name();
    let mut rolls: Vec<Roll> = Vec::new();
    // pressed once; the first case (free rolling) rolls the whole plan from the pressed state,
    // the driven ones continue it from increment k_branch with their torque applied there
    let mut pressed = press_rig(
        tire,
        soil,
        model,
        opts,
        &RollCase {
            torque: 0.0,
            alpha: 0.0,
            half: true,
        },
        TEST,
    )?;
    let mut branch = None;
    for (i, &c) in fr.iter().enumerate() {
        let torque = c * opts.load * tire.r0;
        let name = format!("{TEST}, torque {torque:.0} N m");
        let r = if i == 0 {
            let (r, p) = roll_branching(&mut pressed, opts, torque, k_branch, &name)?;
            branch = p;
            r
        } else {
            let p = branch.as_ref().ok_or_else(|| {
                FeError::InvalidModel(format!(
                    "{TEST}: the first roll stopped before the driven cases' branch point (increment {k_branch})"
                ))
            })?;
            roll_from(&mut pressed, p, opts, torque, &name)?
        };
        progress(
            opts,
            TEST,
            &format!(
                "torque {torque:.0} N m: Fx {:.0} N, Fz {:.0} N (roll {:.0}…{:.0} N), dθ/dx {:.4} rad/m, half-length {:.3} m, window {:.3}…{:.3} m ({:.1} s)",
                r.fx,
                r.fz,
                r.fz_range.0,
                r.fz_range.1,
                r.dtheta_dx,
                r.half_length,
                r.window.0,
                r.window.1,
                r.stats.wall_time_s
            ),
        );
        rolls.push(r);
    }
    Ok((pressed, rolls, branch))
}

/// Traction test on soil (see the module documentation): `kk_soil`, `a_soil`, `rr_soil`,
/// `fr_soil`.
pub fn traction_soil(tire: &FeTire, soil: &Soil, model: SoilModel, opts: &TestOptions) -> Result<VirtualTestResult> {
    const TEST: &str = super::SoilTest::TractionSoil.name();
    let t0 = std::time::Instant::now();
    let speed = ScenarioConfig::default().traction.speed;
    let fr = torque_fractions(opts);
    let (_, n_inc) = roll_plan(opts);
    let k_branch = branch_increment(n_inc);
    let (pressed, rolls, branch) = traction_rolls(tire, soil, model, opts, &fr, k_branch)?;
    if fr.first() != Some(&0.0) || fr.len() < 2 {
        // (a diagnosis may roll one driven case alone: its roll is printed above)
        return Err(FeError::InvalidModel(format!(
            "{TEST}: kk,soil needs the free roll (torque fraction 0) first and at least one driven case; the torque fractions were {fr:?}"
        )));
    }
    let free = &rolls[0];
    if free.dtheta_dx.is_nan() || free.dtheta_dx <= 0.0 {
        return Err(FeError::InvalidModel(format!(
            "{TEST} (free rolling): the wheel did not roll forward (dθ/dx = {:.4})",
            free.dtheta_dx
        )));
    }
    let rr = 1.0 / free.dtheta_dx;
    // each driven case against the free roll over the driven case's own window (a roll that
    // stopped early has a shorter one): κ = dθ/dx / (dθ/dx)_free − 1, ΔFx = Fx − Fx_free
    let mut kappa = vec![0.0];
    let mut dfx = vec![0.0];
    for r in &rolls[1..] {
        let (dth_free, fx_free) = free.over(r.window).ok_or_else(|| {
            FeError::InvalidModel(format!(
                "{TEST}: the free roll has no increments in the window {:.3}…{:.3} m",
                r.window.0, r.window.1
            ))
        })?;
        kappa.push(r.dtheta_dx / dth_free - 1.0);
        dfx.push(r.fx - fx_free);
    }
    let fx: Vec<f64> = rolls.iter().map(|r| r.fx).collect();
    let kk = if rolls.len() == 2 {
        identify::secant(kappa[0], dfx[0], kappa[1], dfx[1])
    } else {
        identify::slope(&kappa, &dfx, f64::NEG_INFINITY, f64::INFINITY)
            .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: Fx(κ) fit failed")))?
    };
    let fr_soil = -free.fx / free.fz;
    let mut res = new_result(TEST, &soil.name, opts.load);
    res.values.push((SoilParams::KK_SOIL.into(), kk));
    res.values.push((SoilParams::A_SOIL.into(), free.half_length));
    res.values.push((SoilParams::RR_SOIL.into(), rr));
    res.values.push((SoilParams::FR_SOIL.into(), fr_soil));
    res.info.push(("kcx_soil_N_per_m".into(), kk / free.half_length));
    res.info.push(("motion_resistance_free_rolling_N".into(), -free.fx));
    res.info.push(("fz_free_rolling_N".into(), free.fz));
    res.info.push(("sinkage_rolling_m".into(), free.sinkage));
    res.info.push(("speed_m_per_s".into(), speed));
    res.notes.extend(pressed.resumed.clone());
    for (i, (r, k)) in rolls.iter().zip(&kappa).enumerate() {
        res.notes.extend(r.resumed.iter().map(|n| format!("case {i}: {n}")));
        if let Some(c) = r.fx_change {
            res.info.push((format!("case{i}_fx_change_over_window"), c));
        }
        res.notes.extend(r.unsteady_note(
            &format!("case {i} (torque {:.0} N m)", fr[i] * opts.load * tire.r0),
            false,
        ));
        res.info
            .push((format!("case{i}_torque_Nm"), fr[i] * opts.load * tire.r0));
        res.info.push((format!("case{i}_kappa"), *k));
        res.info.push((format!("case{i}_fx_N"), r.fx));
        res.info.push((format!("case{i}_fz_N"), r.fz));
        res.info.push((format!("case{i}_fz_min_N"), r.fz_range.0));
        res.info.push((format!("case{i}_fz_max_N"), r.fz_range.1));
        res.info.push((format!("case{i}_dtheta_dx_rad_per_m"), r.dtheta_dx));
        res.info.push((format!("case{i}_window_from_m"), r.window.0));
        res.info.push((format!("case{i}_window_to_m"), r.window.1));
        if i > 0 {
            res.info.push((format!("case{i}_delta_fx_N"), dfx[i]));
        }
        if let Some(why) = &r.stopped {
            res.notes.push(format!(
                "case {i}: {why}; its steady values are over {:.3}…{:.3} m",
                r.window.0, r.window.1
            ));
        }
    }
    res.curves.push(curve(
        "traction on soil: Fx(κ)",
        "kappa",
        "fx_N",
        &kappa.iter().copied().zip(fx.iter().copied()).collect::<Vec<_>>(),
    ));
    let mut stats = pressed.stats.clone();
    for (i, r) in rolls.iter().enumerate() {
        roll_curves(&mut res, &format!("case {i}"), r);
        stats.add(&r.stats);
        res.vtk.extend(r.vtk.clone());
    }
    res.mesh = stats.mesh(opts.fidelity.name());
    res.solver = solver_text(opts);
    res.notes.push(format!(
        "half model; free rolling (no torque) gives Rr,soil = dx/dθ = {rr:.4} m, fr,soil = −Fx/Fz, a_soil = half the projected contact length; driven cases with torques {:?} × Fz R0 continue the free roll from {:.3} m of travel (increment {k_branch} of {n_inc}), the torque applied there: κ = dθ/dx / (dθ/dx)_free − 1 and ΔFx = Fx − Fx_free, both against the free roll over the driven case's window, kk,soil = slope of ΔFx(κ) through the free-rolling point",
        fr,
        branch.as_ref().map_or(f64::NAN, |p| p.travel())
    ));
    res.notes.push(format!(
        "quasi-static at the traction test's {speed:.2} m/s (the speed does not enter); soil {} ({}); {}",
        soil.name,
        model.name(),
        stats.summary()
    ));
    // the press and the rolls one after another; a test continued from checkpoints counts
    // the earlier runs' parts (the stages' wall times carry them)
    res.wall_time_s = t0.elapsed().as_secs_f64().max(stats.wall_time_s);
    Ok(res)
}

/// A steered roll's steady values relative to the straight roll's (`steered`).
#[derive(Clone, Copy, Debug)]
struct Steered {
    /// ΔFy's stretched-string steady value, N.
    fy_inf: f64,
    /// ΔFy's mean over the steady window, N.
    fy_mean: f64,
    /// ΔFy∞ from the window's first half, N (its spread against `fy_inf` is the uncertainty).
    fy_inf_half: f64,
    /// Relaxation length σ = ΔFy∞ / (tan α k), m.
    sigma: f64,
    /// Stick stiffness of the patch, N/m.
    k: f64,
    /// ΔMz's mean over the steady window, N m.
    mz: f64,
    /// The even part of Fy, (Fy₊ + Fy₋) / 2, over the steady window, N: the force at α = 0.
    ply_steer: f64,
}

/// Least squares of `y ≈ a + b e^(−x/σ)` at a given σ: `a`, the steady value of a first-order
/// build-up over the relaxation length σ (`None`: fewer than two points or a degenerate fit).
fn exp_line(xs: &[f64], ys: &[f64], sigma: f64) -> Option<f64> {
    let es: Vec<f64> = xs.iter().map(|x| (-x / sigma).exp()).collect();
    let b = identify::slope(&es, ys, f64::NEG_INFINITY, f64::INFINITY)?;
    let n = xs.len() as f64;
    Some((ys.iter().sum::<f64>() - b * es.iter().sum::<f64>()) / n)
}

/// The steady value of a force building up at slip `slip` by the stretched string
/// (`dF/ds = slip k (1 − F/F∞)`: the initial rate is the slip times the stick stiffness `k`, the force relaxes exponentially over `σ = F∞/(slip k)`) from a record of it:
/// `F(s) = F∞ − B e^(−s/σ)` with `σ = F∞ / (slip k)`, fitted to the points `(xs, ys)` —
/// the σ at which the least-squares `a + b e^(−s/σ)` gives `a = slip k σ` (bisection on σ from
/// 1 mm to 100 m). Why not the string formula on the window's line (`F∞ = F / (1 − F'/(slip k))` from the
/// end value and slope): a 0.2 m window over a σ ≈ 0.3 m build-up has a chord slope ≈ 1.4× the end's, and
/// the formula then overshoots F∞ by 14 % (the test `steered_roll_steady_value_by_the_stretched_string`).
pub fn string_fit(xs: &[f64], ys: &[f64], slip: f64, k: f64) -> Option<f64> {
    let h = |sig: f64| exp_line(xs, ys, sig).map(|a| a - slip * k * sig);
    let (mut lo, mut hi) = (1e-3, 100.0);
    let (mut h_lo, h_hi) = (h(lo)?, h(hi)?);
    if h_lo * h_hi > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        let hm = h(mid)?;
        if hm * h_lo > 0.0 {
            lo = mid;
            h_lo = hm;
        } else {
            hi = mid;
        }
        if hi / lo < 1.0 + 1e-10 {
            break;
        }
    }
    Some(slip * k * (lo * hi).sqrt())
}

/// The steady lateral force and aligning moment of the rolls at ±α: the odd part of the pair
/// at the same travel, `ΔF(s) = (F₊(s) − F₋(s)) / 2` (which removes the belts' ply steer and the
/// settling the two share); ΔFy's stretched-string steady value ([`string_fit`])
/// over the steady window, with the stick stiffness `k` from the first increment
/// (`ΔFy(s₁) = tan α · k · s₁`: at the start the patch sticks); ΔMz the window's mean.
/// Also the even part of Fy over the window (`ply_steer`): the lateral force at α = 0.
fn steered(minus: &Roll, plus: &Roll, alpha: f64) -> Option<Steered> {
    use ring_model::terrain::interp_samples;
    let col = |f: fn(&RollSample) -> f64| -> Vec<f64> { minus.history.iter().map(f).collect() };
    let (sx, sfy, smz) = (col(|h| h.travel), col(|h| h.fy), col(|h| h.mz));
    let d: Vec<[f64; 4]> = plus
        .history
        .iter()
        .map(|h| {
            let fy_minus = interp_samples(&sx, &sfy, h.travel);
            [
                h.travel,
                0.5 * (h.fy - fy_minus),
                0.5 * (h.mz - interp_samples(&sx, &smz, h.travel)),
                0.5 * (h.fy + fy_minus),
            ]
        })
        .collect();
    let first = d.first()?;
    let slip = alpha.tan();
    // the pair's common window (a roll that stopped early has a shorter one)
    let (w0, w1) = (plus.window.0.max(minus.window.0), plus.window.1.min(minus.window.1));
    let part = |x1: f64, c: usize| -> (Vec<f64>, Vec<f64>) {
        d.iter()
            .filter(|p| p[0] >= w0 - 1e-12 && p[0] <= x1 + 1e-12)
            .map(|p| (p[0], p[c]))
            .unzip()
    };
    let mean = |c: usize| -> f64 {
        let (_, v) = part(w1, c);
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let (xs, ys) = part(w1, 1);
    let fy_mean = mean(1);
    // the build-up runs toward the force's own sign; the first increment's secant is the
    // string's F(s₁)/s₁ = slip k (1 − e^(−s₁/σ)) σ/s₁: k corrected with the fitted σ (a few
    // passes: the correction is ≈ s₁/2σ)
    let secant = (first[1] / (first[0] * slip)).abs() * (fy_mean * slip).signum();
    let mut k = secant;
    let mut fy_inf = string_fit(&xs, &ys, slip, k)?;
    for _ in 0..5 {
        let q = first[0] * slip * k / fy_inf;
        k = secant * if q.abs() > 1e-12 { q / (1.0 - (-q).exp()) } else { 1.0 };
        fy_inf = string_fit(&xs, &ys, slip, k)?;
    }
    let (xh, yh) = part(0.5 * (w0 + w1), 1);
    let fy_inf_half = string_fit(&xh, &yh, slip, k).unwrap_or(f64::NAN);
    Some(Steered {
        fy_inf,
        fy_mean,
        fy_inf_half,
        sigma: fy_inf / (slip * k),
        k,
        mz: mean(2),
        ply_steer: mean(3),
    })
}

/// Steady steering on soil (see the module documentation): `kf_soil`, `km_soil`.
pub fn steering_soil(tire: &FeTire, soil: &Soil, model: SoilModel, opts: &TestOptions) -> Result<VirtualTestResult> {
    const TEST: &str = super::SoilTest::SteeringSoil.name();
    let t0 = std::time::Instant::now();
    // each angle rolled at −α and +α (see `steered`)
    let angles: Vec<f64> = match opts.fidelity {
        Fidelity::Quick => vec![1.0],
        Fidelity::Full | Fidelity::Fine => vec![1.0, 4.0],
    };
    let signed: Vec<f64> = angles.iter().flat_map(|&a| [-a, a]).collect();
    // the rolls below read their plan from the rig options
    let mut o = opts.clone();
    o.soil_rig.roll = Some(steering_plan(opts));
    let opts = &o;
    let mut stats = RunStats::default();
    let mut res = new_result(TEST, &soil.name, opts.load);
    // the rolls are independent (each its own rig, pressed alike): at once, each on its own
    // thread (an hour each: in `regenerate`'s pool a `par_iter` ran them one after the other)
    let rolled: Vec<Result<Roll>> = fe_engine::concurrent::each_on_its_own_thread(&signed, |&deg| {
        let case = RollCase {
            torque: 0.0,
            alpha: deg.to_radians(),
            half: false,
        };
        let r = roll_case(tire, soil, model, opts, &case, &format!("{TEST}, α {deg}°"))?;
        progress(
            opts,
            TEST,
            &format!(
                "α {deg}°: Fy {:.0} N, Mz {:.1} N m, Fx {:.0} N, Fz {:.0} N, window {:.3}…{:.3} m ({:.1} s)",
                r.fy, r.mz, r.fx, r.fz, r.window.0, r.window.1, r.stats.wall_time_s
            ),
        );
        Ok(r)
    });
    let mut rows = Vec::new();
    for (&deg, r) in signed.iter().zip(rolled) {
        let r = r?;
        stats.add(&r.stats);
        res.vtk.extend(r.vtk.clone());
        let pts: Vec<(f64, f64)> = r.history.iter().map(|h| (h.travel, h.fy)).collect();
        res.curves.push(curve(
            &format!("steering on soil α {deg}°: Fy vs travel"),
            "travel_m",
            "fy_N",
            &pts,
        ));
        let mzs: Vec<(f64, f64)> = r.history.iter().map(|h| (h.travel, h.mz)).collect();
        res.curves.push(curve(
            &format!("steering on soil α {deg}°: Mz vs travel"),
            "travel_m",
            "mz_Nm",
            &mzs,
        ));
        rows.push((deg, r));
    }
    // the odd part of each ±α pair
    let mut fy_curve = Vec::new();
    let mut mz_curve = Vec::new();
    let mut steady = Vec::new();
    for (pair, &deg) in rows.chunks(2).zip(&angles) {
        let a = deg.to_radians();
        let s = steered(&pair[0].1, &pair[1].1, a).ok_or_else(|| {
            FeError::InvalidModel(format!("{TEST}, ±{deg}°: too few increments in the steady window"))
        })?;
        progress(
            opts,
            TEST,
            &format!(
                "±{deg}°: ΔFy {:.0} N over the window, steady {:.0} N (stretched string, σ {:.3} m, stick stiffness {:.0} N/m; from the window's first half {:.0} N), ΔMz {:.1} N m; Fy at α = 0 (the even part) {:.0} N",
                s.fy_mean, s.fy_inf, s.sigma, s.k, s.fy_inf_half, s.mz, s.ply_steer
            ),
        );
        res.info.push((format!("delta_fy_at_{deg}deg_N"), s.fy_inf));
        res.info
            .push((format!("delta_fy_window_mean_at_{deg}deg_N"), s.fy_mean));
        res.info
            .push((format!("delta_fy_first_half_at_{deg}deg_N"), s.fy_inf_half));
        res.info
            .push((format!("lateral_relaxation_length_at_{deg}deg_m"), s.sigma));
        res.info.push((format!("stick_stiffness_at_{deg}deg_N_per_m"), s.k));
        res.info.push((format!("delta_mz_at_{deg}deg_Nm"), s.mz));
        res.info.push((format!("fy_even_part_at_{deg}deg_N"), s.ply_steer));
        fy_curve.extend([(-a, -s.fy_inf), (a, s.fy_inf)]);
        mz_curve.extend([(-a, -s.mz), (a, s.mz)]);
        steady.push((a, s));
    }
    let (a1, s1) = steady[0];
    let kf = identify::secant(0.0, 0.0, a1, s1.fy_inf);
    let km = -identify::secant(0.0, 0.0, a1, s1.mz);
    res.values.push((SoilParams::KF_SOIL.into(), kf));
    res.values.push((SoilParams::KM_SOIL.into(), km));
    for (deg, r) in &rows {
        res.notes.extend(r.resumed.iter().map(|n| format!("α {deg}°: {n}")));
        res.notes.extend(r.unsteady_note(&format!("α {deg}°"), true));
        if let Some(why) = &r.stopped {
            res.notes.push(format!(
                "α {deg}°: {why}; its steady values are over {:.3}…{:.3} m",
                r.window.0, r.window.1
            ));
        }
        for (name, c) in [("fx", r.fx_change), ("fy", r.fy_change)] {
            if let Some(c) = c {
                res.info.push((format!("{name}_change_over_window_at_{deg}deg"), c));
            }
        }
        res.info.push((format!("fy_at_{deg}deg_N"), r.fy));
        res.info.push((format!("mz_at_{deg}deg_Nm"), r.mz));
        res.info.push((format!("fz_at_{deg}deg_N"), r.fz));
    }
    if let Some(kl) = opts.kl {
        res.values.push((SoilParams::SIGMA_SOIL.into(), kf / kl));
    }
    fy_curve.sort_by(|p, q| p.0.total_cmp(&q.0));
    mz_curve.sort_by(|p, q| p.0.total_cmp(&q.0));
    res.curves.push(curve("Fy(α) on soil", "alpha_rad", "fy_N", &fy_curve));
    res.curves.push(curve("Mz(α) on soil", "alpha_rad", "mz_Nm", &mz_curve));
    res.mesh = stats.mesh(opts.fidelity.name());
    res.solver = solver_text(opts);
    res.notes.push(format!(
        "full model, free rolling, hub towed along the direction of travel at α (x = s cos α, y = −s sin α), at +α and −α at once; ΔFy, ΔMz = the odd part of the pair at the same travel, (F(+α) − F(−α))/2 (removes the belts' ply steer and the shared settling); ΔFy's steady value by the stretched string of the road steering test (dF/ds = tan α k (1 − F/F∞), i.e. F∞ − B e^(−s/σ) with σ = F∞/(tan α k), fitted over the last {:.0} % of the travel; k the stick stiffness of the roll's first increment); kf,soil = ΔFy∞/α, kM,soil = −ΔMz/α at {}°; soil {} ({}); {}",
        STEADY_FRACTION * 100.0,
        angles[0],
        soil.name,
        model.name(),
        stats.summary()
    ));
    // the rolls at once, each its press then its roll; a test continued from checkpoints
    // counts the earlier runs' parts (each roll's wall time carries its press's and its own)
    let slowest = rows.iter().map(|(_, r)| r.stats.wall_time_s).fold(0.0, f64::max);
    res.wall_time_s = t0.elapsed().as_secs_f64().max(slowest);
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A roll's record in a checkpoint file (postcard): a `RollSample` is written as the six
    /// `f64` of `[travel, Fx, Fy, Fz, Mz, θ]`, byte for byte, so files written when the record
    /// was `Vec<[f64; 6]>` read back the same.
    #[test]
    fn roll_sample_bytes_are_six_f64() {
        let h = RollSample {
            travel: 0.125,
            fx: -3028.5,
            fy: 1.0e-3,
            fz: 18911.0,
            mz: -0.51,
            theta: f64::NAN,
        };
        let row = [h.travel, h.fx, h.fy, h.fz, h.mz, h.theta];
        assert_eq!(postcard::to_stdvec(&h).unwrap(), postcard::to_stdvec(&row).unwrap());
        let g = RollSample { theta: 0.19, ..h };
        let rows = vec![[g.travel, g.fx, g.fy, g.fz, g.mz, g.theta]; 3];
        let bytes = postcard::to_stdvec(&rows).unwrap();
        assert_eq!(postcard::to_stdvec(&vec![g; 3]).unwrap(), bytes);
        assert_eq!(postcard::from_bytes::<Vec<RollSample>>(&bytes).unwrap(), vec![g; 3]);
    }

    /// The rolling rigs factorize at every solve unless a solver is chosen (the static soil
    /// rigs reuse the LU), and the result's solver text names the one used.
    #[test]
    fn rolling_tests_factorize_at_every_solve_unless_told_otherwise() {
        use fe_engine::NonsymmetricSolve::{Lu, LuEverySolve};
        let mut o = TestOptions::new(18_911.0, Fidelity::Quick);
        assert_eq!(rolling_solver(&o), LuEverySolve);
        assert!(
            solver_text(&o).contains("non-symmetric tangents by `lu-every-solve`"),
            "{}",
            solver_text(&o)
        );
        let block = block_spec(Fidelity::Quick, [-0.8, 0.8], [-0.4, 0.4], true);
        assert_eq!(RigSpec::new(block.clone(), RimFreedom::default(), &o).nonsymmetric, Lu);
        o.nonsymmetric = Some(Lu);
        assert_eq!(rolling_solver(&o), Lu);
        assert!(
            solver_text(&o).contains("non-symmetric tangents by `lu`"),
            "{}",
            solver_text(&o)
        );
    }

    /// The fine zone keeps its depth up to the rated load and deepens in proportion above it.
    #[test]
    fn rolling_fine_zone_follows_the_load() {
        assert_eq!(rolling_fine_depth(0.16, 10e3), 0.16);
        assert_eq!(rolling_fine_depth(0.16, RATED_LOAD), 0.16);
        assert!((rolling_fine_depth(0.16, 30e3) - 0.16 * 30e3 / 18_911.0).abs() < 1e-15);
        assert!(rolling_fine_depth(0.2, 2.0 * RATED_LOAD) == 0.4);
    }

    /// The steering plan is half the traction plan at the same increment length, unless the
    /// rig options set one (then both use it).
    #[test]
    fn steering_rolls_half_the_traction_plan() {
        let mut opts = TestOptions {
            fidelity: Fidelity::Quick,
            ..Default::default()
        };
        let (t, n) = roll_plan(&opts);
        let (ts, ns) = steering_plan(&opts);
        assert!(
            (ts - 0.5 * t).abs() < 1e-15 && ns == n / 2,
            "{ts} m in {ns} against {t} m in {n}"
        );
        assert!((ts / ns as f64 - t / n as f64).abs() < 1e-12);
        opts.soil_rig.roll = Some((0.1, 4));
        assert_eq!(steering_plan(&opts), (0.1, 4));
    }

    /// A constant force has no change over the window; one growing linearly from 0.6 F to F
    /// changes by (F − 0.6 F) / 0.8 F = 50 % of its mean; too few points give none.
    #[test]
    fn window_change_of_steady_and_growing_forces() {
        let x: Vec<f64> = (0..7).map(|i| 0.144 + 0.016 * i as f64).collect();
        let steady = vec![-6500.0; 7];
        assert!(window_change(&x, &steady).unwrap().abs() < 1e-12);
        let growing: Vec<f64> = (0..7).map(|i| -6000.0 * (0.6 + 0.4 * i as f64 / 6.0)).collect();
        let c = window_change(&x, &growing).unwrap();
        assert!((c - 0.5).abs() < 1e-9, "{c}");
        assert!(window_change(&x[..1], &growing[..1]).is_none());
        let roll = Roll {
            fx_change: Some(c),
            fy_change: Some(0.01),
            ..Default::default()
        };
        let note = roll.unsteady_note("free roll", true).unwrap();
        assert!(
            note.contains("NOT STEADY") && note.contains("Fx changes by +50 %") && !note.contains("Fy"),
            "{note}"
        );
        assert!(
            Roll {
                fx_change: Some(0.02),
                ..Default::default()
            }
            .unsteady_note("x", false)
            .is_none()
        );
    }
    /// Rolls at ±α whose lateral force builds up exponentially over σ, antisymmetric in α, on
    /// top of a drifting ply-steer force that does not change sign: the odd part of the pair
    /// and the stretched string recover the steady value from a window that has only reached
    /// ≈ 70–80 % of it, and the stick stiffness from the first increment; the even part is the
    /// ply steer.
    #[test]
    fn steered_roll_steady_value_by_the_stretched_string() {
        let (f_inf, sigma, alpha) = (1040.0, 0.3, 1f64.to_radians());
        let xs: Vec<f64> = (1..=32).map(|i| 0.015 * i as f64).collect();
        let hist = |f: &dyn Fn(f64) -> (f64, f64)| -> Vec<RollSample> {
            xs.iter()
                .map(|&x| {
                    let (fy, mz) = f(x);
                    RollSample {
                        travel: x,
                        fx: -5000.0,
                        fy,
                        fz: 18911.0,
                        mz,
                        theta: 1.5 * x,
                    }
                })
                .collect()
        };
        let build = |x: f64| 1.0 - (-x / sigma).exp();
        let ply = |x: f64| 120.0 + 60.0 * x;
        let minus = Roll {
            history: hist(&|x| (ply(x) - f_inf * build(x), 8.0 - 4.0 * x + 190.0 * build(x))),
            window: (0.285, 0.48),
            ..Default::default()
        };
        let plus = Roll {
            history: hist(&|x| (ply(x) + f_inf * build(x), 8.0 - 4.0 * x - 190.0 * build(x))),
            window: (0.285, 0.48),
            ..Default::default()
        };
        let s = steered(&minus, &plus, alpha).unwrap();
        // the window holds 61–80 % of the steady value; the string fit recovers it (exact for
        // this build-up, to the bisection's and the first increment's correction's round-off)
        assert!(
            s.fy_mean / f_inf > 0.6 && s.fy_mean / f_inf < 0.8,
            "window mean {}",
            s.fy_mean
        );
        assert!(
            (s.fy_inf / f_inf - 1.0).abs() < 1e-6,
            "steady {} against {f_inf}",
            s.fy_inf
        );
        assert!(
            (s.fy_inf_half / f_inf - 1.0).abs() < 1e-6,
            "steady from the first half {} against {f_inf}",
            s.fy_inf_half
        );
        assert!((s.sigma / sigma - 1.0).abs() < 1e-6, "σ {}", s.sigma);
        assert!((s.k / (f_inf / (sigma * alpha.tan())) - 1.0).abs() < 1e-6, "k {}", s.k);
        // ΔMz: the window's mean of the steered roll's extra moment
        let mean_build = xs
            .iter()
            .filter(|&&x| x >= 0.285 - 1e-12)
            .map(|&x| build(x))
            .sum::<f64>()
            / xs.iter().filter(|&&x| x >= 0.285 - 1e-12).count() as f64;
        assert!((s.mz + 190.0 * mean_build).abs() < 1e-9, "ΔMz {}", s.mz);
        let in_window: Vec<f64> = xs.iter().copied().filter(|&x| x >= 0.285 - 1e-12).collect();
        let mean_ply = in_window.iter().map(|&x| ply(x)).sum::<f64>() / in_window.len() as f64;
        assert!(
            (s.ply_steer - mean_ply).abs() < 1e-9,
            "even part {} against {mean_ply}",
            s.ply_steer
        );
        // a pair whose −α roll stopped early: the common window is the shorter one
        let short = Roll {
            history: minus.history[..28].to_vec(),
            window: (0.255, 0.42),
            ..minus.clone()
        };
        let s = steered(&short, &plus, alpha).unwrap();
        assert!(
            (s.fy_inf / f_inf - 1.0).abs() < 1e-6,
            "steady over the common window {}",
            s.fy_inf
        );
    }
}

//! Tire load–sinkage on soil (ksoil, ktot,soil; Slade 2009, §5–§6).
//!
//! Procedure: the inflated FE tire stands on the soil block (half model, mid-plane symmetry);
//! t 0 → 1 gravity on soil and tire (the soil settles into its geostatic state, the tire rests
//! on it under its own weight); then the rim (a rigid body, free vertically) is lowered in
//! steps through a stiff spring from a driven node (displacement control: stable through the
//! soil's limit load, where a load-controlled rim fails to converge) until the soil carries
//! `OVERLOAD` × the test load above the tire's weight; at Full fidelity the hub is then raised
//! back (unloading, rut depth). The sinkage is the deepest point of the
//! soil surface below its settled level; ksoil = slope of a linear least-squares fit of the
//! soil reaction vs sinkage over the loading branch (the thesis's "slope of a linear fit");
//! ktot,soil = ksoil ⊕ kbz ⊕ kvr (`ring_model::identify::series3`). The rut left after
//! unloading is reported (plastic soil: > 0).

use super::rig::{self, RigSpec, RimFreedom, SoilRig};
use crate::soil::block::BlockSpec;
use crate::soil::file::{Soil, SoilModel};
use crate::tire::{FeTire, Fidelity, TestOptions, Tire3d, Tire3dOptions};
use crate::vtest::progress;
use crate::vtest::record::{RunStats, VirtualTestResult, curve, new_result};
use fe_engine::error::{FeError, Result};
use fe_engine::model::Amplitude;
use ring_model::identify;
use ring_model::params::{SoilParams, TireParams};

/// The load ramp goes past the test load to this multiple of it.
pub const OVERLOAD: f64 = 1.3;

/// The tire's vertical springs kbz and kvr (from its rigid-road tests) for ktot,soil.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TireVertical {
    pub kbz: f64,
    pub kvr: f64,
    /// Where they come from.
    pub source: &'static str,
}

impl TireVertical {
    /// The corrected parameter set's kbz and kvr (`rhd_315_80r22_5_corrected`), when the FE
    /// tire's own are not available.
    pub fn corrected_set() -> Self {
        let set = ring_model::paramfile::ParamSet::builtin(ring_model::paramfile::DEFAULT_SET)
            .expect("the embedded corrected set parses");
        let get = |k| ring_model::fit::get_param(&set, "rigid_road", k).expect("kbz/kvr in the set");
        TireVertical {
            kbz: get(TireParams::KBZ),
            kvr: get(TireParams::KVR),
            source: "the corrected thesis set (rhd_315_80r22_5_corrected)",
        }
    }

    /// From the FE tire's ktot (load–deflection) and kvr (tread only): kbz = ktot ⊖ kvr.
    pub fn from_fe(ktot: f64, kvr: f64) -> Self {
        TireVertical {
            kbz: identify::series_remainder(ktot, kvr),
            kvr,
            source: "the FE tire's load-deflection (ktot) and tread-only (kvr) tests",
        }
    }
}

/// Half width of the soil block's fine zone, m: the tire's half width (0.158 m of the 315 mm
/// tire, Slade 2009, Table 2.1) and ≈ 60 mm beyond it for the soil the shoulders push aside.
pub const FINE_HALF_WIDTH: f64 = 0.22;

/// Mesh presets of the soil block by fidelity (see `SOIL.md`).
pub fn block_spec(fidelity: Fidelity, x: [f64; 2], x_fine: [f64; 2], half: bool) -> BlockSpec {
    let (h, growth) = match fidelity {
        Fidelity::Quick => (0.04, 1.35),
        Fidelity::Full | Fidelity::Fine => (0.02, 1.25),
    };
    BlockSpec {
        x,
        x_fine,
        half_width: 0.6,
        half_width_fine: FINE_HALF_WIDTH,
        depth: 0.7,
        depth_fine: match fidelity {
            Fidelity::Quick => 0.16,
            Fidelity::Full | Fidelity::Fine => 0.2,
        },
        h_fine: h,
        growth,
        top_z: 0.0,
        half,
        mid_line: false,
    }
}

/// Solver tolerance of the tire-on-soil tests (relative to the largest nodal force).
pub const TOLERANCE: f64 = 1e-5;

/// The gravity stage (t 0 → 1) and the settled surface.
pub fn settle(r: &mut SoilRig) -> Result<()> {
    crate::soil::plate::solve_chunked(&mut r.sim, 1.0, 2, TOLERANCE, |_| Ok(()))?;
    r.record_settled();
    Ok(())
}

/// Stiffness of the vertical spring between the driven node and the hub (full tire), N/m:
/// ≈ 100× the tire-on-soil stiffness, so that the hub follows the driven node within ≈ 1 mm at
/// the test load (displacement control, stable through the soil's limit load), while the
/// spring's force, `k (z_hub − z_driver)`, is the applied load of the equilibrium check.
pub const Z_STIFFNESS: f64 = 2e7;

/// Hub travel per loading chunk, m, by fidelity.
pub fn travel_step(f: Fidelity) -> f64 {
    match f {
        Fidelity::Quick => 0.015,
        Fidelity::Full | Fidelity::Fine => 0.0075,
    }
}

/// Relative residual tolerance of the tire-on-soil tests by fidelity (of the largest nodal
/// force, ≈ 9 kN here: an inflation force; Quick's 1e-3 is ≈ 9 N on one node against a
/// 19 kN contact resultant; the node-to-segment contact on a yielding surface stagnates at a
/// few 1e-4 when a slave node flips between master segments, see `SOIL.md`).
pub fn tolerance(f: Fidelity) -> f64 {
    match f {
        Fidelity::Quick => 1e-3,
        Fidelity::Full | Fidelity::Fine => 2e-4,
    }
}

/// The load–sinkage rig: the 3D tire with the fine hoop window extended 15° both ways (the
/// patch on soft soil is long), its rim displacement-controlled through the hub spring
/// ([`Z_STIFFNESS`]) on the half soil block; with the index of the driven node's vertical
/// Dirichlet condition.
fn sinkage_rig(
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
) -> Result<(Tire3d, RigSpec, SoilRig, usize)> {
    const TEST: &str = super::SoilTest::LoadSinkage.name();
    // the patch on soft soil is long: the fine hoop window extended 15° both ways (±51°)
    let t3 = tire.model_3d(&Tire3dOptions {
        window_ahead_deg: 15.0,
        window_behind_deg: 15.0,
        ..Default::default()
    })?;
    let freedom = RimFreedom {
        mass: tire.desc.rim_mass,
        tow_z: Some(Amplitude::Table(vec![(0.0, 0.0), (1.0, 0.0)])),
        z_stiffness: Z_STIFFNESS,
        ..Default::default()
    };
    let spec = RigSpec::new(
        block_spec(opts.fidelity, [-0.7, 0.7], [-0.36, 0.36], true),
        freedom,
        opts,
    );
    let r = rig::build(&t3, soil, model, &spec)?;
    let drv = r
        .sim
        .model
        .dirichlet
        .iter()
        .position(|d| d.nodes == [r.info.driver_node] && d.component == 2)
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: no driven vertical node")))?;
    Ok((t3, spec, r, drv))
}

/// The loading branch of the load–sinkage test: the samples from the settled state up, the hub
/// steps taken and, when Newton stalled past the test load, why the loading stopped there.
struct Loading {
    up: Vec<rig::Sample>,
    chunk: usize,
    stopped: Option<String>,
}

/// Lowers the driven node in hub steps (a secant step toward `target` once the stiffness is
/// known, at most [`travel_step`], in sub-increments of ≈ 5 mm) until the soil carries `target`;
/// past the test load a stalled Newton ends the branch at the last converged load.
fn load_to_target(
    r: &mut SoilRig,
    drv: usize,
    s0: &rig::Sample,
    target: f64,
    opts: &TestOptions,
    t0: std::time::Instant,
) -> Result<Loading> {
    const TEST: &str = super::SoilTest::LoadSinkage.name();
    let tol = tolerance(opts.fidelity);
    let info = r.info.clone();
    let dz = travel_step(opts.fidelity);
    let mut up: Vec<rig::Sample> = vec![s0.clone()];
    let mut z_drv = 0.0;
    let mut chunk = 0;
    let mut stopped: Option<String> = None;
    while up.last().unwrap().force[2] < target {
        chunk += 1;
        if chunk > 40 {
            return Err(FeError::InvalidModel(format!(
                "{TEST} (loading): {:.0} N not reached after 40 hub steps of {:.1} mm",
                target,
                dz * 1e3
            )));
        }
        // secant step toward the target once the stiffness is known (never more than dz)
        let step = if up.len() >= 2 {
            let (a, b) = (&up[up.len() - 2], &up[up.len() - 1]);
            let k = (b.force[2] - a.force[2]) / (a.q[2] - b.q[2]).max(1e-9);
            if k > 0.0 {
                ((target - b.force[2]) / k * 1.02).clamp(0.2 * dz, dz)
            } else {
                dz
            }
        } else {
            dz
        };
        z_drv -= step;
        let t_next = r.sim.state.time + 1.0;
        if let Amplitude::Table(tab) = &mut r.sim.model.dirichlet[drv].amplitude {
            tab.push((t_next, z_drv));
        }
        // sub-increments of ≈ 5 mm: a full step as the first increment over-penetrates in the
        // linear predictor and costs a cutback
        let sub = ((step / 0.005).ceil() as usize).max(1);
        let mut subs: Vec<rig::Sample> = Vec::new();
        let res = crate::soil::plate::solve_chunked(&mut r.sim, t_next, sub, tol, |sim| {
            subs.push(info.sample(sim));
            Ok(())
        });
        if let Err(e) = res {
            // past the test load the loading branch may end where Newton stalls (a contact
            // event, see SOIL.md): the fit then covers 0 → the last converged load
            let reached = subs
                .iter()
                .chain(up.iter())
                .map(|s| s.force[2])
                .fold(f64::NEG_INFINITY, f64::max);
            if reached - s0.force[2] >= opts.load {
                let f_last = up.last().unwrap().force[2];
                up.extend(subs.iter().filter(|s| s.force[2] > f_last).cloned());
                let (tn, zn) = (r.sim.state.time, r.sim.state.u[3 * info.driver_node + 2]);
                if let Amplitude::Table(tab) = &mut r.sim.model.dirichlet[drv].amplitude {
                    tab.retain(|p| p.0 <= tn);
                    tab.push((tn, zn));
                }
                stopped = Some(format!(
                    "loading stopped at {:.0} N (target {:.0} N): {e}",
                    reached - s0.force[2],
                    target - s0.force[2]
                ));
                break;
            }
            return Err(stage_error(TEST, &format!("loading, hub step {chunk}"), e));
        }
        // the converged sub-increments (but the last, pushed below)
        subs.pop();
        up.extend(subs);
        let s = info.sample(&r.sim);
        progress(
            opts,
            TEST,
            &format!(
                "hub {:.1} mm: soil reaction {:.0} N, sinkage {:.1} mm, {} Newton iterations, {} cutbacks ({:.1} s)",
                -s.q[2] * 1e3,
                s.force[2],
                s.sinkage * 1e3,
                r.sim.stats.newton_iterations,
                r.sim.stats.cutbacks,
                t0.elapsed().as_secs_f64()
            ),
        );
        up.push(s);
    }
    Ok(Loading { up, chunk, stopped })
}

/// The unloading branch: the driven node back to 0 in `n_down` increments (none when 0).
fn unload(r: &mut SoilRig, drv: usize, n_down: usize, tol: f64) -> Result<Vec<rig::Sample>> {
    const TEST: &str = super::SoilTest::LoadSinkage.name();
    let info = r.info.clone();
    let mut down: Vec<rig::Sample> = Vec::new();
    if n_down > 0 {
        let t_next = r.sim.state.time + 1.0;
        if let Amplitude::Table(tab) = &mut r.sim.model.dirichlet[drv].amplitude {
            tab.push((t_next, 0.0));
        }
        crate::soil::plate::solve_chunked(&mut r.sim, t_next, n_down, tol, |sim| {
            down.push(info.sample(sim));
            Ok(())
        })
        .map_err(|e| stage_error(TEST, "unloading", e))?;
    }
    Ok(down)
}

/// The contact half-length and width at the test load `load` above the tire's weight `w0`,
/// interpolated between the loading samples `up`, into `res.info`.
fn contact_at_load(res: &mut VirtualTestResult, up: &[rig::Sample], w0: f64, load: f64) {
    // contact half-length and width at the test load (interpolated between the hub steps)
    let at = |f: &dyn Fn(&rig::Sample) -> f64| -> Option<f64> {
        up.windows(2)
            .find(|w| w[0].force[2] - w0 <= load && w[1].force[2] - w0 >= load)
            .map(|w| {
                let s = (load - (w[0].force[2] - w0)) / (w[1].force[2] - w[0].force[2]).max(1e-9);
                f(&w[0]) + s * (f(&w[1]) - f(&w[0]))
            })
    };
    if let Some(v) = at(&|s| 0.5 * (s.x_front - s.x_rear)) {
        res.info.push(("contact_half_length_at_load_m".into(), v));
    }
    if let Some(v) = at(&|s| 2.0 * s.y_half) {
        res.info.push(("contact_width_at_load_m".into(), v));
    }
}

/// Load–sinkage test (see the module documentation).
pub fn load_sinkage(
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
    vertical: TireVertical,
) -> Result<VirtualTestResult> {
    const TEST: &str = super::SoilTest::LoadSinkage.name();
    let t0 = std::time::Instant::now();
    let tol = tolerance(opts.fidelity);
    let (t3, spec, mut r, drv) = sinkage_rig(tire, soil, model, opts)?;
    settle(&mut r).map_err(|e| stage_error(TEST, "gravity", e))?;
    let s0 = r.sample();
    progress(
        opts,
        TEST,
        &format!(
            "settled: soil reaction {:.0} N (tire weight), {} equations",
            s0.force[2],
            r.sim.n_equations()
        ),
    );
    let info = r.info.clone();
    let weight = tire.masses.total * rig::G;
    let target = OVERLOAD * opts.load + s0.force[2];
    let dz = travel_step(opts.fidelity);
    let Loading { up, chunk, stopped } = load_to_target(&mut r, drv, &s0, target, opts, t0)?;
    let top = up.last().cloned().unwrap_or_default();
    // (after a stop, the simulation's state is the last converged one: the top sample's)
    // equilibrium of tire + rim at the top: soil reaction = weight + driving spring + hub spring
    let z_now = r.sim.state.u[3 * info.driver_node + 2];
    let applied = weight + Z_STIFFNESS * (top.q[2] - z_now) + top.hub_spring;
    progress(
        opts,
        TEST,
        &format!("loaded to {:.0} N: sinkage {:.1} mm", top.force[2], top.sinkage * 1e3),
    );
    let rut_at_max = info.rut_profile(&r.sim);
    let mut vtk_files: Vec<std::path::PathBuf> = crate::vtest::vtk(opts, &r.sim, "load_sinkage_loaded")?
        .into_iter()
        .collect();
    let n_down = match opts.fidelity {
        Fidelity::Quick => 0,
        Fidelity::Full | Fidelity::Fine => 3,
    };
    let down = unload(&mut r, drv, n_down, tol)?;
    let rut_after = info.rut_profile(&r.sim);
    if n_down > 0 {
        vtk_files.extend(crate::vtest::vtk(opts, &r.sim, "load_sinkage_unloaded")?);
    }
    let stats = RunStats::from_sim(&r.sim, t0.elapsed().as_secs_f64());
    // load (soil reaction above the tire's weight) vs sinkage and vs hub travel
    let w0 = s0.force[2];
    let z0 = s0.sinkage;
    let hz0 = s0.q[2];
    let pts: Vec<(f64, f64)> = up.iter().map(|s| (s.sinkage - z0, s.force[2] - w0)).collect();
    let hub: Vec<(f64, f64)> = up.iter().map(|s| (hz0 - s.q[2], s.force[2] - w0)).collect();
    let (zs, fs): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    let fmax = fs.iter().copied().fold(0.0, f64::max);
    let ksoil = identify::slope(&zs, &fs, f64::NEG_INFINITY, f64::INFINITY)
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: too few load steps for the fit")))?;
    let zmax = zs.iter().copied().fold(0.0, f64::max);
    let at_load = interp_x(&pts, opts.load);
    let ktot_soil = identify::series3(ksoil, vertical.kbz, vertical.kvr);
    let (hx, hf): (Vec<f64>, Vec<f64>) = hub.iter().copied().unzip();
    let ktot_direct = identify::slope(&hx, &hf, f64::NEG_INFINITY, f64::INFINITY).unwrap_or(f64::NAN);
    let mut res = new_result(TEST, &soil.name, opts.load);
    res.values.push((SoilParams::KSOIL.into(), ksoil));
    res.values.push((SoilParams::KTOT_SOIL.into(), ktot_soil));
    if let Some(z) = at_load {
        res.info.push(("sinkage_at_load_m".into(), z));
        res.info.push(("ksoil_secant_at_load_N_per_m".into(), opts.load / z));
    }
    if let Some((kt, _)) = crate::tire::statics::slope_at_load(&pts, opts.load, 0.25 * zmax) {
        res.info.push(("ksoil_tangent_at_load_N_per_m".into(), kt));
    }
    res.info.push(("ktot_soil_direct_N_per_m".into(), ktot_direct));
    res.info.push(("max_sinkage_m".into(), zmax));
    res.info.push(("max_load_N".into(), fmax));
    if n_down > 0 {
        // from the soil surface itself: unloaded, no tire node is in contact to measure it by
        let rut = rut_after.iter().map(|p| -p.1).fold(0.0, f64::max);
        res.info.push(("rut_depth_after_unloading_m".into(), rut));
    }
    res.info.push(("tire_weight_N".into(), w0));
    res.info.push(("kbz_used_N_per_m".into(), vertical.kbz));
    res.info.push(("kvr_used_N_per_m".into(), vertical.kvr));
    res.info
        .push(("contact_half_length_at_max_m".into(), 0.5 * (top.x_front - top.x_rear)));
    res.info.push(("contact_width_at_max_m".into(), 2.0 * top.y_half));
    contact_at_load(&mut res, &up, w0, opts.load);
    // vertical equilibrium of tire + rim at the top: soil reaction (contact forces) vs the
    // applied forces (tire weight, driving spring, hub spring)
    res.info
        .push(("load_balance_residual_N".into(), top.force[2] - applied));
    res.info.push(("load_balance_applied_N".into(), applied));
    res.info.push(("hub_steps".into(), chunk as f64));
    res.curves.push(curve("load-sinkage", "sinkage_m", "fz_N", &pts));
    res.curves
        .push(curve("load vs hub travel", "hub_travel_m", "fz_N", &hub));
    let unload: Vec<(f64, f64)> = down.iter().map(|s| (s.sinkage - z0, s.force[2] - w0)).collect();
    res.curves.push(curve("unloading", "sinkage_m", "fz_N", &unload));
    res.curves.push(curve(
        "rut at the maximum load (centre line)",
        "x_m",
        "surface_dz_m",
        &rut_at_max,
    ));
    res.curves.push(curve(
        "rut after unloading (centre line)",
        "x_m",
        "surface_dz_m",
        &rut_after,
    ));
    res.mesh = stats.mesh_on_tire(opts.fidelity.name(), &t3.stats);
    res.solver = format!(
        "static Newton (line search, cutback), rigid rim displacement-controlled through a {:.0e} N/m spring, gravity in 2 increments, hub lowered in {chunk} steps (≤ {:.1} mm, secant toward the target) until the soil carries {OVERLOAD}×{:.0} N, unloading in {n_down}, tolerance {tol:.0e}; node-to-segment contact (tire nodes on the soil faces), μ = {}",
        Z_STIFFNESS,
        dz * 1e3,
        opts.load,
        t3.contact.friction
    );
    res.notes.push(format!(
        "ksoil = slope of the linear least-squares fit of the soil reaction above the tire's weight vs the deepest sinkage of the soil surface, 0 → {OVERLOAD}× the load; ktot,soil = ksoil ⊕ kbz ⊕ kvr (series3) with kbz = {:.1} kN/m, kvr = {:.0} kN/m from {}",
        vertical.kbz / 1e3,
        vertical.kvr / 1e3,
        vertical.source
    ));
    res.notes.push(super::sinkage::block_note(
        soil,
        model,
        "half model (mid-plane symmetry)",
        &spec.block,
        &stats,
    ));
    if let Some(m) = &stopped {
        res.notes.push(m.clone());
    }
    res.vtk = vtk_files;
    res.wall_time_s = stats.wall_time_s;
    Ok(res)
}

/// The note describing a tire-on-soil run's soil, model and block.
pub fn block_note(soil: &Soil, model: SoilModel, what: &str, block: &BlockSpec, stats: &RunStats) -> String {
    format!(
        "soil {} ({}), {what}, block {:.2}×{:.2}×{:.2} m, h = {:.0} mm graded ×{}; {}",
        soil.name,
        model.name(),
        block.x[1] - block.x[0],
        2.0 * block.half_width,
        block.depth,
        block.h_fine * 1e3,
        block.growth,
        stats.summary()
    )
}

/// x at which the table `(x, y)` (y increasing along it) reaches `y`.
pub fn interp_x(pts: &[(f64, f64)], y: f64) -> Option<f64> {
    pts.windows(2)
        .find(|w| (w[0].1 - y) * (w[1].1 - y) <= 0.0 && w[1].1 != w[0].1)
        .map(|w| w[0].0 + (y - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
}

/// The error of a test's stage: `<test> (<stage>): <cause>`.
pub fn stage_error(test: &str, stage: &str, e: FeError) -> FeError {
    FeError::InvalidModel(format!("{test} ({stage}): {e}"))
}

//! Transient virtual tests (HHT-α): drops of the whole tire and of the tread band (Ctot, cvr →
//! cbz), the sidewall release tests with the tread made rigid (kbθ/cbθ, kby/cby, kbγ/cbγ) and
//! the spindle lateral test on the road (kl, cl). Each returns its response history as a
//! `ring_model::fit::Target` in the channel and on the time axis of the ring model's own test
//! (release at `FitTest::window_start`).

use super::common::{Pressed, Timer, pressed_model, progress, set_loss_frequency, stats, tire3d, vtk};
use super::statics::{band_model, tread_only};
use super::{Curve, FeTire, Fidelity, RoadTest, TestOptions, Tire3d, VirtualTestResult};
use fe_engine::error::FeError;
use fe_engine::model::{Amplitude, Load};
use fe_engine::{DynamicStep, Simulation, SolverOptions, StaticStep};
use ring_model::fit::{FitTest, Target};
use ring_model::identify::{self, FreeVibration};
use ring_model::params::{GRAVITY, RigidParams, TireParams};
use ring_model::virtual_tests::config::{ScenarioConfig, Sidewall as SidewallConfig, Spindle as SpindleConfig};
use std::f64::consts::PI;

/// HHT α of the transients: small numerical damping (≈ −α ωΔt/2 ≈ 0.002 at 30–40 steps per
/// period), enough to damp the unresolved contact chatter.
pub const HHT_ALPHA: f64 = -0.02;

fn steps_per_period(f: Fidelity) -> f64 {
    match f {
        Fidelity::Quick => 16.0,
        Fidelity::Full | Fidelity::Fine => 40.0,
    }
}

/// HHT steps per period of the spindle lateral test's release (and of a stalled lateral ramp
/// finished dynamically).
fn release_steps_per_period(f: Fidelity) -> f64 {
    match f {
        Fidelity::Quick => 16.0,
        Fidelity::Full | Fidelity::Fine => 32.0,
    }
}

/// Newton tolerance of the transients (relative to the largest force): Quick accepts 1e-4,
/// which saves the last iteration or two of most steps (the drop 849 → 765 iterations) and
/// moves the identified values by ≤ 0.06 %, the tilt test's cbγ by −0.27 %.
pub(crate) fn dyn_tolerance(f: Fidelity) -> f64 {
    match f {
        Fidelity::Quick => 1e-4,
        Fidelity::Full | Fidelity::Fine => 1e-6,
    }
}

/// Runs a transient from the current state, recording after every step.
fn transient(
    sim: &mut Simulation,
    t_end: f64,
    dt: f64,
    initial_acceleration: bool,
    fidelity: Fidelity,
    mut rec: impl FnMut(&Simulation),
) -> Result<usize, FeError> {
    let step = DynamicStep {
        t_end,
        dt,
        dt_min: dt * 1e-4,
        alpha: HHT_ALPHA,
        max_iterations: 25,
        tolerance: dyn_tolerance(fidelity),
        initial_acceleration,
    };
    let r = sim.solve_dynamic(&step, |s| {
        rec(s);
        Ok(())
    })?;
    Ok(r.len())
}

/// Finishes a static load ramp whose Newton stalled at `sim`'s last converged state: a
/// transient from rest (HHT-α, Δt = `dt`, the loads following their amplitudes in time) to
/// `dt`/4 before `t_end`, then one static increment to `t_end` (relative tolerance
/// `tolerance`), and the state left at rest (velocities and accelerations zero). Returns the
/// number of HHT steps.
///
/// Why: a static path can meet a *local* singular point, a non-positive pivot where the
/// static Newton stalls whatever the increment (the Full tire's lateral ramp at 84 % of the
/// 5 kN, below); the mass matrix keeps the transient's iteration matrix positive definite there.
/// The last static increment removes the inertial forces again, so the end state is a static
/// equilibrium under the whole load, as an uninterrupted ramp's would be (on a path-dependent,
/// frictional problem: the equilibrium reached along this path).
fn finish_ramp_dynamically(
    sim: &mut Simulation,
    t_end: f64,
    dt: f64,
    tolerance: f64,
    fidelity: Fidelity,
    rec: impl FnMut(&Simulation),
) -> Result<usize, FeError> {
    let n = transient(sim, t_end - 0.25 * dt, dt, false, fidelity, rec)?;
    let t = sim.state.time;
    sim.solve_static(
        &StaticStep {
            t_end,
            tolerance,
            ..StaticStep::increments(t_end - t, 1)
        },
        |_| Ok(()),
    )?;
    let st = &mut sim.state;
    for v in st.v.iter_mut().chain(st.a.iter_mut()) {
        *v = 0.0;
    }
    for q in st.qv.iter_mut().chain(st.qa.iter_mut()) {
        *q = [0.0; 4];
    }
    Ok(n)
}

fn dyn_solver(dt: f64, t: f64, f: f64, fidelity: Fidelity) -> String {
    format!(
        "implicit HHT-α (α = {HHT_ALPHA}, β = (1−α)²/4, γ = ½−α), Δt = {:.3} ms over {:.3} s, Newton tolerance {:.0e}; rubber loss factor as Rayleigh β = η/(2π f) at f = {f:.1} Hz (the test's mode, from its static stiffness and mass)",
        dt * 1e3,
        t,
        dyn_tolerance(fidelity)
    )
}

/// Half-cosine ramp time at which the ring model's smooth ramp reaches `lambda`.
fn ramp_time(lambda: f64, ramp: f64) -> f64 {
    ramp / PI * (1.0 - 2.0 * lambda.clamp(0.0, 1.0)).acos()
}

/// The pre-release part of a target: the static increments placed on the ring model's ramp,
/// then the hold.
fn pre_release(stat: &[(f64, f64)], ramp: f64, hold: f64, dt: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut t, mut x) = (vec![0.0], vec![0.0]);
    for &(lam, v) in stat {
        if lam > 0.0 {
            t.push(ramp_time(lam, ramp));
            x.push(v);
        }
    }
    let xs = stat.last().map(|p| p.1).unwrap_or(0.0);
    let mut tt = ramp + dt;
    while tt < ramp + hold - 1e-9 {
        t.push(tt);
        x.push(xs);
        tt += dt.max(hold / 50.0);
    }
    (t, x)
}

fn fv_info(r: &mut VirtualTestResult, prefix: &str, fv: &FreeVibration) {
    r.info.push((format!("{prefix}_xi"), fv.xi));
    r.info.push((format!("{prefix}_frequency_Hz"), fv.frequency_hz()));
    r.info.push((format!("{prefix}_omega_n_rad_per_s"), fv.omega_n));
    r.info.push((format!("{prefix}_log_decrement"), fv.delta));
}

// ------------------------------------------------------------------------------ tread drop

/// Tread drop: the tread band (its inner surface rigid, the band's whole-ring mass `mtread` on
/// the backing) touching the road; the test load and gravity applied at t = 0 (the thesis's
/// tread drop "from touching"); free vibration; `cvr = 2 ξ √(kvr mtread)` with kvr from the
/// tread-only static test (run first).
pub fn tread_drop(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = RoadTest::TreadDrop.name();
    let timer = Timer::start();
    let stat = tread_only(
        tire,
        &TestOptions {
            out_dir: None,
            ..opts.clone()
        },
    )?;
    let kvr = stat.value(TireParams::KVR).unwrap_or(f64::NAN);
    let band = band_model(tire)?;
    let mut m = band.model.clone();
    m.mesh.node_sets.insert("backing".into(), band.backing.clone());
    let body = m.rigid_body("backing", "backing", [0.0; 3], [false, false, true], None)?;
    let extra = band.mass_full - band.mass_sector;
    m.rigid_bodies[body].mass = extra;
    m.loads.push(Load::RigidBody {
        body,
        force: [0.0, 0.0, -opts.load - extra * GRAVITY, 0.0],
        amplitude: Amplitude::Constant,
    });
    m.loads.push(Load::Gravity {
        acceleration: [0.0, 0.0, -GRAVITY],
        amplitude: Amplitude::Constant,
    });
    let law = fe_engine::contact::ContactLaw {
        penalty_normal: tire.desc.contact.penalty_normal,
        penalty_tangent: tire.desc.contact.penalty_tangent,
        friction: tire.desc.contact.friction,
    };
    let road = fe_engine::contact::RigidSurface::Plane {
        point: [0.0, 0.0, band.bottom_z],
        normal: [0.0, 0.0, 1.0],
        velocity: [0.0; 3],
    };
    m.contact_rigid("road", "tread_surface", road, law)?;
    let mass = band.mass_full;
    let f_est = (kvr / mass).sqrt() / (2.0 * PI);
    set_loss_frequency(&mut m, &tire.desc, f_est);
    let mut sim = Simulation::new(m, SolverOptions::default())?;
    let dt = opts.dt.unwrap_or(1.0 / (f_est * steps_per_period(opts.fidelity)));
    let t_end = 3.2 / f_est;
    let r0 = -band.bottom_z;
    let (mut t, mut z, mut fz) = (vec![0.0], vec![r0], vec![0.0]);
    let n = transient(&mut sim, t_end, dt, true, opts.fidelity, |s| {
        t.push(s.state.time);
        z.push(r0 + s.state.q[body][2]);
        fz.push(s.contact_force(0)[2]);
    })?;
    progress(
        opts,
        TEST,
        &format!("{n} steps, {} Newton iterations", sim.stats.newton_iterations),
    );
    // static equilibrium under load + weight from the static curve
    let hist = stat
        .curves
        .first()
        .map(|c| c.x.iter().copied().zip(c.y.iter().copied()).collect::<Vec<_>>())
        .unwrap_or_default();
    let w = opts.load + mass * GRAVITY;
    let d_eq = hist
        .windows(2)
        .find(|p| p[0].1 <= w && p[1].1 >= w)
        .map(|p| p[0].0 + (w - p[0].1) / (p[1].1 - p[0].1) * (p[1].0 - p[0].0))
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: the static curve does not bracket {w:.0} N")))?;
    let z_eq = r0 - d_eq;
    let comp: Vec<f64> = z.iter().map(|zz| z_eq - zz).collect();
    let fv = identify::free_vibration(&t, &comp, 0.0, 0.0)
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: fewer than two peaks of the tread's bounce")))?;
    let cvr = identify::damping_from_ratio(fv.xi, kvr, mass);
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push((TireParams::KVR.into(), kvr));
    r.values.push((TireParams::CVR.into(), cvr));
    r.values.push((TireParams::MTREAD.into(), mass));
    r.thesis_method.push((TireParams::CVR.into(), cvr));
    fv_info(&mut r, "tread", &fv);
    r.info.push(("xi_tread".into(), fv.xi));
    r.info.push(("static_deflection_m".into(), d_eq));
    r.targets.push(Target {
        test: FitTest::TreadDrop,
        surface: "rigid_road".into(),
        time: t.clone(),
        value: z.clone(),
    });
    r.curves.push(Curve::new(
        "tread drop: deflection",
        "time_s",
        "deflection_m",
        t.clone(),
        z.iter().map(|v| r0 - v).collect(),
    ));
    r.curves
        .push(Curve::new("tread drop: contact force", "time_s", "fz_N", t, fz));
    if let Some(f) = vtk(opts, &sim, "tread_drop_end")? {
        r.vtk.push(f);
    }
    r.mesh = band.stats.clone();
    r.mesh.equations = sim.n_equations();
    r.solver = dyn_solver(dt, t_end, f_est, opts.fidelity);
    r.notes.push(format!("cvr = 2 ξtread sqrt(kvr mtread) (ring_model::identify::damping_from_ratio), ξ from the first two compression peaks about the static equilibrium ({:.3} mm)", d_eq * 1e3));
    r.notes.push(format!(
        "the band is a ±20° sector; the rest of the ring's mass ({extra:.2} kg) moves with the rigid backing"
    ));
    r.wall_time_s = timer.secs();
    Ok(r)
}

// ------------------------------------------------------------------------------ whole-tire drop

/// Drop test: the whole tire (rim a rigid body of mass `ma`, free vertically) 20 mm above the
/// road, the test load on the rim and gravity from t = 0, bounce; ξtot from the first two
/// compression peaks after impact; `Ctot = 2 ξ √(ktot mtot)` with ktot the tangent stiffness of
/// the static equilibrium under the same loads; `cbz = cbx = 1/(1/Ctot − 1/cvr)` with cvr of the
/// tread drop (run inside).
pub fn drop_test(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = RoadTest::Drop.name();
    let timer = Timer::start();
    let cfg = ScenarioConfig::default();
    let height = cfg.drop.height;
    let tread = tread_drop(
        tire,
        &TestOptions {
            out_dir: None,
            ..opts.clone()
        },
    )?;
    let cvr = tread.value(TireParams::CVR).unwrap_or(f64::NAN);
    let t3 = tire3d(tire, 0.0)?;
    let (ma, mb) = (tire.desc.rim_mass, tire.masses.total);
    let mtot = ma + mb;
    // static equilibrium under load + tire weight (the contact carries both), tangent stiffness
    let w = opts.load + mb * GRAVITY;
    let mut p: Pressed = pressed_model(&t3, t3.road_plane(0.0), |_| Ok(()))?;
    p.press_to_load(w, super::common::deflection_step(opts) * 2.0, 1e-4, 1e-7)?;
    let (d_eq, f_eq) = (p.delta, p.fz);
    p.stage(d_eq + 0.001, 1e-7)?;
    let ktot = (p.fz - f_eq) / 0.001;
    progress(
        opts,
        TEST,
        &format!(
            "static: deflection {:.2} mm at {:.0} N, tangent {:.0} N/m",
            d_eq * 1e3,
            f_eq,
            ktot
        ),
    );
    let mut m = t3.model.clone();
    let body = t3.rigid_rim_in(&mut m, [false, false, true], ma)?;
    m.loads.push(Load::RigidBody {
        body,
        force: [0.0, 0.0, -opts.load, 0.0],
        amplitude: Amplitude::Constant,
    });
    m.loads.push(Load::Gravity {
        acceleration: [0.0, 0.0, -GRAVITY],
        amplitude: Amplitude::Constant,
    });
    m.contact_rigid("road", &t3.sets.tread_surface, t3.road_plane(height), t3.contact_law())?;
    let f_est = (ktot / mtot).sqrt() / (2.0 * PI);
    set_loss_frequency(&mut m, &tire.desc, f_est);
    let mut sim = Simulation::new(m, SolverOptions::default())?;
    sim.state.u = t3.u0.clone();
    let dt = opts.dt.unwrap_or(match opts.fidelity {
        Fidelity::Quick => 3e-3,
        Fidelity::Full | Fidelity::Fine => 1e-3,
    });
    let t_fall = (2.0 * height / (opts.load / mtot + GRAVITY)).sqrt();
    let t_end = t_fall + 2.6 / f_est;
    let z0 = t3.r0 + height;
    let (mut t, mut z, mut fz) = (vec![0.0], vec![z0], vec![0.0]);
    let mut vtk_files = Vec::new();
    let n = transient(&mut sim, t_end, dt, true, opts.fidelity, |s| {
        t.push(s.state.time);
        z.push(z0 + s.state.q[body][2]);
        fz.push(s.contact_force(0)[2]);
    })?;
    progress(
        opts,
        TEST,
        &format!(
            "{n} steps, {} Newton iterations, {} cutbacks",
            sim.stats.newton_iterations, sim.stats.cutbacks
        ),
    );
    if let Some(f) = vtk(opts, &sim, "drop_end")? {
        vtk_files.push(f);
    }
    let z_eq = t3.r0 - d_eq;
    let t_contact = t
        .iter()
        .zip(&fz)
        .find(|(_, f)| **f > 0.0)
        .map(|(tt, _)| *tt)
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: the tire never touched the road")))?;
    let comp: Vec<f64> = z.iter().map(|zz| z_eq - zz).collect();
    let fv = identify::free_vibration(&t, &comp, 0.0, t_contact)
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: fewer than two peaks after impact")))?;
    let ctot = identify::damping_from_ratio(fv.xi, ktot, mtot);
    let cbz = identify::series_remainder(ctot, cvr);
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push((RigidParams::CTOT.into(), ctot));
    r.values.push((TireParams::CBZ.into(), cbz));
    r.values.push((TireParams::CBX.into(), cbz));
    r.values.push((TireParams::CVR.into(), cvr));
    r.values
        .push((TireParams::KVR.into(), tread.value(TireParams::KVR).unwrap_or(f64::NAN)));
    r.values.push((
        TireParams::MTREAD.into(),
        tread.value(TireParams::MTREAD).unwrap_or(f64::NAN),
    ));
    r.thesis_method.push((RigidParams::CTOT.into(), ctot));
    r.thesis_method.push((TireParams::CBZ.into(), cbz));
    r.thesis_method.push((TireParams::CVR.into(), cvr));
    fv_info(&mut r, "bounce", &fv);
    r.info.push(("xi_tot".into(), fv.xi));
    r.info.push(("ktot_tangent_in_drop_N_per_m".into(), ktot));
    r.info.push(("static_deflection_m".into(), d_eq));
    r.info.extend(
        tread
            .info
            .iter()
            .filter(|(k, _)| k.starts_with("tread_") || k == "xi_tread")
            .cloned(),
    );
    r.targets.push(Target {
        test: FitTest::Drop,
        surface: "rigid_road".into(),
        time: t.clone(),
        value: z.clone(),
    });
    r.targets.extend(tread.targets.iter().cloned());
    r.curves.push(Curve::new(
        "drop: hub height",
        "time_s",
        "rim_z_m",
        t.clone(),
        z.clone(),
    ));
    r.curves
        .push(Curve::new("drop: contact force", "time_s", "fz_N", t, fz));
    r.curves.extend(tread.curves.iter().cloned());
    r.vtk = vtk_files;
    r.mesh = stats(&t3, &sim);
    r.solver = dyn_solver(dt, t_end, f_est, opts.fidelity);
    if ctot >= cvr {
        r.notes.push(format!(
            "Ctot ({ctot:.1} N s/m) ≥ cvr ({cvr:.1} N s/m): the series remainder cbz is undefined (NaN)"
        ));
    }
    r.notes.push(format!(
        "Ctot = 2 ξtot sqrt(ktot mtot), mtot = ma + mb = {mtot:.2} kg (ma from the tire file), ktot the tangent at the static equilibrium under load and weight; cbz = series_remainder(Ctot, cvr) (ring_model::identify)"
    ));
    r.wall_time_s = timer.secs();
    Ok(r)
}

// ------------------------------------------------------------------------------ sidewall tests

#[derive(Clone, Copy, PartialEq)]
enum Sidewall {
    Rotation,
    Lateral,
    Tilt,
}

/// A sidewall test's identity and loading: its name, fit test and keys, the crown body's
/// freedom (translations, rotation axis), the loaded coordinate of the body, the load and the
/// inertia of the released mode.
struct SidewallCase {
    test: &'static str,
    fit: FitTest,
    kkey: &'static str,
    ckey: &'static str,
    free: [bool; 3],
    axis: Option<[f64; 3]>,
    k_idx: usize,
    load_g: f64,
    inertia: f64,
}

impl SidewallCase {
    /// Rotation: the moment F R0 about the axle (F the configured force or the test load), the
    /// crown's Iby; lateral: the lateral force, the whole tire's mass; tilt: two opposite forces
    /// at ±R0 about the x axis, the crown's Ibx.
    fn new(which: Sidewall, tire: &FeTire, opts: &TestOptions, cfg: &SidewallConfig, r0: f64) -> Self {
        let (test, fit, kkey, ckey) = match which {
            Sidewall::Rotation => (
                RoadTest::Rotation.name(),
                FitTest::Rotation,
                TireParams::KBTHETA,
                TireParams::CBTHETA,
            ),
            Sidewall::Lateral => (
                RoadTest::Lateral.name(),
                FitTest::Lateral,
                TireParams::KBY,
                TireParams::CBY,
            ),
            Sidewall::Tilt => (
                RoadTest::Tilt.name(),
                FitTest::Tilt,
                TireParams::KBGAMMA,
                TireParams::CBGAMMA,
            ),
        };
        let (free, axis, k_idx, load_g, inertia) = match which {
            Sidewall::Rotation => {
                let f = if cfg.rotation_force > 0.0 {
                    cfg.rotation_force
                } else {
                    opts.load
                };
                ([false; 3], Some([0.0, 1.0, 0.0]), 3usize, f * r0, tire.masses.crown_iby)
            }
            Sidewall::Lateral => ([false, true, false], None, 1usize, cfg.lateral_force, tire.masses.total),
            Sidewall::Tilt => (
                [false; 3],
                Some([1.0, 0.0, 0.0]),
                3usize,
                2.0 * cfg.tilt_force * r0,
                tire.masses.crown_ibx,
            ),
        };
        SidewallCase {
            test,
            fit,
            kkey,
            ckey,
            free,
            axis,
            k_idx,
            load_g,
            inertia,
        }
    }
}

/// A sidewall test after its static ramp: the simulation, the crown body, the static history
/// (time, response) and the number of increments.
struct SidewallStatic {
    sim: Simulation,
    body: usize,
    stat: Vec<(f64, f64)>,
    nstat: usize,
}

/// The static ramp of a sidewall test: rim fixed, every crown node one rigid body free only in
/// the case's motion, the load ramped to t = 1 (released just after) in 4 (Quick) or 6 (Full)
/// increments.
fn sidewall_static(t3: &Tire3d, case: &SidewallCase, opts: &TestOptions) -> Result<SidewallStatic, FeError> {
    let k_idx = case.k_idx;
    let mut m = t3.model.clone();
    m.fix("rim", &[0, 1, 2])?;
    let body = m.rigid_body("tread", &t3.sets.crown, t3.sets.hub, case.free, case.axis)?;
    let mut force = [0.0; 4];
    force[k_idx] = case.load_g;
    // static ramp to t = 1, released just after
    m.loads.push(Load::RigidBody {
        body,
        force,
        amplitude: Amplitude::Table(vec![(0.0, 0.0), (1.0, 1.0), (1.0 + 1e-9, 0.0)]),
    });
    let mut sim = Simulation::new(m, SolverOptions::default())?;
    sim.state.u = t3.u0.clone();
    let mut stat = vec![(0.0, 0.0)];
    let nstat = match opts.fidelity {
        Fidelity::Quick => 4,
        Fidelity::Full | Fidelity::Fine => 6,
    };
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-8,
            ..StaticStep::increments(1.0, nstat)
        },
        |s| {
            stat.push((s.state.time, s.state.q[body][k_idx]));
            Ok(())
        },
    )?;
    Ok(SidewallStatic { sim, body, stat, nstat })
}

fn sidewall(tire: &FeTire, opts: &TestOptions, which: Sidewall) -> Result<VirtualTestResult, FeError> {
    let timer = Timer::start();
    let cfg = ScenarioConfig::default().sidewall;
    let t3 = tire3d(tire, 0.0)?;
    let r0 = t3.r0;
    let case = SidewallCase::new(which, tire, opts, &cfg, r0);
    let (test, fit, kkey, ckey, k_idx, load_g, inertia) = (
        case.test,
        case.fit,
        case.kkey,
        case.ckey,
        case.k_idx,
        case.load_g,
        case.inertia,
    );
    let SidewallStatic {
        mut sim,
        body,
        stat,
        nstat,
    } = sidewall_static(&t3, &case, opts)?;
    let x_ss = sim.state.q[body][k_idx];
    let k = load_g / x_ss;
    progress(
        opts,
        test,
        &format!("static: {kkey} = {k:.1} ({x_ss:.5} at {load_g:.1})"),
    );
    let mut vtk_files = Vec::new();
    if let Some(f) = vtk(opts, &sim, &format!("{test}_static"))? {
        vtk_files.push(f);
    }
    // free vibration after release; rubber damping at the frequency of the released mode
    let f_est = (k / inertia).sqrt() / (2.0 * PI);
    set_loss_frequency(&mut sim.model, &tire.desc, f_est);
    let dt = opts.dt.unwrap_or(1.0 / (f_est * steps_per_period(opts.fidelity)));
    let t_free = 2.6 / f_est;
    let (mut td, mut xd) = (vec![1.0], vec![x_ss]);
    let n = transient(&mut sim, 1.0 + t_free, dt, false, opts.fidelity, |s| {
        td.push(s.state.time);
        xd.push(s.state.q[body][k_idx]);
    })?;
    progress(
        opts,
        test,
        &format!("released: {n} steps, {} Newton iterations", sim.stats.newton_iterations),
    );
    let fv = identify::free_vibration(&td, &xd, 0.0, 1.0)
        .ok_or_else(|| FeError::InvalidModel(format!("{test}: fewer than two peaks after release")))?;
    let c = fv.damping(inertia);
    // dynamic stiffness from the free vibration, for the static/dynamic consistency check
    let k_dyn = fv.omega_n * fv.omega_n * inertia;
    let mut r = VirtualTestResult::new(test, "rigid_road", opts.load);
    r.values.push((kkey.into(), k));
    r.values.push((ckey.into(), c));
    r.thesis_method.push((ckey.into(), c));
    fv_info(&mut r, test, &fv);
    r.info.push((format!("{test}_static_response"), x_ss));
    r.info.push((format!("{test}_inertia_used"), inertia));
    r.info.push((format!("{test}_omega2_inertia"), k_dyn));
    // target on the ring model's time axis: ramp, hold, release at ramp + hold
    let t_rel = cfg.ramp + cfg.hold;
    let (mut tt, mut xx) = pre_release(&stat, cfg.ramp, cfg.hold, dt);
    for (a, b) in td.iter().zip(&xd) {
        tt.push(t_rel + (a - 1.0));
        xx.push(*b);
    }
    r.targets.push(Target {
        test: fit,
        surface: "rigid_road".into(),
        time: tt.clone(),
        value: xx.clone(),
    });
    r.curves.push(Curve::new(
        &format!("{test}: response"),
        "time_s",
        fit.channel(),
        tt,
        xx,
    ));
    let (sx, sy): (Vec<f64>, Vec<f64>) = stat.iter().map(|(l, x)| (*x, l * load_g)).unzip();
    r.curves.push(Curve::new(
        &format!("{test}: static load-response"),
        fit.channel(),
        if k_idx == 3 { "moment_Nm" } else { "force_N" },
        sx,
        sy,
    ));
    r.vtk = vtk_files;
    r.mesh = stats(&t3, &sim);
    r.solver = format!(
        "static Newton in {nstat} increments, then {}",
        dyn_solver(dt, t_free, f_est, opts.fidelity)
    );
    let what = match which {
        Sidewall::Rotation => format!(
            "moment F R0 = {:.0} N × {r0:.4} m about the axle; Cc = 2 Iby ωn with the crown's Iby",
            load_g / r0
        ),
        Sidewall::Lateral => format!(
            "{:.0} N laterally on the tread; Cc = 2 mb ωn with the whole tire's mass (the thesis's)",
            load_g
        ),
        Sidewall::Tilt => format!(
            "moment 2 × {:.0} N × {r0:.4} m about the x axis; Cc = 2 Ibx ωn with the crown's Ibx",
            cfg.tilt_force
        ),
    };
    r.notes.push(format!("rim fixed, every crown node (belts, undertread, tread, shoulders) one rigid body free only in this motion; {what}"));
    r.notes.push(format!(
        "static {kkey} = {k:.1}; ω² × inertia = {k_dyn:.1} (the sidewall's own mass moves too)"
    ));
    r.wall_time_s = timer.secs();
    Ok(r)
}

/// Rotation test: rim fixed, tread rigid and free only to rotate; the test load as a tangential
/// force at R0 (moment F R0); `kbθ = F R0 / θss`; release → `cbθ` (Cc = 2 Iby ωn).
pub fn rotation(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    sidewall(tire, opts, Sidewall::Rotation)
}

/// Lateral test: rim fixed, tread rigid and free only laterally; 2 × 15 kN; `kby = F / y_ss`;
/// release → `cby` (Cc = 2 mb ωn).
pub fn lateral(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    sidewall(tire, opts, Sidewall::Lateral)
}

/// Tilt test: rim fixed, tread rigid and free only to tilt about the x axis; opposite 15 kN at
/// ±R0; `kbγ = M / γss`; release → `cbγ` (Cc = 2 Ibx ωn).
pub fn tilt(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    sidewall(tire, opts, Sidewall::Tilt)
}

// ------------------------------------------------------------------------------ spindle lateral

/// The spindle lateral test's model: the tire pressed to the wheel load `w` on the road, then
/// its rim a rigid body of mass `ma` free laterally and vertically under the vertical load
/// (constant), the lateral force (ramped over t 1 → 2, released after 2) and gravity, the
/// pressed state as the start.
fn spindle_model(
    t3: &Tire3d,
    opts: &TestOptions,
    cfg: &SpindleConfig,
    ma: f64,
    w: f64,
) -> Result<(Simulation, usize), FeError> {
    const TEST: &str = RoadTest::SpindleLateral.name();
    let mut p = pressed_model(t3, t3.road_plane(0.0), |_| Ok(()))?;
    p.press_to_load(w, super::common::deflection_step(opts) * 2.0, 2e-4, 1e-7)?;
    progress(
        opts,
        TEST,
        &format!("pressed: {:.2} mm at {:.0} N", p.delta * 1e3, p.fz),
    );
    let mut m = t3.model.clone();
    let body = t3.rigid_rim_in(&mut m, [false, true, true], ma)?;
    // stage 1 (t 0 → 1): switch to load control; stage 2 (1 → 2): lateral ramp; release after 2
    m.loads.push(Load::RigidBody {
        body,
        force: [0.0, 0.0, -opts.load, 0.0],
        amplitude: Amplitude::Constant,
    });
    m.loads.push(Load::RigidBody {
        body,
        force: [0.0, cfg.force, 0.0, 0.0],
        amplitude: Amplitude::Table(vec![(0.0, 0.0), (1.0, 0.0), (2.0, 1.0), (2.0 + 1e-9, 0.0)]),
    });
    m.loads.push(Load::Gravity {
        acceleration: [0.0, 0.0, -GRAVITY],
        amplitude: Amplitude::Constant,
    });
    m.contact_rigid("road", &t3.sets.tread_surface, t3.road_plane(0.0), t3.contact_law())?;
    let mut sim = Simulation::new(m, SolverOptions::default())?;
    sim.state.u = p.sim.state.u.clone();
    sim.state.q[body] = [0.0, 0.0, -p.delta, 0.0];
    drop(p);
    Ok((sim, body))
}

/// The spindle lateral test after its static lateral ramp: the rim's lateral position under the
/// vertical load alone, the ramp's history (force fraction, lateral displacement), its
/// increments and, when the ramp stalled and was finished dynamically, the stalled fraction,
/// the transient's steps and the cause.
struct SpindleRamp {
    y0: f64,
    stat: Vec<(f64, f64)>,
    nstat: usize,
    bridged: Option<(f64, usize, String)>,
}

/// The switch to load control (t 0 → 1) and the static lateral ramp (1 → 2) in 3 (Quick) or 5
/// (Full) increments; a stalled ramp is finished dynamically.
fn spindle_ramp(
    sim: &mut Simulation,
    body: usize,
    opts: &TestOptions,
    cfg: &SpindleConfig,
    mtot: f64,
) -> Result<SpindleRamp, FeError> {
    const TEST: &str = RoadTest::SpindleLateral.name();
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-7,
            ..StaticStep::increments(1.0, 1)
        },
        |_| Ok(()),
    )?;
    let y0 = sim.state.q[body][1];
    let mut stat = vec![(0.0, 0.0)];
    let nstat = match opts.fidelity {
        Fidelity::Quick => 3,
        Fidelity::Full | Fidelity::Fine => 5,
    };
    const RAMP_TOLERANCE: f64 = 1e-7;
    let ramp = sim.solve_static(
        &StaticStep {
            t_end: 2.0,
            tolerance: RAMP_TOLERANCE,
            ..StaticStep::increments(1.0, nstat)
        },
        |s| {
            stat.push((s.state.time - 1.0, s.state.q[body][1] - y0));
            Ok(())
        },
    );
    // a stalled ramp is finished dynamically (`finish_ramp_dynamically`: the Full mesh's local
    // singular point), at the release's step for the secant's frequency
    let mut bridged = None;
    if let Err(e) = ramp {
        if !matches!(e, FeError::NonConvergence { .. }) {
            return Err(e);
        }
        let (lam, y) = (sim.state.time - 1.0, sim.state.q[body][1] - y0);
        if !(lam > 0.0 && y > 0.0) {
            return Err(e);
        }
        let f_sec = (lam * cfg.force / y / mtot).sqrt() / (2.0 * PI);
        let dt = 1.0 / (f_sec * release_steps_per_period(opts.fidelity));
        progress(
            opts,
            TEST,
            &format!(
                "static lateral ramp stalled at {:.1} % of the force ({e}); the rest of the ramp as a transient (Δt {:.2} ms), then static at the whole force",
                100.0 * lam,
                dt * 1e3
            ),
        );
        let n = finish_ramp_dynamically(sim, 2.0, dt, RAMP_TOLERANCE, opts.fidelity, |_| ())?;
        stat.push((1.0, sim.state.q[body][1] - y0));
        bridged = Some((lam, n, e.to_string()));
    }
    Ok(SpindleRamp {
        y0,
        stat,
        nstat,
        bridged,
    })
}

/// Spindle lateral test on the rigid road: the tire loaded to the test load (rim a rigid body of
/// mass `ma`, free laterally and vertically, upright), 5 kN lateral at the spindle, released;
/// `kl = F / y_ss`, `cl` = log decrement with mtot (the thesis's).
pub fn spindle_lateral(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = RoadTest::SpindleLateral.name();
    let timer = Timer::start();
    let cfg = ScenarioConfig::default().spindle;
    let t3 = tire3d(tire, 0.0)?;
    let (ma, mb) = (tire.desc.rim_mass, tire.masses.total);
    let mtot = ma + mb;
    let w = opts.load + mb * GRAVITY;
    let (mut sim, body) = spindle_model(&t3, opts, &cfg, ma, w)?;
    let SpindleRamp {
        y0,
        stat,
        nstat,
        bridged,
    } = spindle_ramp(&mut sim, body, opts, &cfg, mtot)?;
    let y_ss = sim.state.q[body][1] - y0;
    let kl = cfg.force / y_ss;
    progress(
        opts,
        TEST,
        &format!("static: y_ss {:.3} mm, kl {:.0} N/m", y_ss * 1e3, kl),
    );
    let mut vtk_files = Vec::new();
    if let Some(f) = vtk(opts, &sim, "spindle_lateral_static")? {
        vtk_files.push(f);
    }
    let f_est = (kl / mtot).sqrt() / (2.0 * PI);
    set_loss_frequency(&mut sim.model, &tire.desc, f_est);
    let dt = opts
        .dt
        .unwrap_or(1.0 / (f_est * release_steps_per_period(opts.fidelity)));
    // the free vibration: two peaks need 2.6 periods, at Quick too: the model-based fit of the
    // lateral split (ring_model::fit) needs the record beyond the first two troughs (with 1.7
    // periods the ring's two-mode response could trade its frequency 5 % away from the tire's)
    let t_free = 2.6 / f_est;
    let (mut td, mut yd) = (vec![2.0], vec![y_ss]);
    let n = transient(&mut sim, 2.0 + t_free, dt, false, opts.fidelity, |s| {
        td.push(s.state.time);
        yd.push(s.state.q[body][1] - y0);
    })?;
    progress(
        opts,
        TEST,
        &format!(
            "released: {n} steps, {} Newton iterations, {} cutbacks",
            sim.stats.newton_iterations, sim.stats.cutbacks
        ),
    );
    let fv = identify::free_vibration(&td, &yd, 0.0, 2.0)
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: fewer than two peaks after release")))?;
    let cl = fv.damping(mtot);
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push((RigidParams::KL.into(), kl));
    r.values.push((RigidParams::CL.into(), cl));
    r.thesis_method.push((RigidParams::CL.into(), cl));
    fv_info(&mut r, "spindle", &fv);
    r.info.push(("spindle_static_y_m".into(), y_ss));
    // the residual offset after the free vibration (friction hysteresis in the patch)
    let tail = yd.len().saturating_sub(yd.len() / 5);
    let mean_tail = yd[tail..].iter().sum::<f64>() / (yd.len() - tail).max(1) as f64;
    r.info.push(("spindle_tail_mean_y_m".into(), mean_tail));
    let t_rel = cfg.ramp + cfg.hold;
    let (mut tt, mut yy) = pre_release(&stat, cfg.ramp, cfg.hold, dt);
    for (a, b) in td.iter().zip(&yd) {
        tt.push(t_rel + (a - 2.0));
        yy.push(*b);
    }
    r.targets.push(Target {
        test: FitTest::SpindleLateral,
        surface: "rigid_road".into(),
        time: tt.clone(),
        value: yy.clone(),
    });
    r.curves.push(Curve::new(
        "spindle lateral: rim lateral displacement",
        "time_s",
        "rim_y_m",
        tt,
        yy,
    ));
    if let Some(f) = vtk(opts, &sim, "spindle_lateral_end")? {
        vtk_files.push(f);
    }
    r.vtk = vtk_files;
    r.mesh = stats(&t3, &sim);
    r.solver = format!(
        "static Newton ({nstat} lateral increments, load-controlled rim), then {}",
        dyn_solver(dt, t_free, f_est, opts.fidelity)
    );
    r.notes.push(format!("rim: rigid body of mass ma = {ma} kg free in y and z, upright; vertical load {:.0} N and gravity; friction 0.8 on the road; cl = ξ 2 mtot ωn, mtot = {mtot:.2} kg", opts.load));
    if let Some((lam, n, why)) = bridged {
        r.notes.push(format!("the static lateral ramp stalled at {:.1} % of the force ({why}); the rest of the ramp ran as a transient from rest ({n} HHT steps), then one static increment at the whole force, so y_ss is a static equilibrium", 100.0 * lam));
        r.info
            .push(("lateral_ramp_finished_dynamically_from_fraction".into(), lam));
    }
    r.wall_time_s = timer.secs();
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fe_engine::material::{LinearElastic, SolidMaterial};
    use fe_engine::mesh::{Mesh, linspace};
    use fe_engine::model::{Model, Section};

    /// A ramp finished dynamically from half its load ends in the static equilibrium of the
    /// whole load (the same displacements as the static ramp, to its tolerance), at rest,
    /// although the transient's state before the last static increment is not one.
    #[test]
    fn a_ramp_finished_dynamically_ends_in_the_static_equilibrium() {
        let build = || {
            let mesh = Mesh::hex_grid(
                &linspace(0.0, 0.1, 2),
                &linspace(0.0, 0.1, 2),
                &linspace(0.0, 0.3, 4),
                "block",
            );
            let mut m = Model::new(mesh);
            m.add_section(Section::solid(
                "block",
                SolidMaterial::LinearElastic(LinearElastic {
                    young: 1e6,
                    poisson: 0.3,
                    density: 1000.0,
                }),
            ));
            m.fix("zmin", &[0, 1, 2]).unwrap();
            let top = m.mesh.node_set("zmax").unwrap().to_vec();
            // a shear and a compression growing with the (pseudo-)time
            m.loads.push(Load::Nodal {
                nodes: top,
                force: [2.0, 0.0, -3.0],
                amplitude: Amplitude::Table(vec![(0.0, 0.0), (1.0, 1.0)]),
            });
            Simulation::new(m, SolverOptions::default()).unwrap()
        };
        let tol = 1e-10;
        let mut direct = build();
        direct
            .solve_static(
                &StaticStep {
                    tolerance: tol,
                    ..StaticStep::increments(1.0, 4)
                },
                |_| Ok(()),
            )
            .unwrap();
        let mut bridged = build();
        bridged
            .solve_static(
                &StaticStep {
                    tolerance: tol,
                    ..StaticStep::increments(0.5, 2)
                },
                |_| Ok(()),
            )
            .unwrap();
        let mut moving = 0.0f64;
        let n = finish_ramp_dynamically(&mut bridged, 1.0, 0.02, tol, Fidelity::Quick, |s| {
            moving = moving.max(s.state.v.iter().fold(0.0f64, |m, v| m.max(v.abs())))
        })
        .unwrap();
        assert!(
            n >= 20 && moving > 1e-3,
            "{n} steps, largest speed {moving:.2e} m/s: the transient did not run"
        );
        let scale = direct.state.u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 1e-3, "{scale}");
        let err = direct
            .state
            .u
            .iter()
            .zip(&bridged.state.u)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err < 1e-6 * scale, "{err:.3e} of {scale:.3e}");
        assert!((bridged.state.time - 1.0).abs() < 1e-12, "{}", bridged.state.time);
        assert!(bridged.state.v.iter().chain(&bridged.state.a).all(|v| *v == 0.0));
    }
}

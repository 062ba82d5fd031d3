//! Rolling virtual tests on a rigid surface by steady-state transport (the route of Abaqus's
//! *STEADY STATE TRANSPORT): the tire is pressed to the test load (displacement-controlled rim,
//! which then keeps its height); in the axle frame the rolling tire's deformation is stationary,
//! so the mesh stays put and the material flows through it along the hoop streamlines at the
//! spin Ω while the surface moves under it (a drum spinning, or the road translating at the
//! slip angle). The rate-independent elastic tire then has the static equilibrium of its
//! current shape; only the friction has history, which runs along the streamlines
//! ([`fe_engine::contact::SteadyTransport`]). One Newton solve gives the steady force at a slip,
//! with no roll to reach it and no extrapolation: the steady value is what is solved for.
//! The slip is imposed by the ratio of spin to surface speed; the free rolling point (Fx = 0)
//! gives the effective rolling radius.
//!
//! Quasi-static: no inertia (centrifugal, Coriolis), no rate effects, no hysteresis — so no
//! rolling resistance: `fr` is not identified here (it needs viscoelastic dissipation).

use super::Fidelity;
use super::common::{Pressed, Timer, pressed_model, progress, vtk};
use super::{Curve, FeTire, RoadTest, TestOptions, Tire3d, Tire3dOptions, VirtualTestResult};
use fe_engine::contact::{RigidSurface, SteadyTransport};
use fe_engine::error::FeError;
use fe_engine::model::{Amplitude, PrescribedMotion};
use fe_engine::{Simulation, SolverOptions, StaticStep};
use nalgebra::Vector3;
use rayon::prelude::*;
use ring_model::identify;
use ring_model::params::RigidParams;
use ring_model::virtual_tests::config::ScenarioConfig;
use std::sync::Arc;

/// The surface a case rolls on.
#[derive(Clone, Debug)]
enum Surface {
    /// The road plane moving with `velocity` relative to the axle.
    Road { velocity: [f64; 3] },
    /// A drum of `radius` below the tire spinning at `omega` about +y.
    Drum { radius: f64, omega: f64 },
}

impl Surface {
    /// The rigid surface, raised by `lift` (the tire's static deflection: the rim stays at the
    /// hub).
    fn rigid(&self, t3: &Tire3d, lift: f64) -> RigidSurface {
        match self {
            Surface::Road { velocity } => RigidSurface::Plane {
                point: [0.0, 0.0, t3.bottom_z + lift],
                normal: [0.0, 0.0, 1.0],
                velocity: *velocity,
            },
            Surface::Drum { radius, omega } => RigidSurface::Cylinder {
                center: [0.0, 0.0, t3.bottom_z - radius + lift],
                axis: [0.0, 1.0, 0.0],
                radius: *radius,
                velocity: [0.0; 3],
                omega: *omega,
                outside: true,
            },
        }
    }
}

/// Kinematics of a steady rolling case: the surface's motion and the tire's spin Ω about +y
/// [rad/s] (positive: rolling forward, the material at the bottom moving backwards).
#[derive(Clone, Debug)]
struct Kinematics {
    surface: Surface,
    spin: f64,
}

/// Steady state of one rolling case.
#[derive(Clone, Debug)]
struct Steady {
    fx: f64,
    fy: f64,
    fz: f64,
    mz: f64,
    /// Converged displacement (the start of the cases that continue from it).
    u: Vec<f64>,
    /// Newton iterations, increments (more than one: the ramp from the start was cut back).
    iterations: usize,
    increments: usize,
    equations: usize,
    /// Closed and sliding contact nodes.
    closed: usize,
    sliding: usize,
}

/// Contact force and aligning moment of the surface on the tire: forces from contact pair 0,
/// the moment about the vertical axis through the hub from the rim reactions (tire equilibrium;
/// the inflation pressure is self-equilibrated with the rigid rim).
fn forces(sim: &Simulation, rim: &[usize]) -> (f64, f64, f64, f64) {
    let f = sim.contact_force(0);
    let mut mz = 0.0;
    for &n in rim {
        let x = sim.position(n);
        let r = &sim.residual[3 * n..3 * n + 3];
        mz -= x[0] * r[1] - x[1] * r[0];
    }
    (f[0], f[1], f[2], mz)
}

/// A pressed tire ready to roll.
struct RollSetup {
    t3: Tire3d,
    /// Pressed displacement with the surface raised by `delta` (the rim at the hub).
    u: Vec<f64>,
    delta: f64,
    /// Static stick stiffness of the contact force to a rim rotation, N/rad.
    k_rot: f64,
    /// … and to a lateral rim offset, N/m.
    k_lat: f64,
    /// The tread surface's streamlines ([`streamlines`]), shared by every case.
    lines: Vec<Vec<(usize, f64)>>,
}

/// The hoop streamlines of the tread surface, as the material passes them at a positive spin
/// about +y (decreasing hoop angle: `x = r (cos θ, ·, sin θ)` turns to `θ − Ω t`), each from
/// the hoop position farthest from the contact (the window's centre is the bottom), with the
/// angle from the previous position: indices into `slave_nodes` (the contact pair's).
fn streamlines(t3: &Tire3d, slave_nodes: &[usize]) -> Result<Vec<Vec<(usize, f64)>>, FeError> {
    use std::f64::consts::TAU;
    let slave: std::collections::HashMap<usize, usize> = slave_nodes.iter().enumerate().map(|(k, &n)| (n, k)).collect();
    let (angles, map) = (&t3.revolved.angles, &t3.revolved.node_map);
    let nk = angles.len();
    let bottom = -std::f64::consts::FRAC_PI_2;
    let far = |k: usize| ((angles[k] - bottom).rem_euclid(TAU) - std::f64::consts::PI).abs();
    let start = (0..nk).min_by(|&a, &b| far(a).total_cmp(&far(b))).unwrap_or(0);
    let mut lines = Vec::new();
    let mut covered = 0;
    for (n, &first) in map[0].iter().enumerate() {
        if !slave.contains_key(&first) {
            continue;
        }
        let mut line = Vec::with_capacity(nk);
        for i in 0..nk {
            let k = (start + nk - i) % nk;
            let kp = (k + 1) % nk;
            let node = map[k][n];
            let s = *slave.get(&node).ok_or_else(|| {
                FeError::InvalidModel(format!(
                    "steady rolling: tread-surface node {first} of hoop ring {n} is not on the tread surface at hoop {k}"
                ))
            })?;
            line.push((s, (angles[kp] - angles[k]).rem_euclid(TAU)));
        }
        covered += line.len();
        lines.push(line);
    }
    if covered != slave_nodes.len() {
        return Err(FeError::InvalidModel(format!(
            "steady rolling: the streamlines hold {covered} of the {} tread-surface nodes",
            slave_nodes.len()
        )));
    }
    Ok(lines)
}

/// How a steady case starts.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Start {
    /// From the pressed state: its tractions are the press's, not steady ones, so the friction
    /// coefficient is ramped up from 0 over the pseudo-time (increments from a quarter).
    Pressed,
    /// From another case's steady state: the kinematics ramped (one increment unless cut back).
    Steady,
    /// From the pressed state with the friction coefficient at its value throughout (increments
    /// from a quarter): the fall-back when [`Start::Pressed`] does not converge, whose first
    /// increments release the press's stick tractions almost at once.
    PressedInStick,
}

/// One steady rolling case: from the displacement `start` (see [`Start`]), the kinematics
/// ramped from `from` to `to` over the pseudo-time [0, 1].
fn steady(
    setup: &RollSetup,
    start: &[f64],
    how: Start,
    from: &Kinematics,
    to: &Kinematics,
    vtk_out: Option<(&TestOptions, String)>,
) -> Result<(Steady, Option<std::path::PathBuf>), FeError> {
    let t3 = &setup.t3;
    let mut m = t3.model.clone();
    let rim = t3.rim_nodes();
    m.motions.push(PrescribedMotion {
        nodes: rim.clone(),
        center: t3.sets.hub,
        translation: [0.0; 3],
        translation_amplitude: Amplitude::Constant,
        axis: [0.0, 1.0, 0.0],
        angle: 0.0,
        angle_amplitude: Amplitude::Constant,
    });
    m.contact_rigid(
        "surface",
        &t3.sets.tread_surface,
        to.surface.rigid(t3, setup.delta),
        t3.contact_law(),
    )?;
    let lines = setup.lines.clone();
    let (r0, r1) = (from.surface.rigid(t3, setup.delta), to.surface.rigid(t3, setup.delta));
    let (w0, w1) = (from.spin, to.spin);
    m.steady_transport(SteadyTransport {
        lines,
        motion: Arc::new(move |t: f64, x: &Vector3<f64>, dth: f64| {
            let l = t.clamp(0.0, 1.0);
            r0.material_motion(x, 0.0, dth / w0) * (1.0 - l) + r1.material_motion(x, 0.0, dth / w1) * l
        }),
        friction: if how == Start::Pressed {
            Arc::new(|t: f64| t.clamp(0.0, 1.0))
        } else {
            Arc::new(|_| 1.0)
        },
    })?;
    let mut sim = Simulation::new(m, SolverOptions::default())?;
    sim.state.u = start.to_vec();
    let dt = if how == Start::Steady { 1.0 } else { 0.25 };
    let step = StaticStep {
        t_end: 1.0,
        dt,
        dt_min: 1e-3,
        dt_max: 1.0,
        max_iterations: 40,
        tolerance: 1e-5,
        line_search: true,
    };
    let reports = sim.solve_static_with(&step, |_, _| {}, |_| Ok(()))?;
    let (fx, fy, fz, mz) = forces(&sim, &rim);
    let closed = sim.contact_pressures(0).iter().filter(|p| **p > 0.0).count();
    let sliding = sim.contact_sliding(0).iter().filter(|s| **s).count();
    let file = match vtk_out {
        Some((o, name)) => vtk(o, &sim, &name)?,
        None => None,
    };
    Ok((
        Steady {
            fx,
            fy,
            fz,
            mz,
            u: sim.state.u.clone(),
            iterations: sim.stats.newton_iterations,
            increments: reports.len(),
            equations: sim.n_equations(),
            closed,
            sliding,
        },
        file,
    ))
}

/// Presses the tire on the (still) surface to the test load and measures the static stiffness
/// of the contact forces to a rim rotation (Fx) and to a lateral rim offset (Fy) with the patch
/// in stick: the gains of the jumps (the stretched string's `k`, for the relaxation lengths
/// `σ = C / k` the result reports).
fn setup(tire: &FeTire, surface: &Surface, opts: &TestOptions) -> Result<RollSetup, FeError> {
    let t3 = tire.model_3d(&Tire3dOptions::default())?;
    let still = match surface {
        Surface::Road { .. } => Surface::Road { velocity: [0.0; 3] },
        Surface::Drum { radius, .. } => Surface::Drum {
            radius: *radius,
            omega: 0.0,
        },
    };
    let mut p: Pressed = pressed_model(&t3, still.rigid(&t3, 0.0), |_| Ok(()))?;
    p.press_to_load(opts.load, super::common::deflection_step(opts) * 2.0, 2e-4, 1e-7)?;
    let (mut u, delta) = (p.sim.state.u.clone(), p.delta);
    // the rim back at the hub, the surface raised by δ instead
    for n in 0..u.len() / 3 {
        u[3 * n + 2] += delta;
    }
    // stick stiffnesses: rim rotated by θ, then back and shifted laterally by y
    let (th, y) = (2e-3, 1e-3);
    let f0 = p.sim.contact_force(0);
    let t0 = p.sim.state.time;
    {
        let mo = &mut p.sim.model.motions[p.motion];
        mo.angle = th;
        mo.angle_amplitude = Amplitude::Table(vec![(t0, 0.0), (t0 + 1.0, 1.0), (t0 + 2.0, 0.0)]);
        if let Amplitude::Table(tab) = &mut mo.translation_amplitude {
            tab.push((t0 + 1.0, delta));
        }
    }
    let stage = super::common::one_increment(&p.sim, t0 + 1.0, 1e-7);
    super::common::solve_stage(&mut p.sim, &stage)?;
    let k_rot = (p.sim.contact_force(0)[0] - f0[0]) / th;
    {
        let mo = &mut p.sim.model.motions[p.motion];
        mo.translation = [0.0, y / delta, -1.0];
        if let Amplitude::Table(tab) = &mut mo.translation_amplitude {
            tab.push((t0 + 2.0, delta));
        }
    }
    let stage = super::common::one_increment(&p.sim, t0 + 2.0, 1e-7);
    super::common::solve_stage(&mut p.sim, &stage)?;
    let k_lat = (p.sim.contact_force(0)[1] - f0[1]) / y;
    // the contact pair's slave order: the one `Model::contact_rigid` gives the cases' pair
    let (slave_nodes, _) = t3.model.slave_areas(&t3.sets.tread_surface)?;
    let lines = streamlines(&t3, &slave_nodes)?;
    Ok(RollSetup {
        t3,
        u,
        delta,
        k_rot,
        k_lat,
        lines,
    })
}

const SOLVER_TEXT: &str = "steady-state transport (Newton to a relative residual of 1e-5, Coulomb friction marched along the hoop streamlines, the anchor couplings of the stick runs by Woodbury): the surface raised by the static deflection of the test load, the rim fixed at the hub; each slip case continued from free rolling with its kinematics ramped (one increment unless cut back)";

/// Free rolling spin from Fx(spin) cases: linear interpolation of the bracketing pair
/// (extrapolation from the two cases nearest zero otherwise).
fn zero_crossing(s: &[f64], f: &[f64]) -> Option<f64> {
    for i in 0..s.len().saturating_sub(1) {
        if (f[i] <= 0.0 && f[i + 1] >= 0.0) || (f[i] >= 0.0 && f[i + 1] <= 0.0) {
            return Some(s[i] - f[i] * (s[i + 1] - s[i]) / (f[i + 1] - f[i]));
        }
    }
    if s.len() >= 2 {
        let mut idx: Vec<usize> = (0..s.len()).collect();
        idx.sort_by(|&a, &b| f[a].abs().total_cmp(&f[b].abs()));
        let (a, b) = (idx[0], idx[1]);
        Some(s[a] - f[a] * (s[b] - s[a]) / (f[b] - f[a]))
    } else {
        None
    }
}

/// Free rolling from Fx at the spin offsets `spins`: the offset of free rolling (Fx = 0), the
/// slips κ from it, and the slope of Fx(κ) at κ = 0 (quadratic least squares over the cases,
/// ring_model::identify::slope_at_zero).
fn free_rolling(spins: &[f64], fx: &[f64]) -> Option<(f64, Vec<f64>, Option<f64>)> {
    let s0 = zero_crossing(spins, fx)?;
    let kappa: Vec<f64> = spins.iter().map(|s| (1.0 + s) / (1.0 + s0) - 1.0).collect();
    let band = kappa.iter().fold(0.0f64, |m, k| m.max(k.abs())) * 1.01;
    let kk = identify::slope_at_zero(&kappa, fx, -band, band);
    Some((s0, kappa, kk))
}

/// Free rolling at spin offsets `spins` (fractions of `v / r_ref`, one of them 0) on `surface`:
/// the offset-0 case from the pressed state, the others continued from it (in parallel); the
/// cases in the order of `spins`.
fn spin_cases(
    set: &RollSetup,
    surface: &Surface,
    v: f64,
    r_ref: f64,
    spins: &[f64],
    what: &str,
    vtk_out: Option<(&TestOptions, String)>,
) -> Result<(Vec<Steady>, Vec<std::path::PathBuf>), FeError> {
    let kin = |s: f64| Kinematics {
        surface: surface.clone(),
        spin: v / r_ref * (1.0 + s),
    };
    let k0 = kin(0.0);
    let (c0, f0) = steady(set, &set.u, Start::Pressed, &k0, &k0, vtk_out.clone())
        .or_else(|first| {
            steady(set, &set.u, Start::PressedInStick, &k0, &k0, vtk_out)
                .map_err(|second| format!("{first}; with the friction at its value from the start: {second}"))
        })
        .map_err(|e| FeError::InvalidModel(format!("{what}: spin offset 0: {e}")))?;
    let others: Vec<Result<(Steady, Option<std::path::PathBuf>), FeError>> = spins
        .par_iter()
        .map(|&s| {
            if s == 0.0 {
                Ok((c0.clone(), None))
            } else {
                steady(set, &c0.u, Start::Steady, &k0, &kin(s), None)
            }
        })
        .collect();
    let mut out = Vec::new();
    for (s, c) in spins.iter().zip(others) {
        out.push(
            c.map_err(|e| FeError::InvalidModel(format!("{what}: spin offset {s:+}: {e}")))?
                .0,
        );
    }
    Ok((out, f0.into_iter().collect()))
}

/// Drum slip test: the tire at the test load on a 3.4 m drum at 10 km/h, in steady rolling at
/// rim spins around free rolling (Quick: −1, 0, +1 %; Full: −1, −0.5, 0, +0.5, +1 %); `kk` =
/// slope of Fx(κ) at κ = 0 (quadratic least squares, ring_model::identify::slope_at_zero) with
/// κ measured from the free-rolling spin (Fx = 0), which also gives the drum's effective
/// rolling radius. Also the flat-road footprint: `a` (half contact length) and `kcx = kk/a`.
pub fn drum_slip(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = RoadTest::DrumSlip.name();
    let timer = Timer::start();
    let cfg = ScenarioConfig::default().drum;
    let fp = super::statics::footprint(
        tire,
        &TestOptions {
            out_dir: None,
            ..opts.clone()
        },
    )?;
    let a = fp.value(RigidParams::A).unwrap_or(f64::NAN);
    let (rd, v) = (cfg.radius, cfg.speed);
    let surf = Surface::Drum {
        radius: rd,
        omega: -v / rd,
    };
    let set = setup(tire, &surf, opts)?;
    let t3 = &set.t3;
    let delta = set.delta;
    let r_ref = t3.r0 - delta / 3.0;
    let slips: Vec<f64> = match opts.fidelity {
        Fidelity::Quick => vec![-0.01, 0.0, 0.01],
        Fidelity::Full | Fidelity::Fine => vec![-0.01, -0.005, 0.0, 0.005, 0.01],
    };
    progress(
        opts,
        TEST,
        &format!(
            "pressed {:.2} mm (stick stiffness to rim rotation {:.0} N/rad); steady rolling, {} spins",
            delta * 1e3,
            set.k_rot,
            slips.len()
        ),
    );
    let (out, files) = spin_cases(
        &set,
        &surf,
        v,
        r_ref,
        &slips,
        TEST,
        Some((opts, "drum_slip_free_rolling".into())),
    )?;
    let fx: Vec<f64> = out.iter().map(|c| c.fx).collect();
    for (s, c) in slips.iter().zip(&out) {
        progress(
            opts,
            TEST,
            &format!(
                "spin {:+.3}: Fx {:.1} N, Fz {:.0} N ({} Newton iterations, {} closed / {} sliding nodes)",
                s, c.fx, c.fz, c.iterations, c.closed, c.sliding
            ),
        );
    }
    let (s0, kappa, kk) =
        free_rolling(&slips, &fx).ok_or_else(|| FeError::InvalidModel(format!("{TEST}: no free-rolling point")))?;
    let kk = kk.ok_or_else(|| FeError::InvalidModel(format!("{TEST}: slope at zero slip failed")))?;
    let rr_drum = r_ref / (1.0 + s0);
    let k_c = set.k_rot / r_ref;
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push((RigidParams::KK.into(), kk));
    r.values.push((RigidParams::A.into(), a));
    r.values.push((RigidParams::KCX.into(), kk / a));
    r.info.push(("drum_effective_rolling_radius_m".into(), rr_drum));
    r.info.push(("drum_static_deflection_m".into(), delta));
    r.info.push(("free_rolling_spin_offset".into(), s0));
    r.info
        .push(("stick_stiffness_rim_rotation_N_per_rad".into(), set.k_rot));
    r.info.push(("longitudinal_relaxation_length_m".into(), kk / k_c));
    r.info.extend(
        fp.info
            .iter()
            .filter(|(k, _)| k != "fz_N")
            .map(|(k, v)| (format!("road_{k}"), *v)),
    );
    r.curves
        .push(Curve::new("drum: Fx(κ)", "kappa", "fx_N", kappa.clone(), fx.clone()));
    r.curves.extend(fp.curves.iter().cloned());
    r.vtk = files;
    r.vtk.extend(fp.vtk.iter().cloned());
    r.mesh = t3.stats.clone();
    r.mesh.equations = out[0].equations;
    r.solver = SOLVER_TEXT.into();
    r.notes.push(format!(
        "drum radius {rd} m, surface speed {v:.3} m/s (quasi-static: the speed only sets the kinematics), slips from the free-rolling spin (Fx = 0 at spin offset {s0:+.5}, drum rolling radius {rr_drum:.4} m)"
    ));
    r.notes.push(format!(
        "a = {a:.4} m from the flat-road footprint at the test load; kcx = kk / a"
    ));
    r.notes.push(format!("longitudinal relaxation length σ = kk / k = {:.3} m (k = {:.0} N/m, the static stick stiffness of the contact to the wheel's rotation)", kk / k_c, k_c));
    r.notes.push("fr: a quasi-static FE has no hysteresis, so no rolling resistance (not identified); Rr on the road: the steering test's free rolling".into());
    r.notes.push(format!(
        "Newton iterations per case: {:?}",
        out.iter().map(|c| c.iterations).collect::<Vec<_>>()
    ));
    r.wall_time_s = timer.secs();
    Ok(r)
}

/// The steering test's free rolling on the flat road: the spin cases around `r_ref` (offsets −1,
/// 0, +1 %), their forces, the free-rolling point (spin offset `s0`, the slip axis `κ` of the
/// Fx curve, the road's kk), the rolling radius Rr, and the α = 0 side force and aligning moment
/// interpolated at free rolling.
struct RoadFreeRolling {
    spins: [f64; 3],
    fr: Vec<Steady>,
    fxs: Vec<f64>,
    s0: f64,
    kappa: Vec<f64>,
    kk_road: Option<f64>,
    rr: f64,
    fy0: f64,
    mz0: f64,
}

/// Free rolling on the road at speed `v` (see [`RoadFreeRolling`]).
fn road_free_rolling(
    set: &RollSetup,
    road0: &Surface,
    v: f64,
    r_ref: f64,
    opts: &TestOptions,
) -> Result<RoadFreeRolling, FeError> {
    const TEST: &str = RoadTest::Steering.name();
    let spins = [-0.01, 0.0, 0.01];
    let (fr, _) = spin_cases(set, road0, v, r_ref, &spins, TEST, None)?;
    let fxs: Vec<f64> = fr.iter().map(|c| c.fx).collect();
    for (s, c) in spins.iter().zip(&fr) {
        progress(
            opts,
            TEST,
            &format!(
                "road spin {s:+.3}: Fx {:.1} N, Fy {:.1} N, Mz {:.2} N m ({} Newton iterations)",
                c.fx, c.fy, c.mz, c.iterations
            ),
        );
    }
    let (s0, kappa, kk_road) = free_rolling(&spins, &fxs)
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: no free-rolling point on the road")))?;
    let rr = r_ref / (1.0 + s0);
    // α = 0 at free rolling, interpolated between the spin cases
    let interp = |y: &[f64]| -> f64 {
        let i = spins.partition_point(|&x| x < s0).clamp(1, spins.len() - 1) - 1;
        y[i] + (s0 - spins[i]) / (spins[i + 1] - spins[i]) * (y[i + 1] - y[i])
    };
    let fy0 = interp(&fr.iter().map(|c| c.fy).collect::<Vec<_>>());
    let mz0 = interp(&fr.iter().map(|c| c.mz).collect::<Vec<_>>());
    Ok(RoadFreeRolling {
        spins,
        fr,
        fxs,
        s0,
        kappa,
        kk_road,
        rr,
        fy0,
        mz0,
    })
}

/// The steering test's slip angles: the rows (α in degrees, Fy, Mz, Fx, Fz) from α = 0 at free
/// rolling, the VTK files, the Newton iterations per angle, and the notes of the angles left out.
struct SlipAngles {
    rows: Vec<(f64, f64, f64, f64, f64)>,
    files: Vec<std::path::PathBuf>,
    iters: Vec<usize>,
    dropped: Vec<String>,
}

/// Each slip angle as a steady state continued from free rolling (`base`: the spin offset 0
/// case's state), in parallel, with the spin of free rolling `Ω Rr = V cos α`; `speeds` =
/// (V, the reference radius, Rr), `at_zero` = (Fy, Mz) at α = 0. The first angle must
/// converge; a larger one that does not is left out with a note.
fn slip_angles(
    set: &RollSetup,
    base: &[f64],
    road0: &Surface,
    speeds: (f64, f64, f64),
    angles: &[f64],
    at_zero: (f64, f64),
    opts: &TestOptions,
) -> Result<SlipAngles, FeError> {
    const TEST: &str = RoadTest::Steering.name();
    let (v, r_ref, rr) = speeds;
    let (fy0, mz0) = at_zero;
    let k_free = Kinematics {
        surface: road0.clone(),
        spin: v / r_ref,
    };
    let cases: Vec<Result<(Steady, Option<std::path::PathBuf>), FeError>> = angles
        .par_iter()
        .map(|deg| {
            let al = deg.to_radians();
            let to = Kinematics {
                surface: Surface::Road {
                    velocity: [-v * al.cos(), v * al.sin(), 0.0],
                },
                spin: v * al.cos() / rr,
            };
            steady(
                set,
                base,
                Start::Steady,
                &k_free,
                &to,
                (*deg == 1.0).then(|| (opts, "steering_1deg".to_string())),
            )
        })
        .collect();
    let mut rows = vec![(0.0, fy0, mz0, 0.0, opts.load)];
    let mut files = Vec::new();
    let mut iters = Vec::new();
    // kf and kM need the smallest angle; a larger angle that does not converge (large sliding
    // in the patch) is left out of the Fy(α), Mz(α) curves with a note
    let mut dropped = Vec::new();
    for (i, (deg, c)) in angles.iter().zip(cases).enumerate() {
        match c {
            Ok((c, f)) => {
                files.extend(f);
                iters.push(c.iterations);
                progress(
                    opts,
                    TEST,
                    &format!(
                        "α {deg}°: Fy {:.1} N, Mz {:.2} N m, Fx {:.1} N, Fz {:.0} N ({} Newton iterations, {} increments, {} closed / {} sliding nodes)",
                        c.fy, c.mz, c.fx, c.fz, c.iterations, c.increments, c.closed, c.sliding
                    ),
                );
                rows.push((*deg, c.fy, c.mz, c.fx, c.fz));
            }
            Err(e) if i > 0 => {
                progress(opts, TEST, &format!("α {deg}°: left out ({e})"));
                dropped.push(format!(
                    "α {deg}° left out of the curves: the steady solve did not converge ({e})"
                ));
            }
            Err(e) => return Err(FeError::InvalidModel(format!("{TEST}: slip angle {deg}°: {e}"))),
        }
    }
    Ok(SlipAngles {
        rows,
        files,
        iters,
        dropped,
    })
}

/// Steady-state steering on the road at 8 km/h: free rolling on the flat road first (spin
/// offsets −1, 0, +1 % around R0 − δ/3: Rr and the road's kk), then side slip at the thesis's
/// angles (1, 4, 6, 8, 12, 20°; Quick: 1, 4°; an angle beyond the first that does not converge
/// is left out with a note) with the spin of free rolling (Ω Rr = V cos α), each continued from
/// free rolling; `kf`, `kM` = secant 0 → 1° (ring_model::identify::secant), the α = 0 values
/// interpolated at free rolling (the ±20° belts give a small ply-steer offset). `σ = kf / kl`
/// when `opts.kl` is given (from the spindle test).
pub fn steering(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = RoadTest::Steering.name();
    let timer = Timer::start();
    let cfg = ScenarioConfig::default().steering;
    let v = cfg.speed;
    let road0 = Surface::Road {
        velocity: [-v, 0.0, 0.0],
    };
    let set = setup(tire, &road0, opts)?;
    let k_lat = set.k_lat;
    let t3 = &set.t3;
    let delta = set.delta;
    let r_ref = t3.r0 - delta / 3.0;
    progress(
        opts,
        TEST,
        &format!(
            "pressed {:.2} mm; stick stiffness {:.0} N/rad (rotation), {:.0} N/m (lateral)",
            delta * 1e3,
            set.k_rot,
            k_lat
        ),
    );
    let RoadFreeRolling {
        spins,
        fr,
        fxs,
        s0,
        kappa,
        kk_road,
        rr,
        fy0,
        mz0,
    } = road_free_rolling(&set, &road0, v, r_ref, opts)?;
    let angles: Vec<f64> = match opts.fidelity {
        Fidelity::Quick => vec![1.0, 4.0],
        Fidelity::Full | Fidelity::Fine => cfg.angles_deg.iter().copied().filter(|a| *a > 0.0).collect(),
    };
    let base = &fr[spins.iter().position(|s| *s == 0.0).expect("a spin offset of 0")].u;
    let SlipAngles {
        rows,
        files,
        iters,
        dropped,
    } = slip_angles(&set, base, &road0, (v, r_ref, rr), &angles, (fy0, mz0), opts)?;
    let a1 = rows[1].0.to_radians();
    let kf = identify::secant(0.0, rows[0].1, a1, rows[1].1);
    let km = -identify::secant(0.0, rows[0].2, a1, rows[1].2);
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push((RigidParams::KF.into(), kf));
    r.values.push((RigidParams::KM.into(), km));
    r.values.push((RigidParams::RR.into(), rr));
    if let Some(kl) = opts.kl {
        r.values.push((RigidParams::SIGMA.into(), kf / kl));
    }
    if let Some(k) = kk_road {
        r.info.push(("kk_road_N".into(), k));
    }
    r.info.push(("ply_steer_fy0_N".into(), fy0));
    r.info.push(("mz0_Nm".into(), mz0));
    r.info.push(("static_deflection_m".into(), delta));
    r.info.push(("stick_stiffness_lateral_N_per_m".into(), k_lat));
    r.info.push(("lateral_relaxation_length_m".into(), (kf / k_lat).abs()));
    for row in &rows[1..] {
        r.info.push((format!("fy_at_{}deg_N", row.0), row.1));
        r.info.push((format!("mz_at_{}deg_Nm", row.0), row.2));
    }
    let al: Vec<f64> = rows.iter().map(|r| r.0.to_radians()).collect();
    r.curves.push(Curve::new(
        "Fy(α)",
        "alpha_rad",
        "fy_N",
        al.clone(),
        rows.iter().map(|r| r.1).collect(),
    ));
    r.curves.push(Curve::new(
        "Mz(α)",
        "alpha_rad",
        "mz_Nm",
        al.clone(),
        rows.iter().map(|r| r.2).collect(),
    ));
    r.curves.push(Curve::new(
        "road: Fx(κ) around free rolling",
        "kappa",
        "fx_N",
        kappa,
        fxs,
    ));
    r.vtk = files;
    r.mesh = t3.stats.clone();
    r.mesh.equations = fr[0].equations;
    r.solver = SOLVER_TEXT.into();
    r.notes.push(format!("road speed {v:.3} m/s (8 km/h; quasi-static), free rolling radius on the road Rr = {rr:.4} m (spin offset {s0:+.5} from R0 − δ/3)"));
    r.notes.push(format!(
        "kf, kM: secant 0 → {}° with the α = 0 values at free rolling (ply steer Fy0 = {fy0:.1} N)",
        rows[1].0
    ));
    r.notes.push(format!("lateral relaxation length σ = kf / k = {:.3} m (k = {:.0} N/m, the static stick stiffness of the contact to a lateral rim offset)", (kf / k_lat).abs(), k_lat.abs()));
    r.notes.push(format!("Newton iterations per angle: {iters:?}"));
    r.notes.extend(dropped);
    r.wall_time_s = timer.secs();
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tire::desc::TireDescription;

    /// The calibrated tire pressed at `load` on the 3.4 m drum at 10 km/h (Quick), and the
    /// kinematics at spin offset `s` from the reference radius's free rolling.
    fn drum_case(load: f64) -> (RollSetup, impl Fn(f64) -> Kinematics) {
        let file = crate::tire::tires_dir().join("rhd_315_80r22_5_calibrated.toml");
        let d = TireDescription::from_file(&file).unwrap();
        let tire = FeTire::build(&d, d.inflation_pressure, Fidelity::Quick).unwrap();
        let (rd, v) = (1.7, 10.0 / 3.6);
        let surf = Surface::Drum {
            radius: rd,
            omega: -v / rd,
        };
        let set = setup(&tire, &surf, &TestOptions::new(load, Fidelity::Quick)).unwrap();
        let r_ref = set.t3.r0 - set.delta / 3.0;
        let kin = move |s: f64| Kinematics {
            surface: surf.clone(),
            spin: v / r_ref * (1.0 + s),
        };
        (set, kin)
    }

    /// Fx, Fz and Mz of `a` and `b` agree to 1e-4 of `b`'s Fz.
    fn same_forces(a: &Steady, b: &Steady, what: &str) {
        for (x, y, f) in [(a.fx, b.fx, "Fx"), (a.fz, b.fz, "Fz"), (a.mz, b.mz, "Mz")] {
            assert!((x - y).abs() <= 1e-4 * b.fz.abs(), "{f}: {what} {x} vs {y}");
        }
    }

    /// The fall-back start reaches the same free rolling as the ramped one where both converge
    /// (the drum at 30 kN, 85 psi), to the Newton tolerance. ≈ 70 s, so run by hand:
    /// `cargo test --release -p fe_tire --lib the_fall_back_start -- --ignored`.
    #[test]
    #[ignore = "≈ 70 s; run by hand"]
    fn the_fall_back_start_reaches_the_same_free_rolling() {
        let (set, kin) = drum_case(30_000.0);
        let (ramped, _) = steady(&set, &set.u, Start::Pressed, &kin(0.0), &kin(0.0), None).unwrap();
        let (stick, _) = steady(&set, &set.u, Start::PressedInStick, &kin(0.0), &kin(0.0), None).unwrap();
        same_forces(&stick, &ramped, "in stick vs ramped");
    }

    /// The steady state is a state, not a history: the +1 % drum case solved straight from the
    /// pressed tire (friction ramped up from 0) and continued from free rolling (spin ramped)
    /// give the same forces, to the Newton tolerance; and the wheel driven faster than the
    /// drum pulls itself forward (Fx rises with the spin).
    #[test]
    fn steady_rolling_does_not_depend_on_the_path() {
        let (set, kin) = drum_case(18_911.0);
        let (free, _) = steady(&set, &set.u, Start::Pressed, &kin(0.0), &kin(0.0), None).unwrap();
        let (cont, _) = steady(&set, &free.u, Start::Steady, &kin(0.0), &kin(0.01), None).unwrap();
        let (direct, _) = steady(&set, &set.u, Start::Pressed, &kin(0.01), &kin(0.01), None).unwrap();
        assert!(cont.fx > free.fx + 500.0, "Fx {} at +1 % vs {} free", cont.fx, free.fx);
        same_forces(&cont, &direct, "continued vs direct");
    }
}

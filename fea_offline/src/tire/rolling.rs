//! Rolling virtual tests by quasi-static Lagrangian rolling: the tire is pressed to the test
//! load (displacement-controlled rim, which then keeps its height), the rim is rotated in
//! increments about the axle while the surface moves under it (a drum spinning, or the road
//! translating at the slip angle); after about one contact-patch renewal (2a/R ≈ 25°) the
//! forces are steady. The slip is imposed by the ratio of rim spin to surface speed; the free
//! rolling point (Fx = 0) gives the effective rolling radius.
//!
//! Quasi-static: no inertia, no rate effects, no hysteresis — so no rolling resistance: `fr`
//! is not identified here (it needs viscoelastic dissipation in a dynamic rolling run).

use super::common::{Pressed, Timer, pressed_model, progress, vtk};
use super::{Curve, FeTire, Fidelity, TestOptions, Tire3d, Tire3dOptions, VirtualTestResult};
use crate::contact::RigidSurface;
use crate::error::FeError;
use crate::model::{Amplitude, PrescribedMotion};
use crate::{Simulation, SolverOptions, StaticStep};
use rayon::prelude::*;
use ring_model::identify;
use ring_model::virtual_tests::config::ScenarioConfig;
use std::sync::Arc;

/// Rolled angle of every case, degrees: beyond the first contact-patch renewal (2a/R ≈ 24°)
/// into the carcass's slow relaxation, whose steady value is then extrapolated.
pub fn roll_angle_deg(f: Fidelity) -> f64 {
    match f {
        Fidelity::Quick => 30.0,
        Fidelity::Full => 48.0,
    }
}

/// Rolling increment: half the fine hoop spacing (Newton needs about half the iterations
/// per rolled degree than with a full spacing).
fn roll_step_deg(t3: &Tire3d) -> f64 {
    0.5 * t3.stats.hoop_fine_deg
}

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
    /// hub so that its prescribed motion is a pure rotation plus the jump).
    fn rigid(&self, t3: &Tire3d, lift: f64) -> RigidSurface {
        match self {
            Surface::Road { velocity } => RigidSurface::Plane { point: [0.0, 0.0, t3.bottom_z + lift], normal: [0.0, 0.0, 1.0], velocity: *velocity },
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

/// The force a case is about (its steady value is extrapolated).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Main {
    /// Longitudinal force (imposed spin).
    Fx,
    /// Lateral force (imposed slip angle).
    Fy,
}

/// Steady state of one rolling case.
#[derive(Clone, Debug)]
struct Rolled {
    fx: f64,
    fy: f64,
    fz: f64,
    mz: f64,
    /// The main force at the end of the roll (mean of the last two increments), its slope per
    /// metre rolled (least squares over the last 40 % of the roll), the same slope and force at
    /// 70 % of the roll (for the extrapolation's uncertainty), and the steady value of the
    /// stretched-string model applied in the caller.
    f_end: f64,
    slope: f64,
    f_mid: f64,
    slope_mid: f64,
    correction: f64,
    /// Relative difference of the steady values extrapolated from 70 % and from 100 % of the roll.
    uncertainty: f64,
    /// Relaxation length of the main force (stretched string, `σ = F∞ / (s k)`), m.
    relax: f64,
    /// (rolled angle deg, Fx, Fy, Fz, Mz) per increment.
    history: Vec<[f64; 5]>,
    iterations: usize,
    equations: usize,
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

/// The stretched-string model of the build-up of a rolling tire's force at constant slip
/// `slip` (κ, or tan α): `dF/ds = slip k (1 − F/F∞)` with `k` the tire's static stick stiffness
/// of the contact to the wheel (force per contact displacement): the initial rate is the slip
/// times the stiffness, the force relaxes exponentially over `σ = F∞/(slip k)`. From the force
/// and its slope: `F∞ = F / (1 − F'/(slip k))` (the denominator kept ≥ 1/[`STRING_MAX_GAIN`]).
pub fn string_steady(f: f64, slope: f64, slip: f64, k: f64) -> f64 {
    let d = (1.0 - slope / (slip * k)).max(1.0 / STRING_MAX_GAIN);
    f / d
}

/// The largest steady value [`string_steady`] gives, as a multiple of the force at the roll's
/// end: where the force still rises at nearly its initial rate the formula diverges, and the
/// steady value is then this bound, not a measurement (the report says so).
pub const STRING_MAX_GAIN: f64 = 4.0;

/// Share of a steady value extrapolated beyond the force at the roll's end
/// (`max_string_correction_rel`) from which a road rolling value is reported as an
/// extrapolation rather than a measurement (the report's verdict, the table's notes): a third.
pub const EXTRAPOLATED_SHARE: f64 = 1.0 / 3.0;

/// The road rolling tests whose main force is extrapolated by the stretched string, with the
/// table keys that rest on it (`kcx = kk/a` on kk; Mz, hence kM, is taken at the roll's end).
pub const EXTRAPOLATED_KEYS: [(&str, &[&str]); 2] = [("drum-slip", &["kk", "kcx"]), ("steering", &["kf"])];

/// How a road rolling value with the stretched-string correction `share` (of the steady value)
/// is to be read: `None` below [`EXTRAPOLATED_SHARE`], else a phrase (a bound at the clamp).
pub fn extrapolation_phrase(share: f64) -> Option<String> {
    (share >= EXTRAPOLATED_SHARE).then(|| {
        let bound = share >= 1.0 - 1.0 / STRING_MAX_GAIN - 1e-9;
        format!("{:.0} % of the steady value lies beyond the force at the roll's end{}", share * 100.0, if bound { ", the stretched string's bound: a bound, not a measurement" } else { "" })
    })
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
/// (`dF/ds = slip k (1 − F/F∞)`, [`string_steady`]'s law) from a record of it:
/// `F(s) = F∞ − B e^(−s/σ)` with `σ = F∞ / (slip k)`, fitted to the points `(xs, ys)` —
/// the σ at which the least-squares `a + b e^(−s/σ)` gives `a = slip k σ` (bisection on σ from
/// 1 mm to 100 m). Why not the string formula on the window's line (end value and slope, as on
/// the road): a 0.2 m window over a σ ≈ 0.3 m build-up has a chord slope ≈ 1.4× the end's, and
/// the formula then overshoots F∞ by 14 % (`soil::traction`'s test `steered_roll_steady_value_by_the_stretched_string`).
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

/// One rolling case: the pressed state (rim displaced by `−δ ẑ`, converted to the surface
/// raised by δ) rolled at rim spin `omega` on `surface` by `roll_angle_deg`.
fn roll(setup: &RollSetup, surface: &Surface, omega: f64, main: Main, vtk_out: Option<(&TestOptions, String)>) -> Result<(Rolled, Option<std::path::PathBuf>), FeError> {
    let t3 = &setup.t3;
    let delta = setup.delta;
    let mut m = t3.model.clone();
    let w = omega;
    m.motions.push(PrescribedMotion {
        nodes: t3.rim_nodes(),
        center: t3.sets.hub,
        translation: [0.0; 3],
        translation_amplitude: Amplitude::Constant,
        axis: [0.0, 1.0, 0.0],
        angle: 1.0,
        angle_amplitude: Amplitude::Function(Arc::new(move |t| w * t)),
    });
    m.contact_rigid("surface", &t3.sets.tread_surface, surface.rigid(t3, delta), t3.contact_law())?;
    let mut sim = Simulation::new(m, SolverOptions::default())?;
    let mut u = setup.u.clone();
    for n in 0..u.len() / 3 {
        u[3 * n + 2] += delta;
    }
    sim.state.u = u;
    let step_deg = roll_step_deg(t3);
    let dt = step_deg.to_radians() / omega;
    let t_end = roll_angle_deg(setup.fidelity).to_radians() / omega;
    let rim = t3.rim_nodes();
    let adv = Advection::new(t3);
    let mut history: Vec<[f64; 5]> = Vec::new();
    let step = StaticStep { t_end, dt, dt_min: dt * 1e-3, dt_max: dt, max_iterations: 40, tolerance: 1e-5, line_search: true };
    sim.solve_static_with(
        &step,
        |s, st| {
            let t_old = s.state.time;
            adv.predict(s, st, omega * t_old, omega * st.time, [0.0; 3]);
        },
        |s| {
            let (fx, fy, fz, mz) = forces(s, &rim);
            history.push([(s.state.time * omega).to_degrees(), fx, fy, fz, mz]);
            Ok(())
        },
    )?;
    let pick = |h: &[f64; 5]| if main == Main::Fx { h[1] } else { h[2] };
    let r_e = t3.r0 - delta / 3.0;
    let phi_end = history.last().map(|h| h[0]).unwrap_or(0.0);
    // force and least-squares slope (per metre) over [a, b] of the rolled angle
    let fit = |a: f64, b: f64| -> (f64, f64) {
        let pts: Vec<(f64, f64)> = history.iter().filter(|h| h[0] >= a - 1e-9 && h[0] <= b + 1e-9).map(|h| (h[0].to_radians() * r_e, pick(h))).collect();
        let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
        let slope = identify::slope(&x, &y, f64::NEG_INFINITY, f64::INFINITY).unwrap_or(0.0);
        // the force at b from the fitted line (smooths the increment-to-increment scatter)
        let (mx, my) = (x.iter().sum::<f64>() / x.len().max(1) as f64, y.iter().sum::<f64>() / y.len().max(1) as f64);
        (my + slope * (b.to_radians() * r_e - mx), slope)
    };
    let (f_end, slope) = fit(0.6 * phi_end, phi_end);
    let (f_mid, slope_mid) = fit(0.3 * phi_end, 0.7 * phi_end);
    let n = history.len();
    let last = &history[n.saturating_sub(2)..];
    let mean = |k: usize| last.iter().map(|h| h[k]).sum::<f64>() / last.len() as f64;
    let (fx, fy, fz, mz) = (mean(1), mean(2), mean(3), mean(4));
    let file = match vtk_out {
        Some((o, name)) => vtk(o, &sim, &name)?,
        None => None,
    };
    Ok((
        Rolled { fx, fy, fz, mz, f_end, slope, f_mid, slope_mid, correction: 0.0, uncertainty: 0.0, relax: f64::NAN, history, iterations: sim.stats.newton_iterations, equations: sim.n_equations() },
        file,
    ))
}

/// A pressed tire ready to roll.
struct RollSetup {
    t3: Tire3d,
    u: Vec<f64>,
    delta: f64,
    /// Static stick stiffness of the contact force to a rim rotation, N/rad.
    k_rot: f64,
    /// … and to a lateral rim offset, N/m.
    k_lat: f64,
    fidelity: Fidelity,
}

/// The steady-rolling initial guess: in the frame of the rim (`y = R(φ)ᵀ (x − T)`) the
/// deformation of steady rolling is stationary in space, so after a rotation Δφ the material
/// at reference angle θ takes the body-frame displacement the material at θ − Δφ had. The
/// displacement is interpolated in each node's local cylindrical components between the two
/// hoop neighbours of the same section node (exact for steady rolling; the rim nodes land on
/// their prescribed positions).
struct Advection {
    angles: Vec<f64>,
    /// `map[k][n]`: 3D node of section node `n` at angle index `k`.
    map: Vec<Vec<usize>>,
}

impl Advection {
    fn new(t3: &Tire3d) -> Self {
        Advection { angles: t3.revolved.angles.clone(), map: t3.revolved.node_map.clone() }
    }

    /// Guess for the rim at angle `p_new` from the converged state at `p_old`, the rim
    /// translated by `t` in both (a change of the rim's offsets is left to the solver's
    /// linear predictor).
    fn predict(&self, sim: &Simulation, st: &mut crate::State, p_old: f64, p_new: f64, t: [f64; 3]) {
        use std::f64::consts::TAU;
        let dphi = p_new - p_old;
        let x0 = &sim.model.mesh.nodes;
        let u = &sim.state.u;
        let nk = self.angles.len();
        let nsec = self.map[0].len();
        // body-frame displacement of every node in its local cylindrical basis (r, θ, y)
        let local = |k: usize, n: usize| -> [f64; 3] {
            let node = self.map[k][n];
            let x = [x0[node][0] + u[3 * node] - t[0], x0[node][1] + u[3 * node + 1] - t[1], x0[node][2] + u[3 * node + 2] - t[2]];
            // y = R(−φ_old) x: rotate back about +y
            let (c, s) = (p_old.cos(), p_old.sin());
            let y = [x[0] * c - x[2] * s, x[1], x[0] * s + x[2] * c];
            let d = [y[0] - x0[node][0], y[1] - x0[node][1], y[2] - x0[node][2]];
            let th = self.angles[k];
            let (ct, sn) = (th.cos(), th.sin());
            [d[0] * ct + d[2] * sn, -d[0] * sn + d[2] * ct, d[1]]
        };
        let th0 = self.angles[0];
        let (c1, s1) = (p_new.cos(), p_new.sin());
        for k in 0..nk {
            let th = self.angles[k];
            let mut q = th - dphi;
            while q < th0 {
                q += TAU;
            }
            while q >= th0 + TAU {
                q -= TAU;
            }
            let j = self.angles.partition_point(|&a| a <= q).saturating_sub(1);
            let jn = (j + 1) % nk;
            let (a0, a1) = (self.angles[j], if jn == 0 { self.angles[0] + TAU } else { self.angles[jn] });
            let f = ((q - a0) / (a1 - a0)).clamp(0.0, 1.0);
            let (ct, sn) = (th.cos(), th.sin());
            for n in 0..nsec {
                let (l0, l1) = (local(j, n), local(jn, n));
                let l = [l0[0] + f * (l1[0] - l0[0]), l0[1] + f * (l1[1] - l0[1]), l0[2] + f * (l1[2] - l0[2])];
                let node = self.map[k][n];
                let d = [l[0] * ct - l[1] * sn, l[2], l[0] * sn + l[1] * ct];
                let y = [x0[node][0] + d[0], x0[node][1] + d[1], x0[node][2] + d[2]];
                // x = R(φ_new) y + T
                let x = [y[0] * c1 + y[2] * s1 + t[0], y[1] + t[1], -y[0] * s1 + y[2] * c1 + t[2]];
                for c in 0..3 {
                    st.u[3 * node + c] = x[c] - x0[node][c];
                }
            }
        }
    }
}

/// Presses the tire on the (still) surface to the test load and measures the static stiffness
/// of the contact forces to a rim rotation (Fx) and to a lateral rim offset (Fy) with the patch
/// in stick: the gains of the jumps.
fn setup(tire: &FeTire, surface: &Surface, opts: &TestOptions) -> Result<RollSetup, FeError> {
    let t3 = tire.model_3d(&Tire3dOptions { window_ahead_deg: roll_angle_deg(opts.fidelity) + 2.0, ..Default::default() })?;
    let still = match surface {
        Surface::Road { .. } => Surface::Road { velocity: [0.0; 3] },
        Surface::Drum { radius, .. } => Surface::Drum { radius: *radius, omega: 0.0 },
    };
    let mut p: Pressed = pressed_model(&t3, still.rigid(&t3, 0.0), |_| Ok(()))?;
    p.to_load(opts.load, super::common::deflection_step(opts) * 2.0, 2e-4, 1e-7)?;
    let (u, delta) = (p.sim.state.u.clone(), p.delta);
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
    p.sim.solve_static(&super::common::one_increment(&p.sim, t0 + 1.0, 1e-7), |_| Ok(()))?;
    let k_rot = (p.sim.contact_force(0)[0] - f0[0]) / th;
    {
        let mo = &mut p.sim.model.motions[p.motion];
        mo.translation = [0.0, y / delta, -1.0];
        if let Amplitude::Table(tab) = &mut mo.translation_amplitude {
            tab.push((t0 + 2.0, delta));
        }
    }
    p.sim.solve_static(&super::common::one_increment(&p.sim, t0 + 2.0, 1e-7), |_| Ok(()))?;
    let k_lat = (p.sim.contact_force(0)[1] - f0[1]) / y;
    Ok(RollSetup { t3, u, delta, k_rot, k_lat, fidelity: opts.fidelity })
}

fn solver_text(step_deg: f64, f: Fidelity) -> String {
    let a = roll_angle_deg(f);
    format!(
        "quasi-static Lagrangian rolling (Newton, tolerance 1e-5, Coulomb friction, steady-rolling predictor): the surface raised by the static deflection of the test load, the rim rotated in {step_deg:.1}° increments through {a}° (beyond one contact-patch renewal); the main force at the end corrected to the steady value of the stretched-string build-up dF/ds = slip k (1 − F/F∞) (k the static stick stiffness), fitted over the last 40 % of the roll"
    )
}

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

/// Applies the stretched-string steady value to the main force of every case with its slip;
/// the cases whose slip is too small for the formula take `F + σ̄ F'` with the mean relaxation
/// length of the others.
fn settle(cases: &mut [Rolled], slips: &[f64], k: f64, lateral: bool) {
    let mut sig = Vec::new();
    for (c, &s) in cases.iter_mut().zip(slips) {
        if s.abs() > 2e-3 {
            // the build-up runs toward the force's own sign: `slip k` takes the sign of F (the
            // stick stiffness's sign is that of the reaction to a rim offset, which for the
            // lateral offset is opposite to the force a positive slip angle builds)
            let k = k.abs() * (c.f_end * s).signum();
            let f_inf = string_steady(c.f_end, c.slope, s, k);
            let f_inf_mid = string_steady(c.f_mid, c.slope_mid, s, k);
            c.correction = f_inf - c.f_end;
            c.uncertainty = (f_inf - f_inf_mid) / f_inf.abs().max(1.0);
            c.relax = f_inf / (s * k);
            sig.push(c.relax);
        }
    }
    let mean = if sig.is_empty() { 0.0 } else { sig.iter().sum::<f64>() / sig.len() as f64 };
    for (c, &s) in cases.iter_mut().zip(slips) {
        if s.abs() <= 2e-3 {
            c.correction = mean * c.slope;
            c.relax = mean;
        }
        if lateral {
            c.fy = c.f_end + c.correction;
        } else {
            c.fx = c.f_end + c.correction;
        }
    }
}

fn rolled_curves(r: &mut VirtualTestResult, label: &str, c: &Rolled, k: usize, y: &str) {
    r.curves.push(Curve::new(label, "rolled_angle_deg", y, c.history.iter().map(|h| h[0]).collect(), c.history.iter().map(|h| h[k]).collect()));
}

/// Drum slip test: the tire at the test load on a 3.4 m drum at 10 km/h; the rim spin imposes
/// slips around free rolling (Quick: ±1 %; Full: −1, −0.5, 0, +0.5, +1 %); `kk` = slope of the
/// steady Fx(κ) at κ = 0 (quadratic least squares, ring_model::identify::slope_at_zero) with
/// κ measured from the free-rolling spin (Fx = 0), which also gives the drum's effective
/// rolling radius. Also the flat-road footprint: `a` (half contact length) and `kcx = kk/a`.
pub fn drum_slip(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = "drum-slip";
    let timer = Timer::start();
    let cfg = ScenarioConfig::default().drum;
    let fp = super::statics::footprint(tire, &TestOptions { out_dir: None, ..opts.clone() })?;
    let a = fp.value("a").unwrap_or(f64::NAN);
    let (rd, v) = (cfg.radius, cfg.speed);
    let surf = Surface::Drum { radius: rd, omega: -v / rd };
    let set = setup(tire, &surf, opts)?;
    let t3 = &set.t3;
    let delta = set.delta;
    let r_ref = t3.r0 - delta / 3.0;
    let slips: Vec<f64> = match opts.fidelity {
        Fidelity::Quick => vec![-0.01, 0.01],
        Fidelity::Full => vec![-0.01, -0.005, 0.0, 0.005, 0.01],
    };
    progress(opts, TEST, &format!("pressed {:.2} mm (stick stiffness to rim rotation {:.0} N/rad); rolling {} cases", delta * 1e3, set.k_rot, slips.len()));
    let cases: Vec<Result<(Rolled, Option<std::path::PathBuf>), FeError>> = slips
        .par_iter()
        .map(|s| roll(&set, &surf, v / r_ref * (1.0 + s), Main::Fx, (*s == slips[slips.len() / 2]).then(|| (opts, format!("drum_slip_spin_{s:+}")))))
        .collect();
    let mut out = Vec::new();
    let mut files = Vec::new();
    for (s, c) in slips.iter().zip(cases) {
        let (c, f) = c.map_err(|e| FeError::InvalidModel(format!("{TEST}: slip case {s:+}: {e}")))?;
        files.extend(f);
        out.push(c);
    }
    // steady values (stretched string) with κ from the free-rolling spin, twice (κ depends on it)
    let k_c = set.k_rot / r_ref;
    let mut s0 = zero_crossing(&slips, &out.iter().map(|c| c.f_end).collect::<Vec<_>>()).unwrap_or(0.0);
    for _ in 0..2 {
        let kappa: Vec<f64> = slips.iter().map(|s| (1.0 + s) / (1.0 + s0) - 1.0).collect();
        settle(&mut out, &kappa, k_c, false);
        s0 = zero_crossing(&slips, &out.iter().map(|c| c.fx).collect::<Vec<_>>()).ok_or_else(|| FeError::InvalidModel(format!("{TEST}: no free-rolling point")))?;
    }
    for (s, c) in slips.iter().zip(&out) {
        progress(opts, TEST, &format!("spin {:+.3}: Fx {:.1} N (end of roll {:.1}, string correction {:+.1}, σ {:.3} m), Fz {:.0} N", s, c.fx, c.f_end, c.correction, c.relax, c.fz));
    }
    let fx: Vec<f64> = out.iter().map(|c| c.fx).collect();
    let kappa: Vec<f64> = slips.iter().map(|s| (1.0 + s) / (1.0 + s0) - 1.0).collect();
    let band = kappa.iter().fold(0.0f64, |m, k| m.max(k.abs())) * 1.01;
    // quadratic least squares (≥ 3 slips), the chord for two
    let kk = if kappa.len() >= 3 { identify::slope_at_zero(&kappa, &fx, -band, band) } else { identify::slope(&kappa, &fx, -band, band) }
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: slope at zero slip failed")))?;
    let rr_drum = r_ref / (1.0 + s0);
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push(("kk".into(), kk));
    r.values.push(("a".into(), a));
    r.values.push(("kcx".into(), kk / a));
    r.info.push(("drum_effective_rolling_radius_m".into(), rr_drum));
    r.info.push(("drum_static_deflection_m".into(), delta));
    r.info.push(("free_rolling_spin_offset".into(), s0));
    r.info.push(("stick_stiffness_rim_rotation_N_per_rad".into(), set.k_rot));
    r.info.push(("max_string_correction_rel".into(), out.iter().map(|c| (c.correction / c.fx.abs().max(100.0)).abs()).fold(0.0, f64::max)));
    r.info.push(("longitudinal_relaxation_length_m".into(), out.iter().map(|c| c.relax).sum::<f64>() / out.len() as f64));
    r.info.extend(fp.info.iter().filter(|(k, _)| k != "fz_N").map(|(k, v)| (format!("road_{k}"), *v)));
    r.curves.push(Curve::new("drum: Fx(κ)", "kappa", "fx_N", kappa.clone(), fx.clone()));
    for (s, c) in slips.iter().zip(&out) {
        rolled_curves(&mut r, &format!("drum: Fx vs rolled angle, spin {s:+}"), c, 1, "fx_N");
    }
    r.curves.extend(fp.curves.iter().cloned());
    r.vtk = files;
    r.vtk.extend(fp.vtk.iter().cloned());
    r.mesh = t3.stats.clone();
    r.mesh.equations = out[0].equations;
    r.solver = solver_text(roll_step_deg(t3), opts.fidelity);
    r.notes.push(format!(
        "drum radius {rd} m, surface speed {v:.3} m/s (quasi-static: the speed only sets the kinematics), slips from the free-rolling spin (Fx = 0 at spin offset {s0:+.5}, drum rolling radius {rr_drum:.4} m)"
    ));
    r.notes.push(format!("a = {a:.4} m from the flat-road footprint at the test load; kcx = kk / a"));
    r.notes.push("fr: a quasi-static FE has no hysteresis, so no rolling resistance (not identified); Rr on the road: the steering test's free rolling".into());
    r.notes.push(format!("Newton iterations per case: {:?}", out.iter().map(|c| c.iterations).collect::<Vec<_>>()));
    r.wall_time_s = timer.secs();
    Ok(r)
}

/// Steady-state steering on the road at 8 km/h: free rolling on the flat road first (spin
/// offsets −1 %, (0,) +1 % around R0 − δ/3: Rr and the road's kk), then side slip at the thesis's
/// angles (1, 4, 6, 8, 12, 20°; Quick: 1, 4°; an angle beyond the first whose roll does not converge is left out with a note) with the spin of free rolling (Ω Rr = V cos α);
/// `kf`, `kM` = secant 0 → 1° (ring_model::identify::secant), the α = 0 values interpolated at
/// free rolling (the ±20° belts give a small ply-steer offset). `σ = kf / kl` when `opts.kl`
/// is given (from the spindle test).
pub fn steering(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = "steering";
    let timer = Timer::start();
    let cfg = ScenarioConfig::default().steer;
    let v = cfg.speed;
    let road0 = Surface::Road { velocity: [-v, 0.0, 0.0] };
    let set = setup(tire, &road0, opts)?;
    let k_lat = set.k_lat;
    let t3 = &set.t3;
    let delta = set.delta;
    let r_ref = t3.r0 - delta / 3.0;
    progress(opts, TEST, &format!("pressed {:.2} mm; stick stiffness {:.0} N/rad (rotation), {:.0} N/m (lateral)", delta * 1e3, set.k_rot, k_lat));
    // free rolling on the road
    let spins: Vec<f64> = match opts.fidelity {
        Fidelity::Quick => vec![-0.01, 0.01],
        Fidelity::Full => vec![-0.01, 0.0, 0.01],
    };
    let free: Vec<Result<(Rolled, Option<std::path::PathBuf>), FeError>> = spins.par_iter().map(|s| roll(&set, &road0, v / r_ref * (1.0 + s), Main::Fx, None)).collect();
    let mut fr = Vec::new();
    for (s, c) in spins.iter().zip(free) {
        let (c, _) = c.map_err(|e| FeError::InvalidModel(format!("{TEST}: free-rolling case {s:+}: {e}")))?;
        fr.push(c);
    }
    let k_c = set.k_rot / r_ref;
    let mut s0 = zero_crossing(&spins, &fr.iter().map(|c| c.f_end).collect::<Vec<_>>()).unwrap_or(0.0);
    for _ in 0..2 {
        let kappa: Vec<f64> = spins.iter().map(|s| (1.0 + s) / (1.0 + s0) - 1.0).collect();
        settle(&mut fr, &kappa, k_c, false);
        s0 = zero_crossing(&spins, &fr.iter().map(|c| c.fx).collect::<Vec<_>>()).ok_or_else(|| FeError::InvalidModel(format!("{TEST}: no free-rolling point on the road")))?;
    }
    for (s, c) in spins.iter().zip(&fr) {
        progress(opts, TEST, &format!("road spin {s:+.3}: Fx {:.1} N (string correction {:+.1}), Fy {:.1} N, Mz {:.2} N m", c.fx, c.correction, c.fy, c.mz));
    }
    let fxs: Vec<f64> = fr.iter().map(|c| c.fx).collect();
    let rr = r_ref / (1.0 + s0);
    let kappa: Vec<f64> = spins.iter().map(|s| (1.0 + s) / (1.0 + s0) - 1.0).collect();
    let band = kappa.iter().fold(0.0f64, |m, k| m.max(k.abs())) * 1.01;
    let kk_road = if kappa.len() >= 3 { identify::slope_at_zero(&kappa, &fxs, -band, band) } else { identify::slope(&kappa, &fxs, -band, band) };
    // α = 0 at free rolling, interpolated between the spin cases
    let interp = |y: &[f64]| -> f64 {
        let i = spins.partition_point(|&x| x < s0).clamp(1, spins.len() - 1) - 1;
        y[i] + (s0 - spins[i]) / (spins[i + 1] - spins[i]) * (y[i + 1] - y[i])
    };
    let fy0 = interp(&fr.iter().map(|c| c.fy).collect::<Vec<_>>());
    let mz0 = interp(&fr.iter().map(|c| c.mz).collect::<Vec<_>>());
    let angles: Vec<f64> = match opts.fidelity {
        Fidelity::Quick => vec![1.0, 4.0],
        Fidelity::Full => cfg.angles_deg.iter().copied().filter(|a| *a > 0.0).collect(),
    };
    let cases: Vec<Result<(Rolled, Option<std::path::PathBuf>), FeError>> = angles
        .par_iter()
        .map(|deg| {
            let al = deg.to_radians();
            let road = Surface::Road { velocity: [-v * al.cos(), v * al.sin(), 0.0] };
            roll(&set, &road, v * al.cos() / rr, Main::Fy, (*deg == 1.0).then(|| (opts, "steering_1deg".to_string())))
        })
        .collect();
    let mut rows = vec![(0.0, fy0, mz0, 0.0, opts.load, 0.0)];
    let mut files = Vec::new();
    let mut iters = Vec::new();
    let mut rolled = Vec::new();
    // kf and kM need the smallest angle; a larger angle whose roll does not converge (large
    // sliding in the patch) is left out of the Fy(α), Mz(α) curves with a note
    let mut kept = Vec::new();
    let mut dropped = Vec::new();
    for (i, (deg, c)) in angles.iter().zip(cases).enumerate() {
        match c {
            Ok((c, f)) => {
                files.extend(f);
                iters.push(c.iterations);
                rolled.push(c);
                kept.push(*deg);
            }
            Err(e) if i > 0 => {
                progress(opts, TEST, &format!("α {deg}°: left out ({e})"));
                dropped.push(format!("α {deg}° left out of the curves: the roll did not converge ({e})"));
            }
            Err(e) => return Err(FeError::InvalidModel(format!("{TEST}: slip angle {deg}°: {e}"))),
        }
    }
    let angles = kept;
    let tans: Vec<f64> = angles.iter().map(|d| d.to_radians().tan()).collect();
    settle(&mut rolled, &tans, k_lat, true);
    for (deg, c) in angles.iter().zip(&rolled) {
        progress(opts, TEST, &format!("α {deg}°: Fy {:.1} N (end of roll {:.1}, string correction {:+.1}, σ {:.3} m), Mz {:.2} N m, Fx {:.1} N, Fz {:.0} N", c.fy, c.f_end, c.correction, c.relax, c.mz, c.fx, c.fz));
        rows.push((*deg, c.fy, c.mz, c.fx, c.fz, c.correction / c.fy.abs().max(100.0)));
    }
    let a1 = rows[1].0.to_radians();
    let kf = identify::secant(0.0, rows[0].1, a1, rows[1].1);
    let km = -identify::secant(0.0, rows[0].2, a1, rows[1].2);
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push(("kf".into(), kf));
    r.values.push(("km".into(), km));
    r.values.push(("rr".into(), rr));
    if let Some(kl) = opts.kl {
        r.values.push(("sigma".into(), kf / kl));
    }
    if let Some(k) = kk_road {
        r.info.push(("kk_road_N".into(), k));
    }
    r.info.push(("ply_steer_fy0_N".into(), fy0));
    r.info.push(("mz0_Nm".into(), mz0));
    r.info.push(("static_deflection_m".into(), delta));
    r.info.push(("stick_stiffness_lateral_N_per_m".into(), k_lat));
    r.info.push(("max_string_correction_rel".into(), rows.iter().map(|r| r.5.abs()).fold(0.0, f64::max)));
    r.info.push(("lateral_relaxation_length_m".into(), rolled.first().map(|c| c.relax).unwrap_or(f64::NAN)));
    for row in &rows[1..] {
        r.info.push((format!("fy_at_{}deg_N", row.0), row.1));
        r.info.push((format!("mz_at_{}deg_Nm", row.0), row.2));
    }
    let al: Vec<f64> = rows.iter().map(|r| r.0.to_radians()).collect();
    r.curves.push(Curve::new("Fy(α)", "alpha_rad", "fy_N", al.clone(), rows.iter().map(|r| r.1).collect()));
    r.curves.push(Curve::new("Mz(α)", "alpha_rad", "mz_Nm", al.clone(), rows.iter().map(|r| r.2).collect()));
    r.curves.push(Curve::new("road: Fx(κ) around free rolling", "kappa", "fx_N", kappa, fxs));
    for (deg, c) in angles.iter().zip(&rolled) {
        rolled_curves(&mut r, &format!("steering: Fy vs rolled angle, α {deg}°"), c, 2, "fy_N");
    }
    r.vtk = files;
    r.mesh = t3.stats.clone();
    r.mesh.equations = fr[0].equations;
    r.solver = solver_text(roll_step_deg(t3), opts.fidelity);
    r.notes.push(format!("road speed {v:.3} m/s (8 km/h; quasi-static), free rolling radius on the road Rr = {rr:.4} m (spin offset {s0:+.5} from R0 − δ/3)"));
    r.notes.push(format!("kf, kM: secant 0 → {}° with the α = 0 values at free rolling (ply steer Fy0 = {fy0:.1} N)", rows[1].0));
    r.notes.push(format!("Newton iterations per angle: {iters:?}"));
    r.notes.extend(dropped);
    r.wall_time_s = timer.secs();
    Ok(r)
}

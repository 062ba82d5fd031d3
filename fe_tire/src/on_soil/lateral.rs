//! Spindle lateral test on soil (kl,tot,soil, cl,soil; Slade 2009, §5–§6: "lateral spindle test on
//! soil, 5 kN", thesis readings y_ss = 24.8 mm, peaks 5.97 / 4.20 mm).
//!
//! Procedure (full model: the lateral load breaks the mid-plane symmetry). The inflated FE tire
//! stands on the soil block, the rim a rigid body of mass `ma` free in y and z (x and the
//! rotations held, upright). Pseudo-time: t 0 → 1 gravity on soil and tire; then the rim
//! pressed to the test load through the stiff vertical spring of `sinkage::Z_STIFFNESS`
//! (displacement control, `traction::press_to_load`: a dead load fails to converge near the
//! soil's limit load, and pressing through the soft suspension inverted an element at 18.9 kN
//! and stalled at 30 kN), the spring then swapped for the soft suspension carrying the same
//! force (`traction::press_and_hold`: an almost constant vertical load from then on); then
//! the lateral spindle force 0 → F (5 kN, applied through a stiff lateral spring from a
//! driven node moved until the spring carries F ± 1 %, approached from below:
//! `traction::drive_to_force`; `ScenarioConfig::spindle.force`); static Newton throughout. Then the force is removed and
//! the free lateral vibration of the rim is integrated by HHT-α (same α and Newton tolerance as
//! the road spindle test of `tire::dynamic`), the rubber's loss factor as Rayleigh β at the
//! estimated frequency (`tire::common::set_loss_frequency`), the soil without viscous damping
//! (it dissipates plastically).
//!
//! Identification:
//! - `kl_tot_soil = F / y_ss` (static lateral hub displacement under F, from the loaded state);
//! - free vibration: the plastic soil does not return the hub to its start, so the equilibrium
//!   the oscillation decays to, `y_eq`, is estimated from the release point and the next two
//!   extrema of a geometrically decaying half-cycle sequence (`y_eq = (y0 y2 − y1²)/(y0 + y2 −
//!   2 y1)`); the two first troughs below `y_eq` (half a period and one and a half periods after
//!   release, which halves the simulated time against two maxima) are the two consecutive peaks
//!   of `ring_model::identify::free_vibration` (log decrement δ → ξ = δ/√(4π² + δ²) → ωn);
//!   `cl_soil = ξ · 2 mtot ωn` (`FreeVibration::damping(mtot)`, exactly as the road spindle
//!   test), mtot = ma + mb; the variant `2 ξ √(kl,tot,soil · mtot)`
//!   (`identify::damping_from_ratio`) and `ωn² mtot` are reported as info.

use super::rig::{self, RigSpec, RimFreedom, SoilRig};
use super::sinkage::{Z_STIFFNESS, block_spec, settle, stage_error, tolerance as tol_of, travel_step};
use super::traction::{POLISH_TOL, SUSPENSION, polish, press_and_hold};
use crate::soil::file::{Soil, SoilModel};
use crate::tire::dynamic::{HHT_ALPHA, dyn_tolerance};
use crate::tire::{FeTire, Fidelity, TestOptions, Tire3d, Tire3dOptions};
use crate::vtest::progress;
use crate::vtest::record::{RunStats, VirtualTestResult, curve, new_result};
use fe_engine::DynamicStep;
use fe_engine::error::{FeError, Result};
use fe_engine::model::Amplitude;
use ring_model::identify;
use ring_model::params::SoilParams;
use ring_model::virtual_tests::config::ScenarioConfig;
use std::f64::consts::PI;
use std::ops::ControlFlow;

/// Equilibrium of a decaying oscillation from three consecutive extrema (release, first
/// trough, next crest): the geometric half-cycle decay `(y1 − e)/(y0 − e) = (y2 − e)/(y1 − e)`.
pub fn equilibrium_from_extrema(y0: f64, y1: f64, y2: f64) -> Option<f64> {
    let d = y0 + y2 - 2.0 * y1;
    (d.abs() > 1e-15).then(|| (y0 * y2 - y1 * y1) / d)
}

/// The free vibration after the release (record `yd` at times `td`, `yd[0]` the static
/// displacement at release `t_rel`) and the equilibrium it decays to: `y_eq` from the release
/// point, the first trough and the next crest ([`equilibrium_from_extrema`]), then the first two
/// troughs below `y_eq`. `None` until the record has all of them (a prefix of a longer record
/// gives the same answer as the whole).
fn release_response(td: &[f64], yd: &[f64], t_rel: f64) -> Option<(identify::FreeVibration, f64)> {
    let trough = (1..yd.len().saturating_sub(1)).find(|&i| yd[i] <= yd[i - 1] && yd[i] < yd[i + 1])?;
    let crest = (trough + 1..yd.len() - 1).find(|&i| yd[i] >= yd[i - 1] && yd[i] > yd[i + 1])?;
    let y_eq = equilibrium_from_extrema(yd[0], yd[trough], yd[crest])
        .filter(|e| e.is_finite() && *e < yd[0] && *e > yd[trough])?;
    let neg: Vec<f64> = yd.iter().map(|v| -v).collect();
    identify::free_vibration(td, &neg, -y_eq, t_rel).map(|fv| (fv, y_eq))
}

/// The lateral spring's force: `kt (y_driver − y_hub)`.
fn measure_force(s: &fe_engine::Simulation, kt: f64, driver: usize, body: usize) -> f64 {
    kt * (s.state.u[3 * driver + 1] - s.state.q[body][1])
}

/// The spindle rig on soil: the 3D tire with the fine hoop window extended 15° both ways, its
/// rim of mass `ma` free in y and z, pressed through the stiff vertical spring from a driven
/// node and pulled laterally by `force` through a lateral spring from another, on the full soil
/// block.
fn lateral_rig(
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
    force: f64,
) -> Result<(Tire3d, RigSpec, SoilRig)> {
    let ma = tire.desc.rim_mass;
    let t3 = tire.model_3d(&Tire3dOptions {
        window_ahead_deg: 15.0,
        window_behind_deg: 15.0,
        ..Default::default()
    })?;
    let block = block_spec(opts.fidelity, [-0.7, 0.7], [-0.36, 0.36], false);
    let freedom = RimFreedom {
        tow_y: Some(Amplitude::Table(vec![(0.0, 0.0)])),
        mass: ma,
        tow_z: Some(Amplitude::Table(vec![(0.0, 0.0), (1.0, 0.0)])),
        z_stiffness: Z_STIFFNESS,
        ..Default::default()
    };
    let spec = RigSpec {
        lateral: force,
        ..RigSpec::new(block, freedom, opts)
    };
    let r = rig::build(&t3, soil, model, &spec)?;
    Ok((t3, spec, r))
}

/// The lateral stage: the spindle force through the stiff lateral spring (stiffness `kt`) from
/// the driven node, moved until the spring carries `force` ± 1 %, approached from below; the
/// static record (hub y from `y0`, spring force) and the driven steps.
fn lateral_stage(
    r: &mut SoilRig,
    opts: &TestOptions,
    force: f64,
    kt: f64,
    y0: f64,
    tol: f64,
) -> Result<(Vec<(f64, f64)>, usize)> {
    const TEST: &str = super::SoilTest::SpindleLateralSoil.name();
    let body = r.info.body;
    let driver = r.info.driver_node;
    let dy_i = super::traction::drv_index(r, 1)?;
    let t_lat = r.sim.state.time;
    if let Amplitude::Table(tab) = &mut r.sim.model.dirichlet[dy_i].amplitude {
        tab.push((t_lat, 0.0));
    }
    let stat = std::cell::RefCell::new(vec![(0.0, 0.0)]);
    let measure = |s: &fe_engine::Simulation| {
        let f = measure_force(s, kt, driver, body);
        let p = (s.state.q[body][1] - y0, f);
        let mut c = stat.borrow_mut();
        if c.last() != Some(&p) {
            c.push(p);
        }
        f
    };
    let drive = super::traction::Drive {
        component: 1,
        sign: 1.0,
        target: force,
        band: 0.01,
        measure: &measure,
        // ≈ 60 % of the force on the stiffest first secant seen (≈ 2e5 N/m at 30 kN)
        first: 0.6 * force / 2e5,
        max_step: 0.025,
        sub_len: 0.006,
        // the first 5 mm sub-increment of the driven node (the patch sheared from stick to
        // slip at once) failed after 23 iterations and cut back to 0.4 mm; 69 of the lateral
        // stage's 159 Newton iterations were in failed increments
        first_sub_len: 0.002,
        k_floor: 2e4,
        polish: Some(POLISH_TOL),
    };
    let n_lat = super::traction::drive_to_force(r, TEST, "lateral force", &drive, tol, |_, f| {
        progress(
            opts,
            TEST,
            &format!(
                "lateral: spindle force {f:.0} N, hub y {:.3} mm",
                stat.borrow().last().map_or(0.0, |p| p.0) * 1e3
            ),
        );
    })?;
    let stat = stat.into_inner();
    Ok((stat, n_lat))
}

/// The equilibrium of tire + rim in y after the lateral stage: whether Newton, continued to
/// [`POLISH_TOL`], got there, and the spring's force minus the soil's (contact) lateral force.
fn lateral_equilibrium(r: &mut SoilRig, kt: f64, driver: usize, tol: f64, opts: &TestOptions) -> (bool, f64) {
    const TEST: &str = super::SoilTest::SpindleLateralSoil.name();
    let body = r.info.body;
    // equilibrium check of tire + rim in y: the spring's force against the soil's (contact)
    // lateral force, after Newton is continued to POLISH_TOL (a polish that stagnates keeps
    // the 1e-3 state, and this says so)
    let polished = polish(r, POLISH_TOL);
    let imb = measure_force(&r.sim, kt, driver, body) + r.sample().force[1];
    progress(
        opts,
        TEST,
        &format!(
            "lateral equilibrium: spring − soil Fy {imb:.0} N ({})",
            if polished {
                format!("polished to {POLISH_TOL:.0e}")
            } else {
                format!("at {tol:.0e}: the polish stagnated")
            }
        ),
    );
    (polished, imb)
}

/// The free vibration after the release: the record (time, hub y from `y0`) from the release
/// time, the window, the step and the loss frequency used, the steps taken and the time
/// simulated.
struct Release {
    td: Vec<f64>,
    yd: Vec<f64>,
    t_rel: f64,
    t_free: f64,
    dt: f64,
    f_est: f64,
    n_steps: usize,
    t_sim: f64,
}

/// The release: the lateral spring `ts` removed, the rubber's loss factor at the estimated
/// frequency of `kl_tot` on `mtot` (the soil undamped), HHT-α until the record has two
/// troughs (or the 1.9-period window ends); `hub` = (y0, y_ss), `k_m` = (kl_tot, mtot).
fn release(
    r: &mut SoilRig,
    tire: &FeTire,
    opts: &TestOptions,
    ts: usize,
    hub: (f64, f64),
    k_m: (f64, f64),
    t0: std::time::Instant,
) -> Result<Release> {
    const TEST: &str = super::SoilTest::SpindleLateralSoil.name();
    let body = r.info.body;
    let (y0, y_ss) = hub;
    let (kl_tot, mtot) = k_m;
    // release: the lateral spring removed, free vibration
    r.sim.model.springs[ts].stiffness[1] = 0.0;
    let f_est = (kl_tot / mtot).sqrt() / (2.0 * PI);
    crate::tire::common::set_loss_frequency(&mut r.sim.model, &tire.desc, f_est);
    for s in r.sim.model.sections.iter_mut() {
        if s.block == "soil" {
            s.beta = 0.0;
        }
    }
    let spp = match opts.fidelity {
        Fidelity::Quick => 14.0,
        Fidelity::Full | Fidelity::Fine => 28.0,
    };
    let dt = opts.dt.unwrap_or(1.0 / (f_est * spp));
    // two troughs: at ≈ T/2 and 3T/2 (the soil's moving mass lowers the frequency: margin)
    let t_free = 1.9 / f_est;
    let t_rel = r.sim.state.time;
    let (mut td, mut yd) = (vec![t_rel], vec![y_ss]);
    let step = DynamicStep {
        t_end: t_rel + t_free,
        dt,
        dt_min: dt * 1e-4,
        alpha: HHT_ALPHA,
        max_iterations: 25,
        tolerance: dyn_tolerance(opts.fidelity),
        initial_acceleration: false,
    };
    // ends as soon as the record has what is measured (the rest of the window is simulated
    // only when it has not: a slower oscillation than estimated, or no geometric decay)
    let n_steps = r
        .sim
        .solve_dynamic_until(&step, |s| {
            td.push(s.state.time);
            yd.push(s.state.q[body][1] - y0);
            Ok(if release_response(&td, &yd, t_rel).is_some() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            })
        })
        .map_err(|e| stage_error(TEST, "release (HHT-α)", e))?
        .len();
    let t_sim = r.sim.state.time - t_rel;
    progress(
        opts,
        TEST,
        &format!(
            "released: {n_steps} steps, {:.3} s simulated ({:.1} s)",
            t_sim,
            t0.elapsed().as_secs_f64()
        ),
    );
    Ok(Release {
        td,
        yd,
        t_rel,
        t_free,
        dt,
        f_est,
        n_steps,
        t_sim,
    })
}

/// The free vibration of the release record and its equilibrium: from three consecutive
/// extrema when the decay is geometric, else about the mean of the record's last quarter;
/// with how the equilibrium was found and whether the release ended at the second trough.
fn release_vibration(
    td: &[f64],
    yd: &[f64],
    t_rel: f64,
    t_free: f64,
) -> Result<(identify::FreeVibration, f64, &'static str, &'static str)> {
    const TEST: &str = super::SoilTest::SpindleLateralSoil.name();
    // `ended`: the release ended at the second trough (else the whole window was simulated)
    Ok(match release_response(td, yd, t_rel) {
        Some((fv, e)) => (
            fv,
            e,
            "three consecutive extrema (geometric decay)",
            "ended at the second trough, ",
        ),
        None => {
            let tail = yd[yd.len() * 3 / 4..].iter().sum::<f64>() / (yd.len() - yd.len() * 3 / 4) as f64;
            let neg: Vec<f64> = yd.iter().map(|v| -v).collect();
            let fv = identify::free_vibration(td, &neg, -tail, t_rel).ok_or_else(|| {
                FeError::InvalidModel(format!(
                    "{TEST} (release): fewer than two troughs of the lateral free vibration in {t_free:.3} s"
                ))
            })?;
            (fv, tail, "mean of the last quarter of the record", "")
        }
    })
}

/// Spindle lateral test on soil (see the module documentation).
pub fn spindle_lateral_soil(
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
) -> Result<VirtualTestResult> {
    const TEST: &str = super::SoilTest::SpindleLateralSoil.name();
    let t0 = std::time::Instant::now();
    let force = ScenarioConfig::default().spindle.force;
    let (ma, mb) = (tire.desc.rim_mass, tire.masses.total);
    let mtot = ma + mb;
    let (t3, spec, mut r) = lateral_rig(tire, soil, model, opts, force)?;
    let body = r.info.body;
    let ts = r.info.tow_spring;
    let kt = r.sim.model.springs[ts].stiffness[1];
    settle(&mut r).map_err(|e| stage_error(TEST, "gravity", e))?;
    let w0 = r.sample().force[2];
    let tol = tol_of(opts.fidelity);
    // pressed through the stiff vertical spring (displacement control, as load_sinkage: through
    // the soft suspension the pressing inverted an element at 18.9 kN and stalled at 30 kN),
    // then the spring swapped for the soft suspension carrying the same force, so that the
    // lateral stage and the release run under an almost constant vertical load
    let loaded = press_and_hold(&mut r, TEST, opts.load, w0, travel_step(opts.fidelity), tol, opts)?;
    let y0 = r.sim.state.q[body][1];
    progress(
        opts,
        TEST,
        &format!(
            "loaded: Fz {:.0} N, sinkage {:.1} mm ({:.1} s)",
            loaded.force[2] - w0,
            loaded.sinkage * 1e3,
            t0.elapsed().as_secs_f64()
        ),
    );
    // the spindle force through the stiff lateral spring from the driven node: displacement
    // control (a dead lateral load leaves the rim's y to the patch friction alone, and Newton
    // diverges in the first increment); the driven node moved until the spring carries F ± 1 %,
    // approached from below (`drive_to_force`: an overshoot preloads the plastic soil)
    let driver = r.info.driver_node;
    let (stat, n_lat) = lateral_stage(&mut r, opts, force, kt, y0, tol)?;
    let (polished, imb) = lateral_equilibrium(&mut r, kt, driver, tol, opts);
    let f_now = measure_force(&r.sim, kt, driver, body);
    let force = f_now;
    let lat = r.sample();
    let y_ss = r.sim.state.q[body][1] - y0;
    if y_ss.is_nan() || y_ss <= 0.0 {
        return Err(FeError::InvalidModel(format!(
            "{TEST} (lateral force): the hub did not move along the force (y = {y_ss:.3e} m)"
        )));
    }
    let kl_tot = force / y_ss;
    let static_s = t0.elapsed().as_secs_f64();
    progress(
        opts,
        TEST,
        &format!(
            "static: y_ss {:.3} mm, kl_tot_soil {:.0} N/m, soil Fy {:.0} N ({static_s:.1} s)",
            y_ss * 1e3,
            kl_tot,
            lat.force[1]
        ),
    );
    let mut vtk_files: Vec<std::path::PathBuf> = crate::vtest::vtk(opts, &r.sim, "spindle_lateral_soil_static")?
        .into_iter()
        .collect();
    let Release {
        td,
        yd,
        t_rel,
        t_free,
        dt,
        f_est,
        n_steps,
        t_sim,
    } = release(&mut r, tire, opts, ts, (y0, y_ss), (kl_tot, mtot), t0)?;
    vtk_files.extend(crate::vtest::vtk(opts, &r.sim, "spindle_lateral_soil_end")?);
    let (fv, y_eq, eq_how, ended) = release_vibration(&td, &yd, t_rel, t_free)?;
    let cl = fv.damping(mtot);
    let stats = RunStats::from_sim(&r.sim, t0.elapsed().as_secs_f64());
    let mut res = new_result(TEST, &soil.name, opts.load);
    res.values.push((SoilParams::KL_TOT_SOIL.into(), kl_tot));
    res.values.push((SoilParams::CL_SOIL.into(), cl));
    res.thesis_method.push((SoilParams::CL_SOIL.into(), cl));
    res.info.push(("spindle_soil_static_y_m".into(), y_ss));
    res.info.push(("spindle_soil_equilibrium_after_release_m".into(), y_eq));
    res.info.push(("spindle_soil_xi".into(), fv.xi));
    res.info.push(("spindle_soil_log_decrement".into(), fv.delta));
    res.info.push(("spindle_soil_frequency_Hz".into(), fv.frequency_hz()));
    res.info.push(("spindle_soil_omega_n_rad_per_s".into(), fv.omega_n));
    res.info.push(("spindle_soil_peak1_m".into(), fv.x1));
    res.info.push(("spindle_soil_peak2_m".into(), fv.x2));
    res.info.push((
        "kl_tot_soil_dynamic_omega2_mtot_N_per_m".into(),
        fv.omega_n * fv.omega_n * mtot,
    ));
    res.info.push((
        "cl_soil_2xi_sqrt_k_m_N_s_per_m".into(),
        identify::damping_from_ratio(fv.xi, kl_tot, mtot),
    ));
    res.info.push(("sinkage_loaded_m".into(), loaded.sinkage));
    res.info.push(("fz_loaded_N".into(), loaded.force[2] - w0));
    res.info.push(("soil_fy_at_static_N".into(), lat.force[1]));
    res.info.push(("fz_at_static_N".into(), lat.force[2] - w0));
    res.info.push(("lateral_balance_residual_N".into(), imb));
    res.info
        .push(("lateral_polished".into(), if polished { 1.0 } else { 0.0 }));
    res.info.push(("mtot_kg".into(), mtot));
    res.info.push(("static_part_wall_time_s".into(), static_s));
    res.curves.push(curve(
        "spindle lateral on soil: static force vs hub y",
        "rim_y_m",
        "fy_N",
        &stat,
    ));
    let hist: Vec<(f64, f64)> = td.iter().map(|t| t - t_rel).zip(yd.iter().copied()).collect();
    res.curves.push(curve(
        "spindle lateral on soil: rim y after release",
        "time_s",
        "rim_y_m",
        &hist,
    ));
    res.mesh = stats.mesh_on_tire(opts.fidelity.name(), &t3.stats);
    res.solver = format!(
        "static Newton (line search, cutback; gravity 2 increments, pressed to the load through a {Z_STIFFNESS:.0e} N/m vertical spring, then held by a {SUSPENSION:.0e} N/m suspension spring carrying the same force, spindle force through a {kt:.0e} N/m lateral spring from a driven node in {n_lat} steps (approached from below, ±1 %), tolerance {tol:.0e}), then implicit HHT-α (α = {HHT_ALPHA}) Δt = {:.2} ms over {t_sim:.3} s ({n_steps} steps, {ended}window {:.3} s; Newton tolerance {:.0e}); rubber loss factor as Rayleigh β at f = {f_est:.2} Hz, soil undamped (plastic dissipation only)",
        dt * 1e3,
        t_free,
        dyn_tolerance(opts.fidelity)
    );
    res.notes.push(format!(
        "kl_tot_soil = F / y_ss with F = {force:.0} N at the spindle, y_ss from the loaded state; rim mass ma = {ma} kg free in y and z, upright; mtot = ma + mb = {mtot:.2} kg"
    ));
    res.notes.push(format!(
        "cl_soil = ξ · 2 mtot ωn (FreeVibration::damping, as the road spindle test) from the first two troughs after release measured from the post-release equilibrium y_eq = {:.3} mm ({eq_how}); the plastic soil keeps a residual offset",
        y_eq * 1e3
    ));
    res.notes.push(super::sinkage::block_note(
        soil,
        model,
        "full model",
        &spec.block,
        &stats,
    ));
    res.vtk = vtk_files;
    res.wall_time_s = stats.wall_time_s;
    Ok(res)
}

#[cfg(test)]
mod tests {
    #[test]
    fn equilibrium_of_a_geometric_decay() {
        // e = 0.3, ratio −0.6 per half cycle
        let e = 0.3;
        let y0 = 1.0;
        let y1 = e + (y0 - e) * -0.6;
        let y2 = e + (y1 - e) * -0.6;
        assert!((super::equilibrium_from_extrema(y0, y1, y2).unwrap() - e).abs() < 1e-12);
    }

    /// The release's analysis on a sampled damped oscillation about an offset equilibrium:
    /// `None` until the second trough below it is recorded, then the answer of the whole
    /// record (the early end changes nothing); ξ and the equilibrium are those of the signal.
    #[test]
    fn release_response_of_a_prefix_is_that_of_the_whole_record() {
        let (xi, f, y_eq, y_ss): (f64, f64, f64, f64) = (0.04, 9.0, 0.024, 0.045);
        let wn = 2.0 * std::f64::consts::PI * f;
        let wd = wn * (1.0 - xi * xi).sqrt();
        let dt = 1.0 / (f * 30.0);
        let td: Vec<f64> = (0..120).map(|k| k as f64 * dt).collect();
        // released at rest from y_ss: y = y_eq + (y_ss − y_eq) e^{−ξωn t}(cos ωd t + ξωn/ωd sin ωd t)
        let yd: Vec<f64> = td
            .iter()
            .map(|&t| y_eq + (y_ss - y_eq) * (-xi * wn * t).exp() * ((wd * t).cos() + xi * wn / wd * (wd * t).sin()))
            .collect();
        let whole = super::release_response(&td, &yd, 0.0).expect("two troughs in four periods");
        let first = (3..=yd.len())
            .find(|&n| super::release_response(&td[..n], &yd[..n], 0.0).is_some())
            .unwrap();
        // the second trough is at 1.5 periods: the prefix ends one sample after it
        assert!(
            (td[first - 1] - 1.5 / f).abs() < 2.0 * dt,
            "stopped at {} s",
            td[first - 1]
        );
        let (fv, e) = super::release_response(&td[..first], &yd[..first], 0.0).unwrap();
        assert_eq!((fv.xi, fv.x1, fv.x2, e), (whole.0.xi, whole.0.x1, whole.0.x2, whole.1));
        // a geometric decay of the half-cycle extrema: the equilibrium is exact to the
        // sampling of the extrema (30 samples a period), ξ within 3 %
        assert!((e - y_eq).abs() < 0.01 * (y_ss - y_eq), "y_eq {e}");
        assert!((fv.xi / xi - 1.0).abs() < 0.03, "ξ {}", fv.xi);
    }
}

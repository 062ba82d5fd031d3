//! The test procedures.

use super::{Context, History, Kind, Plot, Quantity, Report, TestError};
use crate::equilibrium::Targets;
use crate::identify::{FreeVibration, damping_from_ratio, free_vibration, series_remainder, slope_at_zero};
use crate::model::{Constraints, RimState};
use crate::params::GRAVITY;
use crate::rig::{Dof, DrumSpec, Rig, RigConfig, RigLoads, RigSample, RigState, RimDofs, Spin, Suspension};
use crate::terrain::{
    Drum, Flat, Profile, Terrain, cleat as cleat_profile, interp_samples, iso8608_profile, read_profile_csv,
};

/// Half-cosine ramp from 0 at `t0` to 1 at `t1`.
pub fn ramp(t: f64, t0: f64, t1: f64) -> f64 {
    if t <= t0 {
        0.0
    } else if t >= t1 {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * (t - t0) / (t1 - t0)).cos())
    }
}

/// Keys of the surface-dependent parameters: the rigid-road names or their `_soil` versions.
struct Keys {
    ktot: &'static str,
    kl: &'static str,
    cl: &'static str,
    kk: &'static str,
    fr: &'static str,
    kf: &'static str,
    km: &'static str,
    sigma: &'static str,
}

fn keys(ctx: &Context) -> Keys {
    if ctx.model.on_soil() {
        Keys {
            ktot: "ktot_soil",
            kl: "kl_tot_soil",
            cl: "cl_soil",
            kk: "kk_soil",
            fr: "fr_soil",
            kf: "kf_soil",
            km: "km_soil",
            sigma: "sigma_soil",
        }
    } else {
        Keys {
            ktot: "ktot",
            kl: "kl",
            cl: "cl",
            kk: "kk",
            fr: "fr",
            kf: "kf",
            km: "km",
            sigma: "sigma",
        }
    }
}

/// The rim carrying the test load in a steady state (at rest, or rolling freely at `vx`, `vy`).
fn steady<T: Terrain + ?Sized>(
    ctx: &Context,
    terrain: &T,
    vx: f64,
    vy: f64,
    rolling: bool,
    test: &'static str,
) -> Result<RigState, TestError> {
    let rim = RimState {
        vx,
        vy,
        ..RimState::default()
    };
    let targets = Targets {
        wheel_load: Some(ctx.test_load()),
        drive_torque: if rolling { Some(0.0) } else { None },
    };
    let (belt, r) = ctx
        .model
        .equilibrium(&rim, terrain, targets)
        .map_err(|source| TestError::Equilibrium { test, source })?;
    Ok(RigState {
        belt,
        rim: RimDofs {
            vx: r.vx,
            vy: r.vy,
            z: r.z,
            spin: r.spin,
            ..RimDofs::default()
        },
    })
}

fn mean_between(t: &[f64], x: &[f64], a: f64, b: f64) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (&ti, &xi) in t.iter().zip(x) {
        if ti >= a && ti < b {
            s += xi;
            n += 1;
        }
    }
    if n == 0 { f64::NAN } else { s / n as f64 }
}

fn no_result(test: &'static str, reason: impl Into<String>) -> TestError {
    TestError::NoResult {
        test,
        reason: reason.into(),
    }
}

fn finish(
    ctx: &Context,
    test: &str,
    quantities: Vec<Quantity>,
    history: History,
    plot: Plot,
    notes: Vec<String>,
) -> Report {
    let history = if ctx.keep_history { history } else { History::default() };
    Report {
        test: test.to_string(),
        surface: ctx.surface().to_string(),
        quantities,
        lists: Vec::new(),
        history,
        plot,
        notes,
    }
}

fn col<'h>(h: &'h History, name: &str) -> &'h [f64] {
    h.column(name).unwrap_or(&[])
}

// ---------------------------------------------------------------------------------------------
// Vertical

/// Drop test: the whole tire held `height` above the surface, the test load applied to the rim,
/// released. ktot from the static deflection (rim height at zero load minus at the test load),
/// ξtot from the log decrement of the hub's first two peaks after impact, `Ctot = 2 ξ √(ktot m_tot)`.
pub fn drop(ctx: &Context) -> Result<Report, TestError> {
    const TEST: &str = "drop";
    let m = &ctx.model;
    let t = &m.tire;
    let load = ctx.test_load();
    let cfg = &ctx.config.drop;
    let k = keys(ctx);
    let config = RigConfig {
        z: Dof::Free(t.ma),
        ..RigConfig::fixed(Constraints::FREE)
    };
    let rig = Rig::new(m, config, &Flat::GROUND);
    let eq = |w: f64| {
        m.equilibrium(
            &RimState::default(),
            &Flat::GROUND,
            Targets {
                wheel_load: Some(w),
                drive_torque: None,
            },
        )
        .map(|(_, r)| r.z)
        .map_err(|source| TestError::Equilibrium { test: TEST, source })
    };
    let (z_eq, z0) = (eq(load)?, eq(0.0)?);
    let mut s = RigState::default();
    s.rim.z = t.r0 + cfg.height;
    let applied = -(load - t.ma * GRAVITY);
    let mut h = History::new(&["time_s", "rim_z_m", "deflection_m", "fz_contact_N", "wheel_fz_N"]);
    rig.run(
        &mut s,
        cfg.duration,
        ctx.dt,
        ctx.max_step,
        |_, _| RigLoads {
            rim_force: [0.0, 0.0, applied],
            ..RigLoads::default()
        },
        |p: &RigSample| {
            h.push(&[
                p.t,
                p.state.rim.z,
                z0 - p.state.rim.z,
                p.tire.fz_contact,
                p.tire.force[2],
            ])
        },
    );
    let ktot = load / (z0 - z_eq);
    let time = col(&h, "time_s");
    let t_contact = time
        .iter()
        .zip(col(&h, "fz_contact_N"))
        .find(|(_, f)| **f > 0.0)
        .map(|(t, _)| *t)
        .ok_or_else(|| no_result(TEST, "the tire never touched the surface"))?;
    let compression: Vec<f64> = col(&h, "rim_z_m").iter().map(|z| z_eq - z).collect();
    let fv = free_vibration(time, &compression, 0.0, t_contact)
        .ok_or_else(|| no_result(TEST, "fewer than two peaks after impact; lengthen the run"))?;
    let mtot = t.ma + t.mb;
    let ctot = damping_from_ratio(fv.xi, ktot, mtot);
    let mut q = vec![Quantity::param(
        k.ktot,
        ktot,
        &ctx.resolved,
        Kind::Stiffness,
        "drop: static load over static deflection from the resting tire",
    )];
    let set_ctot = super::set_value(&ctx.resolved, "ctot").filter(|c| *c > 0.0);
    let set_ktot = super::set_value(&ctx.resolved, k.ktot).unwrap_or(ktot);
    q.push(Quantity::other(
        "xi_tot",
        "ξtot",
        "-",
        fv.xi,
        set_ctot.map(|c| c / (2.0 * (set_ktot * mtot).sqrt())),
        Kind::BiasedDamping,
        "drop: log decrement of the hub's first two peaks after impact",
    ));
    if !m.on_soil() {
        let mut c = Quantity::param(
            "ctot",
            ctot,
            &ctx.resolved,
            Kind::BiasedDamping,
            "drop: Ctot = 2 ξtot sqrt(ktot mtot)",
        );
        c.set_value = set_ctot;
        q.push(c);
    }
    q.push(Quantity::other(
        "bounce_frequency_Hz",
        "f",
        "Hz",
        fv.frequency_hz(),
        None,
        Kind::Info,
        "drop: damped frequency of the hub bounce",
    ));
    let mut notes = vec![format!(
        "The ring model's hub bounces mostly on the sidewall (rim on kbz, belt held by the stiff kvr): its {:.1} Hz mode has its own damping ratio, so the single-mass formula Ctot = 2 ξ sqrt(ktot mtot) does not return the set's Ctot.",
        fv.frequency_hz()
    )];
    if m.on_soil() {
        notes.push("On soil the tread damper acts through the soil spring with weight (ksoil/(kvr + ksoil))² ≈ 4e-4 and the thesis gives the soil spring no damper (csoil = 0): the bounce on soil is practically undamped. Set csoil, or use soil_model = \"bekker\", for a dissipative soil.".to_string());
    }
    Ok(finish(
        ctx,
        TEST,
        q,
        h,
        Plot {
            title: format!("Drop test on {}", ctx.surface()),
            x: "time_s".into(),
            ys: vec!["deflection_m".into()],
            ..Plot::default()
        },
        notes,
    ))
}

/// Tread drop test: the tread band alone (mass mtread, its inside held rigid) on the residual
/// spring kvr/cvr, held `tread_height` above the surface (default 0: touching) with the test load
/// applied, released.
/// kvr from the static deflection, ξtread from the log decrement, `cvr = 2 ξ √(kvr m_tread)`.
pub fn tread_drop(ctx: &Context) -> Result<Report, TestError> {
    const TEST: &str = "tread-drop";
    #[derive(Clone, Copy)]
    struct Tread {
        z: f64,
        v: f64,
    }
    impl crate::integrate::OdeState for Tread {
        fn axpy(&self, h: f64, d: &Self) -> Self {
            Tread {
                z: self.z + h * d.z,
                v: self.v + h * d.v,
            }
        }
    }
    let m = &ctx.model;
    let t = &m.tire;
    let load = ctx.test_load();
    let cfg = &ctx.config.drop;
    let mass = t.mtread;
    // static: F_n(ρ) = load + m g; the quasi-static vertical stiffness under the tread
    let k = m.contact_vertical_stiffness();
    let force = |s: &Tread| m.normal_force(t.r0 - s.z, -s.v, 0.0).0;
    let rates = |s: &Tread| Tread {
        z: s.v,
        v: (force(s) - load) / mass - GRAVITY,
    };
    let z_eq = t.r0 - (load + mass * GRAVITY) / k;
    let z0 = t.r0 - mass * GRAVITY / k;
    let mut s = Tread {
        z: t.r0 + cfg.tread_height,
        v: 0.0,
    };
    let mut h = History::new(&["time_s", "tread_z_m", "deflection_m", "fz_contact_N"]);
    let n = (cfg.duration / ctx.dt).round() as usize;
    let sub = crate::integrate::substeps(ctx.dt, ctx.max_step);
    let hh = ctx.dt / sub as f64;
    h.push(&[0.0, s.z, z0 - s.z, force(&s)]);
    for i in 0..n {
        for j in 0..sub {
            let tt = i as f64 * ctx.dt + j as f64 * hh;
            s = crate::integrate::rk4(tt, &s, hh, |_, x| rates(x));
        }
        h.push(&[(i + 1) as f64 * ctx.dt, s.z, z0 - s.z, force(&s)]);
    }
    let time = col(&h, "time_s");
    let t_contact = time
        .iter()
        .zip(col(&h, "fz_contact_N"))
        .find(|(_, f)| **f > 0.0)
        .map(|(t, _)| *t)
        .unwrap_or(0.0);
    let compression: Vec<f64> = col(&h, "tread_z_m").iter().map(|z| z_eq - z).collect();
    let fv = free_vibration(time, &compression, 0.0, t_contact)
        .ok_or_else(|| no_result(TEST, "fewer than two peaks after impact; lengthen the run"))?;
    let kvr = load / (z0 - z_eq);
    let cvr = damping_from_ratio(fv.xi, kvr, mass);
    let kkey = if m.on_soil() { "kvr_soil" } else { "kvr" };
    let mut q = vec![
        Quantity::param(
            "kvr",
            kvr,
            &ctx.resolved,
            Kind::Stiffness,
            "tread drop: static load over static deflection",
        ),
        Quantity::param(
            "cvr",
            cvr,
            &ctx.resolved,
            Kind::Damping,
            "tread drop: cvr = 2 ξtread sqrt(kvr mtread)",
        ),
        Quantity::other(
            "xi_tread",
            "ξtread",
            "-",
            fv.xi,
            Some(t.cvr / (2.0 * (t.kvr * mass).sqrt())),
            Kind::Damping,
            "tread drop: log decrement of the first two peaks",
        ),
        Quantity::other(
            "tread_frequency_Hz",
            "f",
            "Hz",
            fv.frequency_hz(),
            None,
            Kind::Info,
            "tread drop: damped frequency",
        ),
    ];
    if m.on_soil() {
        // on soil the spring under the tread is kvr ⊕ ksoil: report it as such
        q[0] = Quantity::other(
            kkey,
            "kvr⊕ksoil",
            "N/m",
            kvr,
            Some(k),
            Kind::Stiffness,
            "tread drop on soil: kvr and ksoil in series",
        );
        q.remove(1);
    }
    let notes = if cfg.tread_height > 0.0 {
        vec!["Dropped from a height the stiff tread bounces off the surface between contacts; the log decrement of a bouncing response is not the damping ratio of its spring.".to_string()]
    } else {
        Vec::new()
    };
    Ok(finish(
        ctx,
        TEST,
        q,
        h,
        Plot {
            title: format!("Tread drop on {}", ctx.surface()),
            x: "time_s".into(),
            ys: vec!["deflection_m".into()],
            ..Plot::default()
        },
        notes,
    ))
}

// ---------------------------------------------------------------------------------------------
// Sidewall tests

#[derive(Clone, Copy)]
enum Sidewall {
    Rotation,
    Lateral,
    Tilt,
}

fn sidewall(ctx: &Context, which: Sidewall) -> Result<Report, TestError> {
    let m = &ctx.model;
    let t = &m.tire;
    let cfg = &ctx.config.sidewall;
    let (test, cons, generalized, inertia, kkey, ckey, column) = match which {
        Sidewall::Rotation => {
            let f = if cfg.rotation_force > 0.0 {
                cfg.rotation_force
            } else {
                ctx.test_load()
            };
            (
                "rotation",
                Constraints::only(false, false, false, true, false),
                f * t.r0,
                t.iby,
                "kbtheta",
                "cbtheta",
                "twist_rad",
            )
        }
        Sidewall::Lateral => (
            "lateral",
            Constraints::only(false, true, false, false, false),
            cfg.lateral_force,
            t.mb,
            "kby",
            "cby",
            "belt_y_m",
        ),
        Sidewall::Tilt => (
            "tilt",
            Constraints::only(false, false, false, false, true),
            2.0 * cfg.tilt_force * t.r0,
            t.ibx,
            "kbgamma",
            "cbgamma",
            "tilt_rad",
        ),
    };
    let rig = Rig::new(m, RigConfig::fixed(cons), &Flat::GROUND);
    let t_rel = cfg.ramp + cfg.hold;
    let mut s = RigState::default();
    let mut h = History::new(&["time_s", column, "load"]);
    let load_at = |tt: f64| {
        if tt < t_rel {
            generalized * ramp(tt, 0.0, cfg.ramp)
        } else {
            0.0
        }
    };
    let loads = |tt: f64, _: &RigState| {
        let g = load_at(tt);
        let mut l = RigLoads::default();
        match which {
            Sidewall::Rotation => l.belt.my = g,
            Sidewall::Lateral => l.belt.fy = g,
            Sidewall::Tilt => l.belt.mx = g,
        }
        l
    };
    rig.run(
        &mut s,
        t_rel + cfg.free,
        ctx.dt,
        ctx.max_step,
        loads,
        |p: &RigSample| {
            let b = &p.state.belt;
            let x = match which {
                Sidewall::Rotation => b.twist,
                Sidewall::Lateral => b.dy,
                Sidewall::Tilt => b.dtilt,
            };
            h.push(&[p.t, x, load_at(p.t)])
        },
    );
    let time = col(&h, "time_s");
    let x = col(&h, column);
    let ss = mean_between(time, x, t_rel - cfg.hold / 3.0, t_rel);
    let fv = free_vibration(time, x, 0.0, t_rel)
        .ok_or_else(|| no_result(test_name(which), "fewer than two peaks after release"))?;
    let (kn, cn) = match which {
        Sidewall::Rotation => ("kbθ = F R0 / θss", "log decrement, Cc = 2 Iby ωn"),
        Sidewall::Lateral => ("kby = F / y_ss", "log decrement, Cc = 2 mb ωn"),
        Sidewall::Tilt => ("kbγ = M / γss", "log decrement, Cc = 2 Ibx ωn"),
    };
    let q = vec![
        Quantity::param(
            kkey,
            generalized / ss,
            &ctx.resolved,
            Kind::Stiffness,
            &format!("{test}: {kn}"),
        ),
        Quantity::param(
            ckey,
            fv.damping(inertia),
            &ctx.resolved,
            Kind::Damping,
            &format!("{test}: {cn}"),
        ),
        Quantity::other(
            &format!("{test}_frequency_Hz"),
            "f",
            "Hz",
            fv.frequency_hz(),
            None,
            Kind::Info,
            &format!("{test}: damped frequency"),
        ),
    ];
    Ok(finish(
        ctx,
        test,
        q,
        h,
        Plot {
            title: format!("{test} test (rim fixed, tread rigid)"),
            x: "time_s".into(),
            ys: vec![column.into()],
            ..Plot::default()
        },
        Vec::new(),
    ))
}

fn test_name(w: Sidewall) -> &'static str {
    match w {
        Sidewall::Rotation => "rotation",
        Sidewall::Lateral => "lateral",
        Sidewall::Tilt => "tilt",
    }
}

/// Rotation test: rim fixed, tread rigid and free only to rotate; the test load as a tangential
/// force at the tread's bottom node (moment F R0), held, released. kbθ, cbθ.
pub fn rotation(ctx: &Context) -> Result<Report, TestError> {
    sidewall(ctx, Sidewall::Rotation)
}

/// Lateral test: rim fixed, tread rigid and free only laterally; 2 × 15 kN, held, released. kby, cby.
pub fn lateral(ctx: &Context) -> Result<Report, TestError> {
    sidewall(ctx, Sidewall::Lateral)
}

/// Tilt test: as `lateral` with opposite forces at ±R0 (a moment 2 · 15 kN · R0). kbγ, cbγ.
pub fn tilt(ctx: &Context) -> Result<Report, TestError> {
    sidewall(ctx, Sidewall::Tilt)
}

// ---------------------------------------------------------------------------------------------
// Lateral: spindle test and steering

/// Spindle lateral test: loaded tire on the surface, rim upright and free laterally, 5 kN at
/// the spindle, held, released. kl (or kl,tot,soil) = F / y_ss; cl from the log decrement with m_tot.
pub fn spindle_lateral(ctx: &Context) -> Result<Report, TestError> {
    const TEST: &str = "spindle-lateral";
    let m = &ctx.model;
    let t = &m.tire;
    let cfg = &ctx.config.spindle;
    let k = keys(ctx);
    let config = RigConfig {
        y: Dof::Free(t.ma),
        z: Dof::Free(t.ma),
        ..RigConfig::fixed(Constraints::FREE)
    };
    let rig = Rig::new(m, config, &Flat::GROUND);
    let mut s = steady(ctx, &Flat::GROUND, 0.0, 0.0, false, TEST)?;
    let t_rel = cfg.ramp + cfg.hold;
    let applied = -(ctx.test_load() - t.ma * GRAVITY);
    let force = |tt: f64| {
        if tt < t_rel {
            cfg.force * ramp(tt, 0.0, cfg.ramp)
        } else {
            0.0
        }
    };
    let mut h = History::new(&["time_s", "rim_y_m", "wheel_fy_N", "fz_contact_N"]);
    rig.run(
        &mut s,
        t_rel + cfg.free,
        ctx.dt,
        ctx.max_step,
        |tt, _| RigLoads {
            rim_force: [0.0, force(tt), applied],
            ..RigLoads::default()
        },
        |p: &RigSample| h.push(&[p.t, p.state.rim.y, p.tire.force[1], p.tire.fz_contact]),
    );
    let time = col(&h, "time_s");
    let y = col(&h, "rim_y_m");
    let yss = mean_between(time, y, t_rel - cfg.hold / 3.0, t_rel);
    let fv =
        free_vibration(time, y, 0.0, t_rel).ok_or_else(|| no_result(TEST, "fewer than two peaks after release"))?;
    let mtot = t.ma + t.mb;
    let q = vec![
        Quantity::param(
            k.kl,
            cfg.force / yss,
            &ctx.resolved,
            Kind::Stiffness,
            "spindle: F / y_ss",
        ),
        Quantity::param(
            k.cl,
            fv.damping(mtot),
            &ctx.resolved,
            Kind::BiasedDamping,
            "spindle: log decrement, Cc = 2 mtot ωn",
        ),
        Quantity::other(
            "spindle_frequency_Hz",
            "f",
            "Hz",
            fv.frequency_hz(),
            None,
            Kind::Info,
            "spindle: damped frequency",
        ),
    ];
    let notes = vec!["The rim's lateral free vibration involves the sidewall, the belt tilt and the contact in series with three masses; the single-mass formula with mtot is biased, see README.".to_string()];
    Ok(finish(
        ctx,
        TEST,
        q,
        h,
        Plot {
            title: format!("Spindle lateral test on {}", ctx.surface()),
            x: "time_s".into(),
            ys: vec!["rim_y_m".into()],
            ..Plot::default()
        },
        notes,
    ))
}

/// Steady-state steering at the configured speed and slip angles: Fy(α), Mz(α); kf and kM as
/// the slope from 0 to 1° (the thesis's), σ = kf/kl with `kl` (the set's if `None`).
pub fn steering(ctx: &Context, kl: Option<f64>) -> Result<Report, TestError> {
    const TEST: &str = "steering";
    let m = &ctx.model;
    let t = &m.tire;
    let cfg = &ctx.config.steering;
    let k = keys(ctx);
    let applied = -(ctx.test_load() - t.ma * GRAVITY);
    let mut h = History::new(&["alpha_deg", "fy_N", "mz_Nm", "fx_N", "fz_contact_N"]);
    let mut angles = cfg.angles_deg.clone();
    angles.sort_by(f64::total_cmp);
    let mut previous: Option<RigState> = None;
    for &deg in &angles {
        let a = deg.to_radians();
        let (vx, vy) = (cfg.speed * a.cos(), -cfg.speed * a.sin());
        let config = RigConfig {
            x: Dof::Velocity(vx),
            y: Dof::Velocity(vy),
            z: Dof::Free(t.ma),
            spin: Spin::Free(t.iay),
            ..RigConfig::fixed(Constraints::FREE)
        };
        let rig = Rig::new(m, config, &Flat::GROUND);
        let mut s = match steady(ctx, &Flat::GROUND, vx, vy, true, TEST) {
            Ok(s) => s,
            Err(e) => match previous {
                Some(mut p) => {
                    p.rim.vx = vx;
                    p.rim.vy = vy;
                    p
                }
                None => return Err(e),
            },
        };
        let (mut ty, mut fy, mut mz, mut fx, mut fz) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        rig.run(
            &mut s,
            cfg.settle,
            ctx.dt,
            ctx.max_step,
            |_, _| RigLoads {
                rim_force: [0.0, 0.0, applied],
                ..RigLoads::default()
            },
            |p: &RigSample| {
                ty.push(p.t);
                fy.push(p.tire.fy_contact);
                mz.push(p.tire.mz_contact);
                fx.push(p.tire.fx_contact);
                fz.push(p.tire.fz_contact);
            },
        );
        let from = 0.75 * cfg.settle;
        let avg = |v: &[f64]| mean_between(&ty, v, from, f64::INFINITY);
        h.push(&[deg, avg(&fy), avg(&mz), avg(&fx), avg(&fz)]);
        previous = Some(s);
    }
    let al = col(&h, "alpha_deg");
    let i0 = al
        .iter()
        .position(|a| *a == 0.0)
        .ok_or_else(|| no_result(TEST, "the angle list must contain 0°"))?;
    let i1 = al
        .iter()
        .position(|a| *a > 0.0)
        .ok_or_else(|| no_result(TEST, "the angle list must contain a positive angle"))?;
    let da = (al[i1] - al[i0]).to_radians();
    let fyv = col(&h, "fy_N");
    let mzv = col(&h, "mz_Nm");
    let kf = (fyv[i1] - fyv[i0]) / da;
    let km = -(mzv[i1] - mzv[i0]) / da;
    let kl_used = kl.or_else(|| super::set_value(&ctx.resolved, k.kl)).unwrap_or(f64::NAN);
    let slope_note = format!("steering: secant {}° → {}°", al[i0], al[i1]);
    let q = vec![
        Quantity::param(k.kf, kf, &ctx.resolved, Kind::Stiffness, &slope_note),
        Quantity::param(k.km, km, &ctx.resolved, Kind::Stiffness, &slope_note),
        Quantity::param(
            k.sigma,
            kf / kl_used,
            &ctx.resolved,
            Kind::Derived,
            if kl.is_some() {
                "σ = kf / kl (both identified)"
            } else {
                "σ = kf / kl (kl of the set)"
            },
        ),
    ];
    Ok(finish(
        ctx,
        TEST,
        q,
        h,
        Plot {
            title: format!("Steady-state steering on {}", ctx.surface()),
            x: "alpha_deg".into(),
            ys: vec!["fy_N".into()],
            ys_right: vec!["mz_Nm".into()],
            points: true,
        },
        Vec::new(),
    ))
}

// ---------------------------------------------------------------------------------------------
// Longitudinal slip: drum and traction

fn practical_slip(rr: f64, spin: f64, v: f64) -> f64 {
    let w = rr * spin;
    let d = w.abs().max(v.abs());
    if d > 0.0 { (w - v) / d } else { 0.0 }
}

/// Slowest allowed slip sweep of the drum and traction tests: its time constant m V / kk over
/// the contact's relaxation time σκ / V.
const SWEEP_TO_RELAXATION: f64 = 150.0;

/// The equivalent mass and run length of a slip sweep that is slow against the contact's
/// relaxation (the drum and traction tests). The slip passes zero at speed `v0` and decays
/// there with the time constant m v0 / kk, which must be at least [`SWEEP_TO_RELAXATION`]
/// relaxation times σκ / v0 (σκ = kk / kcx), else the slope reads high (on a contact with kk
/// 583 kN, kcx 3401 kN/m: +2.6 % at 74, +1.7 % at 148 on the drum, +4.3 % at 32 in traction).
/// Before that the contact slides at up to μ Fz until it has taken `slide` (m/s) out of the
/// mass's speed; the run lasts that and five time constants more, at least the configured one.
struct SlowSweep {
    mass: f64,
    duration: f64,
    notes: Vec<String>,
}

impl SlowSweep {
    /// `what` names the mass in the notes ("the drum's"), `reaching` what the sliding achieves
    /// ("bring the drum to speed").
    fn new(ctx: &Context, (what, reaching): (&str, &str), mass: f64, v0: f64, slide: f64, duration: f64) -> Self {
        let c = &ctx.model.contact;
        let needed_mass = SWEEP_TO_RELAXATION * c.kk * c.kk / (v0 * v0 * c.kcx);
        let m = mass.max(needed_mass);
        let sliding = m * slide.abs() / (c.mu * ctx.test_load());
        let needed = sliding + 5.0 * m * v0 / c.kk;
        let mut notes = Vec::new();
        if m > mass {
            notes.push(format!(
                "{what} equivalent mass raised from {:.0} t to {:.0} t: the slip sweeps {SWEEP_TO_RELAXATION:.0} contact relaxation times σκ/V per time constant m V/kk",
                mass / 1e3,
                m / 1e3
            ));
        }
        if needed > duration {
            notes.push(format!(
                "run lengthened from {duration} s to {needed:.0} s: the sliding contact needs {sliding:.0} s to {reaching} at this load, and the slip five time constants more to sweep through zero"
            ));
        }
        SlowSweep {
            mass: m,
            duration: duration.max(needed),
            notes,
        }
    }
}

/// Drum slip test: the tire at the test load on a 3.4 m drum, spun up quickly to 10 km/h; the
/// drum lags, so the slip sweeps from 100 % down to 0. kk = slope of Fx(κ) at zero slip. The
/// drum is made heavier, and the run longer, where the sweep would be too fast (`SlowSweep`).
pub fn drum_slip(ctx: &Context) -> Result<Report, TestError> {
    const TEST: &str = "drum-slip";
    let m = &ctx.model;
    let t = &m.tire;
    let cfg = &ctx.config.drum;
    let k = keys(ctx);
    let rr = m.contact.rr;
    // the drum starts at rest under the spinning tire: the contact brings it to speed, then the
    // slip decays
    let sweep = SlowSweep::new(
        ctx,
        ("the drum's", "bring the drum to speed"),
        cfg.equivalent_mass,
        cfg.speed,
        cfg.speed,
        cfg.duration,
    );
    let drum = DrumSpec {
        radius: cfg.radius,
        inertia: sweep.mass * cfg.radius * cfg.radius,
    };
    let config = RigConfig {
        z: Dof::Free(t.ma),
        drum: Some(drum),
        ..RigConfig::fixed(Constraints::FREE)
    };
    let rig = Rig::new(m, config, &Flat::GROUND);
    let mut s = steady(
        ctx,
        &Drum {
            radius: cfg.radius,
            top: 0.0,
            surface_speed: 0.0,
        },
        0.0,
        0.0,
        false,
        TEST,
    )?;
    let spin = cfg.speed / rr;
    let applied = -(ctx.test_load() - t.ma * GRAVITY);
    let SlowSweep { duration, notes, .. } = sweep;
    let mut h = History::new(&[
        "time_s",
        "kappa",
        "slip",
        "fx_N",
        "fz_contact_N",
        "drum_speed_m_per_s",
        "spin_rad_per_s",
    ]);
    rig.run(
        &mut s,
        duration,
        ctx.dt,
        ctx.max_step,
        |tt, _| RigLoads {
            rim_force: [0.0, 0.0, applied],
            spin_target: spin * ramp(tt, 0.0, cfg.spin_up),
            ..RigLoads::default()
        },
        |p: &RigSample| {
            let v = p.state.rim.drum;
            h.push(&[
                p.t,
                p.tire.kappa,
                practical_slip(rr, p.state.rim.spin, v),
                p.tire.fx_contact,
                p.tire.fz_contact,
                v,
                p.state.rim.spin,
            ])
        },
    );
    let (kap, fx) = fit_points(&h, "drum_speed_m_per_s", m.options.low_speed);
    let kk = slope_at_zero(&kap, &fx, 0.0, cfg.slip_band).ok_or_else(|| {
        no_result(
            TEST,
            "the slip never swept through the band near zero; lengthen the run",
        )
    })?;
    let q = vec![
        Quantity::param(
            k.kk,
            kk,
            &ctx.resolved,
            Kind::Stiffness,
            &format!(
                "drum: slope of Fx(κ) at zero, quadratic fit over 0 < κ ≤ {}",
                cfg.slip_band
            ),
        ),
        Quantity::other(
            "drum_final_slip",
            "κ",
            "-",
            *col(&h, "kappa").last().unwrap_or(&f64::NAN),
            None,
            Kind::Info,
            "drum: slip at the end of the run",
        ),
    ];
    Ok(finish(
        ctx,
        TEST,
        q,
        h,
        Plot {
            title: "Drum slip test: Fx against slip".into(),
            x: "slip".into(),
            ys: vec!["fx_N".into()],
            ..Plot::default()
        },
        notes,
    ))
}

/// (κ, Fx) pairs after the speed column exceeds `v_min` (κ is only meaningful above it).
fn fit_points(h: &History, speed: &str, v_min: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for ((&kap, &f), &v) in col(h, "kappa").iter().zip(col(h, "fx_N")).zip(col(h, speed)) {
        if v.abs() > v_min {
            a.push(kap);
            b.push(f);
        }
    }
    (a, b)
}

/// Traction test: the tire spun up to 20 km/h at standstill and released (free to spin on a
/// flywheel) while its axle is towed from rest to 10 km/h: the slip sweeps from 100 % through
/// zero to free rolling. kk on the surface = slope of Fx(κ) at zero; motion resistance
/// fr = −Fx/Fz rolling freely at the end. The flywheel is made heavier, and the run longer,
/// where the sweep would be too fast (`SlowSweep`, at the tow speed).
pub fn traction(ctx: &Context) -> Result<Report, TestError> {
    const TEST: &str = "traction";
    let m = &ctx.model;
    let t = &m.tire;
    let cfg = &ctx.config.traction;
    let k = keys(ctx);
    let rr = m.contact.rr;
    // the slip passes zero at the tow speed; the flywheel's equivalent mass is I / Rr²
    let SlowSweep { mass, duration, notes } = SlowSweep::new(
        ctx,
        ("the flywheel's", "bring the wheel down to the tow speed"),
        (cfg.flywheel_inertia + t.iay) / (rr * rr),
        cfg.tow_speed,
        cfg.speed - cfg.tow_speed,
        cfg.duration,
    );
    let inertia = mass * rr * rr;
    let config = RigConfig {
        x: Dof::Velocity(0.0),
        z: Dof::Free(t.ma),
        spin: Spin::Free(inertia),
        ..RigConfig::fixed(Constraints::FREE)
    };
    let rig = Rig::new(m, config, &Flat::GROUND);
    let mut s = steady(ctx, &Flat::GROUND, 0.0, 0.0, false, TEST)?;
    s.rim.spin = cfg.speed / rr;
    s.belt.spin = s.rim.spin;
    let applied = -(ctx.test_load() - t.ma * GRAVITY);
    // smooth tow: v = V ramp(t), dv/dt = V π/(2T) sin(π t/T)
    let tow_accel = |tt: f64| {
        if tt < cfg.tow_ramp {
            cfg.tow_speed * std::f64::consts::PI / (2.0 * cfg.tow_ramp)
                * (std::f64::consts::PI * tt / cfg.tow_ramp).sin()
        } else {
            0.0
        }
    };
    let mut h = History::new(&[
        "time_s",
        "kappa",
        "slip",
        "fx_N",
        "fz_contact_N",
        "speed_m_per_s",
        "spin_rad_per_s",
    ]);
    rig.run(
        &mut s,
        duration,
        ctx.dt,
        ctx.max_step,
        |tt, _| RigLoads {
            rim_force: [0.0, 0.0, applied],
            rim_accel: [tow_accel(tt), 0.0, 0.0],
            ..RigLoads::default()
        },
        |p: &RigSample| {
            let v = p.state.rim.vx;
            h.push(&[
                p.t,
                p.tire.kappa,
                practical_slip(rr, p.state.rim.spin, v),
                p.tire.fx_contact,
                p.tire.fz_contact,
                v,
                p.state.rim.spin,
            ])
        },
    );
    let (kap, fx) = fit_points(&h, "speed_m_per_s", m.options.low_speed);
    let kk = slope_at_zero(&kap, &fx, 0.0, cfg.slip_band).ok_or_else(|| {
        no_result(
            TEST,
            "the slip never swept through the band near zero; lengthen the run",
        )
    })?;
    let time = col(&h, "time_s");
    let ratio: Vec<f64> = col(&h, "fx_N")
        .iter()
        .zip(col(&h, "fz_contact_N"))
        .map(|(x, z)| if *z > 0.0 { -x / z } else { 0.0 })
        .collect();
    let t_end = *time.last().unwrap_or(&0.0);
    let fr = mean_between(time, &ratio, 0.95 * t_end, f64::INFINITY);
    let final_kappa = mean_between(time, col(&h, "kappa"), 0.95 * t_end, f64::INFINITY);
    // traction coefficient where the sweep first passes κ = 0.2 and 0.5 (Fx/Fz)
    let mu_at = |target: f64| -> f64 {
        let kv = col(&h, "kappa");
        for i in 1..kv.len() {
            if kv[i - 1] > target && kv[i] <= target && col(&h, "speed_m_per_s")[i] > m.options.low_speed {
                let w = (kv[i - 1] - target) / (kv[i - 1] - kv[i]);
                return -(ratio[i - 1] + w * (ratio[i] - ratio[i - 1]));
            }
        }
        f64::NAN
    };
    let q = vec![
        Quantity::param(
            k.kk,
            kk,
            &ctx.resolved,
            Kind::Stiffness,
            &format!(
                "traction: slope of Fx(κ) at zero, quadratic fit over 0 < κ ≤ {}",
                cfg.slip_band
            ),
        ),
        Quantity::param(
            k.fr,
            fr,
            &ctx.resolved,
            Kind::Stiffness,
            "traction: −Fx/Fz rolling freely at the end of the run",
        ),
        Quantity::other(
            "traction_coefficient_at_20pct",
            "Fx/Fz(κ=0.2)",
            "-",
            mu_at(0.2),
            None,
            Kind::Info,
            "traction: Fx/Fz where the sweep passes κ = 0.2",
        ),
        Quantity::other(
            "traction_coefficient_at_50pct",
            "Fx/Fz(κ=0.5)",
            "-",
            mu_at(0.5),
            None,
            Kind::Info,
            "traction: Fx/Fz where the sweep passes κ = 0.5",
        ),
        Quantity::other(
            "free_rolling_slip",
            "κ",
            "-",
            final_kappa,
            None,
            Kind::Info,
            "traction: slip rolling freely at the end",
        ),
    ];
    Ok(finish(
        ctx,
        TEST,
        q,
        h,
        Plot {
            title: format!("Traction test on {}: Fx against slip", ctx.surface()),
            x: "slip".into(),
            ys: vec!["fx_N".into()],
            ..Plot::default()
        },
        notes,
    ))
}

// ---------------------------------------------------------------------------------------------
// Quarter car

/// The quarter-car rig: sprung mass from the load (m_s = F/g − m_u).
fn quarter_car(ctx: &Context, x: Dof) -> Result<RigConfig, TestError> {
    let q = &ctx.config.quarter_car;
    let ms = ctx.test_load() / GRAVITY - q.unsprung_mass;
    if ms <= 0.0 {
        return Err(TestError::Input(format!(
            "the load {:.0} N is less than the unsprung weight {:.0} N: no sprung mass is left",
            ctx.test_load(),
            q.unsprung_mass * GRAVITY
        )));
    }
    Ok(RigConfig {
        x,
        y: Dof::Fixed,
        z: Dof::Free(q.unsprung_mass),
        spin: Spin::Free(ctx.model.tire.iay + q.hub_spin_inertia),
        suspension: Some(Suspension {
            sprung_mass: ms,
            stiffness: q.suspension_stiffness,
            damping: q.suspension_damping,
        }),
        drum: None,
        constraints: Constraints::FREE,
    })
}

/// Amplitude spectrum of `x` (mean removed, Hann window, zero-padded ×4): (frequencies Hz, amplitudes).
pub fn spectrum(x: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    use rustfft::{FftPlanner, num_complex::Complex};
    let n = x.len();
    if n < 8 {
        return (Vec::new(), Vec::new());
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let nfft = (4 * n).next_power_of_two();
    let mut buf: Vec<Complex<f64>> = (0..nfft)
        .map(|i| {
            if i < n {
                let w = 0.5 * (1.0 - (std::f64::consts::TAU * i as f64 / (n - 1) as f64).cos());
                Complex::new((x[i] - mean) * w, 0.0)
            } else {
                Complex::new(0.0, 0.0)
            }
        })
        .collect();
    FftPlanner::new().plan_fft_forward(nfft).process(&mut buf);
    let half = nfft / 2;
    let df = 1.0 / (nfft as f64 * dt);
    (
        (0..half).map(|i| i as f64 * df).collect(),
        buf[..half].iter().map(|c| c.norm() * 4.0 / n as f64).collect(),
    )
}

/// Local maxima of a spectrum within `[f_lo, f_hi]` above `rel` × the band's maximum, strongest
/// first, at most `max` of them, refined by a parabola through the bin and its neighbours.
pub fn spectral_peaks(f: &[f64], a: &[f64], f_lo: f64, f_hi: f64, rel: f64, max: usize) -> Vec<f64> {
    let band_max = f
        .iter()
        .zip(a)
        .filter(|(fi, _)| **fi >= f_lo && **fi <= f_hi)
        .map(|(_, ai)| *ai)
        .fold(0.0, f64::max);
    let mut p: Vec<(f64, f64)> = Vec::new();
    for i in 1..a.len().saturating_sub(1) {
        if f[i] < f_lo || f[i] > f_hi {
            continue;
        }
        if a[i] > a[i - 1] && a[i] >= a[i + 1] && a[i] >= rel * band_max {
            let d = a[i - 1] - 2.0 * a[i] + a[i + 1];
            let off = if d < 0.0 { 0.5 * (a[i - 1] - a[i + 1]) / d } else { 0.0 };
            p.push((f[i] + off * (f[1] - f[0]), a[i]));
        }
    }
    p.sort_by(|x, y| y.1.total_cmp(&x.1));
    p.truncate(max);
    let mut out: Vec<f64> = p.into_iter().map(|x| x.0).collect();
    out.sort_by(f64::total_cmp);
    out
}

/// Modes of the linearised rig at `s`: (damped frequency Hz, damping ratio), oscillatory ones only.
pub fn modes<T: Terrain + ?Sized>(rig: &Rig<'_, T>, s: &RigState, loads: &RigLoads) -> Vec<(f64, f64)> {
    let (n, jac) = rig.jacobian(s, loads);
    let mat = nalgebra::DMatrix::from_row_slice(n, n, &jac);
    let mut out: Vec<(f64, f64)> = mat
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im > std::f64::consts::TAU * 0.5)
        .map(|l| (l.im / std::f64::consts::TAU, -l.re / l.norm()))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Quarter car at constant speed over a rectangular cleat (enveloped): spindle forces, their
/// spectra's peaks in Hz, and the linearised model's modes for comparison.
pub fn cleat(ctx: &Context) -> Result<Report, TestError> {
    const TEST: &str = "cleat";
    let cfg = &ctx.config.cleat;
    let v = cfg.speed;
    let x_c = v * cfg.time_to_cleat + cfg.envelope;
    let profile = Profile::enveloped(
        |x| cleat_profile(x, x_c, cfg.length, cfg.height),
        -1.0,
        x_c + v * cfg.duration + 2.0,
        0.002,
        cfg.envelope,
    );
    let rig = Rig::new(&ctx.model, quarter_car(ctx, Dof::Velocity(v))?, &profile);
    let mut s = steady(ctx, &Flat::GROUND, v, 0.0, true, TEST)?;
    let modes = modes(&rig, &s, &RigLoads::default());
    let mut h = History::new(&[
        "time_s",
        "x_m",
        "wheel_fx_N",
        "wheel_fz_N",
        "fz_contact_N",
        "sprung_accel_m_per_s2",
        "road_m",
    ]);
    rig.run(
        &mut s,
        cfg.duration,
        ctx.dt,
        ctx.max_step,
        |_, _| RigLoads::default(),
        |p: &RigSample| {
            h.push(&[
                p.t,
                p.state.rim.x,
                p.tire.force[0],
                p.tire.force[2],
                p.tire.fz_contact,
                p.sprung_accel,
                profile.height_at(p.state.rim.x),
            ])
        },
    );
    let time = col(&h, "time_s");
    let i0 = time.iter().position(|tt| *tt >= cfg.time_to_cleat).unwrap_or(0);
    let (fxs, fzs) = (&col(&h, "wheel_fx_N")[i0..], &col(&h, "wheel_fz_N")[i0..]);
    let (f, ax) = spectrum(fxs, ctx.dt);
    let (_, az) = spectrum(fzs, ctx.dt);
    let f_hi = (0.45 / ctx.dt).min(250.0);
    let px = spectral_peaks(&f, &ax, 3.0, f_hi, 0.1, 4);
    let pz = spectral_peaks(&f, &az, 3.0, f_hi, 0.1, 4);
    let mut all: Vec<f64> = px.iter().chain(&pz).copied().collect();
    all.sort_by(f64::total_cmp);
    all.dedup_by(|a, b| (*a - *b).abs() < 1.0);
    let fz0 = ctx.test_load();
    let q = vec![
        Quantity::other(
            "max_wheel_fz_N",
            "max Fz",
            "N",
            fzs.iter().copied().fold(f64::MIN, f64::max),
            None,
            Kind::Info,
            "cleat: peak spindle vertical force",
        ),
        Quantity::other(
            "min_wheel_fx_N",
            "min Fx",
            "N",
            fxs.iter().copied().fold(f64::MAX, f64::min),
            None,
            Kind::Info,
            "cleat: most negative spindle longitudinal force",
        ),
        Quantity::other(
            "max_wheel_fx_N",
            "max Fx",
            "N",
            fxs.iter().copied().fold(f64::MIN, f64::max),
            None,
            Kind::Info,
            "cleat: largest spindle longitudinal force",
        ),
        Quantity::other(
            "static_wheel_fz_N",
            "Fz0",
            "N",
            fz0,
            None,
            Kind::Info,
            "cleat: static wheel load",
        ),
    ];
    let mut r = finish(
        ctx,
        TEST,
        q,
        h,
        Plot {
            title: format!(
                "Cleat {:.0} x {:.0} mm at {:.1} m/s",
                cfg.height * 1e3,
                cfg.length * 1e3,
                v
            ),
            x: "time_s".into(),
            ys: vec!["wheel_fz_N".into()],
            ys_right: vec!["wheel_fx_N".into()],
            ..Plot::default()
        },
        Vec::new(),
    );
    r.lists.push(("peak_frequencies_Hz".into(), all));
    r.lists.push(("fx_peak_frequencies_Hz".into(), px));
    r.lists.push(("fz_peak_frequencies_Hz".into(), pz));
    r.lists
        .push(("mode_frequencies_Hz".into(), modes.iter().map(|m| m.0).collect()));
    r.lists
        .push(("mode_damping_ratios".into(), modes.iter().map(|m| m.1).collect()));
    Ok(r)
}

/// Quarter car over a rough road (ISO 8608 class with seed, or a CSV profile): RMS sprung
/// acceleration and the dynamic load coefficient std(Fz)/mean(Fz).
pub fn road(ctx: &Context) -> Result<Report, TestError> {
    const TEST: &str = "road";
    let cfg = &ctx.config.road;
    let v = cfg.speed;
    let length = v * cfg.duration + 2.0 * cfg.envelope + 2.0;
    let (profile, source) = if cfg.profile_csv.is_empty() {
        let class = cfg.class.chars().next().unwrap_or('C');
        let count = (length / cfg.dx).ceil() as usize + 2;
        let z = iso8608_profile(class, cfg.seed, count, cfg.dx, cfg.n_min, cfg.n_max, cfg.dn)
            .ok_or_else(|| TestError::Input(format!("unknown ISO 8608 class `{}`", cfg.class)))?;
        let p = Profile::enveloped(
            |x| interp_samples_grid(&z, cfg.dx, x),
            -1.0,
            length,
            cfg.dx,
            cfg.envelope,
        );
        (p, format!("ISO 8608 class {} (seed {})", class, cfg.seed))
    } else {
        let (xs, zs) = read_profile_csv(std::path::Path::new(&cfg.profile_csv)).map_err(TestError::Input)?;
        let step = xs
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min)
            .clamp(1e-3, 0.05);
        let p = Profile::enveloped(
            |x| interp_samples(&xs, &zs, x),
            xs[0] - 1.0,
            xs[xs.len() - 1] + 1.0,
            step,
            cfg.envelope,
        );
        (p, cfg.profile_csv.clone())
    };
    let rig = Rig::new(&ctx.model, quarter_car(ctx, Dof::Velocity(v))?, &profile);
    let mut s = steady(
        ctx,
        &Flat {
            height: profile.height_at(0.0),
            mu_scale: 1.0,
        },
        v,
        0.0,
        true,
        TEST,
    )?;
    let mut h = History::new(&[
        "time_s",
        "x_m",
        "road_m",
        "wheel_fz_N",
        "wheel_fx_N",
        "sprung_accel_m_per_s2",
        "rim_z_m",
    ]);
    rig.run(
        &mut s,
        cfg.duration,
        ctx.dt,
        ctx.max_step,
        |_, _| RigLoads::default(),
        |p: &RigSample| {
            h.push(&[
                p.t,
                p.state.rim.x,
                profile.height_at(p.state.rim.x),
                p.tire.force[2],
                p.tire.force[0],
                p.sprung_accel,
                p.state.rim.z,
            ])
        },
    );
    let time = col(&h, "time_s");
    let i0 = time
        .iter()
        .position(|t| *t >= 1.0_f64.min(0.2 * cfg.duration))
        .unwrap_or(0);
    let stats = |x: &[f64]| {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        (m, (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n).sqrt())
    };
    let (_, acc_rms) = {
        let a = &col(&h, "sprung_accel_m_per_s2")[i0..];
        (0.0, (a.iter().map(|v| v * v).sum::<f64>() / a.len() as f64).sqrt())
    };
    let (fz_mean, fz_std) = stats(&col(&h, "wheel_fz_N")[i0..]);
    let (_, road_std) = stats(&col(&h, "road_m")[i0..]);
    let q = vec![
        Quantity::other(
            "rms_sprung_accel_m_per_s2",
            "a_rms",
            "m/s^2",
            acc_rms,
            None,
            Kind::Info,
            "road: RMS sprung-mass acceleration",
        ),
        Quantity::other(
            "dynamic_load_coefficient",
            "DLC",
            "-",
            fz_std / fz_mean,
            None,
            Kind::Info,
            "road: std(Fz)/mean(Fz) at the wheel centre",
        ),
        Quantity::other(
            "road_rms_m",
            "z_rms",
            "m",
            road_std,
            None,
            Kind::Info,
            "road: RMS of the enveloped profile",
        ),
    ];
    let notes = vec![format!("profile: {source}, speed {v} m/s")];
    Ok(finish(
        ctx,
        TEST,
        q,
        h,
        Plot {
            title: format!("Quarter car on {source}"),
            x: "time_s".into(),
            ys: vec!["wheel_fz_N".into()],
            ..Plot::default()
        },
        notes,
    ))
}

fn interp_samples_grid(z: &[f64], dx: f64, x: f64) -> f64 {
    let s = x / dx;
    if s <= 0.0 {
        return z[0];
    }
    let i = s.floor() as usize;
    if i + 1 >= z.len() {
        return z[z.len() - 1];
    }
    z[i] + (s - i as f64) * (z[i + 1] - z[i])
}

/// Quarter car braking: free longitudinal motion, a brake-torque step from steady rolling.
/// Fx(t), κ(t), the peak braking force and where it occurs.
pub fn brake(ctx: &Context) -> Result<Report, TestError> {
    const TEST: &str = "brake";
    let cfg = &ctx.config.brake;
    let q = &ctx.config.quarter_car;
    let ms = ctx.test_load() / GRAVITY - q.unsprung_mass;
    let rig = Rig::new(
        &ctx.model,
        quarter_car(ctx, Dof::Free(ms + q.unsprung_mass))?,
        &Flat::GROUND,
    );
    let mut s = steady(ctx, &Flat::GROUND, cfg.speed, 0.0, true, TEST)?;
    let torque = |t: f64, st: &RigState| RigLoads {
        rim_torque: if t >= cfg.t_apply {
            -cfg.torque * (st.rim.spin / cfg.lock_spin).tanh()
        } else {
            0.0
        },
        ..RigLoads::default()
    };
    let mut h = History::new(&[
        "time_s",
        "wheel_fx_N",
        "wheel_fz_N",
        "fx_contact_N",
        "fz_contact_N",
        "kappa",
        "speed_m_per_s",
        "spin_rad_per_s",
    ]);
    rig.run(&mut s, cfg.duration, ctx.dt, ctx.max_step, torque, |p: &RigSample| {
        h.push(&[
            p.t,
            p.tire.force[0],
            p.tire.force[2],
            p.tire.fx_contact,
            p.tire.fz_contact,
            p.tire.kappa,
            p.state.rim.vx,
            p.state.rim.spin,
        ])
    });
    let fx = col(&h, "fx_contact_N");
    let (imin, fmin) = fx
        .iter()
        .enumerate()
        .fold((0, f64::MAX), |acc, (i, v)| if *v < acc.1 { (i, *v) } else { acc });
    let time = col(&h, "time_s");
    let fz = col(&h, "fz_contact_N");
    let kap = col(&h, "kappa");
    let t_end = *time.last().unwrap_or(&0.0);
    let qv = vec![
        Quantity::other(
            "peak_fx_N",
            "min Fx",
            "N",
            fmin,
            None,
            Kind::Info,
            "brake: largest braking force at the contact",
        ),
        Quantity::other(
            "peak_time_s",
            "t",
            "s",
            time[imin] - cfg.t_apply,
            None,
            Kind::Info,
            "brake: time from the torque step to the peak",
        ),
        Quantity::other(
            "peak_mu",
            "Fx/Fz",
            "-",
            fmin / fz[imin],
            None,
            Kind::Info,
            "brake: braking force over normal force at the peak",
        ),
        Quantity::other(
            "peak_kappa",
            "κ",
            "-",
            kap[imin],
            None,
            Kind::Info,
            "brake: slip at the peak",
        ),
        Quantity::other(
            "final_kappa",
            "κ",
            "-",
            mean_between(time, kap, 0.9 * t_end, f64::INFINITY),
            None,
            Kind::Info,
            "brake: slip at the end",
        ),
    ];
    Ok(finish(
        ctx,
        TEST,
        qv,
        h,
        Plot {
            title: format!("Brake torque step {:.0} N m at {:.1} m/s", cfg.torque, cfg.speed),
            x: "time_s".into(),
            ys: vec!["fx_contact_N".into()],
            ys_right: vec!["kappa".into()],
            ..Plot::default()
        },
        Vec::new(),
    ))
}

// ---------------------------------------------------------------------------------------------
// Everything

/// Run every virtual test on the rigid road and on every soil surface of the set and collect
/// one table: parameter, set value, identified value, relative difference. `contexts[0]` must be
/// the rigid road (its kl feeds σ and kl,soil).
pub fn identify_all(contexts: &[Context]) -> Result<Vec<Report>, TestError> {
    let mut reports = Vec::new();
    let mut kl_road = None;
    for (i, ctx) in contexts.iter().enumerate() {
        let mut ctx = ctx.clone();
        ctx.keep_history = false;
        if i == 0 {
            reports.push(tread_drop(&ctx)?);
            reports.push(rotation(&ctx)?);
            reports.push(lateral(&ctx)?);
            reports.push(tilt(&ctx)?);
        }
        reports.push(drop(&ctx)?);
        let sp = spindle_lateral(&ctx)?;
        let kl = sp.quantities[0].value;
        reports.push(sp);
        if !ctx.model.on_soil() {
            reports.push(drum_slip(&ctx)?);
            kl_road.get_or_insert(kl);
        }
        let tr = traction(&ctx)?;
        reports.push(tr);
        let st = steering(&ctx, Some(kl))?;
        let mut derived = Vec::new();
        if ctx.model.on_soil() {
            if let Some(klr) = kl_road {
                derived.push(Quantity::param(
                    "kl_soil",
                    series_remainder(kl, klr),
                    &ctx.resolved,
                    Kind::Derived,
                    "1/kl,soil = 1/kl,tot,soil − 1/kl (both identified)",
                ));
            }
        } else {
            let kk = reports
                .iter()
                .find(|r| r.test == "drum-slip")
                .and_then(|r| r.get("kk"))
                .map(|q| q.value)
                .unwrap_or(f64::NAN);
            derived.push(Quantity::param(
                "kcx",
                kk / ctx.model.contact.a,
                &ctx.resolved,
                Kind::Derived,
                "kcx = kk / a (kk from the drum, a of the set)",
            ));
        }
        reports.push(st);
        if !derived.is_empty() {
            reports.push(Report {
                test: "derived".into(),
                surface: ctx.surface().to_string(),
                quantities: derived,
                lists: Vec::new(),
                history: History::default(),
                plot: Plot::default(),
                notes: Vec::new(),
            });
        }
    }
    Ok(reports)
}

/// The free vibration of a report's history (for tests and plots).
pub fn free_vibration_of(report: &Report, column: &str, t_start: f64) -> Option<FreeVibration> {
    free_vibration(
        report.history.column("time_s")?,
        report.history.column(column)?,
        0.0,
        t_start,
    )
}

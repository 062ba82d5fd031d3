//! Acceptance tests of the rigid ring model: each asserts a physical or numerical fact.

use ring_model::equilibrium::Targets;
use ring_model::model::{ModelOptions, RimState, TireModel};
use ring_model::paramfile::ParamSet;
use ring_model::params::GRAVITY;
use ring_model::terrain::Flat;
use ring_model::virtual_tests::{self as vt, Context, History, Kind, Report, ScenarioConfig};

const LOAD: f64 = 18_911.0;

fn ctx(set: &ParamSet, surface: &str, dt: f64) -> Context {
    Context::new(
        set,
        surface,
        LOAD,
        ModelOptions::default(),
        ScenarioConfig::default(),
        dt,
        ring_model::integrate::DEFAULT_INTERNAL_STEP,
    )
    .unwrap()
}

fn model(set: &ParamSet, surface: &str) -> TireModel {
    TireModel::new(&set.resolve(surface, LOAD).unwrap(), ModelOptions::default()).unwrap()
}

/// Rim height carrying `w` at rest on level ground.
fn rim_height(m: &TireModel, w: f64) -> f64 {
    m.equilibrium(
        &RimState::default(),
        &Flat::GROUND,
        Targets {
            wheel_load: Some(w),
            drive_torque: None,
        },
    )
    .unwrap()
    .1
    .z
}

#[test]
fn static_deflection_is_load_over_ktot_on_road_and_sand() {
    // Deflection from the tire resting under its own weight to the tire carrying 18.911 kN.
    let set = ParamSet::default_set();
    for (surface, key) in [("rigid_road", "ktot"), ("dense_sand", "ktot_soil")] {
        let m = model(&set, surface);
        let deflection = rim_height(&m, 0.0) - rim_height(&m, LOAD);
        let ktot = vt::set_value(&set.resolve(surface, LOAD).unwrap(), key).unwrap();
        let rel = deflection / (LOAD / ktot) - 1.0;
        assert!(
            rel.abs() < 0.005,
            "{surface}: deflection {deflection} m vs F/{key} = {} m ({rel:+.4})",
            LOAD / ktot
        );
    }
}

fn identify(set: &ParamSet) -> Vec<Report> {
    vt::identify_all(&[ctx(set, "rigid_road", 1e-3), ctx(set, "dense_sand", 1e-3)]).unwrap()
}

fn find<'r>(reports: &'r [Report], surface: &str, test: &str, name: &str) -> &'r ring_model::virtual_tests::Quantity {
    reports
        .iter()
        .find(|r| r.surface == surface && r.test == test)
        .and_then(|r| r.get(name))
        .unwrap_or_else(|| panic!("no {name} from {test} on {surface}"))
}

#[test]
fn identify_recovers_the_corrected_set() {
    let set = ParamSet::default_set();
    let reports = identify(&set);
    // every stiffness-type value within 3 %, single-dof dampers within 5 %
    let stiff = [
        ("rigid_road", "drop", "ktot"),
        ("rigid_road", "rotation", "kbtheta"),
        ("rigid_road", "lateral", "kby"),
        ("rigid_road", "tilt", "kbgamma"),
        ("rigid_road", "spindle-lateral", "kl"),
        ("rigid_road", "drum-slip", "kk"),
        ("rigid_road", "traction", "kk"),
        ("rigid_road", "steering", "kf"),
        ("dense_sand", "drop", "ktot_soil"),
        ("dense_sand", "spindle-lateral", "kl_tot_soil"),
        ("dense_sand", "traction", "kk_soil"),
        ("dense_sand", "steering", "kf_soil"),
    ];
    for (s, t, n) in stiff {
        let q = find(&reports, s, t, n);
        assert_eq!(q.kind, Kind::Stiffness);
        let d = q.rel_diff().unwrap();
        assert!(
            d.abs() < 0.03,
            "{n} on {s} from {t}: {} vs {} ({d:+.4})",
            q.value,
            q.set_value.unwrap()
        );
    }
    for (t, n) in [("rotation", "cbtheta"), ("lateral", "cby"), ("tilt", "cbgamma")] {
        let q = find(&reports, "rigid_road", t, n);
        assert_eq!(q.kind, Kind::Damping);
        let d = q.rel_diff().unwrap();
        assert!(d.abs() < 0.05, "{n}: {} vs {} ({d:+.4})", q.value, q.set_value.unwrap());
    }
    // the multi-mode tests are reported as biased, not tuned: the ring's drop decays with ξ ≈ 0.08
    // where the FE tire's did with 0.022
    let xi = find(&reports, "rigid_road", "drop", "xi_tot");
    assert_eq!(xi.kind, Kind::BiasedDamping);
    assert!(xi.value > 0.05 && xi.value < 0.12, "ξtot {}", xi.value);
    assert_eq!(
        find(&reports, "rigid_road", "spindle-lateral", "cl").kind,
        Kind::BiasedDamping
    );
}

#[test]
fn identify_exposes_the_thesis_sets_slips() {
    let set = ParamSet::builtin("rhd_315_80r22_5_thesis").unwrap();
    let reports = identify(&set);
    // ktot from the published kbz and kvr in series is 702.2 kN/m, not the published 765.85
    let ktot = find(&reports, "rigid_road", "drop", "ktot");
    assert!((ktot.value / 702.24e3 - 1.0).abs() < 0.005, "ktot {}", ktot.value);
    assert!((ktot.set_value.unwrap() - 765.85e3).abs() < 1.0);
    // kcx = kk/a is 882.7 kN/m, not the published 1765.3 (the thesis used a/2)
    let kcx = find(&reports, "rigid_road", "derived", "kcx");
    assert!((kcx.value / 882.67e3 - 1.0).abs() < 0.03, "kcx {}", kcx.value);
    assert!(kcx.rel_diff().unwrap() < -0.45);
    // ktot,soil with the published kbz: 220.6 kN/m against the published 226.985
    let kts = find(&reports, "dense_sand", "drop", "ktot_soil");
    assert!((kts.value / 220.59e3 - 1.0).abs() < 0.005, "ktot,soil {}", kts.value);
    // kl,soil from kl,tot,soil and kl: 1087 kN/m, the table says 1078.1
    let kls = find(&reports, "dense_sand", "derived", "kl_soil");
    assert!((kls.value / 1087.0e3 - 1.0).abs() < 0.03, "kl,soil {}", kls.value);
}

/// Steady state at speed `v` with rim spin set for slip `kappa` (no torque target): the force.
fn steady_fx(m: &TireModel, v: f64, kappa: f64) -> (f64, f64, f64) {
    let rim = RimState {
        vx: v,
        spin: v * (1.0 + kappa) / m.contact.rr,
        ..RimState::default()
    };
    let (belt, r) = m
        .equilibrium(
            &rim,
            &Flat::GROUND,
            Targets {
                wheel_load: Some(LOAD),
                drive_torque: None,
            },
        )
        .unwrap();
    let o = m.output(&belt, &r, &Flat::GROUND);
    (o.fx_contact, o.fz_contact, o.moment[1])
}

#[test]
fn sign_conventions() {
    let set = ParamSet::default_set();
    let m = model(&set, "rigid_road");
    // driving: the rim spins faster than rolling → κ > 0, Fx > 0 and the rim needs a driving torque
    let rim = RimState {
        vx: 10.0,
        spin: 10.0 * 1.05 / m.contact.rr,
        ..RimState::default()
    };
    let (b, r) = m
        .equilibrium(
            &rim,
            &Flat::GROUND,
            Targets {
                wheel_load: Some(LOAD),
                drive_torque: None,
            },
        )
        .unwrap();
    let o = m.output(&b, &r, &Flat::GROUND);
    assert!(
        o.kappa > 0.0 && o.fx_contact > 0.0 && o.force[0] > 0.0,
        "κ {} Fx {}",
        o.kappa,
        o.fx_contact
    );
    assert!(
        o.moment[1] < 0.0,
        "the tire resists the driving torque: My {}",
        o.moment[1]
    );
    // a driving torque on the rim of a free-spinning wheel gives Fx > 0
    let (b, r) = m
        .equilibrium(
            &RimState {
                vx: 10.0,
                ..RimState::default()
            },
            &Flat::GROUND,
            Targets {
                wheel_load: Some(LOAD),
                drive_torque: Some(-2000.0),
            },
        )
        .unwrap();
    let o = m.output(&b, &r, &Flat::GROUND);
    assert!(
        o.fx_contact > 0.0 && o.kappa > 0.0,
        "torque 2 kN m: Fx {} κ {}",
        o.fx_contact,
        o.kappa
    );
    // positive slip angle (moving to the right of the heading) → Fy > 0, Mz < 0
    let a = 3f64.to_radians();
    let rim = RimState {
        vx: 10.0 * a.cos(),
        vy: -10.0 * a.sin(),
        ..RimState::default()
    };
    let (b, r) = m
        .equilibrium(
            &rim,
            &Flat::GROUND,
            Targets {
                wheel_load: Some(LOAD),
                drive_torque: Some(0.0),
            },
        )
        .unwrap();
    let o = m.output(&b, &r, &Flat::GROUND);
    assert!(
        o.alpha > 0.0 && o.fy_contact > 0.0 && o.moment[2] < 0.0,
        "α {} Fy {} Mz {}",
        o.alpha,
        o.fy_contact,
        o.moment[2]
    );
    // free rolling: |Fx| = fr Fz
    for surface in ["rigid_road", "dense_sand"] {
        let m = model(&set, surface);
        let (b, r) = m
            .equilibrium(
                &RimState {
                    vx: 10.0,
                    ..RimState::default()
                },
                &Flat::GROUND,
                Targets {
                    wheel_load: Some(LOAD),
                    drive_torque: Some(0.0),
                },
            )
            .unwrap();
        let o = m.output(&b, &r, &Flat::GROUND);
        let ratio = -o.fx_contact / o.fz_contact;
        assert!(
            (ratio / m.contact.fr - 1.0).abs() < 0.01,
            "{surface}: −Fx/Fz {ratio} vs fr {}",
            m.contact.fr
        );
    }
}

#[test]
fn soil_against_road() {
    let set = ParamSet::default_set();
    let reports = identify(&set);
    let v = |s, t, n| find(&reports, s, t, n).value;
    let kk_ratio = v("rigid_road", "drum-slip", "kk") / v("dense_sand", "traction", "kk_soil");
    assert!((3.5..=4.8).contains(&kk_ratio), "kk ratio {kk_ratio}");
    let kf_ratio = v("rigid_road", "steering", "kf") / v("dense_sand", "steering", "kf_soil");
    assert!((2.5..=3.5).contains(&kf_ratio), "kf ratio {kf_ratio}");
    let fr_ratio = v("dense_sand", "traction", "fr_soil") / v("rigid_road", "traction", "fr");
    assert!((3.0..=5.0).contains(&fr_ratio), "motion resistance ratio {fr_ratio}");
    // steady traction: on soil still rising at 50 % slip; on road it levels out after a peak
    // near 20 % (κ = 0.215: the thesis's kk is below the reach of a curve concave at zero
    // peaking at 0.2, crate::curves)
    let road = model(&set, "rigid_road");
    let soil = model(&set, "dense_sand");
    let f = |m: &TireModel, k: f64| steady_fx(m, 5.0, k).0;
    let (s20, s35, s50) = (f(&soil, 0.2), f(&soil, 0.35), f(&soil, 0.5));
    assert!(
        s50 > s35 && s35 > s20 && (s50 - s35) > 0.02 * s50,
        "soil Fx(κ): {s20} {s35} {s50}"
    );
    let (r10, r20, r25, r50) = (f(&road, 0.1), f(&road, 0.2), f(&road, 0.25), f(&road, 0.5));
    let (_, fz, _) = steady_fx(&road, 5.0, 0.2);
    let peak = 0.8 * fz;
    assert!(
        r20 > r10 && (r20 / peak - 1.0).abs() < 0.02,
        "road Fx(0.2) {r20} vs μFz {peak}"
    );
    assert!(
        (r25 / peak - 1.0).abs() < 1e-3 && (r50 / peak - 1.0).abs() < 1e-3,
        "road Fx(0.25) {r25}, Fx(0.5) {r50}: should stay at the peak {peak}"
    );
}

fn rms_rel(a: &[f64], b: &[f64]) -> f64 {
    let (mut e, mut r) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        e += (x - y) * (x - y);
        r += y * y;
    }
    (e / r).sqrt()
}

fn every(h: &History, c: &str, n: usize) -> Vec<f64> {
    h.column(c).unwrap().iter().step_by(n).copied().collect()
}

#[test]
fn one_millisecond_steps_match_a_ten_microsecond_reference() {
    let set = ParamSet::default_set();
    for surface in ["rigid_road", "dense_sand"] {
        for (test, fz, fx) in [
            ("cleat", "wheel_fz_N", "wheel_fx_N"),
            ("brake", "fz_contact_N", "fx_contact_N"),
        ] {
            let run = |dt: f64| {
                let c = ctx(&set, surface, dt);
                if test == "cleat" {
                    vt::cleat(&c).unwrap().history
                } else {
                    vt::brake(&c).unwrap().history
                }
            };
            let (coarse, fine) = (run(1e-3), run(1e-5));
            assert_eq!(coarse.len(), every(&fine, "time_s", 100).len());
            for col in [fz, fx] {
                let e = rms_rel(coarse.column(col).unwrap(), &every(&fine, col, 100));
                assert!(e < 0.01, "{test} on {surface}, {col}: RMS difference {e:.2e}");
            }
        }
    }
}

#[test]
fn runs_are_deterministic() {
    let set = ParamSet::default_set();
    let a = vt::cleat(&ctx(&set, "rigid_road", 1e-3)).unwrap();
    let b = vt::cleat(&ctx(&set, "rigid_road", 1e-3)).unwrap();
    assert_eq!(a.history.columns, b.history.columns);
}

#[test]
fn cleat_spectrum_shows_the_models_modes() {
    // each spectral peak of the spindle forces lies on a mode of the linearised quarter car
    let set = ParamSet::default_set();
    let r = vt::cleat(&ctx(&set, "rigid_road", 1e-3)).unwrap();
    let list = |k: &str| r.lists.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone()).unwrap();
    let peaks = list("peak_frequencies_Hz");
    let modes = list("mode_frequencies_Hz");
    assert!(peaks.len() >= 2, "peaks {peaks:?}");
    // resolution of a 1 s window with a Hann window: ≈ 1.5 Hz
    for p in &peaks {
        let nearest = modes.iter().map(|m| (m - p).abs()).fold(f64::INFINITY, f64::min);
        assert!(nearest < 1.5, "peak {p:.1} Hz is not on a mode ({modes:?})");
    }
}

#[test]
fn static_load_on_the_quarter_car_is_the_test_load() {
    let set = ParamSet::default_set();
    let r = vt::brake(&ctx(&set, "rigid_road", 1e-3)).unwrap();
    let fz0 = r.history.column("wheel_fz_N").unwrap()[0];
    assert!((fz0 / LOAD - 1.0).abs() < 1e-9, "{fz0}");
    let contact = r.history.column("fz_contact_N").unwrap()[0];
    let mb = set.resolve("rigid_road", LOAD).unwrap().tire.mb;
    assert!((contact - LOAD - mb * GRAVITY).abs() < 1e-6, "contact Fz {contact}");
}

#[test]
fn linear_option_is_the_thesis_contact() {
    // with saturation off, Fx = kk κ at any slip
    let set = ParamSet::default_set();
    let r = set.resolve("rigid_road", LOAD).unwrap();
    let m = TireModel::new(
        &r,
        ModelOptions {
            saturation: false,
            ..ModelOptions::default()
        },
    )
    .unwrap();
    for k in [0.05, 0.3] {
        let (fx, _, _) = steady_fx(&m, 8.0, k);
        assert!((fx / (m.contact.kk * k) - 1.0).abs() < 1e-6, "κ {k}: Fx {fx}");
    }
}

#[test]
fn rough_road_response_scales_with_the_iso_class() {
    // the quarter car is close to linear: one ISO class up quadruples the PSD, so the RMS sprung
    // acceleration and the dynamic load coefficient double (same seed, same phases)
    let set = ParamSet::default_set();
    let run = |class: &str| {
        let mut cfg = ScenarioConfig::default();
        cfg.road.class = class.to_string();
        cfg.road.duration = 10.0;
        let c = Context::new(&set, "rigid_road", LOAD, ModelOptions::default(), cfg, 1e-3, 5e-4).unwrap();
        let r = vt::road(&c).unwrap();
        (
            r.get("rms_sprung_accel_m_per_s2").unwrap().value,
            r.get("dynamic_load_coefficient").unwrap().value,
        )
    };
    let (a_b, d_b) = run("B");
    let (a_c, d_c) = run("C");
    assert!((a_c / a_b / 2.0 - 1.0).abs() < 0.05, "acceleration ratio {}", a_c / a_b);
    assert!((d_c / d_b / 2.0 - 1.0).abs() < 0.05, "DLC ratio {}", d_c / d_b);
    assert!(a_b > 0.1 && d_b > 0.01);
}

#[test]
fn a_csv_road_profile_is_read_and_driven() {
    // a 20 mm, 2 m long sine bump written as x_m,z_m
    let dir = std::env::temp_dir().join(format!("ring-road-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bump.csv");
    let mut text = String::from("x_m,z_m\n");
    for i in 0..=400 {
        let x = i as f64 * 0.05;
        let z = if (5.0..7.0).contains(&x) {
            0.01 * (1.0 - (std::f64::consts::PI * (x - 5.0)).cos())
        } else {
            0.0
        };
        text.push_str(&format!("{x},{z}\n"));
    }
    std::fs::write(&path, text).unwrap();
    let set = ParamSet::default_set();
    let mut cfg = ScenarioConfig::default();
    cfg.road.profile_csv = path.display().to_string();
    cfg.road.duration = 1.0;
    let c = Context::new(
        &set,
        "rigid_road",
        LOAD,
        ModelOptions::default(),
        cfg.clone(),
        1e-3,
        5e-4,
    )
    .unwrap();
    let r = vt::road(&c).unwrap();
    let fz = r.history.column("wheel_fz_N").unwrap();
    assert!(
        fz.iter().copied().fold(f64::MIN, f64::max) > 1.05 * LOAD,
        "the bump loads the tire"
    );
    // a malformed profile names the file and line
    std::fs::write(&path, "x_m,z_m\n0,0\n1,abc\n").unwrap();
    let e = vt::road(&Context::new(&set, "rigid_road", LOAD, ModelOptions::default(), cfg, 1e-3, 5e-4).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("bump.csv:3"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_brake_torque_beyond_friction_locks_the_wheel() {
    let set = ParamSet::default_set();
    let mut cfg = ScenarioConfig::default();
    cfg.brake.torque = 20e3;
    cfg.brake.duration = 1.0;
    let c = Context::new(&set, "rigid_road", LOAD, ModelOptions::default(), cfg, 1e-3, 5e-4).unwrap();
    let r = vt::brake(&c).unwrap();
    let h = &r.history;
    let n = h.len();
    let (fx, fz, kap) = (
        h.column("fx_contact_N").unwrap(),
        h.column("fz_contact_N").unwrap(),
        h.column("kappa").unwrap(),
    );
    // sliding: κ → −1 (the brake's friction torque is smoothed below 2 rad/s, so the wheel creeps
    // at the spin where T tanh(Ω/2) = μ Fz R) and the braking force is the friction limit μ Fz
    assert!(kap[n - 1] < -0.9, "κ {}", kap[n - 1]);
    assert!(
        (-fx[n - 1] / (0.8 * fz[n - 1]) - 1.0).abs() < 0.02,
        "Fx/Fz {}",
        fx[n - 1] / fz[n - 1]
    );
}

/// At 10 kN the sliding contact (μ Fz = 8 kN) needs 167 s to bring the 480 t drum to speed, past
/// the configured 160 s: the drum test lengthens its run, says so, and reads kk within 2 %.
#[test]
fn the_drum_test_lengthens_its_run_at_a_light_load() {
    let set = ParamSet::default_set();
    let c = Context::new(
        &set,
        "rigid_road",
        10_000.0,
        ModelOptions::default(),
        ScenarioConfig::default(),
        1e-3,
        ring_model::integrate::DEFAULT_INTERNAL_STEP,
    )
    .unwrap();
    let r = vt::drum_slip(&c).unwrap();
    let kk = r.quantities.iter().find(|q| q.name == "kk").unwrap();
    let e = kk.value / kk.set_value.unwrap() - 1.0;
    assert!(e.abs() < 0.02, "kk {:+.2} %", 100.0 * e);
    assert!(
        r.notes.iter().any(|n| n.contains("run lengthened from 160 s")),
        "{:?}",
        r.notes
    );
    // at the thesis's load the configured run is long enough
    assert!(vt::drum_slip(&ctx(&set, "rigid_road", 1e-3)).unwrap().notes.is_empty());
}

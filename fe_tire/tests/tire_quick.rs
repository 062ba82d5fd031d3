//! The FE tire's virtual tests at Quick fidelity: each asserts physical facts with a stated
//! tolerance. The FE tests that `regenerate --quick` also runs are ignored here: CI checks the
//! same facts on the regeneration's results (`tests/regenerate_quick.rs`) so that each FE test
//! runs once; run them on their own with `-- --ignored`. The Full-fidelity runs and the Quick-vs-Full comparison are the ignored
//! tests at the end (`cargo test --release -p fea_offline --test tire_quick -- --ignored`).

mod common;
use common::{check_release, rel};

use fe_tire::tire::*;
use ring_model::fit::FitTest;
use ring_model::virtual_tests::ScenarioConfig;
use std::path::PathBuf;
use std::sync::OnceLock;

fn tire_file() -> PathBuf {
    let dir = tires_dir();
    // the calibrated tire when it exists (the tests assert facts that hold for both)
    let cal = dir.join("rhd_315_80r22_5_calibrated.toml");
    if cal.exists() {
        cal
    } else {
        dir.join("rhd_315_80r22_5.toml")
    }
}

fn tire() -> &'static FeTire {
    static T: OnceLock<FeTire> = OnceLock::new();
    T.get_or_init(|| {
        let d = TireDescription::from_file(&tire_file()).unwrap();
        FeTire::build(&d, d.inflation_pressure, Fidelity::Quick).unwrap()
    })
}

fn opts() -> TestOptions {
    TestOptions::new(18_911.0, Fidelity::Quick)
}

#[test]
#[ignore = "CI runs the same checks on the regeneration's results (tests/regenerate_quick.rs)"]
fn load_deflection_gives_a_consistent_ktot() {
    let r = load_deflection(tire(), &opts()).unwrap();
    let k = r.value("ktot").unwrap();
    // Quick mesh vs the Full calibration: the stiffness is within 10 % of the calibration
    // target (the Quick–Full difference of ktot is about 5 %, TIRE.md)
    assert!(rel(k, 765.85e3) < 0.10, "ktot {k}");
    // the curve passes through the test load, and its secant is below the tangent (the tire
    // stiffens with load: growing footprint)
    let d = r.info_value("static_deflection_m").unwrap();
    let c = &r.curves[0];
    let i = c.y.iter().position(|&f| f >= 18_911.0).unwrap();
    let d_interp = c.x[i - 1] + (18_911.0 - c.y[i - 1]) / (c.y[i] - c.y[i - 1]) * (c.x[i] - c.x[i - 1]);
    assert!(rel(d_interp, d) < 0.01, "{d_interp} vs {d}");
    assert!(18_911.0 / d < k, "secant {} ≥ tangent {k}", 18_911.0 / d);
    assert!(*c.y.last().unwrap() >= 2.0 * 18_911.0);
    // the footprint test's static deflection at the same load agrees with the curve (1 %)
    let f = footprint(tire(), &opts()).unwrap();
    assert!(rel(f.info_value("static_deflection_m").unwrap(), d) < 0.01);
    let a = f.value("a").unwrap();
    assert!(a > 0.06 && a < 0.16, "half contact length {a}");
}

#[test]
fn masses_are_the_sum_of_the_parts() {
    let t = tire();
    let m = &t.masses;
    let parts: f64 = m.parts.iter().map(|p| p.1).sum();
    assert!(rel(parts, m.total) < 1e-12);
    // the revolved 3D mesh carries the same mass to the polygon error of its hoop sectors
    // (chords at 20° spacing: 1 − sin(θ/2)/(θ/2) ≈ 0.5 %; 1 % allowed)
    let t3 = t
        .model_3d(&Tire3dOptions {
            equilibrate: false,
            ..Default::default()
        })
        .unwrap();
    let mut m3 = 0.0;
    for b in &t3.model.mesh.blocks {
        let sec = t3.model.sections.iter().find(|s| s.block == b.name).unwrap();
        for e in 0..b.len() {
            let x: Vec<[f64; 3]> = b.element(e).iter().map(|&n| t3.model.mesh.nodes[n]).collect();
            m3 += match &sec.kind {
                fe_engine::model::SectionKind::Solid { material, .. } => {
                    material.density() * fe_engine::element::SolidGeom::new(b.kind, &x).unwrap().volume()
                }
                fe_engine::model::SectionKind::Membrane { material, .. } => {
                    material.density
                        * material.thickness
                        * fe_engine::element::MembraneGeom::new(b.kind, &x, [0.0; 3])
                            .unwrap()
                            .area()
                }
            };
        }
    }
    assert!(rel(m3, m.total) < 0.01, "3D {m3} vs section {}", m.total);
    // the tread band, the crown and the whole tire nest
    assert!(m.tread_band < m.crown && m.crown < m.total);
    let r = masses(t, &opts()).unwrap();
    assert_eq!(r.value("mb"), Some(m.total));
    assert_eq!(r.value("ma"), Some(34.8));
}

#[test]
fn inflated_tire_has_the_table_diameter_and_equilibrated_pressure() {
    let t = tire();
    // the mould is fitted so that the inflated outer diameter is Table 2.1's 1092 mm
    assert!((t.r0 - 0.546).abs() < 1e-4, "r0 {}", t.r0);
    // the 3D inflated state: the inflation pressure is self-equilibrated by the rim, so the
    // rim reactions sum to zero (to the round-off of the membrane forces, 1e-6 of p A)
    let mut t3 = t.model_3d(&Tire3dOptions::default()).unwrap();
    assert!((t3.r0 - t.r0).abs() < 2e-3, "3D bottom radius {} vs {}", t3.r0, t.r0);
    t3.fix_rim().unwrap();
    let mut sim = fe_engine::Simulation::new(t3.model.clone(), fe_engine::SolverOptions::default()).unwrap();
    sim.state.u = t3.u0.clone();
    sim.solve_static(&fe_engine::StaticStep::increments(1.0, 1), |_| Ok(()))
        .unwrap();
    let rim = t3.rim_nodes();
    let pa = t.pressure * std::f64::consts::PI * 0.5f64.powi(2);
    for c in 0..3 {
        let f = sim.reaction(&rim, c);
        assert!(f.abs() < 1e-6 * pa, "net rim reaction {c}: {f} N");
    }
}

#[test]
#[ignore = "CI runs the same checks on the regeneration's results (tests/regenerate_quick.rs)"]
fn tread_band_stiffness_and_damping() {
    let r = tread_drop(tire(), &opts()).unwrap();
    let kvr = r.value("kvr").unwrap();
    assert!(kvr > 3e6 && kvr < 5e7, "kvr {kvr}");
    // the band's bounce is damped by the rubber's loss factor η, realised at the bounce
    // frequency: ξ ≈ η/2 for strain energy in rubber; the penalty contact carries part of the
    // compliance without loss and HHT adds ≈ 0.002: 0.3 η/2 … 1.2 η/2
    let eta = tire().desc.damping.loss_factor;
    let xi = r.info_value("xi_tread").unwrap();
    assert!(xi > 0.3 * eta / 2.0 && xi < 1.2 * eta / 2.0, "ξ {xi}");
    let t = &r.targets[0];
    assert_eq!(t.test, FitTest::TreadDrop);
    assert!(
        (t.value[0] - t.value.iter().copied().fold(f64::MIN, f64::max)).abs() < 1e-9,
        "the tread starts touching, at rest"
    );
}

#[test]
#[ignore = "CI runs the same checks on the regeneration's results (tests/regenerate_quick.rs)"]
fn rotation_static_and_dynamic_stiffness_agree() {
    let r = rotation(tire(), &opts()).unwrap();
    let k = r.value("kbtheta").unwrap();
    let kd = r.info_value("rotation_omega2_inertia").unwrap();
    // ω² Iby uses the crown's inertia only; the moving part of the sidewall adds a few per cent
    // of effective inertia, so the dynamic estimate is a little below the static (≤ 10 %)
    assert!(kd < k * 1.02 && kd > 0.9 * k, "static {k}, ω² I {kd}");
    assert!(r.value("cbtheta").unwrap() > 0.0);
    let cfg = ScenarioConfig::default().sidewall;
    check_release(&r.targets[0], FitTest::Rotation, cfg.ramp + cfg.hold);
}

#[test]
#[ignore = "CI runs the same checks on the regeneration's results (tests/regenerate_quick.rs)"]
fn lateral_and_tilt_release_tests() {
    let cfg = ScenarioConfig::default().sidewall;
    for (r, test, k) in [
        (lateral(tire(), &opts()).unwrap(), FitTest::Lateral, "kby"),
        (tilt(tire(), &opts()).unwrap(), FitTest::Tilt, "kbgamma"),
    ] {
        assert!(r.value(k).unwrap() > 0.0);
        check_release(&r.targets[0], test, cfg.ramp + cfg.hold);
    }
}

#[test]
#[ignore = "CI runs the same checks on the regeneration's results (tests/regenerate_quick.rs)"]
fn spindle_lateral_on_the_road() {
    let r = spindle_lateral(tire(), &opts()).unwrap();
    let kl = r.value("kl").unwrap();
    // the spindle compliance includes the sidewall's: kl below the rigid-tread lateral kby
    assert!(kl > 1e5 && kl < 2e6, "kl {kl}");
    assert!(r.value("cl").unwrap() > 0.0);
    let cfg = ScenarioConfig::default().spindle;
    check_release(&r.targets[0], FitTest::SpindleLateral, cfg.ramp + cfg.hold);
}

#[test]
#[ignore = "CI runs the same checks on the regeneration's results (tests/regenerate_quick.rs)"]
fn drop_test_bounces_and_gives_dampers() {
    let r = drop_test(tire(), &opts()).unwrap();
    let xi = r.info_value("xi_tot").unwrap();
    assert!(xi > 0.0 && xi < 0.2, "ξtot {xi}");
    assert!(r.value("ctot").unwrap() > 0.0);
    let t = r.targets.iter().find(|t| t.test == FitTest::Drop).unwrap();
    // starts at rest R0 + 20 mm above the road (the ring model's drop)
    assert!((t.value[0] - (tire().r0 + 0.02)).abs() < 3e-3, "{}", t.value[0]);
    assert!(r.targets.iter().any(|t| t.test == FitTest::TreadDrop));
}

#[test]
#[ignore = "CI runs the same checks on the regeneration's results (tests/regenerate_quick.rs)"]
fn drum_slip_and_steering() {
    let d = drum_slip(tire(), &opts()).unwrap();
    let kk = d.value("kk").unwrap();
    assert!(kk > 3e4 && kk < 2e6, "kk {kk}");
    // the drum's effective rolling radius lies between the loaded radius and R0
    let rr = d.info_value("drum_effective_rolling_radius_m").unwrap();
    assert!(rr < tire().r0 && rr > tire().r0 - 0.05, "Rr {rr}");
    let s = steering(tire(), &opts()).unwrap();
    let kf = s.value("kf").unwrap();
    assert!(kf > 2e4 && kf < 2e6, "kf {kf}");
    // Fy grows with the slip angle (up to the friction limit μ Fz)
    let c = s.curves.iter().find(|c| c.name == "Fy(α)").unwrap();
    assert!(c.y.windows(2).all(|w| w[1] > w[0]), "{:?}", c.y);
    assert!(*c.y.last().unwrap() < 0.8 * 18_911.0 * 1.05);
}

#[test]
#[ignore = "CI runs the same checks on the regeneration's results (tests/regenerate_quick.rs)"]
fn modes_of_the_loaded_tire() {
    let r = modes(tire(), &opts()).unwrap();
    let fl = r.info_value("mode_longitudinal_1_Hz").unwrap();
    let fv = r.info_value("mode_vertical_1_Hz").unwrap();
    assert!(fl > 5.0 && fl < 200.0 && fv > 5.0 && fv < 300.0, "{fl} {fv}");
}

#[test]
fn description_round_trips_and_bad_values_name_the_key() {
    let text = std::fs::read_to_string(tire_file()).unwrap();
    let d = TireDescription::from_toml_str(&text, "t.toml").unwrap();
    // the shipped files are the writer's output
    assert_eq!(d.to_toml_string(), text);
    let back = TireDescription::from_toml_str(&d.to_toml_string(), "back.toml").unwrap();
    assert_eq!(back, d);
    let bad = text.replacen("density_kg_m3 = 693.3", "density_kg_m3 = -693.3", 1);
    let e = TireDescription::from_toml_str(&bad, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("density_kg_m3") && e.contains("-693.3"),
        "{e}"
    );
    let bad = text.replacen("tread_depth_m", "tread_deep_m", 1);
    let e = TireDescription::from_toml_str(&bad, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.toml") && e.contains("tread_deep_m"), "{e}");
}

// ------------------------------------------------------------------------- Full fidelity

#[test]
#[ignore]
fn full_fidelity_calibrated_ktot_is_on_target() {
    let d = TireDescription::from_file(&tire_file()).unwrap();
    let t = FeTire::build(&d, d.inflation_pressure, Fidelity::Full).unwrap();
    let r = load_deflection(&t, &TestOptions::new(18_911.0, Fidelity::Full)).unwrap();
    let k = r.value("ktot").unwrap();
    assert!(rel(k, 765.85e3) < 0.03, "ktot {k}");
}

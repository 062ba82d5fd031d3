//! The FE tire's construction and description at Quick fidelity, each test asserting physical
//! facts with a stated tolerance: the masses, the inflated tire's diameter and self-equilibrated
//! pressure, the description file's round trip. The virtual tests themselves run once, in the
//! Quick regeneration, and `fea_offline/tests/regenerate_quick.rs` checks their facts on its
//! results; the Full-fidelity calibration check is `examples/calibration_check.rs`.

mod common;
use common::rel;

use fe_tire::tire::*;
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
fn description_round_trips_and_bad_values_name_the_key() {
    // the shipped files (uncalibrated and calibrated) are the writer's output
    for file in ["rhd_315_80r22_5.toml", "rhd_315_80r22_5_calibrated.toml"] {
        let text = std::fs::read_to_string(tires_dir().join(file)).unwrap();
        let d = TireDescription::from_toml_str(&text, file).unwrap();
        assert_eq!(d.to_toml_string(), text, "{file}");
        let back = TireDescription::from_toml_str(&d.to_toml_string(), "back.toml").unwrap();
        assert_eq!(back, d);
    }
    let text = std::fs::read_to_string(tire_file()).unwrap();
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

/// The mass calibration: one factor on every density but the steel's puts the FE tire at the
/// weighed mass (the thesis's mb = 72 kg, Table 5.4) exactly (the mass is linear in the
/// densities); every part but the steel scales by the factor, the steel is kept, the crown's
/// inertias and the tread band scale with it (they hold no steel), the record reads back, and a
/// mass the steel alone exceeds or a bad record value is one clear error.
#[test]
fn the_mass_calibration_scales_the_densities_to_the_weighed_mass() {
    let d = TireDescription::from_file(&tire_file()).unwrap();
    let r = calibrate_mass(&d, 72.0, Fidelity::Quick).unwrap();
    let (b, a) = (&r.before, &r.after);
    assert!(rel(a.total, 72.0) < 1e-12, "after {} kg", a.total);
    assert!(r.factor > 0.0 && r.factor < 1.0, "factor {}", r.factor);
    assert!(
        d.membranes.iter().any(|m| m.density >= calibrate::STEEL_DENSITY),
        "the template has a steel part"
    );
    let mut kept = 0;
    for ((name, m0), (_, m1)) in b.parts.iter().zip(&a.parts) {
        if *m0 == 0.0 {
            // the membranes' fibre layers: their mass is the membrane's
            assert_eq!(*m1, 0.0, "{name}");
        } else if rel(*m1, *m0) < 1e-12 {
            kept += 1;
        } else {
            assert!(rel(*m1, r.factor * m0) < 1e-12, "{name}: {m0} -> {m1} kg");
        }
    }
    assert!(kept >= 1, "the steel parts keep their mass");
    for (x0, x1) in [
        (b.tread_band, a.tread_band),
        (b.crown_iby, a.crown_iby),
        (b.crown_ibx, a.crown_ibx),
    ] {
        assert!(rel(x1, r.factor * x0) < 1e-12, "{x0} -> {x1}");
    }
    // the record reads back and names what it scaled
    let text = r.desc.to_toml_string();
    assert!(text.contains("[mass_calibration]\n") && text.contains("weighed_mass_kg = 72"));
    assert_eq!(TireDescription::from_toml_str(&text, "m.toml").unwrap(), r.desc);
    let bad = text.replacen("weighed_mass_kg = 72", "weighed_mass_kg = -72", 1);
    let e = TireDescription::from_toml_str(&bad, "m.toml").unwrap_err().to_string();
    assert!(
        e.contains("m.toml") && e.contains("weighed_mass_kg") && e.contains("-72"),
        "{e}"
    );
    // below the steel's mass: refused, naming it
    let e = calibrate_mass(&d, 1.0, Fidelity::Quick).unwrap_err().to_string();
    assert!(e.contains("steel"), "{e}");
}

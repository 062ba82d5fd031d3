//! The plastic Bekker soil: loading follows p = (kc/b + kφ) zⁿ over the contact area, unloading
//! is elastic with ksoil from the largest sinkage, and rolling onto fresh soil re-loads it.

use ring_model::equilibrium::Targets;
use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::model::{ModelOptions, RimState, TireModel};
use ring_model::paramfile::{BUILTIN, ParamSet, SurfaceParams};
use ring_model::params::{BekkerParams, GRAVITY, SoilParams};
use ring_model::terrain::Flat;

fn bekker_set() -> ParamSet {
    // Wong's sandy loam: n 0.7, kc 5.27 kN/m^1.7, kφ 1515.04 kN/m^2.7
    let text = BUILTIN[0].2.replace(
        "soil_model = \"linear\"",
        "soil_model = \"bekker\"\nn = { value = 0.7, unit = \"-\" }\nkc = { value = 5.27, unit = \"kN/m^(n+1)\" }\nkphi = { value = 1515.04, unit = \"kN/m^(n+2)\" }",
    );
    ParamSet::from_toml_str(&text, "bekker").unwrap()
}

/// The model on the Bekker soil, its soil and Bekker constants, and the Bekker force factor
/// `A (kc/b + kφ)` with the contact area A = 2 a_soil b.
fn bekker_model() -> (TireModel, SoilParams, BekkerParams, f64) {
    let r = bekker_set().resolve("dense_sand", 18911.0).unwrap();
    let SurfaceParams::Soil(s, _, Some(b)) = r.surface else {
        panic!("bekker soil expected")
    };
    let m = TireModel::new(&r, ModelOptions::default()).unwrap();
    let k_b = 2.0 * s.a_soil * m.tire.b * (b.kc / m.tire.b + b.kphi);
    (m, s, b, k_b)
}

fn kin(z: f64, v: f64, t: f64) -> WheelKinematics {
    WheelKinematics::from_heading([v * t, 0.0, z], [v, 0.0, 0.0], 0.0, 0.0, v / 0.458, 0.0, 0.0)
}

#[test]
fn sinkage_follows_bekker_then_unloads_elastically() {
    let (m, s, b, k_b) = bekker_model();
    let t = m.tire;
    // static load on virgin soil: the normal force is the Bekker force of the sinkage
    let (state, rim) = m
        .equilibrium(
            &RimState::default(),
            &Flat::GROUND,
            Targets {
                wheel_load: Some(18911.0),
                drive_torque: None,
            },
        )
        .unwrap();
    let o = m.output(&state, &rim, &Flat::GROUND);
    let f_b = k_b * o.sinkage.powf(b.n);
    assert!(
        (o.fz_contact / f_b - 1.0).abs() < 1e-9,
        "Fz {} vs Bekker {}",
        o.fz_contact,
        f_b
    );
    assert!(
        (o.fz_contact - 18911.0 - t.mb * GRAVITY).abs() < 1e-3,
        "Fz {}",
        o.fz_contact
    );
    assert!((state.soil_zmax - o.sinkage).abs() < 1e-9);
    // lift the wheel 5 mm: the soil springs back along ksoil from the largest sinkage, the rut stays
    let lifted = RimState {
        z: rim.z + 0.005,
        ..rim
    };
    let o2 = m.output(&state, &lifted, &Flat::GROUND);
    assert!(
        o2.sinkage < o.sinkage && o2.sinkage > 0.0,
        "sinkage {} from {}",
        o2.sinkage,
        o.sinkage
    );
    let elastic = f_b - s.ksoil * (o.sinkage - o2.sinkage);
    assert!(
        (o2.fz_contact / elastic - 1.0).abs() < 1e-9,
        "Fz {} vs elastic branch {}",
        o2.fz_contact,
        elastic
    );
    // and the tread takes the same force: kvr (ρ − s)
    assert!((o2.fz_contact / (t.kvr * (o2.rho - o2.sinkage)) - 1.0).abs() < 1e-9);
    // lifted far enough, the tire leaves the rut
    let o3 = m.output(&state, &RimState { z: rim.z + 0.2, ..rim }, &Flat::GROUND);
    assert_eq!(o3.fz_contact, 0.0);
}

#[test]
fn rolling_on_bekker_soil_sinks_to_the_loading_curve() {
    let (m, _s, b, k_b) = bekker_model();
    let t = m.tire;
    // the rim carries 18.911 kN: steady sinkage s with k_b sⁿ = F + mb g
    let fz = 18911.0 + t.mb * GRAVITY;
    let sink = (fz / k_b).powf(1.0 / b.n);
    let z = t.r0 - sink - fz / t.kvr - 18911.0 / t.kbz;
    let mut tire = Tire::new(m, 5e-4);
    tire.initialize(&kin(z, 5.0, 0.0), &TerrainInput::level(0.0)).unwrap();
    let mut last = None;
    for i in 0..2000 {
        last = Some(
            tire.step(&kin(z, 5.0, i as f64 * 1e-3), &TerrainInput::level(0.0), 1e-3)
                .unwrap(),
        );
    }
    let o = last.unwrap();
    assert!(
        (o.tire.sinkage / sink - 1.0).abs() < 0.01,
        "sinkage {} vs {sink}",
        o.tire.sinkage
    );
    assert!((o.force[2] / 18911.0 - 1.0).abs() < 0.01, "wheel load {}", o.force[2]);
}

#[test]
fn bekker_without_constants_is_an_error() {
    let text = BUILTIN[0]
        .2
        .replace("soil_model = \"linear\"", "soil_model = \"bekker\"");
    let e = ParamSet::from_toml_str(&text, "b.toml").unwrap_err().to_string();
    assert!(e.contains("missing key `n`"), "{e}");
}

//! Soil virtual tests at Quick fidelity: physical facts, not thesis numbers (`SOIL.md`).
//!
//! Wall times (release, `RAYON_NUM_THREADS=1`, 2 cores shared with other jobs): plate ≈ 2 s,
//! load–sinkage + motion resistance ≈ 100 s together. The spindle lateral test on soil runs in
//! the Quick regeneration (`fea_offline/tests/regenerate_quick.rs`); its facts and the traction
//! test's are checked by `examples/soil_case.rs --check` (≈ 4.5 and 30 min at Quick).

use fe_tire::on_soil::{self as soil, sinkage::TireVertical};
use fe_tire::soil::{SoilModel, plate::PlateOptions};
use fe_tire::tire::*;

fn tire(pressure: f64) -> FeTire {
    let desc = TireDescription::from_file(&tires_dir().join("rhd_315_80r22_5.toml")).unwrap();
    FeTire::build(&desc, pressure, Fidelity::Quick).unwrap()
}

const P85: f64 = 586_054.0;

/// The dense-sand plate curve (15 cm plate only, a short sinkage) rises monotonically and stays
/// below the elastic (Boussinesq) slope of a rigid punch; its secant falls with sinkage. ≈ 2 s.
#[test]
fn plate_pressure_is_monotonic_in_sinkage() {
    let s = soil::load("dense_sand").unwrap();
    let o = PlateOptions {
        radii: vec![0.075],
        max_sinkage: 0.03,
        increments: 6,
        ..PlateOptions::quick()
    };
    let c = fe_tire::soil::plate::plate_curve(&s, SoilModel::DruckerPrager, 0.075, &o).unwrap();
    assert!(c.points.len() >= 7, "{:?}", c.points);
    for w in c.points.windows(2) {
        assert!(
            w[1].0 > w[0].0 && w[1].1 > w[0].1,
            "pressure not increasing: {:?}",
            c.points
        );
    }
    let (z1, p1) = c.points[1];
    let k_el = fe_tire::soil::plate::boussinesq_slope(s.young(), s.poisson(), 0.075);
    let secant = p1 / z1;
    assert!(
        secant < k_el && secant > 0.0,
        "first secant {secant:.3e} vs Boussinesq {k_el:.3e}"
    );
    // plastic: the secant falls with sinkage
    let (zl, pl) = *c.points.last().unwrap();
    assert!(pl / zl < secant);
}

/// Every soil file loads and gives a positive elastic–plastic material; the stiffer soils are
/// stiffer.
#[test]
fn soils_load_and_are_ordered() {
    let m: Vec<f64> = ["loose_sand", "dense_sand", "silty_sand", "sand_and_gravel"]
        .iter()
        .map(|n| soil::load(n).unwrap().oedometric())
        .collect();
    for w in m.windows(2) {
        assert!(w[1] > w[0], "{m:?}");
    }
}

/// ksoil > 0, the sinkage grows with the load, the vertical equilibrium of tire + rim holds,
/// the tire on soil is softer than the soil alone (series springs); the 1.5 bar tire at 6 kN
/// sinks less than the 85 psi tire at 18.9 kN and has a positive compaction resistance with a
/// coefficient well below 1. ≈ 100 s.
#[test]
fn load_sinkage_and_motion_resistance_dense_sand() {
    let t = tire(P85);
    let s = soil::load("dense_sand").unwrap();
    let r = soil::load_sinkage(
        &t,
        &s,
        SoilModel::DruckerPrager,
        &TestOptions::new(18_911.0, Fidelity::Quick),
        TireVertical::corrected_set(),
    )
    .unwrap();
    let k = r.value("ksoil").unwrap();
    let kt = r.value("ktot_soil").unwrap();
    assert!(k > 0.0 && kt > 0.0 && kt < k, "ksoil {k}, ktot_soil {kt}");
    let c = &r.curves[0];
    for w in c.x.windows(2) {
        assert!(w[1] >= w[0] - 1e-4, "sinkage not increasing: {:?}", c.x);
    }
    assert!(c.y.last().unwrap() > &18_911.0);
    let res = r.info_value("load_balance_residual_N").unwrap();
    assert!(res.abs() < 0.01 * 18_911.0, "load balance residual {res} N");
    assert_eq!(r.surface, "dense_sand");
    let z_85 = r.info_value("sinkage_at_load_m").unwrap();
    let m = soil::motion_resistance(
        &tire(1.5e5),
        &s,
        SoilModel::DruckerPrager,
        &TestOptions::new(6000.0, Fidelity::Quick),
    )
    .unwrap();
    let mr = m.value("motion_resistance").unwrap();
    let cf = m.value("motion_resistance_coefficient").unwrap();
    assert!(mr > 0.0 && cf > 0.0 && cf < 1.0, "{mr} {cf}");
    let z0 = m.info_value("sinkage_z0_m").unwrap();
    assert!(z0 > 0.0 && z0 < z_85, "z0 {z0} vs {z_85}");
    assert_eq!(m.surface, "dense_sand");
}

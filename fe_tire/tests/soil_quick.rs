//! Soil virtual tests at Quick fidelity: physical facts, not thesis numbers (`SOIL.md`).
//!
//! Wall times (release, `RAYON_NUM_THREADS=1`, 2 cores shared with other jobs): plate ≈ 2 s.
//! The load–sinkage, motion-resistance and spindle lateral tests on soil run in the Quick
//! regeneration (`fea_offline/tests/regenerate_quick.rs`, which checks their facts on its
//! results); the traction test's facts are checked by `examples/soil_case.rs --check` (≈ 30 min
//! at Quick).

use fe_tire::on_soil as soil;
use fe_tire::soil::{SoilModel, plate::PlateOptions};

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

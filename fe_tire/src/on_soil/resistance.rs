//! Motion resistance on soil: the thesis's case (Slade 2009, §3, Table 3.3): the tire at
//! 1.5 bar, 6 kN, 25 km/h; motion resistance coefficient = Fx / Fz.
//!
//! Route (a terramechanics estimate, not a rolling simulation): Bekker's compaction
//! resistance of a wheel that sinks by z0 into a terrain of pressure–sinkage law p(z),
//!
//! `R_c = b ∫₀^z0 p(z) dz`,
//!
//! the work per unit travel of pressing a rut of width b and depth z0 (Bekker 1956; Wong,
//! *Theory of Ground Vehicles*, §2.4), with both ingredients from the FE:
//! - `z0`: the FE tire's sinkage at 6 kN on the FE soil ([`super::sinkage::load_sinkage`] on
//!   the tire built at 1.5 bar: `FeTire::build(desc, 1.5e5, fidelity)`), the deepest point of
//!   the soil surface below its settled level at the load;
//! - `b`: the width of the FE contact at 6 kN (extent of the active contact nodes);
//! - `p(z)`: the FE 15 cm plate test on the same soil model ([`crate::soil::plate::plate_curve`],
//!   b_plate = 0.075 m), integrated by the trapezoidal rule to z0.
//!
//! Quasi-static: the speed (25 km/h) enters neither ingredient (rate-independent soil, no
//! inertia); the plate's p(z) is a 15 cm plate's (Bekker's size term kc/b is not rescaled to
//! the tire's width). The rubber's hysteresis (the road's fr) is not included: `R_c` is the
//! soil's share of the motion resistance.

use super::sinkage::{TireVertical, load_sinkage, stage_error};
use crate::soil::file::{Soil, SoilModel};
use crate::soil::plate::{PlateOptions, plate_curve};
use crate::tire::{FeTire, Fidelity, TestOptions};
use crate::vtest::progress;
use crate::vtest::record::{VirtualTestResult, curve, new_result};
use fe_engine::error::{FeError, Result};
use ring_model::params::SoilParams;

/// Inflation pressure of the thesis's motion-resistance case, Pa (1.5 bar).
pub const MR_PRESSURE: f64 = 1.5e5;
/// Vertical load of the case, N.
pub const MR_LOAD: f64 = 6000.0;
/// Speed of the case, m/s (25 km/h; quasi-static here: recorded only).
pub const MR_SPEED: f64 = 25.0 / 3.6;
/// Radius of the plate whose p(z) is integrated, m (the 15 cm plate).
pub const PLATE_RADIUS: f64 = 0.075;

/// `∫₀^z0 p dz` of a table `(z, p)` starting at (0, 0) (trapezoids, the last one cut at z0).
pub fn integrate_to(pts: &[(f64, f64)], z0: f64) -> Option<f64> {
    if pts.is_empty() || pts.last()?.0 < z0 {
        return None;
    }
    let mut s = 0.0;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a.0 >= z0 {
            break;
        }
        let (zb, pb) = if b.0 > z0 {
            (z0, a.1 + (z0 - a.0) / (b.0 - a.0) * (b.1 - a.1))
        } else {
            b
        };
        s += 0.5 * (a.1 + pb) * (zb - a.0);
    }
    Some(s)
}

/// Motion resistance at 1.5 bar, 6 kN (see the module documentation). `tire` supplies the
/// description and fidelity; it is rebuilt at 1.5 bar unless it already is.
pub fn motion_resistance(
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
) -> Result<VirtualTestResult> {
    const TEST: &str = super::SoilTest::MotionResistance.name();
    let t0 = std::time::Instant::now();
    let t15 = if (tire.pressure - MR_PRESSURE).abs() < 1.0 {
        tire.clone()
    } else {
        FeTire::build(&tire.desc, MR_PRESSURE, opts.fidelity).map_err(|e| stage_error(TEST, "tire at 1.5 bar", e))?
    };
    // its deformed states in a directory of their own (the table's load–sinkage test writes the same names)
    let sk_opts = TestOptions {
        load: MR_LOAD,
        out_dir: opts.out_dir.as_ref().map(|d| d.join("motion_resistance")),
        ..opts.clone()
    };
    let sk = load_sinkage(&t15, soil, model, &sk_opts, TireVertical::corrected_set())
        .map_err(|e| stage_error(TEST, "sinkage at 6 kN", e))?;
    let z0 = sk.info_value("sinkage_at_load_m").ok_or_else(|| {
        FeError::InvalidModel(format!(
            "{TEST} (sinkage at 6 kN): the load-sinkage curve does not bracket {MR_LOAD} N"
        ))
    })?;
    let b = sk
        .info_value("contact_width_at_load_m")
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST} (sinkage at 6 kN): no contact width at {MR_LOAD} N")))?;
    progress(
        opts,
        TEST,
        &format!(
            "sinkage at 6 kN: {:.1} mm, contact width {:.0} mm ({:.1} s)",
            z0 * 1e3,
            b * 1e3,
            t0.elapsed().as_secs_f64()
        ),
    );
    // the plate pressed to 1.5 z0 (at least 30 mm), increments as the fidelity's 15 cm run per mm
    let base = match opts.fidelity {
        Fidelity::Quick => PlateOptions::quick(),
        Fidelity::Full | Fidelity::Fine => PlateOptions::full(),
    };
    let zmax = (1.5 * z0).max(0.03);
    let po = PlateOptions {
        radii: vec![PLATE_RADIUS],
        max_sinkage: zmax,
        increments: ((base.increments as f64 * zmax / base.max_sinkage).ceil() as usize).max(8),
        at_rest: opts.soil_rig.at_rest,
        ..base
    };
    let plate = plate_curve(soil, model, PLATE_RADIUS, &po).map_err(|e| stage_error(TEST, "plate p(z)", e))?;
    let work = integrate_to(&plate.points, z0).ok_or_else(|| {
        FeError::InvalidModel(format!(
            "{TEST} (compaction integral): the plate curve stops before z0 = {:.1} mm",
            z0 * 1e3
        ))
    })?;
    let rc = b * work;
    let coeff = rc / MR_LOAD;
    let mut r = new_result(TEST, &soil.name, MR_LOAD);
    r.vtk = sk.vtk.clone();
    r.values.push(("motion_resistance".into(), rc));
    r.values.push(("motion_resistance_coefficient".into(), coeff));
    r.info.push(("sinkage_z0_m".into(), z0));
    r.info.push(("contact_width_b_m".into(), b));
    r.info.push(("plate_work_integral_N_per_m".into(), work));
    r.info.push(("inflation_pressure_Pa".into(), MR_PRESSURE));
    r.info.push(("speed_m_per_s".into(), MR_SPEED));
    r.info.push((
        "ksoil_at_1_5_bar_N_per_m".into(),
        sk.value(SoilParams::KSOIL).unwrap_or(f64::NAN),
    ));
    r.info.push(("sinkage_test_wall_time_s".into(), sk.wall_time_s));
    r.info.push(("plate_wall_time_s".into(), plate.stats.wall_time_s));
    if let Some(p) = plate.pressure_at(z0) {
        r.info.push(("plate_pressure_at_z0_Pa".into(), p));
    }
    let upto: Vec<(f64, f64)> = plate
        .points
        .iter()
        .copied()
        .filter(|p| p.0 <= z0 * 1.5 + 1e-12)
        .collect();
    r.curves.push(curve(
        "plate p(z) used (b = 0.075 m)",
        "sinkage_m",
        "pressure_Pa",
        &upto,
    ));
    r.curves
        .extend(sk.curves.iter().filter(|c| c.name == "load-sinkage").cloned());
    r.mesh = sk.mesh.clone();
    r.solver = format!(
        "load-sinkage: {}; plate: axisymmetric, {} chunks to {:.0} mm",
        sk.solver,
        po.increments,
        zmax * 1e3
    );
    r.notes.push(format!(
        "Bekker compaction resistance with the FE soil (fallback route, not rolling): R_c = b ∫0^z0 p(z) dz = {:.3} m × {:.0} N/m = {:.0} N; z0 = {:.1} mm the FE tire's sinkage at 6 kN (1.5 bar), b the FE contact width there, p(z) the FE 15 cm plate; coefficient R_c / 6 kN",
        b,
        work,
        rc,
        z0 * 1e3
    ));
    r.notes.push("quasi-static: 25 km/h does not enter (rate-independent soil, no inertia); only the soil's compaction share of the motion resistance (no bulldozing, no rubber hysteresis); the 15 cm plate's p(z) is not rescaled to the tire's width".into());
    r.notes.extend(sk.notes.iter().map(|n| format!("sinkage at 6 kN: {n}")));
    r.wall_time_s = t0.elapsed().as_secs_f64();
    Ok(r)
}

#[cfg(test)]
mod tests {
    #[test]
    fn integral_of_a_linear_pressure() {
        let pts: Vec<(f64, f64)> = (0..=10).map(|i| (i as f64 * 0.01, i as f64 * 1000.0)).collect();
        // p = 1e5 z: ∫0^0.055 = 0.5e5 · 0.055² = 151.25
        assert!((super::integrate_to(&pts, 0.055).unwrap() - 151.25).abs() < 1e-9);
        assert!(super::integrate_to(&pts, 0.2).is_none());
    }
}

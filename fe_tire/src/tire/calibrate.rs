//! Calibration, as the thesis did and no further (thesis ch. 2: "calibrated to the maker's
//! load–deflection curves by adjusting thickness h, C10/C01 of tread and undertread, and E of
//! sidewall and undertread"): one scale factor λ on the rubber moduli the thesis names — the
//! parent-sheet modulus E of every sidewall part (Table 2.3 parts 1–8 and 10) and C10, C01 of
//! the undertread (its "E") — found by a secant iteration on `ln ktot(ln λ)` so that the
//! load–deflection slope at the test load is the target (765.85 kN/m at 18.911 kN). Nothing
//! else changes; the mould is re-fitted to the Table 2.1 diameter at every λ.
//!
//! A tire's weighed mass may calibrate one more factor, on the densities
//! ([`calibrate_mass`]): the compounds' and the cord–rubber composites' densities are the
//! uncertain ones (the steel's is kept), and the mass, the belt's inertias and the tread band's
//! mass all follow from them.

use super::desc::{CalibrationRecord, MembraneLocation};
use super::{FeTire, Fidelity, TestOptions, TireDescription, load_deflection};
use fe_engine::error::FeError;
use ring_model::params::RigidParams;

/// The quantities scaled, as written in the calibration record.
pub const SCALED: [&str; 2] = ["sidewall parent-sheet E (membranes 1-8, 10)", "undertread C10 and C01"];

/// Options of the calibration.
#[derive(Clone, Debug)]
pub struct CalibrateOptions {
    /// Target load–deflection slope, N/m (thesis: 765.85 kN/m).
    pub target_ktot: f64,
    /// Load of the slope, N (thesis: 18.911 kN).
    pub load: f64,
    pub fidelity: Fidelity,
    /// Stop when |ktot/target − 1| is below this (the requirement is 3 %).
    pub tolerance: f64,
    pub max_iterations: usize,
    pub verbose: bool,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        CalibrateOptions {
            target_ktot: 765.85e3,
            load: super::RATED_LOAD,
            fidelity: Fidelity::Full,
            tolerance: 0.005,
            max_iterations: 8,
            verbose: false,
        }
    }
}

/// Outcome of a calibration.
#[derive(Clone, Debug)]
pub struct CalibrationResult {
    /// The calibrated description (with its calibration record).
    pub desc: TireDescription,
    pub factor: f64,
    pub ktot_before: f64,
    pub ktot_after: f64,
    /// `(λ, ktot)` of every evaluation.
    pub history: Vec<(f64, f64)>,
    pub wall_time_s: f64,
}

/// The description with the named moduli scaled by `lambda` (from the uncalibrated values).
pub fn scaled(base: &TireDescription, lambda: f64) -> TireDescription {
    let mut d = base.clone();
    for m in d.membranes.iter_mut() {
        if m.location == MembraneLocation::Sidewall {
            m.parent_young *= lambda;
        }
    }
    d.undertread.c10 *= lambda;
    d.undertread.c01 *= lambda;
    d
}

/// Calibrates `base` (its calibration record, if any, is ignored: it starts from its values).
pub fn calibrate(base: &TireDescription, opts: &CalibrateOptions) -> Result<CalibrationResult, FeError> {
    let timer = std::time::Instant::now();
    let eval = |lambda: f64| -> Result<f64, FeError> {
        let d = scaled(base, lambda);
        let tire = FeTire::build(&d, d.inflation_pressure, opts.fidelity)?;
        let r = load_deflection(&tire, &TestOptions::new(opts.load, opts.fidelity))?;
        let k = r
            .value(RigidParams::KTOT)
            .ok_or_else(|| FeError::InvalidModel("calibration: load-deflection gave no ktot".into()))?;
        if opts.verbose {
            fe_engine::log::line(
                "calibrate",
                format_args!(
                    "λ = {lambda:.5}: ktot = {:.2} kN/m ({:+.2} %)",
                    k / 1e3,
                    100.0 * (k / opts.target_ktot - 1.0)
                ),
            );
        }
        Ok(k)
    };
    let mut hist: Vec<(f64, f64)> = Vec::new();
    let k0 = eval(1.0)?;
    hist.push((1.0, k0));
    let mut lam: f64 = 1.0;
    let mut k = k0;
    // sensitivity guess d ln k / d ln λ (the pneumatic part of ktot does not scale)
    let mut b: f64 = 0.1;
    for _ in 0..opts.max_iterations {
        if (k / opts.target_ktot - 1.0).abs() <= opts.tolerance {
            break;
        }
        let step = ((opts.target_ktot / k).ln() / b).clamp(-2.0, 2.0);
        let lam_new = (lam.ln() + step).exp().clamp(0.02, 50.0);
        let k_new = eval(lam_new)?;
        hist.push((lam_new, k_new));
        let db = (k_new.ln() - k.ln()) / (lam_new.ln() - lam.ln());
        if db.is_finite() && db > 1e-3 {
            b = db;
        }
        lam = lam_new;
        k = k_new;
    }
    if (k / opts.target_ktot - 1.0).abs() > 0.03 {
        return Err(FeError::InvalidModel(format!(
            "calibration: ktot {:.1} kN/m after {} evaluations is not within 3 % of {:.2} kN/m (λ = {lam:.4}; the named moduli cannot reach the target)",
            k / 1e3,
            hist.len(),
            opts.target_ktot / 1e3
        )));
    }
    let mut desc = scaled(base, lam);
    desc.calibration = Some(CalibrationRecord {
        target_ktot: opts.target_ktot,
        load: opts.load,
        fidelity: opts.fidelity.name().into(),
        factor: lam,
        quantities: SCALED.iter().map(|s| s.to_string()).collect(),
        ktot_before: k0,
        ktot_after: k,
        iterations: hist.len(),
    });
    Ok(CalibrationResult {
        desc,
        factor: lam,
        ktot_before: k0,
        ktot_after: k,
        history: hist,
        wall_time_s: timer.elapsed().as_secs_f64(),
    })
}

/// Densities at or above this are steel's (the bead wire bundle, 8730 kg/m³ in Table 2.3's part
/// 10), known figures the mass calibration keeps.
pub const STEEL_DENSITY: f64 = 7000.0;

/// What the mass calibration scales, as written in its record.
fn mass_scaled() -> String {
    format!(
        "every solid's and membrane's density below {STEEL_DENSITY:.0} kg/m^3 (the compounds and the cord-rubber composites; the steel kept)"
    )
}

/// Outcome of a mass calibration.
#[derive(Clone, Debug)]
pub struct MassCalibrationResult {
    /// The calibrated description (with its mass calibration record).
    pub desc: TireDescription,
    pub factor: f64,
    /// The FE tire's masses before and after.
    pub before: super::TireMasses,
    pub after: super::TireMasses,
}

/// The description with every density but the steel's multiplied by `factor`.
pub fn density_scaled(base: &TireDescription, factor: f64) -> TireDescription {
    let mut d = base.clone();
    for p in [
        &mut d.tread,
        &mut d.tread_shoulder,
        &mut d.undertread,
        &mut d.bead_filler,
    ] {
        if p.density < STEEL_DENSITY {
            p.density *= factor;
        }
    }
    for m in d.membranes.iter_mut() {
        if m.density < STEEL_DENSITY {
            m.density *= factor;
        }
    }
    d
}

/// Calibrates one factor λ on the densities ([`density_scaled`]) so that the FE tire without
/// its rim weighs `weighed` kg: its mass is linear in the densities, `m(λ) = m_steel + λ m_rest`,
/// so two builds (λ = 1, 2) give `λ = (weighed − m_steel) / m_rest` exactly. Nothing else
/// changes (the mould and the inflated shape do not depend on the densities). The ktot
/// calibration's record, if any, is kept.
pub fn calibrate_mass(
    base: &TireDescription,
    weighed: f64,
    fidelity: Fidelity,
) -> Result<MassCalibrationResult, FeError> {
    if !(weighed.is_finite() && weighed > 0.0) {
        return Err(FeError::InvalidModel(format!(
            "mass calibration: the weighed mass must be positive (got {weighed} kg)"
        )));
    }
    let mass = |d: &TireDescription| -> Result<super::TireMasses, FeError> {
        Ok(FeTire::build(d, d.inflation_pressure, fidelity)?.masses)
    };
    let before = mass(base)?;
    let doubled = mass(&density_scaled(base, 2.0))?.total;
    let rest = doubled - before.total;
    let steel = before.total - rest;
    if weighed <= steel {
        return Err(FeError::InvalidModel(format!(
            "mass calibration: the weighed mass {weighed} kg is not above the steel parts' {steel:.3} kg, which are kept"
        )));
    }
    let factor = (weighed - steel) / rest;
    let mut desc = density_scaled(base, factor);
    let after = mass(&desc)?;
    desc.mass_calibration = Some(super::desc::MassCalibrationRecord {
        weighed_mass: weighed,
        fidelity: fidelity.name().into(),
        factor,
        scaled: mass_scaled(),
        mass_before: before.total,
        mass_after: after.total,
    });
    Ok(MassCalibrationResult {
        desc,
        factor,
        before,
        after,
    })
}

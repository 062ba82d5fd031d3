//! Constitutive models, written in the total Lagrangian setting: each solid material maps
//! the deformation gradient `F` (through the right Cauchy–Green tensor `C = FᵀF` or the
//! Green–Lagrange strain `E = ½(C − I)`) to the second Piola–Kirchhoff stress `S` and the
//! material tangent `ℂ = ∂S/∂E` (Voigt 6×6, engineering shear strains, so that the Voigt
//! entries equal the tensor components `ℂ_IJKL`).
//!
//! Voigt order: `[11, 22, 33, 12, 23, 13]`.
//!
//! The element kernels convert `(S, ℂ)` to the first Piola–Kirchhoff stress `P = F S` and
//! the first elasticity tensor `𝔸_iJkL = δ_ik S_JL + F_iI ℂ_IJKL F_kK` ([`first_pk`]).
//!
//! One file per model, each stating its formulas: [`linear_elastic`], [`mooney_rivlin`], [`j2`],
//! [`drucker_prager`], [`mohr_coulomb`], [`cam_clay`] and the layered [`membrane`]; the Voigt
//! algebra and the conversion to `(P, 𝔸)` in [`tensor`]; the strain measures of the plasticity
//! models (Green–Lagrange, Hencky) in [`strain`]. This module holds [`SolidMaterial`], the
//! dispatch to the models, the integration-point history and the parameter checks, and
//! re-exports every model's types and the tensor functions (`material::MooneyRivlin`,
//! `material::first_pk`).

pub mod cam_clay;
pub mod drucker_prager;
pub mod j2;
pub mod linear_elastic;
pub mod membrane;
pub mod mohr_coulomb;
pub mod mooney_rivlin;
pub mod strain;
pub mod tensor;

pub use cam_clay::ModifiedCamClay;
pub use drucker_prager::{DpMatch, DruckerPrager};
pub use j2::J2Plastic;
pub use linear_elastic::LinearElastic;
pub use membrane::{LayeredMembrane, MembraneLayer};
pub use mohr_coulomb::MohrCoulomb;
pub use mooney_rivlin::MooneyRivlin;
pub use strain::StrainMeasure;
pub use tensor::{first_pk, green_lagrange, isotropic_tangent, lame, sym_to_voigt, voigt, voigt_to_sym};

use crate::error::{FeError, Result};
use nalgebra::{Matrix3, Matrix6};
use strain::in_strain_measure;
use tensor::symmetric_part;

/// Number of history values stored per integration point (plastic strain, 6 Voigt
/// components with tensor shear, plus the accumulated equivalent plastic strain).
pub const N_HIST: usize = 7;

/// History variables of one integration point.
pub type History = [f64; N_HIST];

fn check_positive(mat: &str, key: &str, v: f64) -> Result<()> {
    if v.is_nan() || v <= 0.0 || !v.is_finite() {
        return Err(FeError::InvalidMaterial {
            material: mat.into(),
            key: key.into(),
            value: v,
            reason: "must be positive and finite".into(),
        });
    }
    Ok(())
}

fn check_nonneg(mat: &str, key: &str, v: f64) -> Result<()> {
    if v.is_nan() || v < 0.0 || !v.is_finite() {
        return Err(FeError::InvalidMaterial {
            material: mat.into(),
            key: key.into(),
            value: v,
            reason: "must be non-negative and finite".into(),
        });
    }
    Ok(())
}

/// Checks a frictional soil's strength data: `c ≥ 0`, `0 ≤ φ < 90°`, `0 ≤ ψ ≤ φ`.
fn check_strength(mat: &str, cohesion: f64, friction_angle: f64, dilatancy_angle: f64) -> Result<()> {
    check_nonneg(mat, "cohesion", cohesion)?;
    if !(0.0..std::f64::consts::FRAC_PI_2).contains(&friction_angle) {
        return Err(FeError::InvalidMaterial {
            material: mat.into(),
            key: "friction_angle".into(),
            value: friction_angle,
            reason: "must lie in [0, 90) degrees".into(),
        });
    }
    if !(dilatancy_angle >= 0.0 && dilatancy_angle <= friction_angle) {
        return Err(FeError::InvalidMaterial {
            material: mat.into(),
            key: "dilatancy_angle".into(),
            value: dilatancy_angle,
            reason: "must lie in [0, friction_angle] (radians here; degrees in the files)".into(),
        });
    }
    Ok(())
}

fn check_poisson(mat: &str, nu: f64) -> Result<()> {
    if !(nu > -1.0 && nu < 0.5) {
        return Err(FeError::InvalidMaterial {
            material: mat.into(),
            key: "poisson".into(),
            value: nu,
            reason: "must lie in (-1, 0.5)".into(),
        });
    }
    Ok(())
}

/// A solid (3D or axisymmetric) material.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SolidMaterial {
    LinearElastic(LinearElastic),
    MooneyRivlin(MooneyRivlin),
    J2Plastic(J2Plastic),
    DruckerPrager(DruckerPrager),
    MohrCoulomb(MohrCoulomb),
    ModifiedCamClay(ModifiedCamClay),
}

impl SolidMaterial {
    /// Mass density [kg/m³].
    pub fn density(&self) -> f64 {
        match self {
            SolidMaterial::LinearElastic(m) => m.density,
            SolidMaterial::MooneyRivlin(m) => m.density,
            SolidMaterial::J2Plastic(m) => m.density,
            SolidMaterial::DruckerPrager(m) => m.density,
            SolidMaterial::MohrCoulomb(m) => m.density,
            SolidMaterial::ModifiedCamClay(m) => m.density,
        }
    }

    /// True when the material carries history (plasticity).
    pub fn has_history(&self) -> bool {
        matches!(
            self,
            SolidMaterial::J2Plastic(_)
                | SolidMaterial::DruckerPrager(_)
                | SolidMaterial::MohrCoulomb(_)
                | SolidMaterial::ModifiedCamClay(_)
        )
    }

    /// Small-strain (shear modulus, bulk modulus), used for penalty and time-step estimates.
    pub fn small_strain_moduli(&self) -> (f64, f64) {
        match self {
            SolidMaterial::LinearElastic(m) => moduli(m.young, m.poisson),
            SolidMaterial::MooneyRivlin(m) => (2.0 * (m.c10 + m.c01), m.bulk),
            SolidMaterial::J2Plastic(m) => moduli(m.young, m.poisson),
            SolidMaterial::DruckerPrager(m) => moduli(m.young, m.poisson),
            SolidMaterial::MohrCoulomb(m) => moduli(m.young, m.poisson),
            SolidMaterial::ModifiedCamClay(m) => moduli(m.young, m.poisson),
        }
    }

    /// Checks parameters; `name` is used in the error.
    pub fn validate(&self, name: &str) -> Result<()> {
        match self {
            SolidMaterial::LinearElastic(m) => {
                check_positive(name, "young", m.young)?;
                check_poisson(name, m.poisson)?;
                check_nonneg(name, "density", m.density)
            }
            SolidMaterial::MooneyRivlin(m) => {
                check_nonneg(name, "c10", m.c10)?;
                check_nonneg(name, "c01", m.c01)?;
                check_positive(name, "c10 + c01", m.c10 + m.c01)?;
                check_positive(name, "bulk", m.bulk)?;
                check_nonneg(name, "density", m.density)
            }
            SolidMaterial::J2Plastic(m) => {
                check_positive(name, "young", m.young)?;
                check_poisson(name, m.poisson)?;
                check_positive(name, "yield_stress", m.yield_stress)?;
                check_nonneg(name, "hardening", m.hardening)?;
                check_nonneg(name, "density", m.density)
            }
            SolidMaterial::DruckerPrager(m) => {
                check_positive(name, "young", m.young)?;
                check_poisson(name, m.poisson)?;
                check_strength(name, m.cohesion, m.friction_angle, m.dilatancy_angle)?;
                if m.dilation_limit.is_nan() || m.dilation_limit <= 0.0 {
                    return Err(FeError::InvalidMaterial {
                        material: name.into(),
                        key: "dilation_limit".into(),
                        value: m.dilation_limit,
                        reason: "must be > 0 (plastic volumetric strain; infinity: no cut-off)".into(),
                    });
                }
                check_nonneg(name, "density", m.density)
            }
            SolidMaterial::MohrCoulomb(m) => {
                check_positive(name, "young", m.young)?;
                check_poisson(name, m.poisson)?;
                check_strength(name, m.cohesion, m.friction_angle, m.dilatancy_angle)?;
                check_nonneg(name, "density", m.density)
            }
            SolidMaterial::ModifiedCamClay(m) => {
                check_positive(name, "young", m.young)?;
                check_poisson(name, m.poisson)?;
                check_positive(name, "critical_state_slope", m.critical_state_slope)?;
                check_nonneg(name, "tension_strength", m.tension_strength)?;
                check_positive(name, "preconsolidation", m.preconsolidation)?;
                check_positive(name, "plastic_compression_index", m.plastic_compression_index)?;
                check_nonneg(name, "density", m.density)
            }
        }
    }

    /// True when the consistent tangent has major symmetry: every material except the
    /// non-associative Drucker–Prager cone (ψ < φ) and modified Cam-clay (its hardening).
    pub fn symmetric_tangent(&self) -> bool {
        match self {
            SolidMaterial::DruckerPrager(m) => {
                m.dilatancy_angle == m.friction_angle && m.dilation_limit == f64::INFINITY
            }
            SolidMaterial::MohrCoulomb(m) => m.dilatancy_angle == m.friction_angle,
            SolidMaterial::ModifiedCamClay(_) => false,
            _ => true,
        }
    }

    /// Second Piola–Kirchhoff stress and material tangent at deformation gradient `f`.
    /// `hist_old` is the converged history, `hist_new` receives the updated one.
    /// The tangent is symmetric: for a material whose consistent tangent is not
    /// ([`Self::symmetric_tangent`]) its symmetric part; [`Self::stress_full`] gives it whole.
    pub fn stress(&self, f: &Matrix3<f64>, hist_old: &History, hist_new: &mut History) -> (Matrix3<f64>, Matrix6<f64>) {
        let (s, c) = self.stress_full(f, hist_old, hist_new);
        if self.symmetric_tangent() {
            (s, c)
        } else {
            (s, symmetric_part(&c))
        }
    }

    /// As [`Self::stress`] with the full consistent tangent (non-symmetric for the
    /// non-associative Drucker–Prager cone).
    pub fn stress_full(
        &self,
        f: &Matrix3<f64>,
        hist_old: &History,
        hist_new: &mut History,
    ) -> (Matrix3<f64>, Matrix6<f64>) {
        // the preconditioner tangent is dropped before the strain-measure transformation,
        // which then maps one tangent instead of two
        let one = |(s, [c, _]): (Matrix3<f64>, [Matrix6<f64>; 2])| (s, [c]);
        let (s, [c]) = match self {
            SolidMaterial::DruckerPrager(m) => in_strain_measure(m.strain, f, |e| {
                one(drucker_prager::dp_update(m, e, hist_old, hist_new))
            }),
            SolidMaterial::MohrCoulomb(m) => {
                in_strain_measure(m.strain, f, |e| one(mohr_coulomb::mc_update(m, e, hist_old, hist_new)))
            }
            SolidMaterial::ModifiedCamClay(m) => in_strain_measure(m.strain, f, |e| {
                one(cam_clay::cam_clay_update(m, e, hist_old, hist_new))
            }),
            _ => {
                let (s, c) = self.stress_symmetric_material(f, hist_old, hist_new);
                (s, [c])
            }
        };
        (s, c)
    }

    /// Stress, full consistent tangent and a symmetric positive semi-definite tangent to
    /// precondition the non-symmetric solve with (the same tangent for every material with
    /// [`Self::symmetric_tangent`]; for non-associative Drucker–Prager the associative cone's
    /// tangent at the same state).
    pub fn stress_and_preconditioner(
        &self,
        f: &Matrix3<f64>,
        hist_old: &History,
        hist_new: &mut History,
    ) -> (Matrix3<f64>, [Matrix6<f64>; 2]) {
        match self {
            SolidMaterial::DruckerPrager(m) => {
                return in_strain_measure(m.strain, f, |e| drucker_prager::dp_update(m, e, hist_old, hist_new));
            }
            SolidMaterial::MohrCoulomb(m) => {
                return in_strain_measure(m.strain, f, |e| mohr_coulomb::mc_update(m, e, hist_old, hist_new));
            }
            SolidMaterial::ModifiedCamClay(m) => {
                return in_strain_measure(m.strain, f, |e| cam_clay::cam_clay_update(m, e, hist_old, hist_new));
            }
            _ => {}
        }
        let (s, c) = self.stress_symmetric_material(f, hist_old, hist_new);
        (s, [c, c])
    }

    /// The update of the materials whose tangent is symmetric (all but Drucker–Prager,
    /// which [`Self::stress_and_preconditioner`] handles).
    fn stress_symmetric_material(
        &self,
        f: &Matrix3<f64>,
        hist_old: &History,
        hist_new: &mut History,
    ) -> (Matrix3<f64>, Matrix6<f64>) {
        match self {
            SolidMaterial::LinearElastic(m) => {
                *hist_new = *hist_old;
                linear_elastic::linear_elastic(m, f)
            }
            SolidMaterial::MooneyRivlin(m) => {
                *hist_new = *hist_old;
                mooney_rivlin::mooney_rivlin(m, &(f.transpose() * f))
            }
            SolidMaterial::J2Plastic(m) => j2::j2_update(m, f, hist_old, hist_new),
            SolidMaterial::DruckerPrager(_) | SolidMaterial::MohrCoulomb(_) | SolidMaterial::ModifiedCamClay(_) => {
                unreachable!(
                    "Drucker–Prager, Mohr–Coulomb and Cam-clay are updated by stress_full and stress_and_preconditioner"
                )
            }
        }
    }
}

fn moduli(e: f64, nu: f64) -> (f64, f64) {
    (e / (2.0 * (1.0 + nu)), e / (3.0 * (1.0 - 2.0 * nu)))
}

/// Elastic predictor of the plasticity models: Lamé λ, shear G, bulk K and the trial stress
/// `ℂᵉ : (ε − εᵖ)` with `εᵖ` of the converged history.
fn elastic_trial(young: f64, poisson: f64, e: &Matrix3<f64>, ep: &Matrix3<f64>) -> (f64, f64, f64, Matrix3<f64>) {
    let (lambda, g) = lame(young, poisson);
    let ee = e - ep;
    let s_tr = Matrix3::identity() * (lambda * ee.trace()) + ee * (2.0 * g);
    (lambda, g, lambda + 2.0 * g / 3.0, s_tr)
}

fn hist_ep(h: &History) -> Matrix3<f64> {
    voigt_to_sym(&[h[0], h[1], h[2], h[3], h[4], h[5]])
}

fn store_ep(h: &mut History, ep: &Matrix3<f64>, alpha: f64) {
    let v = sym_to_voigt(ep);
    h[..6].copy_from_slice(&v);
    h[6] = alpha;
}

/// Finite-difference checks of the models' tangents, shared by their tests.
#[cfg(test)]
mod test_support {
    use super::tensor::VOIGT;
    use super::*;

    pub(super) fn fd_check(mat: &SolidMaterial, f: &Matrix3<f64>, hist: &History) -> f64 {
        // ℂ vs central differences of S(E): perturb C symmetric components through F = U.
        let mut h_new = [0.0; N_HIST];
        let (_, cv) = mat.stress_full(f, hist, &mut h_new);
        // work in terms of E: build F from C via F' = F + δ, use S(E) numerically through
        // the polar-free route: perturb E directly using F = sqrt(2E + I) (symmetric).
        let e0 = green_lagrange(f);
        let h = 1e-7;
        let mut err: f64 = 0.0;
        let scale = cv.abs().max();
        for q in 0..6 {
            let (i, j) = VOIGT[q];
            let mut ep = e0;
            let mut em = e0;
            let d = if i == j { h } else { h / 2.0 };
            ep[(i, j)] += d;
            em[(i, j)] -= d;
            if i != j {
                ep[(j, i)] += d;
                em[(j, i)] -= d;
            }
            let fp = sqrt_spd(&(ep * 2.0 + Matrix3::identity()));
            let fm = sqrt_spd(&(em * 2.0 + Matrix3::identity()));
            let (sp, _) = mat.stress(&fp, hist, &mut h_new);
            let (sm, _) = mat.stress(&fm, hist, &mut h_new);
            let col: Vec<f64> = sym_to_voigt(&sp)
                .iter()
                .zip(sym_to_voigt(&sm).iter())
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect();
            for p in 0..6 {
                err = err.max((col[p] - cv[(p, q)]).abs() / scale);
            }
        }
        err
    }

    /// Largest deviation, relative to max |ℂ|, of the tangent `c` from central differences
    /// (step 1e-8) of a small-strain update `stress(ε)` at `e`. A shear pair
    /// `E_ij = E_ji = h/2` enters `ℂ : dE` twice: `dS = h ℂ[:, q]`.
    pub(super) fn small_strain_fd_error(
        stress: impl Fn(&Matrix3<f64>) -> Matrix3<f64>,
        e: &Matrix3<f64>,
        c: &Matrix6<f64>,
    ) -> f64 {
        let h = 1e-8;
        let mut err: f64 = 0.0;
        for (q, &(i, j)) in VOIGT.iter().enumerate() {
            let mut ep = *e;
            let mut em = *e;
            let d = if i == j { h } else { 0.5 * h };
            ep[(i, j)] += d;
            em[(i, j)] -= d;
            if i != j {
                ep[(j, i)] += d;
                em[(j, i)] -= d;
            }
            let sp = sym_to_voigt(&stress(&ep));
            let sm = sym_to_voigt(&stress(&em));
            for p in 0..6 {
                let fd = (sp[p] - sm[p]) / (2.0 * h);
                err = err.max((fd - c[(p, q)]).abs() / c.abs().max());
            }
        }
        err
    }

    pub(super) fn sqrt_spd(c: &Matrix3<f64>) -> Matrix3<f64> {
        let eig = c.symmetric_eigen();
        let d = Matrix3::from_diagonal(&eig.eigenvalues.map(|x| x.sqrt()));
        eig.eigenvectors * d * eig.eigenvectors.transpose()
    }
}

//! Linear elastic material in the Saint Venant–Kirchhoff form:
//!
//! `W = λ/2 (tr E)² + μ E : E`, `S = λ tr(E) I + 2μ E`, `ℂ = λ I⊗I + 2μ 𝕀`,
//!
//! `E = ½ (FᵀF − I)`, `λ = E ν / ((1 + ν)(1 − 2ν))`, `μ = E / (2 (1 + ν))`. Hooke's law for small
//! strains, frame-invariant for large rotations.

use super::tensor::{green_lagrange, isotropic_tangent, lame};
use nalgebra::{Matrix3, Matrix6};

/// Linear elastic material in the Saint Venant–Kirchhoff form
/// `S = λ tr(E) I + 2μ E`, `ℂ = λ I⊗I + 2μ 𝕀`.
/// For small strains this is Hooke's law; it is frame-invariant for large rotations.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearElastic {
    /// Young's modulus E (Pa).
    pub young: f64,
    /// Poisson's ratio ν [-].
    pub poisson: f64,
    /// Mass density ρ [kg/m³].
    pub density: f64,
}

/// Second Piola–Kirchhoff stress and tangent of a [`LinearElastic`] material at deformation
/// gradient `f`.
pub(super) fn linear_elastic(m: &LinearElastic, f: &Matrix3<f64>) -> (Matrix3<f64>, Matrix6<f64>) {
    let e = green_lagrange(f);
    let (l, mu) = lame(m.young, m.poisson);
    let s = Matrix3::identity() * (l * e.trace()) + e * (2.0 * mu);
    (s, isotropic_tangent(l, mu))
}

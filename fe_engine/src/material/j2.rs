//! Elastic–plastic J2 (von Mises) material with linear isotropic hardening `H` (`H = 0`:
//! elastic–perfectly plastic).
//!
//! In the strain measure `ε` of [`StrainMeasure`] (Hencky by default),
//! `σ = ℂᵉ : (ε − εᵖ)`, `ℂᵉ = λ I⊗I + 2μ 𝕀`, `K = λ + 2μ/3`:
//!
//! - yield `f = q − (σy + H ᾱ) ≤ 0`, `q = √(3/2) |dev σ|`, `ᾱ` the accumulated equivalent
//!   plastic strain;
//! - radial return from the trial stress `σ_tr = ℂᵉ : (ε − εᵖ_n)`: `Δγ = f_tr / (3μ + H)`,
//!   `dev σ = θ dev σ_tr`, `θ = 1 − 3μΔγ/q_tr`, `εᵖ = εᵖ_n + √(3/2) Δγ n`, `ᾱ = ᾱ_n + Δγ`,
//!   `n = dev σ_tr / |dev σ_tr|`;
//! - consistent tangent `ℂ = K I⊗I + 2μ θ 𝕀_dev − 2μ θ̄ n⊗n`, `θ̄ = 1/(1 + H/3μ) − (1 − θ)`.

use super::strain::{StrainMeasure, log_strain};
use super::tensor::{add_dyad, dev, green_lagrange, idev, isotropic_tangent};
use super::{History, elastic_trial, hist_ep, store_ep};
use nalgebra::{Matrix3, Matrix6};

/// Elastic–plastic J2 (von Mises) material with linear isotropic hardening `H`
/// (`H = 0`: elastic–perfectly plastic, the thesis's soil material).
///
/// Additive split `ε = εᵉ + εᵖ` of the strain measure chosen by `strain` (Hencky by
/// default, see [`StrainMeasure`]), stress `σ = ℂᵉ : (ε − εᵖ)` conjugate to it. Yield function
/// `f = q − (σy + H ᾱ)`, `q = √(3/2 |dev S|²)`; radial return
/// `Δγ = f_trial / (3μ + H)`, `dev S = (1 − 3μΔγ/q_trial) dev S_trial`,
/// `Eᵖ += Δγ (3/2) dev S / q`. Consistent tangent
/// `ℂ = K I⊗I + 2μ θ 𝕀_dev − 2μ θ̄ n⊗n`, `θ = 1 − 3μΔγ/q_trial`,
/// `θ̄ = 1/(1 + H/3μ) − (1 − θ)`, `n = dev S_trial / |dev S_trial|`.
#[derive(Clone, Debug, PartialEq)]
pub struct J2Plastic {
    pub young: f64,
    pub poisson: f64,
    /// Initial yield stress σy (Pa) (uniaxial).
    pub yield_stress: f64,
    /// Linear isotropic hardening modulus H (Pa).
    pub hardening: f64,
    pub density: f64,
    pub strain: StrainMeasure,
}

/// `(S, ℂ)` of a [`J2Plastic`] material at deformation gradient `f` in its strain measure.
pub(super) fn j2_update(
    m: &J2Plastic,
    f: &Matrix3<f64>,
    old: &History,
    new: &mut History,
) -> (Matrix3<f64>, Matrix6<f64>) {
    match m.strain {
        StrainMeasure::GreenLagrange => j2_return(m, &green_lagrange(f), old, new),
        StrainMeasure::Logarithmic => log_strain(&(f.transpose() * f), |e| j2_return(m, e, old, new)),
    }
}

/// The radial return `ε ↦ (σ, ℂ)` of [`J2Plastic`] in its strain measure.
fn j2_return(m: &J2Plastic, e: &Matrix3<f64>, old: &History, new: &mut History) -> (Matrix3<f64>, Matrix6<f64>) {
    let ep = hist_ep(old);
    let (lambda, mu, kb, s_tr) = elastic_trial(m.young, m.poisson, e, &ep);
    let alpha = old[6];
    let d_tr = dev(&s_tr);
    let norm = d_tr.norm();
    let q_tr = (1.5f64).sqrt() * norm;
    let sy = m.yield_stress + m.hardening * alpha;
    let f = q_tr - sy;
    if f <= 0.0 || norm == 0.0 {
        *new = *old;
        return (s_tr, isotropic_tangent(lambda, mu));
    }
    let dg = f / (3.0 * mu + m.hardening);
    let theta = 1.0 - 3.0 * mu * dg / q_tr;
    let n = d_tr / norm;
    let s = Matrix3::identity() * s_tr.trace() / 3.0 + d_tr * theta;
    let ep_new = ep + n * (dg * (1.5f64).sqrt());
    store_ep(new, &ep_new, alpha + dg);
    let theta_bar = 1.0 / (1.0 + m.hardening / (3.0 * mu)) - (1.0 - theta);
    let mut c = idev() * (2.0 * mu * theta);
    add_dyad(&mut c, kb, &Matrix3::identity(), &Matrix3::identity());
    add_dyad(&mut c, -2.0 * mu * theta_bar, &n, &n);
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::test_support::fd_check;
    use crate::material::{N_HIST, SolidMaterial};

    /// The consistent tangent matches central differences of the stress in both strain
    /// measures, below and beyond yield, at large strain and at coincident stretches (where the
    /// Hencky strain's divided differences take their limits), and elastically at `F = I`.
    #[test]
    fn j2_tangent_matches_finite_differences() {
        let f = Matrix3::new(1.05, 0.02, -0.01, 0.03, 0.97, 0.015, -0.02, 0.01, 1.02);
        for strain in [StrainMeasure::GreenLagrange, StrainMeasure::Logarithmic] {
            let j2 = SolidMaterial::J2Plastic(J2Plastic {
                young: 20e6,
                poisson: 0.25,
                yield_stress: 16e3,
                hardening: 1e5,
                density: 1.0,
                strain,
            });
            assert!(fd_check(&j2, &f, &[0.0; N_HIST]) < 1e-6, "{strain:?}");
            // large strain
            let fl = Matrix3::new(1.4, 0.2, -0.1, 0.1, 0.8, 0.15, -0.2, 0.1, 1.1);
            assert!(fd_check(&j2, &fl, &[0.0; N_HIST]) < 1e-6, "{strain:?} large");
            // coincident stretches (uniaxial): the divided differences take their limits
            let fu = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.3, 0.9, 0.9));
            assert!(fd_check(&j2, &fu, &[0.0; N_HIST]) < 1e-6, "{strain:?} uniaxial");
        }
        let le = SolidMaterial::J2Plastic(J2Plastic {
            young: 20e6,
            poisson: 0.25,
            yield_stress: 1e12,
            hardening: 0.0,
            density: 1.0,
            strain: StrainMeasure::Logarithmic,
        });
        assert!(fd_check(&le, &Matrix3::identity(), &[0.0; N_HIST]) < 1e-6, "identity");
    }
}

//! Compressible Mooney–Rivlin rubber with the isochoric/volumetric split
//!
//! `W = C10 (Ī1 − 3) + C01 (Ī2 − 3) + K/2 (J − 1)²`, `Ī1 = J^(−2/3) I1`, `Ī2 = J^(−4/3) I2`,
//!
//! `J = det F`, `I1 = tr C`, `I2 = ½ ((tr C)² − tr C²)`, `I3 = det C = J²`; small-strain shear
//! modulus `μ = 2 (C10 + C01)`, bulk modulus `K`. Written as `W(I1, I2, I3)` with
//! `W_a = ∂W/∂I_a`, `W_ab = ∂²W/∂I_a∂I_b`:
//!
//! - `W1 = C10 I3^(−1/3)`, `W2 = C01 I3^(−2/3)`,
//!   `W3 = −C10/3 I1 I3^(−4/3) − 2/3 C01 I2 I3^(−5/3) + K (J − 1)/(2J)`;
//! - `W13 = −C10/3 I3^(−4/3)`, `W23 = −2/3 C01 I3^(−5/3)`,
//!   `W33 = 4/9 C10 I1 I3^(−7/3) + 10/9 C01 I2 I3^(−8/3) + K/(4J³)` (the others zero);
//! - `S = 2 (W1 ∂I1 + W2 ∂I2 + W3 ∂I3)`, `∂I1 = I`, `∂I2 = I1 I − C`, `∂I3 = I3 C⁻¹`;
//! - `ℂ = 4 Σ_ab W_ab ∂I_a⊗∂I_b + 4 W2 (I⊗I − 𝕀) + 4 W3 I3 (C⁻¹⊗C⁻¹ − C⁻¹⊙C⁻¹)`.

use super::tensor::{add_dyad, add_odot};
use nalgebra::{Matrix3, Matrix6};

/// Compressible Mooney–Rivlin rubber with the isochoric/volumetric split
/// `W = C10 (Ī1 − 3) + C01 (Ī2 − 3) + K/2 (J − 1)²`, with `Ī1 = J^(-2/3) I1`,
/// `Ī2 = J^(-4/3) I2`, `J = det F`. Small-strain shear modulus `μ = 2 (C10 + C01)`.
///
/// Written as `W(I1, I2, I3)` of the invariants of `C`:
/// `S = 2 (W1 I + W2 (I1 I − C) + W3 I3 C⁻¹)` and
/// `ℂ = 4 Σ_ab W_ab ∂I_a⊗∂I_b + 4 W2 (I⊗I − 𝕀) + 4 W3 I3 (C⁻¹⊗C⁻¹ − C⁻¹⊙C⁻¹)`.
#[derive(Clone, Debug, PartialEq)]
pub struct MooneyRivlin {
    /// C10 (Pa).
    pub c10: f64,
    /// C01 (Pa).
    pub c01: f64,
    /// Bulk modulus K (Pa).
    pub bulk: f64,
    /// Mass density ρ [kg/m³].
    pub density: f64,
}

impl MooneyRivlin {
    /// Mooney–Rivlin with the bulk modulus from a small-strain Poisson ratio:
    /// `K = 2μ(1+ν) / (3(1−2ν))`, `μ = 2 (C10 + C01)` (how the thesis's Table 2.2 gives it).
    pub fn from_poisson(c10: f64, c01: f64, poisson: f64, density: f64) -> Self {
        let mu = 2.0 * (c10 + c01);
        let bulk = 2.0 * mu * (1.0 + poisson) / (3.0 * (1.0 - 2.0 * poisson));
        Self {
            c10,
            c01,
            bulk,
            density,
        }
    }
}

/// `(S, ℂ)` of a [`MooneyRivlin`] material at the right Cauchy–Green tensor `c`.
pub(super) fn mooney_rivlin(m: &MooneyRivlin, c: &Matrix3<f64>) -> (Matrix3<f64>, Matrix6<f64>) {
    let id = Matrix3::identity();
    let i1 = c.trace();
    let i2 = 0.5 * (i1 * i1 - (c * c).trace());
    let i3 = c.determinant();
    let j = i3.sqrt();
    let cinv = c.try_inverse().unwrap_or_else(Matrix3::identity);
    let (c10, c01, k) = (m.c10, m.c01, m.bulk);
    let w1 = c10 * i3.powf(-1.0 / 3.0);
    let w2 = c01 * i3.powf(-2.0 / 3.0);
    let w3 =
        -c10 / 3.0 * i1 * i3.powf(-4.0 / 3.0) - 2.0 / 3.0 * c01 * i2 * i3.powf(-5.0 / 3.0) + k * (j - 1.0) / (2.0 * j);
    let w13 = -c10 / 3.0 * i3.powf(-4.0 / 3.0);
    let w23 = -2.0 / 3.0 * c01 * i3.powf(-5.0 / 3.0);
    let w33 = 4.0 / 9.0 * c10 * i1 * i3.powf(-7.0 / 3.0)
        + 10.0 / 9.0 * c01 * i2 * i3.powf(-8.0 / 3.0)
        + k / (4.0 * j * j * j);
    let di1 = id;
    let di2 = id * i1 - c;
    let di3 = cinv * i3;
    let s = (di1 * w1 + di2 * w2 + di3 * w3) * 2.0;
    let mut cv = Matrix6::zeros();
    add_dyad(&mut cv, 4.0 * w13, &di1, &di3);
    add_dyad(&mut cv, 4.0 * w13, &di3, &di1);
    add_dyad(&mut cv, 4.0 * w23, &di2, &di3);
    add_dyad(&mut cv, 4.0 * w23, &di3, &di2);
    add_dyad(&mut cv, 4.0 * w33, &di3, &di3);
    // W2 (I⊗I − 𝕀)
    add_dyad(&mut cv, 4.0 * w2, &id, &id);
    add_odot(&mut cv, -4.0 * w2, &id);
    // W3 I3 (C⁻¹⊗C⁻¹ − C⁻¹⊙C⁻¹)
    add_dyad(&mut cv, 4.0 * w3 * i3, &cinv, &cinv);
    add_odot(&mut cv, -4.0 * w3 * i3, &cinv);
    (s, cv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::test_support::fd_check;
    use crate::material::{N_HIST, SolidMaterial, isotropic_tangent};

    #[test]
    fn mooney_rivlin_small_strain_limit() {
        // at F = I + ε (small), S ≈ λ tr ε I + 2με with μ = 2(C10 + C01), λ = K − 2μ/3
        let m = MooneyRivlin {
            c10: 0.67e6,
            c01: 2.46e6,
            bulk: 100e6,
            density: 1.0,
        };
        let (_, cv) = mooney_rivlin(&m, &Matrix3::identity());
        let mu = 2.0 * (m.c10 + m.c01);
        let lam = m.bulk - 2.0 * mu / 3.0;
        let ci = isotropic_tangent(lam, mu);
        assert!((cv - ci).abs().max() / ci.abs().max() < 1e-12);
    }

    /// The tangent matches central differences of the stress at a general deformation.
    #[test]
    fn mooney_rivlin_tangent_matches_finite_differences() {
        let f = Matrix3::new(1.05, 0.02, -0.01, 0.03, 0.97, 0.015, -0.02, 0.01, 1.02);
        let mr = SolidMaterial::MooneyRivlin(MooneyRivlin {
            c10: 0.67e6,
            c01: 2.46e6,
            bulk: 500e6,
            density: 1.0,
        });
        assert!(fd_check(&mr, &f, &[0.0; N_HIST]) < 1e-6);
    }
}

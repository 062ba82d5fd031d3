//! Strain measures in which the plasticity models split elastic and plastic strain additively,
//! `ε = εᵉ + εᵖ`, each model's small-strain update `ε ↦ (σ, ℂ_σ)` acting on `ε` and its
//! conjugate stress:
//!
//! - Green–Lagrange `E = ½ (C − I)`, `C = FᵀF`, conjugate to the second Piola–Kirchhoff `S`:
//!   the update's `(σ, ℂ_σ)` are `(S, ℂ)` as they are;
//! - material Hencky `E_H = ½ ln C = Q diag(½ ln λ_a) Qᵀ` (`C = Q diag(λ_a) Qᵀ`), conjugate
//!   stress `T` (Miehe–Apel–Lambrecht): with `ℓ(x) = ½ ln x`, by the Daleckii–Krein formulas
//!   `S = 2 Dℓ(C)[T]`, `ℂ[H] = 4 Dℓ(C)[ℂ_T : Dℓ(C)[H]] + 4 D²ℓ(C)[T, H]`,
//!   `Dℓ(C)[H] = Q (ℓ^[1] ∘ Ĥ) Qᵀ`,
//!   `D²ℓ(C)[H, K]_ab = Σ_c ℓ^[2](λ_a, λ_c, λ_b) (Ĥ_ac K̂_cb + K̂_ac Ĥ_cb)` (`Ĥ = QᵀHQ`), from the
//!   divided differences `ℓ^[1](a, b) = (ℓ(a) − ℓ(b)) / (a − b)` (`ℓ'(a) = 1/(2a)` at `a = b`) and
//!   `ℓ^[2](x, y, z) = (ℓ^[1](x, y) − ℓ^[1](y, z)) / (x − z)` (`ℓ''/2` at coincident arguments).

use super::tensor::{VOIGT, green_lagrange, sym_to_voigt, voigt_to_sym};
use nalgebra::{Matrix3, Matrix6};

/// Strain measure in which the plasticity models split elastic and plastic strain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum StrainMeasure {
    /// Additive split of the Green–Lagrange strain `E = ½(C − I)`, stress = PK2 `S`.
    /// Exact for large rotations, but only for moderate strains (≲ a few %).
    GreenLagrange,
    /// Additive split of the material Hencky strain `E_H = ½ ln C` (Miehe–Apel–Lambrecht):
    /// the return mapping acts on `E_H` and its conjugate stress `T` (the rotated Kirchhoff
    /// stress for isotropy); valid for large strains with small elastic strains. The PK2 stress
    /// and tangent follow from the Daleckii–Krein formulas:
    /// `S = 2 Dℓ(C)[T]`, `ℂ[H] = 4 Dℓ(C)[ℂ_T : Dℓ(C)[H]] + 4 D²ℓ(C)[T, H]`, `ℓ = ½ ln`,
    /// `Dℓ(C)[H] = Q (ℓ^[1] ∘ QᵀHQ) Qᵀ`, `D²ℓ(C)[H, K]_ab = Σ_c ℓ^[2](λ_a, λ_c, λ_b)(Ĥ_ac K̂_cb + K̂_ac Ĥ_cb)`
    /// (first and second divided differences of ℓ on the eigenvalues λ of C).
    #[default]
    Logarithmic,
}

/// First divided difference of `ℓ(x) = ½ ln x` (stable for close arguments).
fn l1(a: f64, b: f64) -> f64 {
    let d = a - b;
    if d.abs() <= 1e-12 * a.abs().max(b.abs()) {
        0.5 / (0.5 * (a + b))
    } else {
        0.5 * (d / b).ln_1p() / d
    }
}

/// Second divided difference of `ℓ(x) = ½ ln x` (symmetric in its arguments).
fn l2(x: f64, y: f64, z: f64) -> f64 {
    let mut v = [x, y, z];
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let gap = v[2] - v[0];
    if gap <= 1e-4 * v[1] {
        // Taylor about the mean: ℓ''/2 + ℓ'''/6 · Σ(v − c), ℓ'' = −1/(2c²), ℓ''' = 1/c³
        let c = (v[0] + v[1] + v[2]) / 3.0;
        -0.25 / (c * c) + (v[0] + v[1] + v[2] - 3.0 * c) / (6.0 * c * c * c)
    } else {
        (l1(v[0], v[1]) - l1(v[1], v[2])) / (v[0] - v[2])
    }
}

/// Wraps a small-strain constitutive update `ε ↦ (σ, ℂ_σ)` into the Hencky-strain
/// formulation of [`StrainMeasure::Logarithmic`]; returns `(S, ℂ)` for the right Cauchy–Green `c`.
pub(super) fn log_strain(
    c: &Matrix3<f64>,
    inner: impl FnOnce(&Matrix3<f64>) -> (Matrix3<f64>, Matrix6<f64>),
) -> (Matrix3<f64>, Matrix6<f64>) {
    let (s, [cv]) = log_strain_tangents(c, |e| {
        let (t, ct) = inner(e);
        (t, [ct])
    });
    (s, cv)
}

/// A small-strain update `update(strain) → (stress, tangents)` in the chosen strain measure at
/// deformation gradient `f`: Green–Lagrange directly, logarithmic through
/// [`log_strain_tangents`] (each of the `N` tangents transformed).
pub(super) fn in_strain_measure<const N: usize>(
    strain: StrainMeasure,
    f: &Matrix3<f64>,
    update: impl FnOnce(&Matrix3<f64>) -> (Matrix3<f64>, [Matrix6<f64>; N]),
) -> (Matrix3<f64>, [Matrix6<f64>; N]) {
    match strain {
        StrainMeasure::GreenLagrange => update(&green_lagrange(f)),
        StrainMeasure::Logarithmic => log_strain_tangents(&(f.transpose() * f), update),
    }
}

/// [`log_strain`] for several tangents of the same stress (e.g. a non-symmetric consistent
/// tangent and a symmetric preconditioner): one eigen-decomposition, each tangent transformed.
fn log_strain_tangents<const N: usize>(
    c: &Matrix3<f64>,
    inner: impl FnOnce(&Matrix3<f64>) -> (Matrix3<f64>, [Matrix6<f64>; N]),
) -> (Matrix3<f64>, [Matrix6<f64>; N]) {
    let eig = c.symmetric_eigen();
    let q = eig.eigenvectors;
    let lam = eig.eigenvalues;
    let mut f1 = Matrix3::zeros();
    for a in 0..3 {
        for b in 0..3 {
            f1[(a, b)] = l1(lam[a], lam[b]);
        }
    }
    // the second divided differences, symmetric in their three arguments: 10 distinct values,
    // computed once here rather than once per tangent column
    let mut f2 = [[[0.0; 3]; 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            for c in b..3 {
                let v = l2(lam[a], lam[b], lam[c]);
                for (i, j, k) in [(a, b, c), (a, c, b), (b, a, c), (b, c, a), (c, a, b), (c, b, a)] {
                    f2[i][j][k] = v;
                }
            }
        }
    }
    let eh = q * Matrix3::from_diagonal(&lam.map(|x| 0.5 * x.ln())) * q.transpose();
    let (t, cts) = inner(&eh);
    let th = q.transpose() * t * q;
    let df = |h: &Matrix3<f64>| -> Matrix3<f64> {
        let hh = q.transpose() * h * q;
        q * f1.component_mul(&hh) * q.transpose()
    };
    let s = df(&t) * 2.0;
    let mut cvs = [Matrix6::zeros(); N];
    for col in 0..6 {
        let (i, j) = VOIGT[col];
        let mut h = Matrix3::zeros();
        if i == j {
            h[(i, i)] = 1.0;
        } else {
            h[(i, j)] = 0.5;
            h[(j, i)] = 0.5;
        }
        // dE_H = Dℓ(C)[2H]; dT = ℂ_T : dE_H (engineering shear in Voigt)
        let de = df(&(h * 2.0));
        let dev = sym_to_voigt(&de);
        let dv = [dev[0], dev[1], dev[2], 2.0 * dev[3], 2.0 * dev[4], 2.0 * dev[5]];
        // 2 D²ℓ(C)[T, 2H]
        let hh = q.transpose() * (h * 2.0) * q;
        let mut g = Matrix3::zeros();
        for a in 0..3 {
            for b in 0..3 {
                let mut sum = 0.0;
                for cc in 0..3 {
                    sum += f2[a][cc][b] * (th[(a, cc)] * hh[(cc, b)] + hh[(a, cc)] * th[(cc, b)]);
                }
                g[(a, b)] = sum;
            }
        }
        let term2 = q * g * q.transpose() * 2.0;
        for (ct, cv) in cts.iter().zip(cvs.iter_mut()) {
            let mut dt = [0.0; 6];
            for r in 0..6 {
                dt[r] = (0..6).map(|k| ct[(r, k)] * dv[k]).sum();
            }
            let term1 = df(&voigt_to_sym(&dt)) * 2.0;
            let colv = sym_to_voigt(&(term1 + term2));
            for r in 0..6 {
                cv[(r, col)] = colv[r];
            }
        }
    }
    // symmetrize the round-off, unless the inner tangent is itself non-symmetric
    for (ct, cv) in cts.iter().zip(cvs.iter_mut()) {
        if (ct - ct.transpose()).abs().max() <= 1e-12 * ct.abs().max() {
            *cv = (*cv + cv.transpose()) * 0.5;
        }
    }
    (s, cvs)
}

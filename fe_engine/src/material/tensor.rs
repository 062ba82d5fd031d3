//! Tensor algebra of the constitutive models, in Voigt form.
//!
//! Voigt order `[11, 22, 33, 12, 23, 13]`. A symmetric tensor's Voigt vector holds its tensor
//! components; a tangent `ℂ` (6×6) acts on engineering shear strains, so that its entries equal
//! the tensor components `ℂ_IJKL`.
//!
//! - Green–Lagrange strain `E = ½ (FᵀF − I)`; deviator `dev A = A − ⅓ tr(A) I`;
//! - isotropic elasticity `ℂ = λ I⊗I + 2μ 𝕀` with the Lamé constants
//!   `λ = E ν / ((1 + ν)(1 − 2ν))`, `μ = E / (2 (1 + ν))`; `𝕀_dev = 𝕀 − ⅓ I⊗I`;
//! - dyads `(A⊗B)_IJKL = A_IJ B_KL` and `(A⊙A)_IJKL = ½ (A_IK A_JL + A_IL A_JK)`;
//! - the element kernels' first Piola–Kirchhoff stress `P = F S` and first elasticity tensor
//!   `𝔸_iJkL = δ_ik S_JL + F_iI ℂ_IJKL F_kK` ([`first_pk`]).

use nalgebra::{Matrix3, Matrix6};

pub(super) const VOIGT: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)];

/// Voigt index of the tensor component `(i, j)`.
#[inline]
pub fn voigt(i: usize, j: usize) -> usize {
    match (i.min(j), i.max(j)) {
        (0, 0) => 0,
        (1, 1) => 1,
        (2, 2) => 2,
        (0, 1) => 3,
        (1, 2) => 4,
        _ => 5,
    }
}

/// Symmetric tensor → Voigt vector of its tensor components.
pub fn sym_to_voigt(a: &Matrix3<f64>) -> [f64; 6] {
    let mut v = [0.0; 6];
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        v[k] = a[(i, j)];
    }
    v
}

/// Voigt vector of tensor components → symmetric tensor.
pub fn voigt_to_sym(v: &[f64; 6]) -> Matrix3<f64> {
    let mut a = Matrix3::zeros();
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        a[(i, j)] = v[k];
        a[(j, i)] = v[k];
    }
    a
}

/// Isotropic elasticity tensor `λ I⊗I + 2μ 𝕀` in Voigt form (engineering shear strain).
pub fn isotropic_tangent(lambda: f64, mu: f64) -> Matrix6<f64> {
    let mut c = Matrix6::zeros();
    for i in 0..3 {
        for j in 0..3 {
            c[(i, j)] = lambda;
        }
        c[(i, i)] += 2.0 * mu;
        c[(i + 3, i + 3)] = mu;
    }
    c
}

/// Lamé constants from Young's modulus and Poisson's ratio.
pub fn lame(e: f64, nu: f64) -> (f64, f64) {
    let mu = e / (2.0 * (1.0 + nu));
    let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    (lambda, mu)
}

/// Green–Lagrange strain `E = ½(FᵀF − I)`.
pub fn green_lagrange(f: &Matrix3<f64>) -> Matrix3<f64> {
    (f.transpose() * f - Matrix3::identity()) * 0.5
}

/// `ℂ += c · (A⊗B)` in Voigt form, `A`, `B` symmetric.
pub(super) fn add_dyad(cv: &mut Matrix6<f64>, c: f64, a: &Matrix3<f64>, b: &Matrix3<f64>) {
    let av = sym_to_voigt(a);
    let bv = sym_to_voigt(b);
    for i in 0..6 {
        for j in 0..6 {
            cv[(i, j)] += c * av[i] * bv[j];
        }
    }
}

/// `ℂ += c · (A⊙A)`, `(A⊙A)_IJKL = ½ (A_IK A_JL + A_IL A_JK)`.
pub(super) fn add_odot(cv: &mut Matrix6<f64>, c: f64, a: &Matrix3<f64>) {
    for (p, &(i, j)) in VOIGT.iter().enumerate() {
        for (q, &(k, l)) in VOIGT.iter().enumerate() {
            cv[(p, q)] += c * 0.5 * (a[(i, k)] * a[(j, l)] + a[(i, l)] * a[(j, k)]);
        }
    }
}

pub(super) fn dev(a: &Matrix3<f64>) -> Matrix3<f64> {
    a - Matrix3::identity() * (a.trace() / 3.0)
}

/// `𝕀_dev = 𝕀 − ⅓ I⊗I` in Voigt form.
pub(super) fn idev() -> Matrix6<f64> {
    let mut c = Matrix6::zeros();
    for i in 0..3 {
        for j in 0..3 {
            c[(i, j)] = -1.0 / 3.0;
        }
        c[(i, i)] += 1.0;
        c[(i + 3, i + 3)] = 0.5;
    }
    c
}

/// `½(ℂ + ℂᵀ)`.
pub(super) fn symmetric_part(c: &Matrix6<f64>) -> Matrix6<f64> {
    (c + c.transpose()) * 0.5
}

/// First Piola–Kirchhoff stress `P = F S` (row-major 9-vector, index `3i + J`) and the first
/// elasticity tensor `𝔸_(iJ)(kL) = δ_ik S_JL + Σ F_iI ℂ_IJKL F_kK` (9×9, row-major).
pub fn first_pk(f: &Matrix3<f64>, s: &Matrix3<f64>, cv: &Matrix6<f64>, p: &mut [f64; 9], a: &mut [[f64; 9]; 9]) {
    let fs = f * s;
    for i in 0..3 {
        for jj in 0..3 {
            p[3 * i + jj] = fs[(i, jj)];
        }
    }
    // T[(i,J)][(K,L)] = Σ_I F_iI ℂ_IJKL
    let mut t = [[0.0f64; 9]; 9];
    for i in 0..3 {
        for jj in 0..3 {
            for kk in 0..3 {
                for ll in 0..3 {
                    let col = voigt(kk, ll);
                    let mut sum = 0.0;
                    for ii in 0..3 {
                        sum += f[(i, ii)] * cv[(voigt(ii, jj), col)];
                    }
                    t[3 * i + jj][3 * kk + ll] = sum;
                }
            }
        }
    }
    for r in 0..9 {
        let (i, jj) = (r / 3, r % 3);
        for k in 0..3 {
            for ll in 0..3 {
                let mut sum = 0.0;
                for kk in 0..3 {
                    sum += t[r][3 * kk + ll] * f[(k, kk)];
                }
                if i == k {
                    sum += s[(jj, ll)];
                }
                a[r][3 * k + ll] = sum;
            }
        }
    }
}

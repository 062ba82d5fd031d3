//! Mohr–Coulomb plasticity: elastic–perfectly plastic, associative or not (de Souza Neto, Perić &
//! Owen 2008, §8.2; the return mapping of their Box 8.5 without hardening).
//!
//! In the strain measure of [`StrainMeasure`] (Hencky by default), in the
//! ordered principal stresses `σ₁ ≥ σ₂ ≥ σ₃` (tension positive):
//!
//! - yield `Φ = (σ₁ − σ₃) + (σ₁ + σ₃) sin φ − 2c cos φ ≤ 0`, plastic potential
//!   `Ψ = (σ₁ − σ₃) + (σ₁ + σ₃) sin ψ`;
//! - return from the elastic predictor `σ_tr = 𝔻ᵉ εᵉ_tr` (principal axes,
//!   `𝔻ᵉ_ij = K − 2G/3 + 2G δ_ij`) on the active planes `k` with yield gradients `m_k` and flow
//!   directions `n_k`: `σ = σ_tr − Σ_l Δγ_l 𝔻ᵉ n_l`, `Σ_l (m_k · 𝔻ᵉ n_l) Δγ_l = Φ_k,tr`; the
//!   main plane alone (`m = (1 + sin φ, 0, −(1 − sin φ))`), with a second plane at an edge
//!   (`σ₁ = σ₂` or `σ₂ = σ₃`), or the apex `σ = c cot φ I`;
//! - principal tangent `𝔻 = 𝔻ᵉ − (𝔻ᵉ N) A⁻¹ (Mᵀ 𝔻ᵉ)`, `A_kl = m_k · 𝔻ᵉ n_l`; the full tangent
//!   adds the spin of the principal axes: `ℂ = Σ_ij 𝔻_ij E_i⊗E_j + Σ_{i<j} 2 r_ij S_ij⊗S_ij`,
//!   `E_i = e_i⊗e_i`, `S_ij = sym(e_i⊗e_j)`, `r_ij = 2G (σ_i − σ_j)/(σ_i,tr − σ_j,tr)` (for equal
//!   trial values its limit `½ (𝔻_ii − 𝔻_ij + 𝔻_jj − 𝔻_ji)`); non-symmetric when `ψ ≠ φ`.

use super::strain::StrainMeasure;
use super::tensor::{add_dyad, isotropic_tangent};
use super::{History, elastic_trial, hist_ep, store_ep};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// Elastic–perfectly plastic Mohr–Coulomb material, associative or not (de Souza Neto, Perić &
/// Owen 2008, §8.2; the return mapping of their Box 8.5 without hardening). In the ordered
/// principal stresses `σ₁ ≥ σ₂ ≥ σ₃` (tension positive): yield
/// `Φ = (σ₁ − σ₃) + (σ₁ + σ₃) sin φ − 2c cos φ ≤ 0`, plastic potential
/// `Ψ = (σ₁ − σ₃) + (σ₁ + σ₃) sin ψ`. Unlike a Drucker–Prager cone, which matches this hexagonal
/// pyramid only along one meridian ([`DpMatch`](super::DpMatch)), it has Mohr–Coulomb's strength in every
/// stress state: the triaxial-compression strength of the outer cone, the extension strength of
/// the inner one, the plane-strain collapse loads in between.
///
/// Return (elastic predictor `σᵗʳ = 𝔻ᵉ εᵉᵗʳ` in principal axes, `𝔻ᵉ_ij = K − 2G/3 + 2G δ_ij`),
/// on the active planes `k` with yield gradient `m_k` and flow `n_k` (principal 3-vectors):
/// `σ = σᵗʳ − Σ Δγ_l 𝔻ᵉ n_l`, `Σ_l (m_k · 𝔻ᵉ n_l) Δγ_l = Φ_kᵗʳ` — the main plane alone
/// (`m = (1 + sin φ, 0, −(1 − sin φ))`), or with a second plane at an edge (`σ₁ = σ₂` or
/// `σ₂ = σ₃`) when the main-plane return leaves the principal order, or the apex
/// `σ = c cot φ I` when both edges fail. Principal tangent
/// `𝔻 = 𝔻ᵉ − (𝔻ᵉ N) A⁻¹ (Mᵀ 𝔻ᵉ)`, `A_kl = m_k · 𝔻ᵉ n_l`; the full tangent adds the spin of the
/// principal axes: `ℂ = Σ_ij 𝔻_ij E_i⊗E_j + Σ_{i<j} 2 r_ij S_ij⊗S_ij`, `E_i = e_i⊗e_i`,
/// `S_ij = sym(e_i⊗e_j)`, `r_ij = 2G (σ_i − σ_j)/(σ_iᵗʳ − σ_jᵗʳ)` (its limit
/// `½(𝔻_ii − 𝔻_ij + 𝔻_jj − 𝔻_ji)` for equal trial values). Non-symmetric when `ψ ≠ φ`.
/// Same kinematics as [`J2Plastic`](super::J2Plastic) (Hencky strain by default).
#[derive(Clone, Debug, PartialEq)]
pub struct MohrCoulomb {
    pub young: f64,
    pub poisson: f64,
    /// Cohesion c (Pa).
    pub cohesion: f64,
    /// Friction angle φ (rad).
    pub friction_angle: f64,
    /// Dilatancy angle ψ (rad), `0 ≤ ψ ≤ φ` (`ψ = φ`: associative flow).
    pub dilatancy_angle: f64,
    pub density: f64,
    pub strain: StrainMeasure,
}

/// Mohr–Coulomb return mapping `ε ↦ (σ, ℂ, ℂ_pre)` (see [`MohrCoulomb`]); the preconditioner
/// tangent of the non-symmetric case is the associative return's at the same state.
pub(super) fn mc_update(
    m: &MohrCoulomb,
    e: &Matrix3<f64>,
    old: &History,
    new: &mut History,
) -> (Matrix3<f64>, [Matrix6<f64>; 2]) {
    let ep = hist_ep(old);
    let (lambda, g, kb, s_tr) = elastic_trial(m.young, m.poisson, e, &ep);
    let (sf, cf) = m.friction_angle.sin_cos();
    let c2 = 2.0 * m.cohesion * cf;
    let eig = s_tr.symmetric_eigen();
    // principal axes ordered by the trial stress, largest (least compressive) first
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| {
        eig.eigenvalues[b]
            .partial_cmp(&eig.eigenvalues[a])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let st = Vector3::new(
        eig.eigenvalues[order[0]],
        eig.eigenvalues[order[1]],
        eig.eigenvalues[order[2]],
    );
    let phi = (st[0] - st[2]) + (st[0] + st[2]) * sf - c2;
    if phi <= 0.0 {
        *new = *old;
        let c = isotropic_tangent(lambda, g);
        return (s_tr, [c, c]);
    }
    let axes: [Vector3<f64>; 3] = [0, 1, 2].map(|k| eig.eigenvectors.column(order[k]).into_owned());
    let de = Matrix3::from_fn(|i, j| lambda + if i == j { 2.0 * g } else { 0.0 });
    let (sp, apex) = (m.dilatancy_angle.sin(), m.cohesion * cf / sf.max(f64::MIN_POSITIVE));
    let (sigma, dgamma, d) = mc_principal_return(&de, &st, sf, sp, c2, apex);
    // σ and the elastic strain are coaxial with the trial: the plastic strain is the rest
    let proj: [Matrix3<f64>; 3] = axes.map(|a| a * a.transpose());
    let p = sigma.sum() / 3.0;
    let mut s = Matrix3::zeros();
    let mut ee = Matrix3::zeros();
    for k in 0..3 {
        s += proj[k] * sigma[k];
        ee += proj[k] * ((sigma[k] - p) / (2.0 * g) + p / (3.0 * kb));
    }
    store_ep(new, &(e - ee), old[6] + dgamma);
    // the full tangent of a return (its principal stresses and principal tangent)
    let tangent = |sigma: &Vector3<f64>, d: &Matrix3<f64>| -> Matrix6<f64> {
        let mut c = Matrix6::zeros();
        for i in 0..3 {
            for j in 0..3 {
                add_dyad(&mut c, d[(i, j)], &proj[i], &proj[j]);
            }
        }
        for (i, j) in [(0, 1), (1, 2), (0, 2)] {
            let gap = st[i] - st[j];
            let r = if gap.abs() > 1e-10 * st.abs().max().max(c2) {
                2.0 * g * (sigma[i] - sigma[j]) / gap
            } else {
                0.5 * (d[(i, i)] - d[(i, j)] + d[(j, j)] - d[(j, i)])
            };
            let sij = (axes[i] * axes[j].transpose() + axes[j] * axes[i].transpose()) * 0.5;
            add_dyad(&mut c, 2.0 * r, &sij, &sij);
        }
        c
    };
    let c = tangent(&sigma, &d);
    if m.dilatancy_angle == m.friction_angle {
        (s, [c, c])
    } else {
        let (sa, _, da) = mc_principal_return(&de, &st, sf, sf, c2, apex);
        (s, [c, tangent(&sa, &da)])
    }
}

/// The principal-stress return of [`MohrCoulomb`] from the ordered trial stresses `st`
/// (`sf`, `sp`: sin φ, sin ψ; `c2` = 2c cos φ; `apex` = c cot φ): the returned principal
/// stresses, the sum of the plastic multipliers and the principal tangent `∂σ/∂εᵉᵗʳ`.
fn mc_principal_return(
    de: &Matrix3<f64>,
    st: &Vector3<f64>,
    sf: f64,
    sp: f64,
    c2: f64,
    apex: f64,
) -> (Vector3<f64>, f64, Matrix3<f64>) {
    // planes: main (σ₁, σ₃), right edge's second (σ₂, σ₃), left edge's second (σ₁, σ₂)
    let plane = |s: f64, i: usize, j: usize| {
        let mut v = Vector3::zeros();
        v[i] = 1.0 + s;
        v[j] = -(1.0 - s);
        v
    };
    let main = (plane(sf, 0, 2), plane(sp, 0, 2));
    let tol = 1e-12 * st.abs().max().max(c2);
    // one plane
    let dn = de * main.1;
    let a = main.0.dot(&dn);
    let dg = (main.0.dot(st) - c2) / a;
    let s1 = st - dn * dg;
    if s1[0] >= s1[1] - tol && s1[1] >= s1[2] - tol {
        let d = de - dn * (de.transpose() * main.0).transpose() / a;
        return (s1, dg, d);
    }
    // two planes: the edge the main-plane return path crosses first (σ₁ = σ₂ after a
    // multiplier ∝ (σ₁ᵗʳ − σ₂ᵗʳ)/(1 + sin ψ), σ₂ = σ₃ after one ∝ (σ₂ᵗʳ − σ₃ᵗʳ)/(1 − sin ψ)), then the other
    let right = (plane(sf, 1, 2), plane(sp, 1, 2));
    let left = (plane(sf, 0, 1), plane(sp, 0, 1));
    let edges = if (st[0] - st[1]) * (1.0 - sp) < (st[1] - st[2]) * (1.0 + sp) {
        [right, left]
    } else {
        [left, right]
    };
    for second in &edges {
        let ms = nalgebra::Matrix3x2::from_columns(&[main.0, second.0]);
        let ns = nalgebra::Matrix3x2::from_columns(&[main.1, second.1]);
        let dns = de * ns;
        let amat = ms.transpose() * dns;
        let Some(ainv) = amat.try_inverse() else { continue };
        let phis = nalgebra::Vector2::new(main.0.dot(st) - c2, second.0.dot(st) - c2);
        let dgs = ainv * phis;
        let s2 = st - dns * dgs;
        // on the edge the pair is equal; the third stress must stay on its side (else the
        // return passed the apex)
        if s2[0] >= s2[2] - tol {
            let d = de - dns * ainv * (ms.transpose() * de);
            return (s2, dgs.sum(), d);
        }
    }
    // apex: the tensile vertex c cot φ; the exact tangent is zero, a tiny elastic fraction
    // keeps the matrix regular
    let s = Vector3::repeat(apex);
    let dg = ((st - s).sum() / 3.0).abs();
    (s, dg, de * 1e-6)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::tensor::dev;
    use crate::material::test_support::small_strain_fd_error;
    use crate::material::{DpMatch, N_HIST, SolidMaterial};

    fn mohr_coulomb(psi: f64) -> MohrCoulomb {
        MohrCoulomb {
            young: 22.5e6,
            poisson: 0.25,
            cohesion: 1.72e3,
            friction_angle: 29f64.to_radians(),
            dilatancy_angle: psi,
            density: 1600.0,
            strain: StrainMeasure::GreenLagrange,
        }
    }

    /// Mohr–Coulomb's yield function at a stress (tension positive).
    fn mc_yield(m: &MohrCoulomb, s: &Matrix3<f64>) -> f64 {
        let mut p: Vec<f64> = s.symmetric_eigen().eigenvalues.iter().copied().collect();
        p.sort_by(|a, b| b.partial_cmp(a).unwrap());
        let (sf, cf) = m.friction_angle.sin_cos();
        (p[0] - p[2]) + (p[0] + p[2]) * sf - 2.0 * m.cohesion * cf
    }

    /// Mohr–Coulomb has the strength of the outer Drucker–Prager cone in triaxial compression
    /// and of the inner cone in triaxial extension (the cones' definitions), the returned stress
    /// lies on the pyramid, and the consistent tangent matches finite differences on the main
    /// plane and on both edges, associative and at ψ = 0 (non-symmetric then).
    #[test]
    fn mohr_coulomb_strength_return_and_tangent() {
        for psi in [29f64.to_radians(), 0.0] {
            let m = mohr_coulomb(psi);
            assert_eq!(
                SolidMaterial::MohrCoulomb(m.clone()).symmetric_tangent(),
                psi == m.friction_angle
            );
            // axisymmetric strain states: axial compression −3 ‰ with lateral +0.2 ‰ (triaxial
            // compression: σ₁ = σ₂ lateral, one edge), axial extension +0.3 ‰ with lateral −0.4 ‰
            // (triaxial extension: the axial σ₁ largest, σ₂ = σ₃ lateral, the other edge)
            for (axial, lateral, matching) in [(-3e-3, 2e-4, DpMatch::OuterCone), (3e-4, -4e-4, DpMatch::InnerCone)] {
                let e = Matrix3::from_diagonal(&Vector3::new(axial, lateral, lateral));
                let (mut old, mut new) = ([0.0; N_HIST], [0.0; N_HIST]);
                let (s, [c, _]) = mc_update(&m, &e, &old, &mut new);
                assert!(new[6] > 0.0, "{matching:?}: the path yields");
                assert!(
                    mc_yield(&m, &s).abs() < 1e-9 * m.cohesion,
                    "{matching:?}: off the pyramid by {:e}",
                    mc_yield(&m, &s)
                );
                let (eta, xi) = matching.cone(m.friction_angle);
                let dp = dev(&s).norm() / 2f64.sqrt() + eta * s.trace() / 3.0 - xi * m.cohesion;
                assert!(
                    dp.abs() < 1e-9 * m.cohesion,
                    "{matching:?}: Drucker–Prager function {dp:e} Pa at the Mohr–Coulomb limit"
                );
                let err = small_strain_fd_error(|e| mc_update(&m, e, &old, &mut [0.0; N_HIST]).0, &e, &c);
                assert!(err < 1e-6, "{matching:?}, ψ {psi}: edge tangent error {err:e}");
                old = new;
                // a further step from the yielded state
                let (s2, _) = mc_update(&m, &(e * 1.1), &old, &mut new);
                assert!(mc_yield(&m, &s2).abs() < 1e-9 * m.cohesion);
            }
            // main plane: three distinct principal stresses, rotated axes
            let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
            let e = rot * Matrix3::from_diagonal(&Vector3::new(-3e-3, -1e-3, 5e-4)) * rot.transpose();
            let (s, [c, _]) = mc_update(&m, &e, &[0.0; N_HIST], &mut [0.0; N_HIST]);
            let mut p: Vec<f64> = s.symmetric_eigen().eigenvalues.iter().copied().collect();
            p.sort_by(|a, b| b.partial_cmp(a).unwrap());
            assert!(p[0] - p[1] > 1e2 && p[1] - p[2] > 1e2, "a main-plane state: {p:?}");
            assert!(mc_yield(&m, &s).abs() < 1e-9 * m.cohesion);
            let err = small_strain_fd_error(|e| mc_update(&m, e, &[0.0; N_HIST], &mut [0.0; N_HIST]).0, &e, &c);
            assert!(err < 1e-6, "ψ {psi}: main-plane tangent error {err:e}");
            // ψ = 0: no plastic volume change
            let mut h = [0.0; N_HIST];
            mc_update(&m, &e, &[0.0; N_HIST], &mut h);
            if psi == 0.0 {
                assert!(
                    hist_ep(&h).trace().abs() < 1e-15,
                    "isochoric flow: tr εᵖ {:e}",
                    hist_ep(&h).trace()
                );
            } else {
                assert!(hist_ep(&h).trace() > 0.0, "associative flow dilates");
            }
        }
    }
}

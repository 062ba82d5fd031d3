//! Modified Cam-clay (Roscoe & Burland 1968) with a tension shift: an elliptical yield surface
//! that hardens with plastic compaction.
//!
//! In the strain measure of [`StrainMeasure`] (Hencky by default), linear
//! elasticity (K, G); invariants (compression positive) `P = −tr σ / 3`, `Q = √(3 J2)`:
//!
//! - yield `F = Q²/M² + (P + Pₜ)(P − P_c) ≤ 0`, an ellipse from `P = −Pₜ` to `P = P_c`, top
//!   `Q = M (P_c + Pₜ)/2` at the critical state `P_cs = (P_c − Pₜ)/2`; associative flow;
//! - hardening `P_c = P_c0 exp(ε_c / λₚ)`, `ε_c = −tr εᵖ` the plastic compaction, `λₚ = (λ − κ)/v`;
//! - return (backward Euler from the elastic predictor `P_tr`, `Q_tr`, `s_tr`), unknowns `Δγ`, `P`:
//!   `R₁ = P − P_tr + K Δγ (2P + Pₜ − P_c) = 0`, `R₂ = Q²/M² + (P + Pₜ)(P − P_c) = 0`,
//!   `Q = Q_tr / (1 + 6GΔγ/M²)`, `P_c = P_c,n exp((P_tr − P)/(K λₚ))`, by Newton;
//!   `σ = −P I + (Q/Q_tr) s_tr`;
//! - consistent tangent from the implicit derivatives `a_XY = ∂X/∂Y_tr` (X, Y ∈ {P, Q}):
//!   `ℂ = 2G (Q/Q_tr)(𝕀_dev − n⊗n) + Σ B_ij e_i⊗e_j`, `e₁ = I/√3`, `e₂ = n`,
//!   `B = [[3K a_PP, −3√2 G a_PQ], [−√2 K a_QP, 2G a_QQ]]` (non-symmetric).

use super::strain::StrainMeasure;
use super::tensor::{add_dyad, dev, idev, isotropic_tangent};
use super::{History, elastic_trial, hist_ep, store_ep};
use nalgebra::{Matrix3, Matrix6};

/// Modified Cam-clay (Roscoe & Burland 1968) with a tension shift: an elliptical yield surface
/// that hardens with plastic compaction — the volumetric hardening the Drucker–Prager cone
/// lacks (a soil compacted under a wheel gets stronger; Bekker's p(z) rises).
///
/// Invariants (compression positive): `P = −tr σ / 3`, `Q = √(3 J2)`. Yield
/// `F = Q²/M² + (P + Pₜ)(P − P_c) ≤ 0`: an ellipse from `P = −Pₜ` (tension strength)
/// to `P = P_c` (preconsolidation pressure), top `Q = M (P_c + Pₜ)/2` at the critical state
/// `P_cs = (P_c − Pₜ)/2`. Hardening `P_c = P_c0 exp(ε_c / λₚ)` with `ε_c = −tr εᵖ` the plastic
/// compaction, `λₚ = (λ − κ)/v` the plastic compression index (slope of the isotropic
/// normal compression line in plastic volumetric strain per ln P). Linear elasticity (K, G)
/// in the strain measure of `strain` (Hencky by default), as [`J2Plastic`](super::J2Plastic).
///
/// Flow associative: compaction and hardening on the wet side (`P > P_cs`), dilation and
/// softening on the dry side. (An isochoric dry side — no dilation, no softening — was tried:
/// non-associative there, the 15 cm plate stopped at 4 mm, Newton failing with an element
/// inverting, with the LU and the GMRES solve alike.)
///
/// Return mapping (backward Euler, elastic predictor `P_tr`, `Q_tr`, `s_tr`): unknowns `Δγ`, `P`,
/// `R₁ = P − P_tr + K Δγ (2P + Pₜ − P_c) = 0`, `R₂ = Q²/M² + (P + Pₜ)(P − P_c) = 0` with
/// `Q = Q_tr / (1 + 6GΔγ/M²)`, `P_c = P_c,n exp((P_tr − P)/(K λₚ))`, by Newton.
///
/// `σ = −P I + (Q/Q_tr) s_tr`. Consistent tangent from the implicit derivatives
/// `a_XY = ∂X/∂Y_tr` (X, Y ∈ {P, Q}):
/// `ℂ = 2G (Q/Q_tr)(𝕀_dev − n⊗n) + Σ B_ij e_i⊗e_j`, `e₁ = I/√3`, `e₂ = n`,
/// `B = [[3K a_PP, −3√2 G a_PQ], [−√2 K a_QP, 2G a_QQ]]`: non-symmetric (the hardening couples
/// P and Q unequally): the solver factors it by sparse LU (`NonsymmetricSolve`), or uses GMRES
/// with the symmetrized `B` (eigenvalues replaced by their moduli) as preconditioner.
///
/// History: the plastic strain (elastic strain = ε − εᵖ) and, in the scalar slot, ε_c.
#[derive(Clone, Debug, PartialEq)]
pub struct ModifiedCamClay {
    pub young: f64,
    pub poisson: f64,
    /// Critical-state slope M (`Q = M (P + Pₜ)` at the critical state).
    pub critical_state_slope: f64,
    /// Tension strength Pₜ (Pa) (the ellipse's tensile end, `P = −Pₜ`).
    pub tension_strength: f64,
    /// Initial preconsolidation pressure P_c0 (Pa).
    pub preconsolidation: f64,
    /// Plastic compression index λₚ = (λ − κ)/v [−] (plastic volumetric strain per ln P).
    pub plastic_compression_index: f64,
    pub density: f64,
    pub strain: StrainMeasure,
}

/// Modified Cam-clay return mapping `ε ↦ (σ, ℂ, ℂ_pre)` (see [`ModifiedCamClay`]): the full
/// consistent tangent and a symmetric positive definite companion for the preconditioner.
pub(super) fn cam_clay_update(
    m: &ModifiedCamClay,
    e: &Matrix3<f64>,
    old: &History,
    new: &mut History,
) -> (Matrix3<f64>, [Matrix6<f64>; 2]) {
    let id = Matrix3::identity();
    let ep = hist_ep(old);
    let (lambda, g, kb, s_tr) = elastic_trial(m.young, m.poisson, e, &ep);
    let p_tr = -s_tr.trace() / 3.0;
    let d_tr = dev(&s_tr);
    let norm = d_tr.norm();
    let q_tr = 1.5f64.sqrt() * norm;
    let mm = m.critical_state_slope * m.critical_state_slope;
    let pt = m.tension_strength;
    let lp = m.plastic_compression_index;
    // P_c of the converged state (the exponent bounded: a 700-fold log would only come from a
    // non-physical strain state)
    let eps_c = old[6];
    let pcn = m.preconsolidation * (eps_c / lp).clamp(-700.0, 700.0).exp();
    let f_tr = q_tr * q_tr / mm + (p_tr + pt) * (p_tr - pcn);
    if f_tr <= 0.0 {
        *new = *old;
        let c = isotropic_tangent(lambda, g);
        return (s_tr, [c, c]);
    }
    let n = if norm > 0.0 { d_tr / norm } else { Matrix3::zeros() };
    let r = cam_clay_return(m, kb, g, p_tr, q_tr, pcn);
    let (dg, p, pc) = (r.dgamma, r.p, r.pc);
    let ratio = 1.0 / (1.0 + 6.0 * g * dg / mm);
    let q = q_tr * ratio;
    // implicit derivatives of (Δγ, P) with respect to (P_tr, Q_tr)
    let j = r.jacobian;
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let solve = |b0: f64, b1: f64| -> (f64, f64) {
        // J x = −b
        (
            (-b0 * j[1][1] + b1 * j[0][1]) / det,
            (-b1 * j[0][0] + b0 * j[1][0]) / det,
        )
    };
    let dpc_dptr = pc / (kb * lp);
    let (dg_dptr, a_pp) = solve(-1.0 - kb * dg * dpc_dptr, -(p + pt) * dpc_dptr);
    let dq_ddg = -q * (6.0 * g / mm) * ratio;
    let (dg_dqtr, a_pq) = solve(0.0, 2.0 * q / mm * ratio);
    let a_qp = dq_ddg * dg_dptr;
    let a_qq = dq_ddg * dg_dqtr + ratio;
    // the plastic volume change is (P − P_tr)/K by R₁: compaction ε_c grows by (P_tr − P)/K
    let eps_c_new = eps_c + (p_tr - p) / kb;
    let s = -id * p + d_tr * ratio;
    // plastic strain = total − elastic; the elastic strain follows from σ by Hooke
    let ee_new = id * (-p / (3.0 * kb)) + d_tr * (ratio / (2.0 * g));
    store_ep(new, &(e - ee_new), eps_c_new);
    let b = nalgebra::Matrix2::new(
        3.0 * kb * a_pp,
        -3.0 * 2f64.sqrt() * g * a_pq,
        -(2f64).sqrt() * kb * a_qp,
        2.0 * g * a_qq,
    );
    let e1 = id / 3f64.sqrt();
    let assemble = |b: &nalgebra::Matrix2<f64>| -> Matrix6<f64> {
        let mut c = idev() * (2.0 * g * ratio);
        if norm > 0.0 {
            add_dyad(&mut c, -2.0 * g * ratio, &n, &n);
            add_dyad(&mut c, b[(0, 1)], &e1, &n);
            add_dyad(&mut c, b[(1, 0)], &n, &e1);
            add_dyad(&mut c, b[(1, 1)], &n, &n);
        }
        add_dyad(&mut c, b[(0, 0)], &e1, &e1);
        c
    };
    let c = assemble(&b);
    // preconditioner: symmetric part of B with its eigenvalues replaced by their moduli
    // (softening on the dry side makes it indefinite; |B| keeps the scale of the softening
    // direction, so the preconditioned operator's spectrum stays near ±1 there), floored at a
    // small fraction of the elastic moduli
    let bs = (b + b.transpose()) * 0.5;
    let eig = bs.symmetric_eigen();
    let floor = 1e-3 * (3.0 * kb).min(2.0 * g);
    let lam = eig.eigenvalues.map(|x| x.abs().max(floor));
    let bp = eig.eigenvectors * nalgebra::Matrix2::from_diagonal(&lam) * eig.eigenvectors.transpose();
    let c_pre = assemble(&bp);
    (s, [c, c_pre])
}

/// Converged local state of the Cam-clay return.
struct CamClayReturn {
    dgamma: f64,
    p: f64,
    pc: f64,
    /// `∂(R₁, R₂)/∂(Δγ, P)` at the solution.
    jacobian: [[f64; 2]; 2],
}

/// Newton on `(Δγ, P)` for the Cam-clay return (residuals in [`ModifiedCamClay`]), with a
/// backtracking line search on the scaled residual norm; `Δγ ≥ 0` is kept by halving.
fn cam_clay_return(m: &ModifiedCamClay, kb: f64, g: f64, p_tr: f64, q_tr: f64, pcn: f64) -> CamClayReturn {
    let mm = m.critical_state_slope * m.critical_state_slope;
    let pt = m.tension_strength;
    let lp = m.plastic_compression_index;
    let scale = (pcn + pt).max(p_tr.abs()).max(q_tr).max(1.0);
    let eval = |dg: f64, p: f64| {
        let pc = pcn * ((p_tr - p) / (kb * lp)).clamp(-700.0, 700.0).exp();
        let ratio = 1.0 / (1.0 + 6.0 * g * dg / mm);
        let q = q_tr * ratio;
        let r1 = p - p_tr + kb * dg * (2.0 * p + pt - pc);
        let r2 = q * q / mm + (p + pt) * (p - pc);
        let dpc_dp = -pc / (kb * lp);
        let jac = [
            [kb * (2.0 * p + pt - pc), 1.0 + kb * dg * (2.0 - dpc_dp)],
            [
                2.0 * q / mm * (-q * 6.0 * g / mm * ratio),
                (p - pc) + (p + pt) * (1.0 - dpc_dp),
            ],
        ];
        (r1 / scale, r2 / (scale * scale), pc, jac)
    };
    let (mut dg, mut p) = (0.0, p_tr);
    let (mut r1, mut r2, mut pc, mut jac) = eval(dg, p);
    for _ in 0..100 {
        let merit = r1 * r1 + r2 * r2;
        if merit.sqrt() < 1e-13 {
            break;
        }
        // J (δΔγ, δP) = −(R₁, R₂) (unscaled)
        let (b0, b1) = (r1 * scale, r2 * scale * scale);
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        let ddg = (-b0 * jac[1][1] + b1 * jac[0][1]) / det;
        let dp = (-b1 * jac[0][0] + b0 * jac[1][0]) / det;
        let mut t = 1.0;
        loop {
            let (ndg, np) = (dg + t * ddg, p + t * dp);
            if ndg >= 0.0 {
                let next = eval(ndg, np);
                if next.0 * next.0 + next.1 * next.1 < (1.0 - 1e-4 * t) * merit || t < 1e-10 {
                    dg = ndg;
                    p = np;
                    (r1, r2, pc, jac) = next;
                    break;
                }
            }
            t *= 0.5;
            if t < 1e-12 {
                break;
            }
        }
    }
    CamClayReturn {
        dgamma: dg,
        p,
        pc,
        jacobian: jac,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::test_support::{fd_check, small_strain_fd_error};
    use crate::material::{N_HIST, SolidMaterial, lame};

    fn cam_clay() -> ModifiedCamClay {
        ModifiedCamClay {
            young: 22.5e6,
            poisson: 0.25,
            critical_state_slope: 0.8086,
            tension_strength: 3.1e3,
            preconsolidation: 36.5e3,
            plastic_compression_index: 0.0415,
            density: 1600.0,
            strain: StrainMeasure::GreenLagrange,
        }
    }

    /// Modified Cam-clay: the consistent tangent matches central differences of the return
    /// mapping on the wet (compacting) and dry (dilating) sides, directly and through the
    /// Hencky wrapper; the stress ends on the hardened ellipse; the preconditioner's tangent
    /// is symmetric positive definite.
    #[test]
    fn cam_clay_tangent_matches_finite_differences_and_stress_lies_on_the_ellipse() {
        let m = cam_clay();
        let (lam, g) = lame(m.young, m.poisson);
        let kb = lam + 2.0 * g / 3.0;
        let wet = Matrix3::new(-0.006, 0.0008, -0.0004, 0.0008, -0.003, 0.0006, -0.0004, 0.0006, -0.004);
        let dry = Matrix3::new(-0.0002, 0.0015, -0.0005, 0.0015, 0.0004, 0.001, -0.0005, 0.001, -0.0003);
        for (name, e) in [("wet", wet), ("dry", dry)] {
            let old = [0.0; N_HIST];
            let mut new = [0.0; N_HIST];
            let (s, [c, c_pre]) = cam_clay_update(&m, &e, &old, &mut new);
            let ep = hist_ep(&new);
            assert!(ep.norm() > 1e-6, "{name}: must yield");
            let eps_c = new[6];
            if name == "wet" {
                assert!(eps_c > 0.0, "wet side compacts: {eps_c:e}");
            } else {
                assert!(eps_c < 0.0, "dry side dilates: {eps_c:e}");
            }
            assert!((eps_c + ep.trace()).abs() < 1e-12, "ε_c = −tr εᵖ");
            let pc = m.preconsolidation * (eps_c / m.plastic_compression_index).exp();
            let p = -s.trace() / 3.0;
            let q = 1.5f64.sqrt() * dev(&s).norm();
            let mm = m.critical_state_slope.powi(2);
            let f = q * q / mm + (p + m.tension_strength) * (p - pc);
            assert!(f.abs() < 1e-9 * pc * pc, "{name}: F = {f:e}");
            // elastic strain consistent with the stress (P = −K tr εᵉ)
            assert!((p + kb * (e - ep).trace()).abs() < 1e-9 * pc);
            let err = small_strain_fd_error(|e| cam_clay_update(&m, e, &old, &mut [0.0; N_HIST]).0, &e, &c);
            assert!(err < 1e-6, "{name}: tangent error {err:e}");
            assert!(
                (c - c.transpose()).abs().max() > 1e-6 * c.abs().max(),
                "{name}: hardening makes ℂ non-symmetric"
            );
            assert!((c_pre - c_pre.transpose()).abs().max() <= 1e-12 * c_pre.abs().max());
            let w = Matrix6::from_diagonal(&nalgebra::Vector6::new(
                1.0,
                1.0,
                1.0,
                2f64.sqrt(),
                2f64.sqrt(),
                2f64.sqrt(),
            ));
            let lmin = (w * c_pre * w).symmetric_eigen().eigenvalues.min();
            assert!(lmin > 0.0, "{name}: preconditioner eigenvalue {lmin:e}");
            // and through the Hencky wrapper at finite strain
            let mat = SolidMaterial::ModifiedCamClay(ModifiedCamClay {
                strain: StrainMeasure::Logarithmic,
                ..m.clone()
            });
            let f = Matrix3::identity() + e * 20.0;
            let err_h = fd_check(&mat, &f, &old);
            assert!(err_h < 1e-6, "{name}: Hencky tangent error {err_h:e}");
        }
    }

    /// Isotropic compression past the preconsolidation pressure follows the normal
    /// compression line exactly: `−tr ε = P/K + λₚ ln(P/P_c0)` (elastic part from K), in one
    /// step or many (the backward-Euler return is exact on this path); unloading is elastic.
    #[test]
    fn cam_clay_isotropic_compression_follows_the_normal_compression_line() {
        let m = cam_clay();
        let (lam, g) = lame(m.young, m.poisson);
        let kb = lam + 2.0 * g / 3.0;
        let target = -0.06; // tr ε: P ≈ 36.5 kPa · e^(0.06/0.0415) ≈ 0.15 MPa
        for steps in [1usize, 7, 50] {
            let mut h = [0.0; N_HIST];
            let mut p = 0.0;
            for k in 1..=steps {
                let e = Matrix3::identity() * (target * k as f64 / steps as f64 / 3.0);
                let mut new = [0.0; N_HIST];
                let (s, _) = cam_clay_update(&m, &e, &h, &mut new);
                h = new;
                p = -s.trace() / 3.0;
                assert!(dev(&s).norm() < 1e-9 * p.abs().max(1.0));
            }
            let line = p / kb + m.plastic_compression_index * (p / m.preconsolidation).ln();
            assert!(
                (line + target).abs() < 1e-10,
                "{steps} steps: P {p:.1} Pa, NCL gives tr ε {:e}",
                -line
            );
            assert!(p > 3.0 * m.preconsolidation);
            // unload by 1e-4 of volume: elastic, ΔP = K Δε_v
            let e = Matrix3::identity() * ((target + 1e-4) / 3.0);
            let mut new = [0.0; N_HIST];
            let (s, _) = cam_clay_update(&m, &e, &h, &mut new);
            assert_eq!(new, h);
            assert!((p - (-s.trace() / 3.0) - kb * 1e-4).abs() < 1e-6 * p);
        }
    }
}

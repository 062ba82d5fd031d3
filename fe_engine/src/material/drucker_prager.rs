//! Drucker–Prager plasticity: elastic–perfectly plastic, associative or with a dilatancy angle,
//! with an optional dilatancy cut-off.
//!
//! In the strain measure of [`StrainMeasure`] (Hencky by default),
//! `σ = ℂᵉ : (ε − εᵖ)` with shear modulus `G` and bulk modulus `K`, `p = tr σ / 3` (tension
//! positive), `√J2 = |dev σ| / √2`:
//!
//! - yield `Φ = √J2 + η p − ξ c ≤ 0`, plastic potential `Ψ = √J2 + η̄ p`; `(η, ξ)` from the
//!   friction angle φ and `η̄` from the dilatancy angle ψ by the same cone ([`DpMatch`]): plane
//!   strain `η = 3 tan φ / √(9 + 12 tan²φ)`, `ξ = 3 / √(9 + 12 tan²φ)`; outer cone
//!   `η = 6 sin φ / (√3 (3 − sin φ))`, `ξ = 6 cos φ / (√3 (3 − sin φ))`; inner cone with `3 + sin φ`;
//! - return to the cone: `Δγ = Φ_tr / (G + K η η̄)`, `√J2 = √J2_tr − G Δγ`,
//!   `p = p_tr − K η̄ Δγ`, `Δεᵖ = Δγ (n/√2 + η̄/3 I)`; to the apex when `√J2_tr − G Δγ < 0`:
//!   `p = ξ c / η`, `dev σ = 0`;
//! - cone tangent, with `A = 1/(G + K η η̄)`, `θ = 1 − G Δγ/√J2_tr`, `n = dev σ_tr / |dev σ_tr|`:
//!   `ℂ = 2Gθ 𝕀_dev + 2G ((1 − θ) − G A) n⊗n − √2 G A K (η n⊗I + η̄ I⊗n) + K (1 − K η η̄ A) I⊗I`,
//!   non-symmetric when `ψ ≠ φ`;
//! - dilatancy cut-off at the plastic volumetric strain `εᵖᵥ = tr εᵖ = εᵖᵥ,max`: `η̄ = 0` beyond
//!   it; the return that reaches it takes `η̄ = r G / (Φ_tr − r K η)`, `r = εᵖᵥ,max − εᵖᵥ,n`, with
//!   the tangent `ℂ = K I⊗I − √2 η K n⊗I + 2Gθ (𝕀_dev − n⊗n)`.

use super::strain::StrainMeasure;
use super::tensor::{add_dyad, dev, idev, isotropic_tangent};
use super::{History, elastic_trial, hist_ep, store_ep};
use nalgebra::{Matrix3, Matrix6};

/// How the Drucker–Prager cone is matched to Mohr–Coulomb's `(c, φ)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DpMatch {
    /// Plane-strain match: `η = 3 tanφ / √(9 + 12 tan²φ)`, `ξ = 3 / √(9 + 12 tan²φ)`.
    PlaneStrain,
    /// Outer cone (triaxial compression): `η = 6 sinφ / (√3 (3 − sinφ))`, `ξ = 6 cosφ / (√3 (3 − sinφ))`.
    OuterCone,
    /// Inner cone (triaxial extension): as the outer with `3 + sinφ`.
    InnerCone,
}

/// Elastic–perfectly plastic Drucker–Prager material, associative or not:
/// yield `Φ = √J2(S) + η p − ξ c ≤ 0`, plastic potential `Ψ = √J2(S) + η̄ p`,
/// `p = tr S / 3` (tension positive); `(η, ξ)` from the friction angle φ and `η̄` from the
/// dilatancy angle ψ by the same [`DpMatch`] (`ψ = φ`: associative, the classical cone).
/// Same kinematics as [`J2Plastic`](super::J2Plastic). Return to the cone:
/// `Δγ = Φ_trial / (G + K η η̄)`, `√J2 = √J2_trial − G Δγ`, `p = p_trial − K η̄ Δγ`,
/// `Δεᵖ = Δγ (n/√2 + η̄/3 I)`; to the apex (when `√J2_trial − GΔγ < 0`): `p = ξ c / η`,
/// `dev S = 0`. Consistent cone tangent (`A = 1/(G + Kηη̄)`, `θ = 1 − GΔγ/√J2_trial`,
/// `n = dev S_trial/|dev S_trial|`, `a⊗b : dε = a (b : dε)`):
/// `ℂ = 2Gθ 𝕀_dev + 2G((1−θ) − G A) n⊗n − √2 G A K (η n⊗I + η̄ I⊗n) + K(1 − K η η̄ A) I⊗I`,
/// non-symmetric when `ψ ≠ φ`. The solver stores symmetric matrices, so the material point
/// returns the symmetric part `½(ℂ + ℂᵀ)` (the residual stays exact: Newton converges to
/// the same solution, linearly instead of quadratically while the cone is active).
///
/// **Dilatancy cut-off** (Plaxis's, after the critical state: a sheared sand loosens until it
/// reaches its critical void ratio, then deforms at constant volume): while `εᵖᵥ < εᵖᵥ,max`
/// ([`DruckerPrager::dilation_limit`]) the potential's slope is `η̄(ψ)`, beyond it `η̄ = 0`.
/// The increment that reaches the limit takes the slope that ends exactly on it,
/// `η̄ = r G / (Φ_trial − r K η)` with the room `r = εᵖᵥ,max − εᵖᵥ,old` (from
/// `Δεᵖᵥ = η̄ Δγ = r`); its consistent tangent, with the plastic volume change fixed at r, is
/// `ℂ = K I⊗I − √2 η K n⊗I + 2Gθ (𝕀_dev − n⊗n)`. With a cut-off the tangent is
/// non-symmetric even at ψ = φ.
///
/// **Why a dilatancy angle**: the associative cone dilates at ψ = φ; sands dilate far less
/// (Bolton 1986: ψ ≈ 1.25 (φ − φ_cv), zero at the critical-state angle; Vermeer & de Borst
/// 1984: ψ < φ − 20° for sands and soils). Under a rolling tire the associative soil heaved
/// hundreds of litres ahead of the wheel (`SOIL.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct DruckerPrager {
    pub young: f64,
    pub poisson: f64,
    /// Cohesion c (Pa).
    pub cohesion: f64,
    /// Friction angle φ (rad).
    pub friction_angle: f64,
    /// Dilatancy angle ψ (rad), `0 ≤ ψ ≤ φ` (`ψ = φ`: associative flow).
    pub dilatancy_angle: f64,
    /// Dilatancy cut-off: the plastic volumetric strain `εᵖᵥ = tr εᵖ` (dilation positive,
    /// in the strain measure of `strain`: Hencky's `ln(V/V₀)`) at which the soil has loosened
    /// to its critical state and flows at ψ = 0 on (`f64::INFINITY`: no cut-off).
    pub dilation_limit: f64,
    pub matching: DpMatch,
    pub density: f64,
    pub strain: StrainMeasure,
}

impl DruckerPrager {
    /// Cone parameters `(η, ξ)` of the yield surface.
    pub fn eta_xi(&self) -> (f64, f64) {
        cone(self.matching, self.friction_angle)
    }

    /// Slope `η̄` of the plastic potential (the cone's `η` at the dilatancy angle).
    pub fn eta_flow(&self) -> f64 {
        cone(self.matching, self.dilatancy_angle).0
    }
}

impl DpMatch {
    /// `(η, ξ)` of the Drucker–Prager cone matched this way to Mohr–Coulomb at the angle `phi`.
    pub fn cone(self, phi: f64) -> (f64, f64) {
        cone(self, phi)
    }
}

/// `(η, ξ)` of a Drucker–Prager cone matched to Mohr–Coulomb at the angle `phi`.
fn cone(matching: DpMatch, phi: f64) -> (f64, f64) {
    match matching {
        DpMatch::PlaneStrain => {
            let t = phi.tan();
            let d = (9.0 + 12.0 * t * t).sqrt();
            (3.0 * t / d, 3.0 / d)
        }
        DpMatch::OuterCone => {
            let s = phi.sin();
            let d = 3f64.sqrt() * (3.0 - s);
            (6.0 * s / d, 6.0 * phi.cos() / d)
        }
        DpMatch::InnerCone => {
            let s = phi.sin();
            let d = 3f64.sqrt() * (3.0 + s);
            (6.0 * s / d, 6.0 * phi.cos() / d)
        }
    }
}

/// Drucker–Prager return mapping `ε ↦ (σ, ℂ, ℂ_sym)` with the full consistent tangent `ℂ`
/// and a symmetric positive semi-definite companion `ℂ_sym`: the associative cone's tangent
/// at the same state (θ, n), `= ℂ` when ψ = φ. (The symmetric part of a non-associative ℂ is
/// indefinite on yielding points: as a preconditioner it left GMRES stagnating.)
pub(super) fn dp_update(
    m: &DruckerPrager,
    e: &Matrix3<f64>,
    old: &History,
    new: &mut History,
) -> (Matrix3<f64>, [Matrix6<f64>; 2]) {
    let (eta, xi) = m.eta_xi();
    let id = Matrix3::identity();
    let ep = hist_ep(old);
    let alpha = old[6];
    let (lambda, g, kb, s_tr) = elastic_trial(m.young, m.poisson, e, &ep);
    let p_tr = s_tr.trace() / 3.0;
    let d_tr = dev(&s_tr);
    let norm = d_tr.norm();
    let sj2 = norm / 2f64.sqrt();
    let phi = sj2 + eta * p_tr - xi * m.cohesion;
    if phi <= 0.0 {
        *new = *old;
        let c = isotropic_tangent(lambda, g);
        return (s_tr, [c, c]);
    }
    let (eta_f, reaches_limit) = dp_flow_slope(m, phi, ep.trace(), eta, g, kb);
    let a = 1.0 / (g + kb * eta * eta_f);
    let dg = phi * a;
    if sj2 - g * dg >= 0.0 && norm > 0.0 {
        let theta = 1.0 - g * dg / sj2;
        let n = d_tr / norm;
        let p = p_tr - kb * eta_f * dg;
        let s = id * p + d_tr * theta;
        // plastic strain increment: Δγ (n/√2 + η̄/3 I)
        let ep_new = ep + (n / 2f64.sqrt() + id * (eta_f / 3.0)) * dg;
        store_ep(new, &ep_new, alpha + dg);
        let c = if reaches_limit {
            dp_cut_off_tangent(g, kb, eta, theta, &n)
        } else {
            dp_cone_tangent(g, kb, eta, eta_f, theta, &n)
        };
        (s, [c, dp_cone_tangent(g, kb, eta, eta, theta, &n)])
    } else {
        // apex return (only reachable with η > 0)
        let p = if eta > 0.0 { xi * m.cohesion / eta } else { p_tr };
        let s = id * p;
        // elastic strain = S / (3K) on the diagonal
        let ee_new = id * (p / (3.0 * kb));
        let ep_new = e - ee_new;
        let dgv = ((e - ep).trace() - ee_new.trace()).abs();
        store_ep(new, &ep_new, alpha + dgv);
        // the exact tangent is zero; a tiny elastic fraction keeps the matrix regular
        let c = isotropic_tangent(lambda, g) * 1e-6;
        (s, [c, c])
    }
}

/// The plastic potential's slope `η̄` for a return from `Φ_trial = phi` at the plastic
/// volumetric strain `ev`, and whether this return is the one that reaches the dilatancy
/// cut-off (see [`DruckerPrager`]).
fn dp_flow_slope(m: &DruckerPrager, phi: f64, ev: f64, eta: f64, g: f64, kb: f64) -> (f64, bool) {
    let eta_f = m.eta_flow();
    let room = m.dilation_limit - ev;
    if room <= 0.0 {
        return (0.0, false);
    }
    if eta_f * phi / (g + kb * eta * eta_f) <= room {
        return (eta_f, false);
    }
    // here η̄ Φ > r (G + K η η̄), so Φ − r K η > r G / η̄ > 0 and the slope lies in (0, η̄)
    (room * g / (phi - room * kb * eta), true)
}

/// Consistent tangent of the return that reaches the dilatancy cut-off: its plastic volume
/// change is the fixed room r, so `p = p_trial − K r`, `√J2 = ξc − ηp` (on the cone) and
/// `dev S = θ dev S_trial` with `θ = √J2/√J2_trial`:
/// `ℂ = K I⊗I − √2 η K n⊗I + 2Gθ (𝕀_dev − n⊗n)`.
fn dp_cut_off_tangent(g: f64, kb: f64, eta: f64, theta: f64, n: &Matrix3<f64>) -> Matrix6<f64> {
    let id = Matrix3::identity();
    let mut c = idev() * (2.0 * g * theta);
    add_dyad(&mut c, -2.0 * g * theta, n, n);
    add_dyad(&mut c, -(2f64).sqrt() * eta * kb, n, &id);
    add_dyad(&mut c, kb, &id, &id);
    c
}

/// Consistent tangent of the return to the Drucker–Prager cone (see [`DruckerPrager`]),
/// in full (non-symmetric when `η̄ ≠ η`).
fn dp_cone_tangent(g: f64, kb: f64, eta: f64, eta_f: f64, theta: f64, n: &Matrix3<f64>) -> Matrix6<f64> {
    let id = Matrix3::identity();
    let a = 1.0 / (g + kb * eta * eta_f);
    let mut c = idev() * (2.0 * g * theta);
    add_dyad(&mut c, 2.0 * g * ((1.0 - theta) - g * a), n, n);
    add_dyad(&mut c, -(2f64).sqrt() * g * a * kb * eta, n, &id);
    add_dyad(&mut c, -(2f64).sqrt() * g * a * kb * eta_f, &id, n);
    add_dyad(&mut c, kb * (1.0 - kb * eta * eta_f * a), &id, &id);
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::test_support::{fd_check, small_strain_fd_error};
    use crate::material::{N_HIST, SolidMaterial};

    /// Through the Hencky strain the cone's consistent tangent matches central differences of
    /// the stress, associative and non-associative (ψ = 0).
    #[test]
    fn drucker_prager_hencky_tangent_matches_finite_differences() {
        let dp = SolidMaterial::DruckerPrager(DruckerPrager {
            young: 20e6,
            poisson: 0.25,
            cohesion: 5e3,
            friction_angle: 0.5,
            dilatancy_angle: 0.5,
            dilation_limit: f64::INFINITY,
            matching: DpMatch::PlaneStrain,
            density: 1.0,
            strain: StrainMeasure::Logarithmic,
        });
        let fc = Matrix3::new(0.98, 0.02, -0.01, 0.03, 0.97, 0.015, -0.02, 0.01, 0.985);
        assert!(fd_check(&dp, &fc, &[0.0; N_HIST]) < 1e-6);
        // non-associative (ψ = 0): the full Hencky tangent
        let SolidMaterial::DruckerPrager(m) = dp else {
            unreachable!()
        };
        let dp0 = SolidMaterial::DruckerPrager(DruckerPrager {
            dilatancy_angle: 0.0,
            ..m
        });
        let err0 = fd_check(&dp0, &fc, &[0.0; N_HIST]);
        assert!(err0 < 1e-6, "ψ = 0, Hencky: {err0:e}");
    }

    /// Dilatancy cut-off: under monotone shear at constant confining strain the associative
    /// cone dilates at `tr Δεᵖ = √2 η |dev Δεᵖ|` until `tr εᵖ` reaches the limit exactly (the
    /// increment that reaches it ends on it), then flows isochorically (`tr εᵖ` constant to
    /// round-off while the plastic shear goes on); the stress stays on the cone throughout;
    /// past the limit the tangent is the ψ = 0 cone's, consistent (finite differences), and
    /// the material reports a non-symmetric tangent.
    #[test]
    fn drucker_prager_dilation_stops_at_the_cut_off() {
        let limit = 0.004;
        let m = DruckerPrager {
            young: 20e6,
            poisson: 0.25,
            cohesion: 5e3,
            friction_angle: 0.5,
            dilatancy_angle: 0.5,
            dilation_limit: limit,
            matching: DpMatch::PlaneStrain,
            density: 1.0,
            strain: StrainMeasure::GreenLagrange,
        };
        assert!(!SolidMaterial::DruckerPrager(m.clone()).symmetric_tangent());
        let (eta, xi) = m.eta_xi();
        let (mut old, mut new) = ([0.0; N_HIST], [0.0; N_HIST]);
        let (mut reached, mut shear_after) = (None, 0.0);
        for k in 1..=400 {
            // confining compression −0.002 on the diagonal, shear γ growing by 5e-5 per step
            let g = 5e-5 * k as f64;
            let e = Matrix3::new(-0.002, g, 0.0, g, -0.002, 0.0, 0.0, 0.0, -0.002);
            let (s, _) = dp_update(&m, &e, &old, &mut new);
            let ev = hist_ep(&new).trace();
            assert!(
                ev <= limit * (1.0 + 1e-12),
                "step {k}: tr εᵖ {ev:e} beyond the limit {limit:e}"
            );
            let sj2 = dev(&s).norm() / 2f64.sqrt();
            let f = sj2 + eta * s.trace() / 3.0 - xi * m.cohesion;
            if new[6] > old[6] {
                assert!(f.abs() < 1e-9 * m.cohesion, "step {k}: off the cone by {f:e} Pa");
            }
            if reached.is_none() && ev >= limit * (1.0 - 1e-12) {
                reached = Some(k);
                // the increment that reached the limit ended on it
                assert!((ev - limit).abs() < 1e-12 * limit, "{ev:e}");
            } else if reached.is_some() {
                assert!(
                    (ev - limit).abs() < 1e-12 * limit,
                    "step {k}: isochoric flow changed tr εᵖ to {ev:e}"
                );
                shear_after += new[6] - old[6];
            }
            old = new;
        }
        let k = reached.expect("the monotone shear reaches the cut-off");
        // the increment that reaches the limit has its own consistent tangent: from a state
        // just short of the limit, a step that would overshoot it
        let short = {
            let mut h = [0.0; N_HIST];
            let mut o = [0.0; N_HIST];
            for j in 1..k {
                let g = 5e-5 * j as f64;
                let ej = Matrix3::new(-0.002, g, 0.0, g, -0.002, 0.0, 0.0, 0.0, -0.002);
                dp_update(&m, &ej, &o, &mut h);
                o = h;
            }
            assert!(hist_ep(&o).trace() < limit);
            o
        };
        let e_over = Matrix3::new(
            -0.002,
            5e-5 * (k + 2) as f64,
            0.0,
            5e-5 * (k + 2) as f64,
            -0.002,
            0.0,
            0.0,
            0.0,
            -0.002,
        );
        let (_, [c_over, _]) = dp_update(&m, &e_over, &short, &mut new);
        assert!(
            (hist_ep(&new).trace() - limit).abs() < 1e-12 * limit,
            "the step ends on the limit"
        );
        let err_over = small_strain_fd_error(|e| dp_update(&m, e, &short, &mut [0.0; N_HIST]).0, &e_over, &c_over);
        assert!(
            err_over < 1e-6,
            "tangent of the step reaching the cut-off: error {err_over:e}"
        );
        assert!(
            k > 1 && k < 400 && shear_after > 0.0,
            "reached at step {k}, later plastic flow {shear_after:e}"
        );
        // past the cut-off: the ψ = 0 tangent, consistent and non-symmetric
        let e = Matrix3::new(-0.002, 0.0201, 0.0, 0.0201, -0.002, 0.0, 0.0, 0.0, -0.002);
        let (_, [c, _]) = dp_update(&m, &e, &old, &mut new);
        let err = small_strain_fd_error(|e| dp_update(&m, e, &old, &mut [0.0; N_HIST]).0, &e, &c);
        assert!(err < 1e-6, "tangent error {err:e}");
        assert!((c - c.transpose()).abs().max() > 1e-3 * c.abs().max());
    }

    /// Drucker–Prager cone, associative and not: the full consistent tangent matches finite
    /// differences of the return mapping, is non-symmetric for ψ < φ only, the material point returns its symmetric part, and
    /// the plastic strain follows the potential: `Δεᵖ = Δγ (n/√2 + η̄/3 I)`, so
    /// `tr Δεᵖ = √2 η̄ |dev Δεᵖ|` (no plastic volume change at ψ = 0).
    #[test]
    fn non_associative_drucker_prager_tangent_and_flow() {
        let e = Matrix3::new(-0.004, 0.002, -0.001, 0.002, 0.001, 0.0015, -0.001, 0.0015, -0.0005);
        for psi in [0.5, 0.0, 0.2] {
            let m = DruckerPrager {
                young: 20e6,
                poisson: 0.25,
                cohesion: 5e3,
                friction_angle: 0.5,
                dilatancy_angle: psi,
                dilation_limit: f64::INFINITY,
                matching: DpMatch::PlaneStrain,
                density: 1.0,
                strain: StrainMeasure::GreenLagrange,
            };
            let old = [0.0; N_HIST];
            let mut new = [0.0; N_HIST];
            let (_, [c, c_pre]) = dp_update(&m, &e, &old, &mut new);
            // on the cone, not the apex, and yielding
            assert!(new[6] > 0.0);
            let err = small_strain_fd_error(|e| dp_update(&m, e, &old, &mut [0.0; N_HIST]).0, &e, &c);
            assert!(err < 1e-6, "ψ {psi}: tangent error {err:e}");
            // the preconditioner's tangent: symmetric, positive semi-definite (in the tensor
            // inner product: shear columns weighted ×2), = ℂ when associative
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
            assert!(
                lmin >= -1e-9 * c_pre.abs().max(),
                "ψ {psi}: preconditioner eigenvalue {lmin:e}"
            );
            if psi == m.friction_angle {
                assert!((c_pre - c).abs().max() <= 1e-12 * c.abs().max());
            }
            let asym = (c - c.transpose()).abs().max() / c.abs().max();
            if psi < m.friction_angle {
                assert!(asym > 1e-3, "ψ {psi} < φ: the tangent must be non-symmetric ({asym:e})");
            } else {
                assert!(asym < 1e-12, "associative: symmetric ({asym:e})");
            }
            let mut new2 = [0.0; N_HIST];
            let f = Matrix3::identity() + e;
            let mat = SolidMaterial::DruckerPrager(m.clone());
            let (_, cs) = mat.stress(&f, &old, &mut new2);
            let (_, cf) = mat.stress_full(&f, &old, &mut new2);
            assert_eq!(mat.symmetric_tangent(), psi == m.friction_angle);
            assert!((cs - (cf + cf.transpose()) * 0.5).abs().max() < 1e-12 * cf.abs().max());
            let epl = hist_ep(&new);
            let tr = epl.trace();
            let devn = dev(&epl).norm();
            assert!(
                (tr - m.eta_flow() * devn * 2f64.sqrt()).abs() < 1e-12 + 1e-9 * devn,
                "ψ {psi}: tr {tr:e} |dev| {devn:e}"
            );
        }
    }
}

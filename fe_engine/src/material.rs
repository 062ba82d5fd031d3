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

use crate::error::{FeError, Result};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// Number of history values stored per integration point (plastic strain, 6 Voigt
/// components with tensor shear, plus the accumulated equivalent plastic strain).
pub const N_HIST: usize = 7;

/// History variables of one integration point.
pub type History = [f64; N_HIST];

const VOIGT: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)];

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

/// Linear elastic material in the Saint Venant–Kirchhoff form
/// `S = λ tr(E) I + 2μ E`, `ℂ = λ I⊗I + 2μ 𝕀`.
/// For small strains this is Hooke's law; it is frame-invariant for large rotations.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearElastic {
    /// Young's modulus E [Pa].
    pub young: f64,
    /// Poisson's ratio ν [-].
    pub poisson: f64,
    /// Mass density ρ [kg/m³].
    pub density: f64,
}

/// Compressible Mooney–Rivlin rubber with the isochoric/volumetric split
/// `W = C10 (Ī1 − 3) + C01 (Ī2 − 3) + K/2 (J − 1)²`, with `Ī1 = J^(-2/3) I1`,
/// `Ī2 = J^(-4/3) I2`, `J = det F`. Small-strain shear modulus `μ = 2 (C10 + C01)`.
///
/// Written as `W(I1, I2, I3)` of the invariants of `C`:
/// `S = 2 (W1 I + W2 (I1 I − C) + W3 I3 C⁻¹)` and
/// `ℂ = 4 Σ_ab W_ab ∂I_a⊗∂I_b + 4 W2 (I⊗I − 𝕀) + 4 W3 I3 (C⁻¹⊗C⁻¹ − C⁻¹⊙C⁻¹)`.
#[derive(Clone, Debug, PartialEq)]
pub struct MooneyRivlin {
    /// C10 [Pa].
    pub c10: f64,
    /// C01 [Pa].
    pub c01: f64,
    /// Bulk modulus K [Pa].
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
    /// Initial yield stress σy [Pa] (uniaxial).
    pub yield_stress: f64,
    /// Linear isotropic hardening modulus H [Pa].
    pub hardening: f64,
    pub density: f64,
    pub strain: StrainMeasure,
}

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
/// Same kinematics as [`J2Plastic`]. Return to the cone:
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
    /// Cohesion c [Pa].
    pub cohesion: f64,
    /// Friction angle φ [rad].
    pub friction_angle: f64,
    /// Dilatancy angle ψ [rad], `0 ≤ ψ ≤ φ` (`ψ = φ`: associative flow).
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

/// Elastic–perfectly plastic Mohr–Coulomb material, associative or not (de Souza Neto, Perić &
/// Owen 2008, §8.2; the return mapping of their Box 8.5 without hardening). In the ordered
/// principal stresses `σ₁ ≥ σ₂ ≥ σ₃` (tension positive): yield
/// `Φ = (σ₁ − σ₃) + (σ₁ + σ₃) sin φ − 2c cos φ ≤ 0`, plastic potential
/// `Ψ = (σ₁ − σ₃) + (σ₁ + σ₃) sin ψ`. Unlike a Drucker–Prager cone, which matches this hexagonal
/// pyramid only along one meridian ([`DpMatch`]), it has Mohr–Coulomb's strength in every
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
/// Same kinematics as [`J2Plastic`] (Hencky strain by default).
#[derive(Clone, Debug, PartialEq)]
pub struct MohrCoulomb {
    pub young: f64,
    pub poisson: f64,
    /// Cohesion c [Pa].
    pub cohesion: f64,
    /// Friction angle φ [rad].
    pub friction_angle: f64,
    /// Dilatancy angle ψ [rad], `0 ≤ ψ ≤ φ` (`ψ = φ`: associative flow).
    pub dilatancy_angle: f64,
    pub density: f64,
    pub strain: StrainMeasure,
}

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
/// in the strain measure of `strain` (Hencky by default), as [`J2Plastic`].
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
    /// Tension strength Pₜ [Pa] (the ellipse's tensile end, `P = −Pₜ`).
    pub tension_strength: f64,
    /// Initial preconsolidation pressure P_c0 [Pa].
    pub preconsolidation: f64,
    /// Plastic compression index λₚ = (λ − κ)/v [−] (plastic volumetric strain per ln P).
    pub plastic_compression_index: f64,
    pub density: f64,
    pub strain: StrainMeasure,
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
            SolidMaterial::DruckerPrager(m) => {
                in_strain_measure(m.strain, f, |e| one(dp_update(m, e, hist_old, hist_new)))
            }
            SolidMaterial::MohrCoulomb(m) => {
                in_strain_measure(m.strain, f, |e| one(mc_update(m, e, hist_old, hist_new)))
            }
            SolidMaterial::ModifiedCamClay(m) => {
                in_strain_measure(m.strain, f, |e| one(cam_clay_update(m, e, hist_old, hist_new)))
            }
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
                return in_strain_measure(m.strain, f, |e| dp_update(m, e, hist_old, hist_new));
            }
            SolidMaterial::MohrCoulomb(m) => {
                return in_strain_measure(m.strain, f, |e| mc_update(m, e, hist_old, hist_new));
            }
            SolidMaterial::ModifiedCamClay(m) => {
                return in_strain_measure(m.strain, f, |e| cam_clay_update(m, e, hist_old, hist_new));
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
                let e = green_lagrange(f);
                let (l, mu) = lame(m.young, m.poisson);
                let s = Matrix3::identity() * (l * e.trace()) + e * (2.0 * mu);
                *hist_new = *hist_old;
                (s, isotropic_tangent(l, mu))
            }
            SolidMaterial::MooneyRivlin(m) => {
                *hist_new = *hist_old;
                mooney_rivlin(m, &(f.transpose() * f))
            }
            SolidMaterial::J2Plastic(m) => match m.strain {
                StrainMeasure::GreenLagrange => j2_return(m, &green_lagrange(f), hist_old, hist_new),
                StrainMeasure::Logarithmic => log_strain(&(f.transpose() * f), |e| j2_return(m, e, hist_old, hist_new)),
            },
            SolidMaterial::DruckerPrager(_) | SolidMaterial::MohrCoulomb(_) | SolidMaterial::ModifiedCamClay(_) => {
                unreachable!(
                    "Drucker–Prager, Mohr–Coulomb and Cam-clay are updated by stress_full and stress_and_preconditioner"
                )
            }
        }
    }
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
fn log_strain(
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
fn in_strain_measure<const N: usize>(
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

fn moduli(e: f64, nu: f64) -> (f64, f64) {
    (e / (2.0 * (1.0 + nu)), e / (3.0 * (1.0 - 2.0 * nu)))
}

/// Green–Lagrange strain `E = ½(FᵀF − I)`.
pub fn green_lagrange(f: &Matrix3<f64>) -> Matrix3<f64> {
    (f.transpose() * f - Matrix3::identity()) * 0.5
}

/// `ℂ += c · (A⊗B)` in Voigt form, `A`, `B` symmetric.
fn add_dyad(cv: &mut Matrix6<f64>, c: f64, a: &Matrix3<f64>, b: &Matrix3<f64>) {
    let av = sym_to_voigt(a);
    let bv = sym_to_voigt(b);
    for i in 0..6 {
        for j in 0..6 {
            cv[(i, j)] += c * av[i] * bv[j];
        }
    }
}

/// `ℂ += c · (A⊙A)`, `(A⊙A)_IJKL = ½ (A_IK A_JL + A_IL A_JK)`.
fn add_odot(cv: &mut Matrix6<f64>, c: f64, a: &Matrix3<f64>) {
    for (p, &(i, j)) in VOIGT.iter().enumerate() {
        for (q, &(k, l)) in VOIGT.iter().enumerate() {
            cv[(p, q)] += c * 0.5 * (a[(i, k)] * a[(j, l)] + a[(i, l)] * a[(j, k)]);
        }
    }
}

fn mooney_rivlin(m: &MooneyRivlin, c: &Matrix3<f64>) -> (Matrix3<f64>, Matrix6<f64>) {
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

fn dev(a: &Matrix3<f64>) -> Matrix3<f64> {
    a - Matrix3::identity() * (a.trace() / 3.0)
}

/// `𝕀_dev = 𝕀 − ⅓ I⊗I` in Voigt form.
fn idev() -> Matrix6<f64> {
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

/// Drucker–Prager return mapping `ε ↦ (σ, ℂ, ℂ_sym)` with the full consistent tangent `ℂ`
/// and a symmetric positive semi-definite companion `ℂ_sym`: the associative cone's tangent
/// at the same state (θ, n), `= ℂ` when ψ = φ. (The symmetric part of a non-associative ℂ is
/// indefinite on yielding points: as a preconditioner it left GMRES stagnating.)
fn dp_update(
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

/// Mohr–Coulomb return mapping `ε ↦ (σ, ℂ, ℂ_pre)` (see [`MohrCoulomb`]); the preconditioner
/// tangent of the non-symmetric case is the associative return's at the same state.
fn mc_update(m: &MohrCoulomb, e: &Matrix3<f64>, old: &History, new: &mut History) -> (Matrix3<f64>, [Matrix6<f64>; 2]) {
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

/// Modified Cam-clay return mapping `ε ↦ (σ, ℂ, ℂ_pre)` (see [`ModifiedCamClay`]): the full
/// consistent tangent and a symmetric positive definite companion for the preconditioner.
fn cam_clay_update(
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

/// `½(ℂ + ℂᵀ)`.
fn symmetric_part(c: &Matrix6<f64>) -> Matrix6<f64> {
    (c + c.transpose()) * 0.5
}

/// One fibre (rebar) layer of a layered membrane, orthotropic in its own axes.
#[derive(Clone, Debug, PartialEq)]
pub struct MembraneLayer {
    /// Fibre angle θ from the element's reference direction [rad].
    pub angle: f64,
    /// Modulus along the fibre E1 [Pa].
    pub e1: f64,
    /// Modulus across the fibre E2 [Pa].
    pub e2: f64,
    /// In-plane shear modulus G12 [Pa].
    pub g12: f64,
    /// Layer thickness [m] (the thesis's layers span the membrane thickness).
    pub thickness: f64,
}

/// Layered orthotropic membrane (rubber parent sheet plus fibre layers), plane stress,
/// Saint Venant–Kirchhoff in the membrane Green–Lagrange strain `E_αβ` (2×2).
/// Stress resultant (force per unit reference length):
/// `N = t Q_parent E + Σ_k t_k T(θ_k)ᵀ Q_k T(θ_k) E`,
/// `Q_parent = E/(1−ν²) [[1, ν, 0], [ν, 1, 0], [0, 0, (1−ν)/2]]`,
/// `Q_k = [[E1, 0, 0], [0, E2, 0], [0, 0, G12]]` in the fibre axes (no layer Poisson coupling),
/// rotated by the fibre angle θ_k measured from the reference direction (Voigt `[11, 22, 12]`,
/// engineering shear strain).
#[derive(Clone, Debug, PartialEq)]
pub struct LayeredMembrane {
    /// Parent sheet Young's modulus [Pa].
    pub parent_young: f64,
    /// Parent sheet Poisson ratio.
    pub parent_poisson: f64,
    /// Membrane thickness t [m].
    pub thickness: f64,
    /// Mass density [kg/m³] (mass per area = ρ t).
    pub density: f64,
    pub layers: Vec<MembraneLayer>,
}

impl LayeredMembrane {
    /// Parameter check; `name` is used in the error.
    pub fn validate(&self, name: &str) -> Result<()> {
        check_nonneg(name, "parent_young", self.parent_young)?;
        check_poisson(name, self.parent_poisson)?;
        check_positive(name, "thickness", self.thickness)?;
        check_nonneg(name, "density", self.density)?;
        for (k, l) in self.layers.iter().enumerate() {
            check_nonneg(name, &format!("layers[{k}].e1"), l.e1)?;
            check_nonneg(name, &format!("layers[{k}].e2"), l.e2)?;
            check_nonneg(name, &format!("layers[{k}].g12"), l.g12)?;
            check_nonneg(name, &format!("layers[{k}].thickness"), l.thickness)?;
        }
        let d = self.resultant_tangent();
        if !(d[(0, 0)] > 0.0 && d[(1, 1)] > 0.0 && d[(2, 2)] > 0.0) {
            return Err(FeError::InvalidMaterial {
                material: name.into(),
                key: "membrane stiffness".into(),
                value: d[(0, 0)].min(d[(1, 1)]).min(d[(2, 2)]),
                reason: "the layered membrane has no stiffness in some direction".into(),
            });
        }
        Ok(())
    }

    /// Resultant tangent `D` (3×3, Voigt `[11, 22, 12]`, engineering shear): `N = D E`.
    pub fn resultant_tangent(&self) -> nalgebra::Matrix3<f64> {
        let (e, nu, t) = (self.parent_young, self.parent_poisson, self.thickness);
        let f = e / (1.0 - nu * nu) * t;
        let mut d = nalgebra::Matrix3::new(f, f * nu, 0.0, f * nu, f, 0.0, 0.0, 0.0, f * (1.0 - nu) / 2.0);
        for l in &self.layers {
            let (c, s) = (l.angle.cos(), l.angle.sin());
            // strain transformation to fibre axes: e' = T e (engineering shear)
            let tm = nalgebra::Matrix3::new(
                c * c,
                s * s,
                c * s,
                s * s,
                c * c,
                -c * s,
                -2.0 * c * s,
                2.0 * c * s,
                c * c - s * s,
            );
            let q = nalgebra::Matrix3::new(l.e1, 0.0, 0.0, 0.0, l.e2, 0.0, 0.0, 0.0, l.g12);
            d += tm.transpose() * q * tm * l.thickness;
        }
        d
    }

    /// Membrane stress resultant `N` (2×2 PK2 per unit reference length) for the
    /// membrane right Cauchy–Green tensor `C` (2×2).
    pub fn resultant(&self, c: &nalgebra::Matrix2<f64>) -> (nalgebra::Matrix2<f64>, nalgebra::Matrix3<f64>) {
        let d = self.resultant_tangent();
        let e = [0.5 * (c[(0, 0)] - 1.0), 0.5 * (c[(1, 1)] - 1.0), c[(0, 1)]];
        let n = d * nalgebra::Vector3::new(e[0], e[1], e[2]);
        (nalgebra::Matrix2::new(n[0], n[2], n[2], n[1]), d)
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(mat: &SolidMaterial, f: &Matrix3<f64>, hist: &History) -> f64 {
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
    fn small_strain_fd_error(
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

    fn sqrt_spd(c: &Matrix3<f64>) -> Matrix3<f64> {
        let eig = c.symmetric_eigen();
        let d = Matrix3::from_diagonal(&eig.eigenvalues.map(|x| x.sqrt()));
        eig.eigenvectors * d * eig.eigenvectors.transpose()
    }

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

    #[test]
    fn material_tangents_match_finite_differences() {
        let f = Matrix3::new(1.05, 0.02, -0.01, 0.03, 0.97, 0.015, -0.02, 0.01, 1.02);
        let mr = SolidMaterial::MooneyRivlin(MooneyRivlin {
            c10: 0.67e6,
            c01: 2.46e6,
            bulk: 500e6,
            density: 1.0,
        });
        assert!(fd_check(&mr, &f, &[0.0; N_HIST]) < 1e-6);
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

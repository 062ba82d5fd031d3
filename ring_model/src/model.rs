//! The rigid ring tire model: equations of motion of the belt and the contact patch.
//!
//! Formulation (`docs/model.md`; Zegelaar–Pacejka in-plane, Maurice out-of-plane,
//! Slade's soil springs). Frame C: x along the wheel heading, y left, z up (ISO 8855 / TYDEX W),
//! moving and yawing with the wheel centre but not spinning. SI units.
//!
//! **Sidewall** (forces on the belt, the rim gets the opposite):
//! `F_s = −k_b Δ − c_b (v_b − v_a)` for x, y, z with (kbx, kby, kbz); `M_sθ = −kbθ φ − cbθ (Ω_b − Ω_a)`;
//! `M_sγ = −kbγ (γ_b − γ_a) − cbγ (γ̇_b − γ̇_a)`. The skew terms that rotating-frame sidewall
//! damping adds (∝ c Ω) are below 3 % for a truck tire at 20 m/s and are left out.
//!
//! **Residual spring**: belt-centre height above the surface plane h, deflection ρ = R0 − h,
//! `F_n = max(0, k ρ + c ρ̇)`, with (kvr, cvr) on a rigid road and, on soil, the quasi-static series
//! combination `k_c = kvr ksoil/(kvr + ksoil)`, `c_c = cvr (ksoil/(kvr + ksoil))²` (or the plastic
//! Bekker law). Moment arm of the contact forces about the belt centre: `R_l = R0 − ρ_tread`.
//!
//! **Contact patch** (one element per direction, [`crate::slip`]): a tread spring in series with
//! a slip damper — the thesis's contact element. Longitudinal: `F_e = kcx u`,
//! `V_sx = V_bx − R_e Ω_b`, `du/dt = −V_sx − |V_x| s_x`; the damper's sliding slip is
//! `s_x = F_e/kk` in the thesis's linear model (so `du/dt = −V_sx − (|V_x|/σκ) u`, σκ = kk/kcx),
//! and `s_x = (F_cap/kk) ψ(|F|/F_cap)` with saturation, ψ the inverse of the steady characteristic
//! ([`crate::curves`]): steady rolling gives `F_x = F(κ)`; at standstill the tread is a spring up
//! to the friction cap (Coulomb), which also bounds the deflection (no wind-up). A low-speed damper
//! `c_low = sqrt(kcx m_b)` fades in below `low_speed` so the standstill spring does not ring.
//! Lateral likewise with `F_e = k_cy v`, `V_sy = V_by + R_l γ̇_b`, kf, plus the contact damper
//! `c_cy dv/dt`; `M_z = −t(α') F_y` with `t(0) = kM/kf`. Combined slip: the sliding slips share
//! one utilisation `|F_e|/F_cap` (isotropic friction) and the force vector is clipped at F_cap.
//! The contact's own spring and damper come from the measured spindle values (kl, cl):
//! `k_cy = (1/kl − 1/kby − R_l²/kbγ)⁻¹`, `c_cy = k_cy² (cl/kl² − cby/kby² − cbγ R_l²/kbγ²)`
//! (quasi-static series rule `c = k² Σ cᵢ/kᵢ²`, the same rule that gives c_c on soil), with R_l the
//! belt-centre height at the static load (the belt tilts about its own centre).
//!
//! **Belt**: `m_b v̇_b = F_s + F_c + F_ext − m_b g ẑ`; `I_by Ω̇_b = M_sθ − R_l F_x + M_rr`;
//! `I_bx γ̈_b = M_sγ + R_l F_y`; `M_rr = −fr F_n R_l tanh(Ω_b R_e / v_rr)` (on soil by default a
//! horizontal force `−fr F_n` through the belt centre instead, see [`Resistance`]).
//!
//! Outputs on the rim at the wheel centre: `F = −F_s`, `M_x = −M_sγ`, `M_y = −M_sθ`, `M_z` of the contact.

use crate::curves::{MfShape, trail_factor};
use crate::deformable::{SoilPatch, TireOnSoil};
use crate::paramfile::{Resolved, SoilModel, SurfaceParams};
use crate::params::{BekkerParams, GRAVITY, TireParams};
use crate::slip::{SlipShape, janosi_shape, mf_shape, soil_shape};
use crate::terrain::Terrain;

/// Errors of building a model from a parameter set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The set's measured and internal stiffnesses cannot be reconciled.
    #[error("inconsistent parameter set: {0}")]
    Inconsistent(String),
    /// An option is out of range.
    #[error("invalid model option `{name}` = {value}: {rule}")]
    Option {
        /// Option name.
        name: &'static str,
        /// Value.
        value: f64,
        /// Rule.
        rule: &'static str,
    },
}

/// How the motion resistance acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resistance {
    /// The thesis's (and Zegelaar's) rolling resistance moment `−fr F_z R_l` on the belt: the
    /// contact must slip to balance it, so a towed tire runs at negative slip.
    Moment,
    /// Terramechanics view for soil: a horizontal force `−fr F_z` through the belt centre
    /// (compaction/bulldozing), with no moment; a towed tire runs near zero slip.
    CentreForce,
}

/// Model options (the defaults reproduce the thesis's model plus saturation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelOptions {
    /// Saturating slip characteristics (`false`: the thesis's linear contact).
    pub saturation: bool,
    /// Speed below which the low-speed contact damping fades in, m/s.
    pub low_speed: f64,
    /// Speed scale smoothing sign(Ω) in the rolling resistance, m/s.
    pub rr_speed: f64,
    /// How motion resistance acts on soil (on rigid road it is always the moment). Default:
    /// [`Resistance::CentreForce`], which reproduces the thesis's FE traction test (a released
    /// tire on soil rolls on at slip → 0 while Fx/Fz = −fr,soil); [`Resistance::Moment`] is the
    /// thesis's rigid ring model taken literally (a towed tire then runs at κ ≈ −0.5 on sand).
    pub soil_resistance: Resistance,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            saturation: true,
            low_speed: 1.0,
            rr_speed: 0.1,
            soil_resistance: Resistance::CentreForce,
        }
    }
}

/// The rim (wheel centre) as the model sees it, in the C frame at the current time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RimState {
    /// Position along the heading, m (terrain lookup).
    pub x: f64,
    /// Lateral position, m (terrain lookup).
    pub y: f64,
    /// Height of the wheel centre, m.
    pub z: f64,
    /// Velocity along the heading, m/s.
    pub vx: f64,
    /// Lateral velocity, m/s.
    pub vy: f64,
    /// Vertical velocity, m/s.
    pub vz: f64,
    /// Spin Ω_a about the axle (+ for forward rolling), rad/s.
    pub spin: f64,
    /// Camber (tilt about x), rad.
    pub camber: f64,
    /// Camber rate, rad/s.
    pub camber_rate: f64,
}

impl RimState {
    /// The rim after moving for `tau` at constant velocity and camber rate.
    #[inline]
    pub fn advanced(&self, tau: f64) -> Self {
        Self {
            x: self.x + self.vx * tau,
            y: self.y + self.vy * tau,
            z: self.z + self.vz * tau,
            camber: self.camber + self.camber_rate * tau,
            ..*self
        }
    }
}

macro_rules! state_struct {
    ($(#[$meta:meta])* $name:ident { $( $(#[$fm:meta])* $f:ident ),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, Default, PartialEq)]
        pub struct $name { $( $(#[$fm])* pub $f: f64, )* }
        impl $name {
            /// Number of scalar states.
            pub const LEN: usize = [$(stringify!($f)),*].len();
            /// State names, in order.
            pub const NAMES: [&'static str; Self::LEN] = [$(stringify!($f)),*];
            /// `self + h d`.
            #[inline]
            pub fn axpy(&self, h: f64, d: &Self) -> Self { Self { $( $f: self.$f + h * d.$f, )* } }
            /// Values in order.
            pub fn to_array(&self) -> [f64; Self::LEN] { [$(self.$f),*] }
            /// From values in order.
            pub fn from_array(a: [f64; Self::LEN]) -> Self {
                let mut it = a.into_iter();
                Self { $( $f: it.next().unwrap_or(0.0), )* }
            }
        }
    };
}
// the rigs' own degrees of freedom (`rig::RimDofs`) are declared with the same macro
#[cfg(feature = "rigs")]
pub(crate) use state_struct;

state_struct! {
    /// State of the belt and contact, relative to the rim where that is natural.
    BeltState {
        /// Belt centre minus rim centre along x (C frame), m.
        dx,
        /// Belt centre minus rim centre along y, m.
        dy,
        /// Belt centre minus rim centre along z, m.
        dz,
        /// Belt centre absolute velocity along x, m/s.
        vx,
        /// Belt centre absolute velocity along y, m/s.
        vy,
        /// Belt centre absolute velocity along z, m/s.
        vz,
        /// Sidewall twist φ = θ_b − θ_a, rad.
        twist,
        /// Belt spin Ω_b, rad/s.
        spin,
        /// Belt tilt relative to the rim γ_b − γ_a, rad.
        dtilt,
        /// Belt tilt rate γ̇_b (absolute), rad/s.
        tilt_rate,
        /// Longitudinal tread deflection u, m.
        u,
        /// Lateral tread deflection v, m.
        v,
        /// Largest plastic soil sinkage under the patch (Bekker soil), m; not integrated.
        soil_zmax,
    }
}

impl BeltState {
    /// `(1 − w) a + w b`.
    #[inline]
    pub fn lerp(&self, b: &Self, w: f64) -> Self {
        self.axpy(w, &b.axpy(-1.0, self))
    }
}

/// External loads applied to the belt by a test rig (C frame).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BeltLoads {
    /// Force along x, N.
    pub fx: f64,
    /// Force along y, N.
    pub fy: f64,
    /// Force along z, N.
    pub fz: f64,
    /// Moment about x (tilt), N m.
    pub mx: f64,
    /// Moment about y (spin), N m.
    pub my: f64,
}

/// Belt degrees of freedom a rig may lock ("tread made rigid, free only to …").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Constraints {
    /// Belt may translate along x relative to the rim.
    pub x: bool,
    /// … along y.
    pub y: bool,
    /// … along z.
    pub z: bool,
    /// Belt may twist relative to the rim.
    pub spin: bool,
    /// Belt may tilt relative to the rim.
    pub tilt: bool,
    /// The belt touches the terrain.
    pub contact: bool,
}

impl Constraints {
    /// Everything free, contact on.
    pub const FREE: Self = Self {
        x: true,
        y: true,
        z: true,
        spin: true,
        tilt: true,
        contact: true,
    };
    /// Only the given freedom, no contact (the thesis's sidewall tests).
    pub const fn only(x: bool, y: bool, z: bool, spin: bool, tilt: bool) -> Self {
        Self {
            x,
            y,
            z,
            spin,
            tilt,
            contact: false,
        }
    }

    /// Zero the rates of the belt freedoms held fixed.
    #[inline(always)]
    fn apply(&self, d: &mut BeltState) {
        if !self.x {
            d.dx = 0.0;
            d.vx = 0.0;
        }
        if !self.y {
            d.dy = 0.0;
            d.vy = 0.0;
        }
        if !self.z {
            d.dz = 0.0;
            d.vz = 0.0;
        }
        if !self.spin {
            d.twist = 0.0;
            d.spin = 0.0;
        }
        if !self.tilt {
            d.dtilt = 0.0;
            d.tilt_rate = 0.0;
        }
    }
}

/// Everything the model reports at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TireOutput {
    /// Force of the tire on the rim at the wheel centre, C frame, N.
    pub force: [f64; 3],
    /// Moment of the tire on the rim (x: overturning, y: spin axis, z: aligning), N m.
    pub moment: [f64; 3],
    /// Normal contact force, N.
    pub fz_contact: f64,
    /// Longitudinal contact force, N.
    pub fx_contact: f64,
    /// Lateral contact force, N.
    pub fy_contact: f64,
    /// Aligning moment of the contact, N m.
    pub mz_contact: f64,
    /// Kinematic slip ratio −V_sx/|V_x| (|V_x| floored at `low_speed`).
    pub kappa: f64,
    /// Kinematic slip angle atan(−V_sy/|V_x|), rad.
    pub alpha: f64,
    /// Friction force available at the contact (μ F_z, or the soil's shear limit), N.
    pub friction_limit: f64,
    /// Transient slip ratio κ': the sliding slip of the contact's slip damper (= κ when steady).
    pub kappa_transient: f64,
    /// Transient slip angle α', rad (= α when steady).
    pub alpha_transient: f64,
    /// Forward speed of the wheel centre over the surface, m/s.
    pub forward_speed: f64,
    /// Soil sinkage, m (0 on rigid road).
    pub sinkage: f64,
    /// Wheel-centre height above the (sunk) contact surface along its normal, m.
    pub loaded_radius: f64,
    /// Belt-centre distance to the contact (moment arm R_l), m.
    pub belt_radius: f64,
    /// Effective rolling radius R_e, m.
    pub rolling_radius: f64,
    /// Residual (tread) deflection, m.
    pub tread_deflection: f64,
    /// Total deflection under the belt ρ = R0 − h (tread + soil), m.
    pub rho: f64,
    /// Longitudinal tread deflection u, m.
    pub u: f64,
    /// Lateral tread deflection v, m.
    pub v: f64,
    /// Sidewall deflection belt − rim, C frame, m.
    pub sidewall: [f64; 3],
    /// Contact exists.
    pub in_contact: bool,
}

impl TireOutput {
    /// `(1 − w) a + w b` for every quantity (contact on two surfaces at once, in proportions
    /// 1 − w and w); in contact if either is.
    pub fn lerp(&self, b: &Self, w: f64) -> Self {
        let l = |x: f64, y: f64| x + w * (y - x);
        let l3 = |x: [f64; 3], y: [f64; 3]| [l(x[0], y[0]), l(x[1], y[1]), l(x[2], y[2])];
        Self {
            force: l3(self.force, b.force),
            moment: l3(self.moment, b.moment),
            fz_contact: l(self.fz_contact, b.fz_contact),
            fx_contact: l(self.fx_contact, b.fx_contact),
            fy_contact: l(self.fy_contact, b.fy_contact),
            mz_contact: l(self.mz_contact, b.mz_contact),
            kappa: l(self.kappa, b.kappa),
            alpha: l(self.alpha, b.alpha),
            friction_limit: l(self.friction_limit, b.friction_limit),
            kappa_transient: l(self.kappa_transient, b.kappa_transient),
            alpha_transient: l(self.alpha_transient, b.alpha_transient),
            forward_speed: l(self.forward_speed, b.forward_speed),
            sinkage: l(self.sinkage, b.sinkage),
            loaded_radius: l(self.loaded_radius, b.loaded_radius),
            belt_radius: l(self.belt_radius, b.belt_radius),
            rolling_radius: l(self.rolling_radius, b.rolling_radius),
            tread_deflection: l(self.tread_deflection, b.tread_deflection),
            rho: l(self.rho, b.rho),
            u: l(self.u, b.u),
            v: l(self.v, b.v),
            sidewall: l3(self.sidewall, b.sidewall),
            in_contact: self.in_contact || b.in_contact,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Vertical {
    Rigid,
    SoilLinear {
        k_c: f64,
        c_c: f64,
        split: f64,
    },
    SoilBekker {
        b: BekkerParams,
        area: f64,
        ksoil: f64,
        csoil: f64,
    },
    /// On a deformable terrain ([`crate::deformable`]): the patch of each step gives the normal
    /// force (without one, as on the rigid road).
    Deformable,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct SoilShear {
    area: f64,
    cohesion: f64,
    tan_phi: f64,
}

/// A built model: parameters resolved, internal springs derived. Cheap to copy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TireModel {
    /// Tire parameters.
    pub tire: TireParams,
    /// Options.
    pub options: ModelOptions,
    /// Static load the set was resolved at, N.
    pub static_load: f64,
    /// Derived contact values.
    pub contact: ContactConstants,
    vertical: Vertical,
    soil: Option<SoilShear>,
    mf_x: MfShape,
    mf_y: MfShape,
    shape_x: SlipShape,
    shape_y: SlipShape,
    // reciprocals and ratios used every evaluation
    inv_mb: f64,
    inv_iby: f64,
    inv_ibx: f64,
    inv_kk: f64,
    inv_kf: f64,
    inv_low_speed: f64,
    inv_rr_speed: f64,
    trail0: f64,
}

/// The contact constants the equations use (after the mapping of `docs/model.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactConstants {
    /// Longitudinal slip stiffness, N.
    pub kk: f64,
    /// Longitudinal tread stiffness, N/m.
    pub kcx: f64,
    /// σκ = kk/kcx, m.
    pub sigma_kappa: f64,
    /// Cornering stiffness, N/rad.
    pub kf: f64,
    /// Aligning stiffness, N m/rad.
    pub km: f64,
    /// Contact lateral spring k_cy, N/m.
    pub k_cy: f64,
    /// Contact lateral damper c_cy, N s/m.
    pub c_cy: f64,
    /// σ_c = kf/k_cy, m.
    pub sigma_c: f64,
    /// Rolling resistance coefficient.
    pub fr: f64,
    /// Effective rolling radius, m.
    pub rr: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Half contact length, m.
    pub a: f64,
    /// Camber stiffness, N/rad.
    pub kgamma: f64,
    /// Peak slip ratio (rigid road).
    pub kappa_peak: f64,
    /// Peak slip angle, rad.
    pub alpha_peak: f64,
    /// Low-speed longitudinal damper, N s/m.
    pub c_low: f64,
    /// Moment arm R_l at the static load, m (used for k_cy).
    pub arm_static: f64,
    /// Whole-tire lateral stiffness the mapping reproduces (kl or kl,tot,soil), N/m.
    pub kl_target: f64,
    /// Whole-tire lateral damping the mapping reproduces (cl or cl,soil), N s/m.
    pub cl_target: f64,
    /// Motion resistance mode in use.
    pub resistance: Resistance,
    /// Soil spring (0 on rigid road), N/m.
    pub ksoil: f64,
}

/// The contact seen from the belt at one evaluation: the surface normal `n`, the contact
/// frame (`tx` along the heading in the surface plane, `ty` = n × tx), the normal force, the
/// moment arm R_l, the forward speed (signed and absolute) and the slip velocities.
#[derive(Clone, Copy)]
struct ContactKinematics {
    n: [f64; 3],
    tx: [f64; 3],
    ty: [f64; 3],
    fn_: f64,
    arm: f64,
    v_x: f64,
    vabs: f64,
    vsx: f64,
    vsy: f64,
}

/// What supports the belt at one evaluation: the contact frame (normal `n`, `tx` along the
/// heading, `ty` = n × tx), the surface's velocity and friction scale, the normal force, the
/// tread deflection, the soil sinkage, the total deflection ρ, the loaded radius, and on a
/// deformable terrain the step's patch.
#[derive(Clone, Copy)]
struct Support {
    n: [f64; 3],
    tx: [f64; 3],
    ty: [f64; 3],
    surface_velocity: [f64; 3],
    mu_scale: f64,
    normal_force: f64,
    tread: f64,
    sinkage: f64,
    rho: f64,
    loaded_radius: f64,
    patch: Option<SoilPatch>,
}

/// The tread's grip at one evaluation: the friction cap, the slip stiffnesses (and their
/// reciprocals), the pneumatic trail at zero slip and a force along the heading through the
/// belt centre (a deformable terrain's compaction resistance).
#[derive(Clone, Copy)]
struct Grip {
    cap: f64,
    kk: f64,
    kf: f64,
    inv_kk: f64,
    inv_kf: f64,
    trail0: f64,
    centre_force: f64,
}

impl Grip {
    /// The set's slip stiffnesses and trail under the friction cap `cap`.
    #[inline(always)]
    fn of_set(m: &TireModel, cap: f64) -> Self {
        Self {
            cap,
            kk: m.contact.kk,
            kf: m.contact.kf,
            inv_kk: m.inv_kk,
            inv_kf: m.inv_kf,
            trail0: m.trail0,
            centre_force: 0.0,
        }
    }
}

/// What the contact gives the belt's equations: the force on the belt, its moments about the
/// belt centre (tilt and spin axes) and the tread deflection rates.
#[derive(Clone, Copy, Default)]
struct ContactLoads {
    fc: [f64; 3],
    mc_x: f64,
    mc_y: f64,
    du: f64,
    dv: f64,
}

/// The contact values a surface's table gives the model (rigid road or soil), before the
/// mapping to the model's contact constants.
struct SurfaceValues {
    mu: f64,
    kk: f64,
    kcx: f64,
    a: f64,
    fr: f64,
    rr: f64,
    /// Whole-tire lateral stiffness to reproduce (kl or kl,tot,soil), N/m.
    kl: f64,
    /// Whole-tire lateral damping to reproduce (cl or cl,soil), N s/m.
    cl: f64,
    kf: f64,
    km: f64,
    kappa_peak: f64,
    alpha_peak: f64,
    slide: f64,
    kgamma: f64,
    /// Soil spring (0 on rigid road), N/m.
    ksoil: f64,
}

/// The vertical contact law, the soil's shear (none on rigid road) and the contact values of
/// the resolved surface.
fn surface_values(set: &Resolved) -> Result<(Vertical, Option<SoilShear>, SurfaceValues), ModelError> {
    let t = set.tire;
    Ok(match set.surface {
        SurfaceParams::Rigid(r) => (
            Vertical::Rigid,
            None,
            SurfaceValues {
                mu: r.mu,
                kk: r.kk,
                kcx: r.kcx,
                a: r.a,
                fr: r.fr,
                rr: r.rr,
                kl: r.kl,
                cl: r.cl,
                kf: r.kf,
                km: r.km,
                kappa_peak: r.kappa_peak,
                alpha_peak: r.alpha_peak,
                slide: r.slide_ratio,
                kgamma: r.kgamma,
                ksoil: 0.0,
            },
        ),
        SurfaceParams::Soil(s, model, bekker) => {
            let area = 2.0 * s.a_soil * t.b;
            let vertical = match (model, bekker) {
                (SoilModel::Linear, _) => {
                    let split = s.ksoil / (t.kvr + s.ksoil);
                    let c_c = t.cvr * split * split + s.csoil * (1.0 - split) * (1.0 - split);
                    Vertical::SoilLinear {
                        k_c: t.kvr * split,
                        c_c,
                        split,
                    }
                }
                (SoilModel::Bekker, Some(b)) => Vertical::SoilBekker {
                    b,
                    area,
                    ksoil: s.ksoil,
                    csoil: s.csoil,
                },
                (SoilModel::Bekker, None) => {
                    return Err(ModelError::Inconsistent(format!(
                        "surface `{}` uses soil_model = \"bekker\" but gives no n, kc, kphi",
                        set.surface_name
                    )));
                }
            };
            let shear = SoilShear {
                area,
                cohesion: s.cohesion,
                tan_phi: s.friction_angle.tan(),
            };
            (
                vertical,
                Some(shear),
                SurfaceValues {
                    mu: s.mu,
                    kk: s.kk_soil,
                    kcx: s.kcx_soil,
                    a: s.a_soil,
                    fr: s.fr_soil,
                    rr: s.rr_soil,
                    kl: s.kl_tot_soil,
                    cl: s.cl_soil,
                    kf: s.kf_soil,
                    km: s.km_soil,
                    kappa_peak: 0.2,
                    alpha_peak: 0.15,
                    slide: 1.0,
                    kgamma: 0.0,
                    ksoil: s.ksoil,
                },
            )
        }
    })
}

/// The contact's lateral spring and damper (k_cy, c_cy) that, in series with the sidewall's
/// lateral (kby, cby) and tilt (kbγ, cbγ at the moment arm `arm`) elements, give the whole-tire
/// lateral stiffness `kl` and damping `cl`: 1/kl = 1/kby + arm²/kbγ + 1/k_cy, and likewise the
/// damping shares cl/kl² = cby/kby² + cbγ arm²/kbγ² + c_cy/k_cy².
fn contact_lateral(t: &TireParams, arm: f64, kl: f64, cl: f64) -> Result<(f64, f64), ModelError> {
    let compliance = 1.0 / kl - 1.0 / t.kby - arm * arm / t.kbgamma;
    if compliance <= 0.0 {
        return Err(ModelError::Inconsistent(format!(
            "spindle lateral stiffness {:.1} kN/m is stiffer than the sidewall alone allows (kby {:.1} kN/m and kbγ {:.1} kN m/rad in series give {:.1} kN/m): no contact spring k_cy can reproduce it",
            kl / 1e3,
            t.kby / 1e3,
            t.kbgamma / 1e3,
            1.0 / (1.0 / t.kby + arm * arm / t.kbgamma) / 1e3
        )));
    }
    let k_cy = 1.0 / compliance;
    let c_share = cl / (kl * kl) - t.cby / (t.kby * t.kby) - t.cbgamma * arm * arm / (t.kbgamma * t.kbgamma);
    // A negative share means the sidewall dampers alone already give more than cl; the
    // contact then gets no damper of its own.
    let c_cy = (k_cy * k_cy * c_share).max(0.0);
    Ok((k_cy, c_cy))
}

impl TireModel {
    /// Build the model from a resolved set.
    pub fn new(set: &Resolved, options: ModelOptions) -> Result<Self, ModelError> {
        for (name, value) in [("low_speed", options.low_speed), ("rr_speed", options.rr_speed)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ModelError::Option {
                    name,
                    value,
                    rule: "must be a positive number",
                });
            }
        }
        let t = set.tire;
        let load = set.load;
        // static contact force and tread deflection at the static load
        let fz0 = load + t.mb * GRAVITY;
        let tread0 = fz0 / t.kvr;
        let arm = t.r0 - tread0;
        let (vertical, soil, base) = surface_values(set)?;
        let SurfaceValues {
            mu,
            kk,
            kcx,
            a,
            fr,
            rr,
            kl,
            cl,
            kf,
            km,
            kappa_peak,
            alpha_peak,
            slide,
            kgamma,
            ksoil,
        } = base;
        let (k_cy, c_cy) = contact_lateral(&t, arm, kl, cl)?;
        let resistance = if soil.is_some() {
            options.soil_resistance
        } else {
            Resistance::Moment
        };
        let d0 = mu * fz0;
        let mf_x = MfShape::fit(kk, d0, kappa_peak, slide);
        let mf_y = MfShape::fit(kf, d0, alpha_peak, slide);
        let (shape_x, shape_y) = if !options.saturation {
            (SlipShape::linear(), SlipShape::linear())
        } else if soil.is_some() {
            let soil = soil_shape();
            (soil, soil)
        } else {
            (mf_shape(mf_x.c, mf_x.e), mf_shape(mf_y.c, mf_y.e))
        };
        let contact = ContactConstants {
            kk,
            kcx,
            sigma_kappa: kk / kcx,
            kf,
            km,
            k_cy,
            c_cy,
            sigma_c: kf / k_cy,
            fr,
            rr,
            mu,
            a,
            kgamma,
            kappa_peak,
            alpha_peak,
            c_low: (kcx * t.mb).sqrt(),
            arm_static: arm,
            kl_target: kl,
            cl_target: cl,
            resistance,
            ksoil,
        };
        Ok(Self {
            tire: t,
            options,
            static_load: load,
            contact,
            vertical,
            soil,
            mf_x,
            mf_y,
            shape_x,
            shape_y,
            inv_mb: 1.0 / t.mb,
            inv_iby: 1.0 / t.iby,
            inv_ibx: 1.0 / t.ibx,
            inv_kk: 1.0 / kk,
            inv_kf: 1.0 / kf,
            inv_low_speed: 1.0 / options.low_speed,
            inv_rr_speed: 1.0 / options.rr_speed,
            trail0: km / kf,
        })
    }

    /// Whether the model runs on one of the set's soil surfaces (the thesis's soil springs).
    pub fn on_soil(&self) -> bool {
        self.soil.is_some()
    }

    /// The model of the set's tire on a deformable terrain ([`crate::deformable`]): the tire's
    /// parameters and the tread's contact springs of its rigid-road surface `set` (kcx, and
    /// k_cy from kl), its rolling resistance fr (the rubber's), with the normal force, the shear
    /// cap, the slip stiffness, the trail and the compaction resistance from each step's soil
    /// patch, and the Janosi–Hanamoto characteristic ([`crate::slip::janosi_shape`]).
    pub fn for_terrain(set: &Resolved, options: ModelOptions) -> Result<Self, ModelError> {
        if !matches!(set.surface, SurfaceParams::Rigid(_)) {
            return Err(ModelError::Inconsistent(format!(
                "a deformable terrain takes the tire's values from a rigid-road surface, not from soil surface `{}`",
                set.surface_name
            )));
        }
        let mut m = Self::new(set, options)?;
        m.vertical = Vertical::Deformable;
        if options.saturation {
            m.shape_x = janosi_shape();
            m.shape_y = m.shape_x;
        }
        Ok(m)
    }

    /// Whether the model runs on a deformable terrain.
    pub fn is_deformable(&self) -> bool {
        self.vertical == Vertical::Deformable
    }

    /// What a deformable terrain's patch needs of this tire (`None` unless [`TireModel::for_terrain`]).
    pub fn on_soil_tire(&self) -> Option<TireOnSoil> {
        self.is_deformable().then_some(TireOnSoil {
            r0: self.tire.r0,
            b: self.tire.b,
            kvr: self.tire.kvr,
            cvr: self.tire.cvr,
        })
    }

    /// Quasi-static vertical stiffness of the contact under the belt (kvr, or kvr with ksoil in
    /// series), N/m, ignoring the Bekker nonlinearity.
    pub fn contact_vertical_stiffness(&self) -> f64 {
        match self.vertical {
            Vertical::Rigid | Vertical::Deformable => self.tire.kvr,
            Vertical::SoilLinear { k_c, .. } => k_c,
            Vertical::SoilBekker { ksoil, .. } => self.tire.kvr * ksoil / (self.tire.kvr + ksoil),
        }
    }

    /// Normal force, tread deflection and sinkage for deflection `rho` (tread + soil), its rate,
    /// and the remembered plastic sinkage `zmax`.
    #[inline]
    pub(crate) fn normal_force(&self, rho: f64, rho_dot: f64, zmax: f64) -> (f64, f64, f64) {
        if rho <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let t = &self.tire;
        match self.vertical {
            Vertical::Rigid | Vertical::Deformable => ((t.kvr * rho + t.cvr * rho_dot).max(0.0), rho, 0.0),
            Vertical::SoilLinear { k_c, c_c, split } => {
                ((k_c * rho + c_c * rho_dot).max(0.0), rho * split, rho * (1.0 - split))
            }
            Vertical::SoilBekker { b, area, ksoil, csoil } => {
                let (s, ks) = bekker_sinkage(rho, t.kvr, zmax, &b, area, ksoil, t.b);
                let f_static = t.kvr * (rho - s);
                let split = ks / (t.kvr + ks);
                let c_c = t.cvr * split * split + csoil * (1.0 - split) * (1.0 - split);
                let f = (f_static + c_c * rho_dot).max(0.0);
                (f, rho - s, s)
            }
        }
    }

    /// Time derivative of the state and the outputs at this instant.
    #[inline]
    pub fn rates<T: Terrain + ?Sized>(
        &self,
        s: &BeltState,
        rim: &RimState,
        terrain: &T,
        ext: &BeltLoads,
        cons: &Constraints,
    ) -> (BeltState, TireOutput) {
        self.rates_impl::<true, T>(s, rim, terrain, ext, cons)
    }

    /// [`TireModel::rates`] for an integrator stage: the slip angles of the outputs (two
    /// arctangents, a third of the cost of an evaluation) are left at zero.
    #[inline]
    pub(crate) fn stage_rates<T: Terrain + ?Sized>(
        &self,
        s: &BeltState,
        rim: &RimState,
        terrain: &T,
        ext: &BeltLoads,
        cons: &Constraints,
    ) -> (BeltState, TireOutput) {
        self.rates_impl::<false, T>(s, rim, terrain, ext, cons)
    }

    #[inline(always)]
    fn rates_impl<const ANGLES: bool, T: Terrain + ?Sized>(
        &self,
        s: &BeltState,
        rim: &RimState,
        terrain: &T,
        ext: &BeltLoads,
        cons: &Constraints,
    ) -> (BeltState, TireOutput) {
        let t = &self.tire;
        let c = &self.contact;
        // sidewall
        let fsx = -t.kbx * s.dx - t.cbx * (s.vx - rim.vx);
        let fsy = -t.kby * s.dy - t.cby * (s.vy - rim.vy);
        let fsz = -t.kbz * s.dz - t.cbz * (s.vz - rim.vz);
        let msth = -t.kbtheta * s.twist - t.cbtheta * (s.spin - rim.spin);
        let msg = -t.kbgamma * s.dtilt - t.cbgamma * (s.tilt_rate - rim.camber_rate);

        let mut out = TireOutput {
            force: [-fsx, -fsy, -fsz],
            moment: [-msg, -msth, 0.0],
            rolling_radius: c.rr,
            u: s.u,
            v: s.v,
            sidewall: [s.dx, s.dy, s.dz],
            belt_radius: t.r0,
            ..TireOutput::default()
        };
        let cl = if cons.contact {
            self.contact::<ANGLES, T>(s, rim, terrain, &mut out)
        } else {
            ContactLoads::default()
        };

        let inv_mb = self.inv_mb;
        let mut d = BeltState {
            dx: s.vx - rim.vx,
            dy: s.vy - rim.vy,
            dz: s.vz - rim.vz,
            vx: (fsx + cl.fc[0] + ext.fx) * inv_mb,
            vy: (fsy + cl.fc[1] + ext.fy) * inv_mb,
            vz: (fsz + cl.fc[2] + ext.fz) * inv_mb - GRAVITY,
            twist: s.spin - rim.spin,
            spin: (msth + cl.mc_y + ext.my) * self.inv_iby,
            dtilt: s.tilt_rate - rim.camber_rate,
            tilt_rate: (msg + cl.mc_x + ext.mx) * self.inv_ibx,
            u: cl.du,
            v: cl.dv,
            soil_zmax: 0.0,
        };
        cons.apply(&mut d);
        (d, out)
    }

    /// The contact at one evaluation: what supports the belt (the surface plane under the belt
    /// centre, or on a deformable terrain the step's soil patch), the slip velocities, then the
    /// tread's forces in contact or its relaxation in the air; the contact outputs are written
    /// into `out`.
    #[inline(always)]
    fn contact<const ANGLES: bool, T: Terrain + ?Sized>(
        &self,
        s: &BeltState,
        rim: &RimState,
        terrain: &T,
        out: &mut TireOutput,
    ) -> ContactLoads {
        let c = &self.contact;
        let sup = match (self.vertical, terrain.patch()) {
            (Vertical::Deformable, Some(p)) => self.on_patch(s, rim, p),
            _ => self.on_plane(s, rim, terrain),
        };
        let Support { n, tx, ty, .. } = sup;
        let sv = sup.surface_velocity;
        let arm = self.tire.r0 - sup.tread;
        let vrel = [s.vx - sv[0], s.vy - sv[1], s.vz - sv[2]];
        let vrim = [rim.vx - sv[0], rim.vy - sv[1], rim.vz - sv[2]];
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let v_x = dot(vrim, tx);
        let vabs = v_x.abs();
        let vsx = dot(vrel, tx) - c.rr * s.spin;
        let vsy = dot(vrel, ty) + arm * s.tilt_rate;
        let vfloor = vabs.max(self.options.low_speed);
        out.kappa = -vsx / vfloor;
        if ANGLES {
            out.alpha = (-vsy / vfloor).atan();
        }
        out.forward_speed = v_x;
        out.rho = sup.rho.max(0.0);

        let fn_ = sup.normal_force;
        let in_contact = fn_ > 0.0;
        let loads = if in_contact {
            let k = ContactKinematics {
                n,
                tx,
                ty,
                fn_,
                arm,
                v_x,
                vabs,
                vsx,
                vsy,
            };
            self.tread_forces::<ANGLES>(s, rim, &k, &self.grip(&sup), out)
        } else {
            // airborne: the tread springs back
            let relax = vabs / c.sigma_kappa + 1.0 / AIR_RELAX_TIME;
            ContactLoads {
                du: -relax * s.u,
                dv: -(vabs / c.sigma_c + 1.0 / AIR_RELAX_TIME) * s.v,
                ..ContactLoads::default()
            }
        };
        out.fz_contact = fn_;
        out.in_contact = in_contact;
        out.sinkage = sup.sinkage;
        out.tread_deflection = sup.tread;
        out.belt_radius = arm;
        out.loaded_radius = sup.loaded_radius;
        loads
    }

    /// The surface plane under the belt centre: its normal and contact frame, the deflection
    /// ρ = R0 − h and the normal force of the set's vertical law.
    #[inline(always)]
    fn on_plane<T: Terrain + ?Sized>(&self, s: &BeltState, rim: &RimState, terrain: &T) -> Support {
        let t = &self.tire;
        let (xb, yb, zb) = (rim.x + s.dx, rim.y + s.dy, rim.z + s.dz);
        let ts = terrain.sample(xb, yb);
        let inv_n = 1.0 / (1.0 + ts.slope_x * ts.slope_x + ts.slope_y * ts.slope_y).sqrt();
        let n = [-ts.slope_x * inv_n, -ts.slope_y * inv_n, inv_n];
        let h = (zb - ts.height) * n[2];
        let hdot = (s.vz - ts.slope_x * s.vx - ts.slope_y * s.vy) * n[2];
        let rho = t.r0 - h;
        let (fn_, tread, sinkage) = self.normal_force(rho, -hdot, s.soil_zmax);
        // contact frame: tangent along the heading projected on the plane, lateral = n × t_x
        let txr = [1.0 - n[0] * n[0], -n[0] * n[1], -n[0] * n[2]];
        let inv_t = 1.0 / (txr[0] * txr[0] + txr[1] * txr[1] + txr[2] * txr[2]).sqrt();
        let tx = [txr[0] * inv_t, txr[1] * inv_t, txr[2] * inv_t];
        let ty = [
            n[1] * tx[2] - n[2] * tx[1],
            n[2] * tx[0] - n[0] * tx[2],
            n[0] * tx[1] - n[1] * tx[0],
        ];
        Support {
            n,
            tx,
            ty,
            surface_velocity: ts.surface_velocity,
            mu_scale: ts.mu_scale,
            normal_force: fn_,
            tread,
            sinkage,
            rho,
            loaded_radius: (rim.z - ts.height) * n[2] + sinkage,
            patch: None,
        }
    }

    /// The step's soil patch on a deformable terrain: the normal force linearised in the belt
    /// height about the height the patch was solved at (`crate::deformable`), with the loading
    /// stiffness below it and the unloading stiffness above; the ground level.
    #[inline(always)]
    fn on_patch(&self, s: &BeltState, rim: &RimState, p: &SoilPatch) -> Support {
        let t = &self.tire;
        let zb = rim.z + s.dz;
        // the soil loads along its virgin curve and unloads along its stiffer unloading line
        let dz = zb - p.belt_height;
        let (k, c) = if dz <= 0.0 {
            (p.stiffness, p.damping)
        } else {
            (p.unloading_stiffness, p.unloading_damping)
        };
        let fn_ = if p.force > 0.0 {
            (p.force - k * dz - c * s.vz).max(0.0)
        } else {
            0.0
        };
        let tread = fn_ / t.kvr;
        Support {
            n: [0.0, 0.0, 1.0],
            tx: [1.0, 0.0, 0.0],
            ty: [0.0, 1.0, 0.0],
            surface_velocity: [0.0; 3],
            mu_scale: 1.0,
            normal_force: fn_,
            tread,
            sinkage: p.sinkage,
            rho: tread + p.sinkage,
            loaded_radius: rim.z - zb + t.r0 - tread,
            patch: Some(*p),
        }
    }

    /// The friction cap, the slip stiffnesses, the trail and any force through the belt centre
    /// for this evaluation: the set's (μ F_z, or the soil's shear limit on a soil surface), or
    /// the soil patch's, scaled with the normal force over the step.
    #[inline(always)]
    fn grip(&self, sup: &Support) -> Grip {
        let c = &self.contact;
        let fn_ = sup.normal_force;
        let mu_cap = c.mu * sup.mu_scale * fn_;
        match (&sup.patch, self.options.saturation) {
            (Some(p), sat) => {
                let scale = if p.force > 0.0 { fn_ / p.force } else { 0.0 };
                let kk = (p.slip_stiffness * scale).max(SOIL_SLIP_STIFFNESS_FLOOR * c.kk);
                Grip {
                    cap: if sat {
                        mu_cap.min(p.shear_cap * scale)
                    } else {
                        f64::INFINITY
                    },
                    inv_kk: 1.0 / kk,
                    inv_kf: 1.0 / kk,
                    kk,
                    kf: kk,
                    trail0: p.trail,
                    centre_force: p.resistance * scale,
                }
            }
            (None, false) => Grip::of_set(self, f64::INFINITY),
            (None, true) => match self.soil {
                Some(sh) => Grip::of_set(self, mu_cap.min(sh.area * sh.cohesion + fn_ * sh.tan_phi)),
                None => Grip::of_set(self, mu_cap),
            },
        }
    }

    /// The tread in contact: the slip dampers' sliding slips (see [`crate::slip`]) under the
    /// grip's cap, the tread forces capped by it, the aligning and rolling resistance moments,
    /// and the resulting force and moment on the belt.
    #[inline(always)]
    fn tread_forces<const ANGLES: bool>(
        &self,
        s: &BeltState,
        rim: &RimState,
        k: &ContactKinematics,
        g: &Grip,
        out: &mut TireOutput,
    ) -> ContactLoads {
        let c = &self.contact;
        let ContactKinematics {
            n,
            tx,
            ty,
            fn_,
            arm,
            v_x,
            vabs,
            vsx,
            vsy,
        } = *k;
        let sat = self.options.saturation;
        let fade = (1.0 - vabs * self.inv_low_speed).max(0.0);
        let cap0 = g.cap;
        // beyond the peak the force stays at the cap (see crate::slip)
        let fex = c.kcx * s.u;
        let fey = c.k_cy * s.v;
        // sliding slips of the contact's slip dampers (crate::slip)
        let (sx, sy) = if !sat {
            (fex / g.kk, fey / g.kf)
        } else {
            let inv_cap = 1.0 / cap0;
            let (nx, ny) = (fex * inv_cap, fey * inv_cap);
            let y = (nx * nx + ny * ny).sqrt();
            if !y.is_finite() {
                // no grip to speak of (μ = 0, or a cap too small for 1/cap): the limit of the
                // expression below as the cap goes to zero, q ψ(y) n = (F_e / y) ψ(y) → F_e ψ'(∞);
                // the tread forces are then capped to (next to) nothing
                (
                    g.inv_kk * self.shape_x.final_slope() * fex,
                    g.inv_kf * self.shape_y.final_slope() * fey,
                )
            } else if y > 0.0 {
                let q = cap0 / y;
                (
                    q * g.inv_kk * self.shape_x.psi(y) * nx,
                    q * g.inv_kf * self.shape_y.psi(y) * ny,
                )
            } else {
                (0.0, 0.0)
            }
        };
        let du = -vsx - vabs * sx;
        let dv = -vsy - vabs * sy;
        let mut fx = fex + c.c_low * fade * du;
        let mut fy = fey + c.c_cy * dv + c.kgamma * (rim.camber + s.dtilt);
        let e2 = fx * fx + fy * fy;
        if e2 > cap0 * cap0 {
            let r = cap0 / e2.sqrt();
            fx *= r;
            fy *= r;
        }
        let mz = -g.trail0 * trail_factor(sy, c.alpha_peak) * fy;
        let spin_sign = (s.spin * c.rr * self.inv_rr_speed).tanh();
        let (m_rr, f_rr) = match c.resistance {
            Resistance::Moment => (-c.fr * fn_ * arm * spin_sign, 0.0),
            Resistance::CentreForce => (0.0, -c.fr * fn_ * (v_x * self.inv_rr_speed).tanh()),
        };
        let f_centre = f_rr + g.centre_force;
        // contact force on the belt and its moment about the belt centre (r = −R_l n)
        let mut fc = [0.0; 3];
        for i in 0..3 {
            fc[i] = fn_ * n[i] + fx * tx[i] + fy * ty[i] + f_centre * tx[i];
        }
        out.fx_contact = fx + f_centre;
        out.fy_contact = fy;
        out.mz_contact = mz;
        out.moment[2] = mz;
        out.kappa_transient = sx;
        if ANGLES {
            out.alpha_transient = sy.atan();
        }
        out.friction_limit = cap0;
        ContactLoads {
            fc,
            // r × F with r = −arm n: −arm (fx ty − fy tx)
            mc_x: -arm * (fx * ty[0] - fy * tx[0]),
            mc_y: -arm * (fx * ty[1] - fy * tx[1]) + m_rr,
            du,
            dv,
        }
    }

    /// Work done after each integration step that is not a time derivative: at standstill the
    /// tread sticks until the friction cap and then slides (Coulomb), and the Bekker soil's
    /// plastic memory is updated. `out` is the output at the start of the step.
    #[inline]
    pub(crate) fn post_step(&self, s: &mut BeltState, out: &TireOutput, dt: f64) {
        let c = &self.contact;
        if self.options.saturation && out.in_contact && out.forward_speed.abs() < self.options.low_speed {
            let (fex, fey) = (c.kcx * s.u, c.k_cy * s.v);
            let e = (fex * fex + fey * fey).sqrt() / out.friction_limit;
            if e > 1.0 {
                s.u /= e;
                s.v /= e;
            }
        }
        if let Vertical::SoilBekker { .. } = self.vertical {
            // fresh soil enters the patch as the tire rolls: the memory decays over one contact length
            let decay = (-out.forward_speed.abs() * dt / (2.0 * c.a)).exp();
            s.soil_zmax = (s.soil_zmax * decay).max(out.sinkage);
        }
    }
}

/// Least slip stiffness of a deformable terrain's patch, as a share of the tire's on the road:
/// a patch just touching the soil would otherwise give the tread a relaxation length near zero
/// (σ = kk/kcx), which no real tread has and the fixed-step integration cannot follow (with the
/// slip damper's slope cap, relaxation rates of 10 |V|/σ); at half the road's σκ it stays
/// stable to ≈ 30 m/s. A loaded patch on sand has more than the road's (≈ 1.5×, dense sand).
pub const SOIL_SLIP_STIFFNESS_FLOOR: f64 = 0.5;

/// Time constant with which the tread deflections relax when the tire leaves the ground, s.
pub const AIR_RELAX_TIME: f64 = 0.005;

/// Sinkage `s` and soil tangent stiffness under Bekker loading: solves `kvr (ρ − s) = F_soil(s)` with
/// `F_soil(s) = A (kc/b + kφ) sⁿ` on the loading branch (`s ≥ zmax`) and the elastic branch
/// `max(0, F_B(zmax) − ksoil (zmax − s))` below it. `F_soil` is monotone, the left side decreasing,
/// so the root in `[0, ρ]` is unique; safeguarded Newton, at most 40 iterations.
fn bekker_sinkage(rho: f64, kvr: f64, zmax: f64, b: &BekkerParams, area: f64, ksoil: f64, width: f64) -> (f64, f64) {
    let kb = area * (b.kc / width + b.kphi);
    let f_b = |z: f64| kb * z.max(0.0).powf(b.n);
    let fb_zmax = f_b(zmax);
    let soil = |z: f64| -> (f64, f64) {
        if z >= zmax {
            let f = f_b(z);
            let df = if z > 0.0 { b.n * f / z } else { f64::INFINITY };
            (f, df)
        } else {
            let f = fb_zmax - ksoil * (zmax - z);
            if f > 0.0 { (f, ksoil) } else { (0.0, 0.0) }
        }
    };
    let (mut lo, mut hi) = (0.0, rho);
    let mut z = (rho * 0.5).min(zmax.max(rho * 0.5));
    for _ in 0..40 {
        let (f, df) = soil(z);
        let g = kvr * (rho - z) - f;
        if g > 0.0 {
            lo = z;
        } else {
            hi = z;
        }
        let step = g / (kvr + df.min(1e12));
        let mut zn = z + step;
        if !(zn > lo && zn < hi) {
            zn = 0.5 * (lo + hi);
        }
        if (zn - z).abs() < 1e-12 {
            z = zn;
            break;
        }
        z = zn;
    }
    let (_, df) = soil(z);
    (z, df.min(1e12))
}

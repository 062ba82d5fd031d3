//! The one parameter table.
//!
//! Every parameter of the model is defined exactly once below (key = thesis symbol, physical
//! dimension, role, valid range, meaning). The structs the model uses, the file reader and
//! writer, the FMU's resources and the identification code all go through these definitions.
//!
//! Parameters come in three groups:
//! - [`TireParams`]: the tire on its rim, independent of the surface (sidewall springs and
//!   dampers, residual vertical spring, masses, inertias);
//! - [`RigidParams`]: contact on a rigid road (slip stiffnesses, contact lengths, rolling
//!   resistance, the whole-tire stiffnesses the thesis measured on the road);
//! - [`SoilParams`]: contact on a deformable soil (the thesis's soil springs and the soil values
//!   of the contact parameters), with optional [`BekkerParams`] for the plastic soil model.
//!
//! Roles: [`Role::Model`] parameters enter the equations directly; [`Role::Measured`] ones are
//! whole-tire quantities the thesis measured (ktot, kl, cl, …) from which the model derives its
//! internal springs (see `ring_model.md`, "How the thesis's measured stiffnesses map onto the
//! model's springs"); [`Role::Derived`] ones are the thesis's derived figures (σ = kf/kl, kl,soil)
//! that the model does not use but `ringsim identify` checks; [`Role::Rig`] ones are used only
//! by the test rigs (a host supplies its own rim).

use crate::units::Dim;

/// How a parameter is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Enters the model's equations.
    Model,
    /// A whole-tire value the thesis measured; the model derives internal springs from it.
    Measured,
    /// A figure derived by the thesis from others; checked, not used.
    Derived,
    /// Used by the virtual test rigs only.
    Rig,
}

/// Valid range of a parameter (values are always required to be finite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Valid {
    /// Strictly positive.
    Positive,
    /// Zero or positive.
    NonNegative,
    /// Inclusive interval, in SI.
    Between(f64, f64),
    /// Either sign (finite).
    Any,
}

impl Valid {
    /// Whether `v` (SI) is acceptable.
    pub fn accepts(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Valid::Positive => v > 0.0,
                Valid::NonNegative => v >= 0.0,
                Valid::Between(a, b) => v >= a && v <= b,
                Valid::Any => true,
            }
    }

    /// Human-readable statement of the range.
    pub fn describe(self, unit: &str) -> String {
        match self {
            Valid::Positive => "must be > 0".to_string(),
            Valid::NonNegative => "must be >= 0".to_string(),
            Valid::Between(a, b) => format!("must be within [{a}, {b}] {unit}"),
            Valid::Any => "must be finite".to_string(),
        }
    }
}

/// Which section of a parameter file a parameter lives in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// `[tire]`
    Tire,
    /// `[surface.NAME]` with `type = "rigid"`
    Rigid,
    /// `[surface.NAME]` with `type = "soil"`
    Soil,
    /// `[surface.NAME]` with `type = "soil"` and `soil_model = "bekker"`
    Bekker,
}

/// The definition of one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Key in files, FMU resources and JSON (`kbtheta`, `kl_tot_soil`, …).
    pub key: &'static str,
    /// The thesis's symbol.
    pub symbol: &'static str,
    /// Physical dimension (gives the SI unit and accepted spellings).
    pub dim: Dim,
    /// How the model uses it.
    pub role: Role,
    /// Valid range (SI).
    pub valid: Valid,
    /// Default (SI) when the key is optional; `None` means the key is required.
    pub default: Option<f64>,
    /// Section of the file.
    pub scope: Scope,
    /// One-line meaning.
    pub meaning: &'static str,
}

impl ParamSpec {
    /// The SI unit.
    pub fn unit(&self) -> &'static str {
        self.dim.si_unit()
    }
}

macro_rules! param_group {
    (
        $(#[$meta:meta])*
        $name:ident, $scope:ident {
            $( $key:ident : $sym:literal, $dim:ident, $role:ident, $valid:expr, $default:expr, $meaning:literal; )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            $( #[doc = concat!("`", $sym, "`: ", $meaning)] pub $key: f64, )*
        }

        impl $name {
            /// Number of parameters in the group.
            pub const LEN: usize = [$(stringify!($key)),*].len();

            /// The definitions, in field order.
            pub const SPECS: [ParamSpec; Self::LEN] = [
                $( ParamSpec {
                    key: stringify!($key),
                    symbol: $sym,
                    dim: Dim::$dim,
                    role: Role::$role,
                    valid: $valid,
                    default: $default,
                    scope: Scope::$scope,
                    meaning: $meaning,
                }, )*
            ];

            /// Values in field order (SI).
            pub fn to_array(&self) -> [f64; Self::LEN] {
                [$(self.$key),*]
            }

            /// Build from values in field order (SI).
            pub fn from_array(values: [f64; Self::LEN]) -> Self {
                let mut it = values.into_iter();
                // The array has exactly LEN entries, so every `next` yields a value.
                Self { $( $key: it.next().unwrap_or(f64::NAN), )* }
            }

            /// Linear interpolation between two sets: `self + t (other − self)`.
            pub fn lerp(&self, other: &Self, t: f64) -> Self {
                Self { $( $key: self.$key + t * (other.$key - self.$key), )* }
            }
        }
    };
}

use Valid::{Any, Between, NonNegative, Positive};

param_group! {
    /// Tire-on-rim parameters that do not depend on the surface.
    TireParams, Tire {
        r0: "R0", Length, Model, Between(0.1, 3.0), None, "unloaded radius of the tire";
        b: "b", Length, Model, Between(0.01, 3.0), None, "contact width (tread width), used for the soil contact area";
        ma: "ma", Mass, Rig, Positive, None, "rim mass (the rigs' rim; a host supplies its own)";
        mb: "mb", Mass, Model, Positive, None, "belt mass: the tire without its rim";
        mtread: "mtread", Mass, Rig, Positive, None, "mass of the tread band alone (tread drop test)";
        iay: "Iay", Inertia, Rig, Positive, None, "rim spin inertia";
        iax: "Iax", Inertia, Rig, Positive, None, "rim tilt inertia (Iax = Iaz)";
        iby: "Iby", Inertia, Model, Positive, None, "belt spin inertia";
        ibx: "Ibx", Inertia, Model, Positive, None, "belt tilt inertia (Ibx = Ibz)";
        kbx: "kbx", Stiffness, Model, Positive, None, "sidewall longitudinal stiffness, belt to rim";
        kbz: "kbz", Stiffness, Model, Positive, None, "sidewall vertical stiffness, belt to rim";
        cbx: "cbx", Damping, Model, NonNegative, None, "sidewall longitudinal damping";
        cbz: "cbz", Damping, Model, NonNegative, None, "sidewall vertical damping";
        kbtheta: "kbθ", RotStiffness, Model, Positive, None, "sidewall rotational (twist) stiffness about the spin axis";
        cbtheta: "cbθ", RotDamping, Model, NonNegative, None, "sidewall rotational damping";
        kvr: "kvr", Stiffness, Model, Positive, None, "residual vertical stiffness of the tread under the belt";
        cvr: "cvr", Damping, Model, NonNegative, None, "residual vertical damping of the tread";
        kby: "kby", Stiffness, Model, Positive, None, "sidewall lateral stiffness";
        cby: "cby", Damping, Model, NonNegative, None, "sidewall lateral damping";
        kbgamma: "kbγ", RotStiffness, Model, Positive, None, "sidewall tilt stiffness about the x axis";
        cbgamma: "cbγ", RotDamping, Model, NonNegative, None, "sidewall tilt damping";
    }
}

param_group! {
    /// Contact parameters on a rigid road.
    RigidParams, Rigid {
        mu: "μ", Ratio, Model, Between(0.0, 3.0), None, "peak friction coefficient";
        ktot: "ktot", Stiffness, Measured, Positive, None, "whole-tire vertical stiffness (kbz in series with kvr)";
        ctot: "Ctot", Damping, Measured, NonNegative, Some(0.0), "whole-tire vertical damping from the drop test (0: not given)";
        kk: "kk", SlipStiffness, Model, Positive, None, "longitudinal slip stiffness dFx/dκ at κ = 0";
        kcx: "kcx", Stiffness, Model, Positive, None, "longitudinal contact (tread) stiffness; σκ = kk/kcx";
        a: "a", Length, Model, Positive, None, "half contact length";
        fr: "fr", Ratio, Model, Between(0.0, 1.0), None, "rolling resistance coefficient";
        rr: "Rr", Length, Model, Between(0.1, 3.0), None, "effective rolling radius";
        kl: "kl", Stiffness, Measured, Positive, None, "spindle lateral stiffness of the loaded tire";
        cl: "cl", Damping, Measured, NonNegative, None, "spindle lateral damping of the loaded tire";
        kf: "kf", CorneringStiffness, Model, Positive, None, "cornering stiffness dFy/dα at α = 0";
        km: "kM", RotStiffness, Model, NonNegative, None, "aligning stiffness −dMz/dα at α = 0";
        sigma: "σ", Length, Derived, Positive, None, "lateral relaxation length kf/kl";
        kappa_peak: "κpeak", Ratio, Model, Between(0.02, 1.0), Some(0.20), "slip ratio at the peak of Fx on rigid road";
        alpha_peak: "αpeak", Angle, Model, Between(0.02, 1.0), Some(0.20), "slip angle at the peak of Fy on rigid road";
        slide_ratio: "r", Ratio, Model, Between(0.3, 0.999), Some(0.90), "shape of the rising branch: Magic Formula C = 2 − (2/π) asin(r); beyond the peak Fx, Fy stay at μ Fz";
        kgamma: "kγ", CorneringStiffness, Model, NonNegative, Some(0.0), "camber thrust stiffness dFy/dγ";
    }
}

param_group! {
    /// Contact parameters on a deformable soil (the thesis's off-road model).
    SoilParams, Soil {
        mu: "μ", Ratio, Model, Between(0.0, 3.0), None, "tire–soil friction coefficient (upper bound of the soil shear limit)";
        ksoil: "ksoil", Stiffness, Model, Positive, None, "soil vertical spring, in series with kvr";
        csoil: "csoil", Damping, Model, NonNegative, Some(0.0), "soil vertical damper in parallel with ksoil (not in the thesis, whose soil spring is undamped: 0)";
        ktot_soil: "ktot,soil", Stiffness, Measured, Positive, None, "whole-tire vertical stiffness on soil (ksoil, kbz, kvr in series)";
        kk_soil: "kk,soil", SlipStiffness, Model, Positive, None, "longitudinal slip stiffness on soil";
        kcx_soil: "kcx,soil", Stiffness, Model, Positive, None, "longitudinal contact stiffness on soil; σκ = kk,soil/kcx,soil";
        a_soil: "a,soil", Length, Model, Positive, None, "projected half contact length on soil";
        fr_soil: "fr,soil", Ratio, Model, Between(0.0, 1.0), None, "motion resistance coefficient on soil";
        rr_soil: "Rr,soil", Length, Model, Between(0.1, 3.0), None, "effective rolling radius on soil";
        kl_tot_soil: "kl,tot,soil", Stiffness, Measured, Positive, None, "spindle lateral stiffness of the loaded tire on soil";
        kl_soil: "kl,soil", Stiffness, Derived, Positive, None, "equivalent lateral soil spring: 1/kl,soil = 1/kl,tot,soil − 1/kl";
        cl_soil: "cl,soil", Damping, Measured, NonNegative, None, "spindle lateral damping on soil";
        kf_soil: "kf,soil", CorneringStiffness, Model, Positive, None, "cornering stiffness on soil";
        km_soil: "kM,soil", RotStiffness, Model, Any, None, "aligning stiffness on soil −dMz/dα at α = 0; negative when the lateral force acts ahead of the contact centre (the rut's front on soft soil)";
        sigma_soil: "σsoil", Length, Derived, Positive, None, "lateral relaxation length on soil kf,soil/kl,tot,soil";
        cohesion: "c", Pressure, Model, NonNegative, None, "soil cohesion (Janosi–Hanamoto shear limit A c + Fz tan φ)";
        friction_angle: "φ", Angle, Model, Between(0.0, 1.4), None, "soil internal friction angle";
    }
}

param_group! {
    /// Bekker pressure–sinkage law p = (kc/b + kφ) zⁿ, for the plastic soil model.
    BekkerParams, Bekker {
        n: "n", Ratio, Model, Between(0.05, 2.0), None, "Bekker sinkage exponent";
        kc: "kc", BekkerKc, Model, NonNegative, None, "Bekker cohesive modulus";
        kphi: "kφ", BekkerKphi, Model, Positive, None, "Bekker frictional modulus";
    }
}

/// Every parameter definition, all groups.
pub fn all_specs() -> impl Iterator<Item = &'static ParamSpec> {
    TireParams::SPECS
        .iter()
        .chain(RigidParams::SPECS.iter())
        .chain(SoilParams::SPECS.iter())
        .chain(BekkerParams::SPECS.iter())
}

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.80665;

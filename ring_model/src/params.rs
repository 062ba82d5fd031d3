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
//! internal springs (ktot is kbz in series with kvr; kl is the sidewall's lateral and tilt
//! compliances in series with the contact's own spring, which [`crate::model`] derives from kl
//! and cl; Slade 2009, ch. 4); [`Role::Derived`] ones are the thesis's derived figures
//! (σ = kf/kl, kl,soil) that the model does not use but `ringsim identify` checks; [`Role::Rig`]
//! ones are used only by the test rigs (a host supplies its own rim).
//!
//! Each key has a constant on its group, named as the key in upper case, so code can name a key
//! without a string literal (a misspelt constant does not compile, a misspelt string is found
//! only at run time):
//!
//! ```
//! use ring_model::params::{RigidParams, SoilParams, TireParams};
//!
//! assert_eq!(TireParams::KBZ, "kbz");
//! assert_eq!(RigidParams::KTOT, "ktot");
//! assert_eq!(SoilParams::KL_TOT_SOIL, "kl_tot_soil");
//! // the constants are the keys of the group's SPECS, in the same order
//! assert_eq!(TireParams::SPECS[10].key, TireParams::KBZ);
//! // and they work as patterns
//! let fitted = |key: &str| matches!(key, TireParams::KVR | TireParams::KBZ);
//! assert!(fitted("kbz") && !fitted("kby"));
//! ```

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
    /// `[terrain.NAME]` of a soil library (the deformable terrain, [`crate::deformable`])
    Terrain,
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

/// Whether `upper` is `key` in ASCII upper case (checks the key constants' names).
const fn is_upper_case_of(upper: &str, key: &str) -> bool {
    let (u, k) = (upper.as_bytes(), key.as_bytes());
    if u.len() != k.len() {
        return false;
    }
    let mut i = 0;
    while i < u.len() {
        if u[i] != k[i].to_ascii_uppercase() {
            return false;
        }
        i += 1;
    }
    true
}

/// Defines one group: its struct (one `f64` field per key), a `&str` constant per key (the key in
/// upper case: `TireParams::KBZ == "kbz"`), and the group's [`ParamSpec`]s, all from one list of
/// `key / KEY: symbol, dimension, role, valid range, default, meaning;` lines.
macro_rules! param_group {
    (
        $(#[$meta:meta])*
        $name:ident, $scope:ident {
            $( $key:ident / $key_const:ident : $sym:literal, $dim:ident, $role:ident, $valid:expr, $default:expr, $meaning:literal; )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            $( #[doc = concat!("`", $sym, "`: ", $meaning)] pub $key: f64, )*
        }

        impl $name {
            $(
                #[doc = concat!("Key of `", $sym, "` (", $meaning, ") in parameter files, FMU resources and JSON.")]
                pub const $key_const: &'static str = stringify!($key);
            )*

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

        // Each key constant's name is its key in upper case, checked at compile time.
        $( const _: () = assert!(is_upper_case_of(stringify!($key_const), stringify!($key))); )*
    };
}

use Valid::{Any, Between, NonNegative, Positive};

param_group! {
    /// Tire-on-rim parameters that do not depend on the surface.
    TireParams, Tire {
        r0 / R0: "R0", Length, Model, Between(0.1, 3.0), None, "unloaded radius of the tire";
        b / B: "b", Length, Model, Between(0.01, 3.0), None, "contact width (tread width), used for the soil contact area";
        ma / MA: "ma", Mass, Rig, Positive, None, "rim mass (the rigs' rim; a host supplies its own)";
        mb / MB: "mb", Mass, Model, Positive, None, "belt mass: the tire without its rim";
        mtread / MTREAD: "mtread", Mass, Rig, Positive, None, "mass of the tread band alone (tread drop test)";
        iay / IAY: "Iay", Inertia, Rig, Positive, None, "rim spin inertia";
        iax / IAX: "Iax", Inertia, Rig, Positive, None, "rim tilt inertia (Iax = Iaz)";
        iby / IBY: "Iby", Inertia, Model, Positive, None, "belt spin inertia";
        ibx / IBX: "Ibx", Inertia, Model, Positive, None, "belt tilt inertia (Ibx = Ibz)";
        kbx / KBX: "kbx", Stiffness, Model, Positive, None, "sidewall longitudinal stiffness, belt to rim";
        kbz / KBZ: "kbz", Stiffness, Model, Positive, None, "sidewall vertical stiffness, belt to rim";
        cbx / CBX: "cbx", Damping, Model, NonNegative, None, "sidewall longitudinal damping";
        cbz / CBZ: "cbz", Damping, Model, NonNegative, None, "sidewall vertical damping";
        kbtheta / KBTHETA: "kbθ", RotStiffness, Model, Positive, None, "sidewall rotational (twist) stiffness about the spin axis";
        cbtheta / CBTHETA: "cbθ", RotDamping, Model, NonNegative, None, "sidewall rotational damping";
        kvr / KVR: "kvr", Stiffness, Model, Positive, None, "residual vertical stiffness of the tread under the belt";
        cvr / CVR: "cvr", Damping, Model, NonNegative, None, "residual vertical damping of the tread";
        kby / KBY: "kby", Stiffness, Model, Positive, None, "sidewall lateral stiffness";
        cby / CBY: "cby", Damping, Model, NonNegative, None, "sidewall lateral damping";
        kbgamma / KBGAMMA: "kbγ", RotStiffness, Model, Positive, None, "sidewall tilt stiffness about the x axis";
        cbgamma / CBGAMMA: "cbγ", RotDamping, Model, NonNegative, None, "sidewall tilt damping";
    }
}

param_group! {
    /// Contact parameters on a rigid road.
    RigidParams, Rigid {
        mu / MU: "μ", Ratio, Model, Between(0.0, 3.0), None, "peak friction coefficient";
        ktot / KTOT: "ktot", Stiffness, Measured, Positive, None, "whole-tire vertical stiffness (kbz in series with kvr)";
        ctot / CTOT: "Ctot", Damping, Measured, NonNegative, Some(0.0), "whole-tire vertical damping from the drop test (0: not given)";
        kk / KK: "kk", SlipStiffness, Model, Positive, None, "longitudinal slip stiffness dFx/dκ at κ = 0";
        kcx / KCX: "kcx", Stiffness, Model, Positive, None, "longitudinal contact (tread) stiffness; σκ = kk/kcx";
        a / A: "a", Length, Model, Positive, None, "half contact length";
        fr / FR: "fr", Ratio, Model, Between(0.0, 1.0), None, "rolling resistance coefficient";
        rr / RR: "Rr", Length, Model, Between(0.1, 3.0), None, "effective rolling radius";
        kl / KL: "kl", Stiffness, Measured, Positive, None, "spindle lateral stiffness of the loaded tire";
        cl / CL: "cl", Damping, Measured, NonNegative, None, "spindle lateral damping of the loaded tire";
        kf / KF: "kf", CorneringStiffness, Model, Positive, None, "cornering stiffness dFy/dα at α = 0";
        km / KM: "kM", RotStiffness, Model, NonNegative, None, "aligning stiffness −dMz/dα at α = 0";
        sigma / SIGMA: "σ", Length, Derived, Positive, None, "lateral relaxation length kf/kl";
        kappa_peak / KAPPA_PEAK: "κpeak", Ratio, Model, Between(0.02, 1.0), Some(0.20), "slip ratio at the peak of Fx on rigid road";
        alpha_peak / ALPHA_PEAK: "αpeak", Angle, Model, Between(0.02, 1.0), Some(0.20), "slip angle at the peak of Fy on rigid road";
        slide_ratio / SLIDE_RATIO: "r", Ratio, Model, Between(0.3, 0.999), Some(0.90), "shape of the rising branch: Magic Formula C = 2 − (2/π) asin(r); beyond the peak Fx, Fy stay at μ Fz";
        kgamma / KGAMMA: "kγ", CorneringStiffness, Model, NonNegative, Some(0.0), "camber thrust stiffness dFy/dγ";
    }
}

param_group! {
    /// Contact parameters on a deformable soil (the thesis's off-road model).
    SoilParams, Soil {
        mu / MU: "μ", Ratio, Model, Between(0.0, 3.0), None, "tire–soil friction coefficient (upper bound of the soil shear limit)";
        ksoil / KSOIL: "ksoil", Stiffness, Model, Positive, None, "soil vertical spring, in series with kvr";
        csoil / CSOIL: "csoil", Damping, Model, NonNegative, Some(0.0), "soil vertical damper in parallel with ksoil (not in the thesis, whose soil spring is undamped: 0)";
        ktot_soil / KTOT_SOIL: "ktot,soil", Stiffness, Measured, Positive, None, "whole-tire vertical stiffness on soil (ksoil, kbz, kvr in series)";
        kk_soil / KK_SOIL: "kk,soil", SlipStiffness, Model, Positive, None, "longitudinal slip stiffness on soil";
        kcx_soil / KCX_SOIL: "kcx,soil", Stiffness, Model, Positive, None, "longitudinal contact stiffness on soil; σκ = kk,soil/kcx,soil";
        a_soil / A_SOIL: "a,soil", Length, Model, Positive, None, "projected half contact length on soil";
        fr_soil / FR_SOIL: "fr,soil", Ratio, Model, Between(0.0, 1.0), None, "motion resistance coefficient on soil";
        rr_soil / RR_SOIL: "Rr,soil", Length, Model, Between(0.1, 3.0), None, "effective rolling radius on soil";
        kl_tot_soil / KL_TOT_SOIL: "kl,tot,soil", Stiffness, Measured, Positive, None, "spindle lateral stiffness of the loaded tire on soil";
        kl_soil / KL_SOIL: "kl,soil", Stiffness, Derived, Positive, None, "equivalent lateral soil spring: 1/kl,soil = 1/kl,tot,soil − 1/kl";
        cl_soil / CL_SOIL: "cl,soil", Damping, Measured, NonNegative, None, "spindle lateral damping on soil";
        kf_soil / KF_SOIL: "kf,soil", CorneringStiffness, Model, Positive, None, "cornering stiffness on soil";
        km_soil / KM_SOIL: "kM,soil", RotStiffness, Model, Any, None, "aligning stiffness on soil −dMz/dα at α = 0; negative when the lateral force acts ahead of the contact centre (the rut's front on soft soil)";
        sigma_soil / SIGMA_SOIL: "σsoil", Length, Derived, Positive, None, "lateral relaxation length on soil kf,soil/kl,tot,soil";
        cohesion / COHESION: "c", Pressure, Model, NonNegative, None, "soil cohesion (Janosi–Hanamoto shear limit A c + Fz tan φ)";
        friction_angle / FRICTION_ANGLE: "φ", Angle, Model, Between(0.0, 1.4), None, "soil internal friction angle";
    }
}

param_group! {
    /// Bekker pressure–sinkage law p = (kc/b + kφ) zⁿ, for the plastic soil model.
    BekkerParams, Bekker {
        n / N: "n", Ratio, Model, Between(0.05, 2.0), None, "Bekker sinkage exponent";
        kc / KC: "kc", BekkerKc, Model, NonNegative, None, "Bekker cohesive modulus";
        kphi / KPHI: "kφ", BekkerKphi, Model, Positive, None, "Bekker frictional modulus";
    }
}

param_group! {
    /// What the deformable terrain ([`crate::deformable`]) needs beyond Bekker's n, kc, kφ and
    /// the Mohr–Coulomb c, φ: the Janosi–Hanamoto shear deformation modulus and Wong's
    /// unloading–reloading stiffness `k_u = k0 + Au z_u` (z_u the sinkage where unloading began).
    TerrainParams, Terrain {
        shear_k / SHEAR_K: "K", Length, Model, Between(1e-4, 1.0), None, "Janosi–Hanamoto shear deformation modulus: τ = τmax (1 − exp(−j/K))";
        k0 / K0: "k0", PressurePerLength, Model, NonNegative, None, "unloading–reloading stiffness at zero sinkage (Wong: k_u = k0 + Au z_u)";
        au / AU: "Au", PressurePerArea, Model, NonNegative, None, "growth of the unloading–reloading stiffness with the sinkage where unloading began";
    }
}

/// Every parameter definition, all groups.
pub fn all_specs() -> impl Iterator<Item = &'static ParamSpec> {
    TireParams::SPECS
        .iter()
        .chain(RigidParams::SPECS.iter())
        .chain(SoilParams::SPECS.iter())
        .chain(BekkerParams::SPECS.iter())
        .chain(TerrainParams::SPECS.iter())
}

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.80665;

//! Parameter files: reading, validating, writing, built-in sets and interpolation over load and
//! inflation pressure.
//!
//! Format (TOML, documented in the README):
//!
//! ```toml
//! [set]
//! name = "rhd_315_80r22_5_corrected"
//! tire = "Goodyear RHD 315/80R22.5"
//! description = "…"
//! loads = { value = [18.911], unit = "kN" }   # static loads the table columns refer to
//! [set.provenance]                             # free-form strings
//! source = "Slade (2009), Tables 5.4–6.6"
//!
//! [tire]                                       # TireParams
//! kbz = { value = 802.18, unit = "kN/m" }      # a scalar applies at every load,
//! kvr = { value = [16910], unit = "kN/m" }     # an array gives one value per load
//! …
//! ```
//!
//! A set may also tabulate over inflation pressure: `[set] pressures` beside `loads`, and a
//! value is then a scalar (every node), an array of one value per load (the same at every
//! pressure) or an array of one row per pressure, each row an array of one value per load:
//!
//! ```toml
//! [set]
//! loads = { value = [10.0, 18.911, 30.0], unit = "kN" }
//! pressures = { value = [482.6, 586.1], unit = "kPa" }
//! nominal_pressure = { value = 586.1, unit = "kPa" }   # what the set is used at by default
//! [tire]
//! kvr = { value = [[14100, 15300, 16900], [15800, 16900, 18500]], unit = "kN/m" }
//! cvr = { value = [0.2, 0.25, 0.3], unit = "kN s/m" }  # per load, at every pressure
//!
//! [surface.rigid_road]
//! type = "rigid"                               # RigidParams
//! …
//! [surface.dense_sand]
//! type = "soil"                                # SoilParams
//! soil_model = "linear"                        # or "bekker" (then n, kc, kphi are required)
//! …
//! ```
//!
//! Every key is checked against the one parameter table ([`crate::params`]): an unknown key, a
//! missing key, a wrong type, a unit that does not fit, NaN/inf, or a value outside the valid
//! range is an error naming the file, the section, the key and the value.

use crate::params::{BekkerParams, ParamSpec, RigidParams, SoilParams, TireParams};
use crate::units::Dim;
use std::fmt::Write as _;
use std::path::Path;

/// Errors of reading or resolving a parameter set.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ParamError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// File.
        file: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Not valid TOML.
    #[error("{file}: not valid TOML: {message}")]
    Syntax {
        /// File.
        file: String,
        /// Parser message.
        message: String,
    },
    /// A key the table does not know.
    #[error("{file}: [{section}] unknown key `{key}`{hint}")]
    UnknownKey {
        /// File.
        file: String,
        /// Section.
        section: String,
        /// Key.
        key: String,
        /// Suggestion.
        hint: String,
    },
    /// A required key is absent.
    #[error("{file}: [{section}] missing key `{key}` ({meaning}, unit {unit})")]
    MissingKey {
        /// File.
        file: String,
        /// Section.
        section: String,
        /// Key.
        key: String,
        /// Meaning.
        meaning: String,
        /// SI unit.
        unit: String,
    },
    /// A value of the wrong kind.
    #[error("{file}: [{section}] `{key}` = {found}: {expected}")]
    WrongType {
        /// File.
        file: String,
        /// Section.
        section: String,
        /// Key.
        key: String,
        /// What was found.
        found: String,
        /// What was expected.
        expected: String,
    },
    /// A value that fails its range (includes NaN and inf); boxed, it is the largest variant.
    #[error(transparent)]
    OutOfRange(Box<OutOfRange>),
    /// An inflation pressure the set cannot be used at, or sets that cannot be stacked over
    /// pressure.
    #[error("parameter set `{set}`: inflation pressure {:.1} kPa: {rule}", .pressure / 1e3)]
    Pressure {
        /// The set's name.
        set: String,
        /// The pressure asked for, Pa.
        pressure: f64,
        /// Why it is refused.
        rule: String,
    },
    /// A set or surface name that does not exist.
    #[error("unknown {what} `{name}`; available: {available}")]
    UnknownName {
        /// "parameter set" or "surface".
        what: &'static str,
        /// The name asked for.
        name: String,
        /// Names that exist.
        available: String,
    },
}

/// A value that fails its range (includes NaN and inf): where it is and the rule it breaks.
#[derive(Debug, thiserror::Error)]
#[error("{file}: [{section}] `{key}` = {value} {unit}: {rule}")]
pub struct OutOfRange {
    /// File.
    pub file: String,
    /// Section.
    pub section: String,
    /// Key.
    pub key: String,
    /// Value as written.
    pub value: String,
    /// Unit as written.
    pub unit: String,
    /// The rule it breaks.
    pub rule: String,
}

/// Which soil law a soil surface uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SoilModel {
    /// The thesis's linear soil spring ksoil in series with the tread.
    Linear,
    /// Plastic Bekker loading with elastic (ksoil) unloading and reloading.
    Bekker,
}

/// The per-load tables of one surface.
#[derive(Debug, Clone, PartialEq)]
pub enum SurfaceTable {
    /// Rigid road.
    Rigid(Vec<RigidParams>),
    /// Soil.
    Soil {
        /// Soil contact parameters, one per load.
        params: Vec<SoilParams>,
        /// Soil law.
        model: SoilModel,
        /// Bekker constants, one per load, when `model` is Bekker.
        bekker: Option<Vec<BekkerParams>>,
    },
}

impl SurfaceTable {
    /// The table of the nodes in `range`.
    fn nodes(&self, range: std::ops::Range<usize>) -> Self {
        match self {
            Self::Rigid(v) => Self::Rigid(v[range].to_vec()),
            Self::Soil { params, model, bekker } => Self::Soil {
                params: params[range.clone()].to_vec(),
                model: *model,
                bekker: bekker.as_ref().map(|b| b[range].to_vec()),
            },
        }
    }

    /// Each entry moved the fraction `t` toward `other`'s (a table of the same kind and length).
    fn lerp_with(&mut self, other: &Self, t: f64) {
        fn mix<T: Copy>(a: &mut [T], b: &[T], f: impl Fn(&T, &T) -> T) {
            for (x, y) in a.iter_mut().zip(b) {
                *x = f(x, y);
            }
        }
        match (self, other) {
            (Self::Rigid(a), Self::Rigid(b)) => mix(a, b, |x, y| x.lerp(y, t)),
            (
                Self::Soil { params, bekker, .. },
                Self::Soil {
                    params: p2, bekker: b2, ..
                },
            ) => {
                mix(params, p2, |x, y| x.lerp(y, t));
                if let (Some(a), Some(b)) = (bekker, b2) {
                    mix(a, b, |x, y| x.lerp(y, t));
                }
            }
            _ => {}
        }
    }

    /// Appends another table's entries; it must be of the same kind and soil law.
    fn append(&mut self, other: &Self) -> Result<(), String> {
        match (self, other) {
            (Self::Rigid(a), Self::Rigid(b)) => a.extend_from_slice(b),
            (
                Self::Soil { params, model, bekker },
                Self::Soil {
                    params: p2,
                    model: m2,
                    bekker: b2,
                },
            ) if model == m2 && bekker.is_some() == b2.is_some() => {
                params.extend_from_slice(p2);
                if let (Some(a), Some(b)) = (bekker, b2) {
                    a.extend_from_slice(b);
                }
            }
            _ => return Err("a surface of another kind or soil law".into()),
        }
        Ok(())
    }

    /// The entries as value arrays, one per node.
    fn columns(&self) -> Vec<(&'static [ParamSpec], Vec<Vec<f64>>)> {
        fn cols<const N: usize, T>(v: &[T], f: impl Fn(&T) -> [f64; N]) -> Vec<Vec<f64>> {
            v.iter().map(|p| f(p).to_vec()).collect()
        }
        match self {
            Self::Rigid(v) => vec![(&RigidParams::SPECS[..], cols(v, RigidParams::to_array))],
            Self::Soil { params, bekker, .. } => {
                let mut out = vec![(&SoilParams::SPECS[..], cols(params, SoilParams::to_array))];
                if let Some(b) = bekker {
                    out.push((&BekkerParams::SPECS[..], cols(b, BekkerParams::to_array)));
                }
                out
            }
        }
    }
}

/// One named surface of a set.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// Name (`rigid_road`, `dense_sand`, …).
    pub name: String,
    /// Tables.
    pub table: SurfaceTable,
}

/// A parameter set: tire and surfaces, as tables over static vertical load and, optionally,
/// inflation pressure.
///
/// Every table (`tire`, each surface's) holds one entry per node of the grid `loads` ×
/// `pressures`, pressure-major: the entry of load `i` at pressure `k` is at
/// `k * loads.len() + i` ([`ParamSet::node`]). A set without a pressure dimension has one entry
/// per load.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSet {
    /// Set name.
    pub name: String,
    /// Tire description.
    pub tire_name: String,
    /// Description.
    pub description: String,
    /// Free-form provenance entries, in file order.
    pub provenance: Vec<(String, String)>,
    /// Static loads the tables refer to, N, strictly ascending.
    pub loads: Vec<f64>,
    /// Inflation pressures the tables refer to, Pa, strictly ascending; empty when the set is
    /// tabulated at one (unstated) pressure.
    pub pressures: Vec<f64>,
    /// The pressure the set is used at when none is asked for, Pa (one of the table's range;
    /// `None` when `pressures` is empty).
    pub nominal_pressure: Option<f64>,
    /// Tire parameters, one per node.
    pub tire: Vec<TireParams>,
    /// Surfaces.
    pub surfaces: Vec<Surface>,
    /// Where the set came from (file path or `built-in NAME`), for messages.
    pub origin: String,
}

/// Surface contact parameters at one load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SurfaceParams {
    /// Rigid road.
    Rigid(RigidParams),
    /// Soil, its law and (for Bekker) the Bekker constants.
    Soil(SoilParams, SoilModel, Option<BekkerParams>),
}

/// A set resolved at one static load on one surface: what the model is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// Tire parameters.
    pub tire: TireParams,
    /// Surface parameters.
    pub surface: SurfaceParams,
    /// Surface name.
    pub surface_name: String,
    /// Static load the set was interpolated at (clamped to the table), N.
    pub load: f64,
    /// The static load the user asked for, N.
    pub requested_load: f64,
    /// Inflation pressure the set was interpolated at (clamped to the table), Pa; `None` for a
    /// set without a pressure dimension.
    pub pressure: Option<f64>,
}

/// Built-in sets: (name, file name, TOML text). The first one is the default.
pub const BUILTIN: &[(&str, &str, &str)] = &[
    (
        "rhd_315_80r22_5_corrected",
        "rhd_315_80r22_5_corrected.toml",
        include_str!("../../param_sets/rhd_315_80r22_5_corrected.toml"),
    ),
    (
        "rhd_315_80r22_5_thesis",
        "rhd_315_80r22_5_thesis.toml",
        include_str!("../../param_sets/rhd_315_80r22_5_thesis.toml"),
    ),
    (
        "rhd_315_80r22_5_fe",
        "rhd_315_80r22_5_fe.toml",
        include_str!("../../param_sets/rhd_315_80r22_5_fe.toml"),
    ),
    (
        "rhd_315_80r22_5_fe_thesis_method",
        "rhd_315_80r22_5_fe_thesis_method.toml",
        include_str!("../../param_sets/rhd_315_80r22_5_fe_thesis_method.toml"),
    ),
];

/// Name of the default set (embedded, used when no file is given).
pub const DEFAULT_SET: &str = BUILTIN[0].0;

impl ParamSet {
    /// The default set (the corrected thesis set), embedded in the binary.
    pub fn default_set() -> Self {
        // The embedded files are checked by the test suite, so parsing cannot fail at run time;
        // if it ever did, the error would name the embedded file.
        Self::builtin(DEFAULT_SET).unwrap_or_else(|e| panic!("embedded default parameter set is invalid: {e}"))
    }

    /// A built-in set by name.
    pub fn builtin(name: &str) -> Result<Self, ParamError> {
        let (n, _, text) = BUILTIN
            .iter()
            .find(|(n, _, _)| *n == name)
            .ok_or_else(|| ParamError::UnknownName {
                what: "parameter set",
                name: name.to_string(),
                available: BUILTIN.iter().map(|b| b.0).collect::<Vec<_>>().join(", "),
            })?;
        Self::from_toml_str(text, &format!("built-in {n}"))
    }

    /// A file path if it exists, otherwise a built-in set name.
    ///
    /// ```
    /// use ring_model::ParamSet;
    ///
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../param_sets/rhd_315_80r22_5_thesis.toml");
    /// let set = ParamSet::load(path)?;
    /// // the tables at one static load on one surface, interpolated between the set's loads
    /// let r = set.resolve("rigid_road", 18_911.0)?;
    /// println!("{}: kvr = {:.0} kN/m, kbz = {:.0} kN/m", set.name, r.tire.kvr / 1e3, r.tire.kbz / 1e3);
    /// assert_eq!(set.name, "rhd_315_80r22_5_thesis");
    /// // the same set is built in under its name
    /// assert_eq!(ParamSet::load("rhd_315_80r22_5_thesis")?.tire, set.tire);
    /// # Ok::<(), ring_model::ParamError>(())
    /// ```
    pub fn load(name_or_path: &str) -> Result<Self, ParamError> {
        let p = Path::new(name_or_path);
        if p.is_file() {
            return Self::from_file(p);
        }
        if BUILTIN.iter().any(|b| b.0 == name_or_path) {
            return Self::builtin(name_or_path);
        }
        if name_or_path.ends_with(".toml") || name_or_path.contains('/') {
            return Err(ParamError::Io {
                file: name_or_path.to_string(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            });
        }
        Err(ParamError::UnknownName {
            what: "parameter set",
            name: name_or_path.to_string(),
            available: BUILTIN.iter().map(|b| b.0).collect::<Vec<_>>().join(", ") + " (or a path to a .toml file)",
        })
    }

    /// Read a file.
    pub fn from_file(path: &Path) -> Result<Self, ParamError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ParamError::Io {
            file: file.clone(),
            source,
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Parse TOML text; `origin` names the source in error messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ParamError> {
        let root: toml::Table = text.parse().map_err(|e: toml::de::Error| ParamError::Syntax {
            file: origin.to_string(),
            message: e.to_string().trim().replace('\n', " "),
        })?;
        Parser { file: origin }.set(&root)
    }

    /// Names of the surfaces.
    pub fn surface_names(&self) -> Vec<&str> {
        self.surfaces.iter().map(|s| s.name.as_str()).collect()
    }

    /// The surface called `name`.
    pub fn surface(&self, name: &str) -> Result<&Surface, ParamError> {
        self.surfaces
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| ParamError::UnknownName {
                what: "surface",
                name: name.to_string(),
                available: self.surface_names().join(", "),
            })
    }

    /// Nominal load: the load of the middle table column (the only one for single-load sets).
    pub fn nominal_load(&self) -> f64 {
        self.loads[self.loads.len() / 2]
    }

    /// Interpolate the tables linearly in static load (clamped to the table's range), at the
    /// nominal pressure for a set tabulated over pressure.
    pub fn resolve(&self, surface: &str, load: f64) -> Result<Resolved, ParamError> {
        self.resolve_at(surface, load, None)
    }

    /// Interpolate the tables bilinearly in static load and inflation pressure, each clamped to
    /// the table's range (`pressure` `None`: the nominal one). With loads $F_i \le F \le F_j$,
    /// $t = (F - F_i)/(F_j - F_i)$, and pressures $p_k \le p \le p_l$,
    /// $u = (p - p_k)/(p_l - p_k)$, every parameter is
    /// $$P(F, p) = (1-u)\,[(1-t) P_{ik} + t P_{jk}] + u\,[(1-t) P_{il} + t P_{jl}].$$
    /// It is [`ParamSet::at_pressure`] resolved in load: the same numbers in the same order.
    /// Clamping keeps the model defined anywhere; [`ParamSet::check_pressure`] is what a user
    /// interface calls to refuse a pressure outside the table. A pressure given to a set without
    /// a pressure dimension is ignored here and refused by `check_pressure`.
    pub fn resolve_at(&self, surface: &str, load: f64, pressure: Option<f64>) -> Result<Resolved, ParamError> {
        let Some(nominal) = self.nominal_pressure else {
            return self.resolve_in_load(surface, load);
        };
        let (_, _, _, used) = bracket(&self.pressures, pressure.unwrap_or(nominal));
        let mut r = self.at_pressure(Some(used)).resolve_in_load(surface, load)?;
        r.pressure = Some(used);
        Ok(r)
    }

    /// Linear interpolation in load of a set without a pressure dimension.
    fn resolve_in_load(&self, surface: &str, load: f64) -> Result<Resolved, ParamError> {
        let s = self.surface(surface)?;
        let (i, j, t, clamped) = bracket(&self.loads, load);
        let tire = self.tire[i].lerp(&self.tire[j], t);
        let surface_params = match &s.table {
            SurfaceTable::Rigid(v) => SurfaceParams::Rigid(v[i].lerp(&v[j], t)),
            SurfaceTable::Soil { params, model, bekker } => SurfaceParams::Soil(
                params[i].lerp(&params[j], t),
                *model,
                bekker.as_ref().map(|b| b[i].lerp(&b[j], t)),
            ),
        };
        Ok(Resolved {
            tire,
            surface: surface_params,
            surface_name: s.name.clone(),
            load: clamped,
            requested_load: load,
            pressure: None,
        })
    }

    /// The index of the node at load index `load` and pressure index `pressure` in every table.
    pub fn node(&self, load: usize, pressure: usize) -> usize {
        pressure * self.loads.len() + load
    }

    /// Refuses an inflation pressure the set cannot be used at: one outside its table's range, or
    /// any pressure for a set that is not tabulated over pressure. Returns the pressure, Pa.
    pub fn check_pressure(&self, pressure: f64) -> Result<f64, ParamError> {
        let error = |rule: String| ParamError::Pressure {
            set: self.name.clone(),
            pressure,
            rule,
        };
        let (Some(lo), Some(hi)) = (self.pressures.first(), self.pressures.last()) else {
            return Err(error(
                "the set is tabulated at one pressure (no `pressures` in [set]): use a set tabulated over inflation pressure".into(),
            ));
        };
        if !(pressure.is_finite() && pressure >= lo * (1.0 - 1e-9) && pressure <= hi * (1.0 + 1e-9)) {
            return Err(error(format!(
                "outside the set's table, {:.1}–{:.1} kPa (the model does not extrapolate in pressure)",
                lo / 1e3,
                hi / 1e3
            )));
        }
        Ok(pressure)
    }

    /// The set at one inflation pressure (`None`: the nominal one), clamped to the table like
    /// [`ParamSet::resolve_at`]: a set without a pressure dimension whose tables are interpolated
    /// linearly in pressure at each load. Resolving it at a load gives the bilinear value of
    /// `resolve_at` (interpolating in pressure, then in load, is the same product of two
    /// linear interpolations). Its name gets the pressure (`<name>_<kPa>kPa`) and its provenance
    /// an `inflation_pressure` entry. A set without a pressure dimension is returned as it is.
    pub fn at_pressure(&self, pressure: Option<f64>) -> Self {
        let Some(nominal) = self.nominal_pressure else {
            return self.clone();
        };
        let (k, l, u, p) = bracket(&self.pressures, pressure.unwrap_or(nominal));
        let n = self.loads.len();
        let mut out = self.nodes(k * n..(k + 1) * n);
        let upper = self.nodes(l * n..(l + 1) * n);
        for (a, b) in out.tire.iter_mut().zip(&upper.tire) {
            *a = a.lerp(b, u);
        }
        for (s, b) in out.surfaces.iter_mut().zip(&upper.surfaces) {
            s.table.lerp_with(&b.table, u);
        }
        out.name = format!("{}_{}kPa", self.name, fmt_num(p / 1e3));
        out.provenance
            .push(("inflation_pressure".into(), format!("{} kPa", fmt_num(p / 1e3))));
        out
    }

    /// The set at the inflation pressure a user asked for (`None`: the nominal one): a given
    /// pressure is first checked ([`ParamSet::check_pressure`]: refused outside the table, or for a
    /// set at one pressure), then [`ParamSet::at_pressure`]. What ringsim, the FMUs and ringtire
    /// build their models from.
    pub fn for_pressure(&self, pressure: Option<f64>) -> Result<Self, ParamError> {
        if let Some(p) = pressure {
            self.check_pressure(p)?;
        }
        Ok(self.at_pressure(pressure))
    }

    /// The set at interior pressure node `k` as its two neighbouring nodes alone give it (the
    /// two stacked, then [`ParamSet::at_pressure`] at node `k`'s pressure): what the table's
    /// interpolation makes of a pressure between two nodes, to compare with the node itself.
    /// Refused for a `k` without a node on either side.
    pub fn between_neighbours(&self, k: usize) -> Result<Self, ParamError> {
        let p = &self.pressures;
        if k == 0 || k + 1 >= p.len() {
            return Err(ParamError::Pressure {
                set: self.name.clone(),
                pressure: p.get(k).copied().unwrap_or(f64::NAN),
                rule: format!("node {k} is not an interior node of the {} pressures", p.len()),
            });
        }
        let outer = [
            (p[k - 1], self.at_pressure(Some(p[k - 1]))),
            (p[k + 1], self.at_pressure(Some(p[k + 1]))),
        ];
        Ok(Self::stack_pressures(&self.name, &outer, p[k - 1])?.at_pressure(Some(p[k])))
    }

    /// The tables of the nodes in `range`, as a set without a pressure dimension.
    fn nodes(&self, range: std::ops::Range<usize>) -> Self {
        let mut out = self.clone();
        out.pressures.clear();
        out.nominal_pressure = None;
        out.tire = self.tire[range.clone()].to_vec();
        for s in &mut out.surfaces {
            s.table = s.table.nodes(range.clone());
        }
        out
    }

    /// One set over load and pressure from sets at one pressure each (`(pressure in Pa, set)`,
    /// any order): the same loads, surfaces and soil laws in each; the tables stacked by
    /// ascending pressure. Name, tire, description and provenance are the caller's.
    pub fn stack_pressures(name: &str, slices: &[(f64, ParamSet)], nominal_pressure: f64) -> Result<Self, ParamError> {
        let mut order: Vec<&(f64, ParamSet)> = slices.iter().collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let refuse = |pressure: f64, rule: String| ParamError::Pressure {
            set: name.to_string(),
            pressure,
            rule,
        };
        let Some((_, first)) = order.first().copied() else {
            return Err(refuse(nominal_pressure, "no set to stack".into()));
        };
        if order.windows(2).any(|w| w[1].0 <= w[0].0) || order.iter().any(|(p, _)| !(p.is_finite() && *p > 0.0)) {
            return Err(refuse(
                nominal_pressure,
                "the pressures must be positive and distinct".into(),
            ));
        }
        let pressures: Vec<f64> = order.iter().map(|(p, _)| *p).collect();
        if !(nominal_pressure >= pressures[0] && nominal_pressure <= pressures[pressures.len() - 1]) {
            return Err(refuse(
                nominal_pressure,
                "the nominal pressure must lie in the table".into(),
            ));
        }
        let mut out = first.clone();
        out.name = name.to_string();
        out.tire.clear();
        for s in &mut out.surfaces {
            s.table = s.table.nodes(0..0);
        }
        for (p, set) in &order {
            if !set.pressures.is_empty() {
                return Err(refuse(*p, format!("{} is already tabulated over pressure", set.origin)));
            }
            if set.loads != first.loads || set.surface_names() != first.surface_names() {
                return Err(refuse(
                    *p,
                    format!("{} has other loads or surfaces than {}", set.origin, first.origin),
                ));
            }
            out.tire.extend_from_slice(&set.tire);
            for (dst, src) in out.surfaces.iter_mut().zip(&set.surfaces) {
                dst.table
                    .append(&src.table)
                    .map_err(|rule| refuse(*p, format!("{}: {rule}", set.origin)))?;
            }
        }
        out.pressures = pressures;
        out.nominal_pressure = Some(nominal_pressure);
        Ok(out)
    }

    /// Write the set as TOML in the documented format (values in the display units of the
    /// thesis, kN etc., with the unit next to every number).
    pub fn to_toml_string(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# Rigid ring tire parameter set. Format: see README.md, \"Parameter files\"."
        );
        let _ = writeln!(out, "[set]");
        let _ = writeln!(out, "name = {}", toml_str(&self.name));
        let _ = writeln!(out, "tire = {}", toml_str(&self.tire_name));
        let _ = writeln!(out, "description = {}", toml_str(&self.description));
        let loads: Vec<String> = self.loads.iter().map(|l| fmt_num(l / 1e3)).collect();
        let _ = writeln!(out, "loads = {{ value = [{}], unit = \"kN\" }}", loads.join(", "));
        if let Some(nominal) = self.nominal_pressure {
            let kpa: Vec<String> = self.pressures.iter().map(|p| fmt_num(p / 1e3)).collect();
            let _ = writeln!(out, "pressures = {{ value = [{}], unit = \"kPa\" }}", kpa.join(", "));
            let _ = writeln!(
                out,
                "nominal_pressure = {{ value = {}, unit = \"kPa\" }}",
                fmt_num(nominal / 1e3)
            );
        }
        if !self.provenance.is_empty() {
            let _ = writeln!(out, "\n[set.provenance]");
            for (k, v) in &self.provenance {
                let _ = writeln!(out, "{} = {}", bare_key(k), toml_str(v));
            }
        }
        let _ = writeln!(out, "\n[tire]");
        let n_loads = self.loads.len();
        write_group(
            &mut out,
            &TireParams::SPECS,
            &self.tire.iter().map(|p| p.to_array().to_vec()).collect::<Vec<_>>(),
            n_loads,
        );
        for s in &self.surfaces {
            let _ = writeln!(out, "\n[surface.{}]", bare_key(&s.name));
            match &s.table {
                SurfaceTable::Rigid(_) => {
                    let _ = writeln!(out, "type = \"rigid\"");
                }
                SurfaceTable::Soil { model, .. } => {
                    let _ = writeln!(out, "type = \"soil\"");
                    let m = match model {
                        SoilModel::Linear => "linear",
                        SoilModel::Bekker => "bekker",
                    };
                    let _ = writeln!(out, "soil_model = \"{m}\"");
                }
            }
            for (specs, columns) in s.table.columns() {
                write_group(&mut out, specs, &columns, n_loads);
            }
        }
        out
    }
}

/// Parameter values per load: one list of (key, SI value) per static load of the set.
pub type Columns = Vec<Vec<(String, f64)>>;

/// Builds a set from key → value maps (SI), through the same validation as a file: what the FE
/// pipeline writes. Every group's required keys must be present; unknown keys are errors.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SetBuilder {
    /// Set name.
    pub name: String,
    /// Tire description.
    pub tire_name: String,
    /// Description.
    pub description: String,
    /// Provenance entries.
    pub provenance: Vec<(String, String)>,
    /// Static loads, N, ascending.
    pub loads: Vec<f64>,
    /// Tire parameters per load.
    pub tire: Columns,
    /// Surfaces: name, soil (`Some(model)`) or rigid (`None`), parameters per load.
    pub surfaces: Vec<(String, Option<SoilModel>, Columns)>,
}

impl SetBuilder {
    /// The set, validated; `origin` names it in errors.
    pub fn build(&self, origin: &str) -> Result<ParamSet, ParamError> {
        Self::from_toml(&self.to_toml(), origin)
    }

    fn from_toml(text: &str, origin: &str) -> Result<ParamSet, ParamError> {
        ParamSet::from_toml_str(text, origin)
    }

    /// The TOML text of the set (SI units written next to every value).
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "[set]\nname = {}\ntire = {}\ndescription = {}",
            toml_str(&self.name),
            toml_str(&self.tire_name),
            toml_str(&self.description)
        );
        let _ = writeln!(
            out,
            "loads = {{ value = [{}], unit = \"N\" }}",
            self.loads.iter().map(|l| fmt_num(*l)).collect::<Vec<_>>().join(", ")
        );
        if !self.provenance.is_empty() {
            let _ = writeln!(out, "[set.provenance]");
            for (k, v) in &self.provenance {
                let _ = writeln!(out, "{} = {}", bare_key(k), toml_str(v));
            }
        }
        let group = |out: &mut String, cols: &[Vec<(String, f64)>]| {
            let mut keys: Vec<&str> = Vec::new();
            for c in cols {
                for (k, _) in c {
                    if !keys.contains(&k.as_str()) {
                        keys.push(k);
                    }
                }
            }
            for k in keys {
                let unit = crate::params::all_specs()
                    .find(|s| s.key == k)
                    .map_or("-", |s| s.unit());
                let vals: Vec<String> = cols
                    .iter()
                    .map(|c| {
                        c.iter()
                            .find(|(kk, _)| kk == k)
                            .map_or("nan".to_string(), |(_, v)| fmt_num(*v))
                    })
                    .collect();
                let _ = writeln!(
                    out,
                    "{} = {{ value = [{}], unit = \"{unit}\" }}",
                    bare_key(k),
                    vals.join(", ")
                );
            }
        };
        let _ = writeln!(out, "[tire]");
        group(&mut out, &self.tire);
        for (name, soil, cols) in &self.surfaces {
            let _ = writeln!(out, "[surface.{}]", bare_key(name));
            match soil {
                None => {
                    let _ = writeln!(out, "type = \"rigid\"");
                }
                Some(m) => {
                    let _ = writeln!(
                        out,
                        "type = \"soil\"\nsoil_model = \"{}\"",
                        if *m == SoilModel::Bekker { "bekker" } else { "linear" }
                    );
                }
            }
            group(&mut out, cols);
        }
        out
    }
}

/// Indices, weight and clamped abscissa for linear interpolation in a strictly ascending table.
fn bracket(xs: &[f64], x: f64) -> (usize, usize, f64, f64) {
    let n = xs.len();
    if n == 1 || x <= xs[0] {
        return (0, 0, 0.0, xs[0].min(if n == 1 { xs[0] } else { x.max(xs[0]) }));
    }
    if x >= xs[n - 1] {
        return (n - 1, n - 1, 0.0, xs[n - 1]);
    }
    let j = xs.iter().position(|&v| v > x).unwrap_or(n - 1);
    let i = j - 1;
    (i, j, (x - xs[i]) / (xs[j] - xs[i]), x)
}

/// The unit a writer shows for a dimension (the thesis's units where it used scaled ones).
pub fn display_unit(dim: Dim) -> (&'static str, f64) {
    match dim {
        Dim::Stiffness => ("kN/m", 1e3),
        Dim::Damping => ("kN s/m", 1e3),
        Dim::RotStiffness => ("kN m/rad", 1e3),
        Dim::RotDamping => ("kN m s/rad", 1e3),
        Dim::SlipStiffness => ("kN", 1e3),
        Dim::CorneringStiffness => ("kN/rad", 1e3),
        Dim::Pressure => ("kPa", 1e3),
        Dim::Angle => ("deg", std::f64::consts::PI / 180.0),
        Dim::BekkerKc => ("kN/m^(n+1)", 1e3),
        Dim::BekkerKphi => ("kN/m^(n+2)", 1e3),
        Dim::PressurePerLength => ("kN/m^3", 1e3),
        Dim::PressurePerArea => ("kN/m^4", 1e3),
        d => (d.si_unit(), 1.0),
    }
}

/// Writes one group's keys: a value per node of `columns` (pressure-major rows of `n_loads`),
/// in the shortest form that reads back to them: a scalar when every node has the same, one
/// array over the loads when every pressure's row is the same, else one row per pressure.
fn write_group(out: &mut String, specs: &[ParamSpec], columns: &[Vec<f64>], n_loads: usize) {
    let array = |vals: &[f64]| format!("[{}]", vals.iter().map(|v| fmt_num(*v)).collect::<Vec<_>>().join(", "));
    for (k, spec) in specs.iter().enumerate() {
        let (unit, f) = display_unit(spec.dim);
        let vals: Vec<f64> = columns.iter().map(|c| c[k] / f).collect();
        let rows: Vec<&[f64]> = vals.chunks(n_loads.max(1)).collect();
        let value = if vals.iter().all(|v| *v == vals[0]) {
            fmt_num(vals[0])
        } else if rows.iter().all(|r| *r == rows[0]) {
            array(rows[0])
        } else {
            format!("[{}]", rows.iter().map(|r| array(r)).collect::<Vec<_>>().join(", "))
        };
        let _ = writeln!(
            out,
            "{} = {{ value = {value}, unit = \"{unit}\" }}   # {}: {}",
            spec.key, spec.symbol, spec.meaning
        );
    }
}

/// Shortest decimal text that reads back to the same f64, always with a decimal point or exponent.
fn fmt_num(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

fn toml_str(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

fn bare_key(k: &str) -> String {
    if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        k.to_string()
    } else {
        toml_str(k)
    }
}

struct Parser<'a> {
    file: &'a str,
}

/// The grid a set's tables are over: the number of loads and of pressures (1 without a pressure
/// dimension).
#[derive(Debug, Clone, Copy)]
struct Shape {
    loads: usize,
    pressures: usize,
}

impl Shape {
    const ONE: Shape = Shape { loads: 1, pressures: 1 };

    fn nodes(self) -> usize {
        self.loads * self.pressures
    }
}

/// One parameter group's scalar values from a TOML table (`{ value = x, unit = "…", note = "…" }`
/// entries, checked like a parameter set's: unit, range, unknown and missing keys), for files
/// other than parameter sets (the soil library, [`crate::deformable::library`]). `extra_keys` are
/// the table's other keys, read by the caller.
pub(crate) fn read_group<const N: usize>(
    file: &str,
    table: &toml::Table,
    section: &str,
    specs: &[ParamSpec; N],
    extra_keys: &[&str],
) -> Result<[f64; N], ParamError> {
    let p = Parser { file };
    let cols = p.group(table, section, specs, Shape::ONE, extra_keys)?;
    Ok(cols[0])
}

/// A required or optional string of a TOML table, with the error naming file, section and key.
pub(crate) fn read_string(
    file: &str,
    table: &toml::Table,
    section: &str,
    key: &str,
    required: bool,
) -> Result<String, ParamError> {
    Parser { file }.string(table, section, key, required)
}

fn describe(v: &toml::Value) -> String {
    let s = v.to_string();
    if s.len() > 60 { format!("{}…", &s[..60]) } else { s }
}

impl Parser<'_> {
    fn unknown(&self, section: &str, key: &str, known: &[&str]) -> ParamError {
        let hint = crate::paramfile::closest(key, known)
            .map(|k| format!(" (did you mean `{k}`?)"))
            .unwrap_or_default();
        ParamError::UnknownKey {
            file: self.file.to_string(),
            section: section.to_string(),
            key: key.to_string(),
            hint,
        }
    }

    fn wrong(&self, section: &str, key: &str, v: &toml::Value, expected: &str) -> ParamError {
        ParamError::WrongType {
            file: self.file.to_string(),
            section: section.to_string(),
            key: key.to_string(),
            found: describe(v),
            expected: expected.to_string(),
        }
    }

    fn table<'t>(&self, root: &'t toml::Table, section: &str, key: &str) -> Result<&'t toml::Table, ParamError> {
        match root.get(key) {
            Some(toml::Value::Table(t)) => Ok(t),
            Some(v) => Err(self.wrong(section, key, v, "expected a table")),
            None => Err(ParamError::MissingKey {
                file: self.file.to_string(),
                section: section.to_string(),
                key: key.to_string(),
                meaning: "section".to_string(),
                unit: "-".to_string(),
            }),
        }
    }

    fn string(&self, t: &toml::Table, section: &str, key: &str, required: bool) -> Result<String, ParamError> {
        match t.get(key) {
            Some(toml::Value::String(s)) => Ok(s.clone()),
            Some(v) => Err(self.wrong(section, key, v, "expected a string")),
            None if required => Err(ParamError::MissingKey {
                file: self.file.to_string(),
                section: section.to_string(),
                key: key.to_string(),
                meaning: "text".to_string(),
                unit: "-".to_string(),
            }),
            None => Ok(String::new()),
        }
    }

    /// A `{ value = x | [x, …] | [[x, …], …], unit = "…" }` entry, converted to SI, one value
    /// per node of `shape` (pressure-major).
    fn quantity(
        &self,
        section: &str,
        key: &str,
        v: &toml::Value,
        dim: Dim,
        shape: Shape,
    ) -> Result<Vec<f64>, ParamError> {
        let n_loads = shape.loads;
        let rows = if shape.pressures > 1 {
            format!(" or {} rows of {n_loads}", shape.pressures)
        } else {
            String::new()
        };
        let expected = format!(
            "expected {{ value = <number or array of {n_loads}{rows}>, unit = \"{}\" }} (accepted units: {})",
            dim.si_unit(),
            dim.accepted()
        );
        let t = match v {
            toml::Value::Table(t) => t,
            _ => return Err(self.wrong(section, key, v, &expected)),
        };
        for k in t.keys() {
            if !matches!(k.as_str(), "value" | "unit" | "note") {
                return Err(self.unknown(&format!("{section}.{key}"), k, &["value", "unit", "note"]));
            }
        }
        let unit = match t.get("unit") {
            Some(toml::Value::String(u)) => u.clone(),
            Some(u) => return Err(self.wrong(section, &format!("{key}.unit"), u, "expected a unit string")),
            None => return Err(self.wrong(section, key, v, &format!("the unit is missing: {expected}"))),
        };
        let factor = dim.factor(&unit).ok_or_else(|| ParamError::WrongType {
            file: self.file.to_string(),
            section: section.to_string(),
            key: key.to_string(),
            found: format!("unit \"{unit}\""),
            expected: format!("a unit of {} ({})", dim.si_unit(), dim.accepted()),
        })?;
        let num = |x: &toml::Value| -> Option<f64> {
            match x {
                toml::Value::Float(f) => Some(*f),
                toml::Value::Integer(i) => Some(*i as f64),
                _ => None,
            }
        };
        let raw = t
            .get("value")
            .ok_or_else(|| self.wrong(section, key, v, &format!("the value is missing: {expected}")))?;
        let per_load = |a: &[toml::Value], what: &str| -> Result<Vec<f64>, ParamError> {
            let vals: Option<Vec<f64>> = a.iter().map(num).collect();
            let vals = vals.ok_or_else(|| self.wrong(section, key, raw, "expected an array of numbers"))?;
            if vals.len() != n_loads {
                return Err(self.wrong(
                    section,
                    key,
                    raw,
                    &format!(
                        "expected one value per load{what}: {n_loads} values (set.loads), found {}",
                        vals.len()
                    ),
                ));
            }
            Ok(vals)
        };
        let values: Vec<f64> = match raw {
            toml::Value::Array(a) if shape.pressures > 1 && a.iter().any(toml::Value::is_array) => {
                if a.len() != shape.pressures {
                    return Err(self.wrong(
                        section,
                        key,
                        raw,
                        &format!(
                            "expected one row per pressure: {} rows (set.pressures), found {}",
                            shape.pressures,
                            a.len()
                        ),
                    ));
                }
                let mut vals = Vec::with_capacity(shape.nodes());
                for row in a {
                    let row = row
                        .as_array()
                        .ok_or_else(|| self.wrong(section, key, raw, "expected every row to be an array"))?;
                    vals.extend(per_load(row, " in each row")?);
                }
                vals
            }
            toml::Value::Array(a) => per_load(a, "")?.repeat(shape.pressures),
            x => vec![num(x).ok_or_else(|| self.wrong(section, key, x, &expected))?; shape.nodes()],
        };
        for &x in &values {
            if !x.is_finite() {
                return Err(ParamError::OutOfRange(Box::new(OutOfRange {
                    file: self.file.to_string(),
                    section: section.to_string(),
                    key: key.to_string(),
                    value: format!("{x}"),
                    unit,
                    rule: "must be a finite number".to_string(),
                })));
            }
        }
        Ok(values.into_iter().map(|x| x * factor).collect())
    }

    /// Read one parameter group (all specs of the group) from `t`, one array per load.
    fn group<const N: usize>(
        &self,
        t: &toml::Table,
        section: &str,
        specs: &[ParamSpec; N],
        shape: Shape,
        extra_keys: &[&str],
    ) -> Result<Vec<[f64; N]>, ParamError> {
        let known: Vec<&str> = specs.iter().map(|s| s.key).chain(extra_keys.iter().copied()).collect();
        for k in t.keys() {
            if !known.contains(&k.as_str()) {
                return Err(self.unknown(section, k, &known));
            }
        }
        let mut cols = vec![[0.0; N]; shape.nodes()];
        for (i, spec) in specs.iter().enumerate() {
            let values = match t.get(spec.key) {
                Some(v) => self.quantity(section, spec.key, v, spec.dim, shape)?,
                None => match spec.default {
                    Some(d) => vec![d; shape.nodes()],
                    None => {
                        return Err(ParamError::MissingKey {
                            file: self.file.to_string(),
                            section: section.to_string(),
                            key: spec.key.to_string(),
                            meaning: spec.meaning.to_string(),
                            unit: spec.unit().to_string(),
                        });
                    }
                },
            };
            for (c, &x) in cols.iter_mut().zip(&values) {
                if !spec.valid.accepts(x) {
                    let (unit, f) = display_unit(spec.dim);
                    return Err(ParamError::OutOfRange(Box::new(OutOfRange {
                        file: self.file.to_string(),
                        section: section.to_string(),
                        key: spec.key.to_string(),
                        value: format!("{}", x / f),
                        unit: unit.to_string(),
                        rule: spec.valid.describe(spec.unit()),
                    })));
                }
                c[i] = x;
            }
        }
        Ok(cols)
    }

    fn set(&self, root: &toml::Table) -> Result<ParamSet, ParamError> {
        for k in root.keys() {
            if !matches!(k.as_str(), "set" | "tire" | "surface") {
                return Err(self.unknown("top level", k, &["set", "tire", "surface"]));
            }
        }
        let set = self.table(root, "top level", "set")?;
        for k in set.keys() {
            const KEYS: [&str; 7] = [
                "name",
                "tire",
                "description",
                "loads",
                "pressures",
                "nominal_pressure",
                "provenance",
            ];
            if !KEYS.contains(&k.as_str()) {
                return Err(self.unknown("set", k, &KEYS));
            }
        }
        let name = self.string(set, "set", "name", true)?;
        let tire_name = self.string(set, "set", "tire", false)?;
        let description = self.string(set, "set", "description", false)?;
        let loads = self.axis(set, "loads", Dim::Force, "static loads the tables refer to")?;
        let (pressures, nominal_pressure) = self.pressures(set)?;
        let shape = Shape {
            loads: loads.len(),
            pressures: pressures.len().max(1),
        };
        let provenance = self.provenance(set)?;
        let tire_t = self.table(root, "top level", "tire")?;
        let tire = self
            .group(tire_t, "tire", &TireParams::SPECS, shape, &[])?
            .into_iter()
            .map(TireParams::from_array)
            .collect();
        let surf_t = self.table(root, "top level", "surface")?;
        if surf_t.is_empty() {
            return Err(self.wrong(
                "top level",
                "surface",
                &toml::Value::Table(surf_t.clone()),
                "expected at least one [surface.NAME]",
            ));
        }
        let mut surfaces = Vec::new();
        for (sname, sv) in surf_t {
            surfaces.push(self.surface(sname, sv, shape)?);
        }
        Ok(ParamSet {
            name,
            tire_name,
            description,
            provenance,
            loads,
            pressures,
            nominal_pressure,
            tire,
            surfaces,
            origin: self.file.to_string(),
        })
    }

    /// An axis of the tables (`[set] loads`, `pressures`): positive and strictly ascending.
    fn axis(&self, set: &toml::Table, key: &str, dim: Dim, meaning: &str) -> Result<Vec<f64>, ParamError> {
        let v = set.get(key).ok_or_else(|| ParamError::MissingKey {
            file: self.file.to_string(),
            section: "set".to_string(),
            key: key.to_string(),
            meaning: meaning.to_string(),
            unit: dim.si_unit().to_string(),
        })?;
        let n = match v.get("value") {
            Some(toml::Value::Array(a)) => a.len(),
            Some(_) => 1,
            None => 0,
        };
        if n == 0 {
            return Err(self.wrong(
                "set",
                key,
                v,
                &format!(
                    "expected {{ value = [at least one value], unit = \"{}\" }}",
                    dim.si_unit()
                ),
            ));
        }
        let shape = Shape { loads: n, pressures: 1 };
        let values = self.quantity("set", key, v, dim, shape)?;
        if values.iter().any(|&l| l <= 0.0) || values.windows(2).any(|w| w[1] <= w[0]) {
            return Err(ParamError::OutOfRange(Box::new(OutOfRange {
                file: self.file.to_string(),
                section: "set".to_string(),
                key: key.to_string(),
                value: describe(v),
                unit: String::new(),
                rule: format!("{key} must be positive and strictly ascending"),
            })));
        }
        Ok(values)
    }

    /// `[set] pressures` and `nominal_pressure` (default: the middle pressure), Pa; none when the
    /// set has no pressure dimension.
    fn pressures(&self, set: &toml::Table) -> Result<(Vec<f64>, Option<f64>), ParamError> {
        let nominal_v = set.get("nominal_pressure");
        if !set.contains_key("pressures") {
            if let Some(v) = nominal_v {
                return Err(self.wrong("set", "nominal_pressure", v, "given without `pressures`"));
            }
            return Ok((Vec::new(), None));
        }
        let pressures = self.axis(
            set,
            "pressures",
            Dim::Pressure,
            "inflation pressures the tables refer to",
        )?;
        let nominal = match nominal_v {
            Some(v) => self.quantity("set", "nominal_pressure", v, Dim::Pressure, Shape::ONE)?[0],
            None => pressures[pressures.len() / 2],
        };
        let (lo, hi) = (pressures[0], pressures[pressures.len() - 1]);
        if !(nominal >= lo && nominal <= hi) {
            return Err(ParamError::OutOfRange(Box::new(OutOfRange {
                file: self.file.to_string(),
                section: "set".to_string(),
                key: "nominal_pressure".to_string(),
                value: format!("{}", nominal / 1e3),
                unit: "kPa".to_string(),
                rule: format!("must lie in the table's pressures, {}–{} kPa", lo / 1e3, hi / 1e3),
            })));
        }
        Ok((pressures, Some(nominal)))
    }

    /// `[set.provenance]`: free-form entries in file order (non-strings as their TOML text).
    fn provenance(&self, set: &toml::Table) -> Result<Vec<(String, String)>, ParamError> {
        let mut provenance = Vec::new();
        if let Some(p) = set.get("provenance") {
            let t = p
                .as_table()
                .ok_or_else(|| self.wrong("set", "provenance", p, "expected a table of strings"))?;
            for (k, v) in t {
                let text = match v {
                    toml::Value::String(s) => s.clone(),
                    other => other.to_string(),
                };
                provenance.push((k.clone(), text));
            }
        }
        Ok(provenance)
    }

    /// One `[surface.NAME]`: rigid or soil by its `type`.
    fn surface(&self, sname: &str, sv: &toml::Value, shape: Shape) -> Result<Surface, ParamError> {
        let section = format!("surface.{sname}");
        let st = sv
            .as_table()
            .ok_or_else(|| self.wrong("surface", sname, sv, "expected a table"))?;
        let kind = self.string(st, &section, "type", true)?;
        let table = match kind.as_str() {
            "rigid" => SurfaceTable::Rigid(
                self.group(st, &section, &RigidParams::SPECS, shape, &["type"])?
                    .into_iter()
                    .map(RigidParams::from_array)
                    .collect(),
            ),
            "soil" => self.soil(st, &section, shape)?,
            other => {
                return Err(self.wrong(
                    &section,
                    "type",
                    &toml::Value::String(other.to_string()),
                    "expected \"rigid\" or \"soil\"",
                ));
            }
        };
        Ok(Surface {
            name: sname.to_string(),
            table,
        })
    }

    /// A soil surface's tables: its law (`soil_model`), the soil parameters and, for Bekker or
    /// when any Bekker key is given, the Bekker constants.
    fn soil(&self, st: &toml::Table, section: &str, shape: Shape) -> Result<SurfaceTable, ParamError> {
        let model = match self.string(st, section, "soil_model", false)?.as_str() {
            "" | "linear" => SoilModel::Linear,
            "bekker" => SoilModel::Bekker,
            other => {
                return Err(self.wrong(
                    section,
                    "soil_model",
                    &toml::Value::String(other.to_string()),
                    "expected \"linear\" (the thesis's soil spring) or \"bekker\"",
                ));
            }
        };
        let bekker_keys: Vec<&str> = BekkerParams::SPECS.iter().map(|s| s.key).collect();
        let mut extra = vec!["type", "soil_model"];
        let has_bekker = bekker_keys.iter().any(|k| st.contains_key(*k));
        if model == SoilModel::Bekker || has_bekker {
            extra.extend(bekker_keys.iter().copied());
        }
        let params = self
            .group(st, section, &SoilParams::SPECS, shape, &extra)?
            .into_iter()
            .map(SoilParams::from_array)
            .collect();
        let bekker = if model == SoilModel::Bekker || has_bekker {
            let mut sub = toml::Table::new();
            for k in &bekker_keys {
                if let Some(v) = st.get(*k) {
                    sub.insert((*k).to_string(), v.clone());
                }
            }
            Some(
                self.group(&sub, section, &BekkerParams::SPECS, shape, &[])?
                    .into_iter()
                    .map(BekkerParams::from_array)
                    .collect(),
            )
        } else {
            None
        };
        Ok(SurfaceTable::Soil { params, model, bekker })
    }
}

/// The known key closest to `key` (edit distance ≤ 3), for "did you mean" hints.
pub(crate) fn closest<'k>(key: &str, known: &[&'k str]) -> Option<&'k str> {
    fn lev(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut prev: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut cur = vec![i + 1; b.len() + 1];
            for (j, cb) in b.iter().enumerate() {
                cur[j + 1] = (prev[j] + usize::from(ca != *cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
            }
            prev = cur;
        }
        prev[b.len()]
    }
    known
        .iter()
        .map(|k| (lev(key, k), *k))
        .filter(|(d, _)| *d <= 3)
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

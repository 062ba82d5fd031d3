//! Parameter files: reading, validating, writing, built-in sets and interpolation over load.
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

/// One named surface of a set.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// Name (`rigid_road`, `dense_sand`, …).
    pub name: String,
    /// Tables.
    pub table: SurfaceTable,
}

/// A parameter set: tire and surfaces, as tables over static vertical load.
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
    /// Tire parameters, one per load.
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

    /// Interpolate the tables linearly in static load (clamped to the table's range).
    pub fn resolve(&self, surface: &str, load: f64) -> Result<Resolved, ParamError> {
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
        })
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
        if !self.provenance.is_empty() {
            let _ = writeln!(out, "\n[set.provenance]");
            for (k, v) in &self.provenance {
                let _ = writeln!(out, "{} = {}", bare_key(k), toml_str(v));
            }
        }
        let _ = writeln!(out, "\n[tire]");
        write_group(
            &mut out,
            &TireParams::SPECS,
            &self.tire.iter().map(|p| p.to_array().to_vec()).collect::<Vec<_>>(),
        );
        for s in &self.surfaces {
            let _ = writeln!(out, "\n[surface.{}]", bare_key(&s.name));
            match &s.table {
                SurfaceTable::Rigid(v) => {
                    let _ = writeln!(out, "type = \"rigid\"");
                    write_group(
                        &mut out,
                        &RigidParams::SPECS,
                        &v.iter().map(|p| p.to_array().to_vec()).collect::<Vec<_>>(),
                    );
                }
                SurfaceTable::Soil { params, model, bekker } => {
                    let _ = writeln!(out, "type = \"soil\"");
                    let m = match model {
                        SoilModel::Linear => "linear",
                        SoilModel::Bekker => "bekker",
                    };
                    let _ = writeln!(out, "soil_model = \"{m}\"");
                    write_group(
                        &mut out,
                        &SoilParams::SPECS,
                        &params.iter().map(|p| p.to_array().to_vec()).collect::<Vec<_>>(),
                    );
                    if let Some(b) = bekker {
                        write_group(
                            &mut out,
                            &BekkerParams::SPECS,
                            &b.iter().map(|p| p.to_array().to_vec()).collect::<Vec<_>>(),
                        );
                    }
                }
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

fn write_group(out: &mut String, specs: &[ParamSpec], columns: &[Vec<f64>]) {
    for (k, spec) in specs.iter().enumerate() {
        let (unit, f) = display_unit(spec.dim);
        let vals: Vec<f64> = columns.iter().map(|c| c[k] / f).collect();
        let all_same = vals.iter().all(|v| *v == vals[0]);
        let value = if all_same {
            fmt_num(vals[0])
        } else {
            format!("[{}]", vals.iter().map(|v| fmt_num(*v)).collect::<Vec<_>>().join(", "))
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
    let cols = p.group(table, section, specs, 1, extra_keys)?;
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

    /// A `{ value = x | [x, …], unit = "…" }` entry, converted to SI, one value per load.
    fn quantity(
        &self,
        section: &str,
        key: &str,
        v: &toml::Value,
        dim: Dim,
        n_loads: usize,
    ) -> Result<Vec<f64>, ParamError> {
        let expected = format!(
            "expected {{ value = <number or array of {n_loads}>, unit = \"{}\" }} (accepted units: {})",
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
        let values: Vec<f64> = match raw {
            toml::Value::Array(a) => {
                let vals: Option<Vec<f64>> = a.iter().map(num).collect();
                let vals = vals.ok_or_else(|| self.wrong(section, key, raw, "expected an array of numbers"))?;
                if vals.len() != n_loads {
                    return Err(self.wrong(
                        section,
                        key,
                        raw,
                        &format!(
                            "expected one value per load: {n_loads} values (set.loads), found {}",
                            vals.len()
                        ),
                    ));
                }
                vals
            }
            x => vec![num(x).ok_or_else(|| self.wrong(section, key, x, &expected))?; n_loads],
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
        n_loads: usize,
        extra_keys: &[&str],
    ) -> Result<Vec<[f64; N]>, ParamError> {
        let known: Vec<&str> = specs.iter().map(|s| s.key).chain(extra_keys.iter().copied()).collect();
        for k in t.keys() {
            if !known.contains(&k.as_str()) {
                return Err(self.unknown(section, k, &known));
            }
        }
        let mut cols = vec![[0.0; N]; n_loads];
        for (i, spec) in specs.iter().enumerate() {
            let values = match t.get(spec.key) {
                Some(v) => self.quantity(section, spec.key, v, spec.dim, n_loads)?,
                None => match spec.default {
                    Some(d) => vec![d; n_loads],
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
            if !matches!(k.as_str(), "name" | "tire" | "description" | "loads" | "provenance") {
                return Err(self.unknown("set", k, &["name", "tire", "description", "loads", "provenance"]));
            }
        }
        let name = self.string(set, "set", "name", true)?;
        let tire_name = self.string(set, "set", "tire", false)?;
        let description = self.string(set, "set", "description", false)?;
        let loads = self.loads(set)?;
        let n_loads = loads.len();
        let provenance = self.provenance(set)?;
        let tire_t = self.table(root, "top level", "tire")?;
        let tire = self
            .group(tire_t, "tire", &TireParams::SPECS, n_loads, &[])?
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
            surfaces.push(self.surface(sname, sv, n_loads)?);
        }
        Ok(ParamSet {
            name,
            tire_name,
            description,
            provenance,
            loads,
            tire,
            surfaces,
            origin: self.file.to_string(),
        })
    }

    /// `[set] loads`: the static loads the tables refer to, N, positive and strictly ascending.
    fn loads(&self, set: &toml::Table) -> Result<Vec<f64>, ParamError> {
        let loads_v = set.get("loads").ok_or_else(|| ParamError::MissingKey {
            file: self.file.to_string(),
            section: "set".to_string(),
            key: "loads".to_string(),
            meaning: "static loads the tables refer to".to_string(),
            unit: "N".to_string(),
        })?;
        let n_loads = match loads_v.get("value") {
            Some(toml::Value::Array(a)) => a.len(),
            Some(_) => 1,
            None => 0,
        };
        if n_loads == 0 {
            return Err(self.wrong(
                "set",
                "loads",
                loads_v,
                "expected { value = [at least one load], unit = \"kN\" }",
            ));
        }
        let loads = self.quantity("set", "loads", loads_v, Dim::Force, n_loads)?;
        if loads.iter().any(|&l| l <= 0.0) || loads.windows(2).any(|w| w[1] <= w[0]) {
            return Err(ParamError::OutOfRange(Box::new(OutOfRange {
                file: self.file.to_string(),
                section: "set".to_string(),
                key: "loads".to_string(),
                value: describe(loads_v),
                unit: String::new(),
                rule: "loads must be positive and strictly ascending".to_string(),
            })));
        }
        Ok(loads)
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
    fn surface(&self, sname: &str, sv: &toml::Value, n_loads: usize) -> Result<Surface, ParamError> {
        let section = format!("surface.{sname}");
        let st = sv
            .as_table()
            .ok_or_else(|| self.wrong("surface", sname, sv, "expected a table"))?;
        let kind = self.string(st, &section, "type", true)?;
        let table = match kind.as_str() {
            "rigid" => SurfaceTable::Rigid(
                self.group(st, &section, &RigidParams::SPECS, n_loads, &["type"])?
                    .into_iter()
                    .map(RigidParams::from_array)
                    .collect(),
            ),
            "soil" => self.soil(st, &section, n_loads)?,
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
    fn soil(&self, st: &toml::Table, section: &str, n_loads: usize) -> Result<SurfaceTable, ParamError> {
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
            .group(st, section, &SoilParams::SPECS, n_loads, &extra)?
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
                self.group(&sub, section, &BekkerParams::SPECS, n_loads, &[])?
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

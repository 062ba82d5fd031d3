//! What a virtual test returns: identified quantities next to the set's values, a time history
//! with units in its column names, and what to plot.

use crate::paramfile::{Resolved, SurfaceParams};
use crate::params::{ParamSpec, RigidParams, SoilParams, TireParams, all_specs};
use crate::units::Dim;

/// How an identified value should compare with the set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A stiffness-type value: the thesis method recovers it (within 3 % on a consistent set).
    Stiffness,
    /// Damping from a single-degree-of-freedom test: recovered within 5 %.
    Damping,
    /// Damping from a test that excites several modes: the single-mass formula is biased.
    BiasedDamping,
    /// A value derived from other identified values.
    Derived,
    /// Reported for information.
    Info,
}

/// One identified quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// Stable JSON key with the SI unit (`kbtheta_Nm_per_rad`); the set's value is `set_<key>`.
    pub key: String,
    /// Parameter key (`kbtheta`) or a descriptive name.
    pub name: String,
    /// Thesis symbol.
    pub symbol: String,
    /// SI unit.
    pub unit: String,
    /// Identified value (SI).
    pub value: f64,
    /// The parameter set's value (SI), when the set has one.
    pub set_value: Option<f64>,
    /// Kind.
    pub kind: Kind,
    /// Which test and how.
    pub note: String,
}

impl Quantity {
    /// Relative difference to the set's value.
    pub fn rel_diff(&self) -> Option<f64> {
        self.set_value.map(|s| (self.value - s) / s)
    }

    /// A quantity that is a parameter of the table: symbol, unit and key come from its definition.
    pub fn param(key: &str, value: f64, set: &Resolved, kind: Kind, note: &str) -> Self {
        let spec = find_spec(key);
        let (symbol, unit, suffix) = match spec {
            Some(s) => (s.symbol.to_string(), s.unit().to_string(), json_suffix(s.dim)),
            None => (key.to_string(), "-".to_string(), ""),
        };
        Self {
            key: if suffix.is_empty() {
                key.to_string()
            } else {
                format!("{key}_{suffix}")
            },
            name: key.to_string(),
            symbol,
            unit,
            value,
            set_value: set_value(set, key),
            kind,
            note: note.to_string(),
        }
    }

    /// A quantity that is not a parameter.
    pub fn other(
        key: &str,
        symbol: &str,
        unit: &str,
        value: f64,
        set_value: Option<f64>,
        kind: Kind,
        note: &str,
    ) -> Self {
        Self {
            key: key.to_string(),
            name: key.to_string(),
            symbol: symbol.to_string(),
            unit: unit.to_string(),
            value,
            set_value,
            kind,
            note: note.to_string(),
        }
    }
}

/// JSON key suffix of an SI unit.
pub fn json_suffix(dim: Dim) -> &'static str {
    match dim {
        Dim::Length => "m",
        Dim::Mass => "kg",
        Dim::Inertia => "kg_m2",
        Dim::Stiffness => "N_per_m",
        Dim::Damping => "Ns_per_m",
        Dim::RotStiffness => "Nm_per_rad",
        Dim::RotDamping => "Nms_per_rad",
        Dim::SlipStiffness => "N",
        Dim::CorneringStiffness => "N_per_rad",
        Dim::Force => "N",
        Dim::Pressure => "Pa",
        Dim::Angle => "rad",
        Dim::Ratio => "",
        Dim::BekkerKc => "N_per_m_n1",
        Dim::BekkerKphi => "N_per_m_n2",
        Dim::PressurePerLength => "N_per_m3",
        Dim::PressurePerArea => "N_per_m4",
    }
}

/// The definition of a parameter key.
pub fn find_spec(key: &str) -> Option<&'static ParamSpec> {
    all_specs().find(|s| s.key == key)
}

/// The set's value of a parameter key (tire or surface group), SI.
pub fn set_value(set: &Resolved, key: &str) -> Option<f64> {
    let pick = |specs: &[ParamSpec], values: &[f64]| specs.iter().position(|s| s.key == key).map(|i| values[i]);
    if let Some(v) = pick(&TireParams::SPECS, &set.tire.to_array()) {
        return Some(v);
    }
    match &set.surface {
        SurfaceParams::Rigid(r) => pick(&RigidParams::SPECS, &r.to_array()),
        SurfaceParams::Soil(s, _, _) => pick(&SoilParams::SPECS, &s.to_array()),
    }
}

/// Columns of a time history (first column: the abscissa).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct History {
    /// Column names with units (`time_s`, `fz_N`, …).
    pub names: Vec<String>,
    /// Column data.
    pub columns: Vec<Vec<f64>>,
}

impl History {
    /// Empty history with these column names.
    pub fn new(names: &[&str]) -> Self {
        Self {
            names: names.iter().map(|s| s.to_string()).collect(),
            columns: vec![Vec::new(); names.len()],
        }
    }

    /// Append a row (same length as the names).
    pub fn push(&mut self, row: &[f64]) {
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(*v);
        }
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The figure of a test's main curve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plot {
    /// Title.
    pub title: String,
    /// Abscissa column.
    pub x: String,
    /// Ordinate columns (left axis).
    pub ys: Vec<String>,
    /// Ordinate columns on a right-hand axis.
    pub ys_right: Vec<String>,
    /// Mark the points (a curve of a few steady states rather than a history).
    pub points: bool,
}

/// A test's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Test name (`drop`, `rotation`, …).
    pub test: String,
    /// Surface.
    pub surface: String,
    /// Identified quantities.
    pub quantities: Vec<Quantity>,
    /// Lists (`peak_frequencies_Hz`, …).
    pub lists: Vec<(String, Vec<f64>)>,
    /// Time history (or curve).
    pub history: History,
    /// Main figure.
    pub plot: Plot,
    /// Remarks (biases, procedure notes).
    pub notes: Vec<String>,
}

impl Report {
    /// The quantity with this name.
    pub fn get(&self, name: &str) -> Option<&Quantity> {
        self.quantities.iter().find(|q| q.name == name)
    }
}

/// A value of the flat record of a set of reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Flat {
    /// A number (identified, or the set's under `set_<key>`).
    Number(f64),
    /// A list (`peak_frequencies_Hz`, …).
    List(Vec<f64>),
}

/// The reports as one flat record, in order: each quantity under its key and the set's value
/// under `set_<key>`, each list under its key. A key is the quantity's own where it is free; a
/// second surface's repeat of a key gets the surface as prefix (`dense_sand_xi_tot`), a repeat
/// on the same surface the test (`traction_kk_N`: kk comes first from the drum). ringsim's
/// `--json` object and the Python package's dictionaries are this record. `taken` are keys
/// already used (ringsim's run description).
pub fn flat_record(reports: &[Report], taken: &[&str]) -> Vec<(String, Flat)> {
    let mut keys: std::collections::HashSet<String> = taken.iter().map(|k| k.to_string()).collect();
    let mut out = Vec::new();
    let first = reports.first().map(|r| r.surface.as_str()).unwrap_or_default();
    for r in reports {
        for q in &r.quantities {
            let key = unique_key(&mut keys, &q.key, &r.test, &r.surface, first);
            out.push((key.clone(), Flat::Number(q.value)));
            if let Some(s) = q.set_value {
                let set_key = format!("set_{key}");
                keys.insert(set_key.clone());
                out.push((set_key, Flat::Number(s)));
            }
        }
        for (k, v) in &r.lists {
            let key = unique_key(&mut keys, k, &r.test, &r.surface, first);
            out.push((key, Flat::List(v.clone())));
        }
    }
    out
}

/// [`flat_record`]'s key for `key` of `test` on `surface`, taken into `keys`.
fn unique_key(
    keys: &mut std::collections::HashSet<String>,
    key: &str,
    test: &str,
    surface: &str,
    first_surface: &str,
) -> String {
    let k = if !keys.contains(key) {
        key.to_string()
    } else {
        let test = test.replace('-', "_");
        let candidates = if surface != first_surface {
            [format!("{surface}_{key}"), format!("{surface}_{test}_{key}")]
        } else {
            [format!("{test}_{key}"), format!("{surface}_{test}_{key}")]
        };
        candidates
            .iter()
            .find(|k| !keys.contains(k.as_str()))
            .cloned()
            .unwrap_or_else(|| candidates[1].clone())
    };
    keys.insert(k.clone());
    k
}

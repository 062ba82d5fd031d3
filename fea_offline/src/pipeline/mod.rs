//! The table pipeline: run the FE virtual tests, identify the rigid ring parameters, write
//! parameter tables (`regenerate`), and the report of FE vs thesis values (`report`).
//!
//! ```text
//! tire file ──FeTire::build──► tire ──┬─ road tests (tire::*) ────┐
//! soil files ─────────────────────────┴─ soil tests (soil::*) ────┤  in parallel (rayon), per load
//!                                                                  ▼
//!                  VirtualTestResult (values by ring_model key, histories, curves, VTK)
//!                                                                  │
//!   identification: thesis method (the tests' single-mass formulas) │ or fit (ring_model::fit on
//!   the FE histories, starting from the thesis method)              ▼
//!            table::* ──► ring_model SetBuilder (validated like a file) ──► param_sets/*.toml
//!            results.json, targets/*.csv, vtk/*.vtu ──► report
//! ```
//!
//! Tables of one tire at several pressures stack into one table over load and pressure
//! (`pressure`), with the report of every parameter against pressure (`pressure_report`). A sweep is the same tests as independent cases (`sweep`: `plan`, `run-case`, `collect`),
//! run by a back-end (`backend`: local processes or Slurm job arrays).

pub mod backend;
pub mod cli;
pub mod pressure;
pub mod pressure_report;
pub mod provenance;
pub mod regenerate;
pub mod report;
pub mod reuse;
pub mod soil_link;
pub mod sweep;
pub mod sweep_cli;
pub mod table;

use std::collections::BTreeMap;

/// Identified values by ring_model parameter key (SI).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Identified(pub BTreeMap<String, f64>);

impl Identified {
    /// The value of `key`, if finite.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.0.get(key).copied().filter(|v| v.is_finite())
    }

    /// Set `key`.
    pub fn set(&mut self, key: &str, v: f64) {
        self.0.insert(key.to_string(), v);
    }
}

/// Write `text` to `path` whole or not at all: a temporary file in the same directory, then rename.
pub fn write_atomic(path: &std::path::Path, text: &str) -> Result<(), String> {
    outfiles::write_atomic(path, text).map_err(String::from)
}

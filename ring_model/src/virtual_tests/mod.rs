//! The thesis's virtual tests (Slade 2009), run on the rigid ring model itself, each returning
//! what the thesis identified from it next to the parameter set's value, plus the quarter-car
//! runs (cleat, rough road, brake). `ringsim` is a command line over these functions; the
//! identification formulas are [`crate::identify`].
//!
//! Every test starts from a steady state ([`TireModel::equilibrium`]) or from the thesis's
//! initial condition (drop: tire held above the road), integrates at the context's output step
//! `dt` with sub-steps of at most `max_step`, and records the outputs each `dt`.
//!
//! # Example
//!
//! The rotation test on the default set (rim fixed, tread rigid and free only to rotate, a
//! tangential force at the tread held and released): the torsional stiffness identified from
//! the response, kbθ = F R0 / θ_ss, against the set's value.
//!
//! ```
//! use ring_model::integrate::DEFAULT_INTERNAL_STEP;
//! use ring_model::virtual_tests::{self as vt, Context, ScenarioConfig};
//! use ring_model::{ModelOptions, ParamSet};
//!
//! let set = ParamSet::default_set();
//! let options = ModelOptions::default();
//! let ctx = Context::new(&set, "rigid_road", 18_911.0, options, ScenarioConfig::default(), 1e-3, DEFAULT_INTERNAL_STEP)?;
//! let report = vt::rotation(&ctx)?;
//! let k = report.get("kbtheta").expect("the rotation test identifies kbtheta");
//! println!("{} = {:.0} {} (set: {:?})", k.name, k.value, k.unit, k.set_value);
//! assert!(k.rel_diff().unwrap().abs() < 0.02);
//! # Ok::<(), vt::TestError>(())
//! ```

pub mod config;
mod report;
mod run;

pub use config::ScenarioConfig;
pub use report::{Flat, History, Kind, Plot, Quantity, Report, find_spec, flat_record, json_suffix, set_value};
pub use run::*;

use crate::equilibrium::EquilibriumError;
use crate::model::{ModelError, ModelOptions, TireModel};
use crate::paramfile::{ParamError, ParamSet, Resolved};

/// A virtual test could not be run or gave nothing to identify.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TestError {
    /// The parameter set cannot be resolved.
    #[error("{0}")]
    Param(String),
    /// The model cannot be built.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// No steady state to start from.
    #[error("{test}: {source}")]
    Equilibrium {
        /// Test.
        test: &'static str,
        /// Cause.
        source: EquilibriumError,
    },
    /// The run produced no identifiable response.
    #[error("{test}: {reason}")]
    NoResult {
        /// Test.
        test: &'static str,
        /// Why.
        reason: String,
    },
    /// A scenario input could not be used.
    #[error("{0}")]
    Input(String),
}

impl From<ParamError> for TestError {
    fn from(e: ParamError) -> Self {
        TestError::Param(e.to_string())
    }
}

/// Everything a test needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Context {
    /// The set resolved at the test load and surface.
    pub resolved: Resolved,
    /// The model.
    pub model: TireModel,
    /// Scenario settings.
    pub config: ScenarioConfig,
    /// Output (host) step, s.
    pub dt: f64,
    /// Largest internal step, s.
    pub max_step: f64,
    /// Keep the time histories (CSV, plots); off for `identify`.
    pub keep_history: bool,
}

impl Context {
    /// Context for `set` on `surface` at static `load`.
    pub fn new(
        set: &ParamSet,
        surface: &str,
        load: f64,
        options: ModelOptions,
        config: ScenarioConfig,
        dt: f64,
        max_step: f64,
    ) -> Result<Self, TestError> {
        if !(load.is_finite() && load > 0.0) {
            return Err(TestError::Input(format!("load {load} N must be a positive number")));
        }
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(TestError::Input(format!("time step {dt} s must be within (0, 0.1]")));
        }
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(TestError::Input(format!("internal step {max_step} s must be positive")));
        }
        let resolved = set.resolve(surface, load)?;
        let model = TireModel::new(&resolved, options)?;
        Ok(Self {
            resolved,
            model,
            config,
            dt,
            max_step,
            keep_history: true,
        })
    }

    /// The same scenario (surface, load, options, settings, steps) on another parameter set,
    /// histories kept (what a fit compares).
    pub fn with_set(&self, set: &ParamSet) -> Result<Self, TestError> {
        Self::new(
            set,
            self.surface(),
            self.test_load(),
            self.model.options,
            self.config.clone(),
            self.dt,
            self.max_step,
        )
    }

    /// The surface name.
    pub fn surface(&self) -> &str {
        &self.resolved.surface_name
    }

    /// The static test load, N (the load the user asked for).
    pub fn test_load(&self) -> f64 {
        self.resolved.requested_load
    }
}

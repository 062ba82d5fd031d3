//! What a model behind the shell provides. The model sees its variable values, the resource
//! folder and a logger; it knows nothing of FMI calls, states or pointers.

use crate::ffi::Fmi2Status;
use crate::log::Logger;
use crate::ser::Reader;
use crate::vars::{Values, Var};
use std::path::Path;

/// A unit for `UnitDefinitions`: name and SI base-unit exponents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unit {
    /// Unit name as used in the variables (`N.m`).
    pub name: &'static str,
    /// Exponent of kg.
    pub kg: i8,
    /// Exponent of m.
    pub m: i8,
    /// Exponent of s.
    pub s: i8,
    /// Exponent of rad.
    pub rad: i8,
}

/// Fixed facts about a model, written into `modelDescription.xml`.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// `modelName`.
    pub model_name: &'static str,
    /// `modelIdentifier`: the binary's file name stem.
    pub model_identifier: &'static str,
    /// `description`.
    pub description: &'static str,
    /// `author`.
    pub author: &'static str,
    /// `version`.
    pub version: &'static str,
    /// `license`.
    pub license: &'static str,
    /// `generationTool`.
    pub generation_tool: &'static str,
    /// Units used by the variables.
    pub units: &'static [Unit],
    /// `DefaultExperiment` (start, stop, step).
    pub default_experiment: (f64, f64, f64),
}

/// Why a communication step could not be taken.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    /// The step was rejected without changing the state (bad inputs); the master may fix the
    /// inputs, restore a saved state or reset (`fmi2Discard`).
    Discard(String),
    /// The instance cannot go on (`fmi2Error`).
    Error(String),
}

/// What the model may use during a call: the resource folder (from `fmuResourceLocation`) and
/// the master's logger.
pub struct Env<'a> {
    /// The FMU's `resources/` folder, if the master gave a usable `file:` URI.
    pub resources: Option<&'a Path>,
    /// The logger (already filtered by `loggingOn` and categories).
    pub log: &'a Logger,
}

impl Env<'_> {
    /// Log an event (shown only when logging is on).
    pub fn event(&self, message: &str) {
        self.log.log(Fmi2Status::Ok, message);
    }

    /// Log a warning.
    pub fn warning(&self, message: &str) {
        self.log.log(Fmi2Status::Warning, message);
    }
}

/// A model the shell can run as an FMI 2.0 co-simulation slave.
pub trait Model: Clone + 'static {
    /// Facts for the model description.
    fn info() -> &'static ModelInfo;

    /// The variable table (value reference = position).
    fn variables() -> &'static [Var];

    /// A fresh model, as after `fmi2Instantiate` (or `fmi2Reset`).
    fn new() -> Self;

    /// Initialization: build the model from the parameters, put it in its initial state for the
    /// current inputs, and write the calculated parameters and the outputs. Called whenever the
    /// master reads values in initialization mode after changing some, and by
    /// `fmi2ExitInitializationMode`; it must give the same result for the same values.
    fn initialize(&mut self, values: &mut Values, env: &Env) -> Result<(), String>;

    /// Advance from `time` by `h` (> 0, finite) with the current inputs held, and write the
    /// outputs at `time + h`. On failure the state must be unchanged.
    fn step(&mut self, values: &mut Values, time: f64, h: f64, env: &Env) -> Result<(), StepFailure>;

    /// Append the model's own state (whatever is not in the variable values) for
    /// `fmi2SerializeFMUstate`.
    fn write_state(&self, out: &mut Vec<u8>);

    /// Restore the state written by [`Model::write_state`]; `values` are the variable values
    /// saved with it (the model may rebuild itself from their parameters). `self` starts as a
    /// copy of the instance's current model.
    fn read_state(&mut self, input: &mut Reader, values: &Values, env: &Env) -> Result<(), String>;
}

//! # fmi2_shell
//!
//! A hand-written FMI 2.0 co-simulation shell: the 34 common and co-simulation functions
//! ([`export_fmi2!`]), the FMI state machine with a state mask per function (after
//! modelica/Reference-FMUs), NULL/foreign-pointer checks and `catch_unwind` on every entry, the
//! master's logger as the only output channel, FMU state get/set/serialize, and
//! `modelDescription.xml` generated from the same variable table the code uses.
//!
//! A model implements [`model::Model`]: it sees only its variable values, the resource folder
//! and a logger. No global state: everything lives in the instance.

pub mod api;
pub mod ffi;
pub mod handle;
pub mod instance;
pub mod log;
pub mod model;
pub mod package;
pub mod ser;
pub mod uri;
pub mod vars;
pub mod xml;

pub use model::{Env, Model, ModelInfo, StepFailure, Unit};
pub use vars::{Causality, Kind, Start, Values, Var, Variability, vr_of};

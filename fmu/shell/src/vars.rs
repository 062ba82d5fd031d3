//! The variable table: one `static` array per model is the single source of the value
//! references, causalities, variabilities, units and start values that the code uses and that
//! `modelDescription.xml` declares.
//!
//! The value reference of a variable is its position in the table (so it is also its
//! 1-based `ModelVariables` index minus one); [`vr_of`] finds it by name at compile time.

use std::ffi::CString;

/// Base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `Real` (f64).
    Real,
    /// `Integer` (i32).
    Integer,
    /// `Boolean`.
    Boolean,
    /// `String`.
    String,
}

impl Kind {
    /// The element name in `modelDescription.xml`.
    pub fn xml(self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
        }
    }
}

/// `causality`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the user before initialization (`fixed`) or also between steps (`tunable`).
    Parameter,
    /// Computed from parameters during initialization.
    CalculatedParameter,
    /// Set by the master every communication step.
    Input,
    /// Computed by the FMU.
    Output,
}

impl Causality {
    /// The attribute value.
    pub fn xml(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::Input => "input",
            Self::Output => "output",
        }
    }
}

/// `variability`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// May change between communication steps (parameters).
    Tunable,
    /// Changes only at communication points (non-Real inputs and outputs).
    Discrete,
    /// Real signals.
    Continuous,
}

impl Variability {
    /// The attribute value.
    pub fn xml(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

/// Start value (the code's default). Outputs and calculated parameters have none
/// (`initial="calculated"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// No start value: computed during initialization.
    Calculated,
    /// Real.
    Real(f64),
    /// Integer.
    Integer(i32),
    /// Boolean.
    Boolean(bool),
    /// String.
    String(&'static str),
}

/// One variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Var {
    /// Structured name (`wheel.pos.x`).
    pub name: &'static str,
    /// Base type.
    pub kind: Kind,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Start value.
    pub start: Start,
    /// Unit (must be declared in the model's unit table), or "" for none.
    pub unit: &'static str,
    /// Smallest valid value (Real and Integer), checked when a parameter is set.
    pub min: Option<f64>,
    /// Largest valid value.
    pub max: Option<f64>,
    /// One-line description.
    pub description: &'static str,
}

impl Var {
    /// A Real input.
    pub const fn real_input(name: &'static str, unit: &'static str, start: f64, description: &'static str) -> Self {
        Self {
            name,
            kind: Kind::Real,
            causality: Causality::Input,
            variability: Variability::Continuous,
            start: Start::Real(start),
            unit,
            min: None,
            max: None,
            description,
        }
    }

    /// A Real output.
    pub const fn real_output(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        Self {
            name,
            kind: Kind::Real,
            causality: Causality::Output,
            variability: Variability::Continuous,
            start: Start::Calculated,
            unit,
            min: None,
            max: None,
            description,
        }
    }

    /// A Real parameter.
    pub const fn real_parameter(
        name: &'static str,
        unit: &'static str,
        variability: Variability,
        start: f64,
        min: Option<f64>,
        max: Option<f64>,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            kind: Kind::Real,
            causality: Causality::Parameter,
            variability,
            start: Start::Real(start),
            unit,
            min,
            max,
            description,
        }
    }

    /// A Real calculated parameter.
    pub const fn real_calculated(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        Self {
            name,
            kind: Kind::Real,
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            start: Start::Calculated,
            unit,
            min: None,
            max: None,
            description,
        }
    }

    /// A fixed String parameter.
    pub const fn string_parameter(name: &'static str, start: &'static str, description: &'static str) -> Self {
        Self {
            name,
            kind: Kind::String,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            start: Start::String(start),
            unit: "",
            min: None,
            max: None,
            description,
        }
    }

    /// A discrete Integer input.
    pub const fn integer_input(name: &'static str, start: i32, min: Option<f64>, description: &'static str) -> Self {
        Self {
            name,
            kind: Kind::Integer,
            causality: Causality::Input,
            variability: Variability::Discrete,
            start: Start::Integer(start),
            unit: "",
            min,
            max: None,
            description,
        }
    }

    /// A discrete Integer output.
    pub const fn integer_output(name: &'static str, description: &'static str) -> Self {
        Self {
            name,
            kind: Kind::Integer,
            causality: Causality::Output,
            variability: Variability::Discrete,
            start: Start::Calculated,
            unit: "",
            min: None,
            max: None,
            description,
        }
    }

    /// A discrete Boolean output.
    pub const fn boolean_output(name: &'static str, description: &'static str) -> Self {
        Self {
            name,
            kind: Kind::Boolean,
            causality: Causality::Output,
            variability: Variability::Discrete,
            start: Start::Calculated,
            unit: "",
            min: None,
            max: None,
            description,
        }
    }
}

impl Var {
    /// Whether the variable may be set now: inputs and tunable parameters always (in the states
    /// where setters are allowed at all), fixed parameters only when `before_step` (instantiated
    /// or initialization mode), nothing else. `state` names the state for the message.
    pub fn settable(&self, before_step: bool, state: &str) -> Result<(), String> {
        let ok = match (self.causality, self.variability) {
            (Causality::Input, _) => true,
            (Causality::Parameter, Variability::Tunable) => true,
            (Causality::Parameter, _) => before_step,
            _ => false,
        };
        if ok {
            Ok(())
        } else if matches!(self.causality, Causality::Parameter) {
            Err(format!(
                "{} is a fixed parameter and cannot be set in state '{state}'",
                self.name
            ))
        } else {
            Err(format!(
                "{} has causality {} and cannot be set",
                self.name,
                self.causality.xml()
            ))
        }
    }

    /// Check a value about to be set: a parameter must be finite and within its range; inputs
    /// are checked by the model at the step, where a discard is possible.
    pub fn check_value(&self, x: f64) -> Result<(), String> {
        if self.causality != Causality::Parameter {
            return Ok(());
        }
        if !x.is_finite() {
            return Err(format!("parameter {} = {x} must be a finite number", self.name));
        }
        if let Some(lo) = self.min.filter(|lo| x < *lo) {
            return Err(format!("parameter {} = {x} is below its minimum {lo}", self.name));
        }
        if let Some(hi) = self.max.filter(|hi| x > *hi) {
            return Err(format!("parameter {} = {x} is above its maximum {hi}", self.name));
        }
        Ok(())
    }
}

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The value reference (table position) of the variable called `name`; a compile error when
/// used in a `const` and the name is not in the table.
pub const fn vr_of(table: &[Var], name: &str) -> u32 {
    let mut i = 0;
    while i < table.len() {
        if str_eq(table[i].name, name) {
            return i as u32;
        }
        i += 1;
    }
    panic!("variable name not in the table")
}

/// Variable values, indexed by value reference (one slot per variable in each typed array,
/// only the slots of the matching kind are meaningful).
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    /// Real values.
    pub real: Vec<f64>,
    /// Integer values.
    pub int: Vec<i32>,
    /// Boolean values.
    pub boolean: Vec<bool>,
    /// String values.
    pub string: Vec<CString>,
}

impl Values {
    /// The start values of a table; calculated variables start at 0 / false / "".
    pub fn start(table: &[Var]) -> Self {
        let n = table.len();
        let mut v = Self {
            real: vec![0.0; n],
            int: vec![0; n],
            boolean: vec![false; n],
            string: vec![CString::default(); n],
        };
        for (i, var) in table.iter().enumerate() {
            match var.start {
                Start::Real(x) => v.real[i] = x,
                Start::Integer(x) => v.int[i] = x,
                Start::Boolean(x) => v.boolean[i] = x,
                // a start string with an interior NUL cannot be declared in XML either
                Start::String(s) => v.string[i] = CString::new(s).unwrap_or_default(),
                Start::Calculated => {}
            }
        }
        v
    }

    /// Real value of `vr`.
    #[inline]
    pub fn r(&self, vr: u32) -> f64 {
        self.real[vr as usize]
    }

    /// Set the Real value of `vr`.
    #[inline]
    pub fn set_r(&mut self, vr: u32, x: f64) {
        self.real[vr as usize] = x;
    }

    /// String value of `vr` (lossy UTF-8).
    pub fn s(&self, vr: u32) -> String {
        self.string[vr as usize].to_string_lossy().into_owned()
    }
}

//! A pass-through FMU: `y_i = u_i` for as many Real inputs and outputs as the tire FMU has
//! (18 in, 17 out), through the same shell, so that a host's per-step cost with it is the floor
//! the tire FMU's cost is compared with.

use fmi2_shell::ser::Reader;
use fmi2_shell::{Env, Model, ModelInfo, StepFailure, Values, Var};

/// Number of inputs.
pub const N_IN: usize = 18;
/// Number of outputs.
pub const N_OUT: usize = 17;

macro_rules! table {
    ($($i:literal),*; $($o:literal),*) => {
        &[
            $(Var::real_input(concat!("u[", $i, "]"), "", 0.0, "input, copied to the output of the same index"),)*
            $(Var::real_output(concat!("y[", $o, "]"), "", "output: the input of the same index at the start of the step"),)*
        ]
    };
}

/// The variable table: inputs `u[1..18]` (vr 0..17), outputs `y[1..17]` (vr 18..34).
pub static VARIABLES: &[Var] = table!(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18; 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17);

static INFO: ModelInfo = ModelInfo {
    model_name: "PassThrough",
    model_identifier: "PassThrough",
    description: "Pass-through FMU (y[i] = u[i]) built with the tire FMU's shell: the host-overhead floor for benchmarks",
    author: "ring_model project",
    version: env!("CARGO_PKG_VERSION"),
    license: "MIT OR Apache-2.0",
    generation_tool: concat!("fmi2_shell ", env!("CARGO_PKG_VERSION")),
    units: &[],
    default_experiment: (0.0, 1.0, 1e-3),
};

/// The pass-through model (stateless).
#[derive(Debug, Clone, Default)]
pub struct PassThrough;

impl PassThrough {
    fn copy(v: &mut Values) {
        for i in 0..N_OUT {
            v.real[N_IN + i] = v.real[i];
        }
    }
}

impl Model for PassThrough {
    fn info() -> &'static ModelInfo {
        &INFO
    }
    fn variables() -> &'static [Var] {
        VARIABLES
    }
    fn new() -> Self {
        Self
    }
    fn initialize(&mut self, values: &mut Values, _env: &Env) -> Result<(), String> {
        Self::copy(values);
        Ok(())
    }
    fn step(&mut self, values: &mut Values, _time: f64, _h: f64, _env: &Env) -> Result<(), StepFailure> {
        Self::copy(values);
        Ok(())
    }
    fn write_state(&self, _out: &mut Vec<u8>) {}
    fn read_state(&mut self, _input: &mut Reader, _values: &Values, _env: &Env) -> Result<(), String> {
        Ok(())
    }
}

fmi2_shell::export_fmi2!(PassThrough);

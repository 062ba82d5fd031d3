//! The reference the FMU is checked against: `ring_model` driven directly (no FMI), from the
//! same input table, with the same parameters and internal step.
//!
//! Semantics are those of a co-simulation master: outputs at `t_0` come from
//! `Tire::initialize` with the inputs of row 0; the step from `t_k` to `t_{k+1}` holds the
//! inputs of row `k`; the outputs at `t_{k+1}` are those of that step.
//!
//! The input and output columns are the FMU's variables ([`VARIABLES`]), named and ordered by
//! their value references.

use crate::{VARIABLES, vr};
use fmi2_shell::{Start, Var};
use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::model::{ModelOptions, TireModel};
use ring_model::paramfile::ParamSet;
use std::path::Path;

/// The first Real input's value reference.
const FIRST_INPUT: u32 = *vr::REAL_INPUTS.start();
/// Number of Real inputs.
const N_REAL_INPUTS: usize = (*vr::REAL_INPUTS.end() - FIRST_INPUT + 1) as usize;
/// Number of input columns: the Real inputs, then the Integer `terrain.surface`.
pub const N_INPUTS: usize = N_REAL_INPUTS + 1;
/// The first Real output's value reference.
const FIRST_OUTPUT: u32 = *vr::REAL_OUTPUTS.start();
/// Number of output columns: the Real outputs.
pub const N_OUTPUTS: usize = (*vr::REAL_OUTPUTS.end() - FIRST_OUTPUT + 1) as usize;

/// The input column of the variable `r`: the Real inputs in table order, then `terrain.surface`.
pub const fn input_column(r: u32) -> usize {
    if r == vr::TERRAIN_SURFACE {
        N_REAL_INPUTS
    } else {
        (r - FIRST_INPUT) as usize
    }
}

/// The variable of input column `i`.
const fn input_variable(i: usize) -> &'static Var {
    if i == N_REAL_INPUTS {
        &VARIABLES[vr::TERRAIN_SURFACE as usize]
    } else {
        &VARIABLES[FIRST_INPUT as usize + i]
    }
}

/// Input columns (the FMU's input names, from [`VARIABLES`]), in the order of
/// [`InputRow::values`].
pub const INPUT_COLUMNS: [&str; N_INPUTS] = {
    let mut c = [""; N_INPUTS];
    let mut i = 0;
    while i < N_INPUTS {
        c[i] = input_variable(i).name;
        i += 1;
    }
    c
};

/// Defaults of the input columns (the FMU's start values, from [`VARIABLES`]).
pub const INPUT_DEFAULTS: [f64; N_INPUTS] = {
    let mut d = [0.0; N_INPUTS];
    let mut i = 0;
    while i < N_INPUTS {
        d[i] = match input_variable(i).start {
            Start::Real(x) => x,
            Start::Integer(k) => k as f64,
            _ => panic!("an input without a numeric start value"),
        };
        i += 1;
    }
    d
};

/// Output columns (the FMU's Real output names, from [`VARIABLES`]), in the order [`outputs`]
/// gives them.
pub const OUTPUT_COLUMNS: [&str; N_OUTPUTS] = {
    let mut c = [""; N_OUTPUTS];
    let mut i = 0;
    while i < N_OUTPUTS {
        c[i] = VARIABLES[FIRST_OUTPUT as usize + i].name;
        i += 1;
    }
    c
};

/// One row of inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputRow {
    /// Time, s.
    pub time: f64,
    /// Values in [`INPUT_COLUMNS`] order.
    pub values: [f64; N_INPUTS],
}

/// The output values of a host output, in [`OUTPUT_COLUMNS`] order.
pub use crate::wheel::outputs;

/// Run settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Parameter set file.
    pub set_file: std::path::PathBuf,
    /// Starting surface.
    pub surface: String,
    /// Static load, N (0: nominal).
    pub static_load: f64,
    /// Inflation pressure, Pa (0: the set's nominal), for a set tabulated over pressure.
    pub inflation_pressure: f64,
    /// Internal step, s.
    pub internal_step: f64,
    /// Tire-wide friction scale.
    pub mu_scale: f64,
}

/// Read an input CSV (a `time` column and any of [`INPUT_COLUMNS`]; missing ones take their
/// defaults).
pub fn read_inputs(path: &Path) -> Result<Vec<InputRow>, String> {
    let rows = crate::wheel::read_table(path, &INPUT_COLUMNS, &INPUT_DEFAULTS)?;
    Ok(rows
        .into_iter()
        .map(|(time, v)| {
            let mut values = INPUT_DEFAULTS;
            values.copy_from_slice(&v);
            InputRow { time, values }
        })
        .collect())
}

fn kinematics(v: &[f64; N_INPUTS]) -> (WheelKinematics, TerrainInput, i32) {
    let x = |r: u32| v[input_column(r)];
    let kin = WheelKinematics::from_quaternion(
        [x(vr::POS_X), x(vr::POS_Y), x(vr::POS_Z)],
        [x(vr::VEL_X), x(vr::VEL_Y), x(vr::VEL_Z)],
        [x(vr::ROT_E0), x(vr::ROT_E1), x(vr::ROT_E2), x(vr::ROT_E3)],
        [x(vr::OMEGA_X), x(vr::OMEGA_Y), x(vr::OMEGA_Z)],
    );
    (
        kin,
        TerrainInput {
            height: x(vr::TERRAIN_HEIGHT),
            normal: [x(vr::NORMAL_X), x(vr::NORMAL_Y), x(vr::NORMAL_Z)],
            mu_scale: x(vr::TERRAIN_MU),
        },
        x(vr::TERRAIN_SURFACE) as i32,
    )
}

/// Run the rows: outputs at every row's time.
pub fn run(s: &Settings, rows: &[InputRow]) -> Result<Vec<[f64; N_OUTPUTS]>, String> {
    let set = ParamSet::from_file(&s.set_file).map_err(|e| e.to_string())?;
    let names: Vec<String> = set.surface_names().iter().map(|n| n.to_string()).collect();
    let load = if s.static_load > 0.0 {
        s.static_load
    } else {
        set.nominal_load()
    };
    let mut models = Vec::new();
    for n in &names {
        let pressure = (s.inflation_pressure > 0.0).then_some(s.inflation_pressure);
        let r = set.resolve_at(n, load, pressure).map_err(|e| e.to_string())?;
        models.push(TireModel::new(&r, ModelOptions::default()).map_err(|e| e.to_string())?);
    }
    let start = names
        .iter()
        .position(|n| *n == s.surface)
        .ok_or_else(|| format!("no surface {}", s.surface))?;
    let pick = |k: i32| if k < 0 { start } else { k as usize };
    let first = rows.first().ok_or("no input rows")?;
    let (kin, mut terrain, k) = kinematics(&first.values);
    terrain.mu_scale *= s.mu_scale;
    let mut tire = Tire::new(models[pick(k)], s.internal_step);
    let mut out = vec![outputs(&tire.initialize(&kin, &terrain).map_err(|e| e.to_string())?)];
    for w in rows.windows(2) {
        let (kin, mut terrain, k) = kinematics(&w[0].values);
        terrain.mu_scale *= s.mu_scale;
        tire.switch_model(models[pick(k)]);
        let h = w[1].time - w[0].time;
        out.push(outputs(
            &tire
                .step(&kin, &terrain, h)
                .map_err(|e| format!("t = {}: {e}", w[0].time))?,
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ring_model::host::HostOutput;

    /// The columns are the table's Real inputs (then `terrain.surface`) and Real outputs, with
    /// their start values; every output column is written.
    #[test]
    fn columns_follow_the_variable_table() {
        assert_eq!(INPUT_COLUMNS[0], "wheel.pos.x");
        assert_eq!(INPUT_COLUMNS[N_INPUTS - 1], "terrain.surface");
        assert_eq!(INPUT_DEFAULTS[input_column(vr::POS_Z)], crate::DEFAULT_WHEEL_Z);
        assert_eq!(INPUT_DEFAULTS[input_column(vr::TERRAIN_SURFACE)], -1.0);
        assert_eq!(OUTPUT_COLUMNS[0], "force.x");
        assert_eq!(OUTPUT_COLUMNS[N_OUTPUTS - 1], "wheel.camber");
        for (i, name) in INPUT_COLUMNS.iter().enumerate() {
            assert_eq!(input_column(fmi2_shell::vr_of(VARIABLES, name)), i);
        }
        let o = HostOutput {
            force: [1.0; 3],
            moment: [1.0; 3],
            heading: 1.0,
            camber: 1.0,
            tire: ring_model::TireOutput {
                fz_contact: 1.0,
                fx_contact: 1.0,
                fy_contact: 1.0,
                mz_contact: 1.0,
                kappa: 1.0,
                alpha: 1.0,
                sinkage: 1.0,
                loaded_radius: 1.0,
                rolling_radius: 1.0,
                ..Default::default()
            },
        };
        assert_eq!(outputs(&o), [1.0; N_OUTPUTS]);
    }
}

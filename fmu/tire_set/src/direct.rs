//! The reference `RigidRingTireSet` is checked against: `ring_model` driven directly (no FMI) —
//! one [`Tire`] per wheel on one [`DeformableTerrain`], stepped in wheel order with
//! [`Tire::step_on`] — from the same input table, with the same parameters.
//!
//! Semantics are those of a co-simulation master: outputs at `t_0` come from
//! `Tire::initialize` with the inputs of row 0; the step from `t_k` to `t_{k+1}` holds the
//! inputs of row `k`; the outputs at `t_{k+1}` are those of that step. Columns are the FMU's
//! variable names (`wheel[i].pos.x`, …, `wheel[i].terrain.surface`; outputs `wheel[i].force.x`
//! … `wheel[i].contact.max_pressure`).

use crate::wheel::{self, vr};
use crate::{variables, wheel_vr};
use fmi2_shell::{Start, Var};
use ring_model::deformable::library::SoilLibrary;
use ring_model::deformable::{Base, DeformableTerrain, Grid, HeightMap};
use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::model::{ModelOptions, TireModel};
use ring_model::paramfile::ParamSet;
use std::path::{Path, PathBuf};

/// The single tire's input variables of a wheel, in column order (the Real inputs, then
/// `terrain.surface`).
fn input_template() -> Vec<u32> {
    vr::REAL_INPUTS.chain([vr::TERRAIN_SURFACE]).collect()
}

/// The single tire's output variables of a wheel, in column order (the Real outputs, then the
/// three soil outputs).
fn output_template() -> Vec<u32> {
    vr::REAL_OUTPUTS
        .chain([vr::RUT_DEPTH, vr::CONTACT_LENGTH, vr::MAX_PRESSURE])
        .collect()
}

fn var(i: usize, r: u32) -> &'static Var {
    &variables()[wheel_vr(i, r) as usize]
}

/// Input columns of `n` wheels (wheel 0's first).
pub fn input_columns(n: usize) -> Vec<&'static str> {
    (0..n)
        .flat_map(|i| input_template().into_iter().map(move |r| var(i, r).name))
        .collect()
}

/// Output columns of `n` wheels (wheel 0's first).
pub fn output_columns(n: usize) -> Vec<&'static str> {
    (0..n)
        .flat_map(|i| output_template().into_iter().map(move |r| var(i, r).name))
        .collect()
}

/// Start values of the input columns of `n` wheels.
pub fn input_defaults(n: usize) -> Vec<f64> {
    (0..n)
        .flat_map(|i| {
            input_template().into_iter().map(move |r| match var(i, r).start {
                Start::Real(x) => x,
                Start::Integer(k) => k as f64,
                _ => f64::NAN,
            })
        })
        .collect()
}

/// One row of inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct InputRow {
    /// Time, s.
    pub time: f64,
    /// Values in [`input_columns`] order.
    pub values: Vec<f64>,
}

/// Run settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Parameter set file.
    pub set_file: PathBuf,
    /// Number of wheels.
    pub wheels: usize,
    /// Static load, N (0: nominal).
    pub static_load: f64,
    /// Internal step, s.
    pub internal_step: f64,
    /// Tire-wide friction scale.
    pub mu_scale: f64,
    /// Soil name.
    pub soil: String,
    /// Soil library file (None: the built-in library).
    pub library: Option<PathBuf>,
    /// Cell side, m.
    pub cell_size: f64,
    /// Flat terrain height, m.
    pub height: f64,
    /// Height-map file (None: flat).
    pub height_map: Option<PathBuf>,
}

impl Settings {
    /// The FMU's defaults for `wheels` wheels of set `set_file` on dense sand.
    pub fn new(set_file: PathBuf, wheels: usize) -> Self {
        Self {
            set_file,
            wheels,
            static_load: 0.0,
            internal_step: ring_model::integrate::DEFAULT_INTERNAL_STEP,
            mu_scale: 1.0,
            soil: "dense_sand".into(),
            library: None,
            cell_size: Grid::DEFAULT_CELL,
            height: 0.0,
            height_map: None,
        }
    }
}

/// Read an input CSV (a `time` column and any of [`input_columns`]; missing ones take their
/// defaults).
pub fn read_inputs(path: &Path, wheels: usize) -> Result<Vec<InputRow>, String> {
    let rows = wheel::read_table(path, &input_columns(wheels), &input_defaults(wheels))?;
    Ok(rows
        .into_iter()
        .map(|(time, values)| InputRow { time, values })
        .collect())
}

/// Wheel `i`'s kinematics, plane and surface input from a row.
fn wheel_inputs(values: &[f64], i: usize, mu_scale: f64) -> (WheelKinematics, TerrainInput, i32) {
    let per = input_template().len();
    let v = &values[i * per..(i + 1) * per];
    let kin = WheelKinematics::from_quaternion(
        [v[0], v[1], v[2]],
        [v[7], v[8], v[9]],
        [v[3], v[4], v[5], v[6]],
        [v[10], v[11], v[12]],
    );
    let terrain = TerrainInput {
        height: v[13],
        normal: [v[14], v[15], v[16]],
        mu_scale: v[17] * mu_scale,
    };
    (kin, terrain, v[18] as i32)
}

/// The models of every surface of the set, then the tire on the deformable terrain.
fn models(s: &Settings) -> Result<Vec<TireModel>, String> {
    let set = ParamSet::from_file(&s.set_file).map_err(|e| e.to_string())?;
    let load = if s.static_load > 0.0 {
        s.static_load
    } else {
        set.nominal_load()
    };
    let mut models = Vec::new();
    for n in set.surface_names() {
        let r = set.resolve(n, load).map_err(|e| e.to_string())?;
        models.push(TireModel::new(&r, ModelOptions::default()).map_err(|e| e.to_string())?);
    }
    let road = set.resolve("rigid_road", load).map_err(|e| e.to_string())?;
    models.push(TireModel::for_terrain(&road, ModelOptions::default()).map_err(|e| e.to_string())?);
    Ok(models)
}

fn terrain(s: &Settings) -> Result<DeformableTerrain, String> {
    let library = match &s.library {
        Some(p) => SoilLibrary::load(&p.to_string_lossy()).map_err(|e| e.to_string())?,
        None => SoilLibrary::builtin(),
    };
    let law = library.get(&s.soil).map_err(|e| e.to_string())?.law;
    let base = match &s.height_map {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            Base::Map(HeightMap::from_csv(&text, &p.display().to_string()).map_err(|e| e.to_string())?)
        }
        None => Base::Flat(s.height),
    };
    Ok(DeformableTerrain::new(
        Grid::new(law, s.cell_size, base).map_err(|e| e.to_string())?,
    ))
}

/// Run the rows: every wheel's outputs ([`output_columns`] order) at every row's time.
pub fn run(s: &Settings, rows: &[InputRow]) -> Result<Vec<Vec<f64>>, String> {
    let models = models(s)?;
    let deformable = models.len() - 1;
    let pick = |k: i32| if k < 0 { deformable } else { k as usize };
    let mut ground = terrain(s)?;
    let first = rows.first().ok_or("no input rows")?;
    let mut tires = Vec::with_capacity(s.wheels);
    let mut out = vec![Vec::new()];
    for i in 0..s.wheels {
        let (kin, t, k) = wheel_inputs(&first.values, i, s.mu_scale);
        let mut tire = Tire::new(models[pick(k)], s.internal_step);
        let o = tire.initialize(&kin, &t).map_err(|e| e.to_string())?;
        out[0].extend(wheel::outputs(&o));
        out[0].extend(wheel::soil_outputs(&tire.soil_patch()));
        tires.push(tire);
    }
    for w in rows.windows(2) {
        let h = w[1].time - w[0].time;
        let mut row = Vec::with_capacity(out[0].len());
        for (i, tire) in tires.iter_mut().enumerate() {
            let (kin, t, k) = wheel_inputs(&w[0].values, i, s.mu_scale);
            tire.switch_model(models[pick(k)]);
            let o = tire
                .step_on(&kin, &t, h, &mut ground)
                .map_err(|e| format!("t = {}, wheel {i}: {e}", w[0].time))?;
            row.extend(wheel::outputs(&o));
            row.extend(wheel::soil_outputs(&tire.soil_patch()));
        }
        out.push(row);
    }
    Ok(out)
}

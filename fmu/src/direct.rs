//! The reference the FMU is checked against: `ring_model` driven directly (no FMI), from the
//! same input table, with the same parameters and internal step.
//!
//! Semantics are those of a co-simulation master: outputs at `t_0` come from
//! `Tire::initialize` with the inputs of row 0; the step from `t_k` to `t_{k+1}` holds the
//! inputs of row `k`; the outputs at `t_{k+1}` are those of that step.

use ring_model::host::{HostOutput, TerrainInput, Tire, WheelKinematics};
use ring_model::model::{ModelOptions, TireModel};
use ring_model::paramfile::ParamSet;
use std::path::Path;

/// Input columns (the FMU's input names), in the order of [`InputRow::values`].
pub const INPUT_COLUMNS: [&str; 19] = [
    "wheel.pos.x",
    "wheel.pos.y",
    "wheel.pos.z",
    "wheel.rot.e0",
    "wheel.rot.e1",
    "wheel.rot.e2",
    "wheel.rot.e3",
    "wheel.lin_vel.x",
    "wheel.lin_vel.y",
    "wheel.lin_vel.z",
    "wheel.ang_vel.x",
    "wheel.ang_vel.y",
    "wheel.ang_vel.z",
    "terrain.height",
    "terrain.normal.x",
    "terrain.normal.y",
    "terrain.normal.z",
    "terrain.mu_scale",
    "terrain.surface",
];

/// Defaults of the input columns (the FMU's start values).
pub const INPUT_DEFAULTS: [f64; 19] = [
    0.0,
    0.0,
    crate::DEFAULT_WHEEL_Z,
    1.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    1.0,
    1.0,
    -1.0,
];

/// Output columns, in the order [`outputs`] gives them.
pub const OUTPUT_COLUMNS: [&str; 17] = [
    "force.x",
    "force.y",
    "force.z",
    "moment.x",
    "moment.y",
    "moment.z",
    "contact.fz",
    "contact.fx",
    "contact.fy",
    "contact.mz",
    "slip.kappa",
    "slip.alpha",
    "contact.sinkage",
    "radius.loaded",
    "radius.rolling",
    "wheel.heading",
    "wheel.camber",
];

/// One row of inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputRow {
    /// Time, s.
    pub time: f64,
    /// Values in [`INPUT_COLUMNS`] order.
    pub values: [f64; 19],
}

/// The output values of a host output, in [`OUTPUT_COLUMNS`] order.
pub fn outputs(o: &HostOutput) -> [f64; 17] {
    let t = &o.tire;
    [
        o.force[0],
        o.force[1],
        o.force[2],
        o.moment[0],
        o.moment[1],
        o.moment[2],
        t.fz_contact,
        t.fx_contact,
        t.fy_contact,
        t.mz_contact,
        t.kappa,
        t.alpha,
        t.sinkage,
        t.loaded_radius,
        t.rolling_radius,
        o.heading,
        o.camber,
    ]
}

/// Run settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Parameter set file.
    pub set_file: std::path::PathBuf,
    /// Starting surface.
    pub surface: String,
    /// Static load, N (0: nominal).
    pub static_load: f64,
    /// Internal step, s.
    pub internal_step: f64,
    /// Tire-wide friction scale.
    pub mu_scale: f64,
}

/// Read an input CSV (a `time` column and any of [`INPUT_COLUMNS`]; missing ones take their
/// defaults).
pub fn read_inputs(path: &Path) -> Result<Vec<InputRow>, String> {
    let mut rd = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let headers = rd.headers().map_err(|e| e.to_string())?.clone();
    let col = |name: &str| headers.iter().position(|h| h.trim() == name);
    let t_col = col("time").ok_or_else(|| format!("{}: no `time` column", path.display()))?;
    let cols: Vec<Option<usize>> = INPUT_COLUMNS.iter().map(|n| col(n)).collect();
    let mut rows = Vec::new();
    for rec in rd.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        let num = |i: usize| {
            rec.get(i)
                .unwrap_or("")
                .trim()
                .parse::<f64>()
                .map_err(|e| format!("{}: {e} in `{}`", path.display(), rec.get(i).unwrap_or("")))
        };
        let mut values = INPUT_DEFAULTS;
        for (k, c) in cols.iter().enumerate() {
            if let Some(c) = c {
                values[k] = num(*c)?;
            }
        }
        rows.push(InputRow {
            time: num(t_col)?,
            values,
        });
    }
    Ok(rows)
}

fn kinematics(v: &[f64; 19]) -> (WheelKinematics, TerrainInput, i32) {
    let kin = WheelKinematics::from_quaternion(
        [v[0], v[1], v[2]],
        [v[7], v[8], v[9]],
        [v[3], v[4], v[5], v[6]],
        [v[10], v[11], v[12]],
    );
    (
        kin,
        TerrainInput {
            height: v[13],
            normal: [v[14], v[15], v[16]],
            mu_scale: v[17],
        },
        v[18] as i32,
    )
}

/// Run the rows: outputs at every row's time.
pub fn run(s: &Settings, rows: &[InputRow]) -> Result<Vec<[f64; 17]>, String> {
    let set = ParamSet::from_file(&s.set_file).map_err(|e| e.to_string())?;
    let names: Vec<String> = set.surface_names().iter().map(|n| n.to_string()).collect();
    let load = if s.static_load > 0.0 {
        s.static_load
    } else {
        set.nominal_load()
    };
    let mut models = Vec::new();
    for n in &names {
        let r = set.resolve(n, load).map_err(|e| e.to_string())?;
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

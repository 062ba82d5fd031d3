//! # tire_set_fmu: a vehicle's rigid ring tires on one deformable terrain, as an FMI 2.0
//! co-simulation FMU (`RigidRingTireSet`)
//!
//! Up to [`MAX_WHEELS`] wheels (`wheel_count` of them), each a [`ring_model::host::Tire`] of the
//! same parameter set, all pressing one shared [`ring_model::deformable::DeformableTerrain`]: a
//! wheel running in another's rut meets the soil that wheel compacted. Each wheel has the inputs
//! and outputs of the single-tire FMU `RigidRingTire`, named `wheel[i].…` (`wheel[i].pos.x`,
//! `wheel[i].force.z`, `wheel[i].contact.sinkage`, `wheel[i].contact.rut_depth`, …; i from 0),
//! derived from that FMU's table ([`wheel::VARIABLES`]) so the two cannot drift apart.
//!
//! Each communication step holds the inputs and steps the wheels in index order (0 first) with
//! [`ring_model::host::Tire::step_on`]; a run is deterministic bit for bit. A wheel's
//! `wheel[i].terrain.surface` input chooses what it rolls on: `-1` (the default) the deformable
//! terrain, `k ≥ 0` the k-th surface of the set (rigid road, the thesis's soil springs) as the
//! plane of its `wheel[i].terrain.*` inputs; a change rolls from one onto the other over a
//! contact length. The terrain's cells are part of the FMU state (get, set, serialize).

#[path = "../../src/wheel.rs"]
pub mod wheel;

pub mod direct;

use fmi2_shell::ser::{Put, Reader};
use fmi2_shell::{Causality, Env, Kind, Model, ModelInfo, Start, StepFailure, Values, Var, Variability};
use ring_model::deformable::DeformableTerrain;
use std::sync::OnceLock;
use wheel::{TerrainSpec, TerrainVrs, TireModels, WheelInputs, WheelRun, WheelVrs, vr};

/// Most wheels one instance carries (a three-axle truck with twin tires on the rear axles has 10).
pub const MAX_WHEELS: usize = 12;

/// The single tire's variables each wheel has, in the order of a wheel's block.
const WHEEL_TEMPLATE: [u32; WHEEL_BLOCK] = {
    let mut t = [0; WHEEL_BLOCK];
    let mut i = 0;
    let mut r = *vr::REAL_INPUTS.start();
    while r <= *vr::REAL_INPUTS.end() {
        t[i] = r;
        i += 1;
        r += 1;
    }
    t[i] = vr::TERRAIN_SURFACE;
    i += 1;
    r = *vr::REAL_OUTPUTS.start();
    while r <= *vr::REAL_OUTPUTS.end() {
        t[i] = r;
        i += 1;
        r += 1;
    }
    let tail = [
        vr::RUT_DEPTH,
        vr::CONTACT_LENGTH,
        vr::MAX_PRESSURE,
        vr::IN_CONTACT,
        vr::SURFACE_ACTIVE,
    ];
    let mut k = 0;
    while k < tail.len() {
        t[i] = tail[k];
        i += 1;
        k += 1;
    }
    assert!(i == WHEEL_BLOCK);
    t
};

/// Variables per wheel: the Real inputs, `terrain.surface`, the Real outputs, the three soil
/// outputs, `contact.in_contact` and `surface.active`.
pub const WHEEL_BLOCK: usize = wheel::N_REAL_INPUTS + 1 + wheel::N_REAL_OUTPUTS + 5;

/// The single tire's parameters and calculated parameters this FMU has too, in table order.
const SHARED_GLOBALS: [u32; 14] = [
    vr::PARAMETER_SET,
    vr::PARAMETER_FILE,
    vr::STATIC_LOAD,
    vr::INFLATION_PRESSURE,
    vr::INTERNAL_STEP,
    vr::MU_SCALE,
    vr::TERRAIN_SOIL,
    vr::SOIL_LIBRARY,
    vr::TERRAIN_CELL_SIZE,
    vr::TERRAIN_BASE_HEIGHT,
    vr::TERRAIN_HEIGHT_MAP,
    vr::TIRE_STATIC_LOAD,
    vr::TIRE_PRESSURE,
    vr::TIRE_R0,
];

/// Value references of the variables that are not per wheel.
pub mod gvr {
    /// `parameter_set`.
    pub const PARAMETER_SET: u32 = 0;
    /// `parameter_file`.
    pub const PARAMETER_FILE: u32 = 1;
    /// `static_load`.
    pub const STATIC_LOAD: u32 = 2;
    /// `inflation_pressure`.
    pub const INFLATION_PRESSURE: u32 = 3;
    /// `internal_step`.
    pub const INTERNAL_STEP: u32 = 4;
    /// `mu_scale`.
    pub const MU_SCALE: u32 = 5;
    /// `terrain_soil`.
    pub const TERRAIN_SOIL: u32 = 6;
    /// `soil_library`.
    pub const SOIL_LIBRARY: u32 = 7;
    /// `terrain_cell_size`.
    pub const TERRAIN_CELL_SIZE: u32 = 8;
    /// `terrain_height`.
    pub const TERRAIN_HEIGHT: u32 = 9;
    /// `terrain_height_map`.
    pub const TERRAIN_HEIGHT_MAP: u32 = 10;
    /// `tire.static_load`.
    pub const TIRE_STATIC_LOAD: u32 = 11;
    /// `tire.inflation_pressure`.
    pub const TIRE_PRESSURE: u32 = 12;
    /// `tire.unloaded_radius`.
    pub const TIRE_R0: u32 = 13;
    /// `wheel_count`.
    pub const WHEEL_COUNT: u32 = 14;
    /// `terrain.tiles`.
    pub const TERRAIN_TILES: u32 = 15;
    /// The first wheel's first variable.
    pub const FIRST_WHEEL: u32 = 16;
}

/// The value reference of the variable of wheel `i` that is the single tire's `single_vr`.
pub fn wheel_vr(i: usize, single_vr: u32) -> u32 {
    let k = WHEEL_TEMPLATE
        .iter()
        .position(|&r| r == single_vr)
        .expect("a variable of the wheel template");
    gvr::FIRST_WHEEL + (i * WHEEL_BLOCK + k) as u32
}

/// Where wheel `i`'s variables are.
pub fn wheel_vrs(i: usize) -> WheelVrs {
    let w = WheelVrs::TIRE;
    WheelVrs {
        first_input: wheel_vr(i, w.first_input),
        surface: wheel_vr(i, w.surface),
        first_output: wheel_vr(i, w.first_output),
        soil: w.soil.map(|r| wheel_vr(i, r)),
        in_contact: wheel_vr(i, w.in_contact),
        active: wheel_vr(i, w.active),
    }
}

/// The terrain parameters' value references.
const TERRAIN_VRS: TerrainVrs = TerrainVrs {
    soil: gvr::TERRAIN_SOIL,
    library: gvr::SOIL_LIBRARY,
    cell: gvr::TERRAIN_CELL_SIZE,
    height: gvr::TERRAIN_HEIGHT,
    height_map: gvr::TERRAIN_HEIGHT_MAP,
};

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// Wheel `i`'s copy of the single tire's variable `v`: `wheel.pos.x` → `wheel[i].pos.x`,
/// `force.x` → `wheel[i].force.x`.
fn wheel_variable(i: usize, v: &Var) -> Var {
    let tail = v.name.strip_prefix("wheel.").unwrap_or(v.name);
    let mut w = Var {
        name: leak(format!("wheel[{i}].{tail}")),
        ..*v
    };
    if v.name == "terrain.surface" {
        w.description = "Surface under the wheel: -1 the deformable terrain; k >= 0 the k-th surface of the set in file order (shipped sets: 0 rigid_road, 1 dense_sand with the thesis's soil springs), the plane of the wheel's terrain.* inputs";
    }
    w
}

fn build_table() -> Vec<Var> {
    let single = wheel::VARIABLES;
    let mut t: Vec<Var> = SHARED_GLOBALS.iter().map(|&r| single[r as usize]).collect();
    let soil = &mut t[gvr::TERRAIN_SOIL as usize];
    soil.start = Start::String("dense_sand");
    soil.description =
        "Soil of the shared deformable terrain, a name of the soil library (dense_sand, loose_sand, ...)";
    t.push(Var {
        name: "wheel_count",
        kind: Kind::Integer,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        start: Start::Integer(2),
        unit: "",
        min: Some(1.0),
        max: Some(MAX_WHEELS as f64),
        description: "Number of wheels: wheel[0] … wheel[wheel_count - 1] are stepped (in that order), the others' variables are unused",
    });
    t.push(Var::integer_output(
        "terrain.tiles",
        "Tiles of 16 x 16 cells the wheels have touched (the terrain's memory grows with them)",
    ));
    assert_eq!(t.len(), gvr::FIRST_WHEEL as usize);
    for i in 0..MAX_WHEELS {
        t.extend(WHEEL_TEMPLATE.iter().map(|&r| wheel_variable(i, &single[r as usize])));
    }
    t
}

/// The variable table of `RigidRingTireSet` (built once).
pub fn variables() -> &'static [Var] {
    static TABLE: OnceLock<Vec<Var>> = OnceLock::new();
    TABLE.get_or_init(build_table)
}

static INFO: ModelInfo = ModelInfo {
    model_name: "RigidRingTireSet",
    model_identifier: "RigidRingTireSet",
    description: "Up to 12 off-road rigid ring truck tires (ring_model crate) on one shared deformable terrain (Bekker-Wong loading, Wong's unloading-reloading, Mohr-Coulomb / Janosi-Hanamoto shear): per wheel global-frame wheel-centre kinematics in, wheel-centre force and moment, sinkage and rut depth out",
    author: "ring_model project",
    version: env!("CARGO_PKG_VERSION"),
    license: "MIT OR Apache-2.0",
    generation_tool: concat!("tire_set_fmu ", env!("CARGO_PKG_VERSION"), " (fmi2_shell)"),
    units: wheel::UNITS,
    default_experiment: (0.0, 1.0, 1e-3),
};

/// The parameters the built models and terrain depend on.
#[derive(Debug, Clone, PartialEq)]
struct Key {
    set: String,
    file: String,
    static_load: u64,
    inflation_pressure: u64,
    internal_step: u64,
    terrain: TerrainSpec,
    count: i32,
}

impl Key {
    fn of(v: &Values) -> Self {
        Self {
            set: v.s(gvr::PARAMETER_SET),
            file: v.s(gvr::PARAMETER_FILE),
            static_load: v.r(gvr::STATIC_LOAD).to_bits(),
            inflation_pressure: v.r(gvr::INFLATION_PRESSURE).to_bits(),
            internal_step: v.r(gvr::INTERNAL_STEP).to_bits(),
            terrain: TerrainSpec::of(v, &TERRAIN_VRS),
            count: v.int[gvr::WHEEL_COUNT as usize],
        }
    }
}

/// The models of every surface (the deformable terrain's last) and the untouched terrain.
#[derive(Debug, Clone)]
struct Built {
    key: Key,
    models: TireModels,
    internal_step: f64,
    terrain: DeformableTerrain,
    count: usize,
}

impl Built {
    fn new(v: &Values, env: &Env) -> Result<Self, String> {
        let key = Key::of(v);
        let count = usize::try_from(key.count)
            .ok()
            .filter(|n| (1..=MAX_WHEELS).contains(n))
            .ok_or_else(|| format!("wheel_count = {} must be within 1 … {MAX_WHEELS}", key.count))?;
        if key.terrain.soil.is_empty() {
            return Err("terrain_soil is empty: name a soil of the library (dense_sand, loose_sand, ...)".into());
        }
        let set = wheel::load_set(&key.set, &key.file, env)?;
        let models = TireModels::new(&set, v.r(gvr::STATIC_LOAD), v.r(gvr::INFLATION_PRESSURE), true, env)?;
        let terrain = key.terrain.build(env)?;
        let internal_step = v.r(gvr::INTERNAL_STEP);
        env.event(&format!(
            "{count} wheels of {}",
            models.describe(&set, "", internal_step)
        ));
        Ok(Self {
            key,
            models,
            internal_step,
            terrain,
            count,
        })
    }

    /// Index of the deformable terrain among the surfaces (what `-1` selects).
    fn deformable(&self) -> usize {
        self.models.models.len() - 1
    }

    /// Every wheel's inputs and surface, checked before any wheel moves.
    fn read_all(&self, v: &Values, into: &mut Vec<(WheelInputs, usize)>) -> Result<(), String> {
        into.clear();
        let table = variables();
        for i in 0..self.count {
            let w = wheel_vrs(i);
            let inp = wheel::read_inputs(v, table, &w, v.r(gvr::MU_SCALE))?;
            let name = table[w.surface as usize].name;
            let k = self.models.surface_index(name, inp.surface, self.deformable())?;
            into.push((inp, k));
        }
        Ok(())
    }
}

/// The model behind the FMU: the built models, the wheels and the terrain they share.
#[derive(Debug, Clone, Default)]
pub struct TireSetFmu {
    built: Option<Built>,
    wheels: Vec<WheelRun>,
    terrain: Option<DeformableTerrain>,
    /// The inputs of the step being taken (kept, so a step allocates nothing).
    scratch: Vec<(WheelInputs, usize)>,
}

impl TireSetFmu {
    fn ensure_built(&mut self, v: &Values, env: &Env) -> Result<&Built, String> {
        let key = Key::of(v);
        wheel::rebuilt(&mut self.built, |b| b.key == key, || Built::new(v, env))
    }
}

fn write_tiles(v: &mut Values, t: &DeformableTerrain) {
    v.int[gvr::TERRAIN_TILES as usize] = t.grid.tiles() as i32;
}

impl Model for TireSetFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn variables() -> &'static [Var] {
        variables()
    }

    fn new() -> Self {
        Self::default()
    }

    fn initialize(&mut self, v: &mut Values, env: &Env) -> Result<(), String> {
        let mut scratch = std::mem::take(&mut self.scratch);
        let b = self.ensure_built(v, env)?;
        b.read_all(v, &mut scratch)?;
        let mut wheels = Vec::with_capacity(b.count);
        for (i, (inp, k)) in scratch.iter().enumerate() {
            let (run, out) =
                WheelRun::start(&b.models, *k, b.internal_step, inp).map_err(|e| format!("wheel[{i}]: {e}"))?;
            wheel::write_outputs(v, &wheel_vrs(i), &out, &run.tire.soil_patch(), *k);
            wheels.push(run);
        }
        v.set_r(gvr::TIRE_STATIC_LOAD, b.models.load);
        v.set_r(gvr::TIRE_PRESSURE, b.models.pressure);
        v.set_r(gvr::TIRE_R0, b.models.r0);
        write_tiles(v, &b.terrain);
        self.terrain = Some(b.terrain.clone());
        self.wheels = wheels;
        self.scratch = scratch;
        Ok(())
    }

    fn step(&mut self, v: &mut Values, _time: f64, h: f64, env: &Env) -> Result<(), StepFailure> {
        let (Some(b), Some(terrain)) = (self.built.as_ref(), self.terrain.as_mut()) else {
            return Err(StepFailure::Error("internal: stepping before initialization".into()));
        };
        wheel::check_step_size(h, b.internal_step)?;
        b.read_all(v, &mut self.scratch).map_err(StepFailure::Discard)?;
        for (i, (run, (inp, k))) in self.wheels.iter_mut().zip(&self.scratch).enumerate() {
            let out = run.step(&b.models, *k, inp, h, Some(terrain), env).map_err(|e| {
                match wheel::step_failure(&e, true) {
                    StepFailure::Error(m) => StepFailure::Error(format!("wheel[{i}]: {m}")),
                    f => f,
                }
            })?;
            wheel::write_outputs(v, &wheel_vrs(i), &out, &run.tire.soil_patch(), *k);
        }
        write_tiles(v, terrain);
        Ok(())
    }

    fn write_state(&self, out: &mut Vec<u8>) {
        match &self.terrain {
            None => out.put_u8(0),
            Some(t) => {
                out.put_u8(1);
                out.put_u32(self.wheels.len() as u32);
                for w in &self.wheels {
                    w.write(out);
                }
                wheel::write_terrain(t, out);
            }
        }
    }

    fn read_state(&mut self, input: &mut Reader, v: &Values, env: &Env) -> Result<(), String> {
        if input.u8()? == 0 {
            self.wheels.clear();
            self.terrain = None;
            return Ok(());
        }
        let b = self.ensure_built(v, env)?;
        let n = input.u32()? as usize;
        if n != b.count {
            return Err(format!(
                "serialized state of {n} wheels, but wheel_count is {}",
                b.count
            ));
        }
        let mut wheels = Vec::with_capacity(n);
        for _ in 0..n {
            wheels.push(WheelRun::read(input, &b.models, b.internal_step)?);
        }
        let mut terrain = b.terrain.clone();
        wheel::read_terrain(&mut terrain, input)?;
        self.wheels = wheels;
        self.terrain = Some(terrain);
        Ok(())
    }
}

/// Build `RigidRingTireSet.fmu` at `out` from the shared library `so`.
pub fn package(out: &std::path::Path, so: &std::path::Path) -> Result<(), String> {
    fmi2_shell::package::write_fmu::<TireSetFmu>(out, so, &wheel::resource_files()?)
}

/// File name of this crate's shared library.
pub fn cdylib_name() -> String {
    fmi2_shell::package::cdylib_file_name(env!("CARGO_PKG_NAME"))
}

fmi2_shell::export_fmi2!(TireSetFmu);
fmi3_shell::export_fmi3!(TireSetFmu);

/// Build the FMI 3.0 `RigidRingTireSet3.fmu` at `out` from the shared library `so` (the same
/// binary as the 2.0 FMU's: it exports both standards' functions).
pub fn package3(out: &std::path::Path, so: &std::path::Path) -> Result<(), String> {
    fmi3_shell::write_fmu::<TireSetFmu>(out, so, &wheel::resource_files()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each wheel's block holds the single tire's variables under `wheel[i].`, with their kinds,
    /// causalities and units, and the value references the code uses point at them.
    #[test]
    fn wheel_blocks_follow_the_single_tire_table() {
        let t = variables();
        assert_eq!(t.len(), gvr::FIRST_WHEEL as usize + MAX_WHEELS * WHEEL_BLOCK);
        assert_eq!(t[gvr::WHEEL_COUNT as usize].name, "wheel_count");
        assert_eq!(t[gvr::TERRAIN_TILES as usize].name, "terrain.tiles");
        assert_eq!(t[gvr::TIRE_R0 as usize].name, "tire.unloaded_radius");
        assert_eq!(t[gvr::TERRAIN_HEIGHT_MAP as usize].name, "terrain_height_map");
        assert_eq!(t[wheel_vr(0, vr::POS_X) as usize].name, "wheel[0].pos.x");
        assert_eq!(t[wheel_vr(11, vr::FORCE_Z) as usize].name, "wheel[11].force.z");
        assert_eq!(
            t[wheel_vr(3, vr::RUT_DEPTH) as usize].name,
            "wheel[3].contact.rut_depth"
        );
        assert_eq!(t[wheel_vr(1, vr::HEADING) as usize].name, "wheel[1].heading");
        for (i, r) in [(0, vr::TERRAIN_MU), (5, vr::CAMBER), (11, vr::SURFACE_ACTIVE)] {
            let (a, b) = (&t[wheel_vr(i, r) as usize], &wheel::VARIABLES[r as usize]);
            assert_eq!((a.kind, a.causality, a.unit), (b.kind, b.causality, b.unit));
        }
        let names: std::collections::HashSet<&str> = t.iter().map(|v| v.name).collect();
        assert_eq!(names.len(), t.len(), "names are unique");
    }
}

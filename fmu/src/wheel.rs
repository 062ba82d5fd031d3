//! One tire's interface, shared by both FMUs: the variable table of `RigidRingTire` (each wheel of
//! `RigidRingTireSet` has the same inputs and outputs, named `wheel[i].…`), and the code that finds
//! a parameter set and a soil in the FMU's resources, builds the tire models and a deformable
//! terrain, reads one wheel's inputs, steps it and writes its outputs.
//!
//! This file is compiled into both FMU crates (`ring_fmu` and `tire_set_fmu`, which includes it
//! by path): each FMU binary exports the FMI functions of its own model, so neither can link the
//! other.

use fmi2_shell::ser::{Put, Reader};
use fmi2_shell::{Env, StepFailure, Unit, Values, Var, Variability, vr_of};
use ring_model::deformable::library::SoilLibrary;
use ring_model::deformable::{Base, DeformableTerrain, Grid, HeightMap, SoilPatch};
use ring_model::host::{HostOutput, Snapshot, StepError, TerrainInput, Tire, WheelKinematics};
use ring_model::model::{ModelOptions, TireModel};
use ring_model::paramfile::ParamSet;
use std::path::{Path, PathBuf};

/// Default wheel-centre height, m: above the unloaded radius of the shipped sets (0.546 m), so
/// an FMU run with default inputs is a wheel in the air (zero force), never a buried one.
pub const DEFAULT_WHEEL_Z: f64 = 0.6;

/// The variable table of `RigidRingTire`.
pub static VARIABLES: &[Var] = &[
    // ---- parameters
    Var::string_parameter(
        "parameter_set",
        ring_model::paramfile::DEFAULT_SET,
        "Parameter set by name: resources/param_sets/<name>.toml inside the FMU (ignored when parameter_file is given)",
    ),
    Var::string_parameter(
        "parameter_file",
        "",
        "Parameter set file (TOML, ring_model format): an absolute path, or a path relative to the FMU's resources/ folder; empty: use parameter_set",
    ),
    Var::string_parameter(
        "surface",
        "rigid_road",
        "Surface of the set to start on (rigid_road, dense_sand, ...); see terrain.surface for switching at run time",
    ),
    Var::real_parameter(
        "static_load",
        "N",
        Variability::Fixed,
        0.0,
        Some(0.0),
        Some(1e6),
        "Static vertical load the set's tables are interpolated at; 0: the set's nominal load",
    ),
    Var::real_parameter(
        "inflation_pressure",
        "Pa",
        Variability::Fixed,
        0.0,
        Some(0.0),
        Some(2e6),
        "Inflation pressure the set's tables are interpolated at (bilinear in load and pressure), for a set tabulated over pressure; refused outside the set's table; 0: the set's nominal pressure",
    ),
    Var::real_parameter(
        "internal_step",
        "s",
        Variability::Fixed,
        ring_model::integrate::DEFAULT_INTERNAL_STEP,
        Some(1e-6),
        Some(2e-3),
        "Largest internal RK4 step: each communication step is split into the fewest equal sub-steps not longer than this",
    ),
    Var::real_parameter(
        "mu_scale",
        "",
        Variability::Tunable,
        1.0,
        Some(0.0),
        Some(10.0),
        "Friction scale of the whole tire (like LMUX/LMUY); multiplies terrain.mu_scale",
    ),
    // ---- calculated parameters
    Var::real_calculated(
        "tire.static_load",
        "N",
        "Static load the set was resolved at (static_load, or the nominal load, clamped to the set's table)",
    ),
    Var::real_calculated(
        "tire.inflation_pressure",
        "Pa",
        "Inflation pressure the set was resolved at (inflation_pressure, or the nominal one; 0 for a set tabulated at one pressure)",
    ),
    Var::real_calculated("tire.unloaded_radius", "m", "Unloaded radius R0 of the tire"),
    // ---- inputs: wheel centre (rim) in the global frame (ISO 8855: x forward, y left, z up)
    Var::real_input("wheel.pos.x", "m", 0.0, "Wheel-centre position x, global"),
    Var::real_input("wheel.pos.y", "m", 0.0, "Wheel-centre position y, global"),
    Var::real_input("wheel.pos.z", "m", DEFAULT_WHEEL_Z, "Wheel-centre height z, global"),
    Var::real_input(
        "wheel.rot.e0",
        "",
        1.0,
        "Wheel orientation quaternion, scalar part (body y axis = spin axis; identity: heading +x, upright)",
    ),
    Var::real_input("wheel.rot.e1", "", 0.0, "Wheel orientation quaternion, x part"),
    Var::real_input("wheel.rot.e2", "", 0.0, "Wheel orientation quaternion, y part"),
    Var::real_input("wheel.rot.e3", "", 0.0, "Wheel orientation quaternion, z part"),
    Var::real_input("wheel.lin_vel.x", "m/s", 0.0, "Wheel-centre velocity x, global"),
    Var::real_input("wheel.lin_vel.y", "m/s", 0.0, "Wheel-centre velocity y, global"),
    Var::real_input("wheel.lin_vel.z", "m/s", 0.0, "Wheel-centre velocity z, global"),
    Var::real_input("wheel.ang_vel.x", "rad/s", 0.0, "Wheel angular velocity x, global"),
    Var::real_input(
        "wheel.ang_vel.y",
        "rad/s",
        0.0,
        "Wheel angular velocity y, global (spin of a wheel heading +x)",
    ),
    Var::real_input("wheel.ang_vel.z", "rad/s", 0.0, "Wheel angular velocity z, global"),
    // ---- inputs: terrain under the wheel
    Var::real_input(
        "terrain.height",
        "m",
        0.0,
        "Terrain height under the wheel centre, global z",
    ),
    Var::real_input(
        "terrain.normal.x",
        "",
        0.0,
        "Terrain normal x, global (need not be unit length; z must be positive)",
    ),
    Var::real_input("terrain.normal.y", "", 0.0, "Terrain normal y, global"),
    Var::real_input("terrain.normal.z", "", 1.0, "Terrain normal z, global"),
    Var::real_input(
        "terrain.mu_scale",
        "",
        1.0,
        "Local friction scale of the terrain (1: the set's friction)",
    ),
    Var::integer_input(
        "terrain.surface",
        -1,
        Some(-1.0),
        "Surface under the wheel: -1 the surface parameter; k >= 0 the k-th surface of the set in file order (shipped sets: 0 rigid_road, 1 dense_sand)",
    ),
    // ---- outputs: loads of the tire on the wheel at its centre, global frame
    Var::real_output(
        "force.x",
        "N",
        "Force of the tire on the wheel at the wheel centre, global x",
    ),
    Var::real_output(
        "force.y",
        "N",
        "Force of the tire on the wheel at the wheel centre, global y",
    ),
    Var::real_output(
        "force.z",
        "N",
        "Force of the tire on the wheel at the wheel centre, global z",
    ),
    Var::real_output("moment.x", "N.m", "Moment of the tire on the wheel, global x"),
    Var::real_output("moment.y", "N.m", "Moment of the tire on the wheel, global y"),
    Var::real_output("moment.z", "N.m", "Moment of the tire on the wheel, global z"),
    // ---- outputs: diagnostics (wheel C frame: x along the heading, y left, z up)
    Var::real_output("contact.fz", "N", "Normal contact force"),
    Var::real_output(
        "contact.fx",
        "N",
        "Longitudinal contact force (C frame, includes soil motion resistance)",
    ),
    Var::real_output("contact.fy", "N", "Lateral contact force (C frame)"),
    Var::real_output("contact.mz", "N.m", "Aligning moment of the contact"),
    Var::real_output(
        "slip.kappa",
        "",
        "Longitudinal slip ratio -V_sx/|V_x| (|V_x| floored at the model's low speed)",
    ),
    Var::real_output("slip.alpha", "rad", "Slip angle atan(-V_sy/|V_x|)"),
    Var::real_output("contact.sinkage", "m", "Soil sinkage (0 on rigid road)"),
    Var::real_output(
        "radius.loaded",
        "m",
        "Loaded radius: wheel-centre height above the (sunk) contact surface along its normal",
    ),
    Var::real_output("radius.rolling", "m", "Effective rolling radius R_e"),
    Var::real_output(
        "wheel.heading",
        "rad",
        "Heading of the wheel's C frame (yaw of its x axis from global x)",
    ),
    Var::real_output("wheel.camber", "rad", "Camber (inclination) angle"),
    Var::boolean_output("contact.in_contact", "The tire touches the terrain"),
    Var::integer_output(
        "surface.active",
        "Index of the surface in use (file order of the set's surfaces)",
    ),
    // ---- the deformable terrain (ring_model::deformable): parameters, then the patch's outputs
    Var::string_parameter(
        "terrain_soil",
        "",
        "Soil of a deformable terrain of the wheel's own (a name of the soil library: dense_sand, loose_sand, ...); empty: none. The terrain is the surface after the set's (terrain.surface = their count, shipped sets 2; surface = \"deformable\" to start on it)",
    ),
    Var::string_parameter(
        "soil_library",
        "",
        "Soil library file (TOML, ring_model::deformable::library format): an absolute path or a path relative to the FMU's resources/ folder; empty: the built-in library (param_sets/terrains/soils.toml)",
    ),
    Var::real_parameter(
        "terrain_cell_size",
        "m",
        Variability::Fixed,
        Grid::DEFAULT_CELL,
        Some(Grid::CELL_RANGE.0),
        Some(Grid::CELL_RANGE.1),
        "Side of the deformable terrain's square cells (the default from ring_model's cell-size study: sinkage and motion resistance within 0.15 % of those at 5 mm)",
    ),
    Var::real_parameter(
        "terrain_height",
        "m",
        Variability::Fixed,
        0.0,
        Some(-1e4),
        Some(1e4),
        "Undisturbed height of a flat deformable terrain, global z (without terrain_height_map)",
    ),
    Var::string_parameter(
        "terrain_height_map",
        "",
        "Undisturbed surface of the deformable terrain as a height-map CSV (header x0_m,y0_m,spacing_m,nx,ny, its values, then ny rows of nx heights in m): an absolute path or relative to resources/; empty: flat at terrain_height",
    ),
    Var::real_output(
        "contact.rut_depth",
        "m",
        "Rut depth the deformable terrain keeps just behind the patch (0 off it)",
    ),
    Var::real_output(
        "contact.length",
        "m",
        "Contact length of the patch on the deformable terrain along the heading (0 off it)",
    ),
    Var::real_output(
        "contact.max_pressure",
        "Pa",
        "Largest soil pressure in the patch on the deformable terrain (0 off it)",
    ),
];

macro_rules! vr {
    ($($c:ident = $n:literal),* $(,)?) => { $( #[doc = concat!("Value reference of `", $n, "`.")] pub const $c: u32 = vr_of(VARIABLES, $n); )* };
}

/// Value references by name (checked against the table at compile time).
pub mod vr {
    use super::*;
    vr! {
        PARAMETER_SET = "parameter_set", PARAMETER_FILE = "parameter_file", SURFACE = "surface",
        STATIC_LOAD = "static_load", INFLATION_PRESSURE = "inflation_pressure",
        INTERNAL_STEP = "internal_step", MU_SCALE = "mu_scale",
        TIRE_STATIC_LOAD = "tire.static_load", TIRE_PRESSURE = "tire.inflation_pressure",
        TIRE_R0 = "tire.unloaded_radius",
        POS_X = "wheel.pos.x", POS_Y = "wheel.pos.y", POS_Z = "wheel.pos.z",
        ROT_E0 = "wheel.rot.e0", ROT_E1 = "wheel.rot.e1", ROT_E2 = "wheel.rot.e2", ROT_E3 = "wheel.rot.e3",
        VEL_X = "wheel.lin_vel.x", VEL_Y = "wheel.lin_vel.y", VEL_Z = "wheel.lin_vel.z",
        OMEGA_X = "wheel.ang_vel.x", OMEGA_Y = "wheel.ang_vel.y", OMEGA_Z = "wheel.ang_vel.z",
        TERRAIN_HEIGHT = "terrain.height", NORMAL_X = "terrain.normal.x", NORMAL_Y = "terrain.normal.y", NORMAL_Z = "terrain.normal.z",
        TERRAIN_MU = "terrain.mu_scale", TERRAIN_SURFACE = "terrain.surface",
        FORCE_X = "force.x", FORCE_Y = "force.y", FORCE_Z = "force.z",
        MOMENT_X = "moment.x", MOMENT_Y = "moment.y", MOMENT_Z = "moment.z",
        CONTACT_FZ = "contact.fz", CONTACT_FX = "contact.fx", CONTACT_FY = "contact.fy", CONTACT_MZ = "contact.mz",
        KAPPA = "slip.kappa", ALPHA = "slip.alpha", SINKAGE = "contact.sinkage",
        LOADED_RADIUS = "radius.loaded", ROLLING_RADIUS = "radius.rolling", HEADING = "wheel.heading", CAMBER = "wheel.camber",
        IN_CONTACT = "contact.in_contact", SURFACE_ACTIVE = "surface.active",
        TERRAIN_SOIL = "terrain_soil", SOIL_LIBRARY = "soil_library", TERRAIN_CELL_SIZE = "terrain_cell_size",
        TERRAIN_BASE_HEIGHT = "terrain_height", TERRAIN_HEIGHT_MAP = "terrain_height_map",
        RUT_DEPTH = "contact.rut_depth", CONTACT_LENGTH = "contact.length", MAX_PRESSURE = "contact.max_pressure",
    }
    /// The Real inputs, in table order (first `POS_X`, last `TERRAIN_MU`).
    pub const REAL_INPUTS: std::ops::RangeInclusive<u32> = POS_X..=TERRAIN_MU;
    /// The Real outputs, in table order.
    pub const REAL_OUTPUTS: std::ops::RangeInclusive<u32> = FORCE_X..=CAMBER;
}

/// The units of the tire's variables.
pub static UNITS: &[Unit] = &[
    Unit {
        name: "m",
        kg: 0,
        m: 1,
        s: 0,
        rad: 0,
    },
    Unit {
        name: "s",
        kg: 0,
        m: 0,
        s: 1,
        rad: 0,
    },
    Unit {
        name: "m/s",
        kg: 0,
        m: 1,
        s: -1,
        rad: 0,
    },
    Unit {
        name: "rad",
        kg: 0,
        m: 0,
        s: 0,
        rad: 1,
    },
    Unit {
        name: "rad/s",
        kg: 0,
        m: 0,
        s: -1,
        rad: 1,
    },
    Unit {
        name: "N",
        kg: 1,
        m: 1,
        s: -2,
        rad: 0,
    },
    Unit {
        name: "N.m",
        kg: 1,
        m: 2,
        s: -2,
        rad: 0,
    },
    Unit {
        name: "Pa",
        kg: 1,
        m: -1,
        s: -2,
        rad: 0,
    },
];

/// Where a parameter set comes from, given the `parameter_set` / `parameter_file` parameters
/// and the FMU's resource folder.
pub fn locate_set(set: &str, file: &str, resources: Option<&Path>) -> Result<Source, String> {
    if !file.is_empty() {
        return resource_path("parameter_file", file, resources).map(Source::File);
    }
    if set.is_empty() || set.contains(['/', '\\']) || set.starts_with('.') {
        return Err(format!(
            "parameter_set \"{set}\" must be the name of a set in resources/param_sets/ (use parameter_file for a path)"
        ));
    }
    match resources {
        Some(r) => {
            let p = r.join("param_sets").join(format!("{set}.toml"));
            if p.is_file() {
                Ok(Source::File(p))
            } else {
                Err(format!(
                    "parameter_set \"{set}\": no file {}; available: {}",
                    p.display(),
                    available_sets(r).join(", ")
                ))
            }
        }
        None => Ok(Source::Builtin(set.to_string())),
    }
}

/// A file named by the string parameter `what`: an absolute path, or a path relative to the
/// FMU's resource folder.
pub fn resource_path(what: &str, file: &str, resources: Option<&Path>) -> Result<PathBuf, String> {
    let p = Path::new(file);
    if p.is_absolute() {
        return Ok(p.to_path_buf());
    }
    match resources {
        Some(r) => Ok(r.join(p)),
        None => Err(format!(
            "{what} \"{file}\" is relative, but the master gave no usable fmuResourceLocation to resolve it against"
        )),
    }
}

/// A located parameter set.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A TOML file.
    File(PathBuf),
    /// The copy built into the binary (only when the master gave no resource folder).
    Builtin(String),
}

/// Names of the sets in `resources/param_sets/`.
pub fn available_sets(resources: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(resources.join("param_sets"))
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter_map(|e| {
                    e.file_name()
                        .to_str()
                        .and_then(|n| n.strip_suffix(".toml"))
                        .map(String::from)
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    if v.is_empty() {
        v.push("(none)".into());
    }
    v
}

/// Surface names in the order `terrain.surface` indexes them (the order of the set file).
pub fn surface_order(set: &ParamSet) -> Vec<String> {
    set.surface_names().iter().map(|s| s.to_string()).collect()
}

/// Read the parameter set the parameters name (the built-in copy, with a warning, when the
/// master gave no resource folder).
pub fn load_set(set: &str, file: &str, env: &Env) -> Result<ParamSet, String> {
    match locate_set(set, file, env.resources)? {
        Source::File(p) => ParamSet::from_file(&p).map_err(|e| e.to_string()),
        Source::Builtin(name) => {
            env.warning(&format!(
                "no resource folder: using the copy of parameter set `{name}` built into the binary"
            ));
            ParamSet::builtin(&name).map_err(|e| e.to_string())
        }
    }
}

/// Name of the deformable terrain among the surfaces (after the set's own).
pub const DEFORMABLE: &str = "deformable";

/// The tire models a wheel can run: one per surface of the set in file order and, with a
/// deformable terrain, the tire on it last ([`TireModel::for_terrain`] of the set's rigid
/// surface).
#[derive(Debug, Clone, PartialEq)]
pub struct TireModels {
    /// Surface names (the last is [`DEFORMABLE`] when there is a terrain).
    pub surfaces: Vec<String>,
    /// The models, by surface.
    pub models: Vec<TireModel>,
    /// Static load the set was resolved at, N.
    pub load: f64,
    /// Inflation pressure the set was resolved at, Pa (0: a set tabulated at one pressure).
    pub pressure: f64,
    /// Unloaded radius, m.
    pub r0: f64,
}

impl TireModels {
    /// The models of `set` at `requested` load (0: the set's nominal load) and `pressure` (0: the
    /// set's nominal pressure; another pressure must lie in the set's table), with the tire on
    /// a deformable terrain if `deformable`.
    pub fn new(set: &ParamSet, requested: f64, pressure: f64, deformable: bool, env: &Env) -> Result<Self, String> {
        let pressure = (pressure != 0.0).then_some(pressure);
        let used_pressure = pressure.or(set.nominal_pressure).unwrap_or(0.0);
        let set = &set
            .for_pressure(pressure)
            .map_err(|e| format!("inflation_pressure: {e}"))?;
        let surfaces = surface_order(set);
        let load = if requested > 0.0 { requested } else { set.nominal_load() };
        let mut models = Vec::with_capacity(surfaces.len() + 1);
        let mut used_load = load;
        let mut r0 = 0.0;
        let mut on_terrain = None;
        for s in &surfaces {
            let resolved = set.resolve(s, load).map_err(|e| e.to_string())?;
            used_load = resolved.load;
            r0 = resolved.tire.r0;
            let m = TireModel::new(&resolved, ModelOptions::default())
                .map_err(|e| format!("{} surface `{s}`: {e}", set.origin))?;
            models.push(m);
            if deformable && on_terrain.is_none() {
                on_terrain = TireModel::for_terrain(&resolved, ModelOptions::default()).ok();
            }
        }
        if used_load != load {
            env.warning(&format!(
                "static_load {load} N is outside the set's table; using {used_load} N"
            ));
        }
        let mut surfaces = surfaces;
        if deformable {
            let m = on_terrain.ok_or_else(|| {
                format!(
                    "parameter set `{}` ({}) has no rigid surface to take the tire on a deformable terrain from",
                    set.name, set.origin
                )
            })?;
            models.push(m);
            surfaces.push(DEFORMABLE.to_string());
        }
        Ok(Self {
            surfaces,
            models,
            load: used_load,
            pressure: used_pressure,
            r0,
        })
    }

    /// The log line of a built FMU: the set, its surfaces, `start` (what the wheels start on,
    /// if anything is said about it), the static load, the pressure and the internal step.
    pub fn describe(&self, set: &ParamSet, start: &str, internal_step: f64) -> String {
        let pressure = if self.pressure > 0.0 {
            format!(", inflation pressure {} Pa", self.pressure)
        } else {
            String::new()
        };
        format!(
            "parameter set `{}` from {}: surfaces [{}]{start}, static load {} N{pressure}, internal step {internal_step} s",
            set.name,
            set.origin,
            self.listing(),
            self.load
        )
    }

    /// `index: name` of every surface, for messages.
    pub fn listing(&self) -> String {
        let list: Vec<String> = self
            .surfaces
            .iter()
            .enumerate()
            .map(|(i, s)| format!("{i} {s}"))
            .collect();
        list.join(", ")
    }

    /// The surface a `terrain.surface` input selects: `-1` is `default`, `k ≥ 0` the k-th.
    pub fn surface_index(&self, input_name: &str, input: i32, default: usize) -> Result<usize, String> {
        if input == -1 {
            return Ok(default);
        }
        if input >= 0 && (input as usize) < self.models.len() {
            return Ok(input as usize);
        }
        Err(format!(
            "{input_name} = {input}: expected -1 ({}) or one of {}",
            if self.surfaces.get(default).is_some_and(|s| s == DEFORMABLE) {
                "the deformable terrain"
            } else {
                "the surface parameter"
            },
            self.listing()
        ))
    }
}

/// The models built for the current parameters: `slot`'s if `current` says they still are,
/// else newly built by `build`.
pub fn rebuilt<B>(
    slot: &mut Option<B>,
    current: impl Fn(&B) -> bool,
    build: impl FnOnce() -> Result<B, String>,
) -> Result<&B, String> {
    if slot.as_ref().is_none_or(|b| !current(b)) {
        *slot = Some(build()?);
    }
    slot.as_ref().ok_or_else(|| "internal: model not built".to_string())
}

/// What a deformable terrain is made of: the parameters `terrain_soil`, `soil_library`,
/// `terrain_cell_size`, `terrain_height`, `terrain_height_map`.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainSpec {
    /// Soil name in the library.
    pub soil: String,
    /// Library file ("" the built-in one).
    pub library: String,
    /// Cell side, m (bits, for comparing).
    pub cell: u64,
    /// Flat height, m (bits).
    pub height: u64,
    /// Height-map file ("" flat).
    pub height_map: String,
}

/// Value references of the terrain parameters in a table.
#[derive(Debug, Clone, Copy)]
pub struct TerrainVrs {
    /// `terrain_soil`.
    pub soil: u32,
    /// `soil_library`.
    pub library: u32,
    /// `terrain_cell_size`.
    pub cell: u32,
    /// `terrain_height`.
    pub height: u32,
    /// `terrain_height_map`.
    pub height_map: u32,
}

impl TerrainVrs {
    /// Those of `RigidRingTire`.
    pub const TIRE: Self = Self {
        soil: vr::TERRAIN_SOIL,
        library: vr::SOIL_LIBRARY,
        cell: vr::TERRAIN_CELL_SIZE,
        height: vr::TERRAIN_BASE_HEIGHT,
        height_map: vr::TERRAIN_HEIGHT_MAP,
    };
}

impl TerrainSpec {
    /// The parameters' values.
    pub fn of(v: &Values, r: &TerrainVrs) -> Self {
        Self {
            soil: v.s(r.soil),
            library: v.s(r.library),
            cell: v.r(r.cell).to_bits(),
            height: v.r(r.height).to_bits(),
            height_map: v.s(r.height_map),
        }
    }

    /// An untouched terrain of this soil, its undisturbed surface flat or from the height map.
    pub fn build(&self, env: &Env) -> Result<DeformableTerrain, String> {
        let library = if self.library.is_empty() {
            SoilLibrary::builtin()
        } else {
            let p = resource_path("soil_library", &self.library, env.resources)?;
            SoilLibrary::load(&p.to_string_lossy()).map_err(|e| e.to_string())?
        };
        let soil = library
            .get(&self.soil)
            .map_err(|e| format!("terrain_soil: {e} (library {})", library.origin))?;
        let base = if self.height_map.is_empty() {
            Base::Flat(f64::from_bits(self.height))
        } else {
            let p = resource_path("terrain_height_map", &self.height_map, env.resources)?;
            let text = std::fs::read_to_string(&p)
                .map_err(|e| format!("terrain_height_map {}: cannot read: {e}", p.display()))?;
            Base::Map(HeightMap::from_csv(&text, &p.display().to_string()).map_err(|e| e.to_string())?)
        };
        let grid = Grid::new(soil.law, f64::from_bits(self.cell), base).map_err(|e| e.to_string())?;
        env.event(&format!(
            "deformable terrain: soil `{}` of {} ({}), cells of {} m, {}",
            soil.name,
            library.origin,
            soil.description,
            f64::from_bits(self.cell),
            if self.height_map.is_empty() {
                format!("flat at {} m", f64::from_bits(self.height))
            } else {
                format!("height map {}", self.height_map)
            }
        ));
        Ok(DeformableTerrain::new(grid))
    }
}

/// Append a terrain's cells to a serialized state.
pub fn write_terrain(t: &DeformableTerrain, out: &mut Vec<u8>) {
    let mut values = Vec::new();
    t.grid.write_state(&mut values);
    out.put_u64(values.len() as u64);
    for x in values {
        out.put_f64(x);
    }
}

/// Restore a terrain's cells written by [`write_terrain`] into `t` (a terrain of the same soil).
pub fn read_terrain(t: &mut DeformableTerrain, input: &mut Reader) -> Result<(), String> {
    let n = input.u64()?;
    let n = usize::try_from(n).map_err(|_| format!("serialized terrain of {n} values"))?;
    let mut values = Vec::with_capacity(n.min(1 << 24));
    for _ in 0..n {
        values.push(input.f64()?);
    }
    let used = t.grid.read_state(&values).map_err(|e| e.to_string())?;
    if used != n {
        return Err(format!("serialized terrain has {} values beyond its tiles", n - used));
    }
    Ok(())
}

/// Offsets of one wheel's Real inputs from its first (the order of `wheel.pos.x` …
/// `terrain.mu_scale` in [`VARIABLES`]).
mod at {
    pub const POS: u32 = 0;
    pub const ROT: u32 = 3;
    pub const VEL: u32 = 7;
    pub const OMEGA: u32 = 10;
    pub const HEIGHT: u32 = 13;
    pub const NORMAL: u32 = 14;
    pub const MU: u32 = 17;
}

/// Number of Real inputs of a wheel.
pub const N_REAL_INPUTS: usize = (*vr::REAL_INPUTS.end() - *vr::REAL_INPUTS.start() + 1) as usize;
/// Number of Real outputs of a wheel written by [`outputs`].
pub const N_REAL_OUTPUTS: usize = (*vr::REAL_OUTPUTS.end() - *vr::REAL_OUTPUTS.start() + 1) as usize;

/// Where one wheel's variables are in a table.
#[derive(Debug, Clone, Copy)]
pub struct WheelVrs {
    /// First Real input (`wheel.pos.x`), the others following in [`VARIABLES`]' order.
    pub first_input: u32,
    /// `terrain.surface`.
    pub surface: u32,
    /// First Real output (`force.x`), the others following in [`VARIABLES`]' order.
    pub first_output: u32,
    /// `contact.rut_depth`, `contact.length`, `contact.max_pressure`.
    pub soil: [u32; 3],
    /// `contact.in_contact`.
    pub in_contact: u32,
    /// `surface.active`.
    pub active: u32,
}

impl WheelVrs {
    /// The wheel of `RigidRingTire`.
    pub const TIRE: Self = Self {
        first_input: vr::POS_X,
        surface: vr::TERRAIN_SURFACE,
        first_output: vr::FORCE_X,
        soil: [vr::RUT_DEPTH, vr::CONTACT_LENGTH, vr::MAX_PRESSURE],
        in_contact: vr::IN_CONTACT,
        active: vr::SURFACE_ACTIVE,
    };
}

/// One wheel's inputs as the host interface wants them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelInputs {
    /// Wheel-centre kinematics.
    pub kin: WheelKinematics,
    /// The plane under the wheel (its friction scale times the tire's `mu_scale`).
    pub terrain: TerrainInput,
    /// `terrain.surface`.
    pub surface: i32,
}

/// Read and check one wheel's inputs (`table` names them in messages).
pub fn read_inputs(v: &Values, table: &[Var], w: &WheelVrs, mu_scale: f64) -> Result<WheelInputs, String> {
    let first = w.first_input;
    let name = |k: u32| table[(first + k) as usize].name;
    let x = |k: u32| v.r(first + k);
    // all finite first: the comparisons below then cannot meet a NaN
    for k in 0..N_REAL_INPUTS as u32 {
        if !x(k).is_finite() {
            return Err(format!("input {} = {} is not a finite number", name(k), x(k)));
        }
    }
    let stem = |k: u32, tail: &str| name(k).strip_suffix(tail).unwrap_or(name(k)).to_string();
    let q = [x(at::ROT), x(at::ROT + 1), x(at::ROT + 2), x(at::ROT + 3)];
    let qn = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if qn <= 1e-6 {
        return Err(format!(
            "{} = [{}, {}, {}, {}] is not a rotation quaternion (norm {qn})",
            stem(at::ROT, ".e0"),
            q[0],
            q[1],
            q[2],
            q[3]
        ));
    }
    let normal = [x(at::NORMAL), x(at::NORMAL + 1), x(at::NORMAL + 2)];
    if normal[2] <= 0.0 {
        return Err(format!(
            "{} = [{}, {}, {}] must point up (positive z)",
            stem(at::NORMAL, ".x"),
            normal[0],
            normal[1],
            normal[2]
        ));
    }
    let mu = x(at::MU) * mu_scale;
    if mu < 0.0 {
        return Err(format!("{} = {} must not be negative", name(at::MU), x(at::MU)));
    }
    let kin = WheelKinematics::from_quaternion(
        [x(at::POS), x(at::POS + 1), x(at::POS + 2)],
        [x(at::VEL), x(at::VEL + 1), x(at::VEL + 2)],
        q,
        [x(at::OMEGA), x(at::OMEGA + 1), x(at::OMEGA + 2)],
    );
    let terrain = TerrainInput {
        height: x(at::HEIGHT),
        normal,
        mu_scale: mu,
    };
    Ok(WheelInputs {
        kin,
        terrain,
        surface: v.int[w.surface as usize],
    })
}

/// The Real output values of a host output, in [`VARIABLES`]' order from `force.x` (each placed
/// by its variable's value reference).
pub fn outputs(o: &HostOutput) -> [f64; N_REAL_OUTPUTS] {
    let first = *vr::REAL_OUTPUTS.start();
    let t = &o.tire;
    let mut v = [0.0; N_REAL_OUTPUTS];
    for (r, x) in [
        (vr::FORCE_X, o.force[0]),
        (vr::FORCE_Y, o.force[1]),
        (vr::FORCE_Z, o.force[2]),
        (vr::MOMENT_X, o.moment[0]),
        (vr::MOMENT_Y, o.moment[1]),
        (vr::MOMENT_Z, o.moment[2]),
        (vr::CONTACT_FZ, t.fz_contact),
        (vr::CONTACT_FX, t.fx_contact),
        (vr::CONTACT_FY, t.fy_contact),
        (vr::CONTACT_MZ, t.mz_contact),
        (vr::KAPPA, t.kappa),
        (vr::ALPHA, t.alpha),
        (vr::SINKAGE, t.sinkage),
        (vr::LOADED_RADIUS, t.loaded_radius),
        (vr::ROLLING_RADIUS, t.rolling_radius),
        (vr::HEADING, o.heading),
        (vr::CAMBER, o.camber),
    ] {
        v[(r - first) as usize] = x;
    }
    v
}

/// The soil outputs of a patch: rut depth, contact length, largest pressure.
pub fn soil_outputs(p: &SoilPatch) -> [f64; 3] {
    [p.rut_depth, p.length, p.max_pressure]
}

/// Write one wheel's outputs.
pub fn write_outputs(v: &mut Values, w: &WheelVrs, o: &HostOutput, patch: &SoilPatch, active: usize) {
    let out = outputs(o);
    let first = w.first_output as usize;
    v.real[first..first + out.len()].copy_from_slice(&out);
    for (r, x) in w.soil.iter().zip(soil_outputs(patch)) {
        v.set_r(*r, x);
    }
    v.boolean[w.in_contact as usize] = o.tire.in_contact;
    v.int[w.active as usize] = active as i32;
}

/// The most internal RK4 steps one communication step may take: 10⁶ (500 s at the default
/// internal step, about a second of computing). A longer step is refused (`fmi2Discard`,
/// state unchanged) instead of running for hours, or, for a huge size, for ever.
pub const MAX_INTERNAL_STEPS: f64 = 1e6;

/// Refuse a communication step of `h` that would take more than [`MAX_INTERNAL_STEPS`]
/// internal steps of `internal_step`.
pub fn check_step_size(h: f64, internal_step: f64) -> Result<(), StepFailure> {
    let n = h / internal_step;
    if n <= MAX_INTERNAL_STEPS {
        return Ok(());
    }
    Err(StepFailure::Discard(format!(
        "communicationStepSize = {h} s is {n:.3e} internal steps of internal_step = {internal_step} s; at most {MAX_INTERNAL_STEPS:.0e} per communication step (the inputs are held over a step: take shorter ones)"
    )))
}

/// A step error's message with what may help.
pub fn step_error_text(e: &StepError) -> String {
    match e {
        StepError::Diverged => format!(
            "{e} (the inputs drove the tire outside the model's range; a smaller internal_step or communication step may help)"
        ),
        e => e.to_string(),
    }
}

/// One wheel being stepped: its tire, the surface it is on and the one it is rolling off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelRun {
    /// The tire.
    pub tire: Tire,
    /// Index of the surface in use.
    pub active: usize,
    /// The surface being rolled off while a transition is under way (`Tire::switch_model`).
    pub from: Option<usize>,
}

impl WheelRun {
    /// A wheel on surface `k`, in its steady state for the inputs.
    pub fn start(
        m: &TireModels,
        k: usize,
        internal_step: f64,
        inp: &WheelInputs,
    ) -> Result<(Self, HostOutput), String> {
        let mut tire = Tire::new(m.models[k], internal_step);
        let out = tire
            .initialize(&inp.kin, &inp.terrain)
            .map_err(|e| step_error_text(&e))?;
        Ok((
            Self {
                tire,
                active: k,
                from: None,
            },
            out,
        ))
    }

    /// Advance by `h` on surface `k` (on `terrain` if there is one). On failure the tire is
    /// as before the step (the terrain may have been pressed: only the caller knows whether
    /// that matters).
    pub fn step(
        &mut self,
        m: &TireModels,
        k: usize,
        inp: &WheelInputs,
        h: f64,
        terrain: Option<&mut DeformableTerrain>,
        env: &Env,
    ) -> Result<HostOutput, StepError> {
        let previous = self.active;
        let saved = self.tire;
        if k != previous {
            self.tire.switch_model(m.models[k]);
        }
        let stepped = match terrain {
            Some(t) => self.tire.step_on(&inp.kin, &inp.terrain, h, t),
            None => self.tire.step(&inp.kin, &inp.terrain, h),
        };
        match stepped {
            Ok(out) => {
                if k != previous {
                    env.event(&format!("rolling from {} onto {}", m.surfaces[previous], m.surfaces[k]));
                    self.from = Some(previous);
                }
                if self.tire.transition_from().is_none() {
                    self.from = None;
                }
                self.active = k;
                Ok(out)
            }
            Err(e) => {
                self.tire = saved;
                Err(e)
            }
        }
    }

    /// Append the wheel's state.
    pub fn write(&self, out: &mut Vec<u8>) {
        out.put_u32(self.active as u32);
        out.put_u32(self.from.map_or(u32::MAX, |f| f as u32));
        for x in self.tire.snapshot().to_array() {
            out.put_f64(x);
        }
    }

    /// Restore a wheel written by [`WheelRun::write`].
    pub fn read(input: &mut Reader, m: &TireModels, internal_step: f64) -> Result<Self, String> {
        let active = input.u32()? as usize;
        let from = match input.u32()? {
            u32::MAX => None,
            f => Some(f as usize),
        };
        let mut a = [0.0; Snapshot::LEN];
        for x in a.iter_mut() {
            *x = input.f64()?;
        }
        let n = m.models.len();
        if active >= n {
            return Err(format!(
                "serialized surface index {active} but the set has {n} surfaces"
            ));
        }
        if from.is_some_and(|f| f >= n) {
            return Err(format!(
                "serialized transition surface {from:?} but the set has {n} surfaces"
            ));
        }
        let mut tire = Tire::new(m.models[active], internal_step);
        match from {
            Some(f) => tire.restore_transition(Snapshot::from_array(a), m.models[f]),
            None => tire.restore(Snapshot::from_array(a)),
        }
        Ok(Self {
            tire,
            active,
            from: from.filter(|_| tire.transition_from().is_some()),
        })
    }
}

/// A failed wheel step as the FMU reports it: a discard when nothing changed, an error when the
/// terrain may have been pressed by it (the master restores a saved FMU state or resets).
pub fn step_failure(e: &StepError, terrain_pressed: bool) -> StepFailure {
    if terrain_pressed {
        StepFailure::Error(format!(
            "{}; the deformable terrain may have been pressed during the step: restore a saved FMU state or reset",
            step_error_text(e)
        ))
    } else {
        StepFailure::Discard(step_error_text(e))
    }
}

/// The `resources/` files of an FMU: every `*.toml` of the workspace's `param_sets/` (each is
/// parsed first, so a broken set cannot be shipped), as `param_sets/<file>`, and the soil
/// library as `param_sets/terrains/soils.toml`.
pub fn resource_files() -> Result<Vec<(String, Vec<u8>)>, String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .map(|d| d.join("param_sets"))
        .find(|d| d.is_dir());
    let mut files = Vec::new();
    if let Some(dir) = dir {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(|e| format!("{}: {e}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        entries.sort();
        for p in entries {
            ParamSet::from_file(&p).map_err(|e| format!("refusing to package an invalid set: {e}"))?;
            let name = p
                .file_name()
                .and_then(|n| n.to_str())
                .ok_or("bad file name")?
                .to_string();
            files.push((
                format!("param_sets/{name}"),
                std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?,
            ));
        }
    } else {
        for (_, file, text) in ring_model::paramfile::BUILTIN {
            files.push((format!("param_sets/{file}"), text.as_bytes().to_vec()));
        }
    }
    files.push((
        "param_sets/terrains/soils.toml".into(),
        ring_model::deformable::library::BUILTIN.as_bytes().to_vec(),
    ));
    Ok(files)
}

/// Read an input table in CSV: a `time` column and any of `columns` (missing ones take their
/// `defaults`); the rows' times and values in `columns` order.
pub fn read_table(path: &Path, columns: &[&str], defaults: &[f64]) -> Result<Vec<(f64, Vec<f64>)>, String> {
    let mut rd = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let headers = rd.headers().map_err(|e| e.to_string())?.clone();
    let col = |name: &str| headers.iter().position(|h| h.trim() == name);
    let t_col = col("time").ok_or_else(|| format!("{}: no `time` column", path.display()))?;
    let cols: Vec<Option<usize>> = columns.iter().map(|n| col(n)).collect();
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
        let mut values = defaults.to_vec();
        for (k, c) in cols.iter().enumerate() {
            if let Some(c) = c {
                values[k] = num(*c)?;
            }
        }
        rows.push((num(t_col)?, values));
    }
    Ok(rows)
}

//! # ring_fmu: the rigid ring tire as an FMI 2.0 co-simulation FMU (`RigidRingTire`)
//!
//! A thin shell over [`ring_model::host::Tire`]: the FMI machinery is [`fmi2_shell`], the
//! physics is `ring_model`; this crate only maps variables to the host interface
//! (global-frame wheel-centre kinematics and terrain in, wheel-centre force and moment out) and
//! finds parameter sets in the FMU's `resources/`.
//!
//! Interface (the table is [`VARIABLES`]; value reference = position in it): parameters
//! `parameter_set` / `parameter_file`, `surface`, `static_load`, `internal_step`, `mu_scale`;
//! inputs `wheel.pos.*`, `wheel.rot.e0..e3` (orientation quaternion, body y = spin axis),
//! `wheel.lin_vel.*`, `wheel.ang_vel.*`, `terrain.height`, `terrain.normal.*`,
//! `terrain.mu_scale`, `terrain.surface`; outputs `force.*`, `moment.*` (global frame, on the
//! wheel at its centre) and diagnostics. See the README's FMU section.
//!
//! Each communication step holds the inputs (zero-order hold, `canInterpolateInputs=false`) and
//! advances the belt with [`ring_model::host::Tire::step`], which splits the step into the
//! fewest equal RK4 sub-steps not longer than `internal_step`.

pub mod direct;

use fmi2_shell::ser::{Put, Reader};
use fmi2_shell::{Env, Model, ModelInfo, StepFailure, Unit, Values, Var, Variability, vr_of};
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
];

macro_rules! vr {
    ($($c:ident = $n:literal),* $(,)?) => { $( #[doc = concat!("Value reference of `", $n, "`.")] pub const $c: u32 = vr_of(VARIABLES, $n); )* };
}

/// Value references by name (checked against the table at compile time).
pub mod vr {
    use super::*;
    vr! {
        PARAMETER_SET = "parameter_set", PARAMETER_FILE = "parameter_file", SURFACE = "surface",
        STATIC_LOAD = "static_load", INTERNAL_STEP = "internal_step", MU_SCALE = "mu_scale",
        TIRE_STATIC_LOAD = "tire.static_load", TIRE_R0 = "tire.unloaded_radius",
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
    }
    /// The Real inputs, in table order (first `POS_X`, last `TERRAIN_MU`).
    pub const REAL_INPUTS: std::ops::RangeInclusive<u32> = POS_X..=TERRAIN_MU;
    /// The Real outputs, in table order.
    pub const REAL_OUTPUTS: std::ops::RangeInclusive<u32> = FORCE_X..=CAMBER;
}

static UNITS: &[Unit] = &[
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
];

static INFO: ModelInfo = ModelInfo {
    model_name: "RigidRingTire",
    model_identifier: "RigidRingTire",
    description: "Off-road rigid ring truck tire (Zegelaar-Pacejka / Maurice rigid ring with Slade's 2009 soil springs), ring_model crate: global-frame wheel-centre kinematics and terrain in, wheel-centre force and moment out",
    author: "ring_model project",
    version: env!("CARGO_PKG_VERSION"),
    license: "MIT OR Apache-2.0",
    generation_tool: concat!("ring_fmu ", env!("CARGO_PKG_VERSION"), " (fmi2_shell)"),
    units: UNITS,
    default_experiment: (0.0, 1.0, 1e-3),
};

/// The parameters the built models depend on.
#[derive(Debug, Clone, PartialEq)]
struct Key {
    set: String,
    file: String,
    surface: String,
    static_load: u64,
    internal_step: u64,
}

impl Key {
    fn of(v: &Values) -> Self {
        Self {
            set: v.s(vr::PARAMETER_SET),
            file: v.s(vr::PARAMETER_FILE),
            surface: v.s(vr::SURFACE),
            static_load: v.r(vr::STATIC_LOAD).to_bits(),
            internal_step: v.r(vr::INTERNAL_STEP).to_bits(),
        }
    }
}

/// One tire model per surface of the set, built at initialization.
#[derive(Debug, Clone)]
struct Built {
    key: Key,
    surfaces: Vec<String>,
    models: Vec<TireModel>,
    start_surface: usize,
    load: f64,
    r0: f64,
    internal_step: f64,
}

/// Where a parameter set comes from, given the `parameter_set` / `parameter_file` parameters
/// and the FMU's resource folder.
pub fn locate_set(set: &str, file: &str, resources: Option<&Path>) -> Result<Source, String> {
    if !file.is_empty() {
        let p = Path::new(file);
        if p.is_absolute() {
            return Ok(Source::File(p.to_path_buf()));
        }
        return match resources {
            Some(r) => Ok(Source::File(r.join(p))),
            None => Err(format!(
                "parameter_file \"{file}\" is relative, but the master gave no usable fmuResourceLocation to resolve it against"
            )),
        };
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

impl Built {
    fn new(v: &Values, env: &Env) -> Result<Self, String> {
        let key = Key::of(v);
        let source = locate_set(&key.set, &key.file, env.resources)?;
        let set = match &source {
            Source::File(p) => ParamSet::from_file(p).map_err(|e| e.to_string())?,
            Source::Builtin(name) => {
                env.warning(&format!(
                    "no resource folder: using the copy of parameter set `{name}` built into the binary"
                ));
                ParamSet::builtin(name).map_err(|e| e.to_string())?
            }
        };
        let surfaces = surface_order(&set);
        let surface = &key.surface;
        let start_surface = surfaces.iter().position(|s| s == surface).ok_or_else(|| {
            format!(
                "surface \"{surface}\" is not in parameter set `{}` ({}); available: {}",
                set.name,
                set.origin,
                surfaces.join(", ")
            )
        })?;
        let requested = v.r(vr::STATIC_LOAD);
        let load = if requested > 0.0 { requested } else { set.nominal_load() };
        let mut models = Vec::with_capacity(surfaces.len());
        let mut used_load = load;
        let mut r0 = 0.0;
        for s in &surfaces {
            let resolved = set.resolve(s, load).map_err(|e| e.to_string())?;
            used_load = resolved.load;
            r0 = resolved.tire.r0;
            let m = TireModel::new(&resolved, ModelOptions::default())
                .map_err(|e| format!("{} surface `{s}`: {e}", set.origin))?;
            models.push(m);
        }
        if used_load != load {
            env.warning(&format!(
                "static_load {load} N is outside the set's table; using {used_load} N"
            ));
        }
        let internal_step = v.r(vr::INTERNAL_STEP);
        let list: Vec<String> = surfaces.iter().enumerate().map(|(i, s)| format!("{i} {s}")).collect();
        env.event(&format!(
            "parameter set `{}` from {}: surfaces [{}], starting on {surface}, static load {used_load} N, internal step {internal_step} s",
            set.name,
            set.origin,
            list.join(", ")
        ));
        Ok(Self {
            key,
            surfaces,
            models,
            start_surface,
            load: used_load,
            r0,
            internal_step,
        })
    }

    fn surface_index(&self, input: i32) -> Result<usize, String> {
        if input == -1 {
            return Ok(self.start_surface);
        }
        if input >= 0 && (input as usize) < self.models.len() {
            return Ok(input as usize);
        }
        let list: Vec<String> = self
            .surfaces
            .iter()
            .enumerate()
            .map(|(i, s)| format!("{i} {s}"))
            .collect();
        Err(format!(
            "terrain.surface = {input}: expected -1 (the surface parameter) or one of {}",
            list.join(", ")
        ))
    }
}

/// The model behind the FMU: the built models and the tire state.
#[derive(Debug, Clone, Default)]
pub struct TireFmu {
    built: Option<Built>,
    tire: Option<Tire>,
    active: usize,
    /// The surface being rolled off while a transition is under way (`Tire::switch_model`).
    from: Option<usize>,
}

/// Inputs as the host interface wants them.
struct Inputs {
    kin: WheelKinematics,
    terrain: TerrainInput,
    surface: i32,
}

fn read_inputs(v: &Values) -> Result<Inputs, String> {
    // all finite first: the comparisons below then cannot meet a NaN
    for r in vr::REAL_INPUTS {
        let x = v.r(r);
        if !x.is_finite() {
            return Err(format!(
                "input {} = {x} is not a finite number",
                VARIABLES[r as usize].name
            ));
        }
    }
    let q = [v.r(vr::ROT_E0), v.r(vr::ROT_E1), v.r(vr::ROT_E2), v.r(vr::ROT_E3)];
    let qn = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if qn <= 1e-6 {
        return Err(format!(
            "wheel.rot = [{}, {}, {}, {}] is not a rotation quaternion (norm {qn})",
            q[0], q[1], q[2], q[3]
        ));
    }
    let normal = [v.r(vr::NORMAL_X), v.r(vr::NORMAL_Y), v.r(vr::NORMAL_Z)];
    if normal[2] <= 0.0 {
        return Err(format!(
            "terrain.normal = [{}, {}, {}] must point up (positive z)",
            normal[0], normal[1], normal[2]
        ));
    }
    let mu = v.r(vr::TERRAIN_MU) * v.r(vr::MU_SCALE);
    if mu < 0.0 {
        return Err(format!(
            "terrain.mu_scale = {} must not be negative",
            v.r(vr::TERRAIN_MU)
        ));
    }
    let kin = WheelKinematics::from_quaternion(
        [v.r(vr::POS_X), v.r(vr::POS_Y), v.r(vr::POS_Z)],
        [v.r(vr::VEL_X), v.r(vr::VEL_Y), v.r(vr::VEL_Z)],
        q,
        [v.r(vr::OMEGA_X), v.r(vr::OMEGA_Y), v.r(vr::OMEGA_Z)],
    );
    let terrain = TerrainInput {
        height: v.r(vr::TERRAIN_HEIGHT),
        normal,
        mu_scale: mu,
    };
    Ok(Inputs {
        kin,
        terrain,
        surface: v.int[vr::TERRAIN_SURFACE as usize],
    })
}

fn write_outputs(v: &mut Values, o: &HostOutput, active: usize) {
    let out = direct::outputs(o);
    let first = *vr::REAL_OUTPUTS.start() as usize;
    v.real[first..first + out.len()].copy_from_slice(&out);
    v.boolean[vr::IN_CONTACT as usize] = o.tire.in_contact;
    v.int[vr::SURFACE_ACTIVE as usize] = active as i32;
}

fn step_error_text(e: &StepError) -> String {
    match e {
        StepError::Diverged => format!(
            "{e} (the inputs drove the tire outside the model's range; a smaller internal_step or communication step may help)"
        ),
        e => e.to_string(),
    }
}

impl TireFmu {
    fn ensure_built(&mut self, v: &Values, env: &Env) -> Result<&Built, String> {
        let key = Key::of(v);
        if self.built.as_ref().is_none_or(|b| b.key != key) {
            self.built = Some(Built::new(v, env)?);
        }
        self.built
            .as_ref()
            .ok_or_else(|| "internal: model not built".to_string())
    }
}

impl Model for TireFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn variables() -> &'static [Var] {
        VARIABLES
    }

    fn new() -> Self {
        Self::default()
    }

    fn initialize(&mut self, v: &mut Values, env: &Env) -> Result<(), String> {
        let b = self.ensure_built(v, env)?;
        let inp = read_inputs(v)?;
        let k = b.surface_index(inp.surface)?;
        let mut tire = Tire::new(b.models[k], b.internal_step);
        let out = tire
            .initialize(&inp.kin, &inp.terrain)
            .map_err(|e| step_error_text(&e))?;
        v.set_r(vr::TIRE_STATIC_LOAD, b.load);
        v.set_r(vr::TIRE_R0, b.r0);
        write_outputs(v, &out, k);
        self.tire = Some(tire);
        self.active = k;
        self.from = None;
        Ok(())
    }

    fn step(&mut self, v: &mut Values, _time: f64, h: f64, env: &Env) -> Result<(), StepFailure> {
        let (Some(b), Some(tire)) = (self.built.as_ref(), self.tire.as_mut()) else {
            return Err(StepFailure::Error("internal: stepping before initialization".into()));
        };
        let inp = read_inputs(v).map_err(StepFailure::Discard)?;
        let k = b.surface_index(inp.surface).map_err(StepFailure::Discard)?;
        let previous = self.active;
        let saved = *tire;
        if k != previous {
            tire.switch_model(b.models[k]);
        }
        match tire.step(&inp.kin, &inp.terrain, h) {
            Ok(out) => {
                if k != previous {
                    env.event(&format!("rolling from {} onto {}", b.surfaces[previous], b.surfaces[k]));
                    self.from = Some(previous);
                }
                if tire.transition_from().is_none() {
                    self.from = None;
                }
                self.active = k;
                write_outputs(v, &out, k);
                Ok(())
            }
            Err(e) => {
                *tire = saved;
                Err(StepFailure::Discard(step_error_text(&e)))
            }
        }
    }

    fn write_state(&self, out: &mut Vec<u8>) {
        match &self.tire {
            None => out.put_u8(0),
            Some(t) => {
                out.put_u8(1);
                out.put_u32(self.active as u32);
                out.put_u32(self.from.map_or(u32::MAX, |f| f as u32));
                for x in t.snapshot().to_array() {
                    out.put_f64(x);
                }
            }
        }
    }

    fn read_state(&mut self, input: &mut Reader, v: &Values, env: &Env) -> Result<(), String> {
        if input.u8()? == 0 {
            self.tire = None;
            self.active = 0;
            self.from = None;
            return Ok(());
        }
        let active = input.u32()? as usize;
        let from = match input.u32()? {
            u32::MAX => None,
            f => Some(f as usize),
        };
        let mut a = [0.0; Snapshot::LEN];
        for x in a.iter_mut() {
            *x = input.f64()?;
        }
        let b = self.ensure_built(v, env)?;
        if active >= b.models.len() {
            return Err(format!(
                "serialized surface index {active} but the set has {} surfaces",
                b.models.len()
            ));
        }
        if from.is_some_and(|f| f >= b.models.len()) {
            return Err(format!(
                "serialized transition surface {from:?} but the set has {} surfaces",
                b.models.len()
            ));
        }
        let mut tire = Tire::new(b.models[active], b.internal_step);
        match from {
            Some(f) => tire.restore_transition(Snapshot::from_array(a), b.models[f]),
            None => tire.restore(Snapshot::from_array(a)),
        }
        self.tire = Some(tire);
        self.active = active;
        self.from = from.filter(|_| tire.transition_from().is_some());
        Ok(())
    }
}

/// The `resources/` files of the FMU: every `*.toml` of the workspace's `param_sets/` (each is
/// parsed first, so a broken set cannot be shipped), as `param_sets/<file>`.
pub fn resource_files() -> Result<Vec<(String, Vec<u8>)>, String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("param_sets");
    let mut files = Vec::new();
    if dir.is_dir() {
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
    Ok(files)
}

/// Build `RigidRingTire.fmu` at `out` from the shared library `so`.
pub fn package(out: &Path, so: &Path) -> Result<(), String> {
    fmi2_shell::package::write_fmu::<TireFmu>(out, so, &resource_files()?)
}

/// File name of this crate's shared library.
pub fn cdylib_name() -> String {
    fmi2_shell::package::cdylib_file_name(env!("CARGO_PKG_NAME"))
}

fmi2_shell::export_fmi2!(TireFmu);

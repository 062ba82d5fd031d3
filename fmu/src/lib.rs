//! # ring_fmu: the rigid ring tire as an FMI 2.0 co-simulation FMU (`RigidRingTire`)
//!
//! A thin shell over [`ring_model::host::Tire`]: the FMI machinery is [`fmi2_shell`], the
//! physics is `ring_model`; this crate only maps variables to the host interface
//! (global-frame wheel-centre kinematics and terrain in, wheel-centre force and moment out) and
//! finds parameter sets in the FMU's `resources/`.
//!
//! Interface (the table is [`VARIABLES`]; value reference = position in it): parameters
//! `parameter_set` / `parameter_file`, `surface`, `static_load`, `inflation_pressure`,
//! `internal_step`, `mu_scale`,
//! and for a deformable terrain of the wheel's own `terrain_soil`, `soil_library`,
//! `terrain_cell_size`, `terrain_height`, `terrain_height_map`;
//! inputs `wheel.pos.*`, `wheel.rot.e0..e3` (orientation quaternion, body y = spin axis),
//! `wheel.lin_vel.*`, `wheel.ang_vel.*`, `terrain.height`, `terrain.normal.*`,
//! `terrain.mu_scale`, `terrain.surface`; outputs `force.*`, `moment.*` (global frame, on the
//! wheel at its centre) and diagnostics. See the README's FMU section.
//!
//! Each communication step holds the inputs (zero-order hold, `canInterpolateInputs=false`) and
//! advances the belt with [`ring_model::host::Tire::step`], which splits the step into the
//! fewest equal RK4 sub-steps not longer than `internal_step`. With `terrain_soil` set, the
//! wheel has a [`ring_model::deformable::DeformableTerrain`] of its own (its rut only) and steps
//! with [`ring_model::host::Tire::step_on`]; the terrain's cells are part of the FMU state.

pub mod direct;
pub mod wheel;

use fmi2_shell::ser::{Put, Reader};
use fmi2_shell::{Env, Model, ModelInfo, StepFailure, Values, Var};
use ring_model::deformable::DeformableTerrain;
pub use wheel::{
    DEFAULT_WHEEL_Z, Source, UNITS, VARIABLES, available_sets, locate_set, resource_files, surface_order, vr,
};
use wheel::{TerrainSpec, TerrainVrs, TireModels, WheelRun, WheelVrs};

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
    inflation_pressure: u64,
    internal_step: u64,
    terrain: TerrainSpec,
}

impl Key {
    fn of(v: &Values) -> Self {
        Self {
            set: v.s(vr::PARAMETER_SET),
            file: v.s(vr::PARAMETER_FILE),
            surface: v.s(vr::SURFACE),
            static_load: v.r(vr::STATIC_LOAD).to_bits(),
            inflation_pressure: v.r(vr::INFLATION_PRESSURE).to_bits(),
            internal_step: v.r(vr::INTERNAL_STEP).to_bits(),
            terrain: TerrainSpec::of(v, &TerrainVrs::TIRE),
        }
    }
}

/// One tire model per surface of the set (and the deformable terrain's), built at
/// initialization.
#[derive(Debug, Clone)]
struct Built {
    key: Key,
    models: TireModels,
    start_surface: usize,
    internal_step: f64,
    /// The untouched deformable terrain, with `terrain_soil`.
    terrain: Option<DeformableTerrain>,
}

impl Built {
    fn new(v: &Values, env: &Env) -> Result<Self, String> {
        let key = Key::of(v);
        let set = wheel::load_set(&key.set, &key.file, env)?;
        let with_terrain = !key.terrain.soil.is_empty();
        let models = TireModels::new(
            &set,
            v.r(vr::STATIC_LOAD),
            v.r(vr::INFLATION_PRESSURE),
            with_terrain,
            env,
        )?;
        let surface = &key.surface;
        let start_surface = models.surfaces.iter().position(|s| s == surface).ok_or_else(|| {
            format!(
                "surface \"{surface}\" is not in parameter set `{}` ({}); available: {}",
                set.name,
                set.origin,
                models.surfaces.join(", ")
            )
        })?;
        let terrain = if with_terrain {
            Some(key.terrain.build(env)?)
        } else {
            None
        };
        let internal_step = v.r(vr::INTERNAL_STEP);
        env.event(&models.describe(&set, &format!(", starting on {surface}"), internal_step));
        Ok(Self {
            key,
            models,
            start_surface,
            internal_step,
            terrain,
        })
    }
}

/// The model behind the FMU: the built models, the wheel and its terrain.
#[derive(Debug, Clone, Default)]
pub struct TireFmu {
    built: Option<Built>,
    wheel: Option<WheelRun>,
    terrain: Option<DeformableTerrain>,
}

impl TireFmu {
    fn ensure_built(&mut self, v: &Values, env: &Env) -> Result<&Built, String> {
        let key = Key::of(v);
        wheel::rebuilt(&mut self.built, |b| b.key == key, || Built::new(v, env))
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
        let inp = wheel::read_inputs(v, VARIABLES, &WheelVrs::TIRE, v.r(vr::MU_SCALE))?;
        let k = b
            .models
            .surface_index("terrain.surface", inp.surface, b.start_surface)?;
        let (run, out) = WheelRun::start(&b.models, k, b.internal_step, &inp)?;
        v.set_r(vr::TIRE_STATIC_LOAD, b.models.load);
        v.set_r(vr::TIRE_PRESSURE, b.models.pressure);
        v.set_r(vr::TIRE_R0, b.models.r0);
        wheel::write_outputs(v, &WheelVrs::TIRE, &out, &run.tire.soil_patch(), k);
        self.terrain = b.terrain.clone();
        self.wheel = Some(run);
        Ok(())
    }

    fn step(&mut self, v: &mut Values, _time: f64, h: f64, env: &Env) -> Result<(), StepFailure> {
        let (Some(b), Some(run)) = (self.built.as_ref(), self.wheel.as_mut()) else {
            return Err(StepFailure::Error("internal: stepping before initialization".into()));
        };
        wheel::check_step_size(h, b.internal_step)?;
        let inp = wheel::read_inputs(v, VARIABLES, &WheelVrs::TIRE, v.r(vr::MU_SCALE)).map_err(StepFailure::Discard)?;
        let k = b
            .models
            .surface_index("terrain.surface", inp.surface, b.start_surface)
            .map_err(StepFailure::Discard)?;
        let pressed = self.terrain.is_some();
        let out = run
            .step(&b.models, k, &inp, h, self.terrain.as_mut(), env)
            .map_err(|e| wheel::step_failure(&e, pressed))?;
        wheel::write_outputs(v, &WheelVrs::TIRE, &out, &run.tire.soil_patch(), k);
        Ok(())
    }

    fn write_state(&self, out: &mut Vec<u8>) {
        match &self.wheel {
            None => out.put_u8(0),
            Some(w) => {
                out.put_u8(1);
                w.write(out);
                if let Some(t) = &self.terrain {
                    wheel::write_terrain(t, out);
                }
            }
        }
    }

    fn read_state(&mut self, input: &mut Reader, v: &Values, env: &Env) -> Result<(), String> {
        if input.u8()? == 0 {
            self.wheel = None;
            self.terrain = None;
            return Ok(());
        }
        let b = self.ensure_built(v, env)?;
        let run = WheelRun::read(input, &b.models, b.internal_step)?;
        let terrain = match &b.terrain {
            Some(fresh) => {
                let mut t = fresh.clone();
                wheel::read_terrain(&mut t, input)?;
                Some(t)
            }
            None => None,
        };
        self.wheel = Some(run);
        self.terrain = terrain;
        Ok(())
    }
}

/// Build `RigidRingTire.fmu` at `out` from the shared library `so`.
pub fn package(out: &std::path::Path, so: &std::path::Path) -> Result<(), String> {
    fmi2_shell::package::write_fmu::<TireFmu>(out, so, &resource_files()?)
}

/// File name of this crate's shared library.
pub fn cdylib_name() -> String {
    fmi2_shell::package::cdylib_file_name(env!("CARGO_PKG_NAME"))
}

fmi2_shell::export_fmi2!(TireFmu);
fmi3_shell::export_fmi3!(TireFmu);

/// Build the FMI 3.0 `RigidRingTire3.fmu` at `out` from the shared library `so` (the same
/// binary as the 2.0 FMU's: it exports both standards' functions).
pub fn package3(out: &std::path::Path, so: &std::path::Path) -> Result<(), String> {
    fmi3_shell::write_fmu::<TireFmu>(out, so, &resource_files()?)
}

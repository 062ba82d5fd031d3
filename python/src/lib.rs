//! # ringtire: the rigid ring tire from Python
//!
//! The Rust layer of the `ringtire` Python package (built by maturin with the `python` feature,
//! `pysrc/ringtire/` is its Python side). It only calls `ring_model`: a [`Session`] is one
//! [`ring_model::host::Tire`] on the surfaces of one parameter set (the same host interface the
//! FMU runs), [`run_test`] and [`identify`] are ringsim's virtual tests and identification with
//! their reports flattened as ringsim's `--json` object ([`ring_model::virtual_tests::flat_record`]).

use ring_model::host::{HostOutput, TerrainInput, Tire, WheelKinematics};
use ring_model::model::{ModelOptions, TireModel};
use ring_model::paramfile::{ParamSet, SurfaceTable};
use ring_model::virtual_tests::{self as vt, Context, Report, ScenarioConfig};

#[cfg(feature = "python")]
mod py;

/// A set by built-in name or file path (errors name the file, section, key and value).
pub fn load_set(params: &str, pressure: Option<f64>) -> Result<ParamSet, String> {
    let set = if params.is_empty() {
        ParamSet::default_set()
    } else {
        ParamSet::load(params).map_err(|e| e.to_string())?
    };
    set.for_pressure(pressure).map_err(|e| e.to_string())
}

/// One tire on the surfaces of a set, stepped by the host.
#[derive(Debug, Clone)]
pub struct Session {
    /// The set.
    pub set: ParamSet,
    /// Surface names, in file order.
    pub surfaces: Vec<String>,
    models: Vec<TireModel>,
    /// The tire.
    pub tire: Tire,
    /// The surface in use.
    pub active: usize,
    /// The static load the set was resolved at, N.
    pub load: f64,
}

impl Session {
    /// The set `params` (name or file) resolved at `load` (the nominal load if `None`) and
    /// inflation `pressure` (Pa; the nominal one if `None`; a set tabulated over pressure only)
    /// on each of its surfaces, the tire starting on `surface`.
    pub fn new(
        params: &str,
        surface: &str,
        load: Option<f64>,
        pressure: Option<f64>,
        internal_step: f64,
    ) -> Result<Self, String> {
        let set = load_set(params, pressure)?;
        let load = load.unwrap_or_else(|| set.nominal_load());
        if !(load.is_finite() && load > 0.0) {
            return Err(format!("load = {load} N must be a positive number"));
        }
        if !(internal_step.is_finite() && (1e-6..=2e-3).contains(&internal_step)) {
            return Err(format!("internal_step = {internal_step} s must be within [1e-6, 2e-3]"));
        }
        let surfaces: Vec<String> = set.surface_names().iter().map(|s| s.to_string()).collect();
        let mut models = Vec::with_capacity(surfaces.len());
        for s in &surfaces {
            let r = set.resolve(s, load).map_err(|e| e.to_string())?;
            models.push(TireModel::new(&r, ModelOptions::default()).map_err(|e| format!("{}: {e}", set.origin))?);
        }
        let active = surface_index(&surfaces, surface, &set)?;
        Ok(Self {
            tire: Tire::new(models[active], internal_step),
            set,
            surfaces,
            models,
            active,
            load,
        })
    }

    /// Switch to `surface` (by name) before the next step.
    pub fn switch(&mut self, surface: &str) -> Result<(), String> {
        let k = surface_index(&self.surfaces, surface, &self.set)?;
        if k != self.active {
            self.tire.switch_model(self.models[k]);
            self.active = k;
        }
        Ok(())
    }

    /// Put the belt in its steady state for the wheel and terrain.
    pub fn initialize(&mut self, k: &WheelKinematics, t: &TerrainInput) -> Result<HostOutput, String> {
        self.tire.initialize(k, t).map_err(|e| e.to_string())
    }

    /// Advance by `dt` with the wheel and terrain held.
    pub fn step(&mut self, dt: f64, k: &WheelKinematics, t: &TerrainInput) -> Result<HostOutput, String> {
        self.tire.step(k, t, dt).map_err(|e| e.to_string())
    }

    /// The tire (its state, and the surface it may be rolling off) and the surface in use.
    pub fn snapshot(&self) -> (Tire, usize) {
        (self.tire, self.active)
    }

    /// Back to a snapshot of this session.
    pub fn restore(&mut self, s: (Tire, usize)) {
        (self.tire, self.active) = s;
    }
}

fn surface_index(surfaces: &[String], surface: &str, set: &ParamSet) -> Result<usize, String> {
    surfaces.iter().position(|s| s == surface).ok_or_else(|| {
        format!(
            "surface \"{surface}\" is not in parameter set `{}` ({}); available: {}",
            set.name,
            set.origin,
            surfaces.join(", ")
        )
    })
}

/// The outputs of a step: name, value (the names of the Python dictionary).
pub fn outputs(o: &HostOutput) -> [(&'static str, f64); 11] {
    let t = &o.tire;
    [
        ("fz_contact", t.fz_contact),
        ("fx_contact", t.fx_contact),
        ("fy_contact", t.fy_contact),
        ("mz_contact", t.mz_contact),
        ("kappa", t.kappa),
        ("alpha", t.alpha),
        ("sinkage", t.sinkage),
        ("loaded_radius", t.loaded_radius),
        ("rolling_radius", t.rolling_radius),
        ("heading", o.heading),
        ("camber", o.camber),
    ]
}

/// The virtual tests by their ringsim names.
pub const TESTS: [&str; 12] = [
    "drop",
    "tread_drop",
    "rotation",
    "lateral",
    "tilt",
    "spindle_lateral",
    "drum_slip",
    "traction",
    "steering",
    "cleat",
    "road",
    "brake",
];

/// What a virtual test or the identification runs on.
#[derive(Debug, Clone)]
pub struct TestSettings {
    /// Set by name or file ("" for the default set).
    pub params: String,
    /// Surface (`None`: the set's rigid road; identify: it and every soil).
    pub surface: Option<String>,
    /// Static load, N (`None`: nominal).
    pub load: Option<f64>,
    /// Inflation pressure, Pa (`None`: nominal; a set tabulated over pressure only).
    pub pressure: Option<f64>,
    /// Host time step, s.
    pub dt: f64,
    /// Speed, m/s, for the tests that have one.
    pub speed: Option<f64>,
}

fn contexts(s: &TestSettings, all_soils: bool) -> Result<(ParamSet, Vec<Context>), String> {
    let set = load_set(&s.params, s.pressure)?;
    let rigid = set
        .surfaces
        .iter()
        .find(|x| matches!(x.table, SurfaceTable::Rigid(_)))
        .map(|x| x.name.clone())
        .unwrap_or_else(|| set.surfaces[0].name.clone());
    let mut names = vec![s.surface.clone().unwrap_or(rigid.clone())];
    if all_soils {
        match &s.surface {
            Some(x) if *x != rigid => names.insert(0, rigid),
            Some(_) => {}
            None => names.extend(
                set.surfaces
                    .iter()
                    .filter(|x| matches!(x.table, SurfaceTable::Soil { .. }))
                    .map(|x| x.name.clone()),
            ),
        }
    }
    let load = s.load.unwrap_or_else(|| set.nominal_load());
    let mut config = ScenarioConfig::default();
    if let Some(v) = s.speed {
        if !(v.is_finite() && v > 0.0 && v <= 100.0) {
            return Err(format!("speed = {v} m/s must be within (0, 100]"));
        }
        config.cleat.speed = v;
        config.road.speed = v;
        config.brake.speed = v;
        config.steering.speed = v;
        config.drum.speed = v;
        config.traction.speed = v;
    }
    let ctx = names
        .iter()
        .map(|n| {
            Context::new(
                &set,
                n,
                load,
                ModelOptions::default(),
                config.clone(),
                s.dt,
                ring_model::integrate::DEFAULT_INTERNAL_STEP,
            )
            .map_err(|e| e.to_string())
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((set, ctx))
}

/// One virtual test by its ringsim name.
pub fn run_test(name: &str, s: &TestSettings) -> Result<Report, String> {
    let (_, ctx) = contexts(s, false)?;
    let c = &ctx[0];
    let r = match name {
        "drop" => vt::drop(c),
        "tread_drop" => vt::tread_drop(c),
        "rotation" => vt::rotation(c),
        "lateral" => vt::lateral(c),
        "tilt" => vt::tilt(c),
        "spindle_lateral" => vt::spindle_lateral(c),
        "drum_slip" => vt::drum_slip(c),
        "traction" => vt::traction(c),
        "steering" => vt::steering(c, None),
        "cleat" => vt::cleat(c),
        "road" => vt::road(c),
        "brake" => vt::brake(c),
        other => {
            return Err(format!(
                "unknown virtual test `{other}`; available: {}",
                TESTS.join(", ")
            ));
        }
    };
    r.map_err(|e| e.to_string())
}

/// The thesis's identification (every test) on the rigid road and the soils.
pub fn identify(s: &TestSettings) -> Result<Vec<Report>, String> {
    let (_, ctx) = contexts(s, true)?;
    vt::identify_all(&ctx).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_session_steps_like_the_host_tire() {
        let mut s = Session::new("", "rigid_road", None, None, 5e-4).unwrap();
        let k = WheelKinematics::from_heading([0.0, 0.0, 0.5], [10.0, 0.0, 0.0], 0.0, 0.0, 19.9, 0.0, 0.0);
        let t = TerrainInput::level(0.0);
        let mut tire = s.tire;
        let a = s.initialize(&k, &t).unwrap();
        assert_eq!(a, tire.initialize(&k, &t).unwrap());
        assert_eq!(s.step(1e-3, &k, &t).unwrap(), tire.step(&k, &t, 1e-3).unwrap());
        assert!(
            Session::new("", "mud", None, None, 5e-4)
                .unwrap_err()
                .contains("available: rigid_road")
        );
    }
}

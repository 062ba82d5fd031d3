//! The Python module `ringtire._ringtire` (pyo3); `pysrc/ringtire/__init__.py` wraps it.
//! Every error is a `ringtire.RingTireError` (a `ValueError`) carrying ring_model's message,
//! which names the file, section, key and value where there is one.

use crate::{Session, TESTS, TestSettings, outputs};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use ring_model::host::{HostOutput, TerrainInput, Tire, WheelKinematics};
use ring_model::params::{Valid, all_specs};
use ring_model::virtual_tests::{Flat, Report, flat_record};

create_exception!(
    _ringtire,
    RingTireError,
    PyValueError,
    "An error of ring_model: bad parameters, inputs or arguments."
);

fn err(e: String) -> PyErr {
    RingTireError::new_err(e)
}

fn arr<const N: usize>(name: &str, v: Vec<f64>) -> PyResult<[f64; N]> {
    <[f64; N]>::try_from(v.as_slice()).map_err(|_| err(format!("{name} must have {N} elements, not {}", v.len())))
}

/// One tire on the surfaces of a parameter set, stepped with the wheel centre's kinematics in
/// the global frame (ISO 8855: x forward, y left, z up).
#[pyclass(name = "Tire", module = "ringtire._ringtire")]
struct Tire_ {
    s: Session,
}

/// A saved state of a Tire (restore it into the same Tire).
#[pyclass(name = "Snapshot", module = "ringtire._ringtire")]
#[derive(Clone)]
struct Snapshot_ {
    tire: Tire,
    active: usize,
}

#[allow(clippy::too_many_arguments)] // the wheel's and the terrain's quantities, each by name
fn inputs(
    position: Vec<f64>,
    velocity: Vec<f64>,
    quaternion: Vec<f64>,
    angular_velocity: Vec<f64>,
    terrain_height: f64,
    terrain_normal: Vec<f64>,
    mu_scale: f64,
) -> PyResult<(WheelKinematics, TerrainInput)> {
    let k = WheelKinematics::from_quaternion(
        arr("position", position)?,
        arr("velocity", velocity)?,
        arr("quaternion", quaternion)?,
        arr("angular_velocity", angular_velocity)?,
    );
    let t = TerrainInput {
        height: terrain_height,
        normal: arr("terrain_normal", terrain_normal)?,
        mu_scale,
    };
    Ok((k, t))
}

fn out_dict<'py>(py: Python<'py>, o: &HostOutput, active: &str) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("force", o.force.to_vec())?;
    d.set_item("moment", o.moment.to_vec())?;
    for (k, v) in outputs(o) {
        d.set_item(k, v)?;
    }
    d.set_item("in_contact", o.tire.in_contact)?;
    d.set_item("surface", active)?;
    Ok(d)
}

impl Tire_ {
    /// The wheel's kinematics and terrain from `initialize`'s and `step`'s arguments, the
    /// surface switched first when one is given.
    #[allow(clippy::too_many_arguments)]
    fn prepare(
        &mut self,
        position: Vec<f64>,
        velocity: Vec<f64>,
        quaternion: Vec<f64>,
        angular_velocity: Vec<f64>,
        terrain_height: f64,
        terrain_normal: Vec<f64>,
        mu_scale: f64,
        surface: Option<String>,
    ) -> PyResult<(WheelKinematics, TerrainInput)> {
        let kt = inputs(
            position,
            velocity,
            quaternion,
            angular_velocity,
            terrain_height,
            terrain_normal,
            mu_scale,
        )?;
        if let Some(s) = surface {
            self.s.switch(&s).map_err(err)?;
        }
        Ok(kt)
    }
}

#[pymethods]
impl Tire_ {
    #[new]
    #[pyo3(signature = (params = String::new(), surface = "rigid_road".to_string(), load = None, internal_step = ring_model::integrate::DEFAULT_INTERNAL_STEP, pressure = None))]
    fn new(
        params: String,
        surface: String,
        load: Option<f64>,
        internal_step: f64,
        pressure: Option<f64>,
    ) -> PyResult<Self> {
        Ok(Self {
            s: Session::new(&params, &surface, load, pressure, internal_step).map_err(err)?,
        })
    }

    /// The set's name, its origin, the surfaces, the surface in use, the static load.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("parameter_set", &self.s.set.name)?;
        d.set_item("origin", &self.s.set.origin)?;
        d.set_item("surfaces", self.s.surfaces.clone())?;
        d.set_item("surface", &self.s.surfaces[self.s.active])?;
        d.set_item("load_N", self.s.load)?;
        d.set_item("unloaded_radius_m", self.s.tire.model.tire.r0)?;
        Ok(d)
    }

    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (position, velocity, quaternion = vec![1.0, 0.0, 0.0, 0.0], angular_velocity = vec![0.0, 0.0, 0.0], terrain_height = 0.0, terrain_normal = vec![0.0, 0.0, 1.0], mu_scale = 1.0, surface = None))]
    fn initialize<'py>(
        &mut self,
        py: Python<'py>,
        position: Vec<f64>,
        velocity: Vec<f64>,
        quaternion: Vec<f64>,
        angular_velocity: Vec<f64>,
        terrain_height: f64,
        terrain_normal: Vec<f64>,
        mu_scale: f64,
        surface: Option<String>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (k, t) = self.prepare(
            position,
            velocity,
            quaternion,
            angular_velocity,
            terrain_height,
            terrain_normal,
            mu_scale,
            surface,
        )?;
        let o = self.s.initialize(&k, &t).map_err(err)?;
        out_dict(py, &o, &self.s.surfaces[self.s.active])
    }

    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (dt, position, velocity, quaternion = vec![1.0, 0.0, 0.0, 0.0], angular_velocity = vec![0.0, 0.0, 0.0], terrain_height = 0.0, terrain_normal = vec![0.0, 0.0, 1.0], mu_scale = 1.0, surface = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        dt: f64,
        position: Vec<f64>,
        velocity: Vec<f64>,
        quaternion: Vec<f64>,
        angular_velocity: Vec<f64>,
        terrain_height: f64,
        terrain_normal: Vec<f64>,
        mu_scale: f64,
        surface: Option<String>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (k, t) = self.prepare(
            position,
            velocity,
            quaternion,
            angular_velocity,
            terrain_height,
            terrain_normal,
            mu_scale,
            surface,
        )?;
        let o = self.s.step(dt, &k, &t).map_err(err)?;
        out_dict(py, &o, &self.s.surfaces[self.s.active])
    }

    fn snapshot(&self) -> Snapshot_ {
        let (tire, active) = self.s.snapshot();
        Snapshot_ { tire, active }
    }

    fn restore(&mut self, s: &Snapshot_) {
        self.s.restore((s.tire, s.active));
    }
}

/// The parameter table: one dictionary per parameter.
#[pyfunction]
fn parameters<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    let l = PyList::empty(py);
    for p in all_specs() {
        let d = PyDict::new(py);
        d.set_item("key", p.key)?;
        d.set_item("symbol", p.symbol)?;
        d.set_item("unit", p.unit())?;
        d.set_item("role", format!("{:?}", p.role).to_lowercase())?;
        d.set_item("scope", format!("{:?}", p.scope).to_lowercase())?;
        let (lo, hi) = match p.valid {
            Valid::Positive => (Some(0.0), None),
            Valid::NonNegative => (Some(0.0), None),
            Valid::Between(a, b) => (Some(a), Some(b)),
            _ => (None, None),
        };
        d.set_item("min", lo)?;
        d.set_item("max", hi)?;
        d.set_item("default", p.default)?;
        d.set_item("meaning", p.meaning)?;
        l.append(d)?;
    }
    Ok(l)
}

fn record<'py>(py: Python<'py>, reports: &[Report]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in flat_record(reports, &[]) {
        match v {
            Flat::Number(x) => d.set_item(k, x)?,
            Flat::List(l) => d.set_item(k, l)?,
        }
    }
    Ok(d)
}

fn settings(
    params: String,
    surface: Option<String>,
    load: Option<f64>,
    pressure: Option<f64>,
    dt: f64,
    speed: Option<f64>,
) -> TestSettings {
    TestSettings {
        params,
        surface,
        load,
        pressure,
        dt,
        speed,
    }
}

/// One virtual test: (values with ringsim's JSON keys, history columns by name).
#[pyfunction]
#[pyo3(signature = (name, params = String::new(), surface = None, load = None, dt = 1e-3, speed = None, pressure = None))]
#[allow(clippy::too_many_arguments)]
fn run_test<'py>(
    py: Python<'py>,
    name: String,
    params: String,
    surface: Option<String>,
    load: Option<f64>,
    dt: f64,
    speed: Option<f64>,
    pressure: Option<f64>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let s = settings(params, surface, load, pressure, dt, speed);
    let r = py.allow_threads(|| crate::run_test(&name, &s)).map_err(err)?;
    let h = PyDict::new(py);
    for (n, c) in r.history.names.iter().zip(&r.history.columns) {
        h.set_item(n, c.clone())?;
    }
    Ok((record(py, std::slice::from_ref(&r))?, h))
}

/// The thesis's identification on the rigid road and every soil (or `surface`): ringsim's
/// `identify --json` values.
#[pyfunction]
#[pyo3(signature = (params = String::new(), surface = None, load = None, dt = 1e-3, pressure = None))]
fn identify<'py>(
    py: Python<'py>,
    params: String,
    surface: Option<String>,
    load: Option<f64>,
    dt: f64,
    pressure: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = settings(params, surface, load, pressure, dt, None);
    let r = py.allow_threads(|| crate::identify(&s)).map_err(err)?;
    record(py, &r)
}

#[pymodule]
fn _ringtire(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Tire_>()?;
    m.add_class::<Snapshot_>()?;
    m.add_function(wrap_pyfunction!(parameters, m)?)?;
    m.add_function(wrap_pyfunction!(run_test, m)?)?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add("TESTS", TESTS.to_vec())?;
    m.add("RingTireError", m.py().get_type::<RingTireError>())?;
    Ok(())
}

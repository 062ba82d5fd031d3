//! The virtual-test layer under the tire and the soil tests: what every test returns
//! ([`VirtualTestResult`], [`Curve`], [`MeshStats`]), its options ([`TestOptions`],
//! [`Fidelity`], [`RigOptions`]), run counters and result helpers ([`record`]), checkpoints on
//! disk ([`checkpoint`]), the tests' identities ([`TestSpec`]), progress lines, timing and VTK
//! output.

pub mod checkpoint;
pub mod options;
pub mod record;
pub mod spec;

pub use options::RigOptions;
pub use record::RunStats;
pub use spec::TestSpec;

use fe_engine::error::FeError;
use fe_engine::{Simulation, StaticStep};
use std::path::PathBuf;
use std::time::Instant;

/// Mesh and time-step presets: `Quick` keeps every test together in CI under a few minutes,
/// `Full` is the reference (≈ 25k DOFs), `Fine` the mesh-convergence check above it: its own
/// mesh (at least 1.5× finer than Full's in the contact window, through the tread and along the
/// sidewall), every test and solver setting Full's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fidelity {
    Quick,
    Full,
    Fine,
}

impl Fidelity {
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::Quick => "quick",
            Fidelity::Full => "full",
            Fidelity::Fine => "fine",
        }
    }

    /// The fidelity of a name of [`Fidelity::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        [Fidelity::Quick, Fidelity::Full, Fidelity::Fine]
            .into_iter()
            .find(|f| f.name() == name)
    }

    /// The fidelity of the command lines' `--quick` and `--fine` flags (neither: Full).
    pub fn from_flags(quick: bool, fine: bool) -> Self {
        match (quick, fine) {
            (true, _) => Fidelity::Quick,
            (false, true) => Fidelity::Fine,
            (false, false) => Fidelity::Full,
        }
    }
}

/// A curve for the report: name, axis labels with units, abscissae and ordinates (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub name: String,
    pub x_label: String,
    pub y_label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

impl Curve {
    pub fn new(name: &str, x_label: &str, y_label: &str, x: Vec<f64>, y: Vec<f64>) -> Self {
        Curve {
            name: name.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x,
            y,
        }
    }

    /// CSV text `x_label,y_label` then one row per point.
    pub fn to_csv(&self) -> String {
        let mut s = format!("{},{}\n", self.x_label, self.y_label);
        for (a, b) in self.x.iter().zip(&self.y) {
            s.push_str(&format!("{a:?},{b:?}\n"));
        }
        s
    }
}

/// Size of the model a test ran on.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct MeshStats {
    /// `quick` or `full`.
    pub fidelity: String,
    pub nodes: usize,
    pub elements: usize,
    /// Unknowns of the test's model (free DOFs plus rigid-body coordinates).
    pub equations: usize,
    /// Nodes of the axisymmetric section.
    pub section_nodes: usize,
    /// Hoop sectors of the revolved mesh (0 for a sector model or an axisymmetric one).
    pub hoop_sectors: usize,
    pub hoop_fine_deg: f64,
    pub hoop_coarse_deg: f64,
    /// Fine window `[from, to]` in degrees (−90° = the bottom of the wheel).
    pub window_deg: [f64; 2],
}

/// What every virtual test returns (the tire engineer's and the soil engineer's).
#[derive(Clone, Debug)]
pub struct VirtualTestResult {
    pub test: String,
    pub surface: String,
    /// Static load of the test, N.
    pub load: f64,
    /// Identified ring_model parameter keys (`ringsim params`), SI.
    pub values: Vec<(String, f64)>,
    /// The same keys from the thesis's single-mass formulas where they differ (dampers).
    pub thesis_method: Vec<(String, f64)>,
    /// Other results that are not parameters (frequencies, damping ratios, loaded radius…), SI,
    /// the unit in the key (`bounce_frequency_Hz`, `xi_tot`, `static_deflection_m`).
    pub info: Vec<(String, f64)>,
    /// Response histories for the model-based fit (`ring_model::fit`).
    pub targets: Vec<ring_model::fit::Target>,
    /// Curves for the report.
    pub curves: Vec<Curve>,
    /// VTK files of the deformed state(s).
    pub vtk: Vec<PathBuf>,
    pub mesh: MeshStats,
    /// Solver settings used (steps, tolerances, time integration).
    pub solver: String,
    pub wall_time_s: f64,
    pub notes: Vec<String>,
    /// The source commit the test ran at (set by the pipeline; kept when a result is reused).
    pub commit: Option<String>,
    /// The fingerprint of the engine that ran the test (`fe_engine::fingerprint`; set by the
    /// pipeline, kept when a result is reused: a result is reused only by the same engine).
    pub engine_fingerprint: Option<String>,
}

impl VirtualTestResult {
    pub fn new(test: &str, surface: &str, load: f64) -> Self {
        VirtualTestResult {
            test: test.into(),
            surface: surface.into(),
            load,
            values: Vec::new(),
            thesis_method: Vec::new(),
            info: Vec::new(),
            targets: Vec::new(),
            curves: Vec::new(),
            vtk: Vec::new(),
            mesh: MeshStats::default(),
            solver: String::new(),
            wall_time_s: 0.0,
            notes: Vec::new(),
            commit: None,
            engine_fingerprint: None,
        }
    }

    /// The value of a parameter key, if the test identified it.
    pub fn value(&self, key: &str) -> Option<f64> {
        self.values.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }

    /// The value of an info key.
    pub fn info_value(&self, key: &str) -> Option<f64> {
        self.info.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }
}

/// The thesis's static test load (the load of its tables and virtual tests), N.
pub const RATED_LOAD: f64 = 18_911.0;

/// Options of a virtual test.
#[derive(Clone, Debug)]
pub struct TestOptions {
    /// Static load of the test, N (the thesis's 18.911 kN by default).
    pub load: f64,
    pub fidelity: Fidelity,
    /// Where to write the VTK files of the deformed states (none if `None`).
    pub out_dir: Option<PathBuf>,
    /// Time step of the transients, s (`None`: the fidelity's default).
    pub dt: Option<f64>,
    /// Print progress lines on stderr.
    pub verbose: bool,
    /// Spindle lateral stiffness from the spindle test, for `σ = kf / kl` in the steering test.
    pub kl: Option<f64>,
    /// Soil rig settings (the defaults make the tables; the diagnosis varies them).
    pub soil_rig: RigOptions,
    /// Linear solver of the soil rigs' non-symmetric tangents (Cam-clay, non-associative
    /// Drucker–Prager; `regenerate --nonsymmetric`); `None`: the test's own default, the reused
    /// LU for the static tests and [`crate::on_soil::ROLLING_NONSYMMETRIC`] for the rolling ones.
    /// The solvers agree to 1e-6 per solve, but a plastic roll's increment path (where it cuts
    /// back) and hence where it may stall depend on the solver (SOIL.md, "Where a roll's
    /// iterations go").
    pub nonsymmetric: Option<fe_engine::NonsymmetricSolve>,
    /// Where the rolling tests on soil keep checkpoints of their pressed rigs and rolls, and
    /// the earlier runs' checkpoints they continue from (`soil::checkpoint`; none if `None`).
    pub checkpoints: Option<checkpoint::Checkpoints>,
}

impl Default for TestOptions {
    fn default() -> Self {
        TestOptions {
            load: RATED_LOAD,
            fidelity: Fidelity::Quick,
            out_dir: None,
            dt: None,
            verbose: false,
            kl: None,
            soil_rig: Default::default(),
            nonsymmetric: Default::default(),
            checkpoints: None,
        }
    }
}

impl TestOptions {
    pub fn new(load: f64, fidelity: Fidelity) -> Self {
        TestOptions {
            load,
            fidelity,
            ..Default::default()
        }
    }
}

/// Progress line `[test] msg` through the FE's log ([`fe_engine::log::line`]) when the options
/// ask for it (`opts.verbose`).
pub fn progress(opts: &TestOptions, test: &str, msg: &str) {
    if opts.verbose {
        fe_engine::log::line(test, msg);
    }
}

/// Writes `sim`'s state to `<out_dir>/<name>.vtu` when an output directory is set.
pub fn vtk(opts: &TestOptions, sim: &Simulation, name: &str) -> Result<Option<PathBuf>, FeError> {
    vtk_in(opts.out_dir.as_deref(), sim, name)
}

/// Writes `sim`'s state to `<dir>/<name>.vtu` when `dir` is set (the directory created).
pub fn vtk_in(dir: Option<&std::path::Path>, sim: &Simulation, name: &str) -> Result<Option<PathBuf>, FeError> {
    let Some(dir) = dir else { return Ok(None) };
    std::fs::create_dir_all(dir).map_err(|e| FeError::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let p = dir.join(format!("{name}.vtu"));
    fe_engine::output::write_vtu(&p, sim, &[])?;
    Ok(Some(p))
}

/// Static step of one increment from the current time to `t_end` (with cutbacks).
pub fn one_increment(sim: &Simulation, t_end: f64, tol: f64) -> StaticStep {
    let dt = t_end - sim.state.time;
    StaticStep {
        t_end,
        dt,
        dt_min: dt * 1e-3,
        dt_max: dt,
        max_iterations: 30,
        tolerance: tol,
        line_search: true,
    }
}

/// Wall-clock timer.
pub struct Timer(Instant);
impl Timer {
    pub fn start() -> Self {
        Timer(Instant::now())
    }
    pub fn secs(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

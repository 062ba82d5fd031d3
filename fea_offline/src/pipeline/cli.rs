//! The `regenerate` and `report` subcommands, and the table arguments `plan` shares.

use super::regenerate::{self, Method, Options, Progress};
use fe_tire::tire::Fidelity;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

/// `fea_offline regenerate`.
#[derive(Debug, clap::Args)]
pub struct RegenerateArgs {
    #[command(flatten)]
    pub table: TableArgs,
    /// The table to write (the other method's table is written next to it).
    #[arg(long, default_value = "param_sets/rhd_315_80r22_5_fe.toml")]
    pub out: PathBuf,
    /// Results directory (results.json, target histories, VTK files).
    #[arg(long, default_value = "out/fe")]
    pub results: PathBuf,
    /// Tests run at once.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Also write the report into the results directory.
    #[arg(long)]
    pub report: bool,
}

/// What a table is made of and how its tests run: the arguments of `regenerate` and of `plan`
/// (a sweep: several tires and pressures, one table each).
#[derive(Debug, clap::Args)]
pub struct TableArgs {
    /// Tire file (`plan`: one or more, comma-separated).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "fea_offline/tires/rhd_315_80r22_5_calibrated.toml"
    )]
    pub tire: Vec<PathBuf>,
    /// Inflation pressures, kPa, instead of the tire file's (`plan`: one table per tire and
    /// pressure): the tire as its file describes it (mould and calibration at the file's
    /// pressure, the same moduli) inflated to this pressure.
    #[arg(long, value_delimiter = ',')]
    pub pressures: Vec<f64>,
    /// Surfaces (rigid_road and soils of fea_offline/soils/).
    #[arg(long, value_delimiter = ',', default_value = "rigid_road,dense_sand")]
    pub surfaces: Vec<String>,
    /// Static loads, kN.
    #[arg(long, value_delimiter = ',', default_value = "18.911")]
    pub loads: Vec<f64>,
    /// Coarse meshes and few steps (CI).
    #[arg(long, conflicts_with = "fine")]
    pub quick: bool,
    /// The mesh-convergence check above Full: a 1.5× finer mesh, Full's steps.
    #[arg(long)]
    pub fine: bool,
    /// Identification of the dampers: the thesis's single-mass formulas or the model-based fit.
    #[arg(long, value_parser = ["thesis", "fit"], default_value = "fit")]
    pub identify: String,
    /// Set name [default: the output file's name].
    #[arg(long)]
    pub name: Option<String>,
    /// Soil material: `file` (each soil file's `default_model`), `j2` (the thesis's
    /// elastic–perfectly plastic solid), `drucker_prager`, `mohr_coulomb` or `cam_clay`
    /// (modified Cam-clay on the triaxial critical-state line; soil files with a `[cam_clay]`
    /// section).
    #[arg(long, value_parser = ["file", "j2", "drucker_prager", "mohr_coulomb", "cam_clay"], default_value = "file")]
    pub soil_model: String,
    /// Results directories of earlier runs (same tire file, fidelity, soil material) whose
    /// tests are reused instead of rerun: resume or extend a regeneration (comma-separated:
    /// the first that has a test gives it). A rolling test on soil that a killed run left
    /// unfinished continues from that run's checkpoints (`DIR/checkpoints`, same commit).
    #[arg(long, value_delimiter = ',')]
    pub reuse: Vec<PathBuf>,
    /// Soils of the survey: the plate pressure–sinkage test and the motion resistance at the
    /// thesis's 1.5 bar, 6 kN, 25 km/h, once whatever the loads (`none` for no survey).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "dense_sand,loose_sand,silty_sand,sand_and_gravel"
    )]
    pub survey: Vec<String>,
    /// Rolling tests on the table's soils, besides load–sinkage and spindle lateral:
    /// `traction` (kk_soil, a_soil, rr_soil, fr_soil) and/or `steering` (kf_soil, km_soil),
    /// at every load or at `@` loads in kN joined by `+` (`traction,steering@18.911`). Off by
    /// default (at Quick on the Cam-clay dense sand at 18.911 kN: traction 34 min, steering
    /// 46 min, a one-load regeneration with both 52 min on 2 cores): their keys then come from
    /// the corrected set, with a note in the table.
    #[arg(long, value_delimiter = ',')]
    pub soil_rolling: Vec<String>,
    /// Linear solver of the soil tests' non-symmetric tangents (Cam-clay, non-associative
    /// Drucker–Prager): `lu` (the last LU reused as the GMRES preconditioner while it converges),
    /// `lu-every-solve` (a factorization at every solve) or `gmres` (preconditioned by the
    /// symmetric part). They agree to 1e-6 per solve; a rolling test's increment path, and where
    /// it may stall, depends on the choice (SOIL.md). Default: `lu` for the static soil tests,
    /// `lu-every-solve` for the rolling ones (with `lu` the steering test's −1° roll at
    /// 18.911 kN stalls)
    #[arg(long, value_parser = nonsymmetric_solve)]
    pub nonsymmetric: Option<fe_engine::NonsymmetricSolve>,
    /// The tests' own progress lines (stages, Newton iterations) on stderr.
    #[arg(long)]
    pub verbose: bool,
}

impl TableArgs {
    /// The options of the table of `tire` at `pressure` (Pa; `None`: the tire file's), written
    /// to `out` with its results in `results`, `jobs` tests at a time.
    pub fn options(
        &self,
        tire: &Path,
        pressure: Option<f64>,
        out: &Path,
        results: &Path,
        jobs: usize,
    ) -> Result<Options, String> {
        Ok(Options {
            tire: tire.to_path_buf(),
            surfaces: self.surfaces.clone(),
            loads: self.loads.iter().map(|l| l * 1e3).collect(),
            pressure,
            fidelity: Fidelity::from_flags(self.quick, self.fine),
            method: if self.identify == "thesis" {
                Method::Thesis
            } else {
                Method::Fit
            },
            out: out.to_path_buf(),
            results: results.to_path_buf(),
            jobs,
            name: self.name.clone(),
            reuse: self.reuse.clone(),
            verbose: self.verbose,
            survey: self.survey.iter().filter(|s| s.as_str() != "none").cloned().collect(),
            soil_rolling: self
                .soil_rolling
                .iter()
                .map(|t| regenerate::RollingTest::parse(t))
                .collect::<Result<_, _>>()?,
            soil_model: match self.soil_model.as_str() {
                "file" => None,
                m => Some(fe_tire::soil::SoilModel::from_name(m).ok_or_else(|| {
                    format!("--soil-model {m}: use file, j2, drucker_prager, mohr_coulomb or cam_clay")
                })?),
            },
            nonsymmetric: self.nonsymmetric,
        })
    }

    /// The pressures, Pa, each a positive number of kPa (`None`: the tire file's when none is given).
    pub fn pressures_pa(&self) -> Result<Vec<Option<f64>>, String> {
        if self.pressures.is_empty() {
            return Ok(vec![None]);
        }
        self.pressures
            .iter()
            .map(|p| {
                (p.is_finite() && *p > 0.0)
                    .then_some(Some(p * 1e3))
                    .ok_or_else(|| format!("--pressures {p}: give positive pressures in kPa"))
            })
            .collect()
    }
}

/// `fea_offline report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Results directory of a regeneration (results.json).
    #[arg(long, default_value = "out/fe")]
    pub results: PathBuf,
    /// The regenerated table.
    #[arg(long, default_value = "param_sets/rhd_315_80r22_5_fe.toml")]
    pub table: PathBuf,
    /// Where to write report.md and its figures [default: the results directory].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

struct Bar(ProgressBar);

impl Bar {
    /// A line above the bar, or on stderr when the bar is hidden (not a terminal, as in CI).
    fn line(&self, text: &str) {
        if self.0.is_hidden() {
            eprintln!("{text}");
        } else {
            self.0.println(text);
        }
    }
}

impl Progress for Bar {
    fn message(&self, text: &str) {
        self.line(text);
    }
    fn begin(&self, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(0);
        self.0.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} tests")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
    }
    fn finished(&self, line: &str) {
        self.line(line);
        self.0.inc(1);
    }
}

/// `--nonsymmetric`: a solver by its one name ([`fe_engine::NonsymmetricSolve::name`]).
fn nonsymmetric_solve(s: &str) -> Result<fe_engine::NonsymmetricSolve, String> {
    fe_engine::NonsymmetricSolve::from_name(s)
        .ok_or_else(|| format!("use {}", fe_engine::NonsymmetricSolve::ALL.map(|n| n.name()).join(", ")))
}

/// Run `regenerate`.
pub fn run_regenerate(a: &RegenerateArgs) -> Result<(), String> {
    let pressures = a.table.pressures_pa()?;
    let (tire, pressure) = match (&a.table.tire[..], &pressures[..]) {
        ([tire], [p]) => (tire, *p),
        _ => {
            return Err(
                "regenerate makes one table: give one --tire and at most one --pressures (`plan` makes a sweep of several)"
                    .into(),
            );
        }
    };
    let opts = a.table.options(tire, pressure, &a.out, &a.results, a.jobs)?;
    let bar = Bar(ProgressBar::new(0));
    let outcome = regenerate::run(&opts, &bar)?;
    bar.0.finish_and_clear();
    for p in &outcome.written {
        if p.extension().is_some_and(|e| e == "toml" || e == "json") {
            eprintln!("wrote {}", p.display());
        }
    }
    eprintln!("{} tests in {:.1} s", outcome.results.len(), outcome.wall_time_s);
    if a.report {
        for p in super::report::write_report(&a.results.join("results.json"), &a.out, &a.results)? {
            if p.extension().is_some_and(|e| e == "md") {
                eprintln!("wrote {}", p.display());
            }
        }
    }
    Ok(())
}

/// Run `report`.
pub fn run_report(a: &ReportArgs) -> Result<(), String> {
    let dir = a.out.clone().unwrap_or_else(|| a.results.clone());
    for p in super::report::write_report(&a.results.join("results.json"), &a.table, &dir)? {
        if p.extension().is_some_and(|e| e == "md") {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

//! `fea_offline regenerate`: every virtual test on the FE tire (road) and on the FE tire on each
//! soil, per load, in parallel; identification (thesis method or model-based fit); one table
//! over the loads for every surface, written whole or not at all.

use super::table::{self, RimValues};
use super::{Identified, write_atomic};
use fe_tire::on_soil::{SoilRole, SoilTest};
use fe_tire::tire::{FeTire, Fidelity, RoadTest, TestOptions, TireDescription, VirtualTestResult};
use fe_tire::vtest::TestSpec;
use ring_model::fit::{
    DamperLaw, LATERAL_SPLIT, Splits, Target, VERTICAL_SPLIT, fit_with, get_param, parameters_with_split,
};
use ring_model::model::ModelOptions;
use ring_model::paramfile::ParamSet;
use ring_model::params::{RigidParams, SoilParams, TireParams};
use ring_model::virtual_tests::{Context, ScenarioConfig};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::time::Instant;

/// How the dampers are identified.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The thesis's single-mass formulas (log decrement → ξ → C = 2ξ√(km), dampers in series).
    Thesis,
    /// The model-based fit (`ring_model::fit`): the ring model reproduces the FE responses.
    Fit,
}

impl Method {
    /// Name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Thesis => "thesis",
            Method::Fit => "fit",
        }
    }
}

/// What to regenerate.
#[derive(Debug, Clone)]
pub struct Options {
    /// Tire file.
    pub tire: PathBuf,
    /// Surfaces: `rigid_road` and soil names (files in `fea_offline/soils/`).
    pub surfaces: Vec<String>,
    /// Static loads, N.
    pub loads: Vec<f64>,
    /// Inflation pressure, Pa, when not the tire file's: the tire is built as the file
    /// describes it (mould fitted and calibrated at the file's pressure, the same moduli) and
    /// inflated to this pressure instead. Recorded in the table's provenance.
    pub pressure: Option<f64>,
    /// Mesh and time presets.
    pub fidelity: Fidelity,
    /// Identification of the dampers.
    pub method: Method,
    /// The table to write (the other method's table is written next to it, `_thesis_method` or `_fit`).
    pub out: PathBuf,
    /// Directory for results.json, target histories, curves and VTK files.
    pub results: PathBuf,
    /// Tests run at once.
    pub jobs: usize,
    /// Set name (default: from the output file name).
    pub name: Option<String>,
    /// Soil material: `None` for each soil file's `default_model`, or the thesis's
    /// elastic–plastic J2, or Drucker–Prager for every soil.
    pub soil_model: Option<fe_tire::soil::SoilModel>,
    /// Results directory of an earlier run whose tests stand in for this run's (same tire
    /// file, fidelity and soil material): resume or extend a regeneration.
    /// (Several: the first that has a test gives it, e.g. the runs of two parts of a long
    /// regeneration.)
    pub reuse: Vec<PathBuf>,
    /// The tests' own progress lines on stderr.
    pub verbose: bool,
    /// Soils of the survey (plate pressure–sinkage, motion resistance at 1.5 bar, 6 kN), run
    /// once whatever the loads; they need not be table surfaces.
    pub survey: Vec<String>,
    /// Rolling tests on the table's soils, run besides load–sinkage and spindle lateral; their
    /// keys otherwise come from the corrected set.
    pub soil_rolling: Vec<RollingTest>,
    /// Linear solver of the soil tests' non-symmetric tangents (`--nonsymmetric`; `None`: each
    /// test's default, the reused LU or for the rolling tests `soil::ROLLING_NONSYMMETRIC`),
    /// recorded in each soil test's notes when one other than the reused LU is chosen.
    pub nonsymmetric: Option<fe_engine::NonsymmetricSolve>,
}

/// A rolling test on the table's soils (`regenerate --soil-rolling`).
#[derive(Debug, Clone, PartialEq)]
pub struct RollingTest {
    /// [`SoilTest::TractionSoil`] or [`SoilTest::SteeringSoil`].
    pub test: SoilTest,
    /// The loads (N) it runs at, each one of the run's loads; empty: every load.
    pub loads: Vec<f64>,
}

impl RollingTest {
    /// `traction` or `steering`, optionally `@` loads in kN joined by `+`
    /// (`steering@18.911`, `traction@10+18.911`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (name, at) = text.split_once('@').map_or((text, None), |(n, a)| (n, Some(a)));
        // the rolling tests' names without their `-soil`
        let test = match SoilTest::from_name(&format!("{name}-soil")).filter(|t| t.role() == SoilRole::Rolling) {
            Some(t) => t,
            None => {
                return Err(format!(
                    "--soil-rolling {text}: use traction or steering, optionally @ loads in kN joined by + (steering@18.911)"
                ));
            }
        };
        let loads = match at {
            None => Vec::new(),
            Some(a) => a
                .split('+')
                .map(|l| {
                    l.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite() && *x > 0.0)
                        .map(|x| x * 1e3)
                        .ok_or_else(|| format!("--soil-rolling {text}: `{l}` is not a load in kN"))
                })
                .collect::<Result<_, _>>()?,
        };
        Ok(RollingTest { test, loads })
    }

    /// Whether it runs at `load` (N).
    pub fn at(&self, load: f64) -> bool {
        self.loads.is_empty() || self.loads.iter().any(|l| (l - load).abs() < 1e-6)
    }
}

/// One virtual test to run.
pub(crate) struct Job {
    pub(crate) test: TestSpec,
    pub(crate) surface: String,
    pub(crate) load: f64,
    run: super::soil_link::JobFn,
}

impl Job {
    /// Whether this job is the test `test` on `surface` at `load` (N).
    pub(crate) fn is(&self, test: &str, surface: &str, load: f64) -> bool {
        self.test.name == test && self.surface == surface && (self.load - load).abs() < 1e-6
    }
}

/// The rigid-surface tests of the tire the table needs, in the thesis's order.
fn road_jobs(load: f64) -> Vec<Job> {
    RoadTest::ALL
        .into_iter()
        .filter(|t| t.in_table())
        .map(|t| Job {
            test: t.spec(),
            surface: "rigid_road".into(),
            load,
            run: Box::new(t.run_fn()),
        })
        .collect()
}

/// The table tests on a soil (given by name or file) at a load, labelled with the soil's own
/// name as its results are.
fn soil_jobs(soil: &SoilInput, load: f64, model: Option<fe_tire::soil::SoilModel>, rolling: &[SoilTest]) -> Vec<Job> {
    super::soil_link::table_jobs(&soil.soil, model, rolling)
        .into_iter()
        .map(|(test, f)| Job {
            test: test.spec(),
            surface: soil.soil.name.clone(),
            load,
            run: f,
        })
        .collect()
}

/// The survey tests of a soil (plate, motion resistance), listed under the first load.
fn survey_jobs(soil: &SoilInput, load: f64, model: Option<fe_tire::soil::SoilModel>) -> Vec<Job> {
    super::soil_link::survey_jobs(&soil.soil, model)
        .into_iter()
        .map(|(test, f)| Job {
            test: test.spec(),
            surface: soil.soil.name.clone(),
            load,
            run: f,
        })
        .collect()
}

/// The model-based fit at one load: the fitted dampers, the frequency and decay of every FE
/// response next to the ring model's with the thesis-method and the fitted sets, and the three
/// histories of each test (for the report's figures).
#[derive(Debug, Clone)]
pub struct FitOutcome {
    pub load: f64,
    pub result: ring_model::fit::FitResult,
    pub matches: Vec<ring_model::fit::ResponseMatch>,
    /// Per target: (test, surface, [FE, thesis-method model, fitted model]).
    pub curves: Vec<(ring_model::fit::FitTest, String, Vec<fe_tire::tire::Curve>)>,
}

/// Runs the fit's comparisons (`FitOutcome`).
fn fit_outcome(
    load: f64,
    result: ring_model::fit::FitResult,
    targets: &[Target],
    contexts: &[Context],
) -> Result<FitOutcome, String> {
    use fe_tire::tire::Curve;
    let matches = ring_model::fit::response_matches(&result, targets, contexts)
        .map_err(|e| format!("fit at {load:.0} N: {e}"))?;
    let mut curves = Vec::new();
    for tg in targets {
        let base = contexts
            .iter()
            .find(|c| c.surface() == tg.surface)
            .ok_or("no context")?;
        let ch = tg.test.channel();
        let mut cs = vec![Curve::new(
            &format!("FE tire: {ch}"),
            "time_s",
            ch,
            tg.time.clone(),
            tg.value.clone(),
        )];
        for (label, set) in [
            ("ring model, thesis method", &result.thesis_set),
            ("ring model, fitted", &result.set),
        ] {
            let ctx = base.with_set(set).map_err(|e| e.to_string())?;
            let r = tg.test.run(&ctx).map_err(|e| e.to_string())?;
            if let Some(m) = Target::from_report(tg.test, &r) {
                cs.push(Curve::new(&format!("{label}: {ch}"), "time_s", ch, m.time, m.value));
            }
        }
        curves.push((tg.test, tg.surface.clone(), cs));
    }
    Ok(FitOutcome {
        load,
        result,
        matches,
        curves,
    })
}

/// What `regenerate` produced.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The table written (identification `method`).
    pub set: ParamSet,
    /// The table of the other identification method.
    pub other: ParamSet,
    /// Every test's result.
    pub results: Vec<VirtualTestResult>,
    /// Per load: the model-based fit.
    pub fits: Vec<FitOutcome>,
    /// Paths written.
    pub written: Vec<PathBuf>,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// A soil of the run as the provenance names it: its file (relative to the workspace when
/// shipped), the file's content fingerprint and the material the tests use.
#[derive(Clone, Debug)]
pub(crate) struct SoilInput {
    /// The soil, read once; its own `name` labels its jobs, results and table surface.
    soil: std::sync::Arc<fe_tire::soil::Soil>,
    /// A table surface (`--surfaces`), not only a survey soil.
    in_table: bool,
    pub(crate) file: String,
    pub(crate) fingerprint: String,
    pub(crate) material: String,
}

impl SoilInput {
    fn read(name_or_path: &str, model: Option<fe_tire::soil::SoilModel>, in_table: bool) -> Result<Self, String> {
        let soil = fe_tire::soil::load(name_or_path).map_err(|e| e.to_string())?;
        let fingerprint = super::provenance::file_fingerprint(Path::new(&soil.file))?;
        let file = Path::new(&soil.file)
            .strip_prefix(fe_tire::workspace_dir())
            .map(|p| p.display().to_string())
            .unwrap_or_else(|_| soil.file.clone());
        let material = soil.material_summary(model.unwrap_or(soil.default_model));
        Ok(SoilInput {
            soil: std::sync::Arc::new(soil),
            in_table,
            file,
            fingerprint,
            material,
        })
    }

    pub(crate) fn name(&self) -> &str {
        &self.soil.name
    }
}

/// Subdirectory of a results directory with the rolling tests' checkpoints
/// (`soil::checkpoint`): a killed run's unfinished rolling tests continue from them when
/// the run is repeated with `--reuse` of its results directory.
pub const CHECKPOINTS: &str = "checkpoints";

/// Where progress goes (the CLI draws a progress bar; tests print nothing).
pub trait Progress: Sync {
    /// A message.
    fn message(&self, text: &str);
    /// `total` tests are about to run.
    fn begin(&self, total: usize);
    /// One test finished (its line).
    fn finished(&self, line: &str);
}

/// The inputs of a regeneration, read and checked before any FE runs: a bad load, tire or
/// soil stops it before the hours of FE start.
pub(crate) struct Inputs {
    /// The loads, N, ascending, each once.
    pub(crate) loads: Vec<f64>,
    pub(crate) desc: TireDescription,
    pub(crate) tire_fingerprint: String,
    /// The fingerprint of the engine of this binary (`fe_engine::fingerprint`).
    pub(crate) engine: &'static str,
    /// The table's soils (`--surfaces` other than the rigid road), in their order.
    table_soils: Vec<SoilInput>,
    /// The survey's soils (`--survey`).
    survey_soils: Vec<SoilInput>,
    /// Every soil once, by name (the table's first, in the `--surfaces` order): the table's
    /// surfaces, the provenance and the reuse check.
    pub(crate) soils: Vec<SoilInput>,
}

impl Inputs {
    pub(crate) fn read(opts: &Options) -> Result<Inputs, String> {
        let loads = checked_loads(opts)?;
        if !opts.surfaces.iter().any(|s| s == "rigid_road") {
            return Err(
                "--surfaces must include rigid_road: the tire's own parameters come from the rigid-road tests".into(),
            );
        }
        let desc = TireDescription::from_file(&opts.tire).map_err(|e| e.to_string())?;
        let tire_fingerprint = super::provenance::file_fingerprint(&opts.tire)?;
        let engine = super::provenance::engine()?;
        // each soil file's content fingerprint and material go into the provenance and decide
        // whether `--reuse` may stand in for its tests
        let mut table_soils: Vec<SoilInput> = Vec::new();
        let mut survey_soils: Vec<SoilInput> = Vec::new();
        for s in opts.surfaces.iter().filter(|s| *s != "rigid_road") {
            table_soils.push(SoilInput::read(s, opts.soil_model, true).map_err(|e| format!("--surfaces {s}: {e}"))?);
        }
        for s in &opts.survey {
            survey_soils.push(SoilInput::read(s, opts.soil_model, false).map_err(|e| format!("--survey {s}: {e}"))?);
        }
        let mut soils: Vec<SoilInput> = Vec::new();
        for s in table_soils.iter().chain(&survey_soils) {
            match soils.iter().find(|x| x.name() == s.name()) {
                Some(x) if x.fingerprint != s.fingerprint => {
                    return Err(format!(
                        "two soil files named `{}`: {} and {} (a soil's name labels its table surface)",
                        s.name(),
                        x.file,
                        s.file
                    ));
                }
                Some(_) => {}
                None => soils.push(s.clone()),
            }
        }
        Ok(Inputs {
            loads,
            desc,
            tire_fingerprint,
            engine,
            table_soils,
            survey_soils,
            soils,
        })
    }

    /// The soil of a job's surface, if it is one.
    pub(crate) fn soil(&self, surface: &str) -> Option<&SoilInput> {
        self.soils.iter().find(|s| s.name() == surface)
    }

    /// The pressure the tire is inflated to, Pa: `opts.pressure` or the tire file's.
    pub(crate) fn pressure(&self, opts: &Options) -> f64 {
        opts.pressure.unwrap_or(self.desc.inflation_pressure)
    }
}

/// The run's loads, ascending and each once, and every `--soil-rolling` load one of them.
fn checked_loads(opts: &Options) -> Result<Vec<f64>, String> {
    if opts.loads.is_empty() || opts.loads.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
        return Err(format!("--loads {:?}: give one or more positive loads", opts.loads));
    }
    let mut loads = opts.loads.clone();
    loads.sort_by(f64::total_cmp);
    loads.dedup();
    for t in &opts.soil_rolling {
        if let Some(l) = t.loads.iter().find(|r| !loads.iter().any(|l| (*r - l).abs() < 1e-6)) {
            return Err(format!(
                "--soil-rolling {}@{}: not one of --loads",
                t.test.name().trim_end_matches("-soil"),
                l / 1e3
            ));
        }
    }
    Ok(loads)
}

/// Every job of the run: the road tests at each load (a load-independent one at the first
/// only), the table soils' tests at each load, the survey once. The one list of what a
/// regeneration runs: `regenerate` runs it, `plan` writes it as a sweep's cases.
pub(crate) fn all_jobs(opts: &Options, inp: &Inputs) -> Vec<Job> {
    let mut jobs = Vec::new();
    for (i, &l) in inp.loads.iter().enumerate() {
        jobs.extend(road_jobs(l).into_iter().filter(|j| i == 0 || !j.test.load_independent));
        let rolling: Vec<SoilTest> = opts.soil_rolling.iter().filter(|t| t.at(l)).map(|t| t.test).collect();
        for s in &inp.table_soils {
            jobs.extend(soil_jobs(s, l, opts.soil_model, &rolling));
        }
    }
    for s in &inp.survey_soils {
        jobs.extend(survey_jobs(s, inp.loads[0], opts.soil_model));
    }
    jobs
}

/// The results of the earlier runs (`--reuse`) that may stand in for this run's tests, the
/// directories' in their order (the first that has a test gives it: [`reused_position`]).
pub(crate) fn reusable(opts: &Options, inp: &Inputs) -> Result<Vec<VirtualTestResult>, String> {
    let soil_fingerprints: Vec<(String, String)> = inp
        .soils
        .iter()
        .map(|s| (s.name().to_string(), s.fingerprint.clone()))
        .collect();
    let mut reused = Vec::new();
    for dir in &opts.reuse {
        reused.extend(super::reuse::load(
            dir,
            inp.engine,
            &inp.tire_fingerprint,
            opts.fidelity.name(),
            super::reuse::Inflation {
                given: opts.pressure,
                tire_file: inp.desc.inflation_pressure,
            },
            opts.soil_model.map_or("file", |m| m.name()),
            &soil_fingerprints,
        )?);
    }
    Ok(reused)
}

/// Where job `j`'s result is among the reusable ones, if it is.
pub(crate) fn reused_position(reused: &[VirtualTestResult], j: &Job) -> Option<usize> {
    reused.iter().position(|r| j.is(&r.test, &r.surface, r.load))
}

/// The results of a run in the order it keeps them: the reused ones first, in the reused
/// files' order (`kept`: each with its [`reused_position`]; a regeneration from stored results
/// merges them, and writes them, in the order of the run that made them), then the ones that
/// ran in the jobs' order, then the load-independent tests' copies for the other loads.
pub(crate) fn in_run_order(
    mut kept: Vec<(usize, VirtualTestResult)>,
    ran: Vec<VirtualTestResult>,
    loads: &[f64],
) -> Vec<VirtualTestResult> {
    kept.sort_by_key(|(i, _)| *i);
    let mut results: Vec<VirtualTestResult> = kept.into_iter().map(|(_, r)| r).collect();
    results.extend(ran);
    add_load_independent_copies(&mut results, loads);
    results
}

/// The earlier runs' results that stand in for this run's jobs (`--reuse`): removed from
/// `jobs` and returned with their [`reused_position`].
fn take_reused(opts: &Options, inp: &Inputs, jobs: &mut Vec<Job>) -> Result<Vec<(usize, VirtualTestResult)>, String> {
    let reused = reusable(opts, inp)?;
    let mut kept: Vec<(usize, VirtualTestResult)> = Vec::new();
    jobs.retain(|j| match reused_position(&reused, j) {
        Some(i) => {
            kept.push((i, reused[i].clone()));
            false
        }
        None => true,
    });
    kept.sort_by_key(|(i, _)| *i);
    Ok(kept)
}

/// Run everything and write the tables.
pub fn run(opts: &Options, progress: &dyn Progress) -> Result<Outcome, String> {
    let start = Instant::now();
    let inp = Inputs::read(opts)?;
    let mut jobs = all_jobs(opts, &inp);
    let kept = take_reused(opts, &inp, &mut jobs)?;
    let kept_results: Vec<VirtualTestResult> = kept.iter().map(|(_, r)| r.clone()).collect();
    let tire = build_tire(opts, &inp, progress)?;
    if !kept_results.is_empty() {
        progress.message(&format!(
            "{} test(s) reused from {}",
            kept_results.len(),
            opts.reuse
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    progress.message(&format!(
        "{} virtual tests at {} load(s), {} at a time",
        jobs.len(),
        inp.loads.len(),
        opts.jobs
    ));
    // results.json is written (atomically) before the first test, with the reused tests, and
    // rewritten as each test finishes: a run that is killed (a machine's reboot, a job's time
    // limit) keeps its finished tests for `--reuse`, and its directory is one `--reuse` takes
    // (with the rolling tests' checkpoints) even if no test had finished
    write_results(opts, &inp, &kept_results, &[])?;
    let outcomes = Runner {
        opts,
        inp: &inp,
        tire: &tire,
        progress,
    }
    .run_all(&jobs, kept_results)?;
    let failures: Vec<String> = outcomes.iter().filter_map(|r| r.as_ref().err().cloned()).collect();
    let ran: Vec<VirtualTestResult> = outcomes.into_iter().filter_map(Result::ok).collect();
    let results = in_run_order(kept, ran, &inp.loads);
    // on any failure the tests that did run are kept (results, not a table) so that `--reuse`
    // resumes: a failed test, or a table that cannot be built or written from finished ones
    let keep = |results: &[VirtualTestResult]| {
        if results.is_empty() {
            return String::new();
        }
        match write_results(opts, &inp, results, &[]) {
            Ok(_) => format!(
                "; the {} finished tests are in {} (rerun with --reuse {} to run only what is missing)",
                results.len(),
                opts.results.join("results.json").display(),
                opts.results.display()
            ),
            Err(e) => format!("; the finished tests could not be kept: {e}"),
        }
    };
    if !failures.is_empty() {
        return Err(format!(
            "{} of {} tests failed, no table written: {}{}",
            failures.len(),
            jobs.len(),
            failures.join("; "),
            keep(&results)
        ));
    }
    match write_tables(opts, &inp, &results, progress) {
        Ok((set, other, fits, written)) => Ok(Outcome {
            set,
            other,
            results,
            fits,
            written,
            wall_time_s: start.elapsed().as_secs_f64(),
        }),
        Err(e) => Err(format!("{e}{}", keep(&results))),
    }
}

/// The tire of the run: built from its description at the run's fidelity and inflated to
/// the run's pressure.
pub(crate) fn build_tire(opts: &Options, inp: &Inputs, progress: &dyn Progress) -> Result<FeTire, String> {
    let pressure = inp.pressure(opts);
    progress.message(&format!(
        "building the {} tire ({} fidelity): section, inflation to {:.0} kPa",
        inp.desc.name,
        opts.fidelity.name(),
        pressure / 1e3
    ));
    FeTire::build(&inp.desc, pressure, opts.fidelity).map_err(|e| format!("tire {}: {e}", opts.tire.display()))
}

/// The load-independent tests' results, run at the first load, stand for the other loads.
fn add_load_independent_copies(results: &mut Vec<VirtualTestResult>, loads: &[f64]) {
    let mut copies: Vec<VirtualTestResult> = Vec::new();
    for r in results.iter().filter(|r| {
        r.surface == "rigid_road"
            && RoadTest::from_name(&r.test).is_some_and(|t| t.spec().load_independent)
            && (r.load - loads[0]).abs() < 1e-6
    }) {
        for &l in &loads[1..] {
            if results
                .iter()
                .any(|x| x.test == r.test && x.surface == r.surface && (x.load - l).abs() < 1e-6)
            {
                continue;
            }
            let mut c = r.clone();
            c.load = l;
            c.notes.push(format!(
                "load-independent procedure: the result of the run at {:.0} N",
                loads[0]
            ));
            copies.push(c);
        }
    }
    results.extend(copies);
}

/// The jobs' runner: each test on the built tire with this run's options, checkpoints and
/// provenance, results.json rewritten as each one finishes.
pub(crate) struct Runner<'a> {
    pub(crate) opts: &'a Options,
    pub(crate) inp: &'a Inputs,
    pub(crate) tire: &'a FeTire,
    pub(crate) progress: &'a dyn Progress,
}

impl Runner<'_> {
    /// The options of job `j`'s test: its load, the run's fidelity and solver, its VTK
    /// directory and the rolling tests' checkpoints (this run's, and the reused runs' to
    /// continue from: a file must be of the same commit, tire and soil; the test checks the
    /// rest).
    fn test_options(&self, j: &Job) -> TestOptions {
        let opts = self.opts;
        let mut o = TestOptions::new(j.load, opts.fidelity);
        o.verbose = opts.verbose;
        o.out_dir = Some(opts.results.join("vtk").join(format!("{}_{:.0}N", j.surface, j.load)));
        o.nonsymmetric = opts.nonsymmetric;
        let soil_fingerprint = self.inp.soil(&j.surface).map_or("", |s| s.fingerprint.as_str());
        o.checkpoints = Some(fe_tire::vtest::checkpoint::Checkpoints {
            write: opts.results.join(CHECKPOINTS),
            read: opts.reuse.iter().map(|d| d.join(CHECKPOINTS)).collect(),
            tag: fe_tire::vtest::checkpoint::Checkpoints::run_tag(
                super::provenance::source(),
                &self.inp.tire_fingerprint,
                self.tire.pressure,
                soil_fingerprint,
            ),
        });
        o
    }

    /// Runs job `j`, its result stamped with the source and the engine that ran it.
    pub(crate) fn run_one(&self, j: &Job) -> Result<VirtualTestResult, String> {
        (j.run)(self.tire, &self.test_options(j))
            .map(|mut r| {
                r.commit = Some(super::provenance::source().to_string());
                r.engine_fingerprint = Some(self.inp.engine.to_string());
                // (the rolling tests name their solver in their solver text, default or not)
                if let Some(s) = self
                    .opts
                    .nonsymmetric
                    .filter(|s| j.surface != "rigid_road" && *s != fe_engine::NonsymmetricSolve::default())
                {
                    r.notes.push(format!(
                        "non-symmetric tangents solved by `{}` (regenerate --nonsymmetric)",
                        s.name()
                    ));
                }
                r
            })
            .map_err(|e| format!("{} on {} at {:.0} N failed: {e}", j.test.name, j.surface, j.load))
    }

    /// Keeps a finished result: results.json rewritten with it, its checkpoints removed.
    fn keep(&self, j: &Job, finished: &[VirtualTestResult]) {
        match write_results(self.opts, self.inp, finished, &[]) {
            Err(e) => self.progress.message(&format!(
                "warning: the finished tests could not be kept as they finished: {e}"
            )),
            // the result is kept: its checkpoints are no longer needed
            Ok(_) => self.remove_checkpoints(j),
        }
    }

    /// Removes job `j`'s checkpoints (its result is kept), a warning if they cannot be.
    pub(crate) fn remove_checkpoints(&self, j: &Job) {
        let checkpoint_dir = self.opts.results.join(CHECKPOINTS);
        if let Err(e) = fe_tire::vtest::checkpoint::remove(
            &checkpoint_dir,
            &fe_tire::vtest::checkpoint::test_prefix(j.test.name, &j.surface, j.load),
        ) {
            self.progress.message(&format!(
                "warning: the checkpoints of {} in {} could not be removed: {e}",
                j.test.name,
                checkpoint_dir.display()
            ));
        }
    }

    /// Runs every job, `opts.jobs` at a time, longest first (LPT scheduling: each worker takes
    /// the next job of a queue ordered by expected cost, so that the long soil tests do not
    /// start last); one outcome per job, in the jobs' order. `finished`: the results kept so
    /// far (the reused ones), which each new one joins in results.json.
    fn run_all(
        &self,
        jobs: &[Job],
        finished: Vec<VirtualTestResult>,
    ) -> Result<Vec<Result<VirtualTestResult, String>>, String> {
        let total = jobs.len();
        self.progress.begin(total);
        let done = Mutex::new(0usize);
        let finished = Mutex::new(finished);
        let run_job = |j: &Job| -> Result<VirtualTestResult, String> {
            let t0 = Instant::now();
            let r = self.run_one(j);
            let mut d = done.lock().unwrap_or_else(|p| p.into_inner());
            *d += 1;
            self.progress.finished(&format!(
                "[{:>3}/{total}] {:<18} {:<12} {:>8.0} N  {:>7.1} s  {}",
                *d,
                j.test.name,
                j.surface,
                j.load,
                t0.elapsed().as_secs_f64(),
                if r.is_ok() { "ok" } else { "FAILED" }
            ));
            drop(d);
            if let Ok(v) = &r {
                let mut f = finished.lock().unwrap_or_else(|p| p.into_inner());
                f.push(v.clone());
                self.keep(j, &f);
            }
            r
        };
        let mut queue: Vec<usize> = (0..jobs.len()).collect();
        queue.sort_by(|&a, &b| jobs[b].test.cost_s.total_cmp(&jobs[a].test.cost_s));
        let next = AtomicUsize::new(0);
        let slots: Vec<Mutex<Option<Result<VirtualTestResult, String>>>> =
            jobs.iter().map(|_| Mutex::new(None)).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.opts.jobs.max(1))
            .build()
            .map_err(|e| e.to_string())?;
        pool.scope(|sc| {
            for _ in 0..self.opts.jobs.max(1) {
                sc.spawn(|_| {
                    while let Some(&k) = queue.get(next.fetch_add(1, AtomicOrdering::Relaxed)) {
                        let r = run_job(&jobs[k]);
                        *slots[k].lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
                    }
                });
            }
        });
        Ok(slots
            .into_iter()
            .map(|m| {
                m.into_inner()
                    .unwrap_or_else(|p| p.into_inner())
                    .unwrap_or_else(|| Err("not run".into()))
            })
            .collect())
    }
}

/// The main and the other method's set, the fits and the files written.
pub(crate) type Written = (ParamSet, ParamSet, Vec<FitOutcome>, Vec<PathBuf>);

/// The tables (both methods) identified from the finished tests, checked (every model
/// builds) and written whole, with results.json (`regenerate`'s and `collect`'s last step).
pub(crate) fn write_tables(
    opts: &Options,
    inp: &Inputs,
    results: &[VirtualTestResult],
    progress: &dyn Progress,
) -> Result<Written, String> {
    let loads = &inp.loads;
    let fallback_set = ParamSet::default_set();
    let mut built = Vec::new();
    let mut fits = Vec::new();
    for method in [Method::Thesis, Method::Fit] {
        let (b, f) = build_set(opts, inp, results, method, &fallback_set, progress)?;
        built.push(b);
        if method == Method::Fit {
            fits = f;
        }
    }
    let (thesis, fitted) = (built.remove(0), built.remove(0));
    let (main, other) = match opts.method {
        Method::Thesis => (thesis, fitted),
        Method::Fit => (fitted, thesis),
    };
    // every model must build: an inconsistent table is an error, not a file
    for s in [&main, &other] {
        for surf in s.surface_names() {
            for &l in loads {
                let r = s.resolve(surf, l).map_err(|e| e.to_string())?;
                ring_model::model::TireModel::new(&r, ModelOptions::default())
                    .map_err(|e| format!("the identified table on {surf} at {l:.0} N gives no ring model: {e}"))?;
            }
        }
    }
    let other_path = sibling(
        &opts.out,
        match opts.method {
            Method::Thesis => "fit",
            Method::Fit => "thesis_method",
        },
    );
    let mut written = Vec::new();
    write_atomic(&opts.out, &main.to_toml_string())?;
    written.push(opts.out.clone());
    write_atomic(&other_path, &other.to_toml_string())?;
    written.push(other_path);
    written.extend(write_results(opts, inp, results, &fits)?);
    Ok((main, other, fits, written))
}

/// `dir/stem_suffix.toml` next to `path`.
fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "set".into());
    path.with_file_name(format!("{stem}_{suffix}.toml"))
}

fn merged(results: &[VirtualTestResult], surface: &str, load: f64, thesis: bool) -> Identified {
    let mut m = Identified::default();
    for r in results
        .iter()
        .filter(|r| r.surface == surface && (r.load - load).abs() < 1e-6)
    {
        for (k, v) in &r.values {
            m.set(k, *v);
        }
        if thesis {
            for (k, v) in &r.thesis_method {
                m.set(k, *v);
            }
        }
    }
    m
}

fn targets_of(results: &[VirtualTestResult], load: f64) -> Vec<Target> {
    results
        .iter()
        .filter(|r| (r.load - load).abs() < 1e-6)
        .flat_map(|r| r.targets.iter().cloned())
        .collect()
}

/// The model-based fit at load `l`, from the thesis-method single-load set `set1`: the
/// dampers, the vertical and lateral splits and cl,soil fitted so that the ring model
/// reproduces the FE responses; the fitted values go into `road` and, for the soils
/// `soil_names` (in `soils`' order) with a target, into `soils`.
fn fit_at(
    l: f64,
    set1: &ParamSet,
    results: &[VirtualTestResult],
    soil_names: &[&str],
    road: &mut Identified,
    soils: &mut [Identified],
    progress: &dyn Progress,
) -> Result<FitOutcome, String> {
    let targets = targets_of(results, l);
    let contexts: Vec<Context> = set1
        .surface_names()
        .iter()
        .map(|s| {
            Context::new(
                set1,
                s,
                l,
                ModelOptions::default(),
                ScenarioConfig::default(),
                1e-3,
                ring_model::integrate::DEFAULT_INTERNAL_STEP,
            )
        })
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let targets: Vec<Target> = targets
        .into_iter()
        .filter(|t| contexts.iter().any(|c| c.surface() == t.surface))
        .collect();
    let params = parameters_with_split(&targets, &contexts, Splits::BOTH);
    progress.message(&format!(
        "fitting {} parameters ({}) to {} FE responses at {l:.0} N",
        params.len(),
        params.join(", "),
        targets.len()
    ));
    // the FE rubber's damping is a loss factor (Rayleigh β at each test's frequency)
    let f = fit_with(set1, &targets, &params, &contexts, &[], DamperLaw::Hysteretic)
        .map_err(|e| format!("fit at {l:.0} N: {e}"))?;
    for p in &f.parameters {
        match p.key {
            SoilParams::CL_SOIL => {
                for (i, s) in soil_names.iter().enumerate() {
                    if targets.iter().any(|t| t.surface == *s) {
                        soils[i].set(SoilParams::CL_SOIL, p.fitted);
                    }
                }
            }
            TireParams::CBZ => {
                road.set(TireParams::CBZ, p.fitted);
                road.set(TireParams::CBX, p.fitted);
            }
            VERTICAL_SPLIT => {
                // kbx stays the thesis's kbz (no test sees it apart); kbz = ktot ⊖ kvr
                // follows kvr in the table; the sidewall dampers follow cvr
                road.set(TireParams::KBX, table::kbz_of(road)?);
                road.set(TireParams::KVR, p.fitted);
                for k in [TireParams::CBZ, TireParams::CBX] {
                    road.set(
                        k,
                        get_param(&f.set, "rigid_road", k).ok_or("fit: no sidewall damper in the fitted set")?,
                    );
                }
            }
            LATERAL_SPLIT => {
                // kl stays the spindle test's; cby follows kby at its loss factor
                road.set(TireParams::KBY, p.fitted);
                road.set(
                    TireParams::CBY,
                    get_param(&f.set, "rigid_road", TireParams::CBY).ok_or("fit: no cby in the fitted set")?,
                );
            }
            k => road.set(k, p.fitted),
        }
    }
    fit_outcome(l, f, &targets, &contexts)
}

/// The fallback set's values of `surface` at load `l` (none if it has no such surface).
fn fallback_values(fallback: &ParamSet, surface: &str, l: f64) -> Identified {
    let mut m = Identified::default();
    if let Ok(r) = fallback.resolve(surface, l) {
        match r.surface {
            ring_model::paramfile::SurfaceParams::Rigid(p) => {
                for (k, v) in RigidParams::SPECS.iter().map(|s| s.key).zip(p.to_array()) {
                    m.set(k, v);
                }
            }
            ring_model::paramfile::SurfaceParams::Soil(p, _, _) => {
                for (k, v) in SoilParams::SPECS.iter().map(|s| s.key).zip(p.to_array()) {
                    m.set(k, v);
                }
            }
        }
    }
    m
}

fn build_set(
    opts: &Options,
    inp: &Inputs,
    results: &[VirtualTestResult],
    method: Method,
    fallback: &ParamSet,
    progress: &dyn Progress,
) -> Result<(ParamSet, Vec<FitOutcome>), String> {
    let (desc, loads, soils) = (&inp.desc, &inp.loads[..], &inp.soils[..]);
    let name = opts.name.clone().unwrap_or_else(|| {
        opts.out
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "fe".into())
    });
    let name = match method {
        m if m == opts.method => name,
        Method::Thesis => format!("{name}_thesis_method"),
        Method::Fit => format!("{name}_fit"),
    };
    let mut b = table::builder(
        &name,
        &desc.name,
        &format!(
            "Regenerated from the FE tire ({}) by fea_offline; dampers by the {} method",
            opts.tire.display(),
            match method {
                Method::Thesis => "thesis's single-mass",
                Method::Fit => "model-based fit",
            }
        ),
        loads,
    );
    let rim = RimValues {
        mass: desc.rim_mass,
        spin_inertia: desc.rim_spin_inertia,
        tilt_inertia: desc.rim_tilt_inertia,
    };
    let fb = |surface: &str, l: f64| fallback_values(fallback, surface, l);
    let mut notes = Vec::new();
    let mut borrowed = Vec::new();
    let mut fits = Vec::new();
    let mut road_cols = Vec::new();
    let mut tire_cols = Vec::new();
    // table surfaces by the soils' own names, in the --surfaces order
    let mut soil_cols: Vec<(String, Vec<table::Group>)> = soils
        .iter()
        .filter(|s| s.in_table)
        .map(|s| (s.name().to_string(), Vec::new()))
        .collect();
    let cone = |s: &str| {
        soils
            .iter()
            .find(|x| x.name() == s)
            .map(|x| (x.soil.cohesion, x.soil.friction_angle))
            .ok_or_else(|| format!("soil `{s}` not read"))
    };
    for &l in loads {
        let mut road = merged(results, "rigid_road", l, true);
        road.set(TireParams::R0, desc.geometry.outer_diameter / 2.0);
        let mut soils: Vec<Identified> = soil_cols.iter().map(|(s, _)| merged(results, s, l, true)).collect();
        // the thesis-method single-load set (needed to run the ring model for the fit)
        let single = |road: &Identified, soils: &[Identified]| -> Result<ParamSet, String> {
            let mut sb = table::builder(&name, &desc.name, "", &[l]);
            sb.tire.push(table::tire_group(road, &rim, desc.geometry.tread_width)?);
            let (rg, _) = table::rigid_group(road, 0.8, &fb("rigid_road", l))?;
            sb.surfaces.push(("rigid_road".into(), None, vec![rg]));
            let kbz = table::kbz_of(road)?;
            for ((s, _), m) in soil_cols.iter().zip(soils) {
                let (c, phi) = cone(s)?;
                sb.surfaces.push((
                    s.clone(),
                    table::soil_kind(),
                    vec![
                        table::soil_group(table::SoilGroupInputs {
                            surface: s,
                            soil: m,
                            road,
                            kbz,
                            cohesion: c,
                            friction_angle: phi,
                            mu: 0.8,
                            fallback: &fb(s, l),
                            load: l,
                        })?
                        .values,
                    ],
                ));
            }
            sb.build("regenerate").map_err(|e| e.to_string())
        };
        if method == Method::Fit {
            let set1 = single(&road, &soils)?;
            let names: Vec<&str> = soil_cols.iter().map(|(s, _)| s.as_str()).collect();
            fits.push(fit_at(l, &set1, results, &names, &mut road, &mut soils, progress)?);
        }
        tire_cols.push(table::tire_group(&road, &rim, desc.geometry.tread_width)?);
        let (rg, n) = table::rigid_group(&road, 0.8, &fb("rigid_road", l))?;
        road_cols.push(rg);
        notes.extend(n);
        let kbz = table::kbz_of(&road)?;
        for ((s, cols), m) in soil_cols.iter_mut().zip(&soils) {
            let (c, phi) = cone(s)?;
            let g = table::soil_group(table::SoilGroupInputs {
                surface: s,
                soil: m,
                road: &road,
                kbz,
                cohesion: c,
                friction_angle: phi,
                mu: 0.8,
                fallback: &fb(s, l),
                load: l,
            })?;
            cols.push(g.values);
            notes.extend(g.notes);
            borrowed.extend(g.borrowed);
        }
    }
    b.tire = tire_cols;
    b.surfaces.push(("rigid_road".into(), None, road_cols));
    for (s, cols) in soil_cols {
        b.surfaces.push((s, table::soil_kind(), cols));
    }
    notes.sort();
    notes.dedup();
    notes.extend(table::borrowed_notes(&borrowed));
    b.provenance = provenance(opts, inp, results, method, &notes);
    let set = b.build(&opts.out.display().to_string()).map_err(|e| e.to_string())?;
    Ok((set, fits))
}

fn provenance(
    opts: &Options,
    inp: &Inputs,
    results: &[VirtualTestResult],
    method: Method,
    notes: &[String],
) -> Vec<(String, String)> {
    let desc = &inp.desc;
    let mut p = vec![
        ("source".into(), format!("fea_offline regenerate: FE virtual tests of the thesis (Slade 2009, §4) on {}", desc.name)),
        ("tire_file".into(), opts.tire.display().to_string()),
        ("commit".into(), super::provenance::source().to_string()),
        // computed before the first test (a run without it stops there); every reused result has it
        ("engine_fingerprint".into(), inp.engine.to_string()),
        ("fidelity".into(), opts.fidelity.name().into()),
        ("identification".into(), match method {
            Method::Thesis => "thesis: the thesis's single-mass formulas (ring_model::identify), dampers in series".into(),
            Method::Fit => "fit: the vertical split kvr/kbz at the load-deflection test's ktot, cvr (cbz, cbx at its loss factor) from the drop, the lateral split kby at the spindle test's kl (cby at the rubber's loss factor, the lateral test's value taken to the spindle's frequency), cbθ, cbγ, cl, cl,soil fitted so that the ring model reproduces the FE responses (ring_model::fit); kbx the thesis method's kbz; every other stiffness from the static tests".into(),
        }),
        ("not_from_the_fe".into(), format!("rim mass and inertias (rigid, not modelled: tire file {} kg, {} / {} kg m^2), mu 0.8 (the FE's friction coefficient), b = tread width {} m", desc.rim_mass, desc.rim_spin_inertia, desc.rim_tilt_inertia, desc.geometry.tread_width)),
    ];
    if let Some(c) = &desc.calibration {
        p.push(("calibration".into(), format!("{c:?}")));
    }
    if let Some(c) = &desc.mass_calibration {
        p.push(("mass_calibration".into(), format!("{c:?}")));
    }
    if let Some(pa) = opts.pressure {
        p.push((
            "inflation_pressure".into(),
            format!(
                "{pa} Pa (the tire file's {} Pa: mould and calibration at the file's pressure, the same moduli)",
                desc.inflation_pressure
            ),
        ));
    }
    for s in &inp.soils {
        p.push((
            format!("soil_{}", s.name()),
            format!("{} (content fingerprint {}): {}", s.file, s.fingerprint, s.material),
        ));
    }
    for r in results {
        p.push((
            format!("test_{}_{}_{:.0}N", r.test.replace('-', "_"), r.surface, r.load),
            format!(
                "{:.1} s; commit {}; mesh: {} nodes, {} elements, {} equations ({}); solver: {}",
                r.wall_time_s,
                r.commit.as_deref().unwrap_or("unknown"),
                r.mesh.nodes,
                r.mesh.elements,
                r.mesh.equations,
                r.mesh.fidelity,
                r.solver
            ),
        ));
    }
    for (i, n) in notes.iter().enumerate() {
        p.push((format!("note_{}", i + 1), n.clone()));
    }
    p
}

/// A VTK path as written in results.json: from its `vtk/` directory on (relative to the
/// results directory, so that the file names no machine's path).
fn results_relative(p: &Path) -> String {
    let parts: Vec<_> = p.components().collect();
    match parts.iter().rposition(|c| c.as_os_str() == "vtk") {
        Some(i) => parts[i..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy())
            .collect::<Vec<_>>()
            .join("/"),
        None => p
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default(),
    }
}

/// results.json, the target histories (for `ringsim identify --fit --targets`) and the curves.
/// One test's entry of `results.json` (`targets`: its target files' entries).
pub fn result_json(r: &VirtualTestResult, targets: Vec<serde_json::Value>) -> serde_json::Value {
    use serde_json::{Value, json};
    let num = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    json!({
        "test": r.test, "surface": r.surface, "load_N": r.load,
        "values": r.values.iter().map(|(k, v)| (k.clone(), num(*v))).collect::<serde_json::Map<_, _>>(),
        "thesis_method": r.thesis_method.iter().map(|(k, v)| (k.clone(), num(*v))).collect::<serde_json::Map<_, _>>(),
        "info": r.info.iter().map(|(k, v)| (k.clone(), num(*v))).collect::<serde_json::Map<_, _>>(),
        "curves": r.curves.iter().map(|c| json!({"name": c.name, "x_label": c.x_label, "y_label": c.y_label,
            "x": c.x.iter().map(|v| num(*v)).collect::<Vec<_>>(), "y": c.y.iter().map(|v| num(*v)).collect::<Vec<_>>()})).collect::<Vec<_>>(),
        "vtk": r.vtk.iter().map(|p| results_relative(p)).collect::<Vec<_>>(),
        "mesh": {"fidelity": r.mesh.fidelity, "nodes": r.mesh.nodes, "elements": r.mesh.elements, "equations": r.mesh.equations},
        "solver": r.solver, "wall_time_s": r.wall_time_s, "notes": r.notes, "targets": targets, "commit": r.commit,
        "engine_fingerprint": r.engine_fingerprint,
        "method_revision": super::reuse::method_revision(&r.test),
    })
}

fn write_results(
    opts: &Options,
    inp: &Inputs,
    results: &[VirtualTestResult],
    fits: &[FitOutcome],
) -> Result<Vec<PathBuf>, String> {
    use serde_json::{Value, json};
    let mut written = Vec::new();
    let num = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    let mut list = Vec::new();
    for r in results {
        let sub = format!("targets/{:.0}N", r.load);
        let mut target_files = Vec::new();
        for t in &r.targets {
            let rel = format!("{sub}/{}", Target::file_name(t.test, &t.surface));
            let p = opts.results.join(&rel);
            write_atomic(&p, &t.to_csv())?;
            written.push(p);
            target_files.push(json!({"test": t.test.name(), "surface": t.surface, "file": rel}));
        }
        list.push(result_json(r, target_files));
    }
    let shape = |s: &Option<ring_model::fit::ResponseShape>| match s {
        Some(s) => json!({"frequency_hz": num(s.frequency_hz), "decay_ratio": num(s.decay_ratio)}),
        None => Value::Null,
    };
    let curve = |c: &fe_tire::tire::Curve| {
        json!({"name": c.name, "x_label": c.x_label, "y_label": c.y_label,
        "x": c.x.iter().map(|v| num(*v)).collect::<Vec<_>>(), "y": c.y.iter().map(|v| num(*v)).collect::<Vec<_>>()})
    };
    let fit_list: Vec<Value> = fits
        .iter()
        .map(|fo| {
            let f = &fo.result;
            json!({"load_N": fo.load, "iterations": f.iterations,
                "parameters": f.parameters.iter().map(|p| json!({"key": p.key, "thesis_method": p.thesis_method.map(num), "start": num(p.start), "fitted": num(p.fitted)})).collect::<Vec<_>>(),
                "residuals": f.residuals.iter().map(|r| json!({"test": r.test.name(), "surface": r.surface, "thesis_method": num(r.thesis_method), "fitted": num(r.fitted)})).collect::<Vec<_>>(),
                "responses": fo.matches.iter().map(|m| json!({"test": m.test.name(), "surface": m.surface, "fe": shape(&m.target), "thesis_method": shape(&m.thesis_method), "fitted": shape(&m.fitted)})).collect::<Vec<_>>(),
                "curves": fo.curves.iter().map(|(t, s, cs)| json!({"test": t.name(), "surface": s, "curves": cs.iter().map(curve).collect::<Vec<_>>()})).collect::<Vec<_>>()})
        })
        .collect();
    let soil_fingerprints: serde_json::Map<String, Value> = inp
        .soils
        .iter()
        .map(|s| (s.name().to_string(), json!(s.fingerprint)))
        .collect();
    let mut doc = json!({"tire": opts.tire.display().to_string(), "tire_fingerprint": inp.tire_fingerprint, "soil_model": opts.soil_model.map_or("file", |m| m.name()), "soil_fingerprints": soil_fingerprints, "fidelity": opts.fidelity.name(), "method": opts.method.name(),
        "loads_N": opts.loads, "surfaces": opts.surfaces, "table": opts.out.display().to_string(), "results": list, "fits": fit_list});
    // (only when it is not the tire file's: `--reuse` takes results of the same pressure only)
    if let Some(p) = opts.pressure {
        doc["pressure_Pa"] = json!(p);
    }
    let p = opts.results.join("results.json");
    write_atomic(&p, &serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?)?;
    written.push(p);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::RollingTest;
    use fe_tire::on_soil::SoilTest;

    /// `--soil-rolling` items: a test at every load or at the loads after `@` (kN, `+`-joined);
    /// a wrong name or load is refused naming the item.
    #[test]
    fn rolling_tests_parse_with_their_loads() {
        let t = RollingTest::parse("traction").unwrap();
        assert_eq!(
            t,
            RollingTest {
                test: SoilTest::TractionSoil,
                loads: vec![]
            }
        );
        assert!(t.at(10_000.0) && t.at(30_000.0));
        let s = RollingTest::parse("steering@10+18.911").unwrap();
        assert_eq!(s.test, SoilTest::SteeringSoil);
        assert!(s.at(18_911.0) && s.at(10_000.0) && !s.at(30_000.0));
        for bad in ["slip", "steering@", "steering@x", "traction@-5"] {
            let e = RollingTest::parse(bad).unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
    }
}

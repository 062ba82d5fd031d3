//! Sweeps: a regeneration's tests as independent cases that any scheduler can run, one per
//! process (SWEEPS.md).
//!
//! - [`plan`]: the manifest of a sweep (tires × pressures, one table each, over the loads and
//!   surfaces): every case (one virtual test: `regenerate::all_jobs`, the one list of what a
//!   table needs), the inputs it needs with their content fingerprints, the source and engine
//!   fingerprints, and for each table its cases;
//! - [`run_case`]: one case, its result written whole (the targets first, then the result's
//!   JSON, each atomically) under the table's results directory (`cases/`); a finished case with
//!   the same fingerprint is not run again, a test an earlier run (`--reuse`) has is taken from
//!   it, a rolling test on soil continues from its checkpoints;
//! - [`collect`]: the tables, results.json and report from the finished cases, through
//!   `regenerate`'s own steps (`regenerate::in_run_order`, `regenerate::write_tables`):
//!   nothing is written unless every case has finished;
//! - [`status`]: each case done, failed or missing.

use super::regenerate::{self, Inputs, Job, Method, Options, Progress, RollingTest, Runner};
use super::{provenance, write_atomic};
use fe_engine::fingerprint::fnv1a_hex;
use fe_tire::tire::{Fidelity, VirtualTestResult};
use ring_model::fit::Target;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The manifest's format.
pub const FORMAT: &str = "fea_offline sweep manifest 1";

/// Subdirectory of a table's results directory with its finished cases.
pub const CASES: &str = "cases";

/// One table of a sweep: a tire at a pressure, over the sweep's loads and surfaces.
#[derive(Debug, Clone)]
pub struct Table {
    /// `<tire file stem>` or `<tire file stem>_<kPa>kPa`: names its table and results.
    pub id: String,
    /// The tire file as given to `plan` (relative to the manifest's `workdir`).
    pub tire: PathBuf,
    pub tire_fingerprint: String,
    /// Inflation pressure, Pa (`None`: the tire file's).
    pub pressure: Option<f64>,
    /// Its results directory below the sweep's (`""`: the sweep's own, for a one-table sweep).
    pub dir: String,
    /// The soils' name and content fingerprint.
    pub soils: Vec<(String, String)>,
    /// Its cases' indices.
    pub cases: Vec<usize>,
}

/// One case: a virtual test of one table.
#[derive(Debug, Clone)]
pub struct Case {
    pub index: usize,
    /// Index into [`Manifest::tables`].
    pub table: usize,
    pub test: String,
    pub surface: String,
    /// Static load, N.
    pub load: f64,
    /// Expected wall time at Quick on one thread, s (`TestSpec::cost_s`).
    pub cost_s: f64,
    /// Of the source, engine, tire, pressure, soil, fidelity, options and test.
    pub fingerprint: String,
}

impl Case {
    /// `<test> on <surface> at <load> N` (and the table when the sweep has several).
    pub fn label(&self, m: &Manifest) -> String {
        let t = &m.tables[self.table];
        let at = if m.tables.len() > 1 {
            format!(" ({})", t.id)
        } else {
            String::new()
        };
        format!(
            "case {}: {} on {} at {:.0} N{at}",
            self.index, self.test, self.surface, self.load
        )
    }

    /// The file name stem of its result: `<test>_<surface>_<load>N`.
    fn stem(&self) -> String {
        format!("{}_{}_{:.0}N", self.test, self.surface, self.load)
    }
}

/// A sweep's manifest.
#[derive(Debug, Clone)]
pub struct Manifest {
    /// The source the plan was made by ([`provenance::source`]).
    pub source: String,
    /// The engine fingerprint of the binary that planned it.
    pub engine: String,
    /// The directory it was planned in: its relative paths are relative to it.
    pub workdir: PathBuf,
    /// The tables' common options (tire, pressure, out, results: each table's).
    pub template: Options,
    pub tables: Vec<Table>,
    pub cases: Vec<Case>,
    /// Of everything above.
    pub fingerprint: String,
}

/// The fingerprint of one case's inputs.
fn case_fingerprint(source: &str, engine: &str, o: &Options, table: &Table, j: &Job) -> String {
    let soil = table
        .soils
        .iter()
        .find(|(n, _)| *n == j.surface)
        .map(|(_, f)| f.as_str());
    let text =
        json!({"source": source, "engine": engine, "tire": table.tire_fingerprint, "pressure_Pa": table.pressure,
        "fidelity": o.fidelity.name(), "soil_model": o.soil_model.map_or("file", |m| m.name()),
        "nonsymmetric": o.nonsymmetric.map(|s| s.name()), "soil": soil, "test": j.test.name,
        "method_revision": j.test.method_revision, "surface": j.surface, "load_N": j.load,
        "reuse": o.reuse.iter().map(|p| p.display().to_string()).collect::<Vec<_>>()})
        .to_string();
    fnv1a_hex(text.as_bytes())
}

/// A table's identifier from its tire file and pressure.
fn table_id(tire: &Path, pressure: Option<f64>) -> String {
    let stem = tire
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "tire".into());
    match pressure {
        None => stem,
        Some(p) => format!("{stem}_{}kPa", p / 1e3),
    }
}

/// The manifest of a sweep: every table of `tires` × `pressures` (Pa; `None` the file's) with
/// the options of `template`, each checked as `regenerate` checks its inputs (a bad tire,
/// surface, soil or load is an error before anything is written).
pub fn plan(template: &Options, tires: &[PathBuf], pressures: &[Option<f64>]) -> Result<Manifest, String> {
    let source = provenance::source().to_string();
    let engine = provenance::engine()?.to_string();
    let workdir = std::env::current_dir().map_err(|e| format!("the current directory: {e}"))?;
    let (mut tables, mut cases) = (Vec::new(), Vec::new());
    for tire in tires {
        for &pressure in pressures {
            let mut o = template.clone();
            o.tire = tire.clone();
            o.pressure = pressure;
            let inp = Inputs::read(&o).map_err(|e| format!("--tire {}: {e}", tire.display()))?;
            let id = table_id(tire, pressure);
            if tables.iter().any(|t: &Table| t.id == id) {
                return Err(format!(
                    "two tables named `{id}`: give each tire file once, with its own name"
                ));
            }
            let mut table = Table {
                id,
                tire: tire.clone(),
                tire_fingerprint: inp.tire_fingerprint.clone(),
                pressure,
                dir: String::new(),
                soils: inp
                    .soils
                    .iter()
                    .map(|s| (s.name().to_string(), s.fingerprint.clone()))
                    .collect(),
                cases: Vec::new(),
            };
            for j in regenerate::all_jobs(&o, &inp) {
                let index = cases.len();
                table.cases.push(index);
                cases.push(Case {
                    index,
                    table: tables.len(),
                    test: j.test.name.to_string(),
                    surface: j.surface.clone(),
                    load: j.load,
                    cost_s: j.test.cost_s,
                    fingerprint: case_fingerprint(&source, &engine, &o, &table, &j),
                });
            }
            tables.push(table);
        }
    }
    if tables.len() > 1 {
        for t in &mut tables {
            t.dir = t.id.clone();
        }
    }
    let mut m = Manifest {
        source,
        engine,
        workdir,
        template: template.clone(),
        tables,
        cases,
        fingerprint: String::new(),
    };
    m.fingerprint = fnv1a_hex(m.body().to_string().as_bytes());
    Ok(m)
}

/// The common options as the manifest records them.
fn options_json(o: &Options) -> Value {
    json!({"surfaces": o.surfaces, "loads_N": o.loads, "fidelity": o.fidelity.name(), "identify": o.method.name(),
        "name": o.name, "soil_model": o.soil_model.map_or("file", |m| m.name()), "survey": o.survey,
        "soil_rolling": o.soil_rolling.iter().map(|t| json!({"test": t.test.name(), "loads_N": t.loads})).collect::<Vec<_>>(),
        "nonsymmetric": o.nonsymmetric.map(|s| s.name()),
        "reuse": o.reuse.iter().map(|p| p.display().to_string()).collect::<Vec<_>>()})
}

/// A manifest field or an error naming it.
fn field<'a>(v: &'a Value, key: &str) -> Result<&'a Value, String> {
    v.get(key).filter(|x| !x.is_null()).ok_or_else(|| format!("no `{key}`"))
}

fn text(v: &Value, key: &str) -> Result<String, String> {
    field(v, key)?
        .as_str()
        .map(Into::into)
        .ok_or_else(|| format!("`{key}` is not a string"))
}

fn texts(v: &Value, key: &str) -> Result<Vec<String>, String> {
    field(v, key)?
        .as_array()
        .ok_or_else(|| format!("`{key}` is not a list"))?
        .iter()
        .map(|x| {
            x.as_str()
                .map(Into::into)
                .ok_or_else(|| format!("`{key}`: not a string"))
        })
        .collect()
}

fn numbers(v: &Value, key: &str) -> Result<Vec<f64>, String> {
    field(v, key)?
        .as_array()
        .ok_or_else(|| format!("`{key}` is not a list"))?
        .iter()
        .map(|x| x.as_f64().ok_or_else(|| format!("`{key}`: not a number")))
        .collect()
}

/// The common options from the manifest (tire, pressure, out and results empty).
fn options_from_json(v: &Value) -> Result<Options, String> {
    let soil_model = match text(v, "soil_model")?.as_str() {
        "file" => None,
        m => Some(fe_tire::soil::SoilModel::from_name(m).ok_or_else(|| format!("soil_model `{m}`"))?),
    };
    let soil_rolling = field(v, "soil_rolling")?
        .as_array()
        .into_iter()
        .flatten()
        .map(|t| {
            let name = text(t, "test")?;
            let test = fe_tire::on_soil::SoilTest::from_name(&name).ok_or_else(|| format!("rolling test `{name}`"))?;
            Ok(RollingTest {
                test,
                loads: numbers(t, "loads_N")?,
            })
        })
        .collect::<Result<_, String>>()?;
    let nonsymmetric = match v.get("nonsymmetric").and_then(Value::as_str) {
        None => None,
        Some(n) => Some(fe_engine::NonsymmetricSolve::from_name(n).ok_or_else(|| format!("nonsymmetric `{n}`"))?),
    };
    Ok(Options {
        tire: PathBuf::new(),
        surfaces: texts(v, "surfaces")?,
        loads: numbers(v, "loads_N")?,
        pressure: None,
        fidelity: {
            let f = text(v, "fidelity")?;
            Fidelity::from_name(&f).ok_or_else(|| format!("fidelity `{f}`"))?
        },
        method: match text(v, "identify")?.as_str() {
            "thesis" => Method::Thesis,
            "fit" => Method::Fit,
            m => return Err(format!("identify `{m}`")),
        },
        out: PathBuf::new(),
        results: PathBuf::new(),
        jobs: 1,
        name: v.get("name").and_then(Value::as_str).map(Into::into),
        soil_model,
        reuse: texts(v, "reuse")?.into_iter().map(PathBuf::from).collect(),
        verbose: false,
        survey: texts(v, "survey")?,
        soil_rolling,
        nonsymmetric,
    })
}

impl Manifest {
    /// Everything but the fingerprint, as written.
    fn body(&self) -> Value {
        let tables: Vec<Value> = self
            .tables
            .iter()
            .map(|t| {
                json!({"id": t.id, "tire": t.tire.display().to_string(), "tire_fingerprint": t.tire_fingerprint,
                    "pressure_Pa": t.pressure, "results_dir": t.dir,
                    "soil_fingerprints": t.soils.iter().map(|(n, f)| (n.clone(), json!(f))).collect::<serde_json::Map<_, _>>(),
                    "cases": t.cases})
            })
            .collect();
        let cases: Vec<Value> = self
            .cases
            .iter()
            .map(|c| {
                let t = &self.tables[c.table];
                json!({"index": c.index, "table": t.id, "test": c.test, "surface": c.surface, "load_N": c.load,
                    "tire": t.tire.display().to_string(), "tire_fingerprint": t.tire_fingerprint, "pressure_Pa": t.pressure,
                    "soil_fingerprint": t.soils.iter().find(|(n, _)| *n == c.surface).map(|(_, f)| f),
                    "cost_s": c.cost_s, "fingerprint": c.fingerprint})
            })
            .collect();
        json!({"format": FORMAT, "source": self.source, "engine_fingerprint": self.engine,
            "workdir": self.workdir.display().to_string(), "options": options_json(&self.template),
            "tables": tables, "cases": cases})
    }

    /// The manifest's text (JSON).
    pub fn to_json(&self) -> String {
        let mut doc = self.body();
        doc["fingerprint"] = json!(self.fingerprint);
        serde_json::to_string_pretty(&doc).unwrap_or_default()
    }

    /// Writes it (atomically).
    pub fn write(&self, path: &Path) -> Result<(), String> {
        write_atomic(path, &self.to_json())
    }

    /// Reads a manifest, refused (naming the file) when this binary did not plan it: another
    /// source or engine would give other results.
    pub fn read(path: &Path) -> Result<Manifest, String> {
        Self::parse(path).map_err(|e| format!("manifest {}: {e}", path.display()))
    }

    /// The manifest's own checks: its format, that this binary planned it (its source and
    /// engine), that its content is its fingerprint's.
    fn parse(path: &Path) -> Result<Manifest, String> {
        let s = std::fs::read_to_string(path).map_err(|e| format!("cannot read: {e}"))?;
        let doc: Value = serde_json::from_str(&s).map_err(|e| format!("not JSON: {e}"))?;
        if doc["format"].as_str() != Some(FORMAT) {
            return Err(format!("not a sweep manifest (format `{}`)", doc["format"]));
        }
        let source = doc["source"].as_str().unwrap_or("(none)");
        if source != provenance::source() {
            return Err(format!(
                "planned by another code version (source `{source}`; this binary: `{}`): plan the sweep again",
                provenance::source()
            ));
        }
        let engine = provenance::engine()?;
        let planned = doc["engine_fingerprint"].as_str().unwrap_or("(none)");
        if planned != engine {
            return Err(format!(
                "planned by another engine (fingerprint {planned}; this binary's: {engine}): plan the sweep again"
            ));
        }
        let m = Self::from_json(&doc)?;
        if doc["fingerprint"].as_str() != Some(m.fingerprint.as_str()) {
            return Err("its fingerprint does not match its content (edited by hand?): plan the sweep again".into());
        }
        Ok(m)
    }

    /// The manifest of a document (its fingerprint computed from its content).
    fn from_json(doc: &Value) -> Result<Manifest, String> {
        let template = options_from_json(field(doc, "options")?)?;
        let mut tables = Vec::new();
        for t in field(doc, "tables")?.as_array().into_iter().flatten() {
            tables.push(Table {
                id: text(t, "id")?,
                tire: text(t, "tire")?.into(),
                tire_fingerprint: text(t, "tire_fingerprint")?,
                pressure: t["pressure_Pa"].as_f64(),
                dir: t["results_dir"].as_str().unwrap_or("").into(),
                soils: t["soil_fingerprints"]
                    .as_object()
                    .into_iter()
                    .flatten()
                    .map(|(n, f)| (n.clone(), f.as_str().unwrap_or("").to_string()))
                    .collect(),
                cases: Vec::new(),
            });
        }
        let mut cases = Vec::new();
        for (index, c) in field(doc, "cases")?.as_array().into_iter().flatten().enumerate() {
            let id = text(c, "table")?;
            let table = tables
                .iter()
                .position(|t| t.id == id)
                .ok_or_else(|| format!("case {index}: no table `{id}`"))?;
            tables[table].cases.push(index);
            cases.push(Case {
                index,
                table,
                test: text(c, "test")?,
                surface: text(c, "surface")?,
                load: field(c, "load_N")?.as_f64().ok_or("load_N")?,
                cost_s: c["cost_s"].as_f64().unwrap_or(0.0),
                fingerprint: text(c, "fingerprint")?,
            });
        }
        let mut m = Manifest {
            source: text(doc, "source")?,
            engine: text(doc, "engine_fingerprint")?,
            workdir: text(doc, "workdir")?.into(),
            template,
            tables,
            cases,
            fingerprint: String::new(),
        };
        m.fingerprint = fnv1a_hex(m.body().to_string().as_bytes());
        Ok(m)
    }

    /// The case of `index`, or an error giving the range.
    pub fn case(&self, index: usize) -> Result<&Case, String> {
        self.cases.get(index).ok_or_else(|| {
            format!(
                "case index {index} is out of range: the sweep has {} cases (0 to {})",
                self.cases.len(),
                self.cases.len().saturating_sub(1)
            )
        })
    }

    /// The results directory of table `t` below the sweep's `root`.
    pub fn table_results(&self, t: &Table, root: &Path) -> PathBuf {
        if t.dir.is_empty() {
            root.to_path_buf()
        } else {
            root.join(&t.dir)
        }
    }

    /// The table file of table `t`: `out` for a one-table sweep, else `<out stem>_<id>.toml`.
    pub fn table_out(&self, t: &Table, out: &Path) -> PathBuf {
        if self.tables.len() == 1 {
            return out.to_path_buf();
        }
        let stem = out
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "table".into());
        out.with_file_name(format!("{stem}_{}.toml", t.id))
    }

    /// `path` relative to the manifest's `workdir` when it lies below it (the current directory
    /// of the commands that read a manifest), else as it is.
    pub fn relative(&self, path: &Path) -> PathBuf {
        path.strip_prefix(&self.workdir)
            .map_or_else(|_| path.to_path_buf(), Path::to_path_buf)
    }

    /// The options of table `t` (its results below `root`, its table at [`Manifest::table_out`]).
    pub fn options(&self, t: &Table, root: &Path, out: &Path) -> Options {
        let mut o = self.template.clone();
        o.tire = t.tire.clone();
        o.pressure = t.pressure;
        o.results = self.table_results(t, root);
        o.out = self.table_out(t, out);
        o
    }

    /// The inputs of table `t`, read again and refused if a tire or soil file changed since the
    /// plan.
    fn inputs(&self, t: &Table, o: &Options) -> Result<Inputs, String> {
        let inp = Inputs::read(o)?;
        if inp.tire_fingerprint != t.tire_fingerprint {
            return Err(format!(
                "tire file {} changed since the sweep was planned (content fingerprint {}, planned {}): plan the sweep again",
                t.tire.display(),
                inp.tire_fingerprint,
                t.tire_fingerprint
            ));
        }
        for (name, planned) in &t.soils {
            match inp.soil(name) {
                Some(s) if s.fingerprint == *planned => {}
                Some(s) => {
                    return Err(format!(
                        "soil file {} changed since the sweep was planned (content fingerprint {}, planned {planned}): plan the sweep again",
                        s.file, s.fingerprint
                    ));
                }
                None => return Err(format!("soil `{name}` of the plan is not read")),
            }
        }
        Ok(inp)
    }
}

/// A case's state in a results directory.
#[derive(Debug)]
pub enum CaseState {
    /// Finished: its result and, if an earlier run's result stands for it, its position among
    /// the reused ones.
    Done(Box<VirtualTestResult>, Option<usize>),
    /// Its test failed (the error).
    Failed(String),
    /// No result (not run yet, running, or killed).
    Missing,
    /// A result of other inputs or code (another fingerprint): runs again.
    Stale,
}

impl CaseState {
    /// One word for `status`.
    pub fn word(&self) -> &'static str {
        match self {
            CaseState::Done(..) => "done",
            CaseState::Failed(_) => "failed",
            CaseState::Missing => "missing",
            CaseState::Stale => "stale",
        }
    }
}

/// The result file of case `c` and its failure file, in `results`.
fn case_files(results: &Path, c: &Case) -> (PathBuf, PathBuf) {
    let dir = results.join(CASES);
    (
        dir.join(format!("{}.json", c.stem())),
        dir.join(format!("{}.failed.json", c.stem())),
    )
}

/// The state of case `c` of `m` under the sweep's results directory `root`.
pub fn case_state(m: &Manifest, root: &Path, c: &Case) -> CaseState {
    let results = m.table_results(&m.tables[c.table], root);
    let (file, failed) = case_files(&results, c);
    let read = |p: &Path| -> Option<Value> { serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok() };
    if let Some(doc) = read(&file) {
        if doc["fingerprint"].as_str() != Some(c.fingerprint.as_str()) {
            return CaseState::Stale;
        }
        return match super::reuse::from_json(&doc["result"], &results.join(CASES)) {
            Ok(r) => CaseState::Done(Box::new(r), doc["reused"].as_u64().map(|i| i as usize)),
            Err(e) => CaseState::Failed(format!("its result does not read: {e}")),
        };
    }
    match read(&failed) {
        Some(doc) if doc["fingerprint"].as_str() == Some(c.fingerprint.as_str()) => {
            CaseState::Failed(doc["error"].as_str().unwrap_or("").to_string())
        }
        _ => CaseState::Missing,
    }
}

/// Writes case `c`'s result `r` whole: its target histories, then the result (the existing
/// results.json entry, [`regenerate::result_json`]) with the case's fingerprint, each
/// atomically, so that a case killed while writing leaves no result.
fn write_case(results: &Path, c: &Case, r: &VirtualTestResult, reused: Option<usize>) -> Result<PathBuf, String> {
    let (file, failed) = case_files(results, c);
    let dir = results.join(CASES);
    let mut targets = Vec::new();
    for t in &r.targets {
        let rel = format!("{}.targets/{}", c.stem(), Target::file_name(t.test, &t.surface));
        write_atomic(&dir.join(&rel), &t.to_csv())?;
        targets.push(json!({"test": t.test.name(), "surface": t.surface, "file": rel}));
    }
    let doc = json!({"case": c.index, "test": c.test, "surface": c.surface, "load_N": c.load,
        "fingerprint": c.fingerprint, "reused": reused,
        "peak_memory_MB": fe_engine::bench::peak_memory_mb(),
        "result": regenerate::result_json(r, targets)});
    write_atomic(&file, &serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?)?;
    let _ = std::fs::remove_file(failed);
    Ok(file)
}

/// What [`run_case`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ran {
    /// Its result was there (same fingerprint): nothing run.
    AlreadyDone,
    /// An earlier run's result (`--reuse`) stands for it.
    Reused,
    /// The test ran.
    Ran,
}

/// Runs case `index` of `m` (results below `root`) unless it has finished.
pub fn run_case(m: &Manifest, index: usize, root: &Path, progress: &dyn Progress) -> Result<Ran, String> {
    let c = m.case(index)?;
    let t = &m.tables[c.table];
    if let CaseState::Done(..) = case_state(m, root, c) {
        return Ok(Ran::AlreadyDone);
    }
    let o = m.options(t, root, Path::new("unused.toml"));
    let inp = m.inputs(t, &o)?;
    let jobs = regenerate::all_jobs(&o, &inp);
    let j = jobs
        .iter()
        .find(|j| j.is(&c.test, &c.surface, c.load))
        .ok_or_else(|| format!("{}: this binary's regeneration has no such test", c.label(m)))?;
    let reused = regenerate::reusable(&o, &inp)?;
    if let Some(i) = regenerate::reused_position(&reused, j) {
        write_case(&o.results, c, &reused[i], Some(i))?;
        return Ok(Ran::Reused);
    }
    let tire = regenerate::build_tire(&o, &inp, progress)?;
    let runner = Runner {
        opts: &o,
        inp: &inp,
        tire: &tire,
        progress,
    };
    match runner.run_one(j) {
        Ok(r) => {
            write_case(&o.results, c, &r, None)?;
            runner.remove_checkpoints(j);
            Ok(Ran::Ran)
        }
        Err(e) => {
            let (_, failed) = case_files(&o.results, c);
            let doc = json!({"case": c.index, "fingerprint": c.fingerprint, "error": e});
            write_atomic(&failed, &doc.to_string())?;
            Err(e)
        }
    }
}

/// Every case's state.
pub fn status(m: &Manifest, root: &Path) -> Vec<CaseState> {
    m.cases.iter().map(|c| case_state(m, root, c)).collect()
}

/// Writes every table of `m` from the finished cases below `root` (table files from `out`:
/// [`Manifest::table_out`]), through `regenerate`'s own steps, and the report with `report`.
/// Nothing is written unless every case has finished: the error names the missing, stale and
/// failed ones.
pub fn collect(
    m: &Manifest,
    root: &Path,
    out: &Path,
    report: bool,
    progress: &dyn Progress,
) -> Result<Vec<PathBuf>, String> {
    let states = status(m, root);
    let unfinished: Vec<String> = m
        .cases
        .iter()
        .zip(&states)
        .filter_map(|(c, s)| match s {
            CaseState::Done(..) => None,
            CaseState::Failed(e) => Some(format!("{} failed ({e})", c.label(m))),
            s => Some(format!("{} {}", c.label(m), s.word())),
        })
        .collect();
    if !unfinished.is_empty() {
        return Err(format!(
            "{} of {} cases have not finished, nothing written: {}",
            unfinished.len(),
            m.cases.len(),
            unfinished.join("; ")
        ));
    }
    let mut states: Vec<Option<CaseState>> = states.into_iter().map(Some).collect();
    let mut written = Vec::new();
    // the tables and results.json record their paths relative to the directory the sweep was
    // planned in (the repository), as `regenerate` run there does, not this machine's
    let (root, out) = (&m.relative(root), &m.relative(out));
    // per tire file, the tables of its pressures (both methods'), to stack
    let mut by_tire: Vec<(PathBuf, Vec<[PathBuf; 2]>)> = Vec::new();
    for t in &m.tables {
        let o = m.options(t, root, out);
        let inp = m.inputs(t, &o)?;
        let (mut kept, mut ran) = (Vec::new(), Vec::new());
        for &i in &t.cases {
            if let Some(CaseState::Done(r, reused)) = states[i].take() {
                match reused {
                    Some(k) => kept.push((k, *r)),
                    None => ran.push(*r),
                }
            }
        }
        let results = regenerate::in_run_order(kept, ran, &inp.loads);
        let (.., files) = regenerate::write_tables(&o, &inp, &results, progress)?;
        if t.pressure.is_some() {
            let tables = [files[0].clone(), files[1].clone()];
            match by_tire.iter_mut().find(|(tire, _)| *tire == t.tire) {
                Some((_, v)) => v.push(tables),
                None => by_tire.push((t.tire.clone(), vec![tables])),
            }
        }
        written.extend(files);
        if report {
            written.extend(super::report::write_report(
                &o.results.join("results.json"),
                &o.out,
                &o.results,
            )?);
        }
    }
    written.extend(stack_pressure_tables(&by_tire, out, report.then_some(root))?);
    Ok(written)
}

/// For each tire swept at two or more pressures, its tables stacked over pressure
/// ([`super::pressure::stack`]): `<out stem>_<tire stem>.toml` and the other method's beside it;
/// with `report` (the results root), the pressure report of the first in
/// `<root>/<its stem>/` ([`super::pressure_report`]).
fn stack_pressure_tables(
    by_tire: &[(PathBuf, Vec<[PathBuf; 2]>)],
    out: &Path,
    report: Option<&Path>,
) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    for (tire, tables) in by_tire.iter().filter(|(_, t)| t.len() >= 2) {
        let out_stem = out
            .file_stem()
            .map_or_else(|| "table".into(), |s| s.to_string_lossy().to_string());
        let tire_stem = tire
            .file_stem()
            .map_or_else(|| "tire".into(), |s| s.to_string_lossy().to_string());
        for (k, suffix) in [(0, String::new()), (1, other_suffix(&tables[0]))] {
            let files: Vec<PathBuf> = tables.iter().map(|t| t[k].clone()).collect();
            let path = out.with_file_name(format!("{out_stem}_{tire_stem}{suffix}.toml"));
            let name = path
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().to_string());
            let set = super::pressure::stack(&files, &name)?;
            super::write_atomic(&path, &set.to_toml_string())?;
            written.push(path);
            if let (0, Some(root)) = (k, report) {
                written.extend(super::pressure_report::write(&set, &root.join(&name))?);
            }
        }
    }
    Ok(written)
}

/// The other method's suffix (`_thesis_method` or `_fit`), as its table's name ends.
fn other_suffix(tables: &[PathBuf; 2]) -> String {
    let stem = |p: &PathBuf| {
        p.file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().to_string())
    };
    let (main, other) = (stem(&tables[0]), stem(&tables[1]));
    other.strip_prefix(&main).unwrap_or("_other").to_string()
}

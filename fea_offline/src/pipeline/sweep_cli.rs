//! The sweep subcommands: `plan`, `run-case`, `collect`, `submit`, `status` (SWEEPS.md).

use super::backend::{self, SlurmOptions};
use super::cli::TableArgs;
use super::regenerate::Progress;
use super::sweep::{self, CaseState, Manifest, Ran};
use std::path::{Path, PathBuf};

/// `fea_offline plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub table: TableArgs,
    /// The manifest to write (JSON).
    #[arg(long, default_value = "out/sweep/manifest.json")]
    pub manifest: PathBuf,
}

/// The manifest and the sweep's results directory, as every other sweep command takes them.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The sweep's manifest (`plan`).
    #[arg(long)]
    pub manifest: PathBuf,
    /// The sweep's results directory (each case's result under `cases/`, per table with
    /// several tables).
    #[arg(long, default_value = "out/sweep")]
    pub results: PathBuf,
}

/// `fea_offline run-case`.
#[derive(Debug, clap::Args)]
pub struct RunCaseArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// The case's index in the manifest [default: `SLURM_ARRAY_TASK_ID`].
    #[arg(long)]
    pub index: Option<usize>,
    /// The test's own progress lines on stderr.
    #[arg(long)]
    pub verbose: bool,
}

/// `fea_offline collect`.
#[derive(Debug, clap::Args)]
pub struct CollectArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// The table to write (a sweep of several tables: `<stem>_<table>.toml` next to it; the
    /// other identification method's table next to each).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the report into the (table's) results directory.
    #[arg(long)]
    pub report: bool,
}

/// `fea_offline submit`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("backend").required(true).args(["local", "slurm"])))]
pub struct SubmitArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Run the unfinished cases here, `--jobs` at a time, then collect.
    #[arg(long)]
    pub local: bool,
    /// Submit the unfinished cases as Slurm job arrays and a dependent collect job.
    #[arg(long)]
    pub slurm: bool,
    /// The table to collect into (see `collect --out`).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the report.
    #[arg(long)]
    pub report: bool,
    /// Local: cases run at once.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Threads (CPUs) per case.
    #[arg(long, default_value_t = 1)]
    pub cpus_per_case: usize,
    /// Slurm: array tasks running at once (`--array=…%N`).
    #[arg(long, default_value_t = 8)]
    pub throttle: usize,
    /// Slurm: memory per case, MB [default: by surface and fidelity].
    #[arg(long)]
    pub mem_mb: Option<u64>,
    /// Slurm: multiplies the time limits (four times each test's expected time, at least 10 min).
    #[arg(long, default_value_t = 1.0)]
    pub time_factor: f64,
    /// Slurm: a further `sbatch` argument for every job (`--sbatch-arg=--partition=long`), repeatable.
    #[arg(long, allow_hyphen_values = true)]
    pub sbatch_arg: Vec<String>,
    /// Slurm: write the scripts and print the `sbatch` commands, submit nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// Progress lines on stderr.
struct Lines;

impl Progress for Lines {
    fn message(&self, text: &str) {
        eprintln!("{text}");
    }
    fn begin(&self, _: usize) {}
    fn finished(&self, line: &str) {
        eprintln!("{line}");
    }
}

/// `path` absolute (relative to the current directory).
fn absolute(path: &Path) -> Result<PathBuf, String> {
    std::path::absolute(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads the manifest and moves to the directory it was planned in (its paths are relative
/// to it); the manifest's and the results' paths made absolute first.
fn open(a: &SweepArgs) -> Result<(PathBuf, Manifest, PathBuf), String> {
    let (path, root) = (absolute(&a.manifest)?, absolute(&a.results)?);
    let m = Manifest::read(&path)?;
    let here = std::env::current_dir().map_err(|e| e.to_string())?;
    if here != m.workdir {
        std::env::set_current_dir(&m.workdir).map_err(|e| {
            format!(
                "manifest {}: the directory it was planned in, {}: {e}",
                path.display(),
                m.workdir.display()
            )
        })?;
    }
    Ok((path, m, root))
}

/// Run `plan`.
pub fn run_plan(a: &PlanArgs) -> Result<(), String> {
    let template = a.table.options(Path::new(""), None, Path::new(""), Path::new(""), 1)?;
    let m = sweep::plan(&template, &a.table.tire, &a.table.pressures_pa()?)?;
    m.write(&a.manifest)?;
    let cost: f64 = m.cases.iter().map(|c| c.cost_s).sum();
    eprintln!(
        "wrote {}: {} cases of {} table(s), ≈ {:.0} s of tests at Quick on one core",
        a.manifest.display(),
        m.cases.len(),
        m.tables.len(),
        cost
    );
    Ok(())
}

/// Run `run-case`.
pub fn run_run_case(a: &RunCaseArgs) -> Result<(), String> {
    let index = match a.index {
        Some(i) => i,
        None => {
            let id = std::env::var("SLURM_ARRAY_TASK_ID")
                .map_err(|_| "give --index (or run as a Slurm array task: SLURM_ARRAY_TASK_ID)".to_string())?;
            id.trim()
                .parse()
                .map_err(|_| format!("SLURM_ARRAY_TASK_ID `{id}` is not a case index"))?
        }
    };
    let (_, mut m, root) = open(&a.sweep)?;
    m.template.verbose = a.verbose;
    let label = m.case(index)?.label(&m);
    let t0 = std::time::Instant::now();
    let ran = sweep::run_case(&m, index, &root, &Lines)?;
    eprintln!(
        "{label}: {} ({:.1} s)",
        match ran {
            Ran::AlreadyDone => "already done",
            Ran::Reused => "reused from an earlier run",
            Ran::Ran => "done",
        },
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Run `collect`.
pub fn run_collect(a: &CollectArgs) -> Result<(), String> {
    let out = absolute(&a.out)?;
    let (_, m, root) = open(&a.sweep)?;
    report_written(&sweep::collect(&m, &root, &out, a.report, &Lines)?);
    Ok(())
}

/// The tables, results files and reports of `written`.
fn report_written(written: &[PathBuf]) {
    for p in written {
        if p.extension().is_some_and(|e| e == "toml" || e == "md") || p.ends_with("results.json") {
            eprintln!("wrote {}", p.display());
        }
    }
}

/// Run `status`.
pub fn run_status(a: &SweepArgs) -> Result<(), String> {
    let (_, m, root) = open(a)?;
    let states = sweep::status(&m, &root);
    let mut counts = [0usize; 4];
    for (c, s) in m.cases.iter().zip(&states) {
        let k = match s {
            CaseState::Done(..) => 0,
            CaseState::Missing => 1,
            CaseState::Stale => 2,
            CaseState::Failed(_) => 3,
        };
        counts[k] += 1;
        let detail = match s {
            CaseState::Done(r, Some(_)) => format!("  (reused, {:.1} s)", r.wall_time_s),
            CaseState::Done(r, None) => format!("  ({:.1} s)", r.wall_time_s),
            CaseState::Failed(e) => format!("  ({e})"),
            _ => String::new(),
        };
        println!("{:<8} {}{detail}", s.word(), c.label(&m));
    }
    println!(
        "{} cases: {} done, {} missing (running or not started), {} stale, {} failed",
        m.cases.len(),
        counts[0],
        counts[1],
        counts[2],
        counts[3]
    );
    Ok(())
}

/// Run `submit`.
pub fn run_submit(a: &SubmitArgs) -> Result<(), String> {
    let out = absolute(&a.out)?;
    let (path, m, root) = open(&a.sweep)?;
    if a.local {
        backend::run_local(&path, &m, &root, a.jobs, a.cpus_per_case.max(1))?;
        report_written(&sweep::collect(&m, &root, &out, a.report, &Lines)?);
        return Ok(());
    }
    let so = SlurmOptions {
        throttle: a.throttle,
        cpus: a.cpus_per_case.max(1),
        mem_mb: a.mem_mb,
        time_factor: a.time_factor,
        sbatch_args: a.sbatch_arg.clone(),
        out,
        report: a.report,
        dry_run: a.dry_run,
    };
    let s = backend::submit_slurm(&path, &m, &root, &so)?;
    for (id, cases) in &s.arrays {
        println!("cases {id} ({} tasks: {})", cases.len(), backend::array_ranges(cases));
    }
    println!("collect {}", s.collect);
    Ok(())
}

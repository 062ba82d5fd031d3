//! The back-ends that run a sweep's cases (SWEEPS.md): local (`submit --local`: the
//! unfinished cases, each in its own `fea_offline run-case` process, N at a time, longest
//! first) and Slurm (`submit --slurm`: job arrays of `run-case`, the array task id the case's
//! index, and a collect job that runs when every task has succeeded).

use super::sweep::{CaseState, Manifest, status};
use super::write_atomic;
use fe_tire::tire::Fidelity;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The cases of `m` that have not finished under `root`, longest first.
pub fn unfinished(m: &Manifest, root: &Path) -> Vec<usize> {
    let mut todo: Vec<usize> = status(m, root)
        .iter()
        .enumerate()
        .filter(|(_, s)| !matches!(s, CaseState::Done(..)))
        .map(|(i, _)| i)
        .collect();
    todo.sort_by(|&a, &b| m.cases[b].cost_s.total_cmp(&m.cases[a].cost_s));
    todo
}

/// The `run-case` command line of the sweep (the case's index given or from
/// `SLURM_ARRAY_TASK_ID`).
fn run_case_args(manifest: &Path, root: &Path) -> Vec<String> {
    vec![
        "run-case".into(),
        "--manifest".into(),
        manifest.display().to_string(),
        "--results".into(),
        root.display().to_string(),
    ]
}

/// Runs the unfinished cases of `m`, `jobs` at a time, each in its own process (this binary's
/// `run-case`, `cpus` threads each), its output in `root/logs/case-<index>.log`. A line per
/// case as it ends; the error names the cases that failed.
pub fn run_local(manifest: &Path, m: &Manifest, root: &Path, jobs: usize, cpus: usize) -> Result<(), String> {
    let exe = std::env::current_exe().map_err(|e| format!("this binary's path: {e}"))?;
    let todo = unfinished(m, root);
    let logs = root.join("logs");
    std::fs::create_dir_all(&logs).map_err(|e| format!("{}: {e}", logs.display()))?;
    eprintln!("{} of {} cases to run, {jobs} at a time", todo.len(), m.cases.len());
    let next = AtomicUsize::new(0);
    let (done, failed) = (AtomicUsize::new(0), Mutex::new(Vec::new()));
    let run = |i: usize| -> Result<(), String> {
        let log = logs.join(format!("case-{i}.log"));
        let file = std::fs::File::create(&log).map_err(|e| format!("{}: {e}", log.display()))?;
        let t0 = std::time::Instant::now();
        let st = Command::new(&exe)
            .args(run_case_args(manifest, root))
            .args(["--index", &i.to_string()])
            .env("RAYON_NUM_THREADS", cpus.to_string())
            .stdout(file.try_clone().map_err(|e| e.to_string())?)
            .stderr(file)
            .status()
            .map_err(|e| format!("{}: {e}", exe.display()))?;
        let d = done.fetch_add(1, Ordering::Relaxed) + 1;
        eprintln!(
            "[{d:>3}/{}] {:<60} {:>7.1} s  {}",
            todo.len(),
            m.cases[i].label(m),
            t0.elapsed().as_secs_f64(),
            if st.success() { "ok" } else { "FAILED" }
        );
        if st.success() {
            Ok(())
        } else {
            Err(format!("{} (log {})", m.cases[i].label(m), log.display()))
        }
    };
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            s.spawn(|| {
                while let Some(&i) = todo.get(next.fetch_add(1, Ordering::Relaxed)) {
                    if let Err(e) = run(i) {
                        failed.lock().unwrap_or_else(|p| p.into_inner()).push(e);
                    }
                }
            });
        }
    });
    let failed = failed.into_inner().unwrap_or_else(|p| p.into_inner());
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} of {} cases failed: {}",
            failed.len(),
            todo.len(),
            failed.join("; ")
        ))
    }
}

/// How the Slurm jobs are asked for.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// Array tasks running at once (`%N`).
    pub throttle: usize,
    /// CPUs per case (`--cpus-per-task`, the case's threads).
    pub cpus: usize,
    /// Memory per case, MB, instead of the estimate ([`case_memory_mb`]).
    pub mem_mb: Option<u64>,
    /// Multiplies the time limits of [`case_time_limit_s`].
    pub time_factor: f64,
    /// Further `sbatch` arguments (`--partition=…`, `--account=…`), for every job.
    pub sbatch_args: Vec<String>,
    /// The table to collect into (`collect --out`) and whether to write the report.
    pub out: PathBuf,
    pub report: bool,
    /// Write the scripts, print the `sbatch` commands, submit nothing.
    pub dry_run: bool,
}

/// Time a case takes besides its test: the process, the engine fingerprint and the tire's
/// section and inflation, s (measured at Quick: ≈ 5 s).
const CASE_OVERHEAD_S: f64 = 30.0;

/// `TestSpec::cost_s` is measured at Quick; Full's meshes and steps cost this many times more
/// (an upper estimate: the Full tables' tests took 5–15× their Quick time), Fine's four times
/// Full's (its 3D meshes have ≈ 3.4× Full's equations).
const FULL_COST_FACTOR: f64 = 20.0;
const FINE_COST_FACTOR: f64 = 80.0;

/// The time limit of a case, s: four times its expected time (`TestSpec::cost_s`, measured
/// with two jobs on two cores, and `CASE_OVERHEAD_S`), at least 10 min, in whole minutes.
pub fn case_time_limit_s(cost_s: f64, fidelity: Fidelity) -> u64 {
    let f = match fidelity {
        Fidelity::Quick => 1.0,
        Fidelity::Full => FULL_COST_FACTOR,
        Fidelity::Fine => FINE_COST_FACTOR,
    };
    let s = 4.0 * (cost_s * f + CASE_OVERHEAD_S);
    (s.max(600.0) / 60.0).ceil() as u64 * 60
}

/// The memory of a case, MB: a tire on the road ≈ 0.5 GB at Quick, on a soil block ≈ 1.5 GB
/// (the peak of each finished case is in its result file, `peak_memory_MB`), with a margin of
/// two; Full four times that, Fine twelve.
pub fn case_memory_mb(surface: &str, fidelity: Fidelity) -> u64 {
    let quick = if surface == "rigid_road" { 1000 } else { 3000 };
    match fidelity {
        Fidelity::Quick => quick,
        Fidelity::Full => 4 * quick,
        Fidelity::Fine => 12 * quick,
    }
}

/// `HH:MM:SS`.
fn hms(s: u64) -> String {
    format!("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// `0-3,7,9-10`: the indices (ascending) as Slurm's array ranges.
pub fn array_ranges(indices: &[usize]) -> String {
    let mut v = indices.to_vec();
    v.sort_unstable();
    let mut parts = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut k = i;
        while k + 1 < v.len() && v[k + 1] == v[k] + 1 {
            k += 1;
        }
        parts.push(if k > i {
            format!("{}-{}", v[i], v[k])
        } else {
            v[i].to_string()
        });
        i = k + 1;
    }
    parts.join(",")
}

/// Shell quoting of one word.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// A batch script: `#SBATCH` lines, then `command` run with `exec`.
fn script(directives: &[String], env: &str, command: &[String]) -> String {
    let mut s = String::from("#!/bin/bash\n");
    for d in directives {
        s.push_str(&format!("#SBATCH {d}\n"));
    }
    s.push_str(env);
    s.push_str("exec");
    for w in command {
        s.push(' ');
        s.push_str(&quote(w));
    }
    s.push('\n');
    s
}

/// Runs `sbatch --parsable` with `args` and the script; the job id.
fn sbatch(args: &[String], script: &Path, dry_run: bool) -> Result<String, String> {
    if dry_run {
        eprintln!("sbatch {} {}", args.join(" "), script.display());
        return Ok("DRYRUN".into());
    }
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .map_err(|e| format!("sbatch: {e} (is Slurm installed, and this a submit host?)"))?;
    if !out.status.success() {
        return Err(format!(
            "sbatch {}: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    // `<jobid>` or `<jobid>;<cluster>`
    Ok(text.trim().split(';').next().unwrap_or("").to_string())
}

/// What `submit --slurm` submitted: the case arrays' job ids and the collect job's.
#[derive(Debug, Clone)]
pub struct Submitted {
    pub arrays: Vec<(String, Vec<usize>)>,
    pub collect: String,
}

/// Submits the unfinished cases of `m` (results below `root`, both absolute paths on the
/// shared filesystem) as job arrays, one per time and memory limit, and the collect job after
/// them (`afterok`: only if every task succeeded; removed if one fails,
/// `--kill-on-invalid-dep`). Each task's array id is its case's index; a task is requeued if
/// its node fails (`--requeue`), and rerunning it is safe.
pub fn submit_slurm(manifest: &Path, m: &Manifest, root: &Path, so: &SlurmOptions) -> Result<Submitted, String> {
    let exe = std::env::current_exe().map_err(|e| format!("this binary's path: {e}"))?;
    let dir = root.join("slurm");
    let fidelity = m.template.fidelity;
    let mut groups: Vec<((u64, u64), Vec<usize>)> = Vec::new();
    for i in unfinished(m, root) {
        let c = &m.cases[i];
        let time = (case_time_limit_s(c.cost_s, fidelity) as f64 * so.time_factor).ceil() as u64;
        let key = (time, so.mem_mb.unwrap_or_else(|| case_memory_mb(&c.surface, fidelity)));
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    let env = format!("export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{}}}\"\n", so.cpus);
    let mut arrays = Vec::new();
    for (k, ((time, mem), cases)) in groups.iter().enumerate() {
        let path = dir.join(format!("cases-{k}.sbatch"));
        let directives = vec![
            "--job-name=fea-sweep-cases".into(),
            format!("--time={}", hms(*time)),
            format!("--mem={mem}M"),
            format!("--cpus-per-task={}", so.cpus),
            "--requeue".into(),
            format!("--chdir={}", m.workdir.display()),
            // (a requeued task's attempts one after the other)
            "--open-mode=append".into(),
            format!("--output={}/case-%a.out", dir.display()),
        ];
        let mut command = vec![exe.display().to_string()];
        command.extend(run_case_args(manifest, root));
        write_atomic(&path, &script(&directives, &env, &command))?;
        let mut args = vec![format!("--array={}%{}", array_ranges(cases), so.throttle.max(1))];
        args.extend(so.sbatch_args.iter().cloned());
        arrays.push((sbatch(&args, &path, so.dry_run)?, cases.clone()));
    }
    let path = dir.join("collect.sbatch");
    let directives = vec![
        "--job-name=fea-sweep-collect".into(),
        "--time=01:00:00".into(),
        "--mem=2000M".into(),
        "--cpus-per-task=1".into(),
        format!("--chdir={}", m.workdir.display()),
        format!("--output={}/collect.out", dir.display()),
    ];
    let mut command = vec![exe.display().to_string(), "collect".into(), "--manifest".into()];
    command.extend([
        manifest.display().to_string(),
        "--results".into(),
        root.display().to_string(),
    ]);
    command.extend(["--out".into(), so.out.display().to_string()]);
    if so.report {
        command.push("--report".into());
    }
    write_atomic(&path, &script(&directives, &env, &command))?;
    let mut args = Vec::new();
    if !arrays.is_empty() {
        let ids: Vec<&str> = arrays.iter().map(|(id, _)| id.as_str()).collect();
        args.push(format!("--dependency=afterok:{}", ids.join(":")));
        args.push("--kill-on-invalid-dep=yes".into());
    }
    args.extend(so.sbatch_args.iter().cloned());
    let collect = sbatch(&args, &path, so.dry_run)?;
    Ok(Submitted { arrays, collect })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_ranges_join_consecutive_indices() {
        assert_eq!(array_ranges(&[7, 0, 1, 2, 3, 9, 10]), "0-3,7,9-10");
        assert_eq!(array_ranges(&[4]), "4");
    }

    /// Limits: four times the expected time, at least 10 min; Full twenty times Quick's.
    #[test]
    fn time_limits_follow_the_cost() {
        assert_eq!(case_time_limit_s(0.0, Fidelity::Quick), 600);
        assert_eq!(case_time_limit_s(2435.0, Fidelity::Quick), 9900);
        assert_eq!(case_time_limit_s(66.0, Fidelity::Full), 4 * (66 * 20 + 30));
        assert_eq!(hms(9900), "02:45:00");
    }

    #[test]
    fn script_quotes_its_words() {
        let s = script(&["--requeue".into()], "", &["/a b/x".into(), "it's".into()]);
        assert_eq!(s, "#!/bin/bash\n#SBATCH --requeue\nexec '/a b/x' 'it'\\''s'\n");
    }
}

//! `fea_offline` command line. The engine: `verify` (the verification table), `bench`
//! (Newton-iteration cost and memory), `check` (validate mesh and material files). The tire
//! and soils: `test`, `calibrate`, `tire-info` ([`fea_offline::cli::tire`]). The tables:
//! `regenerate`, `report`, and a regeneration as a sweep of independent cases: `plan`,
//! `run-case`, `collect`, `submit`, `status`, `stack-pressures` ([`fea_offline::pipeline`]). `provenance`: the source, the engine
//! fingerprint and files' content fingerprints that regenerated results are keyed on.

use clap::{Parser, Subcommand};
use fe_engine::bench;
use fea_offline::pipeline::sweep_cli;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fea_offline",
    about = "Offline FE pipeline: FE engine, FE tire and soils, virtual tests, table regeneration and report"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Runs the verification suite and prints one row per check; exits 1 if any fails.
    Verify {
        /// Only the cases whose name contains this string (a string no case's name contains is
        /// refused with the list of cases: `fe_engine::verify::cases`).
        #[arg(long)]
        only: Option<String>,
    },
    /// Times one Newton iteration (assembly + factorization + solve) at ~23k and ~61k DOFs
    /// and on a soil box (AMD vs nested dissection, and the sparse LU of the soils' non-symmetric
    /// tangents on the same matrix); each case runs in its own process so
    /// the peak memory is per case.
    Bench {
        /// Run a single case in this process (tire20k, tire20k-nd, tire60k, soil55k-amd, soil55k-nd, soil55k-lu).
        #[arg(long)]
        case: Option<String>,
        /// Newton iterations per case (the fastest is reported).
        #[arg(long, default_value_t = 3)]
        iterations: usize,
    },
    /// Reads and validates a mesh file and/or a material file.
    Check {
        #[arg(long)]
        mesh: Option<std::path::PathBuf>,
        #[arg(long)]
        materials: Option<std::path::PathBuf>,
    },
    /// Prints what FE results are keyed on: the source this binary was built from, the engine's
    /// fingerprint, and the content fingerprint of each tire or soil file given.
    Provenance {
        /// Tire or soil files (TOML).
        files: Vec<std::path::PathBuf>,
    },
    /// Runs the virtual tests on the FE tire (road and soils), identifies the rigid ring
    /// parameters and writes the parameter tables (see the README's FE pipeline section).
    Regenerate(fea_offline::pipeline::cli::RegenerateArgs),
    /// Writes the Markdown report (FE vs thesis vs corrected, figures) of a regeneration.
    Report(fea_offline::pipeline::cli::ReportArgs),
    /// Writes a sweep's manifest: regenerate's tests for each tire and pressure as independent
    /// cases, with their inputs and fingerprints (fea_offline/SWEEPS.md).
    Plan(fea_offline::pipeline::sweep_cli::PlanArgs),
    /// Runs one case of a sweep and writes its result (again: nothing to do).
    RunCase(fea_offline::pipeline::sweep_cli::RunCaseArgs),
    /// Writes a sweep's tables, results.json and report from its finished cases (nothing if
    /// one is missing or failed).
    Collect(fea_offline::pipeline::sweep_cli::CollectArgs),
    /// Runs a sweep's unfinished cases here (`--local`) or submits them as Slurm job arrays and
    /// a dependent collect job (`--slurm`).
    Submit(fea_offline::pipeline::sweep_cli::SubmitArgs),
    /// Each case of a sweep: done, missing (running or not started), stale or failed.
    Status(fea_offline::pipeline::sweep_cli::SweepArgs),
    /// Writes one table over load and inflation pressure from tables regenerated at one
    /// pressure each of the same tire file and calibration (`regenerate --pressures P`, or a
    /// sweep's per-pressure tables); its nominal pressure is the tire file's.
    StackPressures {
        /// The table to write.
        #[arg(long)]
        out: std::path::PathBuf,
        /// Set name [default: the output file's name].
        #[arg(long)]
        name: Option<String>,
        /// Also write the pressure report (`pressure_report.md`, figures) into this directory.
        #[arg(long)]
        report: Option<std::path::PathBuf>,
        /// The tables, one per pressure (any order).
        tables: Vec<std::path::PathBuf>,
    },
    // ---- FE tire (tire engineer): `test`, `calibrate`, `tire-info` — see fea_offline::cli::tire
    #[command(flatten)]
    Tire(fea_offline::cli::tire::TireCmd),
    // ---- end FE tire
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.cmd) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(cmd: Cmd) -> Result<ExitCode, Box<dyn std::error::Error>> {
    match cmd {
        // ---- FE tire (tire engineer)
        Cmd::Tire(c) => fea_offline::cli::tire::run(c),
        Cmd::Regenerate(a) => {
            fea_offline::pipeline::cli::run_regenerate(&a)?;
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Report(a) => {
            fea_offline::pipeline::cli::run_report(&a)?;
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Plan(a) => sweep_cli::run_plan(&a).map(|_| ExitCode::SUCCESS).map_err(Into::into),
        Cmd::RunCase(a) => sweep_cli::run_run_case(&a)
            .map(|_| ExitCode::SUCCESS)
            .map_err(Into::into),
        Cmd::Collect(a) => sweep_cli::run_collect(&a)
            .map(|_| ExitCode::SUCCESS)
            .map_err(Into::into),
        Cmd::Submit(a) => sweep_cli::run_submit(&a).map(|_| ExitCode::SUCCESS).map_err(Into::into),
        Cmd::Status(a) => sweep_cli::run_status(&a).map(|_| ExitCode::SUCCESS).map_err(Into::into),
        Cmd::StackPressures {
            out,
            name,
            report,
            tables,
        } => {
            let name = name.unwrap_or_else(|| {
                out.file_stem()
                    .map_or_else(|| "set".into(), |s| s.to_string_lossy().to_string())
            });
            let set = fea_offline::pipeline::pressure::stack(&tables, &name)?;
            fea_offline::pipeline::write_atomic(&out, &set.to_toml_string())?;
            let kpa: Vec<String> = set.pressures.iter().map(|p| format!("{}", p / 1e3)).collect();
            println!(
                "wrote {}: {} loads x {} pressures ({} kPa), nominal {} kPa",
                out.display(),
                set.loads.len(),
                set.pressures.len(),
                kpa.join(", "),
                set.nominal_pressure.unwrap_or(f64::NAN) / 1e3
            );
            if let Some(dir) = report {
                let files = fea_offline::pipeline::pressure_report::write(&set, &dir)?;
                println!("wrote the pressure report: {} files in {}", files.len(), dir.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        // ---- end FE tire
        Cmd::Verify { only } => {
            let names = fe_engine::verify::case_names();
            if let Some(o) = &only
                && !names.iter().any(|n| n.contains(o.as_str()))
            {
                return Err(format!("--only {o}: no such verification case (cases: {})", names.join(", ")).into());
            }
            let t0 = std::time::Instant::now();
            let rows = fe_engine::verify::run(only.as_deref());
            println!(
                "{:<20} {:<72} {:>13} {:>13} {:>10} {:>8}  result",
                "case", "quantity", "FE", "reference", "error", "tol"
            );
            let mut failed = 0;
            for r in &rows {
                let tol = r.tolerance.map(|t| format!("{t:.0e}")).unwrap_or_else(|| "info".into());
                let ok = r.pass();
                if !ok {
                    failed += 1;
                }
                println!(
                    "{:<20} {:<72} {:>13.6e} {:>13.6e} {:>10.3e} {:>8}  {}",
                    r.case,
                    r.quantity,
                    r.fe,
                    r.reference,
                    r.error,
                    tol,
                    if r.tolerance.is_none() {
                        "info"
                    } else if ok {
                        "pass"
                    } else {
                        "FAIL"
                    }
                );
            }
            println!(
                "{} passed, {} failed ({:.1} s)",
                rows.iter().filter(|r| r.tolerance.is_some() && r.pass()).count(),
                failed,
                t0.elapsed().as_secs_f64()
            );
            Ok(if failed == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Cmd::Bench {
            case: Some(name),
            iterations,
        } => {
            let (model, factorization) = bench::case_model(&name)
                .ok_or_else(|| format!("unknown bench case `{name}` (known: {})", bench::CASES.join(", ")))?;
            let t = bench::time_newton_iteration_with(model, factorization, iterations)?;
            let mem = bench::peak_memory_mb().unwrap_or(f64::NAN);
            println!(
                "{:<12} {:>8} {:>7} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>10.1} {:>9.0}",
                name,
                t.equations,
                t.elements,
                t.assembly_s,
                t.factor_s,
                t.solve_s,
                t.total(),
                t.symbolic_s,
                t.factor_entries as f64 * 8.0 / 1e6,
                mem
            );
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Bench { case: None, iterations } => {
            println!(
                "{:<12} {:>8} {:>7} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>9}",
                "case", "DOFs", "elems", "assemble", "factor", "solve", "iter [s]", "symb [s]", "L [MB]", "peak MB"
            );
            let exe = std::env::current_exe()?;
            for c in bench::CASES {
                let out = std::process::Command::new(&exe)
                    .args(["bench", "--case", c, "--iterations", &iterations.to_string()])
                    .output()?;
                if !out.status.success() {
                    return Err(
                        format!("bench case {c} failed: {}", String::from_utf8_lossy(&out.stderr).trim()).into(),
                    );
                }
                print!("{}", String::from_utf8_lossy(&out.stdout));
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Provenance { files } => {
            use fea_offline::pipeline::provenance;
            println!("source {}", provenance::source());
            println!("engine {}", provenance::engine()?);
            for f in files {
                println!("{} {}", provenance::file_fingerprint(&f)?, f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Check { mesh, materials } => {
            if mesh.is_none() && materials.is_none() {
                return Err("give --mesh and/or --materials".into());
            }
            if let Some(p) = mesh {
                let m = fe_engine::mesh::Mesh::from_toml_file(&p)?;
                println!(
                    "{}: {} nodes, {} elements in {} blocks, ok",
                    p.display(),
                    m.n_nodes(),
                    m.n_elements(),
                    m.blocks.len()
                );
            }
            if let Some(p) = materials {
                let m = fe_engine::input::read_materials(&p)?;
                println!(
                    "{}: {} materials ({}), ok",
                    p.display(),
                    m.len(),
                    m.keys().cloned().collect::<Vec<_>>().join(", ")
                );
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

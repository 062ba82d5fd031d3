//! Sweeps through the command line (`plan`, `run-case`, `collect`, `submit --local`, `status`):
//! bad input refused in one line with nothing written, and `collect` byte-equal to `regenerate`
//! on the same inputs. No FE test runs here: the rigid-road table at 18.911 kN is taken from the
//! committed run (`--reuse`, as `regenerate --reuse` takes it); the Slurm test
//! (tests/slurm/run_slurm_test.sh) runs FE cases.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fea_offline"));
    c.current_dir(root());
    c
}

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .canonicalize()
        .unwrap()
}

fn work(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fea_sweep_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const COMMITTED: &str = "param_sets/rhd_315_80r22_5_fe_results";

/// The table arguments of the cheap sweep: the rigid road at 18.911 kN, the committed run's results.
fn table_args() -> Vec<&'static str> {
    vec![
        "--quick",
        "--surfaces",
        "rigid_road",
        "--loads",
        "18.911",
        "--survey",
        "none",
        "--reuse",
        COMMITTED,
    ]
}

fn run(c: &mut Command) -> Output {
    c.output().unwrap()
}

/// A failure: non-zero exit and one line `error: …` containing each of `want`.
fn refused(out: &Output, want: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    let lines: Vec<&str> = err.trim().lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].starts_with("error: ") && !err.contains("panicked"), "{err}");
    for w in want {
        assert!(lines[0].contains(w), "`{w}` not in: {err}");
    }
}

fn plan(manifest: &Path, extra: &[&str]) -> Output {
    run(bin()
        .arg("plan")
        .args(table_args())
        .args(extra)
        .arg("--manifest")
        .arg(manifest))
}

/// An unknown tire file or surface: one line naming it, no manifest.
#[test]
fn plan_refuses_an_unknown_tire_or_surface_and_writes_nothing() {
    let d = work("plan_bad");
    let m = d.join("manifest.json");
    refused(&plan(&m, &["--tire", "no_such_tire.toml"]), &["no_such_tire.toml"]);
    refused(&plan(&m, &["--surfaces", "rigid_road,no_such_soil"]), &["no_such_soil"]);
    refused(&plan(&m, &["--pressures=-5"]), &["--pressures"]);
    assert!(!m.exists(), "no manifest written");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "nothing written");
    let _ = std::fs::remove_dir_all(&d);
}

/// Two pressures: a table each (its own results directory), the same tests, other case
/// fingerprints; the pressure in each case.
#[test]
fn plan_makes_a_table_per_pressure() {
    let d = work("plan_pressures");
    let m = d.join("manifest.json");
    let out = plan(&m, &["--pressures", "550,650"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    let tables = doc["tables"].as_array().unwrap();
    assert_eq!(tables.len(), 2);
    assert_eq!(tables[0]["results_dir"], "rhd_315_80r22_5_calibrated_550kPa");
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 22, "the 11 rigid-road tests at one load, per pressure");
    let (a, b) = cases.split_at(11);
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x["test"], y["test"]);
        assert_eq!(
            (x["pressure_Pa"].as_f64(), y["pressure_Pa"].as_f64()),
            (Some(550e3), Some(650e3))
        );
        assert_ne!(x["fingerprint"], y["fingerprint"]);
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `run-case` with an index out of range, and any command on a manifest of another code
/// version: one line, nothing written.
#[test]
fn run_case_refuses_a_bad_index_and_a_manifest_of_another_version() {
    let d = work("run_case_bad");
    let m = d.join("manifest.json");
    assert!(plan(&m, &[]).status.success());
    let results = d.join("results");
    let run_case = |m: &Path, index: &str| {
        run(bin()
            .args(["run-case", "--index", index, "--manifest"])
            .arg(m)
            .arg("--results")
            .arg(&results))
    };
    refused(
        &run_case(&m, "11"),
        &["case index 11 is out of range", "11 cases (0 to 10)"],
    );
    let mut doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    doc["source"] = "0123456789abcdef0123456789abcdef01234567".into();
    let old = d.join("old.json");
    std::fs::write(&old, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    refused(
        &run_case(&old, "0"),
        &["old.json", "another code version", "0123456789abcdef"],
    );
    let collect = run(bin()
        .args(["collect", "--manifest"])
        .arg(&old)
        .arg("--results")
        .arg(&results)
        .arg("--out")
        .arg(d.join("t.toml")));
    refused(&collect, &["another code version"]);
    // a value edited by hand: the fingerprint no longer matches
    let mut doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    doc["cases"][3]["load_N"] = 20000.0.into();
    std::fs::write(&old, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    refused(&run_case(&old, "3"), &["fingerprint does not match"]);
    assert!(!results.exists() && !d.join("t.toml").exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&d);
}

/// The whole sweep on the local back-end (every case reused from the committed run): `collect`
/// writes the tables and results.json byte for byte as `regenerate` does on the same inputs;
/// with a case missing it writes nothing and names the case; `status` and a second `run-case`
/// see the finished cases. ≈ 30 s.
#[test]
fn collect_equals_regenerate_and_refuses_a_missing_case() {
    let d = work("collect");
    let m = d.join("manifest.json");
    assert!(plan(&m, &[]).status.success());
    let (results, tables) = (d.join("results"), d.join("tables"));
    let out = run(bin()
        .args(["submit", "--local", "--jobs", "2", "--manifest"])
        .arg(&m)
        .arg("--results")
        .arg(&results)
        .arg("--out")
        .arg(tables.join("fe.toml")));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let read = |p: &Path| std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let collected: Vec<Vec<u8>> = ["fe.toml", "fe_thesis_method.toml"]
        .iter()
        .map(|f| read(&tables.join(f)))
        .chain([read(&results.join("results.json"))])
        .collect();
    // regenerate on the same inputs, into the same paths
    let out = run(bin()
        .arg("regenerate")
        .args(table_args())
        .arg("--results")
        .arg(&results)
        .arg("--out")
        .arg(tables.join("fe.toml")));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for (f, c) in ["fe.toml", "fe_thesis_method.toml"].iter().zip(&collected) {
        assert!(read(&tables.join(f)) == *c, "{f}: collect and regenerate differ");
    }
    assert!(
        read(&results.join("results.json")) == collected[2],
        "results.json differs"
    );
    // a second run of a finished case does nothing
    let again = run(bin()
        .args(["run-case", "--index", "4", "--manifest"])
        .arg(&m)
        .arg("--results")
        .arg(&results));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already done"));
    // one case's result removed: collect names it and writes nothing
    std::fs::remove_file(results.join("cases/drop_rigid_road_18911N.json")).unwrap();
    let status = run(bin()
        .args(["status", "--manifest"])
        .arg(&m)
        .arg("--results")
        .arg(&results));
    let s = String::from_utf8_lossy(&status.stdout);
    assert!(s.contains("missing  case 3: drop on rigid_road at 18911 N"), "{s}");
    assert!(s.contains("11 cases: 10 done, 1 missing"), "{s}");
    let other = d.join("other");
    let out = run(bin()
        .args(["collect", "--manifest"])
        .arg(&m)
        .arg("--results")
        .arg(&results)
        .arg("--out")
        .arg(other.join("fe.toml")));
    refused(
        &out,
        &[
            "1 of 11 cases have not finished",
            "case 3: drop on rigid_road at 18911 N missing",
        ],
    );
    assert!(!other.exists(), "no table from a sweep with a case missing");
    let _ = std::fs::remove_dir_all(&d);
}

//! The command line: readable one-line errors and exit codes.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fea_offline"))
}

fn tmp(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fea_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_material_file_gives_one_readable_line_and_nonzero_exit() {
    let p = tmp(
        "mat.toml",
        "[materials.soil]\ntype = \"j2\"\nyoung = -22e6\npoisson = 0.25\nyield_stress = 16e3\ndensity = 1600.0\n",
    );
    let out = bin().args(["check", "--materials"]).arg(&p).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("soil") && err.contains("young") && err.contains("mat.toml"),
        "{err}"
    );
    assert!(!err.contains("panicked") && !err.contains("backtrace"), "{err}");
}

#[test]
fn malformed_mesh_file_gives_one_readable_line_and_nonzero_exit() {
    let p = tmp(
        "mesh.toml",
        "dim = \"three_d\"\nnodes = [[0,0,0],[1,0,0]]\n[[blocks]]\nname = \"b\"\nkind = \"hex8\"\nelements = [[0,1,2,3,4,5,6,7]]\n",
    );
    let out = bin().args(["check", "--mesh"]).arg(&p).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("mesh.toml") && err.contains("node 2 does not exist"),
        "{err}"
    );
}

#[test]
fn good_files_pass_check() {
    let p = tmp(
        "ok.toml",
        "dim = \"three_d\"\nnodes = [[0,0,0],[1,0,0],[1,1,0],[0,1,0],[0,0,1],[1,0,1],[1,1,1],[0,1,1]]\n[[blocks]]\nname = \"b\"\nkind = \"hex8\"\nelements = [[0,1,2,3,4,5,6,7]]\n",
    );
    let out = bin().args(["check", "--mesh"]).arg(&p).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("8 nodes, 1 elements"));
}

#[test]
fn verify_subset_prints_rows_and_succeeds() {
    let out = bin().args(["verify", "--only", "patch"]).output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("6 passed, 0 failed"), "{s}");
    assert!(s.lines().filter(|l| l.contains("pass")).count() >= 6);
}

/// A soil test through the CLI: the surface, its material and the test name are checked before
/// any FE (one line, non-zero exit, naming the offending argument).
/// `verify --only` with a name no case has is refused, naming the cases, before anything runs.
#[test]
fn verify_only_an_unknown_case_is_refused_with_the_list() {
    let out = bin().args(["verify", "--only", "no_such_case"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    for c in fe_engine::verify::cases() {
        assert!(err.contains(c.name), "{} not listed: {err}", c.name);
    }
    assert!(
        out.stdout.is_empty(),
        "rows printed: {}",
        String::from_utf8_lossy(&out.stdout)
    );
}

/// The engine fingerprint the `provenance` command prints is the library's, and a file's
/// content fingerprint ignores its comments.
#[test]
fn provenance_prints_the_engine_and_content_fingerprints() {
    let a = tmp("prov_a.toml", "# a comment\n[geometry]\nwidth_m = 0.315\n");
    let b = tmp("prov_b.toml", "[geometry]\nwidth_m   = 0.315   # Table 2.1\n");
    let out = bin().arg("provenance").arg(&a).arg(&b).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let engine = fe_engine::fingerprint::engine_fingerprint().unwrap();
    assert!(text.lines().any(|l| l == format!("engine {engine}")), "{text}");
    let fp = |p: &std::path::Path| {
        text.lines()
            .find(|l| l.ends_with(&p.display().to_string()))
            .and_then(|l| l.split_whitespace().next())
            .unwrap_or_else(|| panic!("no line for {}: {text}", p.display()))
            .to_string()
    };
    assert_eq!(fp(&a), fp(&b));
}

#[test]
fn soil_test_arguments_are_checked_before_any_fe() {
    let tire = concat!(env!("CARGO_MANIFEST_DIR"), "/tires/rhd_315_80r22_5_calibrated.toml");
    for (args, wanted) in [
        (vec!["drop", "--surface", "dense_sand"], "runs on --surface rigid_road"),
        (vec!["plate"], "needs a soil --surface"),
        (vec!["plate", "--surface", "mud"], "--surface mud"),
        (
            vec!["plate", "--surface", "dense_sand", "--soil-model", "clay"],
            "--soil-model clay",
        ),
        (vec!["load-sinkage", "--soil-model", "j2"], "only with a soil --surface"),
        (
            vec!["plate", "--surface", "loose_sand", "--soil-model", "cam_clay"],
            "[cam_clay]",
        ),
        (
            vec!["drop", "--checkpoints", "no_checkpoints_dir"],
            "only the rolling tests on a soil --surface",
        ),
    ] {
        let out = bin()
            .arg("test")
            .args(&args)
            .args(["--tire", tire, "--quick"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(wanted) && !err.contains("panicked"), "{args:?}: {err}");
    }
}

/// `test load-deflection` runs one virtual test through the command line, prints the thesis's
/// published and corrected values beside the FE's, and writes the loaded state as VTK with the
/// mesh's nodes (the loaded soil's VTK and its plastic strain are checked on the regeneration's
/// results, regenerate_quick.rs). ≈ 9 s.
#[test]
fn one_test_through_the_cli_prints_the_thesis_values_and_writes_its_state() {
    let tire = concat!(env!("CARGO_MANIFEST_DIR"), "/tires/rhd_315_80r22_5_calibrated.toml");
    let dir = std::env::temp_dir().join(format!("fea_cli_test_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = bin()
        .args(["test", "load-deflection", "--quick", "--tire", tire, "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // ktot: FE, the thesis's published and the corrected values (765.85 kN/m, the calibration's target)
    let row = s
        .lines()
        .find(|l| l.trim_start().starts_with("ktot "))
        .expect("ktot row");
    let cols: Vec<&str> = row.split_whitespace().collect();
    assert_eq!((cols[1], cols[3], cols[4]), ("kN/m", "765.85000", "765.85000"), "{row}");
    let fe: f64 = cols[2].parse().unwrap();
    assert!(
        (fe / 765.85 - 1.0).abs() < 0.06,
        "Quick ktot {fe} kN/m: the calibration's within the ladder's 4 %"
    );
    let nodes: usize = s
        .lines()
        .find_map(|l| l.trim().strip_prefix("mesh: quick (")?.split(' ').next()?.parse().ok())
        .expect("mesh line");
    let vtu = dir.join("load_deflection_at_load.vtu");
    let text = std::fs::read_to_string(&vtu).unwrap();
    assert!(text.contains(&format!("NumberOfPoints=\"{nodes}\"")), "{nodes} nodes");
    assert!(s.contains(&format!("vtk: {}", vtu.display())), "{s}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A table that cannot be written after the tests ran loses nothing: `regenerate` exits
/// non-zero with one line naming the cause, and the finished tests are in results.json for
/// `--reuse` (here the rigid-road tests at 18.911 kN, all reused from the committed run, and an
/// `--out` below a file). ≈ 6 s.
#[test]
fn a_table_that_cannot_be_written_keeps_the_finished_tests() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let dir = std::env::temp_dir().join(format!("fea_cli_keep_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let blocker = tmp("not_a_directory", "");
    let out = bin()
        .current_dir(root)
        .args([
            "regenerate",
            "--quick",
            "--loads",
            "18.911",
            "--surfaces",
            "rigid_road",
            "--survey",
            "none",
            "--reuse",
            "param_sets/rhd_315_80r22_5_fe_results",
            "--results",
        ])
        .arg(&dir)
        .arg("--out")
        .arg(blocker.join("table.toml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.starts_with("error: ") && last.contains("finished tests are in") && !err.contains("panicked"),
        "{err}"
    );
    let kept = std::fs::read_to_string(dir.join("results.json")).expect("results.json kept");
    assert!(
        kept.contains("\"test\": \"drop\""),
        "the drop test is among the kept results"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A regenerate that is killed keeps every test that had finished: results.json is rewritten as
/// each test finishes. Here the committed run stands in for the rigid-road tests at 18.911 kN
/// but the tread-only and drop tests (their entries removed); the tread-only test (≈ 1 s)
/// finishes while the drop test (≈ 1 min) runs, and the process is killed then. results.json
/// holds the new tread-only result next to the reused ones, and no table is written. ≈ 10 s.
#[test]
fn a_killed_regenerate_keeps_each_finished_test() {
    let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let committed = root.join("param_sets/rhd_315_80r22_5_fe_results");
    let base = std::env::temp_dir().join(format!("fea_cli_killed_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (reuse, results) = (base.join("reuse"), base.join("results"));
    std::fs::create_dir_all(&reuse).unwrap();
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(committed.join("results.json")).unwrap()).unwrap();
    let missing = |r: &serde_json::Value| {
        r["surface"] == "rigid_road" && r["load_N"] == 18911.0 && (r["test"] == "tread-only" || r["test"] == "drop")
    };
    doc["results"].as_array_mut().unwrap().retain(|r| !missing(r));
    std::fs::write(reuse.join("results.json"), serde_json::to_string(&doc).unwrap()).unwrap();
    std::os::unix::fs::symlink(committed.join("targets"), reuse.join("targets")).unwrap();
    let table = base.join("table.toml");
    let mut child = bin()
        .current_dir(root)
        .args([
            "regenerate",
            "--quick",
            "--loads",
            "18.911",
            "--surfaces",
            "rigid_road",
            "--survey",
            "none",
            "--jobs",
            "2",
            "--reuse",
        ])
        .arg(&reuse)
        .arg("--results")
        .arg(&results)
        .arg("--out")
        .arg(&table)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let kept = loop {
        let text = std::fs::read_to_string(results.join("results.json")).unwrap_or_default();
        if text.contains("\"test\": \"tread-only\"") {
            break text;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("regenerate ended ({status}) before the tread-only test was kept");
        }
        assert!(
            start.elapsed().as_secs() < 120,
            "no tread-only result in results.json after 2 min"
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    let still_running = child.try_wait().unwrap().is_none();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        still_running,
        "the drop test was still running when the tread-only test was kept"
    );
    let doc: serde_json::Value = serde_json::from_str(&kept).expect("results.json whole");
    let list = doc["results"].as_array().unwrap();
    let at = |test: &str| list.iter().find(|r| r["test"] == test && r["load_N"] == 18911.0);
    let kvr = at("tread-only").expect("the new tread-only result")["values"]["kvr"]
        .as_f64()
        .expect("kvr");
    assert!(kvr > 1e6 && kvr < 1e8, "kvr {kvr} N/m");
    assert!(
        at("steering").is_some() && at("drop").is_none(),
        "the reused tests are kept, the unfinished drop test is not"
    );
    assert!(!table.exists(), "no table from a killed run");
    let _ = std::fs::remove_dir_all(&base);
}

/// `new-tire` writes a file that reads back, whose FE tire builds and inflates to the file's
/// diameter (the mould is fitted to it: within 0.5 mm), for a metric size with the maker's
/// figures and an inch-coded one; bad input is one line and writes nothing.
#[test]
fn new_tire_writes_a_tire_that_builds_and_refuses_bad_sizes() {
    let dir = std::env::temp_dir().join(format!("fea_new_tire_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases: [(&str, &[&str]); 2] = [
        (
            "335/65R22.5",
            &[
                "--rim-width-in",
                "9",
                "--tread",
                "mixed",
                "--load-index",
                "160",
                "--outer-diameter",
                "0.998",
                "--ktot",
                "848550",
                "--ktot-load",
                "29912",
                "--ktot-pressure",
                "650000",
            ],
        ),
        (
            "12R22.5",
            &["--load-index", "152", "--tread", "rib", "--pressure", "760000"],
        ),
    ];
    for (size, args) in cases {
        let out_file = dir.join(format!("{}.toml", size.replace('/', "_")));
        let out = bin()
            .args(["new-tire", size])
            .args(args)
            .arg("--out")
            .arg(&out_file)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{size}: {}", String::from_utf8_lossy(&out.stderr));
        let desc = fe_tire::tire::TireDescription::from_file(&out_file).unwrap();
        let t = fe_tire::tire::FeTire::build(&desc, desc.inflation_pressure, fe_tire::vtest::Fidelity::Quick).unwrap();
        assert!(
            (t.r0 - 0.5 * desc.geometry.outer_diameter).abs() < 5e-4,
            "{size}: {text}"
        );
        assert!(t.masses.total > 40.0 && t.masses.total < 150.0, "{size}: {text}");
    }
    let bad = dir.join("bad.toml");
    for args in [
        vec![
            "new-tire",
            "385/65R22.5",
            "--rim-width-in",
            "5",
            "--load-index",
            "160",
            "--pressure",
            "8e5",
        ],
        vec!["new-tire", "315/85Q22.5", "--load-index", "156", "--pressure", "8e5"],
        vec!["new-tire", "315/80R22.5", "--load-index", "156", "--pressure=-5e5"],
    ] {
        let out = bin().args(&args).arg("--out").arg(&bad).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!bad.exists(), "{args:?} wrote a file");
    }
}

/// `calibrate --mass` alone: the densities to the weighed mass (the ktot record of the input
/// kept, no ktot calibration run), the record written; a mass that is not positive, or that
/// the steel parts alone exceed, is one readable line and writes nothing.
#[test]
fn calibrate_to_a_weighed_mass_writes_its_record_and_refuses_a_bad_mass() {
    let tire = concat!(env!("CARGO_MANIFEST_DIR"), "/tires/rhd_315_80r22_5_calibrated.toml");
    let dir = std::env::temp_dir().join(format!("fea_calibrate_mass_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out_file = dir.join("weighed.toml");
    let out = bin()
        .args(["calibrate", "--tire", tire, "--mass", "72", "--quick", "--out"])
        .arg(&out_file)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("mass calibrated") && !text.contains("ktot"), "{text}");
    let d = fe_tire::tire::TireDescription::from_file(&out_file).unwrap();
    let m = d.mass_calibration.as_ref().expect("the mass record");
    assert!((m.mass_after - 72.0).abs() < 1e-9 && m.factor < 1.0, "{m:?}");
    let original = fe_tire::tire::TireDescription::from_file(tire.as_ref()).unwrap();
    assert_eq!(d.calibration, original.calibration);
    for (mass, says) in [("-5", "positive"), ("1", "steel")] {
        let bad = dir.join(format!("bad{mass}.toml"));
        let out = bin()
            .args([
                "calibrate",
                "--tire",
                tire,
                "--quick",
                &format!("--mass={mass}"),
                "--out",
            ])
            .arg(&bad)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "--mass {mass}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(says), "{err}");
        assert!(!bad.exists(), "--mass {mass} wrote a file");
    }
    std::fs::remove_dir_all(&dir).ok();
}

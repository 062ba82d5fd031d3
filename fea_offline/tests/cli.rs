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
    let out = bin()
        .args(["check", "--materials"])
        .arg(&p)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("soil") && err.contains("young") && err.contains("mat.toml"),
        "{err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{err}"
    );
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
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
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

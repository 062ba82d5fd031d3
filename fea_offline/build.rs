//! Captures, at build time, the source the binary is built from: the commit and, when tracked files
//! differ from it, a hash of the difference (`git diff HEAD` over the crates the binary is built from:
//! [`SOURCES`]). Regenerated tables and results name
//! it (`FEA_SOURCE`), so a result is tied to the code that ran, not to whatever the checkout is when
//! the binary runs. Without git (a source archive) the source is "unknown".

use std::process::Command;

/// What the binary is built from, relative to the repository's top.
const SOURCES: [&str; 6] = [
    "ring_model",
    "fe_engine",
    "fe_tire",
    "fea_offline",
    "Cargo.toml",
    "Cargo.lock",
];

fn git(args: &[&str]) -> Option<Vec<u8>> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status.success().then_some(out.stdout)
}

fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn main() {
    let text = |v: Vec<u8>| String::from_utf8_lossy(&v).trim().to_string();
    let top = git(&["rev-parse", "--show-toplevel"])
        .map(text)
        .filter(|t| !t.is_empty());
    let commit = git(&["rev-parse", "HEAD"]).map(text).filter(|c| !c.is_empty());
    let source = match (&top, commit) {
        (Some(top), Some(commit)) => {
            let mut args = vec![
                "-C",
                top,
                "diff",
                "HEAD",
                "--no-color",
                "--no-ext-diff",
                "--binary",
                "--",
            ];
            args.extend(SOURCES);
            match git(&args) {
                Some(diff) if diff.is_empty() => commit,
                Some(diff) => format!("{commit} (with uncommitted changes, diff {})", fnv1a_hex(&diff)),
                None => format!("{commit} (uncommitted changes not readable)"),
            }
        }
        _ => "unknown".to_string(),
    };
    println!("cargo:rustc-env=FEA_SOURCE={source}");
    // build again when the commit, the index or any source changes
    if let Some(dir) = git(&["rev-parse", "--absolute-git-dir"]).map(text) {
        for f in ["HEAD", "index", "refs", "packed-refs"] {
            println!("cargo:rerun-if-changed={dir}/{f}");
        }
    }
    if let Some(top) = top {
        for d in SOURCES {
            println!("cargo:rerun-if-changed={top}/{d}");
        }
    }
}

//! The parameter-file parser under random mutations of the shipped sets: every mutated file
//! either loads (and then resolves and builds a model, or says why not) or gives an error
//! that names the file; nothing panics.
//!
//! Mutations: bytes flipped, deleted, duplicated lines, TOML tokens and wild numbers (NaN,
//! ±inf, 1e999, −0, subnormal, huge) inserted, numbers replaced, the file cut short. Cases:
//! `PROPTEST_CASES`, default 5000 (≈ 3 s in release); the longer run is
//! `PROPTEST_CASES=100000 cargo test --release -p ring_model --test param_fuzz`.

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};
use ring_model::model::{ModelOptions, TireModel};
use ring_model::paramfile::{BUILTIN, ParamSet};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

/// Mutated files that loaded, and that were refused (printed with `--nocapture`).
static LOADED: AtomicUsize = AtomicUsize::new(0);
static REFUSED: AtomicUsize = AtomicUsize::new(0);

#[derive(Debug, Clone)]
enum Edit {
    Flip(usize, u8),
    Delete(usize, usize),
    Insert(usize, &'static str),
    /// Replace the n-th number in the text.
    Number(usize, &'static str),
    DuplicateLine(usize),
    Cut(usize),
}

const TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "\"",
    "{",
    "}",
    ",",
    "\n",
    "#",
    ".",
    "value",
    "unit",
    "\"kN/m\"",
    "\"furlong\"",
    "[[surface]]",
    "[tire]",
    "kbz = 1",
    "loads = []",
    "name = \"x\"",
    "nan",
    "inf",
    "-inf",
    "1e999",
    "-0.0",
    "5e-324",
    "1e308",
    "-1e308",
    "0",
    "\u{fffd}",
    "\t",
    "'''",
    "true",
];

const NUMBERS: &[&str] = &[
    "nan", "inf", "-inf", "+inf", "1e999", "-1e999", "-0.0", "0", "5e-324", "1e308", "-1e308", "-1", "1e-300",
    "\"12\"", "[]", "[1, 2]", "true", "{}",
];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        1 => (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Edit::Flip(p, b)),
        1 => (any::<usize>(), 1usize..40).prop_map(|(p, n)| Edit::Delete(p, n)),
        1 => (any::<usize>(), proptest::sample::select(TOKENS)).prop_map(|(p, t)| Edit::Insert(p, t)),
        3 => (any::<usize>(), proptest::sample::select(NUMBERS)).prop_map(|(n, t)| Edit::Number(n, t)),
        1 => any::<usize>().prop_map(Edit::DuplicateLine),
        1 => any::<usize>().prop_map(Edit::Cut),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let n = b.len().max(1);
        match e {
            Edit::Flip(p, x) => {
                if !b.is_empty() {
                    b[p % n] ^= x | 1;
                }
            }
            Edit::Delete(p, k) => {
                let at = p % n;
                let end = (at + k).min(b.len());
                if at < end {
                    b.drain(at..end);
                }
            }
            Edit::Insert(p, t) => {
                let at = (p % n).min(b.len());
                b.splice(at..at, t.bytes());
            }
            Edit::Number(k, t) => {
                // the spans of the numbers (a digit run with its sign, point and exponent)
                let mut spans = Vec::new();
                let mut i = 0;
                while i < b.len() {
                    if b[i].is_ascii_digit() {
                        let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
                        let mut j = i;
                        while j < b.len() && (b[j].is_ascii_digit() || b".eE+-_".contains(&b[j])) {
                            j += 1;
                        }
                        spans.push((s, j));
                        i = j;
                    } else {
                        i += 1;
                    }
                }
                if !spans.is_empty() {
                    let (s, j) = spans[k % spans.len()];
                    b.splice(s..j, t.bytes());
                }
            }
            Edit::DuplicateLine(k) => {
                let lines: Vec<&[u8]> = b.split(|c| *c == b'\n').collect();
                let line = lines[k % lines.len()].to_vec();
                let mut out = Vec::with_capacity(b.len() + line.len() + 1);
                out.extend_from_slice(&line);
                out.push(b'\n');
                out.extend_from_slice(&b);
                b = out;
            }
            Edit::Cut(p) => b.truncate(p % n),
        }
    }
    b
}

fn config() -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(5000);
    Config {
        cases,
        // a failure is shrunk and printed, not stored
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_sets_load_or_name_the_file(
        which in 0..BUILTIN.len(),
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        let bytes = apply(BUILTIN[which].2, &edits);
        let dir = std::env::temp_dir().join(format!("ring_model_param_fuzz_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("mutated_{}", BUILTIN[which].1));
        std::fs::write(&path, &bytes).unwrap();
        let r = catch_unwind(AssertUnwindSafe(|| -> Result<(), String> {
            let set = ParamSet::from_file(&path).map_err(|e| e.to_string())?;
            // a set that loads resolves on each of its surfaces and builds a model, or says why not
            for s in set.surface_names() {
                if let Ok(resolved) = set.resolve(s, set.nominal_load()) {
                    let _ = TireModel::new(&resolved, ModelOptions::default());
                }
            }
            Ok(())
        }));
        let _ = std::fs::remove_file(&path);
        match r {
            Err(p) => {
                let text = p.downcast_ref::<String>().cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                prop_assert!(false, "panicked: {text}\n{}", String::from_utf8_lossy(&bytes));
            }
            Ok(Err(e)) => {
                REFUSED.fetch_add(1, Relaxed);
                let shown = path.display().to_string();
                prop_assert!(e.contains(&shown), "the error does not name the file {shown}: {e}");
            }
            Ok(Ok(())) => {
                LOADED.fetch_add(1, Relaxed);
            }
        }
        eprintln!("param fuzz: {} loaded, {} refused naming the file", LOADED.load(Relaxed), REFUSED.load(Relaxed));
    }
}

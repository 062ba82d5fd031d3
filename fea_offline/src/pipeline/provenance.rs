//! What a regeneration's results and tables are tied to:
//! - the source the binary was built from ([`source`]: the commit, and a hash of the uncommitted
//!   difference if there is one, captured by `build.rs` at build time);
//! - the engine's numerical behaviour ([`engine`]: `fe_engine::fingerprint`), recorded with every
//!   result; `--reuse` takes a result only from an engine with the same fingerprint;
//! - the content of the tire and soil files ([`file_fingerprint`]: a hash of the parsed TOML, so
//!   that comments and layout do not count and every value does).

use fe_engine::fingerprint::fnv1a_hex;
use std::path::Path;
use std::sync::OnceLock;

/// The source this binary was built from: `<commit>`, or `<commit> (with uncommitted changes,
/// diff <hash>)`, or `unknown` when it was not built from a git checkout.
pub fn source() -> &'static str {
    env!("FEA_SOURCE")
}

/// The engine's fingerprint (computed once per process, about a second).
pub fn engine() -> Result<&'static str, String> {
    static FINGERPRINT: OnceLock<Result<String, String>> = OnceLock::new();
    FINGERPRINT
        .get_or_init(|| fe_engine::fingerprint::engine_fingerprint().map_err(|e| e.to_string()))
        .as_deref()
        .map_err(Clone::clone)
}

/// The fingerprint of a TOML text's content: the hash of the parsed document written out again
/// (keys in file order), so an edited comment or layout keeps it and an edited value changes it.
pub fn content_fingerprint(text: &str) -> Result<String, String> {
    let doc: toml::Table = toml::from_str(text).map_err(|e| format!("not a TOML file: {e}"))?;
    let canonical = toml::to_string(&doc).map_err(|e| format!("cannot be written again: {e}"))?;
    Ok(fnv1a_hex(canonical.as_bytes()))
}

/// [`content_fingerprint`] of a file; the error names the file.
pub fn file_fingerprint(path: &Path) -> Result<String, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    content_fingerprint(&text).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_comment_or_layout_keeps_the_fingerprint_and_a_value_changes_it() {
        let a = content_fingerprint("# a tire\n[geometry]\nouter_diameter_m = 1.092\nwidth_m = 0.315\n").unwrap();
        let b = content_fingerprint("[geometry]   # Table 2.1\nouter_diameter_m   = 1.092\n\nwidth_m = 0.315").unwrap();
        let c = content_fingerprint("[geometry]\nouter_diameter_m = 1.0920001\nwidth_m = 0.315\n").unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(
            content_fingerprint("[geometry\n")
                .unwrap_err()
                .contains("not a TOML file")
        );
    }

    #[test]
    fn the_source_is_a_commit_or_unknown() {
        let s = source();
        let commit = s.split(' ').next().unwrap();
        assert!(
            s == "unknown" || (commit.len() == 40 && commit.chars().all(|c| c.is_ascii_hexdigit())),
            "{s}"
        );
    }
}

//! The FE's one log: every diagnostic line of the engine and of the virtual tests built on it
//! goes through [`line()`], as `[topic] message` on stderr, so that a run's log reads as one
//! stream whatever printed it.
//!
//! Two switches decide what is written. The solvers' iteration log (one line per Newton
//! iteration, linear solve and factorization: residuals, step lengths, contact changes,
//! timings) is on when the environment variable `FEA_LOG` is set to anything but empty or `0`
//! ([`iterations`]); it is read once, at the first query, so the log is on or off for the whole
//! process. The virtual tests' progress lines (stages, increments, fits) are asked for per test
//! by its options (`TestOptions::verbose` in `fe_tire`), and written here.

use std::fmt::Display;
use std::sync::OnceLock;

/// Whether the solvers' iteration log is on (`FEA_LOG` set, not empty and not `0`).
pub fn iterations() -> bool {
    static ON: OnceLock<bool> = OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("FEA_LOG").is_some_and(|v| !v.is_empty() && v != "0"))
}

/// Whether the iteration log is on ([`iterations`]).
pub(crate) fn enabled() -> bool {
    iterations()
}

/// Writes one line `[topic] message` on stderr.
pub fn line(topic: &str, message: impl Display) {
    eprintln!("[{topic}] {message}");
}

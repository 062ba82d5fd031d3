//! The iteration log's switch. Setting the environment variable `FEA_LOG` to anything but
//! empty or `0` makes the solvers print one line per Newton iteration, linear solve and
//! factorization on stderr (residuals, step lengths, contact changes, timings). The variable is
//! read once, at the first query, so the log is on or off for the whole process.

use std::sync::OnceLock;

/// Whether the iteration log is on (`FEA_LOG` set, not empty and not `0`).
pub(crate) fn enabled() -> bool {
    static ON: OnceLock<bool> = OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("FEA_LOG").is_some_and(|v| !v.is_empty() && v != "0"))
}

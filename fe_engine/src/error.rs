//! Error type of the engine. Every error names its cause (file, key, value, element,
//! increment) so that a one-line message is enough to act on.

use thiserror::Error;

/// Errors of the finite element engine.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum FeError {
    /// A material parameter is out of its physical range.
    #[error("material `{material}`: parameter `{key}` = {value} is invalid ({reason})")]
    InvalidMaterial {
        material: String,
        key: String,
        value: f64,
        reason: String,
    },
    /// The mesh is malformed (bad connectivity, unknown set, degenerate element...).
    #[error("mesh: {0}")]
    InvalidMesh(String),
    /// The model definition is inconsistent (unknown set, conflicting constraints...).
    #[error("model: {0}")]
    InvalidModel(String),
    /// An input file could not be read or parsed.
    #[error("input file `{file}`: {message}")]
    Input { file: String, message: String },
    /// An element turned inside out (det F <= 0) during the solution.
    #[error("element {element} of block `{block}` inverted (det F = {det:.3e}) at t = {time:.6e}")]
    ElementInverted {
        block: String,
        element: usize,
        det: f64,
        time: f64,
    },
    /// Newton did not converge and the increment could not be cut back further.
    #[error(
        "no convergence: increment {increment} (t = {time:.6e}, dt = {dt:.3e}) after {iterations} iterations, residual {residual:.3e} (tolerance {tolerance:.3e}); {reason}"
    )]
    NonConvergence {
        increment: usize,
        time: f64,
        dt: f64,
        iterations: usize,
        residual: f64,
        tolerance: f64,
        reason: String,
    },
    /// The sparse factorization failed (singular or indefinite matrix).
    #[error("linear solver: {0}")]
    LinearSolver(String),
    /// The sparse factorization needs more memory than is available: a smaller increment
    /// cannot help, so the solvers stop at once instead of cutting back.
    #[error("out of memory: {0}")]
    OutOfMemory(String),
    /// The eigen-solver did not converge.
    #[error("eigen-solver: {0}")]
    Eigen(String),
    /// I/O error while writing output.
    #[error("i/o error on `{path}`: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// Result alias of the engine.
pub type Result<T> = std::result::Result<T, FeError>;

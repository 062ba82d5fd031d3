//! `fe_engine`: an implicit finite element engine (total Lagrangian, large deformation) with its
//! verification suite. It knows nothing of tires; `fe_tire` builds the tire and soil models on it.
//! See `ENGINE.md` for the formulations, the solvers and the verification table.
//!
//! - [`mesh`]: nodes, element blocks, sets, surfaces, builders, TOML mesh files;
//! - [`material`]: Mooney–Rivlin, linear elastic, J2, Drucker–Prager, Mohr–Coulomb and modified
//!   Cam-clay plasticity, layered orthotropic membranes;
//! - [`element`]: Hex8 / axisymmetric Quad4 (standard or mean-dilatation F-bar), membranes,
//!   follower pressure, mass matrices;
//! - [`contact`]: penalty node-to-surface (plane, drum) and node-to-segment contact, friction,
//!   steady-state transport of the friction history for steady rolling;
//! - [`model`]: the model definition (sections, boundary conditions, rigid bodies, loads, contact);
//! - [`simulation`]: DOF map, state, sparsity pattern, and (`simulation::assembly`) the
//!   parallel assembly of residual and tangent;
//! - [`sparse`]: faer sparse Cholesky and LU, GMRES; `linsolve` (crate-internal): the linear
//!   solvers' policy between them and the nonlinear solvers (Cholesky or LU, reuse of an
//!   earlier LU as GMRES preconditioner, the contact's rank-one terms by Woodbury);
//! - [`solver`]: static Newton with line search and cutback; [`dynamics`]: HHT-α;
//!   [`eigen`]: shift-invert Lanczos; [`output`]: VTK `.vtu`; [`input`]: TOML materials;
//! - [`verify`]: the verification suite; [`bench`](mod@bench): Newton-iteration benchmark;
//!   [`concurrent`]: long independent cases each on its own thread; [`fingerprint`]: a hash of
//!   the engine's numerical behaviour; [`log`]: the one log of the engine and the tests on it.

pub mod bench;
pub mod concurrent;
pub mod contact;
pub mod dynamics;
pub mod eigen;
pub mod element;
pub mod error;
pub mod fingerprint;
pub mod input;
pub(crate) mod linsolve;
pub mod log;
pub mod material;
pub mod mesh;
pub mod model;
pub mod output;
pub mod simulation;
pub mod solver;
pub mod sparse;
pub mod verify;

pub use dynamics::DynamicStep;
pub use eigen::{EigenOptions, Modes};
pub use error::{FeError, Result};
pub use model::Model;
pub use simulation::{Checkpoint, MassKind, NonsymmetricSolve, Simulation, SolverOptions, State};
pub use solver::{IncrementReport, StaticStep};

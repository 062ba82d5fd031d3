//! `fea_offline`: an implicit finite element engine (total Lagrangian, large deformation) with
//! its verification suite, the FE truck tire and soils, the thesis's virtual tests on them, and
//! the table pipeline (`regenerate`, `report`).
//!
//! Module split (see `ENGINE.md`, `TIRE.md`, `SOIL.md`):
//! - [`tire`]: the tire description file, axisymmetric section and inflation, the revolved 3D
//!   model, calibration, the virtual tests on rigid surfaces;
//! - [`soil`]: soil files, Bekker curves, the plate and tire-on-soil tests;
//! - [`pipeline`]: `regenerate` (tests in parallel → identification → tables) and `report`;
//! - [`mesh`]: nodes, element blocks, sets, surfaces, builders, TOML mesh files;
//! - [`material`]: Mooney–Rivlin, linear elastic, J2 and Drucker–Prager plasticity,
//!   layered orthotropic membranes;
//! - [`element`]: Hex8 / axisymmetric Quad4 (standard or mean-dilatation F-bar), membranes,
//!   follower pressure, mass matrices;
//! - [`contact`]: penalty node-to-surface (plane, drum) and node-to-segment, friction;
//! - [`model`]: the model definition (sections, BCs, rigid bodies, loads, contact);
//! - [`simulation`]: DOF map and parallel assembly; [`sparse`]: faer sparse Cholesky;
//! - [`solver`]: static Newton with line search and cutback; [`dynamics`]: HHT-α;
//!   [`eigen`]: shift-invert Lanczos; [`output`]: VTK `.vtu`; [`input`]: TOML materials;
//!   [`verify`]: the verification suite; [`bench`]: Newton-iteration benchmark.

// Numerical kernels index several arrays with the same loop variable, and negated float
// comparisons (`!(x > 0.0)`) are used on purpose so that NaN is rejected.
#![allow(
    clippy::needless_range_loop,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::too_many_arguments
)]

pub mod bench;
pub mod concurrent;
pub mod contact;
pub mod dynamics;
pub mod eigen;
pub mod element;
pub mod error;
pub mod input;
pub mod material;
pub mod mesh;
pub mod model;
pub mod output;
pub mod pipeline;
pub mod simulation;
pub mod soil;
pub mod solver;
pub mod sparse;
pub mod tire;
pub mod verify;

pub use dynamics::DynamicStep;
pub use eigen::{EigenOptions, Modes};
pub use error::{FeError, Result};
pub use model::Model;
pub use simulation::{Checkpoint, MassKind, NonsymmetricSolve, Simulation, SolverOptions, State};
pub use solver::{IncrementReport, StaticStep};

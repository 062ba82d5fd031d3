//! # ring_model
//!
//! The off-road rigid ring tire model for truck tires after J. Slade's 2009 Penn State MS thesis:
//! the Zegelaar–Pacejka in-plane rigid ring, Maurice's out-of-plane extension and the thesis's
//! soil springs, with saturating slip characteristics (Magic-Formula-type on rigid road,
//! Janosi–Hanamoto on soil) and an optional plastic Bekker soil.
//!
//! - [`params`]: the one parameter table (every parameter defined once);
//!   [`paramfile`]: TOML parameter sets, validation, built-in sets, interpolation over load.
//! - [`model`]: the equations ([`model::TireModel::rates`]); [`integrate`]: fixed-step RK4 with
//!   sub-steps; [`equilibrium`]: steady states to start runs from.
//! - [`host`]: what a host (the FMU, a vehicle model) drives: global-frame kinematics in,
//!   wheel-centre forces and moments out.
//! - [`identify`]: the thesis's identification formulas (corrected) and time-history tools,
//!   shared with the FE pipeline; [`rig`] and [`virtual_tests`]: the thesis's virtual tests run
//!   on the model (used by `ringsim`); [`fit`]: fitting a set's parameters to target results.
//!   These four need the cargo feature `rigs` (on by default; a host such as the FMU turns it
//!   off with `default-features = false` and builds without FFT, linear algebra or random roads).
//! - [`deformable`]: a terrain of cells that remembers (Bekker–Wong plastic sinkage with
//!   unloading, Mohr–Coulomb / Janosi–Hanamoto shear, compaction resistance), pressed by each
//!   wheel's contact patch and shared by a vehicle's wheels; soils in [`deformable::library`].
//!
//! SI units and ISO 8855 axes throughout (x forward, y left, z up).

pub mod curves;
pub mod deformable;
pub mod equilibrium;
#[cfg(feature = "rigs")]
pub mod fit;
pub mod host;
#[cfg(feature = "rigs")]
pub mod identify;
pub mod integrate;
pub mod model;
pub mod on_terrain;
pub mod paramfile;
pub mod params;
#[cfg(feature = "rigs")]
pub mod rig;
pub mod slip;
pub mod terrain;
pub mod units;
#[cfg(feature = "rigs")]
pub mod virtual_tests;

pub use model::{
    BeltLoads, BeltState, Constraints, ModelError, ModelOptions, Resistance, RimState, TireModel, TireOutput,
};
pub use paramfile::{ParamError, ParamSet, Resolved};

//! The tire on soil: the FE tire (`crate::tire`) on a soil block (`crate::soil`) and the
//! thesis's virtual tests there (Slade 2009, §4; `SOIL.md`).
//!
//! - [`rig`]: the tire-on-soil rig (rim rigid body on springs from driven nodes,
//!   node-to-segment contact);
//! - [`sinkage`]: load–sinkage → `ksoil`, `ktot_soil` ([`load_sinkage`]);
//! - [`lateral`]: spindle lateral test and release → `kl_tot_soil`, `cl_soil`
//!   ([`spindle_lateral_soil`]);
//! - [`traction`]: quasi-static rolling over a soil strip → `kk_soil`, `a_soil`, `rr_soil`,
//!   `fr_soil` ([`traction_soil`]) and `kf_soil`, `km_soil` ([`steering_soil`]);
//! - [`resistance`]: motion resistance at 1.5 bar, 6 kN (Bekker compaction with the FE soil)
//!   → `motion_resistance`, `motion_resistance_coefficient` ([`motion_resistance`]);
//! - [`soil_test`]: the soil tests by name ([`SoilTest`]) and their dispatcher ([`run_test`]).
//!
//! Every test: `fn(tire: &FeTire, soil: &Soil, model: SoilModel, opts: &TestOptions) ->
//! Result<VirtualTestResult>` (load–sinkage also takes the tire's kbz, kvr); errors read
//! `"<test> (<stage>): <cause>"`. Procedures, figures and limits: `fe_tire/SOIL.md`.

pub mod lateral;
pub mod resistance;
pub mod rig;
pub mod sinkage;
pub mod soil_test;
pub mod traction;

pub use crate::soil::{SOIL_NAMES, Soil, SoilModel, load, soils_dir};
pub use crate::vtest::{RunStats, VirtualTestResult};
pub use lateral::spindle_lateral_soil;
pub use resistance::motion_resistance;
pub use sinkage::load_sinkage;
pub use soil_test::{SoilRole, SoilTest, run_test, spec_by_name};
pub use traction::{steering_soil, traction_soil};

/// The solver of non-symmetric tangents the rolling tests on soil (traction, steering) take when
/// none is chosen (`TestOptions::nonsymmetric` `None`, no `regenerate --nonsymmetric`;
/// `traction::rolling_solver`, named in the tests' solver text): a
/// factorization at every solve; the static soil tests reuse the LU. Why: in rolling the reuse
/// gains nothing (the tangent changes too much between iterations: an iteration costs one
/// factorization either way, SOIL.md "Where a roll's iterations go"), and its increment path
/// stalled the steering test's −1° roll at 18.911 kN at 0.180 m, short of the 0.192 m a result
/// needs, where this solver's path rolls the whole plan. The committed rolling results were
/// made with it (or before the reuse existed).
pub const ROLLING_NONSYMMETRIC: fe_engine::NonsymmetricSolve = fe_engine::NonsymmetricSolve::LuEverySolve;

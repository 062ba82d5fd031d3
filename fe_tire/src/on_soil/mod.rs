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
//!   → `motion_resistance`, `motion_resistance_coefficient` ([`motion_resistance`]).
//!
//! Every test: `fn(tire: &FeTire, soil: &Soil, model: SoilModel, opts: &TestOptions) ->
//! Result<VirtualTestResult>` (load–sinkage also takes the tire's kbz, kvr); errors read
//! `"<test> (<stage>): <cause>"`. Procedures, figures and limits: `fe_tire/SOIL.md`.

pub mod lateral;
pub mod resistance;
pub mod rig;
pub mod sinkage;
pub mod traction;

pub use crate::soil::{SOIL_NAMES, Soil, SoilModel, load, soils_dir};
pub use crate::vtest::{RunStats, VirtualTestResult};
pub use lateral::spindle_lateral_soil;
pub use resistance::motion_resistance;
pub use sinkage::load_sinkage;
pub use traction::{steering_soil, traction_soil};

/// The soil tests by name, as `fea_offline test --surface SOIL` and `regenerate` call them.
pub const TESTS: [&str; 6] = [
    "plate",
    "load-sinkage",
    "spindle-lateral-soil",
    "traction-soil",
    "steering-soil",
    "motion-resistance",
];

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

/// Runs one soil test by name ([`TESTS`]) on `soil` with `model`. The load–sinkage test's
/// `ktot_soil` combines ksoil with the corrected set's kbz and kvr
/// ([`sinkage::TireVertical::corrected_set`]; `regenerate` recomputes it from the FE tire's
/// own); the plate needs no tire and runs the survey's 15 cm plate
/// ([`crate::soil::plate::plate_survey`]); the motion resistance runs at its own 1.5 bar and 6 kN.
pub fn run_test(
    name: &str,
    tire: &crate::tire::FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &crate::tire::TestOptions,
) -> fe_engine::error::Result<VirtualTestResult> {
    use crate::tire::Fidelity;
    match name {
        "plate" => {
            let base = match opts.fidelity {
                Fidelity::Quick => crate::soil::plate::PlateOptions::quick(),
                Fidelity::Full => crate::soil::plate::PlateOptions::full(),
            };
            let base = crate::soil::plate::PlateOptions {
                out_dir: opts.out_dir.clone(),
                at_rest: opts.soil_rig.at_rest,
                ..base
            };
            crate::soil::plate::plate_survey(soil, model, base, opts.fidelity.name())
        }
        "load-sinkage" => load_sinkage(tire, soil, model, opts, sinkage::TireVertical::corrected_set()),
        "spindle-lateral-soil" => spindle_lateral_soil(tire, soil, model, opts),
        "traction-soil" => traction_soil(tire, soil, model, opts),
        "steering-soil" => steering_soil(tire, soil, model, opts),
        "motion-resistance" => motion_resistance(tire, soil, model, opts),
        _ => Err(fe_engine::error::FeError::InvalidModel(format!(
            "unknown soil test `{name}` (known: {}, all)",
            TESTS.join(", ")
        ))),
    }
}

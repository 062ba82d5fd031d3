//! `fe_tire`: the FE truck tire and soils built on `fe_engine`, and the thesis's virtual tests on
//! them. Layers, each using only those above it in this list:
//!
//! - [`vtest`]: what every virtual test returns and takes (results, curves, options, checkpoints,
//!   progress, timing, VTK output);
//! - [`tire`]: the tire description file, the axisymmetric section and inflation, the revolved
//!   3D model, calibration to ktot, the virtual tests on rigid surfaces (`TIRE.md`);
//! - [`soil`]: soil files and materials, Bekker curves and fits, the soil block, the plate test
//!   (`SOIL.md`);
//! - [`on_soil`]: the tire on soil: the rig, load–sinkage, spindle lateral, traction, steering and
//!   motion-resistance tests, and the dispatcher of the soil tests by name.
//!
//! `tire` and `soil` do not use each other.

pub mod on_soil;
pub mod soil;
pub mod tire;
pub mod vtest;

/// The workspace's root (the parent of this crate's directory): the data the FE application
/// ships (`fea_offline/tires`, `fea_offline/soils`) lives there, and paths under it are named
/// relative to it in provenance.
pub fn workspace_dir() -> std::path::PathBuf {
    let crate_dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    crate_dir.parent().map(std::path::PathBuf::from).unwrap_or(crate_dir)
}

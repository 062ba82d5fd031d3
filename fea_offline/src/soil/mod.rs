//! Soils and the tire-on-soil virtual tests (issue 5; digest §2 and §4; `SOIL.md`).
//!
//! - [`file`]: soil files (`fea_offline/soils/*.toml`): the thesis's elastic–perfectly plastic
//!   J2 solid (Table 3.1) and a Drucker–Prager alternative;
//! - [`bekker`]: Bekker's pressure–sinkage law, Wong's terrains, the fit of n, kc, kφ;
//! - [`plate`]: the 15 cm plate pressure–sinkage test (axisymmetric);
//! - [`result`]: what a soil test returns.

pub mod bekker;
pub mod block;
pub mod file;
pub mod plate;
pub mod result;
pub mod rig;
pub mod sinkage;

pub use file::{SOIL_NAMES, Soil, SoilModel, load, soils_dir};
pub use result::{RunStats, VirtualTestResult};

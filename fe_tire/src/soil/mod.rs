//! Soils: the soil files (`fea_offline/soils/*.toml`) and their materials (the thesis's
//! elastic–perfectly plastic J2 solid of Table 3.1, Drucker–Prager and Mohr–Coulomb with Wong's
//! c and φ, modified Cam-clay with compression data), Bekker's pressure–sinkage law and its fit,
//! the soil block, and the 15 cm plate pressure–sinkage test (axisymmetric). No tire here: the
//! tire on soil is [`crate::on_soil`].
//!
//! - [`file`](mod@file): soil files and the material of each soil model;
//! - [`bekker`]: Bekker's pressure–sinkage law, Wong's terrains, the fit of n, kc, kφ;
//! - [`block`]: the soil block mesh, its support and gravity;
//! - [`plate`]: the plate test.

pub mod bekker;
pub mod block;
pub mod file;
pub mod plate;

pub use file::{SOIL_NAMES, Soil, SoilModel, load, soils_dir};

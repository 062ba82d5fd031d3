//! Package the tire-set FMU: `package_tire_set [OUT.fmu]`, default
//! `<target>/fmu/RigidRingTireSet.fmu`.
//!
//! Build first (`cargo build --release -p tire_set_fmu`), or let cargo do both:
//! `cargo run --release -p tire_set_fmu --bin package_tire_set`. The shared library is taken from
//! the same target folder as this executable.

fn main() {
    fmi2_shell::package::package_main(env!("CARGO_PKG_NAME"), "RigidRingTireSet.fmu", tire_set_fmu::package);
}

//! Package the tire-set FMU for FMI 3.0: `package_tire_set3 [OUT.fmu]`, default
//! `<target>/fmu/RigidRingTireSet3.fmu`.
//!
//! Build first (`cargo build --release -p tire_set_fmu`); the shared library is the 2.0 FMU's
//! (it exports both standards' functions), taken from the same target folder as this
//! executable.

fn main() {
    fmi2_shell::package::package_main(env!("CARGO_PKG_NAME"), "RigidRingTireSet3.fmu", tire_set_fmu::package3);
}

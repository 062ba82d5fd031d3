//! Package the tire FMU for FMI 3.0: `package3 [OUT.fmu]`, default
//! `<target>/fmu/RigidRingTire3.fmu`.
//!
//! Build first (`cargo build --release -p ring_fmu`); the shared library is the 2.0 FMU's
//! (it exports both standards' functions), taken from the same target folder as this
//! executable.

fn main() {
    fmi2_shell::package::package_main(env!("CARGO_PKG_NAME"), "RigidRingTire3.fmu", ring_fmu::package3);
}

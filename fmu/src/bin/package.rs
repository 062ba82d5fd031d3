//! Package the tire FMU: `package [OUT.fmu]`, default `<target>/fmu/RigidRingTire.fmu`.
//!
//! Build first (`cargo build --release -p ring_fmu`), or let cargo do both:
//! `cargo run --release -p ring_fmu --bin package`. The shared library is taken from the same
//! target folder as this executable.

fn main() {
    fmi2_shell::package::package_main(env!("CARGO_PKG_NAME"), "RigidRingTire.fmu", ring_fmu::package);
}

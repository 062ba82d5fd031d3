//! Package the tire FMU: `package [OUT.fmu]`, default `<target>/fmu/RigidRingTire.fmu`.
//!
//! Build first (`cargo build --release -p ring_fmu`), or let cargo do both:
//! `cargo run --release -p ring_fmu --bin package`. The shared library is taken from the same
//! target folder as this executable.

fn main() {
    let so_name = ring_fmu::cdylib_name();
    let Some(so) = fmi2_shell::package::find_artifact(&so_name) else {
        eprintln!("error: {so_name} not found next to this executable; build with `cargo build --release -p ring_fmu`");
        std::process::exit(1);
    };
    let out = std::env::args_os()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            fmi2_shell::package::target_dir()
                .unwrap_or_else(|| "target".into())
                .join("fmu")
                .join("RigidRingTire.fmu")
        });
    match ring_fmu::package(&out, &so) {
        Ok(()) => println!("{}", out.display()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}

//! Package `PassThrough.fmu`: `package_passthrough [OUT.fmu]` (default `<target>/fmu/PassThrough.fmu`).

fn main() {
    let so_name = fmi2_shell::package::cdylib_file_name("passthrough_fmu");
    let Some(so) = fmi2_shell::package::find_artifact(&so_name) else {
        eprintln!(
            "error: {so_name} not found next to this executable; build with `cargo build --release -p passthrough_fmu`"
        );
        std::process::exit(1);
    };
    let out = std::env::args_os()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            fmi2_shell::package::target_dir()
                .unwrap_or_else(|| "target".into())
                .join("fmu")
                .join("PassThrough.fmu")
        });
    match fmi2_shell::package::write_fmu::<passthrough_fmu::PassThrough>(&out, &so, &[]) {
        Ok(()) => println!("{}", out.display()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}

//! Package `PassThrough.fmu`: `package_passthrough [OUT.fmu]` (default `<target>/fmu/PassThrough.fmu`).

fn main() {
    fmi2_shell::package::package_main("passthrough_fmu", "PassThrough.fmu", |out, so| {
        fmi2_shell::package::write_fmu::<passthrough_fmu::PassThrough>(out, so, &[])
    });
}

//! # fmi3_shell
//!
//! A hand-written FMI 3.0 co-simulation layer beside [`fmi2_shell`], for the same
//! [`fmi2_shell::Model`]: a model exports both standards from one binary (the function names
//! differ, `fmi2…` and `fmi3…`), the same variable values, the same model state.
//!
//! What is FMI 3.0's own: the functions of the common and co-simulation interface
//! ([`export_fmi3!`], each unsupported one answering `fmi3Error` with its reason logged), the
//! 3.0 state machine with a mask per function ([`instance`]), the variable table seen as 3.0
//! variables ([`vars`]: runs of scalars `p.x, p.y, p.z` or `p.e0 … p.e3` become one `Float64`
//! array `p`, and the independent variable `time` is added), and `modelDescription.xml` 3.0
//! ([`xml`]). Logging (with FMI 3.0's plain-text callback), the variable values, the FMU state's
//! serialization of values and model, URIs and packaging are `fmi2_shell`'s.

pub mod api;
pub mod export;
pub mod ffi;
pub mod instance;
pub mod vars;
pub mod xml;

/// The FMI 3.0 platform tuple of this build (`binaries/<tuple>/` in the archive).
pub fn platform_tuple() -> &'static str {
    if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        "x86_64-linux"
    } else if cfg!(all(target_arch = "aarch64", target_os = "linux")) {
        "aarch64-linux"
    } else if cfg!(all(target_arch = "x86_64", target_os = "windows")) {
        "x86_64-windows"
    } else if cfg!(all(target_arch = "aarch64", target_os = "macos")) {
        "aarch64-darwin"
    } else if cfg!(all(target_arch = "x86_64", target_os = "macos")) {
        "x86_64-darwin"
    } else {
        "unknown"
    }
}

/// Write `<out>` as an FMI 3.0 FMU of model `M` from the shared library `so` and resource files
/// (path inside `resources/`, contents).
pub fn write_fmu<M: fmi2_shell::Model>(
    out: &std::path::Path,
    so: &std::path::Path,
    resources: &[(String, Vec<u8>)],
) -> Result<(), String> {
    let description = xml::model_description::<M>(&fmi2_shell::xml::generation_time());
    fmi2_shell::package::write_archive(
        out,
        so,
        &description,
        platform_tuple(),
        M::info().model_identifier,
        resources,
    )
}

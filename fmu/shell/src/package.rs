//! Packaging: the `.fmu` zip (`modelDescription.xml`, `binaries/linux64/<id>.so`, `resources/`).

use crate::model::Model;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The FMI platform folder of this build.
pub fn platform() -> &'static str {
    if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
        "linux64"
    } else if cfg!(all(target_os = "windows", target_pointer_width = "64")) {
        "win64"
    } else if cfg!(target_os = "macos") {
        "darwin64"
    } else {
        "linux32"
    }
}

/// The shared-library file name cargo gives the cdylib of crate `crate_name`.
pub fn cdylib_file_name(crate_name: &str) -> String {
    format!(
        "{}{}{}",
        std::env::consts::DLL_PREFIX,
        crate_name.replace('-', "_"),
        std::env::consts::DLL_SUFFIX
    )
}

/// Find a build artifact next to the running executable (`target/<profile>/` for a binary,
/// its parent for a test in `target/<profile>/deps/`).
pub fn find_artifact(file_name: &str) -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let mut dir = exe.parent()?.to_path_buf();
    for _ in 0..2 {
        let p = dir.join(file_name);
        if p.is_file() {
            return Some(p);
        }
        dir = dir.parent()?.to_path_buf();
    }
    None
}

/// The cargo target folder of the running executable (`target/` above `target/<profile>/`).
pub fn target_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let mut dir = exe.parent()?;
    if dir.file_name().is_some_and(|n| n == "deps") {
        dir = dir.parent()?;
    }
    Some(dir.parent()?.to_path_buf())
}

/// Write `<out>` as an FMI 2.0 FMU of model `M` from the shared library `so` and resource files
/// (path inside `resources/`, contents).
pub fn write_fmu<M: Model>(out: &Path, so: &Path, resources: &[(String, Vec<u8>)]) -> Result<(), String> {
    let description = crate::xml::model_description::<M>(&crate::xml::generation_time());
    write_archive(out, so, &description, platform(), M::info().model_identifier, resources)
}

/// Write the `.fmu` zip `<out>`: `modelDescription.xml` (`description`),
/// `binaries/<binary_dir>/<identifier><DLL suffix>` (the shared library `so`) and `resources/`.
pub fn write_archive(
    out: &Path,
    so: &Path,
    description: &str,
    binary_dir: &str,
    identifier: &str,
    resources: &[(String, Vec<u8>)],
) -> Result<(), String> {
    let binary = std::fs::read(so).map_err(|e| format!("{}: cannot read the FMU binary: {e}", so.display()))?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let file = std::fs::File::create(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let add = |zip: &mut zip::ZipWriter<std::fs::File>, name: &str, data: &[u8], mode: u32| -> Result<(), String> {
        zip.start_file(name, opts.unix_permissions(mode))
            .map_err(|e| format!("{name}: {e}"))?;
        zip.write_all(data).map_err(|e| format!("{name}: {e}"))
    };
    add(&mut zip, "modelDescription.xml", description.as_bytes(), 0o644)?;
    let so_name = format!("binaries/{binary_dir}/{identifier}{}", std::env::consts::DLL_SUFFIX);
    add(&mut zip, &so_name, &binary, 0o755)?;
    zip.add_directory("resources/", opts).map_err(|e| e.to_string())?;
    for (name, data) in resources {
        add(&mut zip, &format!("resources/{name}"), data, 0o644)?;
    }
    zip.finish().map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(())
}

/// The `main` of a packaging binary: `<bin> [OUT.fmu]` (default `<target>/fmu/<fmu_name>`)
/// packages the cdylib of crate `crate_name` found next to the running executable with
/// `package`; prints the FMU's path, or the error and exits with status 1.
pub fn package_main(crate_name: &str, fmu_name: &str, package: impl Fn(&Path, &Path) -> Result<(), String>) {
    let so_name = cdylib_file_name(crate_name);
    let Some(so) = find_artifact(&so_name) else {
        eprintln!(
            "error: {so_name} not found next to this executable; build with `cargo build --release -p {crate_name}`"
        );
        std::process::exit(1);
    };
    let out = std::env::args_os().nth(1).map(PathBuf::from).unwrap_or_else(|| {
        target_dir()
            .unwrap_or_else(|| "target".into())
            .join("fmu")
            .join(fmu_name)
    });
    match package(&out, &so) {
        Ok(()) => println!("{}", out.display()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}

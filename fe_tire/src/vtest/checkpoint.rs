//! Checkpoints of the rolling tests on soil, on disk, so that a run killed mid-test (a job's
//! time limit, a reboot) continues where it was: the pressed rig, and each roll after every
//! converged increment of its plan (`traction::press_rig`, `traction::advance`).
//!
//! A file holds a [`fe_engine::Checkpoint`] (the state and everything that carries history: the
//! soil's plastic strains, the contact states), the model's [`fe_engine::model::Loading`] (the
//! driven nodes' tables, the springs, the torque) and what the test has recorded so far. The
//! rig itself is not stored: it is built again the same way (mesh, sections, contact) and the
//! file's state put into it, so a file is tied to the build by its *fingerprint*: the code's
//! commit, the tire and soil files' content fingerprints, the test's options and the rig's size. A file
//! whose fingerprint differs is of another run: it is left alone and the test starts over.
//!
//! Resumed, a roll continues exactly as it would have (every increment of the plan starts
//! from its converged state and the plan's step) with one exception: the reused LU of the
//! default non-symmetric solver (`NonsymmetricSolve::Lu`) is not stored, so the first solve
//! after the resume factorizes and the path then differs within the solver's tolerance (with
//! `lu-every-solve` it is the same to the bit, `tests/engine.rs`).
//!
//! Format: [`postcard`] (binary, every `f64` exact, NaN included) of a `Header` and then the
//! payload; written to a temporary file and renamed, so a file is whole or absent.

use fe_engine::error::{FeError, Result};
use serde::{Serialize, de::DeserializeOwned};
use std::path::{Path, PathBuf};

/// The format's name and version (the header's first field).
const FORMAT: &str = "fea_offline rolling checkpoint 1";

/// Where the rolling tests keep their checkpoints and where they look for earlier ones
/// (`TestOptions::checkpoints`; `regenerate` sets `<results>/checkpoints` and the reused
/// runs' directories).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Checkpoints {
    /// Directory the test writes its files to.
    pub write: PathBuf,
    /// Directories of earlier runs, searched after `write`.
    pub read: Vec<PathBuf>,
    /// What the files must have been written by besides the test's own options: the commit,
    /// the tire and soil files' content fingerprints (`regenerate` builds it).
    pub tag: String,
}

/// A file's header: checked before the payload is read.
#[derive(serde::Serialize, serde::Deserialize)]
struct Header {
    format: String,
    fingerprint: String,
}

/// A checkpoint file's name for the test stage `key` (ASCII letters, digits, `-`, `.`, `+`
/// kept, the rest `_`).
pub fn file_name(key: &str) -> String {
    let s: String = key
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '.' | '+') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{s}.ckpt")
}

/// The prefix of every checkpoint file of one test on one surface at one load (the files
/// `regenerate` removes once the test's result is kept).
pub fn test_prefix(test: &str, surface: &str, load: f64) -> String {
    file_name(&format!("{test}_{surface}_{load:.0}N_"))
        .trim_end_matches(".ckpt")
        .to_string()
}

impl Checkpoints {
    /// The tag of a run (`Checkpoints::tag`): the code's commit, the tire file's content fingerprint, the
    /// inflation pressure (Pa) and the soil file's content fingerprint, one text for `regenerate` and
    /// `fea_offline test --checkpoints`.
    pub fn run_tag(commit: &str, tire_fingerprint: &str, pressure: f64, soil_fingerprint: &str) -> String {
        format!("commit {commit}; tire {tire_fingerprint}; pressure {pressure} Pa; soil {soil_fingerprint}")
    }

    /// Writes `payload` for stage `key` with `fingerprint` (whole or not at all:
    /// `outfiles::write_atomic`).
    pub fn save<T: Serialize>(&self, key: &str, fingerprint: &str, payload: &T) -> Result<PathBuf> {
        let io = |p: &Path, e: std::io::Error| FeError::InvalidModel(format!("checkpoint {}: {e}", p.display()));
        std::fs::create_dir_all(&self.write).map_err(|e| io(&self.write, e))?;
        let path = self.write.join(file_name(key));
        let header = Header {
            format: FORMAT.into(),
            fingerprint: fingerprint.into(),
        };
        let mut bytes = postcard::to_stdvec(&header)
            .map_err(|e| FeError::InvalidModel(format!("checkpoint {}: {e}", path.display())))?;
        bytes.extend(
            postcard::to_stdvec(payload)
                .map_err(|e| FeError::InvalidModel(format!("checkpoint {}: {e}", path.display())))?,
        );
        outfiles::write_atomic(&path, &bytes).map_err(|e| FeError::InvalidModel(format!("checkpoint {e}")))?;
        Ok(path)
    }

    /// The payload of stage `key` written with `fingerprint`, from `write` or else the first
    /// of `read` that has the file. `Ok(None)` if no directory has it or the files there are
    /// of other runs (`skipped` gets one line per such file); an error if a file of this run
    /// cannot be read whole.
    pub fn load<T: DeserializeOwned>(
        &self,
        key: &str,
        fingerprint: &str,
        skipped: &mut Vec<String>,
    ) -> Result<Option<(T, PathBuf)>> {
        let name = file_name(key);
        for dir in std::iter::once(&self.write).chain(&self.read) {
            let path = dir.join(&name);
            let bytes = match std::fs::read(&path) {
                Ok(b) => b,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                Err(e) => return Err(FeError::InvalidModel(format!("checkpoint {}: {e}", path.display()))),
            };
            let Ok((header, rest)) = postcard::take_from_bytes::<Header>(&bytes) else {
                skipped.push(format!("{}: not a checkpoint file", path.display()));
                continue;
            };
            if header.format != FORMAT {
                skipped.push(format!(
                    "{}: format `{}`, this build reads `{FORMAT}`",
                    path.display(),
                    header.format
                ));
                continue;
            }
            if header.fingerprint != fingerprint {
                skipped.push(format!(
                    "{}: written by another run ({})",
                    path.display(),
                    header.fingerprint
                ));
                continue;
            }
            let payload = postcard::from_bytes::<T>(rest).map_err(|e| {
                FeError::InvalidModel(format!(
                    "checkpoint {}: the header matches this run but the state does not read ({e})",
                    path.display()
                ))
            })?;
            return Ok(Some((payload, path)));
        }
        Ok(None)
    }
}

/// Removes the checkpoint files in `dir` whose names start with `prefix` (`test_prefix`);
/// the number removed.
pub fn remove(dir: &Path, prefix: &str) -> std::io::Result<usize> {
    let mut n = 0;
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    for e in entries {
        let e = e?;
        let name = e.file_name();
        let name = name.to_string_lossy();
        // a checkpoint, or the temporary of one that a killed run left (`.<name>.tmp<pid>-<n>`)
        let temporary = name.starts_with(&format!(".{prefix}")) && name.contains(".ckpt.tmp");
        if (name.starts_with(prefix) && name.ends_with(".ckpt")) || temporary {
            std::fs::remove_file(e.path())?;
            n += 1;
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dirs(name: &str) -> (PathBuf, Checkpoints) {
        let root = std::env::temp_dir().join(format!("fea_ckpt_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let c = Checkpoints {
            write: root.join("new"),
            read: vec![root.join("old")],
            tag: String::new(),
        };
        (root, c)
    }

    /// A payload comes back to the bit (NaN and the smallest subnormal included) from the
    /// directory written to or an earlier run's; a file of another run is skipped and named.
    #[test]
    fn payloads_round_trip_and_other_runs_are_skipped() {
        let (root, c) = dirs("roundtrip");
        let v: Vec<f64> = vec![0.1, -0.0, f64::NAN, f64::MIN_POSITIVE / 2.0, 1e300, 1.0 / 3.0];
        let old = Checkpoints {
            write: root.join("old"),
            ..c.clone()
        };
        old.save("steering-soil_dense_sand_18911N_full_alpha-1deg_pressed", "run A", &v)
            .unwrap();
        let mut skipped = Vec::new();
        let (back, path) = c
            .load::<Vec<f64>>(
                "steering-soil_dense_sand_18911N_full_alpha-1deg_pressed",
                "run A",
                &mut skipped,
            )
            .unwrap()
            .unwrap();
        assert!(path.starts_with(root.join("old")), "{path:?}");
        assert_eq!(
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            v.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert!(skipped.is_empty());
        // the same stage of another run: skipped, named
        assert!(
            c.load::<Vec<f64>>(
                "steering-soil_dense_sand_18911N_full_alpha-1deg_pressed",
                "run B",
                &mut skipped
            )
            .unwrap()
            .is_none()
        );
        assert_eq!(skipped.len(), 1, "{skipped:?}");
        assert!(skipped[0].contains("another run (run A)"), "{skipped:?}");
        // a file of this run that does not read whole is an error naming it
        let name = c.write.join(file_name("k"));
        c.save("k", "run A", &v).unwrap();
        let bytes = std::fs::read(&name).unwrap();
        std::fs::write(&name, &bytes[..bytes.len() - 9]).unwrap();
        let e = c.load::<Vec<f64>>("k", "run A", &mut skipped).unwrap_err().to_string();
        assert!(
            e.contains(&name.display().to_string()) && e.contains("does not read"),
            "{e}"
        );
        // removal by the test's prefix
        c.save("steering-soil_dense_sand_18911N_x", "run A", &v).unwrap();
        c.save("traction-soil_dense_sand_18911N_x", "run A", &v).unwrap();
        assert_eq!(
            remove(&c.write, &test_prefix("steering-soil", "dense_sand", 18_911.0)).unwrap(),
            1
        );
        assert!(c.write.join(file_name("traction-soil_dense_sand_18911N_x")).exists());
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn file_names_are_plain_ascii() {
        assert_eq!(
            file_name("steering-soil, α -1°_x 1.5"),
            "steering-soil____-1__x_1.5.ckpt"
        );
        assert_eq!(
            test_prefix("steering-soil", "dense_sand", 18_911.0),
            "steering-soil_dense_sand_18911N_"
        );
    }
}

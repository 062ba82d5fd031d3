//! Whole-or-nothing file writes.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A file that could not be written; its text names the path (`<path>: cannot write: <why>`).
#[derive(Debug)]
pub struct WriteError {
    path: PathBuf,
    what: &'static str,
    source: Option<std::io::Error>,
}

impl WriteError {
    /// The path that could not be written (or its directory, if that could not be created).
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.source {
            Some(e) => write!(f, "{}: {}: {e}", self.path.display(), self.what),
            None => write!(f, "{}: {}", self.path.display(), self.what),
        }
    }
}

impl std::error::Error for WriteError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source.as_ref().map(|e| e as _)
    }
}

/// For the callers whose errors are text.
impl From<WriteError> for String {
    fn from(e: WriteError) -> String {
        e.to_string()
    }
}

/// Temporary files of this process, numbered so that two threads never share one.
static TEMPORARIES: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` whole or not at all: into a temporary file in the same directory
/// (`.<name>.tmp<process>-<n>`, removed if the write fails), then renamed onto `path`. The
/// directory is created if missing.
pub fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), WriteError> {
    let error = |path: &Path, what: &'static str, e: Option<std::io::Error>| WriteError {
        path: path.to_path_buf(),
        what,
        source: e,
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| error(dir, "cannot create", Some(e)))?;
    let name = path.file_name().ok_or_else(|| error(path, "not a file name", None))?;
    let n = TEMPORARIES.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{}.tmp{}-{n}", name.to_string_lossy(), std::process::id()));
    std::fs::write(&tmp, bytes)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            error(path, "cannot write", Some(e))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("outfiles_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    /// The file is written (its directory created), replaced whole, and no temporary is left.
    #[test]
    fn writes_and_replaces_leaving_no_temporary() {
        let d = scratch("replace");
        let p = d.join("sub").join("a.txt");
        write_atomic(&p, "first").unwrap();
        write_atomic(&p, b"second".as_slice()).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "second");
        let names: Vec<_> = std::fs::read_dir(d.join("sub"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.txt")]);
        let _ = std::fs::remove_dir_all(&d);
    }

    /// A path that cannot be written is named in the error, and its old content stays.
    #[test]
    fn a_failed_write_names_the_path_and_keeps_the_old_file() {
        let d = scratch("fail");
        // a directory where the file should be: the rename fails
        let p = d.join("taken");
        std::fs::create_dir_all(p.join("inside")).unwrap();
        let e = write_atomic(&p, "x").unwrap_err();
        assert!(
            e.to_string().starts_with(&format!("{}: cannot write: ", p.display())),
            "{e}"
        );
        assert_eq!(e.path(), p);
        assert!(p.join("inside").is_dir());
        let left: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left, vec![std::ffi::OsString::from("taken")], "no temporary left");
        let e = write_atomic(Path::new("/"), "x").unwrap_err();
        assert!(e.to_string().contains("not a file name"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}

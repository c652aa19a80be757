//! The knowledge base on disk (`kb/`): versioned JSON documents written atomically.
//!
//! Every file carries `"version"`; a newer or unknown version, or a corrupt file, is a clear
//! error and the file is left untouched. Writes go to a temporary file in the same directory,
//! are flushed, then renamed over the target, so a crash never leaves half a file.

use serde::{de::DeserializeOwned, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::json::JsonError;

/// The schema version every JSON document of mimesis carries (`"version": 1`): files of a
/// newer version are refused, never misread.
pub const SCHEMA_VERSION: u32 = 1;

/// What went wrong reading or writing a knowledge file.
#[derive(Debug, thiserror::Error)]
pub enum KbError {
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not the JSON document expected.
    #[error("{path}:{line}:{column}: corrupt knowledge file: {message}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// The file's version is not one this program reads.
    #[error("{path}: version {found} is not supported (this program reads version {SCHEMA_VERSION}); the file was left untouched")]
    Version {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: u64,
    },
}

/// Writes `bytes` to `path` atomically: temp file in the same directory, fsync, rename.
/// Creates the parent directory when missing.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir)?;
    let name =
        path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "file".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The name of a knowledge base's lock file, in its directory.
pub const LOCK_FILE: &str = ".lock";

/// An exclusive advisory lock on a knowledge base directory, held until dropped: writers that
/// read, modify and write kb files hold it, so two at once cannot lose each other's update
/// (atomic writes alone keep files whole, not updates).
#[derive(Debug)]
pub struct KbLock {
    // The lock belongs to the open file: closing it (on drop) releases it.
    _file: std::fs::File,
}

/// Takes the write lock of the kb at `dir` (creating `dir` and `DIR/.lock`), waiting while
/// another process or thread holds it.
pub fn lock(dir: &Path) -> Result<KbLock, KbError> {
    let path = dir.join(LOCK_FILE);
    let io = |source| KbError::Io { path: path.clone(), source };
    std::fs::create_dir_all(dir).map_err(io)?;
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(io)?;
    #[cfg(unix)]
    {
        use std::os::unix::io::AsRawFd;
        loop {
            // SAFETY: flock on a descriptor this function owns.
            if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX) } == 0 {
                break;
            }
            let e = std::io::Error::last_os_error();
            if e.kind() != std::io::ErrorKind::Interrupted {
                return Err(io(e));
            }
        }
    }
    Ok(KbLock { _file: file })
}

/// Serialises `value` as pretty JSON and writes it atomically. The value is expected to carry
/// its own `version` field.
pub fn save_json<T: Serialize>(path: &Path, value: &T) -> Result<(), KbError> {
    let text = serde_json::to_string_pretty(value).expect("knowledge values always serialise");
    write_atomic(path, text.as_bytes())
        .map_err(|source| KbError::Io { path: path.to_path_buf(), source })
}

/// Reads a versioned JSON document: checks `"version"` (absent means 1) before decoding.
pub fn load_json<T: DeserializeOwned>(path: &Path) -> Result<T, KbError> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| KbError::Io { path: path.to_path_buf(), source })?;
    let corrupt = |e: serde_json::Error| {
        let JsonError { path, line, column, message } = JsonError::new(path, &e);
        KbError::Corrupt { path, line, column, message }
    };
    let raw: serde_json::Value = serde_json::from_str(&text).map_err(corrupt)?;
    let version = raw.get("version").and_then(|v| v.as_u64()).unwrap_or(1);
    if version != u64::from(SCHEMA_VERSION) {
        return Err(KbError::Version { path: path.to_path_buf(), found: version });
    }
    serde_json::from_str(&text).map_err(corrupt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Doc {
        version: u32,
        x: f64,
    }

    #[test]
    fn atomic_round_trip_and_version_check() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub/doc.json");
        save_json(&p, &Doc { version: 1, x: 2.5 }).unwrap();
        assert_eq!(load_json::<Doc>(&p).unwrap(), Doc { version: 1, x: 2.5 });
        std::fs::write(&p, r#"{"version": 7, "x": 1}"#).unwrap();
        let e = load_json::<Doc>(&p).unwrap_err();
        assert!(matches!(e, KbError::Version { found: 7, .. }));
        assert_eq!(std::fs::read_to_string(&p).unwrap(), r#"{"version": 7, "x": 1}"#);
        std::fs::write(&p, "{ not json").unwrap();
        assert!(matches!(load_json::<Doc>(&p), Err(KbError::Corrupt { line: 1, .. })));
        let leftovers: Vec<_> = std::fs::read_dir(p.parent().unwrap()).unwrap().collect();
        assert_eq!(leftovers.len(), 1);
    }
}

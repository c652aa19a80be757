//! Where a JSON document is wrong: the one error every reader of a JSON file (scene,
//! calibration, robot, mount, observation, knowledge file) gives for text that does not
//! decode, naming the file, the 1-based line and column, and what the decoder said.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

/// A JSON document that does not decode into the type asked for (bad syntax, a missing or
/// unknown field, a value of the wrong type), with its place.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}:{line}:{column}: {message}", path.display())]
pub struct JsonError {
    /// The file (or `<input>`, `<stdin>`).
    pub path: PathBuf,
    /// 1-based line (0 when the decoder names none).
    pub line: usize,
    /// 1-based column (0 when the decoder names none).
    pub column: usize,
    /// What the decoder said.
    pub message: String,
}

impl JsonError {
    /// The error of `path` for what serde_json reported.
    pub fn new(path: &Path, e: &serde_json::Error) -> JsonError {
        JsonError {
            path: path.to_path_buf(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        }
    }
}

/// Decodes `text` (the contents of `path`, which only names it in errors) as a `T`.
///
/// ```
/// use std::path::Path;
/// let e = mimesis_core::json::from_str::<Vec<u32>>("[1,\n x]", Path::new("a.json")).unwrap_err();
/// assert_eq!((e.line, e.column), (2, 2));
/// assert!(e.to_string().starts_with("a.json:2:2: "));
/// ```
pub fn from_str<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T, JsonError> {
    serde_json::from_str(text).map_err(|e| JsonError::new(path, &e))
}

//! Fixtures shared by the imitation tests: knowledge bases made from the repository's own.
// Each test crate uses only some of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The repository's root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Copies the repository's concepts and Action Space into `kb` (created), with an empty
/// `tasks/`: a kb that knows what the words mean but no task yet.
pub fn copy_repo_kb(kb: &Path) {
    let repo = root().join("kb");
    std::fs::create_dir_all(kb.join("concepts")).unwrap();
    std::fs::create_dir_all(kb.join("tasks")).unwrap();
    for f in ["color.json", "shape.json"] {
        std::fs::copy(repo.join("concepts").join(f), kb.join("concepts").join(f)).unwrap();
    }
    std::fs::copy(repo.join("actions.json"), kb.join("actions.json")).unwrap();
}

/// A fresh kb in a temporary directory (see [`copy_repo_kb`]).
pub fn fresh_kb() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_repo_kb(dir.path());
    dir
}

/// A fresh kb with `tasks/NAME.rules` holding `text`.
pub fn kb_with_task(name: &str, text: &str) -> tempfile::TempDir {
    let dir = fresh_kb();
    std::fs::write(dir.path().join("tasks").join(format!("{name}.rules")), text).unwrap();
    dir
}

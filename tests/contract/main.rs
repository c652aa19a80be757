//! The 0/1/2 exit contract (docs/formats.md) kept by every command, on the inputs that once
//! broke it: one test binary, one module per family of inputs.

#[path = "../support/mod.rs"]
mod support;

mod bad_files;
mod concurrency;
mod exit_codes;
mod generated;
mod killed;
mod readers;

/// A scratch directory holding copies of the repository's `rules/` and `kb/`.
fn scratch() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let root = support::root();
    for sub in ["rules", "kb"] {
        let st = std::process::Command::new("cp")
            .arg("-r")
            .arg(root.join(sub))
            .arg(d.path())
            .status()
            .unwrap();
        assert!(st.success());
    }
    d
}

/// A [`scratch`] directory with a simulated scene `s/` made by `mimesis world scene
/// SCENE_ARGS --out s`.
fn workdir(scene_args: &[&str]) -> tempfile::TempDir {
    let d = scratch();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(["world", "scene"])
        .args(scene_args)
        .args(["--out", "s"])
        .current_dir(d.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    d
}

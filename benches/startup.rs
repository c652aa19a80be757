//! Whole-process start-up: `mimesis --version`, `--help` and a `query` on a four-object
//! scene, each a fresh process as a user runs it. Commands that touch no video must not pay
//! for OpenCV's video and image-file modules (crates/media loads them on first use); the
//! targets are ≤ 10 ms for `--version` and ≤ 20 ms for the query.

use std::process::{Command, Stdio};

fn main() {
    divan::main();
}

fn run(args: &[&str]) {
    let status = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("the binary runs");
    assert!(status.code().is_some_and(|c| c <= 1), "{args:?}: {status}");
}

#[divan::bench(sample_count = 30)]
fn version() {
    run(&["--version"]);
}

#[divan::bench(sample_count = 30)]
fn help() {
    run(&["--help"]);
}

#[divan::bench(sample_count = 30)]
fn query_four_objects() {
    run(&["query", "place_next_to(A, B)", "--scene", "benches/startup.scene.json"]);
}

//! The README's tour runs as written: every command of its `sh` block, top to bottom, in a
//! scratch copy of the repository's inputs (`rules/`, `kb/`, `tests/data/examples/`), exits 0 —
//! and the committed `kb/` is never written.

#![cfg(feature = "vision")]

use std::io::{BufRead, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The lines of the first `sh` block after the tour's heading, with their README line numbers.
fn tour(readme: &str) -> Vec<(usize, String)> {
    let start = readme.find("## A tour of the command line").expect("the README has a tour");
    let first_line = readme[..start].lines().count();
    let mut lines = Vec::new();
    let mut inside = false;
    for (i, line) in readme[start..].lines().enumerate() {
        if line.starts_with("```sh") {
            inside = true;
        } else if inside && line.starts_with("```") {
            break;
        } else if inside {
            lines.push((first_line + i + 1, line.to_string()));
        }
    }
    assert!(!lines.is_empty(), "the tour's sh block is empty");
    lines
}

fn copy_tree(from: &Path, to: &Path) {
    let status = Command::new("cp").arg("-r").arg(from).arg(to).status().expect("cp runs");
    assert!(status.success(), "cp -r {} {}", from.display(), to.display());
}

#[test]
fn the_readme_tour_runs_as_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    copy_tree(&root.join("rules"), dir);
    copy_tree(&root.join("kb"), dir);
    std::fs::create_dir_all(dir.join("tests/data")).unwrap();
    copy_tree(&root.join("tests/data/examples"), &dir.join("tests/data"));
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_mimesis"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    for (number, line) in tour(&readme) {
        let command = line.trim();
        if command.is_empty() || command.starts_with('#') {
            continue;
        }
        // The harness built the binary and gives it on PATH; the rest of the line must be only
        // that, so the tour's first step stays true.
        if command.starts_with("cargo build --release") {
            assert!(command.contains("export PATH=\"$PWD/target/release:$PATH\""), "{command}");
            continue;
        }
        // The studio runs until stopped: start it on a free port, fetch its page, stop it.
        if command.starts_with("mimesis serve") {
            serve_once(dir, &path, command, number);
            ran += 1;
            continue;
        }
        let out = Command::new("sh")
            .arg("-c")
            .arg(command)
            .current_dir(dir)
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "README.md:{number}: `{command}` exited {:?}\nstdout: {}\nstderr: {}",
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).chars().take(2000).collect::<String>(),
            String::from_utf8_lossy(&out.stderr)
        );
        ran += 1;
    }
    assert!(ran >= 20, "only {ran} commands in the tour");
    // What the tour learned went to its copy; the last step forgot `place_beside` again.
    assert!(dir.join("mykb/tasks/sort3.rules").is_file());
    assert!(!dir.join("mykb/tasks/place_beside.rules").exists());
    assert!(!dir.join("kb/tasks/place_beside.rules").exists());
    assert!(!dir.join("kb/tasks/sort3.rules").exists());
}

/// Runs the tour's `mimesis serve …` line with `--port 0` added, waits for the address it
/// prints, checks that `GET /` answers the page, and stops the server.
fn serve_once(dir: &Path, path: &str, command: &str, number: usize) {
    let words: Vec<&str> = command.split('#').next().unwrap().split_whitespace().collect();
    let mut child = Command::new(words[0])
        .args(&words[1..])
        .args(["--port", "0"])
        .current_dir(dir)
        .env("PATH", path)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = std::io::BufReader::new(child.stderr.take().unwrap()).lines();
    let addr = loop {
        match lines.next() {
            Some(Ok(line)) => {
                if let Some(rest) = line.split("http://").nth(1) {
                    break rest.split('/').next().unwrap().to_string();
                }
            }
            _ => {
                let status = child.wait().unwrap();
                panic!("README.md:{number}: `{command}` ended ({status}) before serving");
            }
        }
    };
    let mut stream = std::net::TcpStream::connect(&addr).unwrap();
    write!(stream, "GET / HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n").unwrap();
    let mut answer = String::new();
    stream.read_to_string(&mut answer).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        answer.starts_with("HTTP/1.1 200"),
        "README.md:{number}: {}",
        &answer[..answer.len().min(300)]
    );
    assert!(
        answer.contains("<html") || answer.contains("<!doctype") || answer.contains("<!DOCTYPE")
    );
}

//! `mimesis serve`: listens on 127.0.0.1 by default and prints its address; bad directories
//! are bad input (exit 2).

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use super::client::request;

#[test]
fn serve_prints_its_loopback_address_and_serves_the_page() {
    let root = super::support::root();
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(["serve", "--port", "0", "--rules"])
        .arg(root.join("rules"))
        .arg("--kb")
        .arg(root.join("kb"))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap()).read_line(&mut line).unwrap();
    let addr = line
        .split("http://")
        .nth(1)
        .and_then(|s| s.split('/').next())
        .unwrap_or_else(|| panic!("no address in {line:?}"));
    let addr: std::net::SocketAddr = addr.parse().unwrap();
    let t = std::time::Instant::now();
    let r = request(addr, "GET", "/", b"");
    let page = t.elapsed();
    let _ = child.kill();
    let _ = child.wait();
    assert!(addr.ip().is_loopback(), "{addr}");
    assert_eq!(r.status, 200);
    assert!(String::from_utf8_lossy(&r.body).contains("mimesis studio"));
    assert!(page.as_secs_f64() < 5.0);
}

#[test]
fn serve_refuses_a_missing_directory() {
    let out = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(["serve", "--port", "0", "--rules", "/nonexistent-dir-of-rules"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("/nonexistent-dir-of-rules") && e.contains("not a directory"), "{e}");
}

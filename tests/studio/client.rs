//! A minimal HTTP/1.1 client over a loopback TCP stream (one request per connection), and a
//! studio serving a fresh copy of the repository's rules and kb.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};

use mimesis::studio::{spawn, ServeConfig};
use serde_json::Value;

/// An HTTP response: status, headers (lower-case names) and body.
#[derive(Debug)]
pub struct Response {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    pub body: Vec<u8>,
}

impl Response {
    /// The body as JSON (panics with the body when it is not).
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&self.body)))
    }
    /// A header's value.
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }
}

/// Sends one request with a raw `target` (sent as given: `..` and all) and reads the answer.
pub fn request(addr: SocketAddr, method: &str, target: &str, body: &[u8]) -> Response {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(std::time::Duration::from_secs(120))).unwrap();
    let head = format!(
        "{method} {target} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    // A server refusing a large body may close before reading it all.
    let _ = s.write_all(body);
    parse(&read_response(&mut s))
}

/// Reads one response: up to its `Content-Length`, the end of its chunks, or the connection's
/// end (a peer may keep the connection open whatever the request said).
fn read_response(s: &mut TcpStream) -> Vec<u8> {
    let mut raw = Vec::new();
    let mut buf = [0u8; 16384];
    loop {
        if let Some(end) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
            let head = String::from_utf8_lossy(&raw[..end]).to_ascii_lowercase();
            let body = &raw[end + 4..];
            let len = head
                .lines()
                .find_map(|l| l.strip_prefix("content-length:"))
                .and_then(|v| v.trim().parse::<usize>().ok());
            match len {
                Some(n) if body.len() >= n => return raw,
                None if head.contains("transfer-encoding: chunked")
                    && body.windows(5).any(|w| w == b"0\r\n\r\n") =>
                {
                    return raw
                }
                _ => {}
            }
        }
        match s.read(&mut buf) {
            Ok(0) | Err(_) => return raw,
            Ok(n) => raw.extend_from_slice(&buf[..n]),
        }
    }
}

fn parse(raw: &[u8]) -> Response {
    let end = raw.windows(4).position(|w| w == b"\r\n\r\n").expect("a complete response head");
    let head = String::from_utf8_lossy(&raw[..end]).to_string();
    let mut lines = head.split("\r\n");
    let status: u16 = lines.next().unwrap().split(' ').nth(1).unwrap().parse().unwrap();
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    let mut body = raw[end + 4..].to_vec();
    if headers.iter().any(|(k, v)| k == "transfer-encoding" && v == "chunked") {
        body = dechunk(&body);
    }
    Response { status, headers, body }
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    while let Some(nl) = b.windows(2).position(|w| w == b"\r\n") {
        let n = usize::from_str_radix(String::from_utf8_lossy(&b[..nl]).trim(), 16).unwrap_or(0);
        if n == 0 {
            break;
        }
        out.extend_from_slice(&b[nl + 2..nl + 2 + n]);
        b = &b[nl + 2 + n + 2..];
    }
    out
}

/// A studio over its own copy of the repository's rules and kb.
pub struct Fixture {
    pub addr: SocketAddr,
    pub dir: tempfile::TempDir,
}

impl Fixture {
    pub fn new() -> Fixture {
        let dir = tempfile::tempdir().unwrap();
        let rules = dir.path().join("rules");
        std::fs::create_dir_all(&rules).unwrap();
        for e in std::fs::read_dir(super::support::root().join("rules")).unwrap() {
            let p = e.unwrap().path();
            std::fs::copy(&p, rules.join(p.file_name().unwrap())).unwrap();
        }
        super::support::copy_repo_kb(&dir.path().join("kb"));
        let r = spawn(ServeConfig::local(&rules, dir.path().join("kb"), 0)).unwrap();
        Fixture { addr: r.addr, dir }
    }
    pub fn rules(&self) -> PathBuf {
        self.dir.path().join("rules")
    }
    pub fn kb(&self) -> PathBuf {
        self.dir.path().join("kb")
    }
    pub fn get(&self, target: &str) -> Response {
        request(self.addr, "GET", target, b"")
    }
    pub fn post(&self, target: &str, body: &Value) -> Response {
        request(self.addr, "POST", target, body.to_string().as_bytes())
    }
    pub fn put(&self, target: &str, body: &Value) -> Response {
        request(self.addr, "PUT", target, body.to_string().as_bytes())
    }
    pub fn raw(&self, method: &str, target: &str, body: &[u8]) -> Response {
        request(self.addr, method, target, body)
    }
}

/// Every file under `dir` with its bytes (to see that nothing was written).
pub fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n != ".lock") {
                out.push((p.clone(), std::fs::read(&p).unwrap_or_default()));
            }
        }
    }
    out.sort();
    out
}

/// A refusal: the status wanted and a JSON `error` naming `needle`.
pub fn refused(r: &Response, status: u16, needle: &str) {
    assert_eq!(r.status, status, "{}", String::from_utf8_lossy(&r.body));
    let v = r.json();
    let e = v["error"].as_str().unwrap_or_else(|| panic!("no error field: {v}"));
    assert!(e.contains(needle), "error {e:?} does not name {needle:?}");
    assert_eq!(v["version"], 1);
}

//! Nothing outside `--rules` and `--kb` is readable or writable through the server: names
//! with `..`, absolute paths, other directories, encoded separators and symbolic links
//! leading out are refused with 400, and nothing is written anywhere.

use serde_json::json;

use super::client::{refused, tree, Fixture};

const NAMES: &[&str] = &[
    "../secret.rules",
    "..%2fsecret.rules",
    "%2e%2e/secret.rules",
    "%2e%2e%2fsecret.rules",
    "tasks/../../secret.rules",
    "tasks/..%2f..%2fsecret.rules",
    "/etc/passwd",
    "%2fetc%2fpasswd",
    "sub/x.rules",
    "x.txt",
    "..",
    "%00.rules",
    "x%5c..%5csecret.rules",
    "tasks/sub/x.rules",
];

#[test]
fn names_leading_out_are_refused_and_nothing_is_written() {
    let f = Fixture::new();
    // A file beside the served directories, which no request may reach.
    let secret = f.dir.path().join("secret.rules");
    std::fs::write(&secret, "task secret(X) :- object(X) => reach(X).\n").unwrap();
    let before = tree(f.dir.path());
    for name in NAMES {
        let target = format!("/api/rules/{name}");
        let g = f.get(&target);
        assert!(g.status == 400 || g.status == 404, "GET {target}: {}", g.status);
        assert!(!String::from_utf8_lossy(&g.body).contains("task secret"), "GET {target} read it");
        let p = f.put(&target, &json!({"text": "task w(X) :- object(X) => reach(X).\n"}));
        assert!(
            p.status == 400 || p.status == 404 || p.status == 405,
            "PUT {target}: {}",
            p.status
        );
        if p.status == 400 {
            refused(&p, 400, "");
        }
    }
    for name in ["../secret.rules", "/tmp/x.rules", "tasks/../../secret.rules"] {
        refused(
            &f.post("/api/check", &json!({"file": name, "text": ""})),
            400,
            "bad rule file name",
        );
    }
    assert_eq!(tree(f.dir.path()), before, "a request wrote a file");
}

#[cfg(unix)]
#[test]
fn symbolic_links_out_are_refused() {
    let f = Fixture::new();
    let outside = tempfile::tempdir().unwrap();
    let secret = outside.path().join("secret.rules");
    std::fs::write(&secret, "task secret(X) :- object(X) => reach(X).\n").unwrap();
    std::os::unix::fs::symlink(&secret, f.rules().join("link.rules")).unwrap();
    refused(&f.get("/api/rules/link.rules"), 400, "symbolic link");
    let r =
        f.put("/api/rules/link.rules", &json!({"text": "task w(X) :- object(X) => reach(X).\n"}));
    refused(&r, 400, "symbolic link");
    assert!(std::fs::read_to_string(&secret).unwrap().contains("task secret"));
    // kb/tasks itself a link out of the kb.
    std::fs::remove_dir_all(f.kb().join("tasks")).unwrap();
    std::os::unix::fs::symlink(outside.path(), f.kb().join("tasks")).unwrap();
    refused(&f.get("/api/rules/tasks/secret.rules"), 400, "symbolic link");
    let r = f.put(
        "/api/rules/tasks/new.rules",
        &json!({"text": "task w(X) :- object(X) => reach(X).\n"}),
    );
    refused(&r, 400, "symbolic link");
    assert!(!outside.path().join("new.rules").exists());
    assert_eq!(std::fs::read_dir(outside.path()).unwrap().count(), 1);
}

#[test]
fn the_server_listens_on_loopback_unless_told() {
    let f = Fixture::new();
    assert!(f.addr.ip().is_loopback());
}

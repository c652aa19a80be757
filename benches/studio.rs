//! The studio's server time per answer on a 20-object scene (the repository's rules and kb):
//! a query (`POST /api/query`'s work: parse the scene, derive, answer), a grounding
//! (`POST /api/ground`'s), and the same query as a whole HTTP round trip on loopback (server
//! time plus the connection and JSON both ways). The scene is a simulated place_next_to scene
//! with 18 distractors (20 objects).
//!
//! Run: `cargo bench --bench studio`.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::PathBuf;

use divan::{black_box, Bencher};
use mimesis::studio::api::ask::{answer, ground, GroundBody, QueryBody};
use mimesis::studio::{spawn, ServeConfig, Studio};
use serde_json::{json, Value};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scene() -> Value {
    let t = mimesis::world::task("place_next_to").unwrap();
    let g = mimesis::world::generate_task_scene(11, 18, Some((t, 1))).unwrap();
    assert_eq!(g.scene.objects.len(), 20);
    serde_json::to_value(&g.scene).unwrap()
}

fn studio() -> Studio {
    Studio::new(&root().join("rules"), &root().join("kb")).unwrap()
}

#[divan::bench]
fn query_20_objects(b: Bencher) {
    let st = studio();
    let body = QueryBody {
        query: "place_next_to(A, B)".into(),
        scene: scene(),
        limit: None,
        exists: false,
    };
    assert_eq!(answer(&st, &body).unwrap()["can_do"], true);
    b.bench(|| black_box(answer(&st, &body).unwrap()));
}

#[divan::bench]
fn ground_20_objects(b: Bencher) {
    let st = studio();
    let body = GroundBody { symbol: "red".into(), scene: Some(scene()) };
    b.bench(|| black_box(ground(&st, &body).unwrap()));
}

#[divan::bench]
fn query_20_objects_over_http(b: Bencher) {
    let r = spawn(ServeConfig::local(root().join("rules"), root().join("kb"), 0)).unwrap();
    let body = json!({"query": "place_next_to(A, B)", "scene": scene()}).to_string();
    let req = format!(
        "POST /api/query HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    );
    b.bench(|| {
        let mut s = TcpStream::connect(r.addr).unwrap();
        s.write_all(req.as_bytes()).unwrap();
        let mut out = Vec::new();
        s.read_to_end(&mut out).unwrap();
        assert!(out.starts_with(b"HTTP/1.1 200"));
        black_box(out)
    });
}

fn main() {
    divan::main();
}

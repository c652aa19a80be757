//! Every endpoint over HTTP, each answer compared with the command line's where one exists.

use std::process::Command;

use serde_json::{json, Value};

use super::client::{refused, tree, Fixture};

fn mimesis() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mimesis"))
}

/// A simulated scene for place_next_to (seed 7), as the page picks it.
fn seed_scene(f: &Fixture) -> Value {
    let r = f.post("/api/scene", &json!({"source": "seed", "seed": 7, "task": "place_next_to"}));
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    r.json()
}

#[test]
fn page_and_assets_are_served() {
    let f = Fixture::new();
    for (path, ty, needle) in [
        ("/", "text/html", "<script src=\"/studio.js\""),
        ("/studio.js", "text/javascript", "api("),
        ("/studio.css", "text/css", "body"),
    ] {
        let r = f.get(path);
        assert_eq!(r.status, 200);
        assert!(r.header("content-type").unwrap().starts_with(ty));
        assert!(String::from_utf8_lossy(&r.body).contains(needle), "{path}");
    }
    // Nothing is fetched from elsewhere: the page works offline.
    let page = String::from_utf8_lossy(&f.get("/").body).to_string()
        + &String::from_utf8_lossy(&f.get("/studio.js").body);
    for external in ["src=\"http", "href=\"http", "fetch(\"http", "url(http", "import "] {
        assert!(!page.contains(external), "the page fetches from elsewhere: {external}");
    }
    refused(&f.get("/nothing"), 404, "no such");
}

#[test]
fn tasks_list_the_rules_tasks_with_their_literals() {
    let f = Fixture::new();
    let v = f.get("/api/tasks").json();
    let tasks = v["tasks"].as_array().unwrap();
    let t = tasks.iter().find(|t| t["name"] == "place_next_to").expect("place_next_to");
    assert_eq!(t["params"], json!(["Obj", "Ref"]));
    assert_eq!(t["file"], "paper.rules");
    let text = std::fs::read_to_string(f.rules().join("paper.rules")).unwrap();
    for l in t["literals"].as_array().unwrap() {
        let (s, e) = (l["start"].as_u64().unwrap() as usize, l["end"].as_u64().unwrap() as usize);
        assert_eq!(&text[s..e], l["text"].as_str().unwrap());
    }
    assert!(t["source"].as_str().unwrap().starts_with("task place_next_to("));
}

#[test]
fn rule_files_are_listed_and_read() {
    let f = Fixture::new();
    let v = f.get("/api/rules").json();
    let names: Vec<&str> =
        v["files"].as_array().unwrap().iter().map(|x| x["name"].as_str().unwrap()).collect();
    assert!(names.contains(&"paper.rules") && names.contains(&"library.rules"), "{names:?}");
    let r = f.get("/api/rules/paper.rules").json();
    assert_eq!(r["text"], std::fs::read_to_string(f.rules().join("paper.rules")).unwrap());
    refused(&f.get("/api/rules/none.rules"), 404, "none.rules");
}

/// The typo'd rule of the editor test: `yelow` for `yellow`.
fn typo_text(f: &Fixture) -> String {
    std::fs::read_to_string(f.rules().join("paper.rules")).unwrap().replacen(
        "yellow(Obj)",
        "yelow(Obj)",
        1,
    )
}

#[test]
fn check_gives_the_cli_diagnostics() {
    let f = Fixture::new();
    let text = typo_text(&f);
    let v = f.post("/api/check", &json!({"file": "paper.rules", "text": text})).json();
    assert_eq!(v["loads"], false);
    let d = &v["diagnostics"][0];
    assert_eq!(d["kind"], "unknown_predicate");
    assert!(d["message"].as_str().unwrap().contains("yelow"), "{d}");
    assert_eq!(
        &text[d["start"].as_u64().unwrap() as usize..d["end"].as_u64().unwrap() as usize],
        "yelow"
    );
    // The command line, loading the same files, prints the same diagnostic.
    let std_rules = f.dir.path().join("rules");
    std::fs::write(std_rules.join("paper.rules"), &text).unwrap();
    let scene = f.dir.path().join("scene.json");
    std::fs::write(&scene, seed_scene(&f)["scene"].to_string()).unwrap();
    let out = mimesis()
        .args(["query", "place_next_to(A, B)", "--rules"])
        .arg(&std_rules)
        .arg("--kb")
        .arg(f.kb())
        .arg("--scene")
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let again = f.post("/api/check", &json!({"file": "paper.rules", "text": text})).json();
    assert!(stderr.contains(again["diagnostics"][0]["rendered"].as_str().unwrap()), "{stderr}");
    // A clean text loads.
    let ok = std::fs::read_to_string(super::support::root().join("rules/paper.rules")).unwrap();
    let v = f.post("/api/check", &json!({"file": "paper.rules", "text": ok})).json();
    assert_eq!((v["loads"].clone(), v["diagnostics"].clone()), (json!(true), json!([])));
}

#[test]
fn put_saves_only_what_loads_and_the_server_rereads_it() {
    let f = Fixture::new();
    let before = tree(f.dir.path());
    let r = f.put("/api/rules/paper.rules", &json!({"text": typo_text(&f)}));
    assert_eq!(r.status, 422);
    assert!(r.json()["diagnostics"][0]["message"].as_str().unwrap().contains("yelow"));
    assert_eq!(tree(f.dir.path()), before, "a file that does not load was written");
    // A new file with a new task is saved, and the next answer knows it.
    let text = "task pick_red(X) :- red(X) => reach(X), grasp(X).\n";
    let r = f.put("/api/rules/mine.rules", &json!({"text": text}));
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    assert_eq!(r.json()["saved"], true);
    assert_eq!(std::fs::read_to_string(f.rules().join("mine.rules")).unwrap(), text);
    let tasks = f.get("/api/tasks").json();
    assert!(tasks["tasks"].as_array().unwrap().iter().any(|t| t["name"] == "pick_red"));
    // A file changed behind the server's back is re-read too.
    std::fs::write(f.rules().join("mine.rules"), text.replace("pick_red", "pick_it")).unwrap();
    let tasks = f.get("/api/tasks").json();
    let names: Vec<&str> =
        tasks["tasks"].as_array().unwrap().iter().map(|t| t["name"].as_str().unwrap()).collect();
    assert!(names.contains(&"pick_it") && !names.contains(&"pick_red"), "{names:?}");
    // Breaking another file (a task defined twice) is refused too.
    let r = f.put("/api/rules/other.rules", &json!({"text": text.replace("pick_red", "pick_it")}));
    assert_eq!(r.status, 422);
    assert!(!f.rules().join("other.rules").exists());
}

/// A program in Soufflé's syntax (`NAME.dl`) is listed, checked, saved and asked like any.
#[test]
fn a_souffle_file_is_checked_saved_and_asked() {
    let f = Fixture::new();
    let text = ".decl edge(x: symbol, y: symbol)\n.decl path(x: symbol, y: symbol)\n\
                edge(\"a\", \"b\").\nedge(\"b\", \"c\").\n\
                path(x, y) :- edge(x, y).\npath(x, z) :- path(x, y), edge(y, z).\n";
    let typo = text.replace("edge(y, z)", "edeg(y, z)");
    let v = f.post("/api/check", &json!({"file": "reach.dl", "text": typo})).json();
    assert_eq!(v["loads"], false, "{v}");
    let d = &v["diagnostics"][0];
    assert_eq!(d["kind"], "unknown_predicate", "{d}");
    let span = d["start"].as_u64().unwrap() as usize..d["end"].as_u64().unwrap() as usize;
    assert_eq!(&typo[span], "edeg");
    let before = tree(f.dir.path());
    assert_eq!(f.put("/api/rules/reach.dl", &json!({"text": typo})).status, 422);
    assert_eq!(tree(f.dir.path()), before, "a file that does not load was written");
    let r = f.put("/api/rules/reach.dl", &json!({"text": text}));
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    let names = f.get("/api/rules").json();
    assert!(names["files"].as_array().unwrap().iter().any(|x| x["name"] == "reach.dl"), "{names}");
    assert_eq!(f.get("/api/rules/reach.dl").json()["text"], text);
    // Read in Soufflé's syntax: `x`, `y`, `z` are variables, so the closure has three tuples.
    let s = seed_scene(&f);
    let v = f.post("/api/query", &json!({"query": "path(\"a\", B)", "scene": s["scene"]})).json();
    let mut got: Vec<String> = v["bindings"]
        .as_array()
        .unwrap_or_else(|| panic!("no bindings: {v}"))
        .iter()
        .map(|b| b["vars"]["B"].as_str().unwrap().to_string())
        .collect();
    got.sort();
    assert_eq!(got, ["b", "c"], "{v}");
}

#[test]
fn query_answers_as_the_cli_does() {
    let f = Fixture::new();
    let s = seed_scene(&f);
    let r = f.post("/api/query", &json!({"query": "place_next_to(A, B)", "scene": s["scene"]}));
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    let v = r.json();
    assert_eq!(v["can_do"], true);
    let roles: Vec<&str> =
        s["roles"].as_array().unwrap().iter().map(|r| r["object"].as_str().unwrap()).collect();
    assert_eq!(v["bindings"][0]["vars"], json!({"A": roles[0], "B": roles[1]}));
    let scene = f.dir.path().join("scene.json");
    std::fs::write(&scene, s["scene"].to_string()).unwrap();
    let out = mimesis()
        .args(["query", "place_next_to(A, B)", "--json", "--rules"])
        .arg(f.rules())
        .arg("--kb")
        .arg(f.kb())
        .arg("--scene")
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v, cli, "the studio's answer differs from the CLI's");
    // --limit and --exists.
    let v = f
        .post(
            "/api/query",
            &json!({"query": "place_next_to(A, B)", "scene": s["scene"], "exists": true}),
        )
        .json();
    assert_eq!(v["bindings"].as_array().unwrap().len(), 1);
}

#[test]
fn query_that_cannot_explains_why() {
    let f = Fixture::new();
    let mut s = seed_scene(&f)["scene"].clone();
    // No yellow object any more: every object turned blue.
    for o in s["objects"].as_array_mut().unwrap() {
        o["color"] = json!({"h": 220.0, "s": 0.8, "v": 0.8});
    }
    let v = f.post("/api/query", &json!({"query": "place_next_to(A, B)", "scene": s})).json();
    assert_eq!(v["can_do"], false);
    assert_eq!(v["needs_demonstration"], true);
    assert!(v["explanation"]["literal"].as_str().unwrap().contains("yellow"), "{v}");
}

#[test]
fn ground_answers_as_the_cli_does() {
    let f = Fixture::new();
    let s = seed_scene(&f);
    let v = f.post("/api/ground", &json!({"symbol": "red", "scene": s["scene"]})).json();
    assert_eq!(v["domain"], "color");
    let red = &s["roles"][1]["object"];
    assert_eq!(&v["holds_for"][0]["object"], red, "{v}");
    assert_eq!(
        v["scene_points"].as_array().unwrap().len(),
        s["scene"]["objects"].as_array().unwrap().len()
    );
    let scene = f.dir.path().join("scene.json");
    std::fs::write(&scene, s["scene"].to_string()).unwrap();
    let out = mimesis()
        .args(["ground", "red", "--json", "--kb"])
        .arg(f.kb())
        .arg("--scene")
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v, cli);
    // Without a scene: the concept alone.
    let v = f.post("/api/ground", &json!({"symbol": "circle"})).json();
    assert_eq!((v["domain"].clone(), v["holds_for"].clone()), (json!("shape"), json!([])));
}

#[test]
fn scenes_from_json_and_seed_are_outlined() {
    let f = Fixture::new();
    let s = seed_scene(&f);
    let n = s["scene"]["objects"].as_array().unwrap().len();
    assert_eq!(s["outlines"].as_array().unwrap().len(), n);
    assert_eq!(s["image_size"], json!([640, 480]));
    assert!(s["image"].as_str().is_none_or(|i| i.starts_with("data:image/png;base64,")));
    let size = [640.0, 480.0];
    for o in s["outlines"].as_array().unwrap() {
        // Each outline lies around its object, in the image when there is one.
        let id = o["object"].as_str().unwrap();
        let obj = s["scene"]["objects"].as_array().unwrap().iter().find(|x| x["id"] == id).unwrap();
        let (x, y) = (obj["pose"]["x"].as_f64().unwrap(), obj["pose"]["y"].as_f64().unwrap());
        let (a, b) = (obj["shape"]["a"].as_f64().unwrap(), obj["shape"]["b"].as_f64().unwrap());
        for p in o["table"].as_array().unwrap() {
            let d = (p[0].as_f64().unwrap() - x).hypot(p[1].as_f64().unwrap() - y);
            assert!(
                d <= a.hypot(b) + 1e-9 && d >= b - 1e-9,
                "{id}: outline point {d} m from its centre"
            );
        }
        for p in o["image"].as_array().unwrap() {
            for k in 0..2 {
                assert!((0.0..size[k]).contains(&p[k].as_f64().unwrap()));
            }
        }
    }
    let v = f.post("/api/scene", &json!({"source": "json", "scene": s["scene"]})).json();
    assert_eq!(v["outlines"].as_array().unwrap().len(), n);
    assert!(v["image"].is_null() && v["outlines"][0]["image"].is_null());
}

#[test]
fn kb_lists_and_forgets() {
    let f = Fixture::new();
    let v = f.get("/api/kb").json();
    assert!(v["concepts"]["color"].as_array().unwrap().iter().any(|c| c == "red"));
    assert_eq!(v["tasks"], json!([]));
    let text = "task grab(X) :- red(X) => reach(X), grasp(X).\n";
    assert_eq!(f.put("/api/rules/tasks/grab.rules", &json!({"text": text})).status, 200);
    assert_eq!(f.get("/api/kb").json()["tasks"], json!(["grab"]));
    let r = f.raw("DELETE", "/api/kb/tasks/grab", b"");
    assert_eq!(r.status, 200);
    assert_eq!(r.json()["forgot"], "grab");
    assert!(!f.kb().join("tasks/grab.rules").exists());
    refused(&f.raw("DELETE", "/api/kb/tasks/grab", b""), 404, "grab");
    refused(&f.raw("DELETE", "/api/kb/tasks/..", b""), 400, "bad task name");
}

#[test]
fn bad_requests_are_400_with_the_reason_and_write_nothing() {
    let f = Fixture::new();
    let s = seed_scene(&f)["scene"].clone();
    let before = tree(f.dir.path());
    let cases: Vec<(&str, &str, Vec<u8>, u16, &str)> = vec![
        ("POST", "/api/query", b"{not json".to_vec(), 400, "request body"),
        ("POST", "/api/query", b"".to_vec(), 400, "request body"),
        ("POST", "/api/query", json!({"scene": s}).to_string().into_bytes(), 400, "missing field `query`"),
        ("POST", "/api/query", json!({"query": "x", "scene": s, "extra": 1}).to_string().into_bytes(), 400, "unknown field `extra`"),
        ("POST", "/api/query", json!({"query": 3, "scene": s}).to_string().into_bytes(), 400, "invalid type"),
        ("POST", "/api/query", json!({"query": "place_next_to(A,", "scene": s}).to_string().into_bytes(), 400, "a query is one atom"),
        ("POST", "/api/query", json!({"query": "place next_to(A, B)", "scene": s}).to_string().into_bytes(), 400, "a query is one atom"),
        ("POST", "/api/query", json!({"query": "plaec_next_to(A, B)", "scene": s}).to_string().into_bytes(), 400, "did you mean `place_next_to`"),
        ("POST", "/api/query", json!({"query": "fly(A)", "scene": s}).to_string().into_bytes(), 400, "unknown task `fly`"),
        ("POST", "/api/query", json!({"query": "place_next_to(A)", "scene": s}).to_string().into_bytes(), 400, "takes 2 arguments"),
        ("POST", "/api/query", json!({"query": "place_next_to(A, B)", "scene": {"objects": [{"id": "o1"}]}}).to_string().into_bytes(), 400, "scene"),
        ("POST", "/api/query", json!({"query": "place_next_to(A, B)", "scene": {"version": 1, "objects": [{"id": "o1", "shape": {"a": -1.0, "b": 0.02, "m": 2.0}, "pose": {"x": 0.3, "y": 0.2, "theta": 0.0}, "color": {"h": 10.0, "s": 0.5, "v": 0.5}}]}}).to_string().into_bytes(), 400, "shape.a"),
        ("POST", "/api/ground", json!({"symbol": "reddish"}).to_string().into_bytes(), 400, "no concept \"reddish\""),
        ("POST", "/api/ground", json!({"symbol": "red", "scene": 5}).to_string().into_bytes(), 400, "scene"),
        ("POST", "/api/scene", json!({"source": "moon"}).to_string().into_bytes(), 400, "unknown variant `moon`"),
        ("POST", "/api/scene", json!({"source": "seed", "seed": 1, "task": "fly"}).to_string().into_bytes(), 400, "fly"),
        ("POST", "/api/scene", json!({"source": "seed", "seed": 1, "objects": 1000}).to_string().into_bytes(), 400, "at most 30"),
        ("POST", "/api/scene", json!({"source": "image", "image": "!!", "calibration": {}}).to_string().into_bytes(), 400, "not base64"),
        ("POST", "/api/scene", json!({"source": "image", "image": "aGVsbG8=", "calibration": {}}).to_string().into_bytes(), 400, "not a PNG or JPEG"),
        ("POST", "/api/check", json!({"file": "../x.rules", "text": ""}).to_string().into_bytes(), 400, "bad rule file name"),
        ("PUT", "/api/rules/paper.rules", json!({"txt": "x"}).to_string().into_bytes(), 400, "unknown field `txt`"),
        ("PUT", "/api/rules/paper.rules", json!({"text": "x".repeat(300 << 10)}).to_string().into_bytes(), 400, "at most"),
        ("POST", "/api/imitate", json!({"task": "fly", "scene": s}).to_string().into_bytes(), 400, "unknown task `fly`"),
        ("POST", "/api/kb/learn", json!({"name": "place_next_to", "video": "", "calibration": {}}).to_string().into_bytes(), 400, "calibration"),
        ("POST", "/api/kb/learn", json!({"name": "Bad Name", "video": "", "calibration": {}}).to_string().into_bytes(), 400, "Bad Name"),
        ("GET", "/api/jobs/77", Vec::new(), 404, "no job 77"),
        ("GET", "/api/jobs/x", Vec::new(), 400, "bad job id"),
        ("POST", "/api/query", vec![b' '; 3 << 20], 413, "request body"),
    ];
    for (method, path, body, status, needle) in cases {
        let r = f.raw(method, path, &body);
        assert_eq!(r.status, status, "{method} {path}: {}", String::from_utf8_lossy(&r.body));
        refused(&r, status, needle);
    }
    assert_eq!(tree(f.dir.path()), before, "a bad request wrote something");
    // A query whose task rests on a concept the kb lacks names it, with its diagnostic.
    let text =
        "anchored hexagon/1 in shape.\ntask take_hex(X) :- hexagon(X) => reach(X), grasp(X).\n";
    assert_eq!(f.put("/api/rules/hex.rules", &json!({"text": text})).status, 200);
    let r = f.post("/api/query", &json!({"query": "take_hex(X)", "scene": s}));
    refused(&r, 400, "hexagon");
    assert!(r.json()["diagnostics"][0]["message"].as_str().unwrap().contains("not in kb"));
}

#[test]
fn imitation_runs_in_the_simulated_world() {
    let f = Fixture::new();
    let s = seed_scene(&f);
    let r = f.post("/api/imitate", &json!({"task": "place_next_to", "scene": s["scene"]}));
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    let v = r.json();
    assert_eq!(v["goal_holds"], true, "{v}");
    assert_eq!(v["binding"]["Obj"], s["roles"][0]["object"]);
    if cfg!(feature = "vision") {
        let stills = v["stills"].as_array().unwrap();
        assert_eq!(stills.len(), 6);
        assert!(stills.iter().all(|x| x.as_str().unwrap().starts_with("data:image/png;base64,")));
    }
}

#[cfg(feature = "vision")]
#[test]
fn learning_a_demonstration_is_a_job_with_progress() {
    use base64::Engine;
    let f = Fixture::new();
    let demo = f.dir.path().join("demo");
    let st = mimesis()
        .args(["world", "demo", "--task", "place_next_to", "--seed", "3", "--out"])
        .arg(&demo)
        .output()
        .unwrap();
    assert!(st.status.success());
    let video = base64::engine::general_purpose::STANDARD
        .encode(std::fs::read(demo.join("demo.avi")).unwrap());
    let calib: Value =
        serde_json::from_str(&std::fs::read_to_string(demo.join("calibration.json")).unwrap())
            .unwrap();
    let r =
        f.post("/api/kb/learn", &json!({"name": "beside", "video": video, "calibration": calib}));
    assert_eq!(r.status, 202, "{}", String::from_utf8_lossy(&r.body));
    let job = r.json()["job"].as_u64().unwrap();
    let t = std::time::Instant::now();
    let mut seen_running = false;
    let done = loop {
        let j = f.get(&format!("/api/jobs/{job}")).json();
        match j["state"].as_str().unwrap() {
            "running" => {
                seen_running = true;
                assert!(j["elapsed"].as_f64().unwrap() >= 0.0);
            }
            "done" => break j,
            other => panic!("job {other}: {j}"),
        }
        assert!(t.elapsed().as_secs() < 120, "learning took over 2 min");
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    assert!(seen_running, "the job was never seen running");
    assert_eq!(done["result"]["task"], "beside");
    assert!(done["result"]["rules"].as_str().unwrap().contains("task beside("));
    assert!(f.kb().join("tasks/beside.rules").exists());
    assert_eq!(f.get("/api/kb").json()["tasks"], json!(["beside"]));
    // The learned task is asked at once: the server re-read the kb.
    let s = seed_scene(&f);
    let v = f.post("/api/query", &json!({"query": "beside(A, B)", "scene": s["scene"]})).json();
    assert_eq!(v["task"], "beside", "{v}");
}

#[test]
fn a_derived_literal_is_proved() {
    let f = Fixture::new();
    let s = seed_scene(&f);
    let o1 = s["roles"][0]["object"].as_str().unwrap().to_string();
    let v = f
        .post("/api/proof", &json!({"literal": format!("graspable({o1})"), "scene": s["scene"]}))
        .json();
    assert_eq!(v["holds"], true, "{v}");
    let p = &v["proof"];
    assert_eq!(
        (p["fact"].clone(), p["how"].clone()),
        (json!(format!("graspable({o1})")), json!("derived"))
    );
    assert!(p["rule"].as_str().unwrap().contains("library.rules:"), "{p}");
    assert!(p["premises"].as_array().unwrap().iter().any(|q| q["how"] == "comparison"), "{p}");
    let v = f.post("/api/proof", &json!({"literal": "graspable(o99)", "scene": s["scene"]})).json();
    assert_eq!((v["holds"].clone(), v["proof"].clone()), (json!(false), Value::Null));
    refused(
        &f.post("/api/proof", &json!({"literal": "graspable(X)", "scene": s["scene"]})),
        400,
        "not a ground literal",
    );
    refused(
        &f.post("/api/proof", &json!({"literal": "flies(o1)", "scene": s["scene"]})),
        400,
        "no predicate `flies`",
    );
    refused(
        &f.post("/api/proof", &json!({"literal": "near(o1", "scene": s["scene"]})),
        400,
        "not a ground literal",
    );
}

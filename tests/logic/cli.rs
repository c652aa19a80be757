//! `mimesis query` end to end: exit status 0 can do, 1 cannot (with the explanation), 2 bad
//! input, never a panic.

use std::path::Path;
use std::process::Command;

fn mimesis(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `mimesis COMMAND --rules RULES --kb KB --scene SCENE ARGS…`, over the paths [`setup`]
/// gives.
fn ask(
    command: &str,
    (rules, kb, scene): (&str, &str, &str),
    args: &[&str],
) -> (i32, String, String) {
    let head = [command, "--rules", rules, "--kb", kb, "--scene", scene];
    mimesis(&[&head[..], args].concat())
}

const RULES: &str = "
% no anchored predicates: answerable without a concept knowledge base
graspable(X) :- width(X, W), W <= 0.08.
task stack_on_red_zone(Obj, Ref) :- graspable(Obj), in_zone(Ref, inbox), Obj != Ref
    => reach(Obj), grasp(Obj), transfer_relative(Obj, Ref).
task push_big(Obj) :- object(Obj), not graspable(Obj), near(Obj, o1) => reach(Obj).
";

fn setup(dir: &Path) -> (String, String, String) {
    let rules = dir.join("rules");
    let kb = dir.join("kb");
    std::fs::create_dir_all(&rules).unwrap();
    std::fs::create_dir_all(kb.join("tasks")).unwrap();
    std::fs::write(rules.join("t.rules"), RULES).unwrap();
    std::fs::write(
        kb.join("tasks/learned.rules"),
        "task learned(X) :- object(X), left_of(X, o2) => reach(X), grasp(X).\n",
    )
    .unwrap();
    let scene = dir.join("scene.json");
    std::fs::copy("tests/logic/table.scene.json", &scene).unwrap();
    let s = |p: &Path| p.display().to_string();
    (s(&rules), s(&kb), s(&scene))
}

#[test]
fn query_can_do_prints_the_json_contract() {
    let tmp = tempfile::tempdir().unwrap();
    let (rules, kb, scene) = setup(tmp.path());
    let (code, out, err) =
        ask("query", (&rules, &kb, &scene), &["stack_on_red_zone(A, B)", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["version"], 1);
    assert_eq!(v["can_do"], true);
    assert_eq!(v["needs_demonstration"], false);
    assert!(v["explanation"].is_null());
    let b = v["bindings"].as_array().unwrap();
    assert_eq!(b.len(), 5, "{out}");
    assert!(b.iter().all(|x| x["vars"]["B"] == "o5"));
    assert_eq!(b[0]["plan"][0], format!("reach({})", b[0]["vars"]["A"].as_str().unwrap()));
    let (code, out, _) =
        ask("query", (&rules, &kb, &scene), &["stack_on_red_zone(A, B)", "--json", "--limit", "2"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["bindings"].as_array().unwrap().len(), 2);
    let (code, out, _) = ask("query", (&rules, &kb, &scene), &["learned(X)", "--exists"]);
    assert_eq!(code, 0, "the kb's learned task is loaded");
    assert!(out.contains("can do"), "{out}");
}

#[test]
fn query_cannot_explains_with_exit_1() {
    let tmp = tempfile::tempdir().unwrap();
    let (rules, kb, scene) = setup(tmp.path());
    let (code, out, _) = ask("query", (&rules, &kb, &scene), &["push_big(X)", "--json"]);
    assert_eq!(code, 1, "{out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["can_do"], false);
    assert_eq!(v["needs_demonstration"], true);
    assert_eq!(v["explanation"]["literal"], "near(X, o1)", "{out}");
    let (code, out, _) = ask("query", (&rules, &kb, &scene), &["push_big(X)"]);
    assert_eq!(code, 1);
    assert!(out.contains("needs a demonstration"), "{out}");
}

#[test]
fn bad_input_exits_2_with_a_clear_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let (rules, kb, scene) = setup(tmp.path());
    let (code, _, err) = ask("query", (&rules, &kb, &scene), &["stack(A, B)"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("unknown task `stack`")
            && err.contains("learned, push_big, stack_on_red_zone"),
        "{err}"
    );
    let bad_scene = tmp.path().join("bad.json");
    std::fs::write(&bad_scene, r#"{"objects": [{"id": "o1", "shape": {"a": -1, "b": 0.1, "m": 2}, "pose": {"x": 0, "y": 0, "theta": 0}, "color": {"h": 0, "s": 0.5, "v": 0.5}}]}"#).unwrap();
    let (code, _, err) = mimesis(&[
        "query",
        "--rules",
        &rules,
        "--kb",
        &kb,
        "--scene",
        &bad_scene.display().to_string(),
        "push_big(X)",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("objects[0].shape.a"), "{err}");
    std::fs::write(&bad_scene, r#"{"objects": [], "colour": 1}"#).unwrap();
    let (code, _, err) = mimesis(&[
        "query",
        "--rules",
        &rules,
        "--kb",
        &kb,
        "--scene",
        &bad_scene.display().to_string(),
        "push_big(X)",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("colour"), "{err}");
    std::fs::write(Path::new(&rules).join("broken.rules"), "p(X) :- objekt(X).\n").unwrap();
    let (code, _, err) = ask("query", (&rules, &kb, &scene), &["push_big(X)"]);
    assert_eq!(code, 2);
    assert!(err.contains("broken.rules:1:9") && err.contains("did you mean `object`?"), "{err}");
}

#[test]
fn anchored_concepts_missing_from_the_kb_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, kb, scene) = setup(tmp.path());
    let (code, _, err) = mimesis(&[
        "query",
        "--rules",
        "rules",
        "--kb",
        &kb,
        "--scene",
        &scene,
        "place_next_to(A, B)",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("concept `yellow` not in kb"), "{err}");
}

#[test]
fn composite_query_lists_its_subtasks_in_json_and_text() {
    let tmp = tempfile::tempdir().unwrap();
    let (rules, kb, scene) = setup(tmp.path());
    std::fs::write(
        Path::new(&rules).join("composite.rules"),
        "task fetch(X) :- object(X) => reach(X), grasp(X).
task bin(X) :- object(X) => transfer_zone(X, inbox), release(X).
task fetch_and_bin(X) :- graspable(X), not in_zone(X, inbox) => fetch(X), bin(X).\n",
    )
    .unwrap();
    let (code, out, err) = ask("query", (&rules, &kb, &scene), &["fetch_and_bin(o1"]);
    // An unclosed call is not a query: bad input.
    assert_eq!(code, 2, "{out}{err}");
    let args = ["query", "--rules", &rules, "--kb", &kb, "--scene", &scene, "fetch_and_bin(o1)"];
    let (code, out, err) = mimesis(&[&args[..], &["--json"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let b = &v["bindings"][0];
    assert_eq!(
        b["plan"],
        serde_json::json!(["reach(o1)", "grasp(o1)", "transfer_zone(o1, inbox)", "release(o1)"])
    );
    assert_eq!(
        b["subtasks"],
        serde_json::json!([
            {"task": "fetch", "args": ["o1"], "from": 0, "to": 2},
            {"task": "bin", "args": ["o1"], "from": 2, "to": 4}
        ])
    );
    let (code, out, _) = mimesis(&args);
    assert_eq!(code, 0);
    assert!(out.contains("steps 1..2 of the plan: fetch(o1)"), "{out}");
    assert!(out.contains("steps 3..4 of the plan: bin(o1)"), "{out}");
    // A task without calls has no `subtasks` key: the JSON of existing tasks is unchanged.
    let (code, out, _) = ask("query", (&rules, &kb, &scene), &["fetch(o1)", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["bindings"][0].get("subtasks").is_none(), "{out}");
}

/// An observation as `mimesis observe --json` writes it, its objects' colours `colors`.
fn observation(colors: &[(f64, f64, f64)]) -> String {
    let objects: Vec<serde_json::Value> = colors
        .iter()
        .enumerate()
        .map(|(i, &(h, s, v))| {
            serde_json::json!({"id": format!("ps{i}"), "shape": {"a": 0.03, "b": 0.02, "m": 4.0},
                "pose": {"x": 0.2 + 0.2 * i as f64, "y": 0.3, "theta": 0.0},
                "color": {"h": h, "s": s, "v": v}})
        })
        .collect();
    serde_json::json!({"version": 1, "fps": 30.0, "frames": 40, "hand": [], "keyframes": [12],
        "objects_at_keyframes": [{"frame": 12, "objects": objects}], "motions": [],
        "timing": {"frames_per_second": 30.0}})
    .to_string()
}

#[test]
fn query_accepts_an_observation_whose_colours_carry_rounding() {
    // Found in review: observe wrote v = 1.0000000000000002 (a mean of 255s) and h = 360 (a hue
    // of -1e-17 wrapped), and query refused its own pipeline's output.
    let tmp = tempfile::tempdir().unwrap();
    let rules = tmp.path().join("rules");
    std::fs::create_dir_all(&rules).unwrap();
    std::fs::create_dir_all(tmp.path().join("kb/tasks")).unwrap();
    std::fs::write(rules.join("t.rules"), "task any(X) :- object(X) => reach(X).\n").unwrap();
    let obs = tmp.path().join("obs.json");
    let rounded =
        [(10.0, 0.5, 1.0000000000000002), (360.0, 1.0000000000000002, 0.8), (5.0, -1e-17, 0.5)];
    std::fs::write(&obs, observation(&rounded)).unwrap();
    let s = |p: &Path| p.display().to_string();
    let kb = tmp.path().join("kb");
    let args = ["query", "--rules", &s(&rules), "--kb", &s(&kb), "--scene", &s(&obs), "any(X)"];
    let (code, out, err) = mimesis(&args);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("3 bindings"), "{out}");
    // A value really out of range is still bad input, naming the field.
    std::fs::write(&obs, observation(&[(10.0, 0.5, 1.01)])).unwrap();
    let (code, _, err) = mimesis(&args);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("objects[0].color.v"), "{err}");
}

#[test]
fn a_reader_closing_early_ends_the_command_quietly() {
    // Found in review: `mimesis query … --json | head -1` panicked, "failed printing to stdout:
    // Broken pipe", exit 101. The read end is closed before the command writes.
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let tmp = tempfile::tempdir().unwrap();
    let (rules, kb, scene) = setup(tmp.path());
    for json in [true, false] {
        let mut args = vec![
            "query",
            "--rules",
            &rules,
            "--kb",
            &kb,
            "--scene",
            &scene,
            "stack_on_red_zone(A, B)",
        ];
        if json {
            args.push("--json");
        }
        let mut child = Command::new(env!("CARGO_BIN_EXE_mimesis"))
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.signal(), Some(libc_sigpipe()), "{:?}: {err}", out.status);
        assert!(err.is_empty(), "{err}");
    }
}

/// SIGPIPE's number (13 on every Unix mimesis runs on).
fn libc_sigpipe() -> i32 {
    13
}

#[test]
fn query_refuses_a_body_of_20000_literals_as_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let (rules, kb, scene) = setup(tmp.path());
    let body = vec!["object(X)"; 20_000].join(", ");
    std::fs::write(
        Path::new(&rules).join("big.rules"),
        format!("task big(X) :- {body} => reach(X).\n"),
    )
    .unwrap();
    let (code, _, err) = ask("query", (&rules, &kb, &scene), &["big(X)"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("at most 200"), "{err}");
}

const DATALOG: &str = "
.decl edge(x: symbol, y: number)
.decl path(x: symbol, y: number)
.input edge
.output path
path(X, Y) :- edge(X, Y).
";

/// The transitive closure as Soufflé's users write it.
const SOUFFLE: &str = "// lower-case variables, quoted symbols, a named type, `.printsize`
.type Node <: symbol
.decl edge(x: Node, y: Node)
.decl path(x: Node, y: Node)
.decl Far(x: Node)
.input edge
.output path
.printsize path, Far
path(x, y) :- edge(x, y).
path(x, z) :- path(x, y), edge(y, z).
Far(y) :- path(\"a\", y), !edge(\"a\", y), y != \"a\".
";

#[test]
fn a_souffle_program_runs_as_souffle_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("tc.dl"), SOUFFLE).unwrap();
    std::fs::write(d.join("edge.facts"), "a\tb\nb\tc\nc\td\n").unwrap();
    let (p, out) = (d.join("tc.dl").display().to_string(), d.join("out").display().to_string());
    let (code, stdout, err) = mimesis(&["run", &p, "--output", &out]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(stdout, "path\t6\nFar\t2\n");
    let got = std::fs::read_to_string(d.join("out/path.facts")).unwrap();
    assert_eq!(got, "a\tb\na\tc\na\td\nb\tc\nb\td\nc\td\n");
    // A rules directory takes `*.dl` files too; the query is in mimesis's syntax.
    let rules = d.display().to_string();
    let (code, json, err) = mimesis(&["query", "--rules", &rules, "Far(X)", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["bindings"].as_array().map(Vec::len), Some(2), "{json}");
    // Soufflé's I/O parameters: a CSV file with a header in, a semicolon-separated file out.
    std::fs::write(d.join("edges.csv"), "from,to\na,b\nb,c\n").unwrap();
    let io = SOUFFLE
        .replace(
            ".input edge",
            ".input edge(IO=file, filename=\"edges.csv\", delimiter=\",\", headers=true)",
        )
        .replace(
            ".output path",
            ".output path(filename=\"closure.txt\", delimiter=\";\", headers=true)",
        );
    std::fs::write(d.join("io.dl"), &io).unwrap();
    let p2 = d.join("io.dl").display().to_string();
    let (code, stdout, err) = mimesis(&["run", &p2, "--output", &out]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(stdout, "path\t3\nFar\t1\n");
    let got = std::fs::read_to_string(d.join("out/closure.txt")).unwrap();
    assert_eq!(got, "x;y\na;b\na;c\nb;c\n");
    // `IO=stdout`: the relation printed between rules, as Soufflé prints it.
    std::fs::write(d.join("io.dl"), SOUFFLE.replace(".output path", ".output path(IO=stdout)"))
        .unwrap();
    let (code, stdout, err) = mimesis(&["run", &p2, "--output", &out]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.starts_with("---------------\npath\n===============\na\tb\na\tc\n"), "{stdout}");
    for (param, says) in [
        ("IO=stdout", "`IO=stdout` is not supported"),
        ("delimiter=\";;\"", "delimiter `;;` is not one character"),
        ("compress=true", "I/O parameter `compress=true` is not supported"),
        ("filename=\"nowhere.csv\"", "`.input edge`: no file"),
    ] {
        std::fs::write(
            d.join("io.dl"),
            SOUFFLE.replace(".input edge", &format!(".input edge({param})")),
        )
        .unwrap();
        let (code, _, err) = mimesis(&["run", &p2, "--output", &out]);
        assert_eq!(code, 2, "{param}: {err}");
        assert!(err.contains(says) && err.contains("io.dl:"), "{param}: {err}");
    }
    std::fs::remove_file(d.join("io.dl")).unwrap();
    // The same text as a `.rules` file is in mimesis's syntax, where `Far` cannot be a name.
    std::fs::rename(d.join("tc.dl"), d.join("tc.rules")).unwrap();
    let (code, _, err) =
        mimesis(&["run", &d.join("tc.rules").display().to_string(), "--output", &out]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn run_writes_the_output_relations_and_query_asks_any_relation() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("p.rules"), DATALOG).unwrap();
    std::fs::write(d.join("edge.facts"), "a\t1\nb\t-2.5\n").unwrap();
    let (p, out) = (d.join("p.rules").display().to_string(), d.join("out").display().to_string());
    let (code, _, err) =
        mimesis(&["run", &p, "--facts", &d.display().to_string(), "--output", &out]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(d.join("out/path.facts")).unwrap(), "a\t1\nb\t-2.5\n");
    // No scene: the relation is asked directly, symbols as strings, numbers as numbers.
    let rules = d.display().to_string();
    let (code, json, err) = mimesis(&["query", "--rules", &rules, "path(A, B)", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["version"], 1);
    assert_eq!(v["query"], "path(A, B)");
    assert_eq!(v["bindings"][0]["vars"]["A"], "a");
    assert_eq!(v["bindings"][0]["vars"]["B"], 1);
    assert_eq!(v["bindings"][1]["vars"]["B"], -2.5);
    let (code, _, _) = mimesis(&["query", "--rules", &rules, "path(c, B)"]);
    assert_eq!(code, 1, "no tuple: exit 1");
    let (code, _, err) = mimesis(&["query", "--rules", &rules, "pth(A, B)"]);
    assert_eq!(code, 2);
    assert!(err.contains("did you mean `path`?"), "{err}");
    let (code, _, err) = mimesis(&["query", "--rules", &rules, "path(A)"]);
    assert_eq!(code, 2);
    assert!(err.contains("relation `path` has 2 arguments"), "{err}");
    // Arithmetic: a division by zero is bad input, with the expression's place.
    std::fs::write(
        d.join("q.rules"),
        "half(X, H) :- edge(X, Y), H = Y / 2.\nbad(X, Q) :- edge(X, Y), Q = 1 / (Y - 1).\n",
    )
    .unwrap();
    let (code, out, err) = mimesis(&["query", "--rules", &rules, "half(a, H)", "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"H\": 0.5"), "{out}");
    let (code, _, err) = mimesis(&["query", "--rules", &rules, "bad(X, Q)"]);
    assert_eq!(code, 2);
    assert!(err.contains("q.rules:2:30: division by zero in `1 / (Y - 1)`"), "{err}");
    std::fs::remove_file(d.join("q.rules")).unwrap();
    // A facts file with text in the number column: file:line, exit 2.
    std::fs::write(d.join("edge.facts"), "a\t1\nb\tfar\n").unwrap();
    let (code, _, err) = mimesis(&["run", &p, "--output", &out]);
    assert_eq!(code, 2);
    assert!(
        err.contains("edge.facts:2: column 2 (`y`) of `edge` is a number, found `far`"),
        "{err}"
    );
}

#[test]
fn explain_proves_a_task_down_to_its_anchored_facts_and_points() {
    // The repository's own rules and kb, read only; the table scene.
    let (code, out, err) = mimesis(&[
        "explain",
        "--scene",
        "tests/logic/table.scene.json",
        "place_next_to(A, B)",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (v["version"].as_u64(), v["kind"].as_str(), v["holds"].as_bool()),
        (Some(1), Some("task"), Some(true))
    );
    let p = &v["proof"];
    assert_eq!(p["how"], "task");
    assert!(p["rule"].as_str().unwrap().starts_with("rules/paper.rules:"), "{p}");
    // The proof's fact is the best binding `query --limit 1` answers.
    let (_, q, _) = mimesis(&[
        "query",
        "--scene",
        "tests/logic/table.scene.json",
        "place_next_to(A, B)",
        "--limit",
        "1",
        "--json",
    ]);
    let q: serde_json::Value = serde_json::from_str(&q).unwrap();
    let b = &q["bindings"][0]["vars"];
    assert_eq!(
        p["fact"],
        format!("place_next_to({}, {})", b["A"].as_str().unwrap(), b["B"].as_str().unwrap())
    );
    let premises = p["premises"].as_array().unwrap();
    let anchored: Vec<&serde_json::Value> =
        premises.iter().filter(|x| x["how"] == "anchored").collect();
    assert!(anchored.len() >= 2, "{p}");
    for a in &anchored {
        assert!(a["score"].as_f64().unwrap() > 0.0);
        let dims = if a["domain"] == "color" { 3 } else { 2 };
        assert_eq!(a["point"].as_array().map(Vec::len), Some(dims), "{a}");
    }
    // A derived premise carries its own rule and proof.
    let derived = premises.iter().find(|x| x["how"] == "derived").expect("graspable is derived");
    assert!(derived["rule"].as_str().unwrap().starts_with("rules/library.rules:"));
    assert!(!derived["premises"].as_array().unwrap().is_empty());
    // The text form draws the same tree.
    let (code, text, _) =
        mimesis(&["explain", "--scene", "tests/logic/table.scene.json", "place_next_to(A, B)"]);
    assert_eq!(code, 0);
    assert!(
        text.contains("anchored, typicality")
            && text.contains("color point (")
            && text.contains("└─ "),
        "{text}"
    );
}

#[test]
fn explain_says_why_not_and_proves_relations_over_input_facts() {
    let tmp = tempfile::tempdir().unwrap();
    let (rules, kb, scene) = setup(tmp.path());
    // A task that cannot be done: exit 1 with the query's explanation.
    let (code, out, err) = ask("explain", (&rules, &kb, &scene), &["push_big(A)"]);
    assert_eq!(code, 1, "{err}");
    assert!(out.contains("cannot do it here") && out.contains("no binding survives"), "{out}");
    let (code, out, _) = ask("explain", (&rules, &kb, &scene), &["push_big(A)", "--json"]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!((v["holds"].as_bool(), v["proof"].is_null()), (Some(false), true));
    assert!(v["explanation"]["literal"].is_string(), "{v}");
    // A relation of a Datalog program: the recursive derivation down to the facts file.
    let d = tmp.path().join("prog");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("p.rules"), ".decl edge(x: symbol, y: symbol)\n.input edge\npath(X, Y) :- edge(X, Y).\npath(X, Z) :- path(X, Y), edge(Y, Z).\n").unwrap();
    std::fs::write(d.join("edge.facts"), "a\tb\nb\tc\n").unwrap();
    let r = d.display().to_string();
    let (code, out, err) =
        mimesis(&["explain", "--rules", &r, "--kb", &kb, "path(a, c)", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!((v["kind"].as_str(), v["tuples"].as_u64()), (Some("relation"), Some(1)));
    let p = &v["proof"];
    assert_eq!((p["fact"].as_str(), p["how"].as_str()), (Some("path(a, c)"), Some("derived")));
    assert!(p["rule"].as_str().unwrap().ends_with("p.rules:4:1"), "{p}");
    let facts: Vec<&str> =
        p["premises"].as_array().unwrap().iter().map(|x| x["fact"].as_str().unwrap()).collect();
    assert_eq!(facts, ["path(a, b)", "edge(b, c)"]);
    assert_eq!(p["premises"][1]["how"], "input");
    assert_eq!(p["premises"][0]["premises"][0]["fact"], "edge(a, b)");
    let (code, out, _) = mimesis(&["explain", "--rules", &r, "--kb", &kb, "path(c, X)"]);
    assert_eq!((code, out.trim()), (1, "path(c, X): no tuple holds"));
    // Bad input: exit 2, saying what is wrong.
    let (code, _, err) = mimesis(&["explain", "--rules", &r, "--kb", &kb, "path(a"]);
    assert_eq!(code, 2);
    assert!(err.contains("bad query `path(a`") && err.contains("1 error in the query"), "{err}");
    let (code, _, err) = mimesis(&["explain", "--rules", &r, "--kb", &kb, "pth(a, b)"]);
    assert_eq!(code, 2);
    assert!(err.contains("did you mean `path`?"), "{err}");
}

#[test]
fn aggregates_run_and_query_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let program = ".decl weight(item: symbol, kg: number)\n.input weight\n\
        .decl load(n: number, kg: number)\n.output load\n\
        load(N, S) :- N = count : { weight(_, _) }, S = sum K : { weight(I, K) }.\n\
        lightest(I) :- weight(I, K), K = min L : { weight(J, L) }.\n";
    std::fs::write(d.join("p.rules"), program).unwrap();
    std::fs::write(d.join("weight.facts"), "apple\t0.2\nbolt\t0.2\nbrick\t2\n").unwrap();
    let (p, out) = (d.join("p.rules").display().to_string(), d.join("out").display().to_string());
    let (code, _, err) = mimesis(&["run", &p, "--output", &out]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(d.join("out/load.facts")).unwrap(), "3\t2.4\n");
    let rules = d.display().to_string();
    let (code, json, err) = mimesis(&["query", "--rules", &rules, "lightest(I)", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["bindings"].as_array().unwrap().len(), 2, "{json}");
    assert_eq!(v["bindings"][0]["vars"]["I"], "apple");
    // Recursion through an aggregate: refused at load, file:line:col, exit 2.
    std::fs::write(d.join("p.rules"), "e(a, b).\np(X, N) :- e(X, _), N = count : { p(X, _) }.\n")
        .unwrap();
    let (code, _, err) = mimesis(&["run", &p, "--output", &out]);
    assert_eq!(code, 2);
    assert!(err.contains("p.rules:2:25"), "{err}");
    assert!(err.contains("recursion through an aggregate"), "{err}");
    // A sum out of range: an error at the aggregate, exit 2, no output written.
    std::fs::write(
        d.join("p.rules"),
        ".decl s/1\n.output s\nw(a, N) :- N = 2000000000000000 * 1000.\n\
         w(b, N) :- N = 2000000000000000 * 1001.\ns(S) :- S = sum W : { w(X, W) }.\n",
    )
    .unwrap();
    let (code, _, err) = mimesis(&["run", &p, "--output", &out]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("p.rules:5:13: overflow"), "{err}");
}

/// A chain of 100,000 `.input` edges: reachability from its start (100,000 facts, one new a
/// round) finishes; the full closure (5·10⁹ pairs) stops at the derivation bound with exit 2,
/// naming the flag that raises it, and writes nothing.
#[test]
fn a_closure_over_100k_facts_finishes_or_stops_at_the_derivation_bound() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let edges: String = (0..100_000).map(|i| format!("n{i}\tn{}\n", i + 1)).collect();
    std::fs::write(d.join("e.facts"), edges).unwrap();
    std::fs::write(
        d.join("reach.rules"),
        ".decl e(x: symbol, y: symbol)\n.input e\n.output reach\n\
         reach(n0).\nreach(Y) :- reach(X), e(X, Y).\n",
    )
    .unwrap();
    std::fs::write(
        d.join("closure.rules"),
        ".decl e(x: symbol, y: symbol)\n.input e\n.output path\n\
         path(X, Y) :- e(X, Y).\npath(X, Z) :- path(X, Y), e(Y, Z).\n",
    )
    .unwrap();
    let s = |p: &Path| p.display().to_string();
    let out = d.join("out");
    let (code, _, err) =
        mimesis(&["run", &s(&d.join("reach.rules")), "--facts", &s(d), "--output", &s(&out)]);
    assert_eq!(code, 0, "{err}");
    let reach = std::fs::read_to_string(out.join("reach.facts")).unwrap();
    assert_eq!(reach.lines().count(), 100_001);
    assert!(reach.lines().any(|l| l == "n100000"));
    let (code, stdout, err) = mimesis(&[
        "run",
        &s(&d.join("closure.rules")),
        "--facts",
        &s(d),
        "--output",
        &s(&out),
        "--max-derivations",
        "1000000",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("more than 1000000") && err.contains("--max-derivations"), "{err}");
    assert!(!err.contains("panicked") && stdout.is_empty(), "{err}");
    assert!(!out.join("path.facts").exists());
}

#[test]
fn run_needs_no_flags_past_the_tight_bounds_which_query_keeps() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let nums = |n: usize| (0..n).map(|i| format!("{i}\n")).collect::<String>();
    std::fs::write(d.join("a.facts"), nums(1500)).unwrap();
    std::fs::write(d.join("b.facts"), nums(1500)).unwrap();
    // 2,251,500 derivations (past the tight default of 2,000,000) for 1,500 facts: each `q`
    // fact derived again with every `b`.
    std::fs::write(
        d.join("q.rules"),
        ".decl a(x: number)\n.decl b(x: number)\n.input a, b\n.output q\n\
         q(X) :- a(X).\nq(X) :- q(X), b(Y).\n",
    )
    .unwrap();
    let s = |p: &Path| p.display().to_string();
    let out = d.join("out");
    let (code, _, err) =
        mimesis(&["run", &s(&d.join("q.rules")), "--facts", &s(d), "--output", &s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(out.join("q.facts")).unwrap().lines().count(), 1500);
    // An explicit bound still holds in `run`.
    let (code, _, err) = mimesis(&[
        "run",
        &s(&d.join("q.rules")),
        "--facts",
        &s(d),
        "--output",
        &s(&out),
        "--max-derivations",
        "100000",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("more than 100000") && err.contains("--max-derivations"), "{err}");
    // Asking the relation keeps the tight default: the same evaluation is refused there.
    let (code, _, err) = mimesis(&["query", "--rules", &s(d), "--facts", &s(d), "q(X)"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("more than 2000000") && err.contains("--max-derivations"), "{err}");
}

#[test]
fn a_task_whose_witnesses_pass_the_derivation_bound_is_refused_not_enumerated() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, kb, scene) = setup(tmp.path());
    let rules = tmp.path().join("cross");
    std::fs::create_dir_all(&rules).unwrap();
    std::fs::write(
        rules.join("t.rules"),
        "task t(X) :- object(X), object(Y), object(Z), object(W), Y != Z => reach(X).\n",
    )
    .unwrap();
    let r = rules.display().to_string();
    let args = ["query", "--rules", &r, "--kb", &kb, "--scene", &scene, "t(X)"];
    let (code, out, err) = mimesis(&[&args[..], &["--max-derivations", "10"]].concat());
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("more than 10") && err.contains("--max-derivations"), "{err}");
    assert!(out.is_empty(), "nothing answered: {out}");
    // Under the default bound the same query is answered.
    let (code, _, err) = mimesis(&args);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn an_evaluation_past_the_memory_bound_stops_with_exit_2_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let names: String = (0..2000).map(|i| format!("n{i}\n")).collect();
    std::fs::write(d.join("e.facts"), names).unwrap();
    // 2,000^4 bindings of a body whose head holds 2,000 facts: only the bindings grow.
    std::fs::write(
        d.join("cross.rules"),
        ".decl e(x: symbol)\n.input e\n.decl q(x: symbol)\n.output q\n\
         q(A) :- e(A), e(B), e(C), e(D), A != B, B != C, C != D.\n",
    )
    .unwrap();
    let s = |p: &Path| p.display().to_string();
    let out = d.join("out");
    let t = std::time::Instant::now();
    let (code, stdout, err) = mimesis(&[
        "run",
        &s(&d.join("cross.rules")),
        "--facts",
        &s(d),
        "--output",
        &s(&out),
        "--max-derivations",
        "1000000000000",
        "--max-memory",
        "200",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("more than 200 MiB") && err.contains("--max-memory"), "{err}");
    assert!(!err.contains("panicked") && stdout.is_empty(), "{err}");
    assert!(!out.join("q.facts").exists());
    // Stopped near the bound, not after the whole product (hours).
    assert!(t.elapsed().as_secs() < 60, "{:?}", t.elapsed());
}

#[test]
fn triggers_past_the_derivation_bound_are_refused_not_silently_dropped() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, kb, scene) = setup(tmp.path());
    let rules = tmp.path().join("wide");
    std::fs::create_dir_all(&rules).unwrap();
    std::fs::write(
        rules.join("t.rules"),
        "task t(X) :- object(X) => reach(X).\n\
         when object(X), object(Y), object(Z), Y != Z => t(X).\n",
    )
    .unwrap();
    let r = rules.display().to_string();
    let args = ["triggers", "--rules", &r, "--kb", &kb, "--scene", &scene];
    let (code, _, err) = mimesis(&args);
    assert_eq!(code, 0, "under the default bound they fire: {err}");
    let (code, out, err) = mimesis(&[&args[..], &["--max-derivations", "5"]].concat());
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("more than 5") && err.contains("--max-derivations"), "{err}");
}

#[test]
fn a_chain_of_100k_rules_is_evaluated_in_linear_time() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let n = 100_000;
    let mut text = String::from(".output p0\ne(a).\n");
    for i in 0..n {
        text += &format!("p{i}(X) :- p{}(X).\n", i + 1);
    }
    text += &format!("p{n}(X) :- e(X).\n");
    std::fs::write(d.join("chain.rules"), text).unwrap();
    let s = |p: &Path| p.display().to_string();
    let t = std::time::Instant::now();
    let (code, _, err) =
        mimesis(&["run", &s(&d.join("chain.rules")), "--output", &s(&d.join("out"))]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(d.join("out/p0.facts")).unwrap(), "a\n");
    // One stratum of 100,001 rounds: every round looking at every rule took hours.
    assert!(t.elapsed().as_secs() < 60, "{:?}", t.elapsed());
}

#[test]
fn wide_relations_run_query_and_explain_end_to_end() {
    // A 7-argument input relation closed recursively by a wide rule, through the CLI.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("w.rules"),
        ".decl e(a: symbol, b: symbol, c: number, d: number, e: number, f: number, g: symbol)\n\
         .input e\n.output w\n\
         w(A, B, C, D, E, F, G) :- e(A, B, C, D, E, F, G).\n\
         w(A, Z, C2, D, E, F, G) :- w(A, B, C, D, E, F, G), e(B, Z, C1, _, _, _, _), C2 = C + C1.\n",
    )
    .unwrap();
    std::fs::write(d.join("e.facts"), "a\tb\t1\t2\t3\t4\tx\nb\tc\t10\t0\t0\t0\ty\n").unwrap();
    let (p, out) = (d.join("w.rules").display().to_string(), d.join("out").display().to_string());
    let facts = d.display().to_string();
    let (code, _, err) = mimesis(&["run", &p, "--facts", &facts, "--output", &out]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read_to_string(d.join("out/w.facts")).unwrap(),
        "a\tb\t1\t2\t3\t4\tx\na\tc\t11\t2\t3\t4\tx\nb\tc\t10\t0\t0\t0\ty\n"
    );
    let rules = d.display().to_string();
    let (code, json, err) =
        mimesis(&["query", "--rules", &rules, "w(a, B, C, D, E, F, G)", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let b = &v["bindings"][1]["vars"];
    assert_eq!(
        (b["B"].as_str(), b["C"].as_i64(), b["G"].as_str()),
        (Some("c"), Some(11), Some("x"))
    );
    let (code, _, err) = mimesis(&["query", "--rules", &rules, "w(a, B)"]);
    assert_eq!(code, 2);
    assert!(err.contains("relation `w` has 7 arguments"), "{err}");
    // The proof of a wide fact: its wide rule, the wide fact below it, the input tuple.
    let (code, out, err) =
        mimesis(&["explain", "--rules", &rules, "w(a, c, 11, 2, 3, 4, x)", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let p = &v["proof"];
    assert_eq!(p["how"], "derived");
    assert!(p["rule"].as_str().unwrap().ends_with("w.rules:5:1"), "{p}");
    let facts: Vec<&str> =
        p["premises"].as_array().unwrap().iter().map(|x| x["fact"].as_str().unwrap()).collect();
    assert_eq!(facts[..2], ["w(a, b, 1, 2, 3, 4, x)", "e(b, c, 10, 0, 0, 0, y)"]);
    assert_eq!(p["premises"][0]["premises"][0]["fact"], "e(a, b, 1, 2, 3, 4, x)");
    assert_eq!(p["premises"][1]["how"], "input");
}

/// A task of 16 parameters and 44 variables, built-ins only (no kb needed), and a trigger of
/// 16 variables calling it.
const WIDE_TASK: &str = "
task pair16(A, B, WA, LA, WB, LB, D, G, DX, DY, N, S, T, U, V, W) :-
    object(A), object(B), left_of(A, B), near(A, B), width(A, WA), length(A, LA),
    width(B, WB), length(B, LB), distance(A, B, D), gap(A, B, G), offset(A, B, DX, DY),
    N = count : { near(A, _) }, S = WA + WB, T = LA + LB, U = S + T, V = U * 2, W = V - D,
    object(C1), object(C2), object(C3), object(C4), object(C5), object(C6), object(C7),
    object(C8), object(C9), object(C10), object(C11), object(C12), object(C13), object(C14),
    object(C15), object(C16), object(C17), object(C18), object(C19), object(C20),
    object(C21), object(C22), object(C23), object(C24), object(C25), object(C26),
    object(C27), C1 = A, C2 = B, C3 = A, C4 = B, C5 = A, C6 = B, C7 = A, C8 = B, C9 = A,
    C10 = B, C11 = A, C12 = B, C13 = A, C14 = B, C15 = A, C16 = B, C17 = A, C18 = B,
    C19 = A, C20 = B, C21 = A, C22 = B, C23 = A, C24 = B, C25 = A, C26 = B, C27 = A
    => reach(A), grasp(A), transfer_relative(A, B, DX, DY, 0).
pair(A, B, WA, LA, WB, LB, D, G, DX, DY, N, S, T, U, V, W) :-
    object(A), object(B), left_of(A, B), near(A, B), width(A, WA), length(A, LA),
    width(B, WB), length(B, LB), distance(A, B, D), gap(A, B, G), offset(A, B, DX, DY),
    N = count : { near(A, _) }, S = WA + WB, T = LA + LB, U = S + T, V = U * 2, W = V - D.
when pair(A, B, WA, LA, WB, LB, D, G, DX, DY, N, S, T, U, V, W), D < 0.02
    => pair16(A, B, WA, LA, WB, LB, D, G, DX, DY, N, S, T, U, V, W).
";

#[test]
fn a_task_of_16_parameters_and_44_variables_runs_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, kb, scene) = setup(tmp.path());
    let rules = tmp.path().join("wide");
    std::fs::create_dir_all(&rules).unwrap();
    std::fs::write(rules.join("w.rules"), WIDE_TASK).unwrap();
    let r = rules.display().to_string();
    let q = "pair16(A, B, WA, LA, WB, LB, D, G, DX, DY, N, S, T, U, V, W)";
    let (code, out, err) = ask("query", (&r, &kb, &scene), &[q, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let bindings = v["bindings"].as_array().unwrap();
    // o2, o3 and o4 left to right, each near the others: three pairs, ranked by name (every
    // score is 1), every parameter bound.
    let pairs: Vec<(&str, &str)> = bindings
        .iter()
        .map(|b| (b["vars"]["A"].as_str().unwrap(), b["vars"]["B"].as_str().unwrap()))
        .collect();
    assert_eq!(pairs, [("o2", "o3"), ("o2", "o4"), ("o3", "o4")], "{out}");
    let b = &bindings[0]["vars"];
    assert_eq!(b.as_object().unwrap().len(), 16, "{b}");
    let num = |k: &str| b[k].as_str().unwrap().parse::<f64>().unwrap();
    assert!((num("W") - (num("V") - num("D"))).abs() < 1e-6, "{b}");
    let (dx, dy) = (b["DX"].as_str().unwrap(), b["DY"].as_str().unwrap());
    assert_eq!(bindings[0]["plan"][2], format!("transfer_relative(o2, o3, {dx}, {dy}, 0)"));
    // Its proof, every one of its 71 literals; and why not, with a constant no pair takes.
    let (code, out, err) = ask("explain", (&r, &kb, &scene), &[q, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["proof"]["fact"].as_str().unwrap().starts_with("pair16(o2, o3, 0.06, 0.1,"));
    assert_eq!(v["proof"]["premises"].as_array().unwrap().len(), 71, "{out}");
    assert_eq!(v["proof"]["premises"][3]["fact"], "near(o2, o3)");
    let q5 = "pair16(o5, B, WA, LA, WB, LB, D, G, DX, DY, N, S, T, U, V, W)";
    let (code, out, _) = ask("explain", (&r, &kb, &scene), &[q5, "--json"]);
    assert_eq!(code, 1, "{out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["explanation"]["literal"], "left_of(o5, B)", "{out}");
    // The trigger fires the 16-argument call once, for the pair under 2 cm.
    let (code, out, err) = ask("triggers", (&r, &kb, &scene), &["--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let f = &v["scenes"][0]["firings"];
    assert_eq!(f.as_array().map(Vec::len), Some(1), "{out}");
    assert_eq!(
        (f[0]["task"].as_str(), f[0]["args"].as_array().map(Vec::len)),
        (Some("pair16"), Some(16))
    );
    assert_eq!(
        (f[0]["args"][0].as_str(), f[0]["args"][15].as_str()),
        (Some("o2"), Some("0.465858"))
    );
    // A task of 17 parameters: exit 2 at its place.
    std::fs::write(
        rules.join("w.rules"),
        format!("{WIDE_TASK}task p17(A, B, C, D, E, F, G, H, I, J, K, L, M, N, O, P, Q) :-\n    pair(A, B, C, D, E, F, G, H, I, J, K, L, M, N, O, P), Q = A => reach(A).\n"),
    )
    .unwrap();
    let (code, _, err) = ask("query", (&r, &kb, &scene), &[q, "--json"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("the task `p17` has 17 parameters; a task takes at most 16")
            && err.contains("w.rules:20:6"),
        "{err}"
    );
}

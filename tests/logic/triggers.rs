//! Triggers end to end: firings with their grounding over a sequence of scenes, once per
//! binding through the monitor; scene-time warnings; `mimesis triggers` (exit 0 fired, 1
//! nothing fired, 2 bad input).

use std::path::Path;
use std::process::Command;

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;
use mimesis::logic::triggers::TriggerMonitor;
use mimesis::scene::{Hsv, Pose, Scene, SceneObject, Shape, Zone};

const RULES: &str = "anchored red/1, blue/1 in color.
task sort_into(X, Z) :- object(X), zone(Z), not in_zone(X, Z)
    => reach(X), grasp(X), transfer_zone(X, Z), release(X).
when red(X), not in_zone(X, red_bin) => sort_into(X, red_bin).
when blue(X), in_zone(X, inbox) => sort_into(X, blue_bin).
";

fn obj(id: &str, h: f64, x: f64, y: f64) -> SceneObject {
    SceneObject {
        id: id.into(),
        shape: Shape { a: 0.025, b: 0.025, m: 2.0 },
        pose: Pose { x, y, theta: 0.0 },
        color: Hsv { h, s: 0.85, v: 0.85 },
    }
}

fn zone(id: &str, x: f64, y: f64) -> Zone {
    Zone { id: id.into(), x, y, w: 0.16, h: 0.16, theta: 0.0 }
}

fn situation(objects: Vec<SceneObject>, zones: Vec<Zone>) -> Situation {
    Situation { scene: Scene { objects, zones, ..Scene::default() }, motions: Vec::new() }
}

fn concepts() -> EllipsoidConcepts {
    EllipsoidConcepts::default().with("color", "red", &[0.0, 0.85, 0.85], &[20.0, 0.4, 0.4]).with(
        "color",
        "blue",
        &[220.0, 0.85, 0.85],
        &[30.0, 0.4, 0.4],
    )
}

fn zones() -> Vec<Zone> {
    vec![zone("red_bin", 0.2, 0.6), zone("blue_bin", 1.0, 0.6), zone("inbox", 0.6, 0.2)]
}

#[test]
fn each_binding_fires_once_over_a_sequence_of_scenes() {
    let prog = Program::from_sources(&[("sort.rules".into(), RULES.into())]).unwrap();
    assert_eq!(prog.triggers().len(), 2);
    assert_eq!(prog.triggers()[0].task(), "sort_into");
    let c = concepts();
    let mut monitor = TriggerMonitor::new();
    // 1: a red object on the table and a blue one in the inbox: both fire.
    let s1 = situation(vec![obj("o1", 2.0, 0.5, 0.5), obj("o2", 220.0, 0.6, 0.2)], zones());
    let m = Model::build_for_triggers(&prog, &s1, &c).unwrap();
    let f = monitor.check(&m).unwrap();
    let calls: Vec<String> = f.iter().map(|f| f.call()).collect();
    assert_eq!(calls, ["sort_into(o1, red_bin)", "sort_into(o2, blue_bin)"]);
    assert_eq!(f[0].trigger, 0);
    assert_eq!(f[0].vars, [("X".to_string(), "o1".to_string())]);
    assert_eq!(f[0].source, "when red(X), not in_zone(X, red_bin) => sort_into(X, red_bin).");
    assert_eq!(f[0].location, "sort.rules:4:1");
    assert_eq!(f[0].grounding.len(), 1);
    assert_eq!(
        (f[0].grounding[0].symbol.as_str(), f[0].grounding[0].object.as_str()),
        ("red", "o1")
    );
    assert!((f[0].score - f[0].grounding[0].typicality).abs() < 1e-12 && f[0].score > 0.9);
    assert!(m.trigger_warnings().is_empty(), "{:?}", m.trigger_warnings());
    // The fired call is a query the same model answers, with its plan.
    let mut m = m;
    let a = m.query(&f[0].call(), Want::Limit(1)).unwrap();
    assert!(a.can_do);
    assert_eq!(a.bindings[0].plan[2], "transfer_zone(o1, red_bin)");
    // 2: the same scene again: nothing new.
    let m = Model::build_for_triggers(&prog, &s1, &c).unwrap();
    assert_eq!(m.firings().unwrap().len(), 2);
    assert!(monitor.check(&m).unwrap().is_empty());
    // 3: o1 sorted, o2 still in the inbox, a new red object o3 arrives: only o3 fires.
    let s3 = situation(
        vec![obj("o1", 2.0, 0.2, 0.6), obj("o2", 220.0, 0.6, 0.2), obj("o3", 355.0, 0.8, 0.4)],
        zones(),
    );
    let m = Model::build_for_triggers(&prog, &s3, &c).unwrap();
    let f = monitor.check(&m).unwrap();
    assert_eq!(f.iter().map(|f| f.call()).collect::<Vec<_>>(), ["sort_into(o3, red_bin)"]);
    // 4: o1 taken out of its bin again: its condition holds again, but it fired already.
    let m = Model::build_for_triggers(&prog, &s1, &c).unwrap();
    assert!(monitor.check(&m).unwrap().is_empty());
    assert!(monitor.has_fired(0, &["o1".into(), "red_bin".into()]));
    assert_eq!(monitor.fired().len(), 3);
}

#[test]
fn a_trigger_resting_on_a_dead_predicate_any_depth_below_is_said_never_to_fire() {
    // p0 needs the inbox; p1 needs p0; … p59 needs p58; one trigger on p59, one on a cycle
    // (no evidence of death), one on a predicate with a live second rule.
    let mut rules = String::from("p0(X) :- in_zone(X, inbox).\n");
    for i in 1..60 {
        rules += &format!("p{i}(X) :- p{}(X), object(X).\n", i - 1);
    }
    rules += "c(X) :- c(X), object(X).\nc(X) :- p59(X).\n";
    rules += "live(X) :- p59(X).\nlive(X) :- object(X).\n";
    rules += "task t(X) :- object(X) => reach(X).\n";
    rules += "when p59(X) => t(X).\nwhen c(X) => t(X).\nwhen live(X) => t(X).\n";
    let prog = Program::from_sources(&[("deep.rules".into(), rules)]).unwrap();
    let s = situation(vec![obj("o1", 220.0, 0.6, 0.2)], vec![zone("red_bin", 0.2, 0.6)]);
    let m = Model::build_for_triggers(&prog, &s, &concepts()).unwrap();
    let w = m.trigger_warnings();
    let dead: Vec<usize> = w.iter().map(|w| w.trigger).collect();
    // c is dead too: its only non-cyclic rule rests on p59.
    assert_eq!(dead, [0, 1], "{w:?}");
    let msg = &w[0].message;
    assert!(msg.contains("zone `inbox` is not one of the scene's zones (red_bin), which `p0` needs, which `p1` needs"), "{msg}");
    assert!(msg.contains("(54 more)") && msg.ends_with("which `p59` needs"), "{msg}");
    assert_eq!(m.firings().unwrap().len(), 1, "live(o1) fires");
}

#[test]
fn scene_time_warnings_name_the_missing_zone_and_concept() {
    let prog = Program::from_sources(&[("sort.rules".into(), RULES.into())]).unwrap();
    // No inbox in this scene: the second trigger can never fire here.
    let s = situation(vec![obj("o1", 220.0, 0.6, 0.2)], vec![zone("red_bin", 0.2, 0.6)]);
    let m = Model::build_for_triggers(&prog, &s, &concepts()).unwrap();
    let w = m.trigger_warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].trigger, 1);
    assert_eq!(w[0].location, "sort.rules:5:1");
    assert!(
        w[0].message.contains("zone `inbox` is not one of the scene's zones (red_bin)"),
        "{}",
        w[0].message
    );
    // The blue bin is missing but the inbox is there: the second trigger fires into nowhere.
    let s = situation(
        vec![obj("o1", 220.0, 0.6, 0.2)],
        vec![zone("red_bin", 0.2, 0.6), zone("inbox", 0.6, 0.2)],
    );
    let m = Model::build_for_triggers(&prog, &s, &concepts()).unwrap();
    let w = m.trigger_warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].trigger, 1);
    assert!(w[0].message.contains("fires `sort_into`, whose plan carries an object into zone `blue_bin`, not one of the scene's zones (red_bin, inbox)"), "{}", w[0].message);
    assert_eq!(m.firings().unwrap().len(), 1);
    // A kb without `blue`: the second trigger can never fire; the first still can.
    let c =
        EllipsoidConcepts::default().with("color", "red", &[0.0, 0.85, 0.85], &[20.0, 0.4, 0.4]);
    let s = situation(vec![obj("o1", 2.0, 0.6, 0.2)], zones());
    let m = Model::build_for_triggers(&prog, &s, &c).unwrap();
    let w = m.trigger_warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].message.contains("concept `blue` not in kb (domain color)"), "{}", w[0].message);
    assert_eq!(m.firings().unwrap().len(), 1);
    // A model built for one task does not derive what the triggers need: said, not guessed.
    let m = Model::build_for(&prog, &s, &c, Some(&["sort_into"])).unwrap();
    assert!(m.firings().unwrap().is_empty());
    let w = m.trigger_warnings();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w.iter().all(|w| w.message.starts_with("not evaluated")), "{w:?}");
}

#[test]
fn odd_ids_are_quoted_in_the_call() {
    let prog = Program::from_sources(&[(
        "t.rules".into(),
        "task take(X) :- object(X) => reach(X).\nwhen object(X) => take(X).\n".into(),
    )])
    .unwrap();
    let s = situation(vec![obj("Box-1", 2.0, 0.5, 0.5)], Vec::new());
    let mut m = Model::build_for_triggers(&prog, &s, &concepts()).unwrap();
    let f = m.firings().unwrap();
    assert_eq!(f[0].call(), "take('Box-1')");
    assert!(m.query(&f[0].call(), Want::All).unwrap().can_do);
}

fn mimesis(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn write_scene(path: &Path, objects: Vec<SceneObject>) {
    let s = Scene { objects, zones: zones(), ..Scene::default() };
    std::fs::write(path, serde_json::to_string(&s).unwrap()).unwrap();
}

#[test]
fn cli_lists_new_firings_per_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let (rules, kb) = (tmp.path().join("rules"), tmp.path().join("kb"));
    std::fs::create_dir_all(&rules).unwrap();
    std::fs::create_dir_all(&kb).unwrap();
    // No concepts in this kb: built-in predicates only.
    std::fs::write(
        rules.join("t.rules"),
        "task sort_into(X, Z) :- object(X), zone(Z) => reach(X), transfer_zone(X, Z).
when object(X), in_zone(X, inbox) => sort_into(X, blue_bin).
when object(X), in_zone(X, nowhere) => sort_into(X, blue_bin).\n",
    )
    .unwrap();
    let (s1, s2) = (tmp.path().join("s1.json"), tmp.path().join("s2.json"));
    write_scene(&s1, vec![obj("o1", 2.0, 0.5, 0.5)]);
    write_scene(&s2, vec![obj("o1", 2.0, 0.6, 0.2), obj("o2", 220.0, 0.62, 0.22)]);
    let p = |p: &Path| p.display().to_string();
    let (r, k, a, b) = (p(&rules), p(&kb), p(&s1), p(&s2));
    let base = ["triggers", "--rules", &r, "--kb", &k];
    // Nothing fires in s1: exit 1, a warning about the zone `nowhere` on stderr.
    let (code, out, err) = mimesis(&[&base[..], &["--scene", &a]].concat());
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("no new firing"), "{out}");
    assert!(err.contains("zone `nowhere` is not one of the scene's zones"), "{err}");
    // s1, s2, s2 again: two firings at s2, none repeated.
    let (code, out, err) =
        mimesis(&[&base[..], &["--scene", &a, "--scene", &b, "--scene", &b, "--json"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["version"], 1);
    assert_eq!(v["triggers"], 2);
    assert_eq!(v["fired"], 2);
    let scenes = v["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 3);
    assert_eq!(scenes[0]["firings"].as_array().unwrap().len(), 0);
    let f = scenes[1]["firings"].as_array().unwrap();
    assert_eq!(f.len(), 2);
    assert_eq!(f[0]["task"], "sort_into");
    assert_eq!(f[0]["args"], serde_json::json!(["o1", "blue_bin"]));
    assert_eq!(f[0]["vars"], serde_json::json!({"X": "o1"}));
    assert_eq!(f[0]["trigger"], 0);
    assert!(f[0]["location"].as_str().unwrap().ends_with("t.rules:2:1"));
    assert_eq!(f[0]["source"], "when object(X), in_zone(X, inbox) => sort_into(X, blue_bin).");
    assert_eq!(scenes[2]["firings"].as_array().unwrap().len(), 0);
    assert_eq!(scenes[1]["warnings"][0]["trigger"], 1);
    // Rules without triggers, a trigger calling an unknown task: bad input, exit 2.
    std::fs::write(rules.join("t.rules"), "task t(X) :- object(X) => reach(X).\n").unwrap();
    let (code, _, err) = mimesis(&[&base[..], &["--scene", &a]].concat());
    assert_eq!(code, 2);
    assert!(err.contains("define no trigger"), "{err}");
    std::fs::write(
        rules.join("t.rules"),
        "task t(X) :- object(X) => reach(X).\nwhen object(X), X != X => t(X).\nwhen object(X) => tt(X).\n",
    )
    .unwrap();
    let (code, _, err) = mimesis(&[&base[..], &["--scene", &a]].concat());
    assert_eq!(code, 2);
    assert!(err.contains("trigger can never fire: `X != X` is always false"), "{err}");
    assert!(err.contains("unknown task `tt/1` in a trigger"), "{err}");
    assert!(err.contains("did you mean `t`?"), "{err}");
}

/// The shipped standing order (rules/sorting.rules): each colour's object outside its bin is
/// carried there, where the bin exists; a bin the scene lacks makes its trigger dead, named.
#[test]
fn the_shipped_sorting_triggers_fire_only_where_the_bin_is() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let prog = Program::load_dirs(&root.join("rules"), &root.join("no-kb")).unwrap();
    let c = concepts().with("color", "green", &[120.0, 0.85, 0.85], &[30.0, 0.4, 0.4]).with(
        "color",
        "yellow",
        &[55.0, 0.85, 0.85],
        &[15.0, 0.4, 0.4],
    );
    // A red object outside the red bin, a blue one inside the blue bin; no green bin.
    let s = situation(
        vec![obj("o1", 2.0, 0.5, 0.5), obj("o2", 220.0, 1.0, 0.6)],
        vec![zone("red_bin", 0.2, 0.6), zone("blue_bin", 1.0, 0.6)],
    );
    let m = Model::build_for_triggers(&prog, &s, &c).unwrap();
    let calls: Vec<String> = m.firings().unwrap().iter().map(|f| f.call()).collect();
    assert_eq!(calls, ["put_in_zone(o1, red_bin)"]);
    let w = m.trigger_warnings();
    let green = w.iter().find(|w| w.message.contains("green_bin"));
    let green = green.unwrap_or_else(|| panic!("no warning names green_bin: {w:?}"));
    assert!(
        green.message.contains(
            "can never fire in this scene: zone `green_bin` is not one of the scene's zones (red_bin, blue_bin)"
        ),
        "{}",
        green.message
    );
    assert!(!w.iter().any(|w| w.message.contains("fires `put_in_zone`")), "{w:?}");
}

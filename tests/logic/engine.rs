//! End-to-end checks of the logic engine on small programs and scenes.

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::{facts_of, Want};
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;
use mimesis::scene::{Hsv, Pose, Scene, SceneObject, Shape};

fn obj(id: &str, x: f64, y: f64, h: f64, a: f64, b: f64, m: f64) -> SceneObject {
    SceneObject {
        id: id.into(),
        shape: Shape { a, b, m },
        pose: Pose { x, y, theta: 0.0 },
        color: Hsv { h, s: 0.85, v: 0.9 },
    }
}

fn concepts() -> EllipsoidConcepts {
    EllipsoidConcepts::default()
        .with("color", "red", &[0.0, 0.85, 0.9], &[20.0, 0.4, 0.4])
        .with("color", "yellow", &[55.0, 0.85, 0.9], &[20.0, 0.4, 0.4])
        .with("shape", "rectangle", &[2.0, 10f64.ln(), 0.04], &[1.0, 1.5, 0.04])
}

fn prog(src: &str) -> Program {
    match Program::from_sources(&[("t.rules".into(), src.into())]) {
        Ok(p) => p,
        Err(d) => panic!("{d}"),
    }
}

const PAPER: &str = "
anchored red/1, yellow/1 in color.
anchored rectangle/1 in shape.
graspable(X) :- object(X), rectangle(X).
reach_chain(X, Y) :- near(X, Y).
reach_chain(X, Z) :- reach_chain(X, Y), near(Y, Z).
lonely(X) :- object(X), not near(X, _).
task place_next_to(Obj, Ref) :- yellow(Obj), graspable(Obj), red(Ref), rectangle(Ref), Obj != Ref
    => reach(Obj), grasp(Obj), transfer_relative(Obj, Ref).
";

fn scene() -> Situation {
    let scene = Scene {
        objects: vec![
            obj("o1", 0.3, 0.3, 55.0, 0.06, 0.03, 10.0),
            obj("o2", 0.6, 0.3, 2.0, 0.05, 0.025, 10.0),
            obj("o3", 0.64, 0.37, 200.0, 0.03, 0.03, 2.0),
            obj("o4", 0.9, 0.6, 350.0, 0.03, 0.03, 2.0),
        ],
        ..Scene::default()
    };
    Situation { scene, motions: Vec::new() }
}

#[test]
fn paper_task_binds_yellow_rectangle_next_to_red_rectangle() {
    let p = prog(PAPER);
    let c = concepts();
    let mut m = Model::build(&p, &scene(), &c).unwrap();
    let a = m.query("place_next_to(A, B)", Want::All).unwrap();
    assert!(a.can_do, "{}", a.to_json());
    assert_eq!(a.bindings.len(), 1);
    assert_eq!(
        a.bindings[0].vars,
        vec![("A".to_string(), "o1".to_string()), ("B".to_string(), "o2".to_string())]
    );
    assert_eq!(a.bindings[0].plan, vec!["reach(o1)", "grasp(o1)", "transfer_relative(o1, o2)"]);
    let g = &a.bindings[0].grounding;
    assert_eq!(g.len(), 4, "{g:?}");
    let product: f64 = g.iter().map(|x| x.typicality).product();
    assert!((a.bindings[0].score - product).abs() < 1e-9, "{} vs {product}", a.bindings[0].score);
    use mimesis::logic::query::StepArg;
    assert_eq!(a.bindings[0].steps[2].action, "transfer_relative");
    assert_eq!(
        a.bindings[0].steps[2].args,
        vec![StepArg::Symbol("o1".into()), StepArg::Symbol("o2".into())]
    );
    let e = m.query("place_next_to(A, B)", Want::Exists).unwrap();
    assert_eq!(e.bindings, a.bindings);
    let chain = facts_of(&m, "reach_chain");
    assert!(chain.iter().any(|(t, _)| t == &["o2", "o3"]));
    assert!(chain.iter().any(|(t, _)| t == &["o2", "o2"]));
    let lonely = facts_of(&m, "lonely");
    assert_eq!(lonely.iter().map(|x| x.0[0].as_str()).collect::<Vec<_>>(), vec!["o1", "o4"]);
}

#[test]
fn cannot_gives_explanation_with_near_misses() {
    let p = prog(PAPER);
    let c = concepts();
    let mut s = scene();
    s.scene.objects.retain(|o| o.id != "o2");
    let mut m = Model::build(&p, &s, &c).unwrap();
    let a = m.query("place_next_to(A, B)", Want::All).unwrap();
    assert!(!a.can_do);
    assert!(a.needs_demonstration);
    let e = a.explanation.clone().unwrap();
    assert_eq!(e.literal, "rectangle(B)", "{}", a.to_json());
    assert_eq!(e.survivors, 1);
    assert!(!e.closest.is_empty());
    assert!(
        e.closest.iter().any(|n| n.missing == vec!["rectangle(o4)".to_string()]),
        "{}",
        a.to_json()
    );
}

#[test]
fn load_time_concept_check_points_at_the_declaration() {
    let p = prog("anchored yelow/1 in color.\nanchored rectangle/1 in shape.\nt(X) :- yelow(X), rectangle(X).\n");
    let err = p.check_concepts(&concepts(), None).unwrap_err();
    assert_eq!(err.items.len(), 1);
    let text = err.to_string();
    assert!(
        text.contains("concept `yelow` not in kb")
            && text.contains("t.rules:1:10")
            && text.contains("did you mean `yellow`?"),
        "{text}"
    );
}

#[test]
fn grounding_lists_what_a_symbol_holds_for() {
    let p = prog(PAPER);
    let c = concepts();
    let m = Model::build(&p, &scene(), &c).unwrap();
    let g = m.ground("red", &c).unwrap();
    assert_eq!(g["domain"], "color");
    let holds: Vec<&str> =
        g["holds_for"].as_array().unwrap().iter().map(|x| x["object"].as_str().unwrap()).collect();
    assert_eq!(holds, vec!["o2", "o4"]);
    assert!(g["prototype"].is_array());
    assert!(m.ground("graspable", &c).is_none());
}

#[test]
fn build_for_derives_only_what_the_task_needs() {
    let p = prog(PAPER);
    let c = concepts();
    let mut m = Model::build_for(&p, &scene(), &c, Some(&["place_next_to"])).unwrap();
    assert!(facts_of(&m, "reach_chain").is_empty());
    assert!(!facts_of(&m, "graspable").is_empty());
    assert!(m.query("place_next_to(A, B)", Want::All).unwrap().can_do);
}

#[test]
fn a_model_without_kept_derivations_gives_the_same_facts_and_elided_proofs() {
    let src = "edge(a, b). edge(b, c). edge(c, d).\n\
               path(X, Y) :- edge(X, Y).\n\
               path(X, Z) :- path(X, Y), edge(Y, Z).\n";
    let keep = prog(src);
    let mut lean = prog(src);
    lean.set_keep_derivations(false);
    let c = concepts();
    let a = Model::build(&keep, &Situation::default(), &c).unwrap();
    let b = Model::build(&lean, &Situation::default(), &c).unwrap();
    let path = keep.pred_id("path").unwrap();
    assert_eq!(a.relation_tsv(path), b.relation_tsv(path));
    assert_eq!(a.relation_tsv(path).lines().count(), 6);
    let args = ["a".to_string(), "d".to_string()];
    assert_eq!(a.proof("path", &args).unwrap().how, "derived");
    assert_eq!(b.proof("path", &args).unwrap().how, "elided");
    // A fact written in the rules is a rule without a body: elided too.
    let e = ["a".to_string(), "b".to_string()];
    assert_eq!(a.proof("edge", &e).unwrap().how, "derived");
    assert_eq!(b.proof("edge", &e).unwrap().how, "elided");
    assert!(b.proof("path", &["d".to_string(), "a".to_string()]).is_none());
}

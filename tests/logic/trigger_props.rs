//! Property tests of triggers on random programs and scenes: a trigger's firings are exactly
//! the bindings of the same condition asked as a task; a trigger refused as "can never fire"
//! indeed has no binding in any scene; the monitor passes each (trigger, binding) once, at the
//! first scene where it holds; printed triggers parse back to what was printed.

use std::collections::{BTreeMap, BTreeSet};

use mimesis::logic::ast::Item;
use mimesis::logic::diag::DiagKind;
use mimesis::logic::model::Model;
use mimesis::logic::parse::parse_file;
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;
use mimesis::logic::triggers::TriggerMonitor;
use mimesis::scene::{Hsv, Pose, Scene, SceneObject, Shape, Zone};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const VARS: [&str; 3] = ["X", "Y", "Z"];

const BASE: &str = "anchored c0/1, c1/1 in color.
small(X) :- width(X, W), W < 0.05.
boxed(X) :- in_zone(X, z1).
boxed(X) :- in_zone(X, z2), c0(X).
task t1(A) :- object(A) => reach(A).
task t2(A, B) :- object(A), object(B) => reach(A), transfer_relative(A, B).
";

fn pick<'a>(rng: &mut ChaCha8Rng, xs: &[&'a str]) -> &'a str {
    xs[rng.gen_range(0..xs.len())]
}

/// A random positive-or-test literal over the variables.
fn literal(rng: &mut ChaCha8Rng) -> String {
    let v = |rng: &mut ChaCha8Rng| pick(rng, &VARS).to_string();
    match rng.gen_range(0..11) {
        0 => format!("c0({})", v(rng)),
        1 => format!("c1({})", v(rng)),
        2 => format!("small({})", v(rng)),
        3 => format!("boxed({})", v(rng)),
        4 => format!("near({}, {})", v(rng), v(rng)),
        5 => format!("left_of({}, {})", v(rng), v(rng)),
        6 => format!("in_zone({}, {})", v(rng), pick(rng, &["z1", "z2", "z3"])),
        7 => format!("not c0({})", v(rng)),
        8 => {
            // Two distinct variables: `X != X` is refused at load (it can never hold).
            let i = rng.gen_range(0..3);
            format!("{} != {}", VARS[i], VARS[(i + rng.gen_range(1..3)) % 3])
        }
        9 => format!("not boxed({})", v(rng)),
        _ => format!("distance({}, {}, D), D < 0.2", v(rng), v(rng)),
    }
}

/// A safe random condition: literals, then `object(V)` for each variable used.
fn condition(rng: &mut ChaCha8Rng) -> Vec<String> {
    let mut body: Vec<String> = (0..rng.gen_range(1..=3)).map(|_| literal(rng)).collect();
    let text = body.join(" ");
    for v in VARS {
        if text.contains(v) {
            body.push(format!("object({v})"));
        }
    }
    let k = rng.gen_range(0..body.len());
    body.rotate_right(k);
    // Past 12 variables the condition runs on the wide binding: measures of one of its
    // variables (one value each, scoring 1), so its bindings are those without them.
    if rng.gen_bool(0.3) {
        let v = vars_of(&body)[0];
        body.extend((0..12).map(|i| format!("width({v}, Q{i})")));
    }
    body
}

fn vars_of(body: &[String]) -> Vec<&'static str> {
    let text = body.join(" ");
    VARS.iter().copied().filter(|v| text.contains(v)).collect()
}

/// A trigger on a random condition with a call of t1 or t2 (variables of the body or `o1`),
/// and the same condition as a task `probe` whose parameters are the call's variables.
fn trigger_and_probe(seed: u64) -> (String, Vec<String>, Vec<&'static str>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let body = condition(&mut rng);
    let vs = vars_of(&body);
    let arg = |rng: &mut ChaCha8Rng| {
        if vs.is_empty() || rng.gen_bool(0.15) {
            "o1".to_string()
        } else {
            vs[rng.gen_range(0..vs.len())].to_string()
        }
    };
    let call: Vec<String> = (0..rng.gen_range(1..=2)).map(|_| arg(&mut rng)).collect();
    let mut params: Vec<&'static str> = Vec::new();
    for c in &call {
        if let Some(v) = VARS.iter().find(|v| **v == c.as_str()) {
            if !params.contains(v) {
                params.push(v);
            }
        }
    }
    let task = if call.len() == 1 { "t1" } else { "t2" };
    let text = format!(
        "{BASE}when {} => {task}({}).\ntask probe({}) :- {} => reach(o1).\n",
        body.join(", "),
        call.join(", "),
        params.join(", "),
        body.join(", ")
    );
    (text, call, params)
}

fn scene(seed: u64) -> Situation {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7219);
    let n = rng.gen_range(2..=6);
    let hues = [0.0, 10.0, 55.0, 120.0, 350.0];
    let objects = (0..n)
        .map(|i| {
            let a = rng.gen_range(0.015..0.04);
            SceneObject {
                id: format!("o{}", i + 1),
                shape: Shape { a, b: a * rng.gen_range(0.5..1.0), m: rng.gen_range(1.5..8.0) },
                pose: Pose {
                    x: rng.gen_range(0.1..0.5),
                    y: rng.gen_range(0.1..0.4),
                    theta: rng.gen_range(-1.5..1.5),
                },
                color: Hsv {
                    h: hues[rng.gen_range(0..hues.len())],
                    s: rng.gen_range(0.5..1.0),
                    v: 0.8,
                },
            }
        })
        .collect();
    let mut zones = Vec::new();
    for (id, x) in [("z1", 0.2), ("z2", 0.4)] {
        if rng.gen_bool(0.7) {
            zones.push(Zone { id: id.into(), x, y: 0.25, w: 0.2, h: 0.3, theta: 0.0 });
        }
    }
    Situation { scene: Scene { objects, zones, ..Scene::default() }, motions: Vec::new() }
}

fn concepts() -> EllipsoidConcepts {
    EllipsoidConcepts::default().with("color", "c0", &[0.0, 0.8, 0.8], &[25.0, 0.5, 0.5]).with(
        "color",
        "c1",
        &[60.0, 0.8, 0.8],
        &[80.0, 0.6, 0.6],
    )
}

/// A condition with comparisons among variables and constants, often unsatisfiable.
fn comparisons(seed: u64) -> Vec<String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let term = |rng: &mut ChaCha8Rng| -> String {
        match rng.gen_range(0..6) {
            0 | 1 => pick(rng, &["X", "Y", "W"]).to_string(),
            2 => pick(rng, &["a", "b", "o1"]).to_string(),
            _ => format!("{:.2}", rng.gen_range(-1.0..1.0)),
        }
    };
    let ops = ["=", "!=", "<", "<=", ">", ">="];
    let mut body = vec!["object(X)".to_string(), "width(X, W)".to_string()];
    for _ in 0..rng.gen_range(1..=3) {
        body.push(format!("{} {} {}", term(&mut rng), pick(&mut rng, &ops), term(&mut rng)));
    }
    body.push("object(Y)".into());
    let k = rng.gen_range(0..body.len());
    body.rotate_right(k);
    // Past 12 variables the condition runs on the wide binding: measures of one of its
    // variables (one value each, scoring 1), so its bindings are those without them.
    if rng.gen_bool(0.3) {
        let v = vars_of(&body)[0];
        body.extend((0..12).map(|i| format!("width({v}, Q{i})")));
    }
    body
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn firings_are_the_bindings_of_the_condition(seed in any::<u64>()) {
        let (text, call, params) = trigger_and_probe(seed);
        let prog = Program::from_sources(&[("random.rules".into(), text.clone())])
            .map_err(|d| TestCaseError::fail(format!("{d}\n{text}")))?;
        prop_assert_eq!(prog.triggers().len(), 1);
        let c = concepts();
        for k in 0..3 {
            let sit = scene(seed.wrapping_add(k));
            let mut full = Model::build(&prog, &sit, &c).unwrap();
            let lean = Model::build_for_triggers(&prog, &sit, &c).unwrap();
            let firings = lean.firings().unwrap();
            prop_assert_eq!(&firings, &full.firings().unwrap(), "{}", text);
            let q = if params.is_empty() { "probe".to_string() } else { format!("probe({})", params.join(", ")) };
            let answer = full.query(&q, Want::All).unwrap();
            let mut want: BTreeMap<Vec<String>, f64> = BTreeMap::new();
            for b in &answer.bindings {
                let val: BTreeMap<&str, &str> = b.vars.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
                let args: Vec<String> = call.iter().map(|a| val.get(a.as_str()).map_or(a.clone(), |v| v.to_string())).collect();
                want.insert(args, b.score);
            }
            let got: BTreeMap<Vec<String>, f64> = firings.iter().map(|f| (f.args.clone(), f.score)).collect();
            prop_assert_eq!(got.len(), firings.len(), "duplicate firings\n{}", text);
            prop_assert_eq!(got.keys().collect::<Vec<_>>(), want.keys().collect::<Vec<_>>(), "{}", text);
            for (k, s) in &got {
                prop_assert!((s - want[k]).abs() < 1e-9, "score {} vs {}\n{}", s, want[k], text);
            }
            for f in &firings {
                prop_assert_eq!(f.trigger, 0);
                prop_assert!(f.source.starts_with("when ") && f.source.ends_with('.'));
                prop_assert!(f.location.starts_with("random.rules:"));
                // The fired call is a query of the called task the same model answers.
                prop_assert!(lean.program().task(&f.task).is_some());
                let mut m = Model::build_for_triggers(&prog, &sit, &c).unwrap();
                prop_assert!(m.query(&f.call(), Want::Exists).is_ok(), "{}", f.call());
            }
        }
    }

    #[test]
    fn a_trigger_refused_as_unsatisfiable_has_no_binding(seed in any::<u64>()) {
        let body = comparisons(seed).join(", ");
        let trig = format!("task t1(A) :- object(A) => reach(A).\nwhen {body} => t1(X).\n");
        let task = format!("task probe(X) :- {body} => reach(X).\n");
        match Program::from_sources(&[("t.rules".into(), trig.clone())]) {
            Ok(p) => prop_assert_eq!(p.triggers().len(), 1),
            Err(d) => {
                // Other refusals (unsafe variables) are not this property's business.
                if d.items.iter().all(|i| i.kind == DiagKind::Unsatisfiable) {
                    let prog = Program::from_sources(&[("p.rules".into(), task.clone())])
                        .map_err(|d| TestCaseError::fail(format!("{d}\n{task}")))?;
                    for k in 0..4 {
                        let mut m = Model::build(&prog, &scene(seed.wrapping_add(k)), &concepts()).unwrap();
                        let a = m.query("probe(X)", Want::All).unwrap();
                        prop_assert!(!a.can_do, "refused as never firing, yet {:?}\n{}", a.bindings, trig);
                    }
                }
            }
        }
        // `X != X` always makes it refused.
        let bad = format!("task t1(A) :- object(A) => reach(A).\nwhen {body}, X != X => t1(X).\n");
        let err = Program::from_sources(&[("b.rules".into(), bad)]).err();
        prop_assert!(err.is_some_and(|d| d.items.iter().any(|i| i.kind == DiagKind::Unsatisfiable || i.kind == DiagKind::UnsafeVariable)));
    }

    #[test]
    fn the_monitor_fires_each_binding_once_at_its_first_scene(seed in any::<u64>()) {
        let (text, _, _) = trigger_and_probe(seed);
        let text = format!("{text}when c0(X), object(Y), X != Y => t2(X, Y).\nwhen object(X), boxed(X) => t1(X).\n");
        let prog = Program::from_sources(&[("random.rules".into(), text.clone())])
            .map_err(|d| TestCaseError::fail(format!("{d}\n{text}")))?;
        let c = concepts();
        let mut monitor = TriggerMonitor::new();
        let mut seen: BTreeSet<(usize, Vec<String>)> = BTreeSet::new();
        for k in 0..5 {
            let m = Model::build_for_triggers(&prog, &scene(seed.wrapping_add(k % 3)), &c).unwrap();
            let all: BTreeSet<(usize, Vec<String>)> = m.firings().unwrap().into_iter().map(|f| (f.trigger, f.args)).collect();
            let new: Vec<(usize, Vec<String>)> = monitor.check(&m).unwrap().into_iter().map(|f| (f.trigger, f.args)).collect();
            let want: BTreeSet<_> = all.difference(&seen).cloned().collect();
            prop_assert_eq!(new.iter().cloned().collect::<BTreeSet<_>>(), want, "{}", text);
            prop_assert_eq!(new.len(), new.iter().collect::<BTreeSet<_>>().len());
            for key in &new {
                prop_assert!(monitor.has_fired(key.0, &key.1));
            }
            seen.extend(all);
        }
        prop_assert_eq!(monitor.fired().len(), seen.len());
    }

    #[test]
    fn printed_triggers_parse_back(seed in any::<u64>(), ws in prop::sample::select(vec![" ", "\n  ", " % c\n "])) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let body = condition(&mut rng);
        let n = rng.gen_range(0..=3);
        let args: Vec<String> = (0..n).map(|_| pick(&mut rng, &["X", "Y", "o1", "0.5", "'a b'"]).to_string()).collect();
        let call = if args.is_empty() { "go".to_string() } else { format!("go({})", args.join(", ")) };
        let text = format!("when{ws}{}{ws}=>{ws}{call}{ws}.{ws}% done.\n", body.join(&format!(",{ws}")));
        let (items, diags) = parse_file(&text, 0, mimesis::logic::ast::Dialect::Mimesis);
        prop_assert!(diags.is_empty(), "{:?}\n{}", diags, text);
        prop_assert_eq!(items.len(), 1);
        match &items[0] {
            Item::Trigger { body: b, call: c, more, span } => {
                // `distance(…, D), D < 0.2` is two literals.
                let n_lits: usize = body.iter().map(|l| 1 + usize::from(l.contains("D < "))).sum();
                prop_assert_eq!(b.len(), n_lits);
                prop_assert_eq!(&c.name, "go");
                prop_assert_eq!(c.args.len(), n);
                prop_assert!(more.is_empty());
                prop_assert_eq!(span.start, 0);
                // The span ends at the final dot: trailing comments are not the trigger's text.
                prop_assert!(text[span.clone()].ends_with('.'), "{:?}", &text[span.clone()]);
            }
            other => prop_assert!(false, "{:?}", other),
        }
    }
}

#[test]
fn random_triggers_are_not_trivial() {
    // The generator must give triggers that often fire and some that do not, or the
    // properties above would test little.
    let (mut fired, mut silent) = (0, 0);
    for seed in 0..60 {
        let (text, _, _) = trigger_and_probe(seed);
        let prog = Program::from_sources(&[("r".into(), text)]).unwrap();
        let m = Model::build(&prog, &scene(seed), &concepts()).unwrap();
        if m.firings().unwrap().is_empty() {
            silent += 1;
        } else {
            fired += 1;
        }
    }
    assert!(fired >= 15, "only {fired} of 60 triggers fire");
    assert!(silent >= 5, "only {silent} of 60 triggers are silent");
    let refused = (0..200)
        .filter(|&s| {
            let body = comparisons(s).join(", ");
            let t = format!("task t1(A) :- object(A) => reach(A).\nwhen {body} => t1(X).\n");
            Program::from_sources(&[("t".into(), t)])
                .err()
                .is_some_and(|d| d.items.iter().all(|i| i.kind == DiagKind::Unsatisfiable))
        })
        .count();
    assert!(refused >= 20, "only {refused} of 200 comparison triggers refused as never firing");
}

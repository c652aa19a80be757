//! Property tests: the crepe meta-interpreter (all bindings), the top-down search (`--exists`,
//! `--limit`) and the plain reference evaluator agree on random rule sets and scenes.

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::{facts_of, TaskEngine, Want};
use mimesis::logic::reference::evaluate;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;
use mimesis::logic::DiagKind;
use mimesis::scene::{Hsv, Pose, Scene, SceneObject, Shape};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const VARS: [&str; 3] = ["X", "Y", "Z"];
/// The predicates' arities: `p4` is wide (more than four arguments: the engine's wide path).
const ARITY: [usize; 5] = [1, 2, 1, 2, 6];

fn atom(rng: &mut ChaCha8Rng, name: &str, arity: usize) -> String {
    let args: Vec<&str> = (0..arity).map(|_| VARS[rng.gen_range(0..3)]).collect();
    format!("{name}({})", args.join(", "))
}

/// A random aggregate literal for a rule of `p{i}` (its own variables suffixed `k`): a count,
/// sum, min or max over a lower predicate (when there is one), a built-in or a concept,
/// compared to a constant; `X`, `Y`, `Z` inside are group keys.
fn aggregate(rng: &mut ChaCha8Rng, i: usize, k: usize) -> String {
    let key = VARS[rng.gen_range(0..3)];
    let lower = |rng: &mut ChaCha8Rng| {
        let j = rng.gen_range(0..i);
        let rest = ", _".repeat(ARITY[j].saturating_sub(2));
        if ARITY[j] == 1 {
            format!("p{j}(L{k})")
        } else if rng.gen_bool(0.5) {
            format!("p{j}({key}, L{k}{rest})")
        } else {
            format!("p{j}(L{k}, _{rest})")
        }
    };
    match rng.gen_range(0..6) {
        0 if i > 0 => format!("count : {{ {} }} >= {}", lower(rng), rng.gen_range(0..3)),
        1 if i > 0 => {
            format!(
                "N{k} = count : {{ {}, not c0(L{k}) }}, N{k} mod 2 = {}",
                lower(rng),
                rng.gen_range(0..2)
            )
        }
        0 | 1 => format!("count : {{ c0(L{k}) }} >= {}", rng.gen_range(0..3)),
        2 => format!("S{k} = sum V{k} : {{ near({key}, L{k}), width(L{k}, V{k}) }}, S{k} < 0.06"),
        3 => format!("M{k} = min V{k} : {{ distance({key}, L{k}, V{k}) }}, M{k} < 0.27"),
        4 => format!("max V{k} : {{ width(L{k}, V{k}), c1(L{k}) }} > 0.03"),
        _ => format!("N{k} = count : {{ left_of({key}, L{k}) }}, N{k} > 1"),
    }
}

/// A random stratifiable program: predicates p0..p3, positive recursion allowed on the same
/// or lower predicates, negation and aggregates only of lower ones, arithmetic.
fn program(seed: u64) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = String::from("anchored c0/1, c1/1 in color.\n");
    for (i, &arity) in ARITY.iter().enumerate() {
        for _ in 0..rng.gen_range(1..=2) {
            let head = atom(&mut rng, &format!("p{i}"), arity);
            let mut body = Vec::new();
            for _ in 0..rng.gen_range(1..=3) {
                let k = body.len() + 10 * i;
                let lit = match rng.gen_range(0..18) {
                    // Arithmetic on the scene's numbers.
                    12 => format!(
                        "width({}, W{k}), W{k} * 2 - 0.01 < 0.07",
                        VARS[rng.gen_range(0..3)]
                    ),
                    13 => format!(
                        "distance({}, {}, D{k}), E{k} = D{k} / 2 + 0.01, E{k} < 0.12",
                        VARS[rng.gen_range(0..3)],
                        VARS[rng.gen_range(0..3)]
                    ),
                    // Aggregates over lower predicates, the scene and the concepts, grouped
                    // by the rule's variables they name.
                    14..=17 => aggregate(&mut rng, i, k),
                    11 => format!("width({}, W), W < 0.05", VARS[rng.gen_range(0..3)]),
                    0 => atom(&mut rng, "c0", 1),
                    1 => atom(&mut rng, "c1", 1),
                    2 => atom(&mut rng, "object", 1),
                    3 => atom(&mut rng, "near", 2),
                    4 => atom(&mut rng, "left_of", 2),
                    5 | 6 => {
                        let j = rng.gen_range(0..=i);
                        atom(&mut rng, &format!("p{j}"), ARITY[j])
                    }
                    7 if i > 0 => {
                        let j = rng.gen_range(0..i);
                        format!("not {}", atom(&mut rng, &format!("p{j}"), ARITY[j]))
                    }
                    8 => format!("not {}", atom(&mut rng, "c0", 1)),
                    9 => format!("{} != {}", VARS[rng.gen_range(0..3)], VARS[rng.gen_range(0..3)]),
                    _ => format!(
                        "distance({}, {}, D), D < 0.3",
                        VARS[rng.gen_range(0..3)],
                        VARS[rng.gen_range(0..3)]
                    ),
                };
                body.push(lit);
            }
            // Make it safe: every variable bound by a positive literal.
            let text = format!("{head} {}", body.join(" "));
            for v in VARS {
                if text.contains(v) {
                    body.push(format!("object({v})"));
                }
            }
            let k = rng.gen_range(0..body.len());
            body.rotate_right(k);
            out.push_str(&format!("{head} :- {}.\n", body.join(", ")));
        }
    }
    let mut body = vec![atom(&mut rng, "p1", 2), atom(&mut rng, "p3", 2)];
    if rng.gen_bool(0.5) {
        body.push("not p0(X)".into());
    }
    // A precondition on the wide relation (a narrow binding joining a wide literal).
    if rng.gen_bool(0.3) {
        body.push(atom(&mut rng, "p4", ARITY[4]));
    }
    body.push("object(X), object(Y)".into());
    // Past 12 variables the task runs on the wide binding: measures of X and Y (one value
    // each, scoring 1) and a test on them, so its bindings are the narrow task's.
    if rng.gen_bool(0.3) {
        for i in 0..12 {
            body.push(format!("width({}, Q{i})", ["X", "Y"][i % 2]));
        }
        body.push("Q0 + Q11 > 0".into());
    }
    out.push_str(&format!(
        "task t(X, Y) :- {} => reach(X), grasp(X), transfer_relative(X, Y).\n",
        body.join(", ")
    ));
    out
}

fn scene(seed: u64) -> Situation {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let n = rng.gen_range(2..=6);
    let hues = [0.0, 10.0, 55.0, 120.0, 350.0];
    let objects = (0..n)
        .map(|i| {
            let a = rng.gen_range(0.015..0.04);
            SceneObject {
                id: format!("o{}", i + 1),
                shape: Shape { a, b: a * rng.gen_range(0.5..1.0), m: rng.gen_range(1.5..8.0) },
                pose: Pose {
                    x: rng.gen_range(0.1..0.4),
                    y: rng.gen_range(0.1..0.3),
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
    Situation { scene: Scene { objects, ..Scene::default() }, motions: Vec::new() }
}

fn concepts() -> EllipsoidConcepts {
    EllipsoidConcepts::default().with("color", "c0", &[0.0, 0.8, 0.8], &[25.0, 0.5, 0.5]).with(
        "color",
        "c1",
        &[60.0, 0.8, 0.8],
        &[80.0, 0.6, 0.6],
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn crepe_engine_matches_reference(seed in any::<u64>()) {
        let text = program(seed);
        let prog = match Program::from_sources(&[("random.rules".into(), text.clone())]) {
            Ok(p) => p,
            // A program over the engine's caps is refused as it should be, and compares
            // nothing (the generator stays far below 128 variables and 16 arguments).
            Err(d) if d.items.iter().all(|i| i.kind == DiagKind::Caps) => {
                return Err(TestCaseError::reject("over the engine's caps"));
            }
            Err(d) => return Err(TestCaseError::fail(format!("{d}\n{text}"))),
        };
        let sit = scene(seed);
        let c = concepts();
        let reference = evaluate(&prog, &sit, &c);
        let mut model = Model::build(&prog, &sit, &c).unwrap();
        for (pred, facts) in &reference.facts {
            let got = facts_of(&model, pred);
            prop_assert_eq!(got.len(), facts.len(), "{} in\n{}", pred, text);
            for (t, s) in got {
                let r = facts.get(&t);
                prop_assert!(r.is_some_and(|r| (r - s).abs() < 1e-9), "{}({:?}) {} vs {:?}\n{}", pred, t, s, r, text);
            }
        }
        let want = &reference.tasks["t"];
        let all = model.query("t(A, B)", Want::All).unwrap();
        prop_assert_eq!(all.bindings.len(), want.len(), "{}", text);
        for b in &all.bindings {
            let key = vec![b.vars[0].1.clone(), b.vars[1].1.clone()];
            prop_assert!(want.get(&key).is_some_and(|s| (s - b.score).abs() < 1e-9), "{:?}\n{}", key, text);
        }
        // The crepe run of the precondition gives the same bindings and scores.
        let via_crepe = model.query_with("t(A, B)", Want::All, TaskEngine::Crepe).unwrap();
        prop_assert_eq!(&via_crepe.bindings, &all.bindings, "{}", text);
        let mut scores: Vec<f64> = want.values().copied().collect();
        scores.sort_by(|a, b| b.total_cmp(a));
        let ex = model.query("t(A, B)", Want::Exists).unwrap();
        prop_assert_eq!(ex.bindings.len(), usize::from(!want.is_empty()));
        let lim = model.query("t(A, B)", Want::Limit(2)).unwrap();
        prop_assert_eq!(lim.bindings.len(), want.len().min(2));
        for (b, s) in lim.bindings.iter().zip(&scores) {
            prop_assert!((b.score - s).abs() < 1e-9, "limit {} vs {}\n{}", b.score, s, text);
        }
        prop_assert_eq!(all.can_do, all.explanation.is_none());
    }
}

#[test]
fn random_programs_are_not_trivial() {
    // The generator must produce programs where the task often has bindings and derived
    // predicates often have facts, or the property above would test little.
    let (mut nonempty, mut facts, mut aggs, mut arith, mut wide) = (0, 0, 0, 0, 0);
    let mut wide_tasks = 0;
    for seed in 0..60 {
        let text = program(seed);
        aggs += usize::from(text.contains(" : {"));
        arith += usize::from(text.contains(" / 2 + ") || text.contains(" * 2 - "));
        let prog_wide = text.contains("Q0 + Q11");
        let prog = Program::from_sources(&[("r".into(), text)]).unwrap();
        let r = evaluate(&prog, &scene(seed), &concepts());
        nonempty += usize::from(!r.tasks["t"].is_empty());
        wide_tasks += usize::from(prog_wide && !r.tasks["t"].is_empty());
        wide += usize::from(r.facts["p4"].len() > 1);
        facts += r.facts.values().filter(|f| !f.is_empty()).count();
    }
    assert!(nonempty >= 10, "only {nonempty} of 60 tasks have bindings");
    assert!(facts >= 100, "only {facts} non-empty derived predicates");
    assert!(aggs >= 30, "only {aggs} of 60 programs have an aggregate");
    assert!(arith >= 20, "only {arith} of 60 programs have arithmetic");
    assert!(wide >= 20, "only {wide} of 60 programs derive the wide relation");
    assert!(wide_tasks >= 3, "only {wide_tasks} of 60 tasks on the wide binding have bindings");
}

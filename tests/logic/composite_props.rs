//! Property tests of composite tasks on random programs and scenes: a composite's plan is the
//! concatenation of its calls' plans, each call's `subtasks` range covers exactly the steps
//! that came from it (their `via` starts with the call), and asking the called task with the
//! call's arguments (what imitation does on the predicted scene) gives those same steps.

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;
use mimesis::scene::{Hsv, Pose, Scene, SceneObject, Shape, Zone};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const STEPS: &str = "anchored c0/1 in color.
action place(O, R) => reach(O), grasp(O), transfer_relative(O, R), release(O).
task s1(A, B) :- object(A), object(B), A != B => place(A, B).
task s2(A, B) :- object(A), object(B) => reach(A), transfer_relative(A, B, 0.05, 0.0, 0.0), release(A).
task s3(A) :- object(A) => reach(A), grasp(A), transfer_zone(A, bin), release(A).
task s4(A, B) :- c0(A), object(B), A != B => s1(A, B), s3(B).
";

fn program(seed: u64) -> (String, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let vars = ["X", "Y", "Z"];
    let arg = |rng: &mut ChaCha8Rng| {
        if rng.gen_bool(0.15) {
            "o1"
        } else {
            vars[rng.gen_range(0..3)]
        }
    };
    let ncalls = rng.gen_range(1..=4);
    let calls: Vec<String> = (0..ncalls)
        .map(|_| match rng.gen_range(0..4) {
            0 => format!("s1({}, {})", arg(&mut rng), arg(&mut rng)),
            1 => format!("s2({}, {})", arg(&mut rng), arg(&mut rng)),
            2 => format!("s3({})", arg(&mut rng)),
            _ => format!("s4({}, {})", arg(&mut rng), arg(&mut rng)),
        })
        .collect();
    // Primitives may sit between the calls.
    let mut plan = Vec::new();
    for c in &calls {
        if rng.gen_bool(0.3) {
            plan.push("reach(X)".to_string());
        }
        plan.push(c.clone());
    }
    let pre = ["object(X), object(Y), object(Z)", "c0(X), object(Y), object(Z), Y != Z"];
    let text = format!(
        "{STEPS}task comp(X, Y, Z) :- {} => {}.\n",
        pre[rng.gen_range(0..2)],
        plan.join(", ")
    );
    (text, ncalls)
}

fn scene(seed: u64) -> Situation {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xc0);
    let n = rng.gen_range(2..=4);
    let objects = (0..n)
        .map(|i| SceneObject {
            id: format!("o{}", i + 1),
            shape: Shape { a: 0.03, b: 0.02, m: 2.0 },
            pose: Pose { x: rng.gen_range(0.1..1.1), y: rng.gen_range(0.1..0.7), theta: 0.0 },
            color: Hsv { h: [0.0, 120.0][rng.gen_range(0..2)], s: 0.8, v: 0.8 },
        })
        .collect();
    let zones = vec![Zone { id: "bin".into(), x: 0.6, y: 0.4, w: 0.2, h: 0.2, theta: 0.0 }];
    Situation { scene: Scene { objects, zones, ..Scene::default() }, motions: Vec::new() }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, ..ProptestConfig::default() })]

    #[test]
    fn a_composite_plan_is_its_calls_plans(seed in any::<u64>()) {
        let (text, ncalls) = program(seed);
        let prog = Program::from_sources(&[("c.rules".into(), text.clone())])
            .map_err(|d| TestCaseError::fail(format!("{d}\n{text}")))?;
        let c = EllipsoidConcepts::default().with("color", "c0", &[0.0, 0.8, 0.8], &[25.0, 0.5, 0.5]);
        let sit = scene(seed);
        let mut m = Model::build(&prog, &sit, &c).unwrap();
        let answer = m.query("comp(X, Y, Z)", Want::All).unwrap();
        for b in answer.bindings.iter().take(4) {
            prop_assert_eq!(b.subtasks.len(), ncalls, "{}", text);
            prop_assert_eq!(b.plan.len(), b.steps.len());
            let mut prev_end = 0;
            for call in &b.subtasks {
                prop_assert!(call.steps.start >= prev_end && call.steps.end > call.steps.start, "{:?}\n{}", b.subtasks, text);
                // Steps between calls are the composite's own primitives.
                for s in &b.steps[prev_end..call.steps.start] {
                    prop_assert!(s.via.is_empty());
                }
                for s in &b.steps[call.steps.clone()] {
                    prop_assert_eq!(s.via.first(), Some(&call.task));
                }
                prev_end = call.steps.end;
                // Asking the called task with the call's arguments gives the same steps.
                let sub = m.query(&call.query(), Want::All).unwrap();
                if sub.can_do {
                    prop_assert_eq!(sub.bindings.len(), 1);
                    prop_assert_eq!(&sub.bindings[0].plan[..], &b.plan[call.steps.clone()], "{}", text);
                }
            }
            prop_assert!(b.steps[prev_end..].iter().all(|s| s.via.is_empty()));
        }
        // The composite checks its own precondition only: it is answerable even when a
        // called task's precondition fails on this scene.
        prop_assert_eq!(answer.can_do, !answer.bindings.is_empty());
    }
}

#[test]
fn composite_programs_are_not_trivial() {
    let (mut bindings, mut checked) = (0, 0);
    let c = EllipsoidConcepts::default().with("color", "c0", &[0.0, 0.8, 0.8], &[25.0, 0.5, 0.5]);
    for seed in 0..40 {
        let (text, _) = program(seed);
        let prog = Program::from_sources(&[("c.rules".into(), text)]).unwrap();
        let mut m = Model::build(&prog, &scene(seed), &c).unwrap();
        let a = m.query("comp(X, Y, Z)", Want::All).unwrap();
        bindings += a.bindings.len();
        for b in a.bindings.iter().take(4) {
            for call in &b.subtasks {
                checked += usize::from(m.query(&call.query(), Want::Exists).unwrap().can_do);
            }
        }
    }
    assert!(bindings >= 40, "only {bindings} composite bindings");
    assert!(checked >= 40, "only {checked} sub-task plans compared");
}

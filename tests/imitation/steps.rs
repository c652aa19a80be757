//! Composite tasks (issue 8): a task whose plan calls other tasks is checked step by step on
//! the scenes the conceptual simulation predicts, before anything moves, and executed one
//! step at a time on the simulated arm, looking again (render + perception, pixels only)
//! after each step, replanning the rest from what is seen or stopping with an explanation.

use std::path::Path;

use mimesis::imitation::{Decision, Imitator};
use mimesis::motor::Arm;
use mimesis::scene::{Scene, Zone};
use mimesis::world::arm::SimArm;
use mimesis::world::{generate_scene, task};

use crate::support;
use support::{kb_with_task, root};

fn imitator(kb: &Path) -> Imitator {
    Imitator::load(&root().join("rules"), kb).expect("the repository's rules and the kb load")
}

/// A 16 cm square zone `bin` where no object lies, in the arm's comfortable reach.
fn with_bin(mut scene: Scene) -> Scene {
    for i in 0..8 {
        for j in 0..4 {
            let (x, y) = (0.3 + 0.08 * i as f64, 0.22 + 0.08 * j as f64);
            let z = Zone { id: "bin".into(), x, y, w: 0.16, h: 0.16, theta: 0.0 };
            let clear = scene.objects.iter().all(|o| {
                let r = o.superellipse().bounding_radius() + 0.01;
                (o.pose.x - x).abs() > 0.08 + r || (o.pose.y - y).abs() > 0.08 + r
            });
            if clear {
                scene.zones.push(z);
                return scene;
            }
        }
    }
    scene
}

const BIN_RULES: &str = "anchored yellow/1, red/1 in color.\nanchored rectangle/1 in shape.\n\
task into_empty_bin(X) :- rectangle(X), not in_zone(_, bin)\n    \
=> reach(X), grasp(X), transfer_zone(X, bin), release(X).\n\
task put_beside(B, A) :- rectangle(B), rectangle(A), B != A\n    \
=> reach(B), grasp(B), transfer_relative(B, A), release(B).\n\
task fill_bin(A, B) :- yellow(A), rectangle(A), red(B), rectangle(B), A != B\n    \
=> into_empty_bin(A), into_empty_bin(B).\n\
task bin_then_beside(A, B) :- yellow(A), rectangle(A), red(B), rectangle(B), A != B\n    \
=> into_empty_bin(A), put_beside(B, A).\n";

#[test]
fn a_later_step_that_becomes_impossible_is_refused_before_anything_moves() {
    let kb = kb_with_task("bins", BIN_RULES);
    let im = imitator(kb.path());
    let spec = task("place_next_to").unwrap();
    let mut tried = 0;
    for seed in 400..410u64 {
        let scene = with_bin(generate_scene(seed, 3, Some(spec)).unwrap().scene);
        if scene.zones.is_empty() {
            continue;
        }
        tried += 1;
        let robot = im.robot.clone();
        let mut arm = SimArm::new(robot.clone(), robot.home(), scene.clone());
        let (o, plan) =
            im.imitate("fill_bin", &scene, &mut arm, |a: &SimArm| Ok(a.scene().clone())).unwrap();
        assert!(plan.is_none(), "seed {seed}: planned a second object into a full bin");
        assert!(!o.can_do() && !o.executed() && !o.needs_demonstration(), "seed {seed}: {o:?}");
        assert!(arm.samples().is_empty() && arm.current() == robot.home(), "the arm moved");
        let json = serde_json::to_value(&o).unwrap();
        let e = &json["explanation"];
        let f = &e["failed_step"];
        assert_eq!(f["index"], 2, "{e:#}");
        assert_eq!(f["task"], "into_empty_bin", "{e:#}");
        assert!(f["call"].as_str().unwrap().starts_with("into_empty_bin(o"), "{e:#}");
        assert!(f["literal"].as_str().unwrap().contains("in_zone(_, bin)"), "{e:#}");
        let msg = e["message"].as_str().unwrap();
        assert!(
            msg.contains("step 2 (into_empty_bin(o")
                && msg.contains("on the scene predicted after step 1")
                && msg.contains("in_zone(_, bin)"),
            "{msg}"
        );
        // The same first step followed by a possible one is planned.
        match im.plan("bin_then_beside", &scene, &robot.home()).unwrap() {
            Decision::Ready(p) => {
                assert_eq!(p.calls.len(), 2);
                assert_eq!(p.calls[0].task, "into_empty_bin");
                let a = &p.steps[0];
                assert_eq!(a.zone.as_deref(), Some("bin"));
                assert!(scene.zones[0].contains(a.target.x, a.target.y));
            }
            Decision::Cannot(c) => panic!("seed {seed}: {c}"),
        }
    }
    assert!(tried >= 8, "only {tried} scenes had room for the bin");
}

#[test]
fn a_step_that_did_not_have_its_effect_stops_the_rest() {
    let kb = kb_with_task("bins", BIN_RULES);
    let im = imitator(kb.path());
    let scene =
        with_bin(generate_scene(401, 3, Some(task("place_next_to").unwrap())).unwrap().scene);
    let robot = im.robot.clone();
    let Decision::Ready(plan) = im.plan("bin_then_beside", &scene, &robot.home()).unwrap() else {
        panic!("bin_then_beside cannot be planned")
    };
    let mut arm = SimArm::new(robot.clone(), robot.home(), scene.clone());
    // Eyes that still see the scene as it was: as if the object had slipped back.
    let o = im.execute_steps(&plan, &mut arm, |_: &SimArm| Ok(scene.clone()));
    assert!(o.executed() && !o.goal_holds());
    assert_eq!(o.subtasks.len(), 1, "{:?}", o.subtasks);
    assert!(o.subtasks[0].executed() && !o.subtasks[0].goal_holds());
    let msg = o.message().unwrap();
    assert!(
        msg.contains("step 1 of 2")
            && msg.contains("did not have its effect")
            && msg.contains("is not inside bin")
            && msg.contains("1 step(s) not done"),
        "{msg}"
    );
    // Step 2 never ran: the red rectangle is where it was.
    let b = &plan.binding[1].1;
    assert_eq!(arm.scene().object(b).unwrap().pose, scene.object(b).unwrap().pose);
}

/// In 10 new scenes: the yellow rectangle into the bin, then the red one beside it, each step
/// checked on the camera's view perceived after it and the second replanned from it.
#[cfg(feature = "vision")]
#[test]
fn a_composite_runs_step_by_step_looking_again_after_each_step() {
    use mimesis::imitation::LookError;
    use mimesis::world::sim::eyes::SimEyes;
    let kb = kb_with_task("bins", BIN_RULES);
    let im = imitator(kb.path());
    let spec = task("place_next_to").unwrap();
    let (mut done, mut n) = (0, 0);
    let mut failures = Vec::new();
    for seed in 420..430u64 {
        let scene = with_bin(generate_scene(seed, 3, Some(spec)).unwrap().scene);
        if scene.zones.is_empty() {
            continue;
        }
        n += 1;
        let robot = im.robot.clone();
        let Decision::Ready(plan) = im.plan("bin_then_beside", &scene, &robot.home()).unwrap()
        else {
            failures.push(format!("seed {seed}: not planned"));
            continue;
        };
        let mut arm = SimArm::new(robot.clone(), robot.home(), scene.clone());
        let mut eyes = SimEyes::new(scene.zones.clone(), seed).unwrap();
        let o = im.execute_steps(&plan, &mut arm, |a: &SimArm| {
            eyes.look(a.scene()).map_err(LookError::new)
        });
        if !o.goal_holds() {
            failures.push(format!("seed {seed}: {:?}", o.message()));
            continue;
        }
        assert_eq!(o.subtasks.len(), 2);
        assert!(!o.subtasks[0].replanned && o.subtasks[1].replanned);
        assert!(o.subtasks.iter().all(|s| s.executed() && s.goal_holds()));
        // The truth agrees with what was seen: A inside the bin, B beside A.
        let (a, b) = (&plan.binding[0].1, &plan.binding[1].1);
        let truth = arm.scene();
        let pa = truth.object(a).unwrap().pose;
        assert!(scene.zones[0].contains(pa.x, pa.y), "seed {seed}: {a} not in the bin");
        let gap =
            truth.object(a).unwrap().superellipse().gap(&truth.object(b).unwrap().superellipse());
        assert!(gap > 0.0 && gap < 0.05, "seed {seed}: {b} is {gap} m from {a}");
        done += 1;
    }
    eprintln!("bin_then_beside: {done}/{n} done step by step; failures: {failures:#?}");
    assert!(n >= 8 && done * 10 >= n * 9, "{done}/{n}: {failures:#?}");
}

//! Imitation mode end to end on the simulated arm: over 100 new scenes per task (world
//! scenes with the task's roles, other seeds, positions, orientations, distractors), the task
//! is matched, planned from the Action Space, checked, executed on `SimArm` and judged on the
//! final scene. Targets (issue 7): goal holds in ≥ 98 % of the scenes; every failure is
//! explained; an impossible scene is never executed.

use std::path::Path;

use mimesis::imitation::{Decision, Imitator, Outcome};
use mimesis::motor::Arm;
use mimesis::scene::Scene;
use mimesis::world::arm::SimArm;
use mimesis::world::{generate_scene, task};

use crate::support;
use support::{kb_with_task, root};

fn imitator(kb: &Path) -> Imitator {
    Imitator::load(&root().join("rules"), kb).expect("the repository's rules and kb load")
}

fn run(im: &Imitator, task_name: &str, scene: &Scene) -> Outcome {
    let robot = im.robot.clone();
    let mut arm = SimArm::new(robot.clone(), robot.home(), scene.clone());
    let (o, _) = im
        .imitate(task_name, scene, &mut arm, |a: &SimArm| Ok(a.scene().clone()))
        .unwrap_or_else(|e| panic!("{task_name}: {e}"));
    o
}

/// Imitates `task_name` in 100 world scenes made for the world task `world_task`; returns
/// (successes, failures with their explanations).
fn campaign(
    im: &Imitator,
    task_name: &str,
    world_task: &str,
    seeds: std::ops::Range<u64>,
) -> (usize, Vec<String>) {
    let spec = task(world_task).unwrap();
    let mut ok = 0;
    let mut failures = Vec::new();
    for seed in seeds {
        let distractors = 2 + (seed % 5) as usize;
        let g = generate_scene(seed, distractors, Some(spec)).unwrap();
        let o = run(im, task_name, &g.scene);
        if o.goal_holds() {
            assert!(o.can_do() && o.executed());
            // The binding is the task's own variable names, onto the world's role objects.
            assert_eq!(o.binding()[0].1, g.role("Obj").unwrap(), "seed {seed}");
            ok += 1;
        } else {
            let why = o
                .message()
                .unwrap_or_else(|| panic!("seed {seed}: a failure without an explanation"));
            assert!(!why.is_empty());
            failures.push(format!("seed {seed}: {why}"));
        }
    }
    (ok, failures)
}

#[test]
fn place_next_to_in_100_new_scenes() {
    let im = imitator(&root().join("kb"));
    let (ok, failures) = campaign(&im, "place_next_to", "place_next_to", 5000..5100);
    eprintln!("place_next_to: goal holds in {ok}/100; failures: {failures:#?}");
    assert!(ok >= 98, "{ok}/100: {failures:#?}");
}

#[test]
fn learned_offset_task_in_100_new_scenes() {
    let kb = kb_with_task(
        "put_beside",
        "% put_beside — learned-style task with an explicit offset\n\
         anchored yellow/1, red/1 in color.\n\
         anchored rectangle/1 in shape.\n\
         task put_beside(Obj, Ref) :-\n    yellow(Obj), rectangle(Obj), red(Ref), rectangle(Ref), Obj != Ref\n    \
         => reach(Obj), grasp(Obj), transfer_relative(Obj, Ref, 0.0200, -0.0800, 0.1000), release(Obj).\n",
    );
    let im = imitator(kb.path());
    let (ok, failures) = campaign(&im, "put_beside", "place_next_to", 7000..7100);
    eprintln!("put_beside: goal holds in {ok}/100; failures: {failures:#?}");
    assert!(ok >= 98, "{ok}/100: {failures:#?}");
}

#[test]
fn an_impossible_scene_is_never_executed() {
    let im = imitator(&root().join("kb"));
    let spec = task("place_next_to").unwrap();
    for seed in 300..310u64 {
        let mut g = generate_scene(seed, 4, Some(spec)).unwrap();
        // No red object: the reference turns orange (even seeds) or is taken away (odd).
        let r = g.role("Ref").unwrap().to_string();
        let recolour = seed % 2 == 0;
        if recolour {
            for o in g.scene.objects.iter_mut().filter(|o| o.id == r) {
                o.color.h = 27.0;
                o.color.s = 0.92;
                o.color.v = 0.92;
            }
        } else {
            g.scene.objects.retain(|o| o.id != r);
        }
        g.scene.objects.retain(|o| !(o.color.h < 15.0 || o.color.h > 340.0));
        let robot = im.robot.clone();
        let mut arm = SimArm::new(robot.clone(), robot.home(), g.scene.clone());
        let (o, plan) = im
            .imitate("place_next_to", &g.scene, &mut arm, |a: &SimArm| Ok(a.scene().clone()))
            .unwrap();
        assert!(plan.is_none());
        assert!(
            !o.can_do() && !o.executed() && !o.goal_holds() && o.needs_demonstration(),
            "{o:?}"
        );
        assert_eq!(arm.current(), robot.home(), "the arm must not have moved");
        assert!(arm.samples().is_empty());
        assert_eq!(arm.scene(), &g.scene);
        let msg = o.message().unwrap();
        assert!(msg.starts_with("I can't do place_next_to here: no object is red"), "{msg}");
        if recolour {
            // The orange rectangle is a near miss: the nearest one is named with what it is
            // instead and how typical it is of the concept asked for.
            assert!(msg.contains("(closest: o") && msg.contains(", typicality 0."), "{msg}");
        }
    }
}

#[test]
fn bad_input_is_named_and_an_unreachable_target_is_explained() {
    let im = imitator(&root().join("kb"));
    let empty = Scene::default();
    // A scene with no objects is well formed: nothing in it can be matched (exit 1, as query).
    match im.plan("place_next_to", &empty, &im.robot.home()).unwrap() {
        Decision::Cannot(_) => {}
        Decision::Ready(p) => panic!("planned in an empty scene: {:?}", p.steps),
    }
    let e = im.plan("stack_all", &empty, &im.robot.home()).unwrap_err().to_string();
    assert!(
        e.contains("stack_all") && e.contains("place_next_to") && e.contains("place_at"),
        "{e}"
    );

    // A target off the table is refused by the conceptual simulation, before any motion.
    let kb = kb_with_task(
        "off_table",
        "anchored yellow/1 in color.\nanchored rectangle/1 in shape.\n\
         task off_table(Obj) :- yellow(Obj), rectangle(Obj)\n    \
         => reach(Obj), grasp(Obj), transfer_absolute(Obj, 1.25, 0.4, 0.0).\n",
    );
    let g = generate_scene(11, 3, Some(task("place_next_to").unwrap())).unwrap();
    let im = imitator(kb.path());
    match im.plan("off_table", &g.scene, &im.robot.home()).unwrap() {
        Decision::Cannot(c) => {
            assert!(!c.needs_demonstration() && c.rejected().len() == 1);
            assert!(c.to_string().contains("off the table"), "{c}");
        }
        Decision::Ready(p) => panic!("planned an off-table target: {:?}", p.steps[0].target),
    }

    // A robot mounted too high to reach the table's far corner: "can't reach", with the
    // segment, the tool position and the IK's reason; nothing moves.
    let kb = kb_with_task(
        "far_corner",
        "anchored yellow/1 in color.\nanchored rectangle/1 in shape.\n\
         task far_corner(Obj) :- yellow(Obj), rectangle(Obj)\n    \
         => reach(Obj), grasp(Obj), transfer_absolute(Obj, 1.05, 0.68, 0.0).\n",
    );
    let text = std::fs::read_to_string(root().join("kb/robots/puma560.json")).unwrap();
    let mut robot: serde_json::Value = serde_json::from_str(&text).unwrap();
    robot["base"]["xyz"][2] = serde_json::json!(0.9);
    std::fs::create_dir_all(kb.path().join("robots")).unwrap();
    std::fs::write(kb.path().join("robots/puma560.json"), robot.to_string()).unwrap();
    let im = imitator(kb.path());
    let robot = im.robot.clone();
    let mut arm = SimArm::new(robot.clone(), robot.home(), g.scene.clone());
    let (o, plan) =
        im.imitate("far_corner", &g.scene, &mut arm, |a: &SimArm| Ok(a.scene().clone())).unwrap();
    assert!(plan.is_none() && !o.can_do() && !o.executed() && !o.needs_demonstration());
    let msg = o.message().unwrap();
    // Near the edge of this arm's workspace: out of reach, or reachable only by switching
    // arm configuration mid-path; either way the segment and the reason are named.
    assert!(msg.contains("can't reach") || msg.contains("on one arm configuration"), "{msg}");
    assert!(msg.contains("segment"), "{msg}");
    assert!(arm.samples().is_empty());
}

#[test]
fn a_two_step_task_chains_its_pick_and_places() {
    // Both role objects move: the yellow sponge to a corner spot, then the red one beside it.
    let kb = kb_with_task(
        "two_steps",
        "anchored yellow/1, red/1 in color.\nanchored rectangle/1 in shape.\n\
         task two_steps(A, B) :- yellow(A), rectangle(A), red(B), rectangle(B), A != B\n    \
         => reach(A), grasp(A), transfer_absolute(A, 0.30, 0.60, 0.0), release(A),\n       \
         reach(B), grasp(B), transfer_relative(B, A, 0.0, -0.08, 0.0), release(B).\n",
    );
    let im = imitator(kb.path());
    let spec = task("place_next_to").unwrap();
    let mut done = 0;
    for seed in 900..910u64 {
        let g = generate_scene(seed, 2, Some(spec)).unwrap();
        let o = run(&im, "two_steps", &g.scene);
        if !o.goal_holds() {
            assert!(o.message().is_some(), "seed {seed}: unexplained failure");
            continue;
        }
        done += 1;
        assert_eq!(o.steps().len(), 2);
        let a = o.final_scene().object(&o.binding()[0].1).unwrap().pose;
        assert!((a.x - 0.30).abs() < 0.01 && (a.y - 0.60).abs() < 0.01, "{a:?}");
        // Each step's object ended where its own target says, the second relative to the
        // first object's new place.
        for s in o.steps() {
            assert!(s.holds && s.position_error.unwrap() < 0.01);
        }
    }
    assert!(done >= 9, "{done}/10");
}

//! Issue 8's targets for observation and imitation of composite tasks, over world demos and
//! scenes of held-out seeds, perceived from pixels only (demo.avi + calibration.json; the
//! camera's view after every executed step):
//! - the steps of 2–4-step demonstrations (`line_up`, `sort_by_color`) segmented with the
//!   right count and the right object and reference (or zone) per step in ≥ 95 % of demos,
//!   scored against truth.json `steps`, which observation never reads;
//! - a 3-step task learned from one demonstration (`sort_by_color` in 3 steps) imitated in
//!   new scenes with every step's goal holding in ≥ 95 %, on the perceived scene after each
//!   step and in the simulated world's truth.
//!
//! CI-sized by default (4 demos: line_up and sort_by_color in 2, 3 and 4 steps; 20 scenes); the `#[ignore]`d variants run 40 demos and 100
//! scenes: `cargo test --release --test imitation -- composite:: --ignored --nocapture`.
#![cfg(feature = "vision")]

use std::path::{Path, PathBuf};

use mimesis::imitation::composite::associate;
use mimesis::imitation::learn::observed_steps;
use mimesis::imitation::{Decision, Imitator, LookError};
use mimesis::scene::{Calibration, SceneObject};
use mimesis::world::arm::SimArm;
use mimesis::world::sim::eyes::SimEyes;
use mimesis::world::{generate_task_scene, task, Demo, Difficulty, Truth};

use crate::support;
use support::{fresh_kb, root};

/// Renders the demo of `task_name` in `steps` steps by teacher `seed` into `dir/NAME`.
fn demo(dir: &Path, task_name: &str, seed: u64, steps: usize) -> PathBuf {
    let out = dir.join(format!("{task_name}_{steps}_{seed}"));
    let d = Demo::new_with_steps(task_name, seed, Difficulty::Normal, steps).unwrap();
    mimesis::world::write_demo(&d, &out, false).unwrap();
    out
}

/// The world id of each perceived object: the object of the demo's initial scene nearest to
/// where the perceived object was first seen (within 3 cm).
fn world_ids(
    obs: &mimesis::perception::Observation,
    initial: &[SceneObject],
) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for k in &obs.objects_at_keyframes {
        for o in &k.objects {
            if out.iter().any(|(p, _)| *p == o.id) {
                continue;
            }
            let best = initial
                .iter()
                .map(|w| ((w.pose.x - o.pose.x).hypot(w.pose.y - o.pose.y), w))
                .filter(|(d, _)| *d < 0.03)
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((_, w)) = best {
                out.push((o.id.clone(), w.id.clone()));
            }
        }
    }
    out
}

/// Segments each demo and scores it against truth.json: (right, notes).
fn segmentation_score(demos: &[(&str, u64, usize)]) -> (usize, Vec<String>) {
    let keep = std::env::var("MIMESIS_DEMOS").ok().map(PathBuf::from);
    let tmp = tempfile::tempdir().unwrap();
    let dir = keep.unwrap_or_else(|| tmp.path().to_path_buf());
    let mut right = 0;
    let mut notes = Vec::new();
    for &(name, seed, steps) in demos {
        let d = demo(&dir, name, seed, steps);
        let calib = Calibration::load(&d.join("calibration.json")).unwrap();
        let obs = mimesis::perception::observe(&d.join("demo.avi"), &calib).unwrap();
        let truth: Truth =
            serde_json::from_str(&std::fs::read_to_string(d.join("truth.json")).unwrap()).unwrap();
        let initial = &truth.objects_at_keyframes[0].objects;
        let ids = world_ids(&obs, initial);
        let world = |ps: &str| ids.iter().find(|(p, _)| p == ps).map(|(_, w)| w.clone());
        let seen = match observed_steps(&obs.objects_at_keyframes, &obs.hand, &calib.zones) {
            Ok(s) => s,
            Err(e) => {
                notes.push(format!("{name} seed {seed}: {e}"));
                continue;
            }
        };
        let mut ok = seen.len() == truth.steps.len();
        let mut why = format!("{} steps seen, {} done", seen.len(), truth.steps.len());
        for (i, (s, t)) in seen.iter().zip(&truth.steps).enumerate() {
            let object = world(&s.object);
            let placed_right = match &t.zone {
                Some(z) => s.zone.as_ref() == Some(z),
                None => {
                    s.zone.is_none()
                        && s.reference.as_ref().and_then(|r| world(&r.0)) == t.reference
                }
            };
            if object.as_deref() != Some(t.object.as_str()) || !placed_right {
                ok = false;
                why += &format!(
                    "; step {}: seen {:?} ref {:?} zone {:?}, truth {} ref {:?} zone {:?}",
                    i + 1,
                    object,
                    s.reference.as_ref().and_then(|r| world(&r.0)),
                    s.zone,
                    t.object,
                    t.reference,
                    t.zone
                );
            }
        }
        if ok {
            right += 1;
        } else {
            notes.push(format!("{name} seed {seed} ({steps} steps): {why}"));
        }
    }
    (right, notes)
}

fn demo_list(n: usize, first_seed: u64) -> Vec<(&'static str, u64, usize)> {
    // line_up (2 steps) and sort_by_color in 2, 3 and 4 steps, in turn.
    (0..n as u64)
        .map(|i| {
            let seed = first_seed + i;
            match i % 4 {
                0 => ("line_up", seed, 2),
                k => ("sort_by_color", seed, k as usize + 1),
            }
        })
        .collect()
}

fn assert_segmentation(n: usize, first_seed: u64) {
    let demos = demo_list(n, first_seed);
    let (right, notes) = segmentation_score(&demos);
    println!(
        "segmentation: right count, objects and references/zones in {right}/{} demos ({:.1} %)",
        demos.len(),
        100.0 * right as f64 / demos.len() as f64
    );
    for n in &notes {
        println!("  {n}");
    }
    assert!(right as f64 >= 0.95 * demos.len() as f64, "{right}/{}: {notes:#?}", demos.len());
}

#[test]
fn multi_step_demos_are_segmented_into_their_steps() {
    assert_segmentation(4, 8100);
}

#[test]
#[ignore = "renders and perceives 40 demos: minutes"]
fn multi_step_demos_are_segmented_into_their_steps_40() {
    assert_segmentation(40, 8200);
}

/// Learns `sort3` from one 3-step sort_by_color demo, then imitates it in `scenes` new scenes
/// (perceived from the camera's image, each step judged on the image perceived after it).
fn sort3_in_new_scenes(scenes: std::ops::Range<u64>) -> (usize, usize, Vec<String>) {
    let kb = fresh_kb();
    let tmp = tempfile::tempdir().unwrap();
    let d = demo(tmp.path(), "sort_by_color", 8001, 3);
    let learned = mimesis::imitation::observe::learn_demo(&d, "sort3", kb.path()).unwrap();
    println!("learned:\n{}", learned.text);
    assert_eq!(learned.task.steps.len(), 3);
    let files = std::fs::read_dir(kb.path().join("tasks")).unwrap().count();
    assert_eq!(files, 1, "one file for the composite and its steps");
    for part in ["task sort3_step1(", "task sort3_step2(", "task sort3_step3(", "task sort3("] {
        assert!(learned.text.contains(part), "{part}");
    }
    for z in
        ["transfer_zone(A, red_bin)", "transfer_zone(B, blue_bin)", "transfer_zone(C, green_bin)"]
    {
        assert!(learned.text.contains(z), "{z}");
    }
    let im = Imitator::load(&root().join("rules"), kb.path()).unwrap();
    let spec = task("sort_by_color").unwrap();
    let (mut done, mut n) = (0, 0);
    let mut failures = Vec::new();
    for seed in scenes {
        let g = generate_task_scene(seed, 2 + (seed % 3) as usize, Some((spec, 3))).unwrap();
        n += 1;
        let mut eyes = SimEyes::new(g.scene.zones.clone(), seed).unwrap();
        // The scene as the camera sees it, named as the world names it (for the report).
        let seen = associate(&g.scene, &eyes.look(&g.scene).unwrap());
        let robot = im.robot.clone();
        let plan = match im.plan("sort3", &seen, &robot.home()).unwrap() {
            Decision::Ready(p) => p,
            Decision::Cannot(c) => {
                failures.push(format!("seed {seed}: {c}"));
                continue;
            }
        };
        let mut arm = SimArm::new(robot.clone(), robot.home(), g.scene.clone());
        let o = im.execute_steps(&plan, &mut arm, |a: &SimArm| {
            eyes.look(a.scene()).map_err(LookError::new)
        });
        // Every step's goal on what was seen, and in the world's truth.
        let truth_ok = o.steps.len() == 3
            && o.steps.iter().all(|s| {
                let z = s.zone.as_deref().unwrap_or("");
                mimesis::imitation::plan::in_zone(arm.scene(), &s.object, z) == Some(true)
            });
        if o.goal_holds()
            && o.subtasks.len() == 3
            && o.subtasks.iter().all(|s| s.goal_holds())
            && truth_ok
        {
            done += 1;
        } else {
            failures.push(format!(
                "seed {seed}: goal_holds {}, truth {truth_ok}: {:?}",
                o.goal_holds(),
                o.message()
            ));
        }
    }
    (done, n, failures)
}

fn assert_sort3(scenes: std::ops::Range<u64>) {
    let (done, n, failures) = sort3_in_new_scenes(scenes);
    println!(
        "sort3 (learned, 3 steps): every step's goal holds in {done}/{n} new scenes ({:.1} %)",
        100.0 * done as f64 / n as f64
    );
    for f in &failures {
        println!("  {f}");
    }
    assert!(done as f64 >= 0.95 * n as f64, "{done}/{n}: {failures:#?}");
}

#[test]
fn a_learned_three_step_task_is_imitated_in_new_scenes() {
    assert_sort3(6000..6020);
}

#[test]
#[ignore = "100 scenes, each perceived four times: minutes"]
fn a_learned_three_step_task_is_imitated_in_new_scenes_100() {
    assert_sort3(6100..6200);
}

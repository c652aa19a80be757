//! Multi-step demonstrations of the world's teacher (`line_up`, `sort_by_color`): the steps of
//! `truth.json` against the plan, where the objects end, the zones, determinism. No pixels:
//! this builds without OpenCV.

use std::collections::BTreeSet;
use std::path::Path;

use mimesis::geom::angle_diff_mod;
use mimesis::scene::{Calibration, Scene, SceneObject, Strictness, TABLE_LENGTH, TABLE_WIDTH};
use mimesis::world::generate::{inside_zone, REACH_X, REACH_Y};
use mimesis::world::teacher::RestKind;
use mimesis::world::{self, Demo, Difficulty, Truth};

/// Checks the steps of a demo's truth against its plan; returns the truth.
fn check_steps(d: &Demo) -> Truth {
    let t = d.truth();
    let name = format!("{} seed {}", d.task.name, d.seed);
    assert_eq!(t.steps.len(), d.steps.len(), "{name}");
    let rest_at = |k: usize| t.rests.iter().find(|r| r.keyframe == k).map(|r| r.kind);
    let specs = d.task.step_specs(t.steps.len());
    for (i, (s, spec)) in t.steps.iter().zip(&specs).enumerate() {
        // from/to are key-frames: the rest before the reach (the start or the previous
        // release) and this step's release.
        assert!(t.keyframes.contains(&s.from) && t.keyframes.contains(&s.to), "{name} step {i}");
        let want_from = if i == 0 { RestKind::Start } else { RestKind::Release };
        assert_eq!(rest_at(s.from), Some(want_from), "{name} step {i}");
        assert_eq!(rest_at(s.to), Some(RestKind::Release), "{name} step {i}");
        if i > 0 {
            assert_eq!(s.from, t.steps[i - 1].to, "{name}: steps follow each other");
        }
        // Exactly one grasp between from and to, and the reach starts at `from`'s rest.
        let grasps: Vec<_> = t
            .rests
            .iter()
            .filter(|r| r.kind == RestKind::Grasp && r.keyframe > s.from && r.keyframe < s.to)
            .collect();
        assert_eq!(grasps.len(), 1, "{name} step {i}");
        let reach = t.motions.iter().find(|m| m.from >= s.from).unwrap();
        assert_eq!(reach.phase, mimesis::world::teacher::Phase::Reach, "{name} step {i}");
        // The object ids: the roles of the task's step.
        assert_eq!(Some(&s.object), t.roles.get(spec.moved), "{name} step {i}");
        assert_eq!(
            s.reference.as_ref(),
            spec.reference.and_then(|r| t.roles.get(r)),
            "{name} step {i}"
        );
        assert_eq!(s.zone, spec.zone, "{name} step {i}");
        // The object does not move before the grasp and stays where it was put after the
        // release.
        let pose_at = |f: usize| {
            let k = t.objects_at_keyframes.iter().find(|k| k.frame == f).unwrap();
            k.objects.iter().find(|o| o.id == s.object).unwrap().pose
        };
        assert_eq!(pose_at(s.from), d.scene().object(&s.object).unwrap().pose, "{name} step {i}");
        let put = pose_at(s.to);
        let end = t.final_scene.object(&s.object).unwrap();
        assert_eq!(put, end.pose, "{name} step {i}: moved again after its release");
        // It ends at the target within the teacher's error (3 mm, 0.03 rad) and tremor.
        let err = (put.x - s.target.x).hypot(put.y - s.target.y);
        assert!(err < 0.006, "{name} step {i}: {err} m from the target");
        if let Some(p) = end.superellipse().symmetry_period() {
            let dth = angle_diff_mod(put.theta, s.target.theta, p);
            assert!(dth < 0.05, "{name} step {i}: {dth} rad off the target");
        }
    }
    // Only the steps' objects move.
    let moved: BTreeSet<&str> = t.steps.iter().map(|s| s.object.as_str()).collect();
    for o in &t.final_scene.objects {
        if !moved.contains(o.id.as_str()) {
            assert_eq!(d.scene().object(&o.id).unwrap(), o, "{name}: {} moved", o.id);
        }
    }
    t.final_scene.validate(Path::new("final_scene"), Strictness::Physical).unwrap();
    t
}

fn check_line_up(t: &Truth, name: &str) {
    let f = &t.final_scene;
    let [a, b, c] = ["A", "B", "C"].map(|r| f.object(&t.roles[r]).unwrap());
    let gap = |p: &SceneObject, q: &SceneObject| p.superellipse().gap(&q.superellipse());
    for (p, q) in [(b, a), (c, b)] {
        let g = gap(p, q);
        assert!(g > 0.005 && g < 0.04, "{name}: gap {} - {} = {g}", p.id, q.id);
    }
    assert!(gap(c, a) > 0.05, "{name}: C far from A");
    // C on the line through A and B, beyond B.
    let (ux, uy) = (b.pose.x - a.pose.x, b.pose.y - a.pose.y);
    let l = ux.hypot(uy);
    let (vx, vy) = (c.pose.x - b.pose.x, c.pose.y - b.pose.y);
    let off = (ux * vy - uy * vx).abs() / l;
    assert!(off < 0.012, "{name}: C {off} m off the line A-B");
    assert!(ux * vx + uy * vy > 0.0, "{name}: C on the far side of B from A");
}

fn check_sorted(t: &Truth, name: &str) {
    let f = &t.final_scene;
    for s in &t.steps {
        let z = f.zones.iter().find(|z| Some(&z.id) == s.zone.as_ref()).unwrap();
        let o = f.object(&s.object).unwrap();
        assert!(z.contains(o.pose.x, o.pose.y), "{name}: {} not in {}", o.id, z.id);
        assert!(inside_zone(&o.superellipse(), z, 0.0), "{name}: {} sticks out of {}", o.id, z.id);
        let class = t.classes.iter().find(|c| c.id == o.id).unwrap();
        assert_eq!(z.id, format!("{}_bin", class.color), "{name}");
    }
    // Nothing else lies in a zone.
    for o in f.objects.iter().filter(|o| !t.steps.iter().any(|s| s.object == o.id)) {
        assert!(!f.zones.iter().any(|z| z.contains(o.pose.x, o.pose.y)), "{name}: {}", o.id);
    }
}

#[test]
fn line_up_plans_for_150_seeds_with_steps_that_match_the_plan() {
    let mut frames = Vec::new();
    for seed in 0..150 {
        let d = Demo::new("line_up", seed, Difficulty::Normal)
            .unwrap_or_else(|e| panic!("line_up seed {seed}: {e}"));
        let t = check_steps(&d);
        assert_eq!(t.steps.len(), 2);
        check_line_up(&t, &format!("line_up seed {seed}"));
        frames.push(t.frames);
    }
    let (lo, hi) = (frames.iter().min().unwrap(), frames.iter().max().unwrap());
    let mean = frames.iter().sum::<usize>() as f64 / frames.len() as f64;
    eprintln!("line_up, 150 seeds: {lo}..{hi} frames, mean {mean:.0}");
    assert!(*lo >= 180 && *hi <= 800, "{lo}..{hi} frames");
}

#[test]
fn sort_by_color_plans_for_150_seeds_with_2_to_4_steps() {
    let mut counts = [0; 5];
    let mut frames: [Vec<usize>; 5] = Default::default();
    for seed in 0..150 {
        let d = Demo::new("sort_by_color", seed, Difficulty::Normal)
            .unwrap_or_else(|e| panic!("sort_by_color seed {seed}: {e}"));
        let t = check_steps(&d);
        counts[t.steps.len()] += 1;
        frames[t.steps.len()].push(t.frames);
        check_sorted(&t, &format!("sort_by_color seed {seed}"));
    }
    for (n, f) in frames.iter().enumerate().filter(|(_, f)| !f.is_empty()) {
        let mean = f.iter().sum::<usize>() as f64 / f.len() as f64;
        let (lo, hi) = (f.iter().min().unwrap(), f.iter().max().unwrap());
        eprintln!(
            "sort_by_color, {} demos of {n} steps: {lo}..{hi} frames, mean {mean:.0}",
            f.len()
        );
        assert!(*hi <= 250 * n, "{n} steps: up to {hi} frames");
    }
    assert_eq!(counts[0] + counts[1], 0);
    assert!(counts[2..].iter().all(|&c| c >= 30), "step counts {counts:?}");
}

#[test]
fn three_step_sorts_exist_for_100_seeds() {
    for seed in 1000..1100 {
        let d = Demo::new_with_steps("sort_by_color", seed, Difficulty::Normal, 3)
            .unwrap_or_else(|e| panic!("sort_by_color seed {seed}: {e}"));
        let t = check_steps(&d);
        assert_eq!(t.steps.len(), 3);
        check_sorted(&t, &format!("3-step sort seed {seed}"));
        let zones: BTreeSet<&str> = t.final_scene.zones.iter().map(|z| z.id.as_str()).collect();
        assert!(zones.len() == 3 || zones.len() == 4, "{zones:?}");
        for z in ["red_bin", "blue_bin", "green_bin"] {
            assert!(zones.contains(z), "seed {seed}: {zones:?}");
        }
    }
}

#[test]
fn single_step_tasks_have_one_step() {
    for task in ["place_next_to", "place_next_to_orange", "place_at"] {
        for seed in 0..10 {
            let d = Demo::new(task, seed, Difficulty::Normal).unwrap();
            let t = check_steps(&d);
            assert_eq!(t.steps.len(), 1);
            assert_eq!(t.steps[0].object, t.moved);
            assert_eq!(t.steps[0].target, t.target);
            assert!(d.scene().zones.is_empty());
        }
    }
}

#[test]
fn zones_lie_in_reach_inside_the_table_and_clear_of_every_starting_object() {
    for seed in 0..60 {
        let steps = 2 + (seed % 3) as usize;
        let d = Demo::new_with_steps("sort_by_color", seed, Difficulty::Normal, steps).unwrap();
        let sc = d.scene();
        let ids: Vec<&str> = sc.zones.iter().map(|z| z.id.as_str()).collect();
        assert!(sc.zones.len() == steps || sc.zones.len() == steps + 1, "{ids:?}");
        for z in &sc.zones {
            assert!(
                (z.w - world::ZONE_SIDE).abs() < 1e-12 && (z.h - world::ZONE_SIDE).abs() < 1e-12
            );
            let (x0, x1, y0, y1) =
                (z.x - z.w / 2.0, z.x + z.w / 2.0, z.y - z.h / 2.0, z.y + z.h / 2.0);
            assert!(x0 > 0.0 && x1 < TABLE_LENGTH && y0 > 0.0 && y1 < TABLE_WIDTH);
            assert!(x0 >= REACH_X.0 && x1 <= REACH_X.1 && y0 >= REACH_Y.0 && y1 <= REACH_Y.1);
            // Away from the fiducials.
            for f in world::camera::FIDUCIALS {
                let dx = (f[0] - z.x).abs() - z.w / 2.0;
                let dy = (f[1] - z.y).abs() - z.h / 2.0;
                assert!(dx.max(dy) > 0.05, "{} near fiducial {f:?}", z.id);
            }
            // No object starts in a zone; distractors never share a role's classes.
            for o in &sc.objects {
                let s = o.superellipse();
                assert!(
                    world::generate::clear_of_zone(&s, z, world::generate::MIN_GAP - 1e-9),
                    "seed {seed}: {} starts on {}",
                    o.id,
                    z.id
                );
            }
        }
        let roles = d.task.roles_for(steps);
        for c in &d.generated.classes[steps..] {
            assert!(!roles.iter().any(|r| r.color == c.color && r.shape == c.shape), "{c:?}");
        }
    }
}

#[test]
fn calibration_and_scene_files_carry_the_zones() {
    let dir = tempfile::tempdir().unwrap();
    let d = Demo::new_with_steps("sort_by_color", 3, Difficulty::Normal, 3).unwrap();
    let [calib, scene, truth] = d.write_json_files(dir.path()).unwrap();
    let c = Calibration::load(&calib).unwrap();
    let s = Scene::load(&scene).unwrap();
    assert_eq!(c.zones, s.zones);
    assert_eq!(s.zones, d.scene().zones);
    assert!(!s.zones.is_empty());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(truth).unwrap()).unwrap();
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 3);
    for s in steps {
        let keys: BTreeSet<&str> = s.as_object().unwrap().keys().map(String::as_str).collect();
        let want: BTreeSet<&str> =
            ["from", "to", "object", "reference", "zone", "target"].into_iter().collect();
        assert_eq!(keys, want);
        assert!(s["reference"].is_null() && s["zone"].is_string());
        for k in ["x", "y", "theta"] {
            assert!(s["target"][k].is_f64());
        }
    }
    // A line-up has references and no zones (null in JSON).
    let l = Demo::new("line_up", 3, Difficulty::Normal).unwrap();
    let v: serde_json::Value = serde_json::from_str(&l.truth_json()).unwrap();
    assert_eq!(v["steps"][1]["reference"], v["steps"][0]["object"]);
    assert!(v["steps"][0]["zone"].is_null());
    let files = l.write_json_files(dir.path()).unwrap();
    assert!(Calibration::load(&files[0]).unwrap().zones.is_empty());
}

#[test]
fn multi_step_demos_are_deterministic_per_seed() {
    for (task, steps) in [("line_up", 2), ("sort_by_color", 4), ("sort_by_color", 2)] {
        let a = Demo::new_with_steps(task, 11, Difficulty::Hard, steps).unwrap().truth_json();
        let b = Demo::new_with_steps(task, 11, Difficulty::Hard, steps).unwrap().truth_json();
        let c = Demo::new_with_steps(task, 12, Difficulty::Hard, steps).unwrap().truth_json();
        assert_eq!(a, b, "{task}");
        assert_ne!(a, c, "{task}");
        let t: Truth = serde_json::from_str(&a).unwrap();
        assert_eq!(t.steps.len(), steps);
    }
    // The task scene of a seed is the initial scene of the demo of that seed.
    let t = world::task("sort_by_color").unwrap();
    let g = world::generate_task_scene(5, world::demo::distractors_for_seed(5), Some((t, 3)));
    assert_eq!(
        g.unwrap().scene,
        *Demo::new_with_steps("sort_by_color", 5, Difficulty::Easy, 3).unwrap().scene()
    );
}

#[test]
fn bad_step_counts_are_refused_with_the_allowed_counts() {
    for (task, n) in [("line_up", 3), ("sort_by_color", 7), ("sort_by_color", 1), ("place_at", 2)] {
        let e = Demo::new_with_steps(task, 1, Difficulty::Normal, n).unwrap_err();
        assert!(matches!(e, world::WorldError::BadSteps { .. }), "{task} {n}");
        let m = e.to_string();
        assert!(m.contains(task) && m.contains(&n.to_string()), "{m}");
    }
    let t = world::task("sort_by_color").unwrap();
    assert!(world::generate_task_scene(1, 3, Some((t, 5))).is_err());
}

#[test]
fn carried_objects_follow_the_hand_only_during_their_own_step() {
    for seed in [2, 6] {
        let d = Demo::new_with_steps("sort_by_color", seed, Difficulty::Normal, 3).unwrap();
        for (k, st) in d.demonstration.steps.iter().enumerate() {
            let id = &d.scene().objects[st.moved].id;
            let at = |f: usize| d.objects_at(f as f64).into_iter().find(|o| &o.id == id).unwrap();
            let start = d.scene().objects[st.moved].pose;
            for f in (0..=st.grasp_frame).step_by(5) {
                assert_eq!(at(f).pose, start, "seed {seed} step {k} frame {f}");
            }
            let put = at(st.release_frame);
            for f in (st.release_frame..d.frames()).step_by(5) {
                assert_eq!(at(f), put, "seed {seed} step {k} frame {f}");
            }
            let mid = (st.grasp_frame + st.release_frame) / 2;
            assert_ne!(at(mid).pose, start, "seed {seed} step {k}: carried mid-transfer");
        }
    }
}

//! What one command writes, every command that reads it accepts: property tests over the
//! world's generator (seed, task, object count, steps, difficulty), each output passed to
//! every reader. A reader may answer "cannot" (exit 1) — a scene where the task has no
//! binding — but never refuse the file (exit 2) or crash.

use std::path::Path;
use std::process::Command;

use proptest::prelude::*;

/// The world's tasks, as `--task` takes them.
const TASKS: &[&str] =
    &["place_next_to", "place_next_to_orange", "place_at", "line_up", "sort_by_color"];
const DIFFICULTIES: &[&str] = &["easy", "normal", "hard"];

/// One command run in `dir`: its exit status, stdout and stderr.
fn run(dir: &Path, args: &[&str]) -> (i32, Vec<u8>, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).current_dir(dir).output().unwrap();
    (out.status.code().unwrap_or(-1), out.stdout, String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Fails the case unless `args` exits 0.
fn done(dir: &Path, args: &[&str]) -> Result<Vec<u8>, TestCaseError> {
    let (code, out, err) = run(dir, args);
    prop_assert_eq!(code, 0, "{:?}: {}", args, err);
    Ok(out)
}

/// Fails the case unless `args` answers (exit 0 or 1, no panic).
fn answered(dir: &Path, args: &[&str]) -> Result<(), TestCaseError> {
    let (code, _, err) = run(dir, args);
    prop_assert!(code == 0 || code == 1, "{:?}: exit {}\n{}", args, code, err);
    prop_assert!(!err.contains("panicked"), "{:?}: {}", args, err);
    Ok(())
}

/// Every reader of a scene file, on `scene` (the scene JSON or an observation), asked for
/// `task` of `arity` parameters.
fn read_scene(
    dir: &Path,
    scene: &str,
    (task, arity): (&str, usize),
    run_dir: &str,
) -> Result<(), TestCaseError> {
    done(dir, &["check", scene])?;
    let vars: Vec<String> = (0..arity).map(|i| format!("V{i}")).collect();
    answered(dir, &["query", "--scene", scene, &format!("{task}({})", vars.join(", "))])?;
    answered(dir, &["triggers", "--scene", scene])?;
    answered(
        dir,
        &["imitate", task, "--scene", scene, "--out", run_dir, "--no-prompt", "--no-video"],
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// `world scene`'s scene, calibration and image, and perception's scene of that image.
    #[test]
    fn a_world_scene_and_what_perception_sees_in_it_are_accepted_by_every_reader(
        seed in 0u64..1_000_000_000,
        task in prop::option::of(0..TASKS.len()),
        objects in 0usize..9,
        steps in 2usize..5,
        difficulty in 0..DIFFICULTIES.len(),
    ) {
        let d = super::scratch();
        let p = d.path();
        let (seed, objects, steps) = (seed.to_string(), (objects + 1).to_string(), steps.to_string());
        let mut args = vec!["world", "scene", "--seed", &seed, "--objects", &objects, "--out", "w",
            "--difficulty", DIFFICULTIES[difficulty]];
        if let Some(t) = task {
            args.extend(["--task", TASKS[t]]);
            if TASKS[t] == "sort_by_color" {
                args.extend(["--steps", &steps]);
            }
        }
        done(p, &args)?;
        done(p, &["check", "w/scene.json", "--physical"])?;
        done(p, &["check", "--calib", "w/calibration.json"])?;
        read_scene(p, "w/scene.json", ("put_in_zone", 2), "run_truth")?;
        let seen = done(p, &["observe", "--scene", "w/scene.png", "--calib", "w/calibration.json", "--json"])?;
        std::fs::write(p.join("seen.json"), seen).unwrap();
        read_scene(p, "seen.json", ("put_in_zone", 2), "run_seen")?;
        read_scene(p, "seen.json", ("place_next_to", 2), "run_next")?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2, ..ProptestConfig::default() })]

    /// A demonstration from `world demo`, its observation used as a scene, and the task
    /// learned from it: asked, shown, imitated.
    #[test]
    fn a_demonstration_its_observation_and_the_task_learned_from_it_are_accepted_by_every_reader(
        seed in 0u64..1_000_000_000,
        task in 0usize..3,
    ) {
        let d = super::scratch();
        let p = d.path();
        let seed = seed.to_string();
        done(p, &["world", "demo", "--task", TASKS[task], "--seed", &seed, "--out", "d"])?;
        let obs = done(p, &["observe", "d/demo.avi", "--calib", "d/calibration.json", "--json"])?;
        std::fs::write(p.join("obs.json"), obs).unwrap();
        read_scene(p, "obs.json", ("place_next_to", 2), "run_obs")?;
        done(p, &["learn", "d", "--name", "learned_here"])?;
        done(p, &["kb", "show", "learned_here"])?;
        done(p, &["kb", "list"])?;
        // As many parameters as the learner found roles (the object moved, its references).
        let text = std::fs::read_to_string(p.join("kb/tasks/learned_here.rules")).unwrap();
        let head = text.split("task learned_here(").nth(1).and_then(|t| t.split(')').next());
        prop_assert!(head.is_some(), "no task head in\n{}", text);
        let learned = ("learned_here", head.unwrap().split(',').count());
        read_scene(p, "d/scene.json", learned, "run_learned")?;
        read_scene(p, "obs.json", learned, "run_learned_obs")?;
    }
}

//! `mimesis demo` end to end (without videos, one new scene for the single-step task): every
//! part of the story does what it says, including part 5, the task of several steps — a
//! 3-step sort demonstrated, segmented into 3 steps and learned as one composite, imitated
//! step by step in new scenes with every step's goal holding on the scene perceived after
//! it, and a scene where a later step cannot be done refused before anything moves, the
//! step and the literal named. ~1 min in release.
#![cfg(feature = "vision")]

use std::path::PathBuf;

use mimesis::demo::{run, DemoOptions, LEARNED_COMPOSITE};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_demo_tells_the_whole_story_including_a_task_of_several_steps() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("demo");
    let opts = DemoOptions {
        out: out.clone(),
        // Not the CLI's default story (seed 3): another teacher and other scenes.
        seed: 2,
        scenes: 1,
        kb: Some(root().join("kb")),
        rules: Some(root().join("rules")),
        composite_scenes: 2,
        video: false,
    };
    let s = run(&opts).unwrap();

    // Parts 1–4: the single-step task.
    assert!(s.learned.contains("task place_beside("), "{}", s.learned);
    assert_eq!(s.imitations.len(), 1);
    assert!(s.imitations.iter().all(|(_, ok)| *ok), "{:?}", s.imitations);
    let arms: Vec<_> = s.other_arms.iter().map(|a| a.0).collect();
    assert_eq!(arms, ["ur5e", "panda"]);
    for (robot, seed, done) in &s.other_arms {
        assert!(done, "the {robot} did not do the task in seed {seed}");
    }
    assert!(s.refused, "the scene without a red sponge was not refused");
    assert!(s.after_teaching, "not done after the second demonstration");

    // Part 5: segmented into the 3 steps the teacher did, written as one composite.
    let m = &s.multistep;
    assert_eq!(m.demonstrated, 3);
    assert_eq!(m.segmented, 3, "{}", m.text);
    for k in 1..=3 {
        assert!(m.text.contains(&format!("task {LEARNED_COMPOSITE}_step{k}(")), "{}", m.text);
    }
    assert!(m.text.contains(&format!("task {LEARNED_COMPOSITE}(A, B, C)")), "{}", m.text);
    assert_eq!(m.text.matches("transfer_zone(").count(), 3, "{}", m.text);
    for z in ["red_bin", "blue_bin", "green_bin"] {
        assert!(m.text.contains("not in_zone(") && m.text.contains(z), "{z}");
    }
    let written = out.join("kb/tasks").join(format!("{LEARNED_COMPOSITE}.rules"));
    assert_eq!(std::fs::read_to_string(&written).unwrap(), m.text);

    // Imitated step by step: every step ran and its goal held on what was seen after it.
    assert_eq!(m.runs.len(), 2);
    for r in &m.runs {
        assert_eq!(r.steps.len(), 3, "seed {}: {:?}", r.seed, r.steps);
        assert!(r.steps.iter().all(|(_, ok)| *ok), "seed {}: {:?}", r.seed, r.steps);
        assert!(r.goal_holds, "seed {}", r.seed);
        for (k, (call, _)) in r.steps.iter().enumerate() {
            assert!(call.starts_with(&format!("{LEARNED_COMPOSITE}_step{}(", k + 1)), "{call}");
        }
    }

    // A later step refused before anything moved, named with its literal.
    let f = m.refusal.as_ref().expect("a scene for the refusal was found");
    assert!(f.nothing_moved, "{f:?}");
    let k = f.failed_step.expect("the refusal names a step");
    assert!(k >= 2, "step {k} is not a later step");
    let literal = f.literal.as_deref().expect("the refusal names a literal");
    assert!(literal.contains("in_zone("), "{literal}");
    let call = format!("step {k} ({LEARNED_COMPOSITE}_step{k}(");
    assert!(f.message.contains(&call), "{}", f.message);
    assert!(f.message.contains(literal), "{}", f.message);
    let refused_dir = out.join("multistep/step-already-done");
    assert!(refused_dir.join("outcome.json").is_file());
    assert!(!refused_dir.join("trajectory.json").exists(), "a trajectory was written");

    // The report shows the steps on the trajectory plot and the composite's text.
    let png = std::fs::read(out.join("multistep/trajectory_steps.png")).unwrap();
    assert!(png.len() > 10_000 && png.starts_with(b"\x89PNG\r\n\x1a\n"));
    let html = std::fs::read_to_string(&s.report).unwrap();
    assert!(html.contains("multistep/trajectory_steps.png"));
    assert!(html.contains("5. A task of several steps"));
    assert!(html.contains("5.2 When a later step cannot be done"));
    assert!(html.contains("<th>placed</th>") && html.contains("<th>goal holds (seen)</th>"));
    assert!(html.contains(&format!("task {LEARNED_COMPOSITE}_step3(")));
}

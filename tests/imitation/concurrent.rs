//! Found in review: learners writing the same task at once lose no demonstration.

use mimesis::imitation::observe::record_task;
use mimesis::imitation::{Destination, LearnedRole, LearnedTask, PickPlace};

/// The task `tidy` as learned from demonstration `demo`: the red square into the bin.
fn learned(demo: usize) -> LearnedTask {
    LearnedTask {
        name: "tidy".into(),
        roles: vec![LearnedRole {
            var: "A".into(),
            concepts: vec![("color".into(), "red".into()), ("shape".into(), "square".into())],
            learned_from: "ps1".into(),
        }],
        steps: vec![PickPlace { object: 0, placement: Destination::Zone { zone: "bin".into() } }],
        provenance: format!("demo{demo}"),
    }
}

#[test]
fn concurrent_learners_of_one_task_lose_no_demonstration() {
    const LEARNERS: usize = 8;
    for round in 0..5 {
        let kb = tempfile::tempdir().unwrap();
        std::thread::scope(|s| {
            for d in 0..LEARNERS {
                let kb = kb.path();
                s.spawn(move || record_task(learned(d), kb).unwrap());
            }
        });
        let text = std::fs::read_to_string(kb.path().join("tasks/tidy.rules")).unwrap();
        for d in 0..LEARNERS {
            assert!(text.contains(&format!("demo{d}")), "round {round}: demo{d} lost:\n{text}");
        }
    }
}

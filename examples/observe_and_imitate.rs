//! Observe and imitate: a demonstration is generated, observed from its pixels, learned as a
//! rule, and imitated by the simulated arm in a new scene.
//!
//! `cargo run --release --example observe_and_imitate [OUT_DIR]`

use std::path::PathBuf;

use mimesis::imitation::observe::learn_demo;
use mimesis::imitation::Imitator;
use mimesis::world::arm::SimArm;
use mimesis::world::{generate_scene, task, write_demo, Demo, Difficulty};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).map(PathBuf::from).unwrap_or_else(|| "out/example".into());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));

    // A knowledge base of our own: the shipped concepts and robot, no learned tasks yet.
    let kb = out.join("kb");
    for part in ["concepts", "robots"] {
        std::fs::create_dir_all(kb.join(part))?;
        for e in std::fs::read_dir(root.join("kb").join(part))? {
            let e = e?;
            std::fs::copy(e.path(), kb.join(part).join(e.file_name()))?;
        }
    }
    std::fs::copy(root.join("kb/actions.json"), kb.join("actions.json"))?;

    // The teacher of seed 3 puts the yellow sponge next to the red one.
    let demo = Demo::new("place_next_to", 3, Difficulty::Normal)?;
    let dir = out.join("demonstration");
    write_demo(&demo, &dir, false)?;

    // Observation mode: perception reads demo.avi and calibration.json only.
    let learned = learn_demo(&dir, "put_beside", &kb)?;
    println!("learned from {} key-frames:\n{}", learned.observation.keyframes.len(), learned.text);

    // Imitation mode in a new scene.
    let scene = generate_scene(77, 3, Some(task("place_next_to")?))?.scene;
    let im = Imitator::load(&root.join("rules"), &kb)?;
    let mut arm = SimArm::new(im.robot.clone(), im.robot.home(), scene.clone());
    let (outcome, _plan) = im.imitate("put_beside", &scene, &mut arm, |a| Ok(a.scene().clone()))?;
    println!(
        "in the new scene: can do {}, executed {}, goal holds {} — plan {}",
        outcome.can_do(),
        outcome.executed(),
        outcome.goal_holds(),
        outcome.plan().join(", ")
    );
    Ok(())
}

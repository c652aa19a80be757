//! Write your own rules: a task defined in a string, asked in a generated scene.
//!
//! `cargo run --release --example own_rules`
//!
//! The rules use the default knowledge base's concepts (`kb/`), the engine's spatial
//! built-ins (`near`, `left_of`, `width`, …) and a derived predicate of their own.

use mimesis::concepts::Knowledge;
use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::situation::Situation;

const RULES: &str = r#"
% Anchored predicates mean regions of the conceptual spaces in kb/.
anchored yellow/1, red/1, blue/1 in color.
anchored rectangle/1, circle/1 in shape.

% A sponge is a rectangle small enough for the gripper.
sponge(X) :- rectangle(X), width(X, W), W <= 0.08.

% Put a yellow sponge next to any red or blue object it is not already near.
target(Y) :- red(Y).
target(Y) :- blue(Y).
task tidy(S, T) :- yellow(S), sponge(S), target(T), S != T, not near(S, T)
    => reach(S), grasp(S), transfer_relative(S, T).
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let kb = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("kb");
    let knowledge = Knowledge::load(&kb)?;
    let program =
        Program::from_sources(&[("tidy.rules".into(), RULES.into())]).map_err(|d| d.to_string())?;
    let spec = mimesis::world::task("place_next_to")?;
    let scene = mimesis::world::generate_scene(42, 4, Some(spec))?.scene;
    let situation = Situation { scene, motions: Vec::new() };
    let mut model = Model::build(&program, &situation, &knowledge)?;
    let answer = model.query("tidy(S, T)", Want::All).map_err(|e| e.to_string())?;
    println!("{}", answer.to_json());
    Ok(())
}

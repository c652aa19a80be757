//! Inspect grounding: from a symbol to its region, to the points that formed it, to the
//! objects of a scene it holds for — and, for a query's binding, the chain symbol → region →
//! point → object.
//!
//! `cargo run --release --example grounding`

use mimesis::concepts::{color_coords, Knowledge, COLOR};
use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::situation::Situation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let knowledge = Knowledge::load(&root.join("kb"))?;
    let spec = mimesis::world::task("place_next_to")?;
    let scene = mimesis::world::generate_scene(7, 3, Some(spec))?.scene;

    // The symbol `yellow`: its domain, prototype, region and member points.
    let g = knowledge.grounding(COLOR, "yellow")?;
    let r = &g.regions[0];
    println!("yellow ∈ {} {:?}", g.domain, g.dimensions);
    println!("  prototype {:?}", r.prototype);
    println!("  ellipsoid radius {:.2}, bounds {:?}", r.radius, r.bounds);
    println!(
        "  formed from {} points, e.g. {:?}",
        r.members.len(),
        r.members.first().map(|m| &m.id)
    );
    for o in &scene.objects {
        let m = knowledge.object_membership(COLOR, "yellow", o)?;
        println!(
            "  {} at {:?}: member {}, typicality {:.2}",
            o.id,
            color_coords(&o.color),
            m.member,
            m.typicality
        );
    }

    // A binding of the paper's task, each anchored fact traced to its object.
    let program = Program::load_dirs(&root.join("rules"), &root.join("kb"))?;
    let situation = Situation { scene, motions: Vec::new() };
    let mut model = Model::build(&program, &situation, &knowledge)?;
    let answer = model.query("place_next_to(A, B)", Want::Limit(1)).map_err(|e| e.to_string())?;
    for b in &answer.bindings {
        println!("binding {:?} (score {:.2})", b.vars, b.score);
        for f in &b.grounding {
            println!(
                "  {}({}) in {}: typicality {:.2}",
                f.symbol, f.object, f.domain, f.typicality
            );
        }
    }
    Ok(())
}

//! Writes the input facts of the university ontology (tests/logic/university.rules) for
//! DEPARTMENTS generated departments (about 4,000 facts each, 15 to a university) into DIR, as tab-separated `NAME.facts` files for `mimesis run`, plus `facts.lp` (the same
//! tuples as ASP facts, for clingo).
//!
//! Run: `cargo run --release --example university_facts -- 25 /tmp/univ` (about 101,000
//! facts), then `mimesis run tests/logic/university.rules --facts /tmp/univ --output
//! /tmp/univ/out`.

#[path = "../benches/university/generate.rs"]
mod generate;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(departments), Some(dir)) = (args.get(1).and_then(|m| m.parse().ok()), args.get(2))
    else {
        eprintln!("usage: university_facts DEPARTMENTS DIR");
        std::process::exit(2);
    };
    let facts = generate::generate(departments, 7);
    let dir = std::path::Path::new(dir);
    let written = generate::write_facts(&facts, dir)
        .and_then(|()| std::fs::write(dir.join("facts.lp"), generate::asp_facts(&facts)));
    if let Err(e) = written {
        eprintln!("cannot write {}: {e}", dir.display());
        std::process::exit(1);
    }
    eprintln!("{} facts in {}", generate::count(&facts), dir.display());
}

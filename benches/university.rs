//! The engine on an ontology: the university ontology of tests/logic/university.rules (56
//! rules in the shape of LUBM: class and property hierarchies, inverses, domains and ranges,
//! defined classes, a transitive subOrganizationOf, LUBM's 14 queries) on generated
//! universities (benches/university/generate.rs) of 1, 8 and 25 departments (about 4,000,
//! 32,000 and 101,000 input facts), against clingo 5 on the same rules and facts when Debian's
//! `clingo` is installed.
//!
//! `engine` times what `mimesis run` spends evaluating (deriving every relation, facts already
//! read); `engine_with_facts` adds reading the facts files.
//!
//! Run: `cargo bench --bench university` (`-- engine` for the engine alone).

#[path = "university/generate.rs"]
mod generate;

use std::path::{Path, PathBuf};

use divan::{black_box, Bencher};
use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::situation::{NoConcepts, Situation};

/// Departments of the generated universities (about 4,000 facts each).
const SIZES: [usize; 3] = [1, 8, 25];
const RULES: &str = "tests/logic/university.rules";

fn main() {
    divan::main();
}

/// The facts directory of a size, written once per bench run (under the target directory).
fn facts_dir(departments: usize) -> PathBuf {
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or(PathBuf::from("target"), PathBuf::from);
    let dir = target.join(format!("university-bench/{departments}"));
    let facts = generate::generate(departments, 7);
    generate::write_facts(&facts, &dir).expect("write the facts");
    std::fs::write(dir.join("facts.lp"), generate::asp_facts(&facts)).expect("write facts.lp");
    eprintln!("{departments} departments: {} facts", generate::count(&facts));
    dir
}

fn program(facts: &Path) -> Program {
    let text = std::fs::read_to_string(RULES).expect("run from the crate root");
    let mut p = Program::from_sources(&[(RULES.into(), text)]).unwrap_or_else(|d| panic!("{d}"));
    p.load_facts(facts).expect("read the facts");
    p
}

fn derive(p: &Program) -> usize {
    Model::build(p, &Situation::default(), &NoConcepts).expect("derive").fact_count()
}

#[divan::bench(args = SIZES, sample_count = 5)]
fn engine(b: Bencher, departments: usize) {
    let p = program(&facts_dir(departments));
    b.bench(|| derive(black_box(&p)));
}

#[divan::bench(args = SIZES, sample_count = 5)]
fn engine_with_facts(b: Bencher, departments: usize) {
    let dir = facts_dir(departments);
    b.bench(|| derive(&program(black_box(&dir))));
}

/// clingo 5 on the same rules (the `.rules` file less its directives, which ASP reads as
/// is) and facts, as a process: skipped when `clingo` is not on PATH.
#[divan::bench(args = SIZES, sample_count = 3)]
fn clingo(b: Bencher, departments: usize) {
    let dir = facts_dir(departments);
    let Some(lp) = generate::clingo_program(RULES, &dir, "university") else { return };
    b.bench(|| generate::run_clingo(&lp, &dir));
}

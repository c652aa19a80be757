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
use mimesis::logic::program::Program;

/// Departments of the generated universities (about 4,000 facts each).
const SIZES: [usize; 3] = [1, 8, 25];
const RULES: &str = "tests/logic/university.rules";

fn main() {
    divan::main();
}

/// The facts directory of a size, written once per bench run (under the target directory).
fn facts_dir(departments: usize) -> PathBuf {
    let facts = generate::generate(departments, 7);
    eprintln!("{departments} departments: {} facts", generate::count(&facts));
    generate::bench_dir("university", departments, &facts)
}

fn program(facts: &Path) -> Program {
    generate::program(RULES, facts)
}

use generate::derive;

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

//! What the generated-program benches share: facts as relation tuples, written as facts files
//! for `mimesis run` and as ASP facts for clingo, and clingo run on the same rules.

#![allow(dead_code)] // each includer uses part of it

use std::path::{Path, PathBuf};

/// The relations' tuples, by relation name (fields as written in a facts file).
pub type Facts = Vec<(&'static str, Vec<Vec<String>>)>;

/// How many facts there are in all.
pub fn count(facts: &Facts) -> usize {
    facts.iter().map(|(_, t)| t.len()).sum()
}

/// Writes each relation as `NAME.facts` (tab-separated) into `dir`.
pub fn write_facts(facts: &Facts, dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    for (rel, tuples) in facts {
        let mut text = String::new();
        for t in tuples {
            text += &t.join("\t");
            text.push('\n');
        }
        std::fs::write(dir.join(format!("{rel}.facts")), text)?;
    }
    Ok(())
}

/// The facts as ASP text (`edge(a,b).`), for clingo.
pub fn asp_facts(facts: &Facts) -> String {
    let mut text = String::new();
    for (rel, tuples) in facts {
        for t in tuples {
            text += &format!("{rel}({}).\n", t.join(","));
        }
    }
    text
}

/// The rules file `rules` as an ASP program (less its directives, which ASP reads as is),
/// written as `DIR/NAME.lp`; `None` when `clingo` is not on PATH.
pub fn clingo_program(rules: &str, dir: &Path, name: &str) -> Option<PathBuf> {
    if std::process::Command::new("clingo").arg("--version").output().is_err() {
        eprintln!("clingo is not installed: skipped");
        return None;
    }
    let text = std::fs::read_to_string(rules).expect("run from the crate root");
    let asp: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with('.'))
        .map(|l| l.to_string() + "\n")
        .collect();
    let lp = dir.join(format!("{name}.lp"));
    std::fs::write(&lp, asp).expect("write the ASP program");
    Some(lp)
}

/// Runs clingo on the program `lp` and `DIR/facts.lp`, computing every model.
pub fn run_clingo(lp: &Path, dir: &Path) {
    let out = std::process::Command::new("clingo")
        .args([lp.as_os_str(), dir.join("facts.lp").as_os_str()])
        .args(["-q", "-V0"])
        .output()
        .expect("run clingo");
    // clingo exits 30 (satisfiable, all models found) on a stratified program.
    assert!(matches!(out.status.code(), Some(10 | 30)), "clingo failed: {out:?}");
}

/// Writes `facts` (facts files and `facts.lp`) into `TARGET/BENCH-bench/SIZE` once per bench
/// run, under the target directory; returns that directory.
pub fn bench_dir(bench: &str, size: usize, facts: &Facts) -> PathBuf {
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or(PathBuf::from("target"), PathBuf::from);
    let dir = target.join(format!("{bench}-bench/{size}"));
    write_facts(facts, &dir).expect("write the facts");
    std::fs::write(dir.join("facts.lp"), asp_facts(facts)).expect("write facts.lp");
    dir
}

/// The program of the rules file `rules` with its `.input` facts read from `facts`.
pub fn program(rules: &str, facts: &Path) -> mimesis::logic::program::Program {
    let text = std::fs::read_to_string(rules).expect("run from the crate root");
    let mut p = mimesis::logic::program::Program::from_sources(&[(rules.into(), text)])
        .unwrap_or_else(|d| panic!("{d}"));
    p.load_facts(facts).expect("read the facts");
    p
}

/// Derives every relation of `p` (no scene); the number of facts.
pub fn derive(p: &mimesis::logic::program::Program) -> usize {
    use mimesis::logic::situation::{NoConcepts, Situation};
    mimesis::logic::model::Model::build(p, &Situation::default(), &NoConcepts)
        .expect("derive")
        .fact_count()
}

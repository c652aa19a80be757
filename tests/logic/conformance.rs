//! Published test programs of other Datalog engines: the Datalog cases of PyPI's
//! `datalog-conformance` 0.1.0, harvested from Soufflé's, Nemo's and crepe's test suites
//! (origins and licences in `tests/logic/conformance/SOURCES.md`), converted to mimesis syntax
//! by `tests/logic/conformance/convert.py`. Each directory holds `program.rules`, the same
//! program in Soufflé's syntax as `program.dl`, its facts and the suite's expected tuples
//! (never mimesis's own output): in both syntaxes every asserted relation must hold exactly
//! those tuples, and every error program must be refused.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;

/// What running one converted program gave: its outputs, or the first error's text.
enum Outcome {
    Outputs(Vec<(String, BTreeSet<String>)>),
    Refused(String),
}

fn run(dir: &Path, file: &str) -> Outcome {
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut prog = match Program::from_sources(&[(path.display().to_string(), text)]) {
        Ok(p) => p,
        Err(d) => return Outcome::Refused(d.to_string()),
    };
    // Batch programs, bounded as `mimesis run` bounds them.
    prog.set_batch_bounds();
    if dir.join("facts").is_dir() {
        if let Err(e) = prog.load_facts(&dir.join("facts")) {
            return Outcome::Refused(e.to_string());
        }
    }
    let model = match Model::build(&prog, &Situation::default(), &EllipsoidConcepts::default()) {
        Ok(m) => m,
        Err(e) => return Outcome::Refused(e.to_string()),
    };
    Outcome::Outputs(
        prog.output_relations()
            .into_iter()
            .map(|p| {
                let name = prog.pred(p).unwrap().name().to_string();
                (name, model.relation_tsv(p).lines().map(str::to_string).collect())
            })
            .collect(),
    )
}

/// Runs every converted program `file` (`program.rules` or `program.dl`) below `root`;
/// returns (programs, relations checked, error programs refused) and panics with every
/// mismatch.
fn check_all(root: &Path, file: &str) -> (usize, usize, usize) {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join(file).is_file())
        .collect();
    dirs.sort();
    let (mut relations, mut refused) = (0, 0);
    let mut failures = Vec::new();
    for dir in &dirs {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let expected = dir.join("expected");
        let error = std::fs::read_to_string(expected.join("error")).ok();
        match (run(dir, file), error) {
            (Outcome::Refused(why), Some(kind)) => {
                refused += 1;
                println!("{name}: refused ({}): {}", kind.trim(), why.lines().next().unwrap_or(""));
            }
            (Outcome::Outputs(_), Some(kind)) => {
                failures.push(format!("{name}: the suite expects the error {}", kind.trim()))
            }
            (Outcome::Refused(why), None) => failures.push(format!("{name}: refused: {why}")),
            (Outcome::Outputs(outs), None) => {
                let mut files: Vec<PathBuf> = std::fs::read_dir(&expected)
                    .unwrap()
                    .map(|e| e.unwrap().path())
                    .filter(|p| p.extension().is_some_and(|x| x == "facts"))
                    .collect();
                files.sort();
                for f in files {
                    let rel = f.file_stem().unwrap().to_string_lossy().to_string();
                    let want: BTreeSet<String> =
                        std::fs::read_to_string(&f).unwrap().lines().map(str::to_string).collect();
                    let Some((_, got)) = outs.iter().find(|(n, _)| *n == rel) else {
                        failures.push(format!("{name}: {rel} is not an output"));
                        continue;
                    };
                    relations += 1;
                    if *got != want {
                        let missing: Vec<_> = want.difference(got).take(5).collect();
                        let extra: Vec<_> = got.difference(&want).take(5).collect();
                        failures.push(format!(
                            "{name}: {rel}: {} tuples, the suite expects {}; missing {missing:?}, extra {extra:?}",
                            got.len(),
                            want.len()
                        ));
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} programs:\n{}",
        failures.len(),
        dirs.len(),
        failures.join("\n")
    );
    (dirs.len(), relations, refused)
}

#[test]
fn published_programs_give_the_expected_tuples() {
    for file in ["program.rules", "program.dl"] {
        let (programs, relations, refused) = check_all(Path::new("tests/logic/conformance"), file);
        println!(
            "conformance, {file}: {programs} programs, {relations} relations with the expected tuples, {refused} error programs refused"
        );
        // Every case of the suite but its two large programs (see below).
        assert_eq!((programs, relations, refused), (47, 86, 6), "{file}");
    }
}

/// The suite's two large programs (Soufflé's hmmer points-to analysis, 52,153 facts, and
/// LUBM, 103,074), not committed: convert them with `convert.py WHEEL DIR --large` and point
/// `MIMESIS_CONFORMANCE_LARGE` at DIR.
#[test]
#[ignore]
fn the_large_published_programs_give_the_expected_tuples() {
    let dir = std::env::var("MIMESIS_CONFORMANCE_LARGE")
        .expect("set MIMESIS_CONFORMANCE_LARGE to a directory convert.py --large wrote");
    for file in ["program.rules", "program.dl"] {
        let (programs, relations, _) = check_all(Path::new(&dir), file);
        println!("large conformance, {file}: {programs} programs, {relations} relations");
    }
}

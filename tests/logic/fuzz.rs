//! Random and mutated rule files, in both dialects (`*.rules`, Soufflé's `*.dl`), never make
//! the loader (or a query, or trigger evaluation, on what loads) panic, and every diagnostic
//! renders with a location inside its file.

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;
use mimesis::scene::Scene;
use proptest::prelude::*;

/// The seed files: the file name a mutant is loaded as (its dialect) and the text.
fn seeds() -> Vec<(&'static str, String)> {
    let mut v: Vec<(&str, String)> =
        ["rules/library.rules", "rules/paper.rules", "benches/logic/bench.rules"]
            .iter()
            .map(|p| ("fuzz.rules", std::fs::read_to_string(p).unwrap()))
            .collect();
    let mut paths: Vec<_> =
        std::fs::read_dir("tests/logic").unwrap().map(|e| e.unwrap().path()).collect();
    paths.sort();
    for p in paths {
        let name = match p.extension().and_then(|x| x.to_str()) {
            Some("rules") => "fuzz.rules",
            Some("dl") => "fuzz.dl",
            _ => continue,
        };
        v.push((name, std::fs::read_to_string(p).unwrap()));
    }
    v
}

fn check(text: &str) -> Result<(), TestCaseError> {
    check_as("fuzz.rules", text)
}

/// Loads `text` as the file `name` (whose extension picks the dialect) and uses what loads.
fn check_as(name: &str, text: &str) -> Result<(), TestCaseError> {
    match Program::from_sources(&[(name.into(), text.to_string())]) {
        Ok(prog) => {
            let scene = Scene::load(std::path::Path::new("tests/logic/table.scene.json")).unwrap();
            let c = EllipsoidConcepts::default().with(
                "color",
                "red",
                &[0.0, 0.8, 0.8],
                &[20.0, 0.5, 0.5],
            );
            let mut m = match Model::build(&prog, &Situation { scene, motions: Vec::new() }, &c) {
                Ok(m) => m,
                // A mutation may divide by zero or overflow: an error, as it should be.
                Err(e @ mimesis::logic::ModelError::Arithmetic { .. }) => {
                    let place = format!("{name}:");
                    prop_assert!(e.to_string().contains(&place));
                    return Ok(());
                }
                // A mutation may make a recursion endless (`step(M) :- step(N), M = N + 1.`
                // once its bound is cut away): the evaluation's bound stops it, as it should.
                Err(
                    mimesis::logic::ModelError::Limit { .. }
                    | mimesis::logic::ModelError::Memory { .. },
                ) => {
                    return Ok(());
                }
                Err(e) => panic!("{e}"),
            };
            for t in prog.tasks().to_vec() {
                let args = t.params().iter().map(|_| "_").collect::<Vec<_>>().join(", ");
                let q = if args.is_empty() {
                    t.name().to_string()
                } else {
                    format!("{}({args})", t.name())
                };
                for w in [Want::All, Want::Exists] {
                    let _ = m.query(&q, w);
                }
            }
            // Triggers: every firing names a trigger and a task of the program.
            for f in m.firings().unwrap() {
                prop_assert!(f.trigger < prog.triggers().len());
                prop_assert!(prog.task(&f.task).is_some());
            }
            let _ = m.trigger_warnings();
        }
        Err(d) => {
            prop_assert!(!d.items.is_empty());
            let text_out = d.to_string();
            for item in &d.items {
                prop_assert!(
                    item.span.start <= text.len() + 1,
                    "span {:?} past the end",
                    item.span
                );
                let place = format!("{name}:");
                prop_assert!(text_out.contains(&place));
            }
        }
    }
    Ok(())
}

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    Swap(usize, usize),
}

fn apply(mut s: String, edits: &[Edit]) -> String {
    for e in edits {
        let n = s.len().max(1);
        let at = |i: usize, s: &String| {
            let mut i = i % n;
            while i > 0 && !s.is_char_boundary(i) {
                i -= 1;
            }
            i.min(s.len())
        };
        match e {
            Edit::Delete(i, len) => {
                let a = at(*i, &s);
                let b = at(a + len, &s).max(a);
                s.replace_range(a..b, "");
            }
            Edit::Insert(i, t) => {
                let a = at(*i, &s);
                s.insert_str(a, t);
            }
            Edit::Swap(i, j) => {
                let (a, b) = (at(*i, &s), at(*j, &s));
                let (a, b) = (a.min(b), a.max(b));
                if let (Some(x), Some(y)) = (s[a..].chars().next(), s[b..].chars().next()) {
                    if a + x.len_utf8() <= b {
                        let mut t = String::new();
                        t.push_str(&s[..a]);
                        t.push(y);
                        t.push_str(&s[a + x.len_utf8()..b]);
                        t.push(x);
                        t.push_str(&s[b + y.len_utf8()..]);
                        s = t;
                    }
                }
            }
        }
    }
    s
}

fn edit() -> impl Strategy<Value = Edit> {
    let token = prop::sample::select(vec![
        ".",
        ",",
        ":-",
        "=>",
        "not ",
        "(",
        ")",
        "_",
        "X",
        "task ",
        "when ",
        "=> t(X)",
        "X = a",
        "anchored ",
        "action ",
        " in ",
        "/1",
        "%",
        "\n",
        "'",
        "-0.5",
        "!=",
        "<=",
        "é",
        "near(X)",
        "object(Y)",
    ]);
    prop_oneof![
        (any::<usize>(), 1usize..8).prop_map(|(i, l)| Edit::Delete(i, l)),
        (any::<usize>(), token).prop_map(|(i, t)| Edit::Insert(i, t.to_string())),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Edit::Swap(i, j)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(text in "[a-zA-Z0-9_(),.:=!<>%' \\n/-]{0,200}") {
        check(&text)?;
    }

    #[test]
    fn random_souffle_text_never_panics(text in "[a-zA-Z0-9_(),.:=!<>%|\" \n/-]{0,200}") {
        check_as("fuzz.dl", &text)?;
    }

    #[test]
    fn arbitrary_unicode_never_panics(text in any::<String>()) {
        check(&text)?;
        check_as("fuzz.dl", &text)?;
    }

    #[test]
    fn mutated_rule_files_never_panic(which in any::<prop::sample::Index>(), edits in prop::collection::vec(edit(), 1..6)) {
        let seeds = seeds();
        let (name, base) = seeds[which.index(seeds.len())].clone();
        check_as(name, &apply(base, &edits))?;
    }
}

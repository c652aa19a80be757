//! Example programs with expected output (egglog style): every `tests/logic/NAME.rules` (and
//! `NAME.dl`, in Soufflé's syntax) is run and its output compared with
//! `tests/logic/NAME.expected`. `BLESS=1` rewrites the expected files (review the diff!).
//!
//! Directives in `%!` comments (`//!` in a `.dl` file):
//! - `%! library` — also load `rules/library.rules` and `rules/paper.rules`;
//! - `%! scene: FILE` — the scene (default `table.scene.json`);
//! - `%! show: p, q` — print every fact of these predicates;
//! - `%! query: TEXT` / `%! exists: TEXT` / `%! limit N: TEXT` — ask the query;
//! - `%! motions: a, b, c` — the observation's motions `m1, m2, …`, labelled (typicality 0.9);
//! - `%! triggers` — print every firing of every trigger, and the scene-time warnings;
//! - `%! facts: DIR` — read the `.input` relations' files from `tests/logic/DIR`;
//! - `%! ask: TEXT` — ask a relation (`path(a, B)`): its bindings;
//! - `%! outputs` — print every `.output` relation as its facts file;
//! - `%! explain: TEXT` — explain the query (`mimesis explain`): the proof tree of its best
//!   answer, or why it cannot be done.
//!
//! Files whose rules do not load print their diagnostics instead.

use std::path::{Path, PathBuf};

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::proof::Proof;
use mimesis::logic::query::{facts_of, Want};
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::{MotionPoint, Situation};
use mimesis::scene::Scene;

fn concepts() -> EllipsoidConcepts {
    EllipsoidConcepts::default()
        .with("color", "red", &[0.0, 0.85, 0.85], &[20.0, 0.4, 0.4])
        .with("color", "yellow", &[55.0, 0.85, 0.85], &[20.0, 0.4, 0.4])
        .with("color", "green", &[120.0, 0.85, 0.85], &[30.0, 0.4, 0.4])
        .with("color", "blue", &[220.0, 0.85, 0.85], &[30.0, 0.4, 0.4])
        .with("shape", "rectangle", &[2.0, 10f64.ln(), 0.05], &[1.0, 1.5, 0.05])
        .with("shape", "circle", &[1.0, 2f64.ln(), 0.04], &[0.3, 0.4, 0.06])
        .with("action", "move_forward", &[0.0, -0.2], &[0.1, 0.15])
        .with("action", "move_left", &[-0.2, 0.0], &[0.15, 0.1])
}

/// The directive lines' texts, after their `%!` or `//!`.
fn directive_lines(text: &str) -> impl Iterator<Item = &str> {
    text.lines().filter_map(|l| l.trim().strip_prefix("%!").or(l.trim().strip_prefix("//!")))
}

fn directives(text: &str, key: &str) -> Vec<String> {
    directive_lines(text)
        .filter_map(|l| l.trim().strip_prefix(key))
        .map(|l| l.trim_start_matches(':').trim().to_string())
        .collect()
}

fn run_case(path: &Path) -> String {
    let dir = path.parent().unwrap();
    let text = std::fs::read_to_string(path).unwrap();
    let mut files = Vec::new();
    if !directives(&text, "library").is_empty() {
        for f in ["rules/library.rules", "rules/paper.rules"] {
            files.push((f.to_string(), std::fs::read_to_string(f).unwrap()));
        }
    }
    let name = format!("tests/logic/{}", path.file_name().unwrap().to_string_lossy());
    files.push((name, text.clone()));
    let mut prog = match Program::from_sources(&files) {
        Ok(p) => p,
        Err(d) => return format!("{d}\n"),
    };
    if let Some(d) = directives(&text, "facts").pop() {
        // Paths shown relative to the repository, as the diagnostics are.
        if let Err(e) = prog.load_facts(&Path::new("tests/logic").join(d)) {
            return format!("error: {e}\n");
        }
    }
    let scene_file = directives(&text, "scene").pop().unwrap_or_else(|| "table.scene.json".into());
    let scene = Scene::load(&dir.join(scene_file)).unwrap();
    let motions = directives(&text, "motions")
        .iter()
        .flat_map(|l| l.split(',').map(|s| s.trim().to_string()).collect::<Vec<_>>())
        .enumerate()
        .map(|(i, label)| MotionPoint {
            id: format!("m{}", i + 1),
            from: 10 * i as u32,
            to: 10 * i as u32 + 10,
            samples: Vec::new(),
            label: Some((label, 0.9)),
        })
        .collect();
    let c = concepts();
    let mut model = match Model::build(&prog, &Situation { scene, motions }, &c) {
        Ok(m) => m,
        Err(e) => return format!("error: {e}\n"),
    };
    let mut out = String::new();
    for preds in directives(&text, "show") {
        for p in preds.split(',').map(str::trim) {
            for (t, s) in facts_of(&model, p) {
                out += &format!("{p}({}) {s:.3}\n", t.join(", "));
            }
        }
    }
    if !directives(&text, "triggers").is_empty() {
        for f in model.firings().unwrap() {
            let vars: Vec<String> = f.vars.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            let g: Vec<String> = f
                .grounding
                .iter()
                .map(|g| format!("{}({}) {:.3}", g.symbol, g.object, g.typicality))
                .collect();
            out += &format!(
                "! {} fires {} | {:.3} | {} | {}\n",
                f.location,
                f.call(),
                f.score,
                vars.join(", "),
                g.join(", ")
            );
        }
        for w in model.trigger_warnings() {
            out += &format!("warning: trigger {} ({}): {}\n", w.trigger, w.location, w.message);
        }
    }
    if !directives(&text, "outputs").is_empty() {
        for p in prog.output_relations() {
            out += &format!("{}.facts:\n{}", prog.pred(p).unwrap().name(), model.relation_tsv(p));
        }
    }
    for q in directives(&text, "ask") {
        out += &format!("? {q}\n");
        match model.query_relation(&q) {
            Err(e) => out += &format!("error: {e}\n"),
            Ok(a) => {
                for b in &a.bindings {
                    let vars: Vec<String> = b.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                    out += &format!(
                        "  {}\n",
                        if vars.is_empty() { "holds".into() } else { vars.join(", ") }
                    );
                }
                if !a.holds() {
                    out += "  none\n";
                }
            }
        }
    }
    let mut queries: Vec<(Want, String)> = Vec::new();
    for l in directive_lines(&text).map(str::trim) {
        if let Some(q) = l.strip_prefix("query:") {
            queries.push((Want::All, q.trim().into()));
        } else if let Some(q) = l.strip_prefix("exists:") {
            queries.push((Want::Exists, q.trim().into()));
        } else if let Some(rest) = l.strip_prefix("limit ") {
            let (n, q) = rest.split_once(':').unwrap();
            queries.push((Want::Limit(n.trim().parse().unwrap()), q.trim().into()));
        }
    }
    for (want, q) in queries {
        out += &format!("? {q} ({want:?})\n");
        match model.query(&q, want) {
            Err(e) => out += &format!("error: {e}\n"),
            Ok(a) if a.can_do => {
                for b in &a.bindings {
                    let vars: Vec<String> =
                        b.vars.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                    out += &format!(
                        "  {} | {:.3} | {}\n",
                        vars.join(", "),
                        b.score,
                        b.plan.join(", ")
                    );
                    for c in &b.subtasks {
                        let mut via: Vec<String> =
                            b.steps[c.steps.clone()].iter().map(|s| s.via.join("/")).collect();
                        via.dedup();
                        out += &format!(
                            "    {} = steps {}..{} via {}\n",
                            c.query(),
                            c.steps.start,
                            c.steps.end,
                            via.join(", ")
                        );
                    }
                }
            }
            Ok(a) => {
                let e = a.explanation.unwrap();
                out += &format!(
                    "  cannot: no binding survives `{}` ({} before it)\n",
                    e.literal, e.survivors
                );
                for n in &e.closest {
                    let vars: Vec<String> =
                        n.vars.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                    let g =
                        n.missing_typicality.map_or(String::new(), |g| format!(" (graded {g:.3})"));
                    out += &format!(
                        "  closest {} ({}) misses {}{g} | {:.3}\n",
                        n.object,
                        vars.join(", "),
                        n.missing.join(", "),
                        n.typicality
                    );
                }
            }
        }
    }
    for q in directives(&text, "explain") {
        out += &format!("? explain {q}\n");
        match model.explain_query(&q) {
            Err(e) => out += &format!("error: {e}\n"),
            Ok(x) => {
                out += &format!("  holds: {}\n", x.holds);
                if let Some(p) = &x.proof {
                    write_proof(&mut out, p, 1);
                }
                if let Some(e) = &x.explanation {
                    out += &format!(
                        "  cannot: no binding survives `{}` ({} before it); {} near misses\n",
                        e.literal,
                        e.survivors,
                        e.closest.len()
                    );
                }
            }
        }
    }
    out
}

/// A proof tree, one fact a line, indented by depth: the fact, how it holds, its score.
fn write_proof(out: &mut String, p: &Proof, depth: usize) {
    let score = p.score.map_or(String::new(), |s| format!(" {s:.3}"));
    let rule = p.rule.as_ref().map_or(String::new(), |r| format!(" by {r}"));
    *out += &format!("{}{} [{}{score}{rule}]\n", "  ".repeat(depth), p.fact, p.how);
    for q in &p.premises {
        write_proof(out, q, depth + 1);
    }
}

#[test]
fn example_programs_give_expected_output() {
    let mut cases: Vec<PathBuf> = std::fs::read_dir("tests/logic")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "rules" || x == "dl"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 10, "expected the example programs in tests/logic/");
    let bless = std::env::var("BLESS").is_ok();
    let mut failures = Vec::new();
    for case in &cases {
        let got = run_case(case);
        let exp_path = case.with_extension("expected");
        if bless {
            std::fs::write(&exp_path, &got).unwrap();
            continue;
        }
        let want = std::fs::read_to_string(&exp_path).unwrap_or_default();
        if got != want {
            failures.push(format!("{}:\n--- expected\n{want}--- got\n{got}", case.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

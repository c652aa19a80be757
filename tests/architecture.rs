//! The invariants of ARCHITECTURE.md, checked: the crates depend on each other only along the
//! allowed edges (the table "Allowed dependencies" there, which this test reads), and the files
//! inside each crate form no circle (read from their `use crate::…` and `super::…` paths).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The crates of the workspace: directory name → package name.
fn crates() -> Vec<(String, PathBuf)> {
    let mut v: Vec<(String, PathBuf)> = std::fs::read_dir(root().join("crates"))
        .expect("crates/ exists")
        .map(|e| e.expect("readable").path())
        .filter(|p| p.join("Cargo.toml").exists())
        .map(|p| (format!("mimesis-{}", p.file_name().unwrap().to_string_lossy()), p))
        .collect();
    v.push(("mimesis".into(), root()));
    v.sort();
    v
}

/// The `mimesis-*` packages a manifest lists under `[dependencies]` (not dev or build).
fn manifest_deps(manifest: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(manifest).expect("readable manifest");
    let mut section = String::new();
    let mut deps = BTreeSet::new();
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            section = t.to_string();
            continue;
        }
        if section == "[dependencies]" {
            if let Some(name) = t.split(['=', ' ']).next() {
                if name.starts_with("mimesis-") {
                    deps.insert(name.to_string());
                }
            }
        }
    }
    deps
}

/// The allowed edges, from ARCHITECTURE.md's table: `| crate | may depend on |`.
fn allowed() -> BTreeMap<String, BTreeSet<String>> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let start = text.find("## Allowed dependencies").expect("an \"Allowed dependencies\" section");
    let mut map = BTreeMap::new();
    for line in text[start..].lines().skip(1) {
        if line.starts_with("## ") {
            break;
        }
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 4 || !cells[1].starts_with('`') {
            continue;
        }
        let name = cells[1].trim_matches('`').to_string();
        let deps: BTreeSet<String> = cells[2]
            .split(',')
            .map(|d| d.trim().trim_matches('`').to_string())
            .filter(|d| !d.is_empty() && d != "—")
            .collect();
        map.insert(name, deps);
    }
    map
}

#[test]
fn crates_depend_only_along_the_allowed_edges() {
    let allowed = allowed();
    let mut wrong = Vec::new();
    for (name, dir) in crates() {
        let Some(ok) = allowed.get(&name) else {
            wrong.push(format!("{name} is not in ARCHITECTURE.md's table"));
            continue;
        };
        for dep in manifest_deps(&dir.join("Cargo.toml")) {
            if !ok.contains(&dep) {
                wrong.push(format!("{name} depends on {dep}, which the table does not allow"));
            }
        }
    }
    for name in allowed.keys() {
        if !crates().iter().any(|(n, _)| n == name) {
            wrong.push(format!("ARCHITECTURE.md lists {name}, which is not a crate"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// A source file's module path inside its crate (`lib.rs` → [], `sim/mod.rs` → [sim]).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> =
        rel.iter().map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string()).collect();
    if matches!(parts.last().map(String::as_str), Some("lib" | "main" | "mod")) {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("readable dir") {
        let p = e.expect("readable").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Module paths named in `text` (as `crate::a::b` or `super::a`), resolved against `modules`
/// to the longest known module.
fn references(text: &str, me: &[String], modules: &BTreeSet<Vec<String>>) -> BTreeSet<Vec<String>> {
    let mut refs = BTreeSet::new();
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    for line in text.lines() {
        let t = line.trim_start();
        // Doc text, and a module's declarations and re-exports of its own children, are no use.
        if t.starts_with("//") || t.starts_with("mod ") || t.starts_with("pub mod ") {
            continue;
        }
        let reexport = t.starts_with("pub use ") || t.starts_with("pub(crate) use ");
        for (start, base) in
            [("crate::", Vec::new()), ("super::", me[..me.len().saturating_sub(1)].to_vec())]
        {
            let mut rest = t;
            while let Some(i) = rest.find(start) {
                let before = rest[..i].chars().last();
                let after = &rest[i + start.len()..];
                rest = after;
                if before.is_some_and(|c| ident(c) || c == '$') {
                    continue;
                }
                let mut path = base.clone();
                for seg in after.split("::") {
                    let seg: String = seg.chars().take_while(|&c| ident(c)).collect();
                    if seg.is_empty() {
                        break;
                    }
                    path.push(seg);
                }
                while !path.is_empty() && !modules.contains(&path) {
                    path.pop();
                }
                let child_of_me = path.len() > me.len() && path.starts_with(me);
                if path != me && !(reexport && child_of_me) && !me.starts_with(&path) {
                    refs.insert(path);
                }
            }
        }
    }
    refs
}

/// A circle in `graph`, as the modules along it, if there is one.
fn find_cycle(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<Vec<String>>> {
    fn visit(
        n: &Vec<String>,
        g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(n.clone(), 1);
        stack.push(n.clone());
        for m in g.get(n).into_iter().flatten() {
            match state.get(m).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|s| s == m).expect("on the stack");
                    let mut c = stack[i..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, graph, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

/// Crates whose files are known to be in a circle, being untangled; the test fails when one
/// of them is clean (so the entry goes) or when any other crate has a circle.
const KNOWN_CIRCLES: &[&str] = &[];

#[test]
fn no_crate_has_a_circle_between_its_files() {
    let mut circles = Vec::new();
    for (name, dir) in crates() {
        let src = dir.join("src");
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
        let mut graph = BTreeMap::new();
        for f in &files {
            let me = module_of(&src, f);
            let text = std::fs::read_to_string(f).expect("readable source");
            // A file's own tests (its trailing `#[cfg(test)]` module) may use anything.
            let text = text.split("\n#[cfg(test)]\nmod ").next().unwrap_or_default();
            graph.insert(me.clone(), references(text, &me, &modules));
        }
        let cycle = find_cycle(&graph);
        let known = KNOWN_CIRCLES.contains(&name.as_str());
        if known && cycle.is_none() {
            circles.push(format!("{name} has no circle any more: take it out of KNOWN_CIRCLES"));
        }
        if let Some(c) = cycle.filter(|_| !known) {
            let names: Vec<String> = c
                .iter()
                .map(|m| if m.is_empty() { "(root)".into() } else { m.join("::") })
                .collect();
            circles.push(format!("{name}: {}", names.join(" → ")));
        }
    }
    assert!(circles.is_empty(), "files in a circle:\n{}", circles.join("\n"));
}

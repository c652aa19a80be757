//! `mimesis explain`: why a task can be done (the proof of its best binding, rule by rule down
//! to the scene's facts and the anchored concepts with their typicality), or why not; or the
//! proof of a relation's best tuple.

use super::logic::{bad_query, human_explanation, AskInput, Asked};
use super::{CliError, CliResult};
use crate::logic::query::QueryError;
use crate::logic::{AskError, Explained, Proof};

/// Arguments of `mimesis explain`.
#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// What to explain: a task, e.g. 'place_next_to(o1, o2)' (variables are bound by its best
    /// binding), or any relation, e.g. 'path(a, c)' (its best tuple).
    query: String,
    #[command(flatten)]
    input: AskInput,
    /// Print the explanation as the `explain` JSON document of docs/formats.md.
    #[arg(long)]
    json: bool,
}

/// Runs `mimesis explain`: exit 0 when the query holds (its proof printed), 1 when it does
/// not (why not, for a task), 2 on bad input.
pub fn run(a: ExplainArgs) -> CliResult {
    let Asked { prog, sit, scene_name, concepts } = a.input.load()?;
    let e =
        crate::logic::explain(&prog, &sit, concepts.as_ref(), &a.query).map_err(|e| match e {
            AskError::Model(crate::logic::ModelError::Arithmetic { .. }) => CliError::bad_input(e),
            AskError::Model(e) => CliError::bad_input(format!("{scene_name}: {e}")),
            AskError::Query(QueryError::Syntax(d)) => bad_query(&a.query, d),
            other => CliError::bad_input(other),
        })?;
    if a.json {
        let doc = serde_json::to_string(&e).map_err(|e| CliError::bad_input(e.to_string()))?;
        println!("{doc}");
    } else {
        print!("{}", human(&e));
    }
    Ok(if e.holds { 0 } else { 1 })
}

/// The explanation for people: the proof as an indented tree, or why not.
pub fn human(e: &Explained) -> String {
    let mut s = String::new();
    match (&e.proof, e.kind) {
        (Some(p), _) => {
            if let Some(n) = e.tuples.filter(|&n| n > 1) {
                s += &format!("{}: {n} tuples hold; the best:\n", e.query);
            }
            tree(p, "", "", &mut s);
        }
        (None, "task") => {
            s += &format!("{}: cannot do it here; it needs a demonstration\n", e.query);
            if let Some(x) = &e.explanation {
                s += &human_explanation(x);
            }
        }
        (None, _) => s += &format!("{}: no tuple holds\n", e.query),
    }
    s
}

/// One node of the proof tree and its premises, drawn with box-drawing branches.
fn tree(p: &Proof, first: &str, rest: &str, out: &mut String) {
    let mut line = format!("{first}{}  {}", p.fact, p.how);
    if let Some(score) = p.score {
        let what = if p.how == "anchored" { "typicality" } else { "score" };
        line += &format!(", {what} {score:.3}");
    }
    if let (Some(d), Some(pt)) = (p.domain, &p.point) {
        let coords: Vec<String> = pt.iter().map(|x| format!("{x:.3}")).collect();
        line += &format!(", {d} point ({})", coords.join(", "));
    }
    if let Some(r) = &p.rule {
        line += &format!("  [{r}]");
    }
    out.push_str(&line);
    out.push('\n');
    let n = p.premises.len();
    for (i, q) in p.premises.iter().enumerate() {
        let last = i + 1 == n;
        let (f, r) = if last { ("└─ ", "   ") } else { ("├─ ", "│  ") };
        tree(q, &format!("{rest}{f}"), &format!("{rest}{r}"), out);
    }
}

//! Asking a relation — derived, `.input`, anchored or built-in — rather than a task: every
//! tuple matching a query atom like `path(a, B)`, as bindings of its variables.

use std::cmp::Ordering;

use serde_json::{json, Map, Value as Json};

use super::ast::Term;
use super::bind::EMPTY_WIDE_ENV;
use super::diag::did_you_mean;
use super::ir::{Arg, CLit, LitKind, PredKind};
use super::model::Model;
use super::parse::parse_query;
use super::program::Program;
use super::query::QueryError;
use super::value::{Val, MAX_ARITY};

/// A relation query compiled: the relation, the literal's variable names (`_I` for the
/// wildcard at argument I) and the literal.
pub(crate) struct RelationLiteral {
    pub(crate) pred: u32,
    pub(crate) names: Vec<String>,
    pub(crate) lit: CLit,
}

/// A value of an answer: a symbol or a number.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A symbol, by name.
    Sym(String),
    /// An integral number, exactly.
    Int(i64),
    /// A number with a fraction (metres, radians or the unit the rules mean).
    Num(f64),
}

impl Value {
    /// The value of an engine word (`None` for no value).
    pub(crate) fn of(v: Val, show: impl Fn(Val) -> String) -> Value {
        match (v.as_int(), v.as_f64()) {
            (Some(i), _) => Value::Int(i),
            (None, Some(x)) => Value::Num(x),
            _ => Value::Sym(show(v)),
        }
    }

    /// JSON: a string for a symbol, a number for a number (an integer when it is one).
    pub fn to_json(&self) -> Json {
        match self {
            Value::Sym(s) => Json::String(s.clone()),
            Value::Int(i) => json!(i),
            Value::Num(x) => json!(x),
        }
    }
}

impl Value {
    /// The number as a float (`NaN` for a symbol).
    fn as_f64(&self) -> f64 {
        match self {
            Value::Int(i) => *i as f64,
            Value::Num(x) => *x,
            Value::Sym(_) => f64::NAN,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Sym(s) => f.write_str(s),
            Value::Int(i) => write!(f, "{i}"),
            Value::Num(x) => write!(f, "{x}"),
        }
    }
}

/// The answer to a relation query: one binding per matching tuple, sorted by the values.
#[derive(Debug, Clone, PartialEq)]
pub struct RelationAnswer {
    /// Format version (1).
    pub version: u32,
    /// The query as asked.
    pub query: String,
    /// The relation asked.
    pub relation: String,
    /// Each matching tuple's binding of the query's named variables, in query order (empty
    /// maps when the query has no variables and the tuple holds).
    pub bindings: Vec<Vec<(String, Value)>>,
}

impl RelationAnswer {
    /// Whether some tuple matches.
    pub fn holds(&self) -> bool {
        !self.bindings.is_empty()
    }

    /// The JSON document of `docs/formats.md`:
    /// `{"version": 1, "query": …, "bindings": [{"vars": {"A": "a", "B": 3}}, …]}`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.to_value()).unwrap_or_else(|_| "{}".to_string())
    }

    /// The same document as a JSON value.
    pub fn to_value(&self) -> Json {
        let bindings: Vec<Json> = self
            .bindings
            .iter()
            .map(|b| {
                let vars: Map<String, Json> =
                    b.iter().map(|(k, v)| (k.clone(), v.to_json())).collect();
                json!({ "vars": vars })
            })
            .collect();
        json!({"version": self.version, "query": self.query, "bindings": bindings})
    }
}

/// Rows compared column by column: numbers (by value) before symbols (by name).
fn cmp_rows(a: &[Value], b: &[Value]) -> Ordering {
    let one = |a: &Value, b: &Value| match (a, b) {
        (Value::Sym(x), Value::Sym(y)) => x.cmp(y),
        (Value::Sym(_), _) => Ordering::Greater,
        (_, Value::Sym(_)) => Ordering::Less,
        (Value::Int(x), Value::Int(y)) => x.cmp(y),
        (x, y) => x.as_f64().total_cmp(&y.as_f64()),
    };
    a.iter().zip(b).map(|(x, y)| one(x, y)).find(|o| o.is_ne()).unwrap_or(Ordering::Equal)
}

impl Program {
    /// Every predicate of the program (built-in, anchored, derived), by id.
    pub fn preds_iter(&self) -> impl Iterator<Item = &super::ir::Pred> {
        self.preds.iter()
    }

    /// The predicate a relation query names, if any (`None` for a task or unknown name).
    pub fn relation_of_query(&self, text: &str) -> Option<u32> {
        let name = text.split('(').next().unwrap_or("").trim();
        self.pred_id(name)
    }

    /// The predicates relation `pred` rests on, itself included, transitively.
    pub fn relation_dependencies(&self, pred: u32) -> Vec<u32> {
        self.reachable(vec![pred])
    }
}

impl Model<'_> {
    /// The number of tuples of materialised relation `pred` (0 for an unknown id).
    pub fn relation_len(&self, pred: u32) -> usize {
        self.facts.get(pred as usize).map_or(0, |f| f.len())
    }

    /// Every tuple of materialised relation `pred` as facts-file text: one line per tuple,
    /// fields tab-separated, lines sorted (numbers by value before symbols by name).
    pub fn relation_tsv(&self, pred: u32) -> String {
        self.relation_text(pred, '\t')
    }

    /// [`Model::relation_tsv`] with another field separator.
    pub fn relation_text(&self, pred: u32, sep: char) -> String {
        let Some(facts) = self.facts.get(pred as usize) else { return String::new() };
        let arity = self.prog.preds[pred as usize].arity;
        let mut rows: Vec<Vec<Value>> = facts
            .keys()
            .map(|t| {
                let args = self.fact_args(pred, t);
                args[..arity].iter().map(|&v| Value::of(v, |v| self.syms.show(v))).collect()
            })
            .collect();
        rows.sort_by(|a, b| cmp_rows(a, b));
        let mut out = String::new();
        for r in rows {
            let fields: Vec<String> = r.iter().map(|v| v.to_string()).collect();
            out.push_str(&fields.join(&sep.to_string()));
            out.push('\n');
        }
        out
    }

    /// The query atom `text` of a relation as one literal over numbered variables (its index
    /// made), checked against the relation's arity.
    pub(crate) fn relation_literal(&mut self, text: &str) -> Result<RelationLiteral, QueryError> {
        let atom = parse_query(text).map_err(QueryError::Syntax)?;
        let prog = self.prog;
        let Some(pid) = prog.pred_id(&atom.name) else {
            let names = prog.preds.iter().map(|p| p.name.as_str()).chain(prog.task_names());
            return Err(QueryError::UnknownRelation {
                name: atom.name.clone(),
                suggestion: did_you_mean(&atom.name, names),
            });
        };
        let pred = &prog.preds[pid as usize];
        if atom.args.len() != pred.arity {
            return Err(QueryError::RelationArity {
                relation: pred.name.clone(),
                expected: pred.arity,
                given: atom.args.len(),
            });
        }
        // The query as one literal over numbered variables.
        let mut names: Vec<String> = Vec::new();
        let mut args = [Arg::Any; MAX_ARITY];
        for (i, t) in atom.args.iter().enumerate() {
            args[i] = match t {
                Term::Var(n, _) => {
                    let v = names.iter().position(|x| x == n).unwrap_or_else(|| {
                        names.push(n.clone());
                        names.len() - 1
                    });
                    Arg::Var(v as u8)
                }
                Term::Wild(_) => {
                    names.push(format!("_{i}"));
                    Arg::Var((names.len() - 1) as u8)
                }
                Term::Sym(s, _) => Arg::Const(Val::sym(self.syms.intern(s))),
                Term::Num(x, _) => Arg::Const(Val::num(*x)),
            };
        }
        let kind = match pred.kind {
            PredKind::Builtin(b) if !b.materialised() => LitKind::Lazy(b),
            _ => LitKind::Base,
        };
        let mut mask = 0u16;
        for (i, a) in args[..pred.arity].iter().enumerate() {
            if matches!(a, Arg::Const(_)) {
                mask |= 1 << i;
            }
        }
        let lit = CLit { kind, pred: pid, arity: pred.arity as u8, args, mask, src: 0 };
        self.ensure_lit_index(&lit);
        Ok(RelationLiteral { pred: pid, names, lit })
    }

    /// Asks relation `text` (e.g. `path(a, B)`, `distance(o1, o2, D)`): every tuple that
    /// matches its constants (and repeated variables), sorted by value.
    pub fn query_relation(&mut self, text: &str) -> Result<RelationAnswer, QueryError> {
        let RelationLiteral { pred: pid, names, lit } = self.relation_literal(text)?;
        let pred = &self.prog.preds[pid as usize];
        let mut rows: Vec<Vec<(String, Value)>> = self
            .step(&lit, &EMPTY_WIDE_ENV)
            .map(|(env, _)| {
                names
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| !n.starts_with('_'))
                    .map(|(i, n)| (n.clone(), Value::of(env[i], |v| self.syms.show(v))))
                    .collect()
            })
            .collect();
        rows.sort_by(|a, b| {
            let (x, y): (Vec<Value>, Vec<Value>) =
                (a.iter().map(|v| v.1.clone()).collect(), b.iter().map(|v| v.1.clone()).collect());
            cmp_rows(&x, &y)
        });
        rows.dedup();
        Ok(RelationAnswer {
            version: 1,
            query: text.trim().to_string(),
            relation: pred.name.clone(),
            bindings: rows,
        })
    }
}

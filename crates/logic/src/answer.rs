//! What a query answers (the `mimesis query --json` document, docs/formats.md) and what a
//! trigger's firing carries: bindings with their plans and the anchored facts they rest on,
//! explanations with near misses. Plain data, serialised as documented.

use serde::Serialize;

/// One anchored fact a binding rests on: symbol → domain → object (or motion) with typicality.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnchoredFact {
    /// The anchored predicate (the concept's name).
    pub symbol: String,
    /// Its domain: `shape`, `color` or `action`.
    pub domain: String,
    /// The object or motion id it holds of.
    pub object: String,
    /// The typicality of the object's (motion's) point in the concept's region.
    pub typicality: f64,
}

/// A binding of the task's variables.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Binding {
    /// Query variable → value, in the query's order.
    #[serde(serialize_with = "ser_vars")]
    pub vars: Vec<(String, String)>,
    /// Product of the typicalities of the anchored facts it rests on (1 if none).
    pub score: f64,
    /// The plan, in primitive actions, instantiated.
    pub plan: Vec<String>,
    /// The anchored facts it rests on (best derivation), each traced to its object or motion.
    pub grounding: Vec<AnchoredFact>,
    /// The tasks the plan calls directly (a composite task), in plan order, each with its
    /// arguments and the range of [`Binding::steps`] it expanded into. Their preconditions
    /// are not checked by the query (only the composite's own is): ask the called task with
    /// these arguments on the scene predicted after the earlier steps. JSON: omitted when
    /// empty, else `[{"task", "args", "from", "to"}]` (`to` exclusive).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub subtasks: Vec<SubtaskCall>,
    /// The plan as data, for execution: each primitive with its arguments.
    #[serde(skip)]
    pub steps: Vec<PrimitiveStep>,
}

/// A call of another task in an instantiated composite plan.
#[derive(Debug, Clone, PartialEq)]
pub struct SubtaskCall {
    /// The called task.
    pub task: String,
    /// Its arguments, instantiated: object (or zone) ids, or numbers as text.
    pub args: Vec<String>,
    /// Indices into [`Binding::steps`] (and [`Binding::plan`]) of its primitive steps.
    pub steps: std::ops::Range<usize>,
}

impl SubtaskCall {
    /// The call as text, e.g. `line_up_step1(o2, o1)`: a query that checks its precondition
    /// (symbols that are not plain names are quoted).
    pub fn query(&self) -> String {
        call_text(&self.task, &self.args)
    }
}

/// A task call as query text: `task(a, b)` (`task` without arguments), quoting the symbols the
/// query parser would not read as one symbol (`'Box-1'`).
pub fn call_text(task: &str, args: &[String]) -> String {
    let plain = |a: &str| {
        a.chars().next().is_some_and(|c| c.is_ascii_lowercase())
            && a.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            || (a.parse::<f64>().is_ok()
                && a.chars().all(|c| c.is_ascii_digit() || c == '.' || c == '-'))
    };
    let args: Vec<String> =
        args.iter().map(|a| if plain(a) { a.clone() } else { format!("'{a}'") }).collect();
    if args.is_empty() {
        task.to_string()
    } else {
        format!("{task}({})", args.join(", "))
    }
}

impl Serialize for SubtaskCall {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(4))?;
        m.serialize_entry("task", &self.task)?;
        m.serialize_entry("args", &self.args)?;
        m.serialize_entry("from", &self.steps.start)?;
        m.serialize_entry("to", &self.steps.end)?;
        m.end()
    }
}

/// A primitive action of an instantiated plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PrimitiveStep {
    /// `reach`, `grasp`, `release`, `transfer_relative`, `transfer_absolute` or
    /// `transfer_zone`.
    pub action: &'static str,
    /// The arguments: object (or other symbol) ids and numbers (metres, radians).
    pub args: Vec<StepArg>,
    /// The composite actions it was expanded from, outermost first.
    pub via: Vec<String>,
}

/// An argument of a plan step.
#[derive(Debug, Clone, PartialEq)]
pub enum StepArg {
    /// A symbol: an object id (or a zone, a motion).
    Symbol(String),
    /// A number (metres or radians, as the primitive's position implies).
    Number(f64),
}

pub(crate) fn ser_vars<S: serde::Serializer>(
    v: &[(String, String)],
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(v.len()))?;
    for (k, x) in v {
        m.serialize_entry(k, x)?;
    }
    m.end()
}

/// A near miss: a binding failing exactly one literal of the precondition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NearMiss {
    /// The object the missing literal is about (the first object among its arguments).
    pub object: String,
    /// The binding of the query's variables.
    #[serde(serialize_with = "ser_vars")]
    pub vars: Vec<(String, String)>,
    /// The literal it fails, instantiated.
    pub missing: Vec<String>,
    /// The score of what it does satisfy.
    pub typicality: f64,
    /// When the missing literal is an anchored concept: how typical the object is of it
    /// all the same (graded typicality outside the region), if the concept knowledge says.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing_typicality: Option<f64>,
}

/// Why a task cannot be done, independent of the join order the planner chose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Explanation {
    /// The first literal (in the rule's source order) after which no binding survives.
    pub literal: String,
    /// How many bindings satisfy the literals before it.
    pub survivors: u64,
    /// The near misses, best first (at most [`MAX_CLOSEST`]).
    pub closest: Vec<NearMiss>,
}

/// Most near misses listed.
pub const MAX_CLOSEST: usize = 5;
/// Counting survivors stops here (the count is then a lower bound).
pub const SURVIVOR_CAP: u64 = 10_000_000;

/// The answer to a query (the `mimesis query --json` document).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Answer {
    /// Always 1.
    pub version: u32,
    /// The task.
    pub task: String,
    /// Whether at least one binding exists.
    pub can_do: bool,
    /// The bindings, best first.
    pub bindings: Vec<Binding>,
    /// Why not, when it cannot.
    pub explanation: Option<Explanation>,
    /// True when it cannot: the system needs a demonstration.
    pub needs_demonstration: bool,
    /// Warnings (e.g. declared concepts the kb lacks that this task does not need).
    pub warnings: Vec<String>,
}

impl Answer {
    /// The answer as the pretty JSON document of docs/formats.md.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|_| "{}".to_string())
    }
}

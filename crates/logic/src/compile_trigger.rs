//! Compiling a trigger, `when BODY => task(args).`: the call checked against the declared
//! tasks (it exists, its arity, every variable bound by the body), the condition compiled as a
//! rule whose head holds the call's distinct variables, and a trigger that can never fire
//! whatever the scene refused.

use rustc_hash::FxHashMap;

use super::ast::{Atom, CmpOp, Literal, Span, Term};
use super::bind::compare;
use super::compile::{compile_rule, HeadRole, Loader};
use super::diag::{did_you_mean, DiagKind};
use super::expand::TaskDecl;
use super::ir::{PlanArg, Trigger};
use super::value::Val;

/// A trigger as written: `when body => call, more….`
pub(crate) struct TriggerItem<'a> {
    /// The condition.
    pub(crate) body: &'a [Literal],
    /// The task called.
    pub(crate) call: &'a Atom,
    /// Further calls (refused: a trigger calls one task).
    pub(crate) more: &'a [Atom],
    /// The whole trigger.
    pub(crate) span: &'a Span,
}

/// Compiles `when body => call.` as trigger number `index`; `None` (with diagnostics) when
/// it is wrong.
pub(crate) fn compile(
    ld: &mut Loader,
    file: usize,
    index: usize,
    item: &TriggerItem<'_>,
    tasks: &FxHashMap<String, TaskDecl>,
) -> Option<Trigger> {
    let TriggerItem { body, call, more, span } = *item;
    if let (Some(first), Some(last)) = (more.first(), more.last()) {
        ld.err(
            DiagKind::Plan,
            file,
            first.span.start..last.span.end,
            "a trigger calls one task".into(),
            "a second task call",
            Some(format!("to do several, define a composite task whose plan calls them (`task {}_and_more(…) :- … => {}(…), {}(…).`) and call it", call.name, call.name, first.name)),
        );
        return None;
    }
    let before = ld.diags.len();
    check_call(ld, file, call, tasks);
    let head = call_head(ld, file, call);
    let rule = compile_rule(ld, file, &head, body, span, HeadRole::Trigger);
    if ld.diags.len() > before {
        return None;
    }
    let rule = rule?;
    never_fires(ld, file, body);
    if ld.diags.len() > before {
        return None;
    }
    let args = call
        .args
        .iter()
        .map(|t| match t {
            Term::Var(n, _) => {
                PlanArg::Var(rule.var_names.iter().position(|x| x == n).unwrap_or_default() as u8)
            }
            other => PlanArg::Const(ld.constant(other).unwrap_or(Val::NONE)),
        })
        .collect();
    let text = ld.sources[file].text.get(span.clone()).unwrap_or("").trim().to_string();
    Some(Trigger {
        index,
        task: call.name.clone(),
        args,
        rule,
        text,
        file,
        span: span.clone(),
        deps: Vec::new(),
    })
}

/// The called task exists and takes as many arguments as the call gives.
fn check_call(ld: &mut Loader, file: usize, call: &Atom, tasks: &FxHashMap<String, TaskDecl>) {
    match tasks.get(&call.name) {
        None => {
            let mut names: Vec<&str> = tasks.keys().map(String::as_str).collect();
            names.sort_unstable();
            let hint = match did_you_mean(&call.name, names.iter().copied()) {
                Some(n) => format!("did you mean `{n}`?"),
                None if names.is_empty() => format!(
                    "no task is defined; define it: `task {}(…) :- … => … .` or learn it from a demonstration",
                    call.name
                ),
                None => format!("the tasks are: {}", names.join(", ")),
            };
            ld.err(
                DiagKind::Plan,
                file,
                call.name_span.clone(),
                format!("unknown task `{}/{}` in a trigger", call.name, call.args.len()),
                "not a task",
                Some(hint),
            );
        }
        Some(td) if td.params.len() != call.args.len() => {
            let n = td.params.len();
            ld.err(
                DiagKind::Arity,
                file,
                call.span.clone(),
                format!(
                    "task `{}` takes {n} argument{}, {} given",
                    call.name,
                    if n == 1 { "" } else { "s" },
                    call.args.len()
                ),
                "wrong number of arguments",
                Some(format!(
                    "`{}({})` is defined at {}",
                    call.name,
                    td.params.join(", "),
                    ld.line_of(td.at.0, &td.at.1)
                )),
            );
        }
        Some(_) => {}
    }
}

/// The head of the condition's rule: the call's distinct variables (a `_` is reported).
fn call_head(ld: &mut Loader, file: usize, call: &Atom) -> Atom {
    let mut head_args: Vec<Term> = Vec::new();
    for t in &call.args {
        match t {
            Term::Wild(s) => ld.err(
                DiagKind::UnsafeVariable,
                file,
                s.clone(),
                "`_` in a trigger's task call".into(),
                "anonymous",
                Some(
                    "the call needs definite arguments: a variable of the condition or a constant"
                        .into(),
                ),
            ),
            Term::Var(n, _)
                if !head_args.iter().any(|h| matches!(h, Term::Var(m, _) if m == n)) =>
            {
                head_args.push(t.clone());
            }
            _ => {}
        }
    }
    Atom {
        name: call.name.clone(),
        name_span: call.name_span.clone(),
        args: head_args,
        span: call.span.clone(),
    }
}

/// One side of a comparison after `=` propagation.
#[derive(Debug, Clone, PartialEq)]
enum Side {
    /// A known value (a constant, or a variable equated to one), and whether a symbol.
    Known(Val, bool),
    /// A variable's equality class (its representative's name).
    Class(String),
}

/// The body's variables in equality classes (`X = Y`), as a union-find parent map.
struct Classes(FxHashMap<String, String>);

impl Classes {
    fn of(body: &[Literal]) -> Classes {
        let mut c = Classes(FxHashMap::default());
        for l in body {
            if let Literal::Cmp(Term::Var(a, _), CmpOp::Eq, Term::Var(b, _), _) = l {
                let (ra, rb) = (c.find(a), c.find(b));
                if ra != rb {
                    c.0.insert(ra, rb);
                }
            }
        }
        c
    }

    /// The representative of `x`'s class.
    fn find(&self, x: &str) -> String {
        let mut r = x.to_string();
        while let Some(q) = self.0.get(&r) {
            if *q == r {
                break;
            }
            r = q.clone();
        }
        r
    }
}

/// Each equality class's constant, from the first `Var = const` (in source order), with the
/// literal's text.
type ClassValues = FxHashMap<String, (Val, bool, String)>;

/// A constant term's value and whether it is a symbol.
fn konst(ld: &mut Loader, t: &Term) -> Option<(Val, bool)> {
    ld.constant(t).map(|v| (v, matches!(t, Term::Sym(..))))
}

fn lit_text(ld: &Loader, file: usize, s: &Span) -> String {
    ld.sources[file].text.get(s.clone()).unwrap_or("").trim().to_string()
}

/// Load-time "can never fire": a comparison false for its constants (after propagating the
/// body's `=`), a variable compared with itself by `!=`, `<` or `>`, a variable equated to two
/// different constants, an ordering with a symbol.
fn never_fires(ld: &mut Loader, file: usize, body: &[Literal]) {
    let classes = Classes::of(body);
    if let Some(values) = class_values(ld, file, body, &classes) {
        for l in body {
            if let Literal::Cmp(a, op, b, sp) = l {
                always_false(ld, file, (a, *op, b, sp), &classes, &values);
            }
        }
    }
}

/// The classes' constants; `None` once a class is equated to two different constants
/// (reported).
fn class_values(
    ld: &mut Loader,
    file: usize,
    body: &[Literal],
    classes: &Classes,
) -> Option<ClassValues> {
    let mut values = ClassValues::default();
    let mut reported = false;
    for l in body {
        let Literal::Cmp(a, CmpOp::Eq, b, sp) = l else { continue };
        let (var, c) = match (a, b) {
            (Term::Var(v, _), t) | (t, Term::Var(v, _)) if !matches!(t, Term::Var(..)) => (v, t),
            _ => continue,
        };
        let Some((val, is_sym)) = konst(ld, c) else { continue };
        let root = classes.find(var);
        match values.get(&root) {
            Some((v0, _, t0)) if *v0 != val => {
                let (t0, now) = (t0.clone(), lit_text(ld, file, sp));
                ld.err(
                    DiagKind::Unsatisfiable,
                    file,
                    sp.clone(),
                    format!("trigger can never fire: `{now}` contradicts `{t0}`"),
                    "conflicting value",
                    Some(format!("`{var}` cannot have two values; remove one of the two")),
                );
                reported = true;
            }
            Some(_) => {}
            None => {
                values.insert(root, (val, is_sym, lit_text(ld, file, sp)));
            }
        }
    }
    (!reported).then_some(values)
}

/// Reports the comparison `a op b` if it is false whatever the scene.
fn always_false(
    ld: &mut Loader,
    file: usize,
    (a, op, b, sp): (&Term, CmpOp, &Term, &Span),
    classes: &Classes,
    values: &ClassValues,
) {
    // `X = c` defined the class constant (checked already).
    if op == CmpOp::Eq && (matches!(a, Term::Var(..)) != matches!(b, Term::Var(..))) {
        return;
    }
    let mut side = |t: &Term| -> Option<Side> {
        match t {
            Term::Var(v, _) => {
                let r = classes.find(v);
                Some(match values.get(&r) {
                    Some((x, s, _)) => Side::Known(*x, *s),
                    None => Side::Class(r),
                })
            }
            Term::Wild(_) => None,
            other => konst(ld, other).map(|(x, s)| Side::Known(x, s)),
        }
    };
    let (Some(sa), Some(sb)) = (side(a), side(b)) else { return };
    let ordering = !matches!(op, CmpOp::Eq | CmpOp::Ne);
    let why = match (&sa, &sb) {
        (Side::Known(_, true), _) | (_, Side::Known(_, true)) if ordering => Some(format!(
            "`{}` holds only between numbers, and a symbol is compared here",
            op.text()
        )),
        (Side::Known(x, _), Side::Known(y, _)) if !compare(op, *x, *y) => {
            Some("the comparison is false for these values, whatever the scene".to_string())
        }
        (Side::Class(p), Side::Class(q))
            if p == q && matches!(op, CmpOp::Ne | CmpOp::Lt | CmpOp::Gt) =>
        {
            Some(
                "both sides are the same value (one variable, or variables made equal by `=`)"
                    .to_string(),
            )
        }
        _ => None,
    };
    if let Some(hint) = why {
        let t = lit_text(ld, file, sp);
        ld.err(
            DiagKind::Unsatisfiable,
            file,
            sp.clone(),
            format!("trigger can never fire: `{t}` is always false"),
            "always false",
            Some(hint),
        );
    }
}

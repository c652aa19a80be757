//! Plans: composite actions (`action name(Params) => steps.`) and tasks declared, then each
//! task's plan expanded into primitive actions at load time — composites and called tasks
//! inlined with their parameters substituted, arities, cycles and depth checked.

use rustc_hash::FxHashMap;

use super::ast::{Atom, Item, Span, Term};
use super::builtin::PRIMITIVES;
use super::compile::Loader;
use super::diag::{did_you_mean, DiagKind};
use super::ir::{CRule, Composite, PlanArg, PlanStep, TaskCall};
use super::value::Val;

/// Declares the composite actions (the first of each name; a primitive's name is refused).
pub(crate) fn declare_composites(
    ld: &mut Loader,
    items: &[(usize, Item)],
) -> FxHashMap<String, Composite> {
    let mut out: FxHashMap<String, Composite> = FxHashMap::default();
    for (file, it) in items {
        let Item::Action { head, steps, span } = it else { continue };
        if PRIMITIVES.iter().any(|p| p.0 == head.name) {
            ld.err(
                DiagKind::Duplicate,
                *file,
                head.name_span.clone(),
                format!("`{}` is a primitive action and cannot be redefined", head.name),
                "primitive",
                None,
            );
            continue;
        }
        if out.contains_key(&head.name) {
            ld.err(
                DiagKind::Duplicate,
                *file,
                head.name_span.clone(),
                format!("composite action `{}` is defined twice", head.name),
                "second definition",
                None,
            );
            continue;
        }
        let mut params = Vec::new();
        for a in &head.args {
            match a {
                Term::Var(n, _) => params.push(n.clone()),
                other => ld.err(
                    DiagKind::Plan,
                    *file,
                    other.span(),
                    "a composite action's parameters must be variables".into(),
                    "not a variable",
                    None,
                ),
            }
        }
        out.insert(
            head.name.clone(),
            Composite { params, steps: steps.clone(), at: (*file, span.clone()) },
        );
    }
    out
}

/// A task as declared, before compilation: what a call of it needs.
pub(crate) struct TaskDecl {
    /// Parameter names (head order; non-variables are refused when the task compiles).
    pub(crate) params: Vec<String>,
    /// The plan as written.
    plan: Vec<Atom>,
    /// File and span of the head.
    pub(crate) at: (usize, Span),
}

/// Every task's declaration (the first of each name), so that plans may call tasks defined
/// anywhere; a task named like an action is refused (a plan step would be ambiguous).
pub(crate) fn declare_tasks(
    ld: &mut Loader,
    items: &[(usize, Item)],
    comps: &FxHashMap<String, Composite>,
) -> FxHashMap<String, TaskDecl> {
    let mut out: FxHashMap<String, TaskDecl> = FxHashMap::default();
    for (file, it) in items {
        let Item::Task { head, plan, .. } = it else { continue };
        let clash = if PRIMITIVES.iter().any(|p| p.0 == head.name) {
            Some("a primitive action")
        } else if comps.contains_key(&head.name) {
            Some("a composite action")
        } else {
            None
        };
        if let Some(what) = clash {
            ld.err(
                DiagKind::Duplicate,
                *file,
                head.name_span.clone(),
                format!("task `{}` has the name of {what}", head.name),
                "clashes with an action",
                Some(format!("a plan step `{}(…)` would be ambiguous; rename the task", head.name)),
            );
            continue;
        }
        out.entry(head.name.clone()).or_insert_with(|| TaskDecl {
            params: head.args.iter().map(Term::text).collect(),
            plan: plan.clone(),
            at: (*file, head.span.clone()),
        });
    }
    out
}

/// What plan steps may name besides primitives: composite actions and tasks.
pub(crate) struct Expander<'a> {
    pub(crate) comps: &'a FxHashMap<String, Composite>,
    pub(crate) tasks: &'a FxHashMap<String, TaskDecl>,
}

/// The state of one plan's expansion.
struct Expansion {
    /// The composite actions and tasks being expanded, outermost first (a step's `via`).
    via: Vec<String>,
    /// The tasks being expanded, the compiled task first (for cycles).
    task_stack: Vec<String>,
    /// The primitive steps so far.
    out: Vec<PlanStep>,
    /// The direct task calls so far.
    calls: Vec<TaskCall>,
    /// Whether the plan outgrew [`MAX_PLAN_STEPS`] (reported once; expansion stops).
    overflow: bool,
}

/// Most composite actions and task calls nested inside one another in a plan.
pub const MAX_NESTING: usize = 64;
/// Most primitive steps one task's plan expands into (composites that each use another
/// twice double the plan at every level).
pub const MAX_PLAN_STEPS: usize = 10_000;

/// A task's plan in primitive steps, with its direct task calls; `None` (with diagnostics)
/// when a step is wrong.
pub(crate) fn compile_plan(
    ld: &mut Loader,
    file: usize,
    rule: &CRule,
    task: &str,
    plan: &[Atom],
    ex: &Expander<'_>,
) -> Option<(Vec<PlanStep>, Vec<TaskCall>)> {
    let before = ld.diags.len();
    let mut st = Expansion {
        via: Vec::new(),
        task_stack: vec![task.to_string()],
        out: Vec::new(),
        calls: Vec::new(),
        overflow: false,
    };
    for step in plan {
        let mut args = Vec::new();
        for t in &step.args {
            match t {
                Term::Var(n, s) => match rule.var_names.iter().position(|x| x == n) {
                    Some(v) => args.push(PlanArg::Var(v as u8)),
                    None => {
                        ld.err(
                            DiagKind::UnsafeVariable,
                            file,
                            s.clone(),
                            format!("plan variable `{n}` is not bound by the task's precondition"),
                            "unbound in the plan",
                            Some(format!("mention `{n}` in the task's body")),
                        );
                        args.push(PlanArg::Const(Val::NONE));
                    }
                },
                Term::Wild(s) => {
                    ld.err(
                        DiagKind::Plan,
                        file,
                        s.clone(),
                        "`_` in a plan".into(),
                        "anonymous",
                        Some("a plan step needs definite arguments".into()),
                    );
                }
                Term::Sym(x, _) => args.push(PlanArg::Const(Val::sym(ld.symbols.intern(x)))),
                Term::Num(x, _) => args.push(PlanArg::Const(Val::num(*x))),
            }
        }
        expand(ld, file, step, args, ex, &mut st);
    }
    (ld.diags.len() == before).then_some((st.out, st.calls))
}

/// The arguments of a step inside a composite action or a called task: its parameters
/// replaced by the call's arguments; any other variable is an error at `file`.
fn substitute(
    ld: &mut Loader,
    file: usize,
    step: &Atom,
    params: &[String],
    args: &[PlanArg],
    owner: &str,
    is_task: bool,
) -> Vec<PlanArg> {
    let mut sub = Vec::new();
    for t in &step.args {
        match t {
            Term::Var(n, sp) => match params.iter().position(|p| p == n) {
                Some(i) => sub.push(args[i]),
                None => {
                    let (msg, hint) = if is_task {
                        (
                            format!(
                                "plan variable `{n}` of task `{owner}` is not one of its parameters, so a call of `{owner}` cannot give it"
                            ),
                            format!(
                                "make `{n}` a parameter of `{owner}`, or call a task whose plan uses only its parameters"
                            ),
                        )
                    } else {
                        (
                            format!("variable `{n}` is not a parameter of `{owner}`"),
                            "a composite's steps may use only its parameters and constants"
                                .to_string(),
                        )
                    };
                    ld.err(DiagKind::UnsafeVariable, file, sp.clone(), msg, "unbound", Some(hint));
                    sub.push(PlanArg::Const(Val::NONE));
                }
            },
            Term::Sym(x, _) => sub.push(PlanArg::Const(Val::sym(ld.symbols.intern(x)))),
            Term::Num(x, _) => sub.push(PlanArg::Const(Val::num(*x))),
            Term::Wild(sp) => {
                ld.err(DiagKind::Plan, file, sp.clone(), "`_` in a plan".into(), "anonymous", None)
            }
        }
    }
    sub
}

/// One step of a plan: a primitive kept, a called task or a composite action expanded.
fn expand(
    ld: &mut Loader,
    file: usize,
    step: &Atom,
    args: Vec<PlanArg>,
    ex: &Expander<'_>,
    st: &mut Expansion,
) {
    if st.overflow {
        return;
    }
    if let Some(p) = PRIMITIVES.iter().find(|p| p.0 == step.name) {
        if let Some(s) = primitive(ld, file, step, args, p, st) {
            if st.out.len() >= MAX_PLAN_STEPS {
                st.overflow = true;
                ld.err(
                    DiagKind::Caps,
                    file,
                    step.span.clone(),
                    format!("the plan expands into more than {MAX_PLAN_STEPS} primitive steps"),
                    "one too many",
                    Some(format!("expanding {}", st.via.join(" -> "))),
                );
                return;
            }
            st.out.push(s);
        }
    } else if let Some(td) = ex.tasks.get(&step.name) {
        expand_call(ld, file, step, args, td, ex, st);
    } else if let Some(c) = ex.comps.get(&step.name) {
        expand_composite(ld, file, step, args, c, ex, st);
    } else {
        unknown_action(ld, file, step, ex);
    }
}

/// A primitive step, its arity and arguments checked.
fn primitive(
    ld: &mut Loader,
    file: usize,
    step: &Atom,
    args: Vec<PlanArg>,
    (name, arities, sig): &(&'static str, &[usize], &str),
    st: &Expansion,
) -> Option<PlanStep> {
    if !arities.contains(&args.len()) {
        ld.err(
            DiagKind::Arity,
            file,
            step.span.clone(),
            format!(
                "`{name}` takes {} arguments, {} given",
                arities.iter().map(|a| a.to_string()).collect::<Vec<_>>().join(" or "),
                args.len()
            ),
            "wrong number of arguments",
            Some(format!("the primitive is `{sig}`")),
        );
        return None;
    }
    if *name == "transfer_zone" {
        if let Some(t @ Term::Num(..)) = step.args.get(1) {
            ld.err(
                DiagKind::Plan,
                file,
                t.span(),
                "`transfer_zone` takes a zone, not a number".into(),
                "not a zone",
                Some("write the zone's id, e.g. `transfer_zone(Obj, red_bin)`".into()),
            );
            return None;
        }
    }
    Some(PlanStep { action: name, args, via: st.via.clone() })
}

/// A step naming no action nor task: the error, with a did-you-mean.
fn unknown_action(ld: &mut Loader, file: usize, step: &Atom, ex: &Expander<'_>) {
    let mut names: Vec<&str> = PRIMITIVES.iter().map(|p| p.0).collect();
    names.extend(ex.comps.keys().map(String::as_str));
    names.extend(ex.tasks.keys().map(String::as_str));
    names.sort_unstable();
    let hint = did_you_mean(&step.name, names.iter().copied())
        .map(|n| format!("did you mean `{n}`?"))
        .or_else(|| {
            Some(format!(
                "the primitives are {}; define a composite with `action {}(…) => … .` (or a task)",
                PRIMITIVES.iter().map(|p| p.0).collect::<Vec<_>>().join(", "),
                step.name
            ))
        });
    ld.err(
        DiagKind::Plan,
        file,
        step.name_span.clone(),
        format!("unknown action `{}`", step.name),
        "not an action",
        hint,
    );
}

/// A step nested past [`MAX_NESTING`] composite actions and task calls.
fn too_deep(ld: &mut Loader, file: usize, step: &Atom, st: &Expansion) {
    ld.err(
        DiagKind::Caps,
        file,
        step.span.clone(),
        format!("composite actions and task calls nested more than {MAX_NESTING} deep"),
        "too deep",
        Some(format!("expansion path: {} -> {}", st.via.join(" -> "), step.name)),
    );
}

/// A composite action's steps inline, its parameters replaced by the call's arguments.
fn expand_composite(
    ld: &mut Loader,
    file: usize,
    step: &Atom,
    args: Vec<PlanArg>,
    c: &Composite,
    ex: &Expander<'_>,
    st: &mut Expansion,
) {
    if c.params.len() != args.len() {
        ld.err(
            DiagKind::Arity,
            file,
            step.span.clone(),
            format!("`{}` takes {} arguments, {} given", step.name, c.params.len(), args.len()),
            "wrong number of arguments",
            None,
        );
        return;
    }
    if st.via.contains(&step.name) {
        ld.err(
            DiagKind::Plan,
            file,
            step.span.clone(),
            format!("composite action `{}` expands into itself", step.name),
            "recursive expansion",
            Some(format!("expansion path: {} -> {}", st.via.join(" -> "), step.name)),
        );
        return;
    }
    if st.via.len() >= MAX_NESTING {
        too_deep(ld, file, step, st);
        return;
    }
    let cfile = c.at.0;
    st.via.push(step.name.clone());
    for s in &c.steps {
        let sub = substitute(ld, cfile, s, &c.params, &args, &step.name, false);
        expand(ld, cfile, s, sub, ex, st);
    }
    st.via.pop();
}

/// A call of task `td` in a plan: arity, no cycle, then its plan inline (its parameters
/// replaced by the call's arguments), recorded as a [`TaskCall`] when it is a direct call.
fn expand_call(
    ld: &mut Loader,
    file: usize,
    step: &Atom,
    args: Vec<PlanArg>,
    td: &TaskDecl,
    ex: &Expander<'_>,
    st: &mut Expansion,
) {
    let defined = format!(
        "`{}({})` is defined at {}:{}",
        step.name,
        td.params.join(", "),
        ld.sources[td.at.0].name,
        ld.sources[td.at.0].line_col(td.at.1.start).0
    );
    if td.params.len() != args.len() {
        ld.err(
            DiagKind::Arity,
            file,
            step.span.clone(),
            format!(
                "task `{}` takes {} argument{}, {} given",
                step.name,
                td.params.len(),
                if td.params.len() == 1 { "" } else { "s" },
                args.len()
            ),
            "wrong number of arguments",
            Some(defined),
        );
        return;
    }
    if let Some(k) = st.task_stack.iter().position(|t| *t == step.name) {
        let mut cycle = st.task_stack[k..].to_vec();
        cycle.push(step.name.clone());
        ld.err(
            DiagKind::Plan,
            file,
            step.span.clone(),
            format!("task `{}` calls itself: {}", step.name, cycle.join(" -> ")),
            "recursive task call",
            Some("a plan expands into primitive actions once, at load time: tasks may not call each other in a cycle".into()),
        );
        return;
    }
    if st.via.len() >= MAX_NESTING {
        too_deep(ld, file, step, st);
        return;
    }
    let direct = st.task_stack.len() == 1;
    let from = st.out.len();
    st.via.push(step.name.clone());
    st.task_stack.push(step.name.clone());
    let tfile = td.at.0;
    for s in &td.plan {
        let sub = substitute(ld, tfile, s, &td.params, &args, &step.name, true);
        expand(ld, tfile, s, sub, ex, st);
    }
    st.task_stack.pop();
    st.via.pop();
    if direct {
        st.calls.push(TaskCall { task: step.name.clone(), args, steps: from..st.out.len() });
    }
}

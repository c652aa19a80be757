//! Rule compilation: the loader's state, and one rule (fact, task precondition or trigger
//! condition) from its syntax tree to a [`CRule`] — predicates resolved, variables numbered,
//! constants interned, safety checked. Bodies are ordered later, once strata are known.

use rustc_hash::FxHashMap;

use super::ast::{Atom, Literal, Span, Term};
use super::compile_agg::{assign_keys, check_aggregates, check_tests};
use super::diag::{did_you_mean, DiagKind, Diagnostic, SourceFile};
use super::ir::{Aggregate, Arg, CLit, CRule, FileIo, LitKind, Pred, PredKind};
use super::plan::bound_vars;
use super::value::{Symbols, Val, MAX_ARITY, MAX_BODY, MAX_VARS, NARROW_ARITY, NARROW_VARS};

/// What loading has found so far: the sources, the diagnostics, the predicates declared and
/// the symbols interned.
pub(crate) struct Loader {
    pub(crate) sources: Vec<SourceFile>,
    pub(crate) diags: Vec<Diagnostic>,
    pub(crate) preds: Vec<Pred>,
    pub(crate) pred_ids: FxHashMap<String, u32>,
    pub(crate) symbols: Symbols,
    /// Each arithmetic literal's file and span (errors at evaluation point here).
    pub(crate) arith_sites: Vec<(usize, Span)>,
    /// The aggregates of every rule compiled so far.
    pub(crate) aggs: Vec<Aggregate>,
}

impl Loader {
    /// A loader over these sources, with nothing declared.
    pub(crate) fn new(sources: Vec<SourceFile>) -> Loader {
        Loader {
            sources,
            diags: Vec::new(),
            preds: Vec::new(),
            pred_ids: FxHashMap::default(),
            symbols: Symbols::default(),
            arith_sites: Vec::new(),
            aggs: Vec::new(),
        }
    }

    /// Records a diagnostic.
    pub(crate) fn err(
        &mut self,
        kind: DiagKind,
        file: usize,
        span: Span,
        message: String,
        label: &str,
        hint: Option<String>,
    ) {
        self.diags.push(Diagnostic { kind, file, span, message, label: label.to_string(), hint });
    }

    /// Declares a predicate; returns its id.
    pub(crate) fn add_pred(
        &mut self,
        name: &str,
        arity: usize,
        kind: PredKind,
        at: Option<(usize, Span)>,
    ) -> u32 {
        let id = self.preds.len() as u32;
        self.preds.push(Pred {
            name: name.to_string(),
            arity,
            kind,
            stratum: 0,
            defined_at: at,
            cols: None,
            input: None,
            output: false,
            printsize: false,
            input_file: FileIo::default(),
            output_file: FileIo::default(),
        });
        self.pred_ids.insert(name.to_string(), id);
        id
    }

    /// The constant a symbol or number term stands for (`None` for variables).
    pub(crate) fn constant(&mut self, t: &Term) -> Option<Val> {
        match t {
            Term::Sym(s, _) => Some(Val::sym(self.symbols.intern(s))),
            Term::Num(x, _) => Some(Val::num(*x)),
            Term::Var(..) | Term::Wild(_) => None,
        }
    }

    /// `file:line` of a span, for hints pointing at another definition.
    pub(crate) fn line_of(&self, file: usize, span: &Span) -> String {
        let src = &self.sources[file];
        format!("{}:{}", src.name, src.line_col(span.start).0)
    }
}

/// What a compiled rule's head is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum HeadRole {
    /// A rule or fact: the head is a predicate.
    Rule,
    /// A task: the head's arguments are its parameters.
    Task,
    /// A trigger: the head holds the distinct variables of its task call.
    Trigger,
}

/// Variable numbering of one rule, and whether the cap on variables was already reported.
#[derive(Default)]
struct Vars {
    names: Vec<String>,
    wild: usize,
    over_cap: bool,
}

impl Vars {
    fn get(&mut self, name: &str) -> usize {
        if let Some(i) = self.names.iter().position(|n| n == name) {
            return i;
        }
        self.names.push(name.to_string());
        self.names.len() - 1
    }

    fn fresh(&mut self) -> usize {
        self.wild += 1;
        self.names.push(format!("_{}", self.wild));
        self.names.len() - 1
    }

    /// A term as a compiled argument: constants interned, variables numbered (`_` fresh, or
    /// any value in a negation); a variable over [`MAX_VARS`] is reported once.
    fn arg(&mut self, ld: &mut Loader, file: usize, t: &Term, neg: bool) -> Arg {
        let idx = match t {
            Term::Var(n, _) => self.get(n),
            Term::Wild(_) if neg => return Arg::Any,
            Term::Wild(_) => self.fresh(),
            Term::Sym(..) | Term::Num(..) => {
                return Arg::Const(ld.constant(t).unwrap_or(Val::NONE));
            }
        };
        if idx >= MAX_VARS {
            if !self.over_cap {
                ld.err(
                    DiagKind::Caps,
                    file,
                    t.span(),
                    format!("more than {MAX_VARS} variables in one rule"),
                    "variable over the cap",
                    Some("split the rule with an intermediate predicate".into()),
                );
            }
            self.over_cap = true;
            return Arg::Any;
        }
        Arg::Var(idx as u8)
    }
}

/// A body compiled in source order: the literals, their text and their spans.
pub(crate) struct Body {
    pub(crate) lits: Vec<CLit>,
    texts: Vec<String>,
    spans: Vec<Span>,
}

/// Compiles one rule, fact, task precondition or trigger condition; `None` (with
/// diagnostics) when it is wrong.
pub(crate) fn compile_rule(
    ld: &mut Loader,
    file: usize,
    head: &Atom,
    body: &[Literal],
    span: &Span,
    role: HeadRole,
) -> Option<CRule> {
    let before = ld.diags.len();
    let mut vars = Vars::default();
    let head_args = compile_head(ld, file, head, role, &mut vars);
    if body.len() > MAX_BODY {
        // Refused before compiling: the body's planning is quadratic in its length.
        let over = body[MAX_BODY].span().start..body[body.len() - 1].span().end;
        let msg = format!(
            "`{}` has {} literals in its body; the engine allows at most {MAX_BODY}",
            head.name,
            body.len()
        );
        let hint = Some("split it into helper predicates".to_string());
        ld.err(DiagKind::Caps, file, over, msg, "beyond the limit", hint);
        return None;
    }
    let first_agg = ld.aggs.len();
    let b = compile_body(ld, file, body, &mut vars);
    if ld.diags.len() > before {
        return None;
    }
    for a in &mut ld.aggs[first_agg..] {
        a.nvars = vars.names.len();
    }
    assign_keys(&mut ld.aggs, &b.lits, &head_args);
    let init = vec![false; vars.names.len()];
    check_aggregates(&mut ld.diags, &ld.aggs, file, body, &b.lits, init, &vars.names);
    if ld.diags.len() > before {
        return None;
    }
    check_safety(ld, file, head, &head_args, body, &b.lits, &vars.names, role);
    if ld.diags.len() > before {
        return None;
    }
    let head_pred = match role {
        HeadRole::Rule => ld.pred_ids.get(&head.name).copied().unwrap_or(u32::MAX),
        HeadRole::Task | HeadRole::Trigger => u32::MAX,
    };
    // A rule runs on the wide path when a relation it touches or its binding is wide; a task
    // or trigger only when its binding is (a literal of any arity is looked up by the step
    // function on either binding).
    let wide_lit = |l: &CLit| l.is_wide();
    let wide = vars.names.len() > NARROW_VARS
        || role == HeadRole::Rule
            && (head.args.len() > NARROW_ARITY
                || b.lits.iter().any(wide_lit)
                || ld.aggs[first_agg..].iter().any(|a| a.src_lits.iter().any(wide_lit)));
    Some(CRule {
        id: 0,
        head_pred,
        head: head_args,
        head_arity: head.args.len().min(MAX_ARITY),
        src_lits: b.lits.clone(),
        lits: b.lits,
        var_names: vars.names,
        lit_text: b.texts,
        lit_spans: b.spans,
        stratum: 0,
        file,
        span: span.clone(),
        wide,
    })
}

/// The head's arguments: no `_`, variables only for a task or trigger, within the caps.
fn compile_head(
    ld: &mut Loader,
    file: usize,
    head: &Atom,
    role: HeadRole,
    vars: &mut Vars,
) -> [Arg; MAX_ARITY] {
    let is_task = role != HeadRole::Rule;
    let mut head_args = [Arg::Any; MAX_ARITY];
    for (i, t) in head.args.iter().enumerate() {
        if matches!(t, Term::Wild(_)) {
            ld.err(
                DiagKind::UnsafeVariable,
                file,
                t.span(),
                "`_` in a head".into(),
                "anonymous variable in the head",
                Some("a head's arguments must be named variables or constants".into()),
            );
        }
        if is_task && !matches!(t, Term::Var(..)) {
            ld.err(
                DiagKind::Plan,
                file,
                t.span(),
                "a task's parameters must be variables".into(),
                "not a variable",
                None,
            );
        }
        let a = vars.arg(ld, file, t, false);
        if i < MAX_ARITY {
            head_args[i] = a;
        }
    }
    if is_task && head.args.len() > MAX_ARITY {
        let msg = match role {
            HeadRole::Trigger => format!(
                "the call of `{}` passes {} distinct variables; a task takes at most {MAX_ARITY} parameters",
                head.name,
                head.args.len()
            ),
            _ => format!(
                "the task `{}` has {} parameters; a task takes at most {MAX_ARITY}",
                head.name,
                head.args.len()
            ),
        };
        let hint = Some("pass a group of values as one object, or split the task".into());
        ld.err(DiagKind::Caps, file, head.span.clone(), msg, "too many parameters", hint);
    }
    head_args
}

/// The body's literals in source order, each resolved and its arguments compiled (a literal
/// on an unknown predicate is left out, with its diagnostic).
fn compile_body(ld: &mut Loader, file: usize, body: &[Literal], vars: &mut Vars) -> Body {
    let mut out = Body { lits: Vec::new(), texts: Vec::new(), spans: Vec::new() };
    for (pos, l) in body.iter().enumerate() {
        out.spans.push(l.span());
        out.texts.push(ld.sources[file].text.get(l.span()).unwrap_or("").trim().to_string());
        let (kind, pred, args, neg) = match l {
            Literal::Cmp(a, op, b, _) => (LitKind::Cmp(*op), 0u32, vec![a, b], false),
            Literal::Arith { dst, op, a, b, span } => {
                ld.arith_sites.push((file, span.clone()));
                let site = ld.arith_sites.len() as u32 - 1;
                (LitKind::Arith(*op), site, vec![dst, a, b], false)
            }
            Literal::Agg { dst, func, target, body, span } => {
                ld.arith_sites.push((file, span.clone()));
                let site = ld.arith_sites.len() as u32 - 1;
                let inner = compile_body(ld, file, body, vars);
                let target = target.as_ref().map(|t| vars.arg(ld, file, t, false));
                let text = ld.sources[file].text.get(span.clone()).unwrap_or("").trim().to_string();
                ld.aggs.push(Aggregate {
                    func: *func,
                    target,
                    keys: Vec::new(),
                    src_lits: inner.lits,
                    lits: Vec::new(),
                    nvars: 0,
                    text,
                    site,
                });
                (LitKind::Agg(*func), ld.aggs.len() as u32 - 1, vec![dst], false)
            }
            Literal::Pos(a) | Literal::Neg(a, _) => {
                let neg = matches!(l, Literal::Neg(..));
                let Some(id) = resolve(ld, file, a) else { continue };
                let k = match (ld.preds[id as usize].kind, neg) {
                    (PredKind::Builtin(b), false) if !b.materialised() => LitKind::Lazy(b),
                    (PredKind::Builtin(b), true) if !b.materialised() => LitKind::NegLazy(b),
                    (_, true) => LitKind::Neg,
                    (_, false) => LitKind::Base,
                };
                (k, id, a.args.iter().collect(), neg)
            }
        };
        let mut cargs = [Arg::Any; MAX_ARITY];
        for (i, t) in args.iter().enumerate().take(MAX_ARITY) {
            cargs[i] = vars.arg(ld, file, t, neg);
        }
        if let LitKind::Cmp(op) = kind {
            no_wild_in_comparison(ld, file, op.text(), &args);
        }
        if let LitKind::Arith(op) = kind {
            no_wild_in_comparison(ld, file, op.text(), &args);
        }
        out.lits.push(CLit {
            kind,
            pred,
            arity: args.len().min(MAX_ARITY) as u8,
            args: cargs,
            mask: 0,
            src: pos as u8,
        });
    }
    out
}

/// `_` cannot be compared: it would never be bound.
fn no_wild_in_comparison(ld: &mut Loader, file: usize, op: &str, args: &[&Term]) {
    for t in args {
        if let Term::Wild(s) = t {
            ld.err(
                DiagKind::UnsafeVariable,
                file,
                s.clone(),
                "`_` in a comparison".into(),
                "anonymous variable",
                Some(format!("`_ {op} …` can never be checked; name the variable")),
            );
        }
    }
}

/// Safety: every variable of the head, of a negation, of a comparison (bar `=` binding) must
/// be bound by a positive literal.
#[allow(clippy::too_many_arguments)] // the parts of one rule, each needed for its message
fn check_safety(
    ld: &mut Loader,
    file: usize,
    head: &Atom,
    head_args: &[Arg; MAX_ARITY],
    body: &[Literal],
    lits: &[CLit],
    names: &[String],
    role: HeadRole,
) {
    let bound = bound_vars(lits, names.len(), &ld.aggs);
    let unsafe_var = |ld: &mut Loader, name: &str, span: Span, what: &str| {
        let msg = format!("unsafe variable `{name}`: it appears {what} but in no positive literal");
        let hint = Some(format!("bind `{name}` with a positive literal, e.g. `object({name})`"));
        ld.err(DiagKind::UnsafeVariable, file, span, msg, "not bound by the body", hint);
    };
    for (i, t) in head.args.iter().enumerate() {
        if let (Term::Var(n, s), Some(Arg::Var(v))) = (t, head_args.get(i)) {
            if !bound[*v as usize] {
                let what =
                    if role == HeadRole::Trigger { "in the task call" } else { "in the head" };
                unsafe_var(ld, n, s.clone(), what);
            }
        }
    }
    check_tests(&mut ld.diags, file, body, lits, names, &bound);
}

/// The id of the predicate an atom names, checking its arity; `None` (with a diagnostic and a
/// did-you-mean) when unknown or misused.
fn resolve(ld: &mut Loader, file: usize, a: &Atom) -> Option<u32> {
    let Some(id) = ld.pred_ids.get(&a.name).copied() else {
        let names: Vec<String> = ld.preds.iter().map(|p| p.name.clone()).collect();
        let hint = match did_you_mean(&a.name, names.iter().map(String::as_str)) {
            Some(n) => Some(format!("did you mean `{n}`?")),
            None => Some(format!("define it with a rule, or declare it: `.decl {}/{}` (an input or empty relation) or `anchored {}/1 in color.` (or shape, action)", a.name, a.args.len(), a.name)),
        };
        ld.err(
            DiagKind::UnknownPredicate,
            file,
            a.name_span.clone(),
            format!("unknown predicate `{}/{}`", a.name, a.args.len()),
            "not defined anywhere",
            hint,
        );
        return None;
    };
    let p = &ld.preds[id as usize];
    if p.arity == a.args.len() {
        return Some(id);
    }
    let (name, arity) = (p.name.clone(), p.arity);
    let msg = format!(
        "`{name}` takes {arity} argument{}, {} given",
        if arity == 1 { "" } else { "s" },
        a.args.len()
    );
    let hint = match p.kind {
        PredKind::Builtin(_) => Some(format!("`{name}/{arity}` is a built-in")),
        _ => p
            .defined_at
            .clone()
            .map(|(f, s)| format!("`{name}/{arity}` is defined at {}", ld.line_of(f, &s))),
    };
    ld.err(DiagKind::Arity, file, a.span.clone(), msg, "wrong number of arguments", hint);
    None
}

//! The first pass of loading: every predicate declared before any body is compiled — the
//! anchored ones (`anchored p/1 in DOMAIN.`) with their domain, the derived ones from the
//! heads of rules and facts, with their arity; the `.decl` relations with their column types;
//! the relations `.input` and `.output` name.

use super::ast::{IoDir, Item};
use super::compile::Loader;
use super::diag::{did_you_mean, DiagKind};
use super::ir::{AnchorDomain, PredKind};
use super::value::MAX_ARITY;

/// Declares the anchored predicates; returns their ids in declaration order.
pub(crate) fn declare_anchored(ld: &mut Loader, items: &[(usize, Item)]) -> Vec<u32> {
    let mut out = Vec::new();
    for (file, it) in items {
        let Item::Anchored { preds, domain, domain_span, .. } = it else { continue };
        let Some(dom) = AnchorDomain::parse(domain) else {
            let hint = did_you_mean(domain, ["shape", "color", "action"])
                .map(|d| format!("did you mean `{d}`?"))
                .or(Some("the domains are `shape`, `color` and `action`".into()));
            ld.err(
                DiagKind::Anchoring,
                *file,
                domain_span.clone(),
                format!("unknown conceptual domain `{domain}`"),
                "not a domain",
                hint,
            );
            continue;
        };
        for (name, arity, span) in preds {
            if *arity != 1 {
                ld.err(DiagKind::Arity, *file, span.clone(), format!("anchored predicate `{name}/{arity}` must be unary"), "arity must be 1", Some(format!("write `anchored {name}/1 in {domain}.`: a concept holds of one object or motion")));
                continue;
            }
            match ld.pred_ids.get(name).copied() {
                Some(id) => match ld.preds[id as usize].kind {
                    PredKind::Anchored(d) if d == dom => {}
                    PredKind::Anchored(d) => {
                        let msg = format!(
                            "`{name}` is anchored in `{}` elsewhere, here in `{domain}`",
                            d.name()
                        );
                        ld.err(
                            DiagKind::Anchoring,
                            *file,
                            span.clone(),
                            msg,
                            "conflicting domain",
                            Some("a concept lives in one domain; use another name".into()),
                        );
                    }
                    _ => {
                        ld.err(
                            DiagKind::Duplicate,
                            *file,
                            span.clone(),
                            format!("`{name}` is a built-in predicate and cannot be anchored"),
                            "built-in",
                            None,
                        );
                    }
                },
                None => {
                    let id =
                        ld.add_pred(name, 1, PredKind::Anchored(dom), Some((*file, span.clone())));
                    out.push(id);
                }
            }
        }
    }
    out
}

/// Declares the derived predicates, from the heads of rules and facts (a head that clashes
/// with a built-in, an anchored predicate or another arity is reported).
pub(crate) fn declare_heads(ld: &mut Loader, items: &[(usize, Item)]) {
    for (file, it) in items {
        let Item::Rule { head, .. } = it else { continue };
        let arity = head.args.len();
        match ld.pred_ids.get(&head.name).copied() {
            Some(id) => {
                let p = &ld.preds[id as usize];
                match p.kind {
                    PredKind::Derived if p.arity != arity => {
                        let msg = format!(
                            "`{}` is defined with {} argument{} elsewhere, here with {arity}",
                            head.name,
                            p.arity,
                            if p.arity == 1 { "" } else { "s" }
                        );
                        let hint = p.defined_at.clone().map(|(f, s)| {
                            format!(
                                "first defined at {}:{}",
                                ld.sources[f].name,
                                ld.sources[f].line_col(s.start).0
                            )
                        });
                        ld.err(
                            DiagKind::Arity,
                            *file,
                            head.span.clone(),
                            msg,
                            "wrong number of arguments",
                            hint,
                        );
                    }
                    PredKind::Derived => {}
                    PredKind::Builtin(_) => {
                        ld.err(
                            DiagKind::Duplicate,
                            *file,
                            head.name_span.clone(),
                            format!(
                                "`{}` is a built-in predicate; rules cannot define it",
                                head.name
                            ),
                            "built-in",
                            Some("choose another name for the derived predicate".into()),
                        );
                    }
                    PredKind::Anchored(d) => {
                        ld.err(DiagKind::Duplicate, *file, head.name_span.clone(), format!("`{}` is anchored in `{}`; rules cannot also define it", head.name, d.name()), "anchored", Some("anchored predicates hold where their concept's region does; derive a new name".into()));
                    }
                }
            }
            None => {
                if arity > MAX_ARITY {
                    let msg = format!(
                        "`{}` has {arity} arguments; the engine allows at most {MAX_ARITY}",
                        head.name
                    );
                    ld.err(
                        DiagKind::Caps,
                        *file,
                        head.span.clone(),
                        msg,
                        "too many arguments",
                        Some("split the relation into two".into()),
                    );
                }
                ld.add_pred(&head.name, arity, PredKind::Derived, Some((*file, head.span.clone())));
            }
        }
    }
}

/// Declares the relations of `.decl` directives, with their arity and column types (a
/// second declaration, or one of a built-in or anchored name, is reported).
pub(crate) fn declare_decls(ld: &mut Loader, items: &[(usize, Item)]) {
    for (file, it) in items {
        let Item::Decl { name, name_span, cols, bad_types, span } = it else { continue };
        let arity = cols.len();
        for (t, tspan) in bad_types {
            let hint = did_you_mean(t, ["symbol", "number"])
                .map(|d| format!("did you mean `{d}`?"))
                .or(Some("the column types are `symbol` and `number`".into()));
            let msg = format!("unknown column type `{t}`");
            ld.err(DiagKind::Syntax, *file, tspan.clone(), msg, "not a type", hint);
        }
        if let Some(id) = ld.pred_ids.get(name).copied() {
            let p = &ld.preds[id as usize];
            let (msg, hint) = match p.kind {
                PredKind::Builtin(_) => {
                    (format!("`{name}` is a built-in predicate and cannot be declared"), None)
                }
                PredKind::Anchored(d) => (
                    format!("`{name}` is anchored in `{}` and cannot also be declared", d.name()),
                    None,
                ),
                PredKind::Derived => (
                    format!("relation `{name}` is declared twice"),
                    p.defined_at
                        .clone()
                        .map(|(f, s)| format!("first declared at {}", ld.line_of(f, &s))),
                ),
            };
            ld.err(DiagKind::Duplicate, *file, name_span.clone(), msg, "second declaration", hint);
            continue;
        }
        if arity > MAX_ARITY {
            let msg =
                format!("`{name}` has {arity} arguments; the engine allows at most {MAX_ARITY}");
            let hint = Some("split the relation into two".into());
            ld.err(DiagKind::Caps, *file, span.clone(), msg, "too many arguments", hint);
        }
        let id = ld.add_pred(name, arity, PredKind::Derived, Some((*file, span.clone())));
        ld.preds[id as usize].cols = Some(cols.iter().map(|c| c.1).collect());
    }
}

/// Marks the relations of `.input` and `.output` directives (run after every relation is
/// declared): each must be a relation of the program, not a built-in or anchored one.
pub(crate) fn declare_io(ld: &mut Loader, items: &[(usize, Item)]) {
    for (file, it) in items {
        let Item::Io { dir, names, span } = it else { continue };
        for (name, nspan) in names {
            let Some(id) = ld.pred_ids.get(name).copied() else {
                let known: Vec<String> = ld
                    .preds
                    .iter()
                    .filter(|p| p.kind == PredKind::Derived)
                    .map(|p| p.name.clone())
                    .collect();
                let hint = did_you_mean(name, known.iter().map(String::as_str))
                    .map(|n| format!("did you mean `{n}`?"))
                    .or_else(|| Some(format!("declare it first: `.decl {name}(x: symbol, …)`")));
                let msg = format!("unknown relation `{name}`");
                ld.err(DiagKind::UnknownPredicate, *file, nspan.clone(), msg, "not declared", hint);
                continue;
            };
            let p = &mut ld.preds[id as usize];
            if p.kind != PredKind::Derived {
                let msg = format!(
                    "`{name}` is a {} predicate; only relations of the program can be {}",
                    if matches!(p.kind, PredKind::Builtin(_)) { "built-in" } else { "anchored" },
                    if *dir == IoDir::Input { "read from a facts file" } else { "written out" }
                );
                ld.err(DiagKind::Duplicate, *file, nspan.clone(), msg, "not a relation", None);
                continue;
            }
            match dir {
                IoDir::Input => {
                    if p.input.is_none() {
                        p.input = Some((*file, span.clone()));
                    }
                }
                IoDir::Output => p.output = true,
            }
        }
    }
}

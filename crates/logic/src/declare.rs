//! The first pass of loading: every predicate declared before any body is compiled — the
//! anchored ones (`anchored p/1 in DOMAIN.`) with their domain, the derived ones from the
//! heads of rules and facts, with their arity.

use super::ast::Item;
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

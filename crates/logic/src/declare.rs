//! The first pass of loading: every predicate declared before any body is compiled — the
//! anchored ones (`anchored p/1 in DOMAIN.`) with their domain, the derived ones from the
//! heads of rules and facts, with their arity; the `.decl` relations with their column types;
//! the relations `.input` and `.output` name.

use std::collections::HashMap;

use super::ast::{ColType, IoDir, IoParam, Item, Span};
use super::compile::Loader;
use super::diag::{did_you_mean, DiagKind};
use super::ir::{AnchorDomain, FileIo, PredKind};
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

/// The primitive a type name stands for, when it is one.
fn primitive(name: &str) -> Option<ColType> {
    match name {
        "symbol" => Some(ColType::Symbol),
        "number" | "unsigned" | "float" => Some(ColType::Number),
        _ => None,
    }
}

/// A `.type` declaration as written: its file, its name's span and its parents.
#[derive(Clone, Copy)]
struct TypeDecl<'a> {
    file: usize,
    span: &'a Span,
    parents: &'a [(String, Span)],
}

/// Resolves the `.type` declarations to the primitive each stands for (`symbol` or
/// `number`), reporting a type declared twice, an unknown or circular parent, and a union
/// whose members are of both primitives.
pub(crate) fn declare_types(ld: &mut Loader, items: &[(usize, Item)]) -> HashMap<String, ColType> {
    let mut decls: HashMap<&str, TypeDecl> = HashMap::new();
    for (file, it) in items {
        let Item::Type { name, name_span, parents, .. } = it else { continue };
        if primitive(name).is_some() {
            let msg = format!("`{name}` is a primitive type and cannot be declared");
            ld.err(DiagKind::Duplicate, *file, name_span.clone(), msg, "primitive", None);
        } else if let Some(first) = decls.get(name.as_str()) {
            let hint = Some(format!("first declared at {}", ld.line_of(first.file, first.span)));
            let msg = format!("type `{name}` is declared twice");
            ld.err(DiagKind::Duplicate, *file, name_span.clone(), msg, "second declaration", hint);
        } else {
            decls.insert(name, TypeDecl { file: *file, span: name_span, parents });
        }
    }
    // Each name once, depth first; `None` in `done` marks a type already refused.
    fn resolve<'a>(
        ld: &mut Loader,
        decls: &HashMap<&'a str, TypeDecl<'a>>,
        name: &'a str,
        visiting: &mut Vec<&'a str>,
        done: &mut HashMap<&'a str, Option<ColType>>,
    ) -> Option<ColType> {
        if let Some(t) = done.get(name) {
            return *t;
        }
        let TypeDecl { file, span, parents } = *decls.get(name)?;
        if visiting.contains(&name) {
            let msg = format!("type `{name}` is defined in terms of itself");
            let cycle = visiting.join(" → ");
            ld.err(
                DiagKind::Syntax,
                file,
                span.clone(),
                msg,
                "circular",
                Some(format!("through {cycle} → {name}")),
            );
            done.insert(name, None);
            return None;
        }
        visiting.push(name);
        let mut found: Vec<(ColType, &str)> = Vec::new();
        for (p, pspan) in parents {
            let t = match primitive(p) {
                Some(t) => Some(t),
                None if decls.contains_key(p.as_str()) => resolve(ld, decls, p, visiting, done),
                None => {
                    let known = decls.keys().copied().chain(["symbol", "number"]);
                    let hint = did_you_mean(p, known).map(|d| format!("did you mean `{d}`?"));
                    let msg = format!("unknown type `{p}`");
                    ld.err(DiagKind::Syntax, file, pspan.clone(), msg, "not a type", hint);
                    None
                }
            };
            if let Some(t) = t {
                found.push((t, p));
            }
        }
        visiting.pop();
        let t = match found.split_first() {
            Some(((t, _), rest)) if rest.iter().all(|(u, _)| u == t) => {
                (found.len() == parents.len()).then_some(*t)
            }
            Some(((t, a), rest)) => {
                let (u, b) = rest.iter().find(|(u, _)| u != t).copied().unwrap_or((*t, a));
                let msg = format!(
                    "type `{name}` joins `{a}` ({}) and `{b}` ({}): a type is symbols or numbers",
                    t.name(),
                    u.name()
                );
                ld.err(DiagKind::Syntax, file, span.clone(), msg, "mixed union", None);
                None
            }
            None => None,
        };
        done.insert(name, t);
        t
    }
    let mut done = HashMap::new();
    let mut names: Vec<&str> = decls.keys().copied().collect();
    names.sort_unstable();
    for name in names {
        resolve(ld, &decls, name, &mut Vec::new(), &mut done);
    }
    done.into_iter().filter_map(|(n, t)| Some((n.to_string(), t?))).collect()
}

/// Declares the relations of `.decl` directives, with their arity and column types (a
/// second declaration, or one of a built-in or anchored name, is reported); a column's named
/// type is one of `types` ([`declare_types`]).
pub(crate) fn declare_decls(
    ld: &mut Loader,
    items: &[(usize, Item)],
    types: &HashMap<String, ColType>,
) {
    for (file, it) in items {
        let Item::Decl { name, name_span, cols, named_types, span } = it else { continue };
        let arity = cols.len();
        let mut col_types: Vec<ColType> = cols.iter().map(|c| c.1).collect();
        for (i, t, tspan) in named_types {
            if let Some(ty) = types.get(t) {
                col_types[*i] = *ty;
                continue;
            }
            let declared =
                items.iter().any(|(_, it)| matches!(it, Item::Type { name, .. } if name == t));
            if declared {
                continue; // refused where it is declared
            }
            let known = types.keys().map(String::as_str).chain(["symbol", "number"]);
            let hint = did_you_mean(t, known).map(|d| format!("did you mean `{d}`?")).or(Some(
                "the column types are `symbol`, `number` and the `.type` declarations' names"
                    .into(),
            ));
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
        ld.preds[id as usize].cols = Some(col_types);
    }
}

/// The file parameters of one relation of an I/O directive (Soufflé's `IO=file`, an output's
/// `IO=stdout`, `filename`, `delimiter`, `headers`); any other parameter or value is reported
/// at its place.
fn file_io(ld: &mut Loader, file: usize, dir: IoDir, params: &[IoParam]) -> FileIo {
    let mut io = FileIo::default();
    for IoParam { key, value, span } in params {
        let bad = |ld: &mut Loader, msg: String, hint: &str| {
            ld.err(DiagKind::Syntax, file, span.clone(), msg, "not supported", Some(hint.into()));
        };
        match (dir, key.as_str()) {
            (IoDir::PrintSize, _) => {
                bad(ld, "`.printsize` takes no parameters".into(), "write `.printsize rel`")
            }
            (_, "IO") if value == "file" => {}
            (IoDir::Output, "IO") if value == "stdout" => io.stdout = true,
            (_, "IO") => bad(
                ld,
                format!("`IO={value}` is not supported"),
                "relations are read from files (`IO=file`) and written to files or the terminal (`IO=stdout`)",
            ),
            (_, "filename") if !value.is_empty() => io.filename = Some(value.clone()),
            (_, "delimiter") => {
                let d = if value == "\\t" { "\t" } else { value.as_str() };
                let mut chars = d.chars();
                match (chars.next(), chars.next()) {
                    (Some(c), None) if c != '\n' && c != '\r' => io.delimiter = Some(c),
                    _ => bad(
                        ld,
                        format!("delimiter `{value}` is not one character"),
                        "a delimiter is one character, e.g. `delimiter=\",\"` or `\"\\t\"`",
                    ),
                }
            }
            (_, "headers") if value == "true" || value == "false" => io.headers = value == "true",
            _ => bad(
                ld,
                format!("I/O parameter `{key}={value}` is not supported"),
                "the parameters are `IO=file` (`IO=stdout` for an output), `filename=\"…\"`, `delimiter=\"…\"` and `headers=true|false`",
            ),
        }
    }
    io
}

/// Marks the relations of `.input` and `.output` directives (run after every relation is
/// declared): each must be a relation of the program, not a built-in or anchored one.
pub(crate) fn declare_io(ld: &mut Loader, items: &[(usize, Item)]) {
    for (file, it) in items {
        let Item::Io { dir, names, span } = it else { continue };
        for (name, nspan, params) in names {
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
                    match dir {
                        IoDir::Input => "read from a facts file",
                        IoDir::Output => "written out",
                        IoDir::PrintSize => "counted",
                    }
                );
                ld.err(DiagKind::Duplicate, *file, nspan.clone(), msg, "not a relation", None);
                continue;
            }
            let io = file_io(ld, *file, *dir, params);
            let p = &mut ld.preds[id as usize];
            match dir {
                IoDir::Input => {
                    if p.input.is_none() {
                        p.input = Some((*file, span.clone()));
                        p.input_file = io;
                    }
                }
                IoDir::Output => {
                    p.output = true;
                    p.output_file = io;
                }
                IoDir::PrintSize => p.printsize = true,
            }
        }
    }
}

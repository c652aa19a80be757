//! The rule-file parser (chumsky): text → [`Item`]s with spans, errors as [`Diagnostic`]s.
//! The grammar is written down in `docs/dsl.md`.

use chumsky::prelude::*;

use super::ast::{
    AggFunc, ArithOp, Atom, CmpOp, ColType, Dialect, IoDir, IoParam, Item, Literal, Span, Term,
};
use super::diag::{DiagKind, Diagnostic, Diagnostics, SourceFile};

type Ex<'a> = extra::Err<Rich<'a, char>>;

fn range(s: SimpleSpan) -> Span {
    s.into_range()
}

/// Whitespace and comments: `//` to the end of the line and `/* … */` (as Soufflé), and in
/// mimesis's own syntax `%` to the end of the line (Prolog's; Soufflé's `%` is the remainder).
fn ws<'a>(d: Dialect) -> impl Parser<'a, &'a str, (), Ex<'a>> + Clone {
    let comment = just('%')
        .filter(move |_| d == Dialect::Mimesis)
        .then(any().and_is(just('\n').not()).repeated())
        .ignored();
    let line = just("//").then(any().and_is(just('\n').not()).repeated()).ignored();
    let block =
        just("/*").then(any().and_is(just("*/").not()).repeated()).then(just("*/")).ignored();
    let space = any().filter(|c: &char| c.is_whitespace()).ignored();
    choice((space, comment, line, block)).repeated().ignored()
}

fn sym<'a>(d: Dialect, s: &'static str) -> impl Parser<'a, &'a str, (), Ex<'a>> + Clone {
    just(s).ignored().then_ignore(ws(d))
}

fn ident_char<'a>() -> impl Parser<'a, &'a str, char, Ex<'a>> + Clone {
    any().filter(|c: &char| c.is_ascii_alphanumeric() || *c == '_')
}

fn ident_tail<'a>() -> impl Parser<'a, &'a str, (), Ex<'a>> + Clone {
    ident_char().repeated()
}

/// A name (predicate, action, relation, domain), with its span: lower-case first in mimesis's
/// syntax (upper-case starts a variable), any letter first in Soufflé's.
fn lower<'a>(d: Dialect) -> impl Parser<'a, &'a str, (String, Span), Ex<'a>> + Clone {
    any()
        .filter(move |c: &char| {
            c.is_ascii_lowercase() || (d == Dialect::Souffle && c.is_ascii_alphabetic())
        })
        .then(ident_tail())
        .to_slice()
        .map_with(|s: &str, e| (s.to_string(), range(e.span())))
        .then_ignore(ws(d))
        .labelled("a name")
}

fn keyword<'a>(d: Dialect, k: &'static str) -> impl Parser<'a, &'a str, (), Ex<'a>> + Clone {
    just(k).then(ident_char().not().rewind()).ignored().then_ignore(ws(d)).labelled(k)
}

fn term<'a>(d: Dialect) -> impl Parser<'a, &'a str, Term, Ex<'a>> + Clone {
    let digits = any().filter(|c: &char| c.is_ascii_digit()).repeated().at_least(1);
    let number = just('-')
        .or_not()
        .then(digits)
        .then(just('.').then(digits).or_not())
        .to_slice()
        .map_with(|s: &str, e| {
            // Exact or refused: an f64 holds every integer within ±2^53 and the decimals of
            // ±1e12 to their sixth digit; beyond, the text and the number would differ. A
            // literal out of range is NaN here, refused by the loader with its span (a parse
            // error would lose the message among the alternatives).
            let exact = super::value::parse_number(s);
            let x = s
                .parse::<f64>()
                .ok()
                .filter(|x| {
                    x.is_finite()
                        && (x.abs() < 1e12
                            || (x.fract() == 0.0 && x.abs() <= 9_007_199_254_740_992.0))
                })
                .filter(|x| exact == Some(super::value::Val::num(*x)))
                .unwrap_or(f64::NAN);
            Term::Num(x, range(e.span()))
        })
        .labelled("a number");
    // Soufflé's variables are any identifiers (its symbols are always quoted).
    let var = any()
        .filter(move |c: &char| {
            c.is_ascii_uppercase() || (d == Dialect::Souffle && c.is_ascii_lowercase())
        })
        .then(ident_tail())
        .to_slice()
        .or(just('_').then(ident_char().repeated().at_least(1)).to_slice())
        .map_with(|s: &str, e| Term::Var(s.to_string(), range(e.span())))
        .labelled("a variable");
    let wild = just('_').map_with(|_, e| Term::Wild(range(e.span())));
    let quoted = just('\'')
        .ignore_then(none_of("'\n").repeated().to_slice())
        .then_ignore(just('\''))
        .or(just('"').ignore_then(none_of("\"\n").repeated().to_slice()).then_ignore(just('"')))
        .map_with(|s: &str, e| Term::Sym(s.to_string(), range(e.span())))
        .labelled("a quoted symbol");
    let symbol = any()
        .filter(move |c: &char| d == Dialect::Mimesis && c.is_ascii_lowercase())
        .then(ident_tail())
        .to_slice()
        .map_with(|s: &str, e| Term::Sym(s.to_string(), range(e.span())));
    choice((number, var, wild, quoted, symbol)).then_ignore(ws(d)).labelled("a term")
}

/// An arithmetic expression as parsed, before it is lowered into [`Literal::Arith`] steps.
#[derive(Debug, Clone)]
enum PExpr {
    /// A term.
    T(Term),
    /// `a op b`, with the expression's span.
    Bin(ArithOp, Box<PExpr>, Box<PExpr>, Span),
    /// `func target : { body }`, with the aggregate's span.
    Agg(AggFunc, Option<Box<PExpr>>, Vec<Literal>, Span),
}

/// `+ -` below `* / mod`, left-associative; unary minus and parentheses. In mimesis's syntax
/// `%` stays the comment character (Prolog's), so the remainder is written `mod`; Soufflé's
/// syntax writes it `%`.
fn expr<'a>(d: Dialect) -> impl Parser<'a, &'a str, PExpr, Ex<'a>> + Clone {
    recursive(|e| {
        let primary = aggregate(d, e.clone())
            .or(term(d).map(PExpr::T))
            .or(e.delimited_by(sym(d, "("), sym(d, ")")));
        let unary = recursive(|u| {
            primary.or(just('-').then_ignore(ws(d)).ignore_then(u).map_with(|x, ex| {
                let sp = range(ex.span());
                let zero = PExpr::T(Term::Num(0.0, sp.start..sp.start));
                PExpr::Bin(ArithOp::Sub, Box::new(zero), Box::new(x), sp)
            }))
        });
        let mul_op = choice((
            just('*').to(ArithOp::Mul),
            just('/').to(ArithOp::Div),
            keyword(d, "mod").filter(move |_| d == Dialect::Mimesis).to(ArithOp::Rem),
            just('%').filter(move |_| d == Dialect::Souffle).to(ArithOp::Rem),
        ))
        .then_ignore(ws(d));
        let product = unary.clone().foldl_with(mul_op.then(unary).repeated(), |a, (op, b), e| {
            PExpr::Bin(op, Box::new(a), Box::new(b), range(e.span()))
        });
        let add_op =
            choice((just('+').to(ArithOp::Add), just('-').to(ArithOp::Sub))).then_ignore(ws(d));
        product.clone().foldl_with(add_op.then(product).repeated(), |a, (op, b), e| {
            PExpr::Bin(op, Box::new(a), Box::new(b), range(e.span()))
        })
    })
    .labelled("an expression")
}

/// An aggregate as Soufflé writes it: `count : { body }`, `sum T : { body }`, `min T : …`,
/// `max T : …`, the body a conjunction in braces or a single atom. Tried before a term, so
/// `count`, `sum`, `min` and `max` stay usable as symbols where no `:` follows.
fn aggregate<'a, E>(d: Dialect, e: E) -> impl Parser<'a, &'a str, PExpr, Ex<'a>> + Clone
where
    E: Parser<'a, &'a str, PExpr, Ex<'a>> + Clone + 'a,
{
    // `:` but not the `:-` of a rule (`p(count) :- …`).
    let colon = just(':').and_is(just(":-").not()).then_ignore(ws(d));
    let braced = literal_on(d, e.clone())
        .separated_by(sym(d, ","))
        .at_least(1)
        .collect::<Vec<Vec<Literal>>>()
        .map(|v| v.into_iter().flatten().collect::<Vec<_>>())
        .delimited_by(sym(d, "{"), sym(d, "}"));
    let body = braced.or(atom(d).map(|a| vec![Literal::Pos(a)]));
    let func = choice((
        keyword(d, "sum").to(AggFunc::Sum),
        keyword(d, "min").to(AggFunc::Min),
        keyword(d, "max").to(AggFunc::Max),
    ));
    let head =
        keyword(d, "count").to((AggFunc::Count, None)).or(func.then(e.map(|t| Some(Box::new(t)))));
    head.then_ignore(colon)
        .then(body)
        .map_with(|((f, target), body), ex| PExpr::Agg(f, target, body, range(ex.span())))
        .labelled("an aggregate")
        .boxed()
}

/// A fresh variable for the value of the expression at `span`: `#start-end` (no rule can
/// write `#`, and no two sub-expressions of a file share a span).
fn fresh(span: &Span) -> Term {
    Term::Var(format!("#{}-{}", span.start, span.end), span.clone())
}

/// Lowers an expression into `Arith` steps appended to `out`; its value is `dst` when given
/// (`X = A + B` binds `X` directly), else a fresh variable (or the term itself).
fn lower_expr(e: PExpr, dst: Option<Term>, out: &mut Vec<Literal>) -> Term {
    match e {
        PExpr::T(t) => t,
        PExpr::Bin(op, a, b, span) => {
            let a = lower_expr(*a, None, out);
            let b = lower_expr(*b, None, out);
            let dst = dst.unwrap_or_else(|| fresh(&span));
            out.push(Literal::Arith { dst: dst.clone(), op, a, b, span });
            dst
        }
        PExpr::Agg(func, target, mut body, span) => {
            // The target's steps belong to the aggregate's body, not the rule's.
            let target = target.map(|t| lower_expr(*t, None, &mut body));
            let dst = dst.unwrap_or_else(|| fresh(&span));
            out.push(Literal::Agg { dst: dst.clone(), func, target, body, span });
            dst
        }
    }
}

/// A comparison between expressions, lowered: `Arith` steps, then the comparison (none when
/// it is `Var = expression`: the steps bind or check the variable themselves).
fn lower_cmp(l: PExpr, op: CmpOp, r: PExpr, span: Span) -> Vec<Literal> {
    let mut out = Vec::new();
    match (l, r) {
        (PExpr::T(v @ Term::Var(..)), r @ (PExpr::Bin(..) | PExpr::Agg(..))) if op == CmpOp::Eq => {
            lower_expr(r, Some(v), &mut out);
        }
        (l @ (PExpr::Bin(..) | PExpr::Agg(..)), PExpr::T(v @ Term::Var(..))) if op == CmpOp::Eq => {
            lower_expr(l, Some(v), &mut out);
        }
        (l, r) => {
            let a = lower_expr(l, None, &mut out);
            let b = lower_expr(r, None, &mut out);
            out.push(Literal::Cmp(a, op, b, span));
        }
    }
    out
}

/// A rule's head: an atom whose arguments may be expressions (`area(X, A * B)`), with the
/// `Arith` steps computing them (appended to the body).
fn head_atom<'a>(d: Dialect) -> impl Parser<'a, &'a str, (Atom, Vec<Literal>), Ex<'a>> + Clone {
    let args = expr(d)
        .separated_by(sym(d, ","))
        .collect::<Vec<_>>()
        .delimited_by(sym(d, "("), sym(d, ")"));
    lower(d)
        .then(args.or_not())
        .map_with(|((name, name_span), args), e| {
            let mut extra = Vec::new();
            let args = args
                .unwrap_or_default()
                .into_iter()
                .map(|a| lower_expr(a, None, &mut extra))
                .collect();
            (Atom { name, name_span, args, span: range(e.span()) }, extra)
        })
        .labelled("an atom")
}

/// A body literal's atom: its arguments may be expressions (`fib(N - 1, X)`, as Soufflé
/// allows), each lowered into `Arith` steps that compute or check a fresh variable in its
/// place (returned beside the atom; every operand must be bound elsewhere, as in a head).
fn body_atom<'a, E>(
    d: Dialect,
    e: E,
) -> impl Parser<'a, &'a str, (Atom, Vec<Literal>), Ex<'a>> + Clone
where
    E: Parser<'a, &'a str, PExpr, Ex<'a>> + Clone + 'a,
{
    let args =
        e.separated_by(sym(d, ",")).collect::<Vec<_>>().delimited_by(sym(d, "("), sym(d, ")"));
    lower(d)
        .then(args.or_not())
        .map_with(|((name, name_span), args), ex| {
            let mut steps = Vec::new();
            let args = args
                .unwrap_or_default()
                .into_iter()
                .map(|a| lower_expr(a, None, &mut steps))
                .collect();
            (Atom { name, name_span, args, span: range(ex.span()) }, steps)
        })
        .labelled("an atom")
}

fn atom<'a>(d: Dialect) -> impl Parser<'a, &'a str, Atom, Ex<'a>> + Clone {
    let args = term(d)
        .separated_by(sym(d, ","))
        .collect::<Vec<_>>()
        .delimited_by(sym(d, "("), sym(d, ")"));
    lower(d)
        .then(args.or_not())
        .map_with(|((name, name_span), args), e| Atom {
            name,
            name_span,
            args: args.unwrap_or_default(),
            span: range(e.span()),
        })
        .labelled("an atom")
}

/// One literal as written; a comparison of expressions gives its `Arith` steps too.
fn literal<'a>(d: Dialect) -> impl Parser<'a, &'a str, Vec<Literal>, Ex<'a>> + Clone {
    literal_on(d, expr(d))
}

/// [`literal`] over a given expression parser (an aggregate's body is parsed inside one).
fn literal_on<'a, E>(d: Dialect, e: E) -> impl Parser<'a, &'a str, Vec<Literal>, Ex<'a>> + Clone
where
    E: Parser<'a, &'a str, PExpr, Ex<'a>> + Clone + 'a,
{
    let op = choice((
        just("!=").to(CmpOp::Ne),
        just("<=").to(CmpOp::Le),
        just(">=").to(CmpOp::Ge),
        just('=').and_is(just("=>").not()).to(CmpOp::Eq),
        just('<').to(CmpOp::Lt),
        just('>').to(CmpOp::Gt),
    ))
    .then_ignore(ws(d))
    .labelled("a comparison");
    // `!` as Soufflé writes it, not the `!=` of a comparison.
    let bang = just('!').and_is(just("!=").not()).ignored().then_ignore(ws(d));
    let neg = keyword(d, "not").or(bang).ignore_then(body_atom(d, e.clone())).map_with(
        |(a, mut steps), e| {
            steps.push(Literal::Neg(a, range(e.span())));
            steps
        },
    );
    let pos = body_atom(d, e.clone()).map(|(a, steps)| {
        let mut out = vec![Literal::Pos(a)];
        out.extend(steps);
        out
    });
    let cmp = e
        .clone()
        .then(op)
        .then(e)
        .map_with(|((l, o), r), e| lower_cmp(l, o, r, trim(range(e.span()))));
    choice((neg, cmp, pos)).labelled("a literal")
}

/// Spans are taken after trailing whitespace is eaten; this leaves them as they are (the
/// renderer trims nothing), kept as a hook should a node's span need trimming.
fn trim(s: Span) -> Span {
    s
}

fn item<'a>(d: Dialect) -> impl Parser<'a, &'a str, Item, Ex<'a>> + Clone {
    let body = literal(d)
        .separated_by(sym(d, ","))
        .at_least(1)
        .collect::<Vec<Vec<Literal>>>()
        .map(|v| v.into_iter().flatten().collect::<Vec<_>>());
    let steps = atom(d).separated_by(sym(d, ",")).at_least(1).collect::<Vec<_>>();
    let pred_ref = lower(d)
        .then_ignore(sym(d, "/"))
        .then(
            any()
                .filter(|c: &char| c.is_ascii_digit())
                .repeated()
                .at_least(1)
                .to_slice()
                .try_map(|s: &str, span| {
                    s.parse::<usize>().map_err(|_| Rich::custom(span, "arity out of range"))
                })
                .then_ignore(ws(d)),
        )
        .map_with(|((name, _), arity), e| (name, arity, range(e.span())));
    let anchored = keyword(d, "anchored")
        .ignore_then(pred_ref.separated_by(sym(d, ",")).at_least(1).collect::<Vec<_>>())
        .then_ignore(keyword(d, "in"))
        .then(lower(d))
        .then_ignore(sym(d, "."))
        .map_with(|(preds, (domain, domain_span)), e| Item::Anchored {
            preds,
            domain,
            domain_span,
            span: range(e.span()),
        });
    let task = keyword(d, "task")
        .ignore_then(atom(d))
        .then_ignore(sym(d, ":-"))
        .then(body.clone())
        .then_ignore(sym(d, "=>"))
        .then(steps.clone())
        .then_ignore(sym(d, "."))
        .map_with(|((head, body), plan), e| Item::Task { head, body, plan, span: range(e.span()) });
    let trigger = keyword(d, "when")
        .ignore_then(body.clone())
        .then_ignore(sym(d, "=>"))
        .then(atom(d))
        .then(sym(d, ",").ignore_then(atom(d)).repeated().collect::<Vec<_>>())
        // The span ends at the dot (the trigger's text is shown with each firing); the
        // whitespace and comments after it are eaten by `program`.
        .then_ignore(just('.'))
        .map_with(|((body, call), more), e| Item::Trigger {
            body,
            call,
            more,
            span: range(e.span()),
        });
    let action = keyword(d, "action")
        .ignore_then(atom(d))
        .then_ignore(sym(d, "=>"))
        .then(steps)
        .then_ignore(sym(d, "."))
        .map_with(|(head, steps), e| Item::Action { head, steps, span: range(e.span()) });
    let rule = head_atom(d)
        .then(sym(d, ":-").ignore_then(body).or_not())
        .then_ignore(sym(d, "."))
        .map_with(|((head, extra), body), e| {
            let mut body = body.unwrap_or_default();
            body.extend(extra);
            Item::Rule { head, body, span: range(e.span()) }
        });
    choice((directive(d), anchored, task, trigger, action, rule))
}

/// A Soufflé directive: `.decl name(col: type, …)`, `.decl name/N`, `.type T <: symbol`,
/// `.type T = A | B`, `.input a, b`, `.output a, b`, `.printsize a`. Soufflé writes them
/// without a final dot; one is allowed.
fn directive<'a>(d: Dialect) -> impl Parser<'a, &'a str, Item, Ex<'a>> + Clone {
    let int = any()
        .filter(|c: &char| c.is_ascii_digit())
        .repeated()
        .at_least(1)
        .to_slice()
        .try_map(|s: &str, span| {
            s.parse::<usize>().map_err(|_| Rich::custom(span, "arity out of range"))
        })
        .then_ignore(ws(d));
    // A type's name: any identifier (Soufflé's are often capitalised).
    let type_name = any()
        .filter(|c: &char| c.is_ascii_alphabetic())
        .then(ident_tail())
        .to_slice()
        .map_with(|s: &str, e| (s.to_string(), range(e.span())))
        .then_ignore(ws(d))
        .labelled("a type");
    // A type other than the primitives is resolved by the loader against the `.type`
    // declarations (a parse error would lose the next item).
    let ty = type_name.clone().map(|(t, span)| match t.as_str() {
        "symbol" => (ColType::Symbol, None),
        "number" | "unsigned" | "float" => (ColType::Number, None),
        _ => (ColType::Any, Some((t, span))),
    });
    let col = any()
        .filter(|c: &char| c.is_ascii_alphabetic() || *c == '_')
        .then(ident_tail())
        .to_slice()
        .map(|s: &str| s.to_string())
        .then_ignore(ws(d))
        .then_ignore(sym(d, ":"))
        .then(ty)
        .map(|(n, (t, named))| ((Some(n), t), named));
    let typed =
        col.separated_by(sym(d, ",")).collect::<Vec<_>>().delimited_by(sym(d, "("), sym(d, ")"));
    let slash = sym(d, "/").ignore_then(int).map(|n| vec![((None, ColType::Any), None); n]);
    // An optional final dot: one not followed by a letter (which would start a directive).
    let end = just('.')
        .then(any().filter(|c: &char| c.is_ascii_alphabetic()).not().rewind())
        .or_not()
        .ignored();
    let decl = just('.')
        .ignore_then(keyword(d, "decl"))
        .ignore_then(lower(d))
        .then(typed.or(slash))
        .then_ignore(end)
        .map_with(|((name, name_span), cols), e| {
            let (cols, named): (Vec<_>, Vec<_>) = cols.into_iter().unzip();
            let named_types = named
                .into_iter()
                .enumerate()
                .filter_map(|(i, n)| n.map(|(t, span)| (i, t, span)))
                .collect();
            Item::Decl { name, name_span, cols, named_types, span: range(e.span()) }
        });
    // `.type Name <: Parent` (a subtype), `.type Name = A | B` (a union; one member: an
    // equivalence), as Soufflé declares them.
    let parents = sym(d, "<:").ignore_then(type_name.clone().map(|t| vec![t])).or(sym(d, "=")
        .ignore_then(type_name.clone().separated_by(sym(d, "|")).at_least(1).collect::<Vec<_>>()));
    let type_decl = just('.')
        .ignore_then(keyword(d, "type"))
        .ignore_then(type_name)
        .then(parents)
        .then_ignore(end)
        .map_with(|((name, name_span), parents), e| Item::Type {
            name,
            name_span,
            parents,
            span: range(e.span()),
        });
    let dir = choice((
        keyword(d, "input").to(IoDir::Input),
        keyword(d, "output").to(IoDir::Output),
        keyword(d, "printsize").to(IoDir::PrintSize),
    ));
    // Soufflé's I/O parameters: `key=value`, the value quoted or a bare word or number.
    let value = just('"')
        .ignore_then(none_of("\"\n").repeated().to_slice())
        .then_ignore(just('"'))
        .or(any()
            .filter(|c: &char| c.is_ascii_alphanumeric() || *c == '_')
            .repeated()
            .at_least(1)
            .to_slice())
        .map(|s: &str| s.to_string());
    let param = any()
        .filter(|c: &char| c.is_ascii_alphabetic())
        .then(ident_tail())
        .to_slice()
        .map(|s: &str| s.to_string())
        .then_ignore(ws(d))
        .then_ignore(sym(d, "="))
        .then(value)
        .map_with(|(key, value), e| IoParam { key, value, span: range(e.span()) })
        .then_ignore(ws(d));
    let params = param
        .separated_by(sym(d, ","))
        .collect::<Vec<_>>()
        .delimited_by(sym(d, "("), sym(d, ")"))
        .or_not()
        .map(Option::unwrap_or_default);
    let target = lower(d).then(params).map(|((name, span), params)| (name, span, params));
    let io = just('.')
        .ignore_then(dir)
        .then(target.separated_by(sym(d, ",")).at_least(1).collect::<Vec<_>>())
        .then_ignore(end)
        .map_with(|(dir, names), e| Item::Io { dir, names, span: range(e.span()) });
    choice((decl, type_decl, io)).then_ignore(ws(d))
}

fn program<'a>(d: Dialect) -> impl Parser<'a, &'a str, Vec<Item>, Ex<'a>> {
    let recovering = item(d)
        .map(Some)
        .recover_with(skip_until(any().ignored(), just('.').ignored(), || None))
        .then_ignore(ws(d));
    ws(d)
        .ignore_then(recovering.repeated().collect::<Vec<_>>())
        .then_ignore(end())
        .map(|v| v.into_iter().flatten().collect())
}

/// Parses one rule file written in dialect `d` ([`Dialect::of_file`] tells it by the file's
/// name). `file` is the index the diagnostics carry. Never panics: any text gives items,
/// diagnostics, or both.
pub fn parse_file(text: &str, file: usize, d: Dialect) -> (Vec<Item>, Vec<Diagnostic>) {
    let (items, errs) = program(d).parse(text).into_output_errors();
    let diags = errs
        .into_iter()
        .map(|e| {
            let span = range(*e.span());
            // Errors from look-ahead carry no token: take it from the text.
            let found = match e.found().copied().or_else(|| text.get(span.start..).and_then(|t| t.chars().next())) {
                Some(' ' | '\t') => "space".to_string(),
                Some('\n' | '\r') => "end of line".to_string(),
                Some(c) => format!("`{}`", c.escape_debug()),
                None => "end of file".to_string(),
            };
            // chumsky quotes a token as `'x'`; the hint shows it as the rules do, `x`.
            let expected: Vec<String> = e
                .expected()
                .map(|p| p.to_string())
                // `any` (inside comments) and a comment's `%` may follow anything: no help.
                .filter(|p| !["something else", "any"].contains(&p.as_str()))
                .map(|p| {
                    let bare = p.trim_matches('\'');
                    if bare.len() < p.len() { format!("`{bare}`") } else { p }
                })
                .filter(|p| p != "`%`")
                .collect();
            let hint = if expected.is_empty() {
                Some("literals are separated by `,`, a plan follows `=>`, and every rule, fact and declaration ends with `.`".to_string())
            } else {
                Some(format!("expected {}", expected.join(", ")))
            };
            let message = match e.reason() {
                chumsky::error::RichReason::Custom(m) => m.to_string(),
                _ => format!("syntax error: unexpected {found}"),
            };
            Diagnostic {
                kind: DiagKind::Syntax,
                file,
                span,
                message,
                label: format!("unexpected {found} here"),
                hint: hint.map(|h| {
                    if h.starts_with("expected") && h.contains("'.'") {
                        format!("{h} (every rule, fact and declaration ends with `.`)")
                    } else {
                        h
                    }
                }),
            }
        })
        .collect();
    (items.unwrap_or_default(), diags)
}

/// Parses a query such as `place_next_to(A, B)` or `place_next_to(o3, B)`: one atom, no
/// final dot needed, in mimesis's syntax whatever the rules' dialect. Errors are diagnostics
/// against the query text (shown as `<query>`).
pub fn parse_query(text: &str) -> Result<Atom, Diagnostics> {
    let d = Dialect::Mimesis;
    // The relation's name may start upper-case, as a Soufflé program's may: followed by `(`,
    // it cannot be a variable.
    let args = term(d)
        .separated_by(sym(d, ","))
        .collect::<Vec<_>>()
        .delimited_by(sym(d, "("), sym(d, ")"));
    let atom =
        lower(Dialect::Souffle).then(args.or_not()).map_with(|((name, name_span), args), e| Atom {
            name,
            name_span,
            args: args.unwrap_or_default(),
            span: range(e.span()),
        });
    let p = ws(d).ignore_then(atom).then_ignore(sym(d, ".").or_not()).then_ignore(end());
    let (a, errs) = p.parse(text).into_output_errors();
    if let Some(Term::Num(_, span)) =
        a.as_ref().and_then(|a| a.args.iter().find(|t| matches!(t, Term::Num(x, _) if x.is_nan())))
    {
        return Err(query_diagnostics(
            text,
            vec![Diagnostic {
                kind: DiagKind::Syntax,
                file: 0,
                span: span.clone(),
                message: "a number the engine cannot hold exactly".into(),
                label: "out of range".into(),
                hint: Some("integers are exact within ±2^53, decimals within ±1e12".into()),
            }],
        ));
    }
    match a {
        Some(a) if errs.is_empty() => Ok(a),
        _ => Err(query_diagnostics(
            text,
            errs.into_iter()
                .map(|e| Diagnostic {
                    kind: DiagKind::Syntax,
                    file: 0,
                    span: range(*e.span()),
                    message: "a query is one atom, a task or a relation, e.g. `place_next_to(A, B)` or `path(a, B)`".into(),
                    label: format!(
                        "unexpected {}",
                        e.found().map_or("end of input".to_string(), |c| format!("`{c}`"))
                    ),
                    hint: None,
                })
                .collect(),
        )),
    }
}

/// A diagnostic list against a query's own text (file 0, shown as `<query>`).
pub fn query_diagnostics(text: &str, items: Vec<Diagnostic>) -> Diagnostics {
    Diagnostics { sources: vec![SourceFile { name: "<query>".into(), text: text.into() }], items }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_issue_example() {
        let src = "% anchored predicates mean regions of the conceptual spaces in kb/\n\
            anchored red/1 in color.\nanchored sponge/1 in shape.\n\
            graspable(X) :- object(X), small(X).\nnext_to(X, Y) :- near(X, Y), X != Y.\n\
            clear(X) :- object(X), not on(_, X).\n\
            task place_next_to(Obj, Ref) :- graspable(Obj), object(Ref), Obj != Ref\n    \
            => reach(Obj), grasp(Obj), transfer_relative(Obj, Ref).\n\
            action place(O, R) => reach(O), grasp(O), transfer_relative(O, R, 0.05, -0.01, 0).\n\
            fact(o1, 3.5).\n";
        let (items, diags) = parse_file(src, 0, Dialect::Mimesis);
        assert!(diags.is_empty(), "{diags:?}");
        assert_eq!(items.len(), 8);
        match &items[4] {
            Item::Rule { body, .. } => assert!(matches!(body[1], Literal::Neg(..))),
            other => panic!("{other:?}"),
        }
        match &items[5] {
            Item::Task { plan, .. } => assert_eq!(plan.len(), 3),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn parses_aggregates_and_keeps_their_names_usable() {
        let src = "n(N) :- N = count : { p(X), not q(X) }.\n\
            s(X, S) :- r(X), S = sum W * 2 : r(X, W).\n\
            h(X, max D : { d(X, Y, D) }) :- r(X).\n\
            c(count, min) :- p(sum), max(count).\n";
        let (items, diags) = parse_file(src, 0, Dialect::Mimesis);
        assert!(diags.is_empty(), "{diags:?}");
        match &items[0] {
            Item::Rule { body, .. } => match &body[0] {
                Literal::Agg { func: AggFunc::Count, target: None, body, .. } => {
                    assert_eq!(body.len(), 2)
                }
                other => panic!("{other:?}"),
            },
            other => panic!("{other:?}"),
        }
        match &items[1] {
            // The target's `W * 2` is a step of the aggregate's body.
            Item::Rule { body, .. } => match &body[1] {
                Literal::Agg { func: AggFunc::Sum, target: Some(_), body, .. } => {
                    assert!(matches!(body[1], Literal::Arith { .. }))
                }
                other => panic!("{other:?}"),
            },
            other => panic!("{other:?}"),
        }
        assert!(
            matches!(&items[2], Item::Rule { body, .. } if matches!(body.last(), Some(Literal::Agg { func: AggFunc::Max, .. })))
        );
        assert!(matches!(&items[3], Item::Rule { head, .. } if head.args.len() == 2));
    }

    #[test]
    fn reports_a_missing_dot_and_recovers() {
        let src = "p(X) :- q(X)\nq(a).\nr(X) :- p(X).\n";
        let (items, diags) = parse_file(src, 0, Dialect::Mimesis);
        assert!(!diags.is_empty());
        assert!(!items.is_empty());
    }

    #[test]
    fn a_syntax_error_names_what_it_found_and_expects_as_the_rules_write_it() {
        let (_, diags) = parse_file("action a(X) = reach(X).\n", 0, Dialect::Mimesis);
        let d = &diags[0];
        assert_eq!(d.message, "syntax error: unexpected space");
        assert_eq!(d.hint.as_deref(), Some("expected `>`"));
        let (_, diags) = parse_file("task t(X) :- object(X) => reach(X)\n", 0, Dialect::Mimesis);
        let hint = diags[0].hint.clone().unwrap_or_default();
        assert!(hint.contains("`.`") && !hint.contains("any") && !hint.contains('%'), "{hint}");
    }
}

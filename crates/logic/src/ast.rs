//! The syntax tree of a rule file, every node with its byte span in the source.

use std::ops::Range;

/// A byte range in one source file.
pub type Span = Range<usize>;

/// A term: a variable, `_`, a symbol constant or a number.
#[derive(Debug, Clone, PartialEq)]
pub enum Term {
    /// A variable (starts with an upper-case letter or `_` followed by more).
    Var(String, Span),
    /// The anonymous variable `_`: a fresh variable at each occurrence.
    Wild(Span),
    /// A symbol constant (starts with a lower-case letter, or a quoted string).
    Sym(String, Span),
    /// A number (metres, radians or any unit the rule means).
    Num(f64, Span),
}

impl Term {
    /// The term's span.
    pub fn span(&self) -> Span {
        match self {
            Term::Var(_, s) | Term::Wild(s) | Term::Sym(_, s) | Term::Num(_, s) => s.clone(),
        }
    }

    /// The term as written: the variable's or symbol's name, `_`, or the number.
    pub fn text(&self) -> String {
        match self {
            Term::Var(n, _) | Term::Sym(n, _) => n.clone(),
            Term::Wild(_) => "_".into(),
            Term::Num(x, _) => x.to_string(),
        }
    }
}

/// An atom `name(args)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Atom {
    /// The predicate or action name.
    pub name: String,
    /// The name's span.
    pub name_span: Span,
    /// The arguments.
    pub args: Vec<Term>,
    /// The whole atom's span.
    pub span: Span,
}

/// A comparison operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CmpOp {
    /// `=` (unifies: binds an unbound variable side).
    Eq,
    /// `!=`
    Ne,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
}

impl CmpOp {
    /// The operator's text.
    pub fn text(self) -> &'static str {
        match self {
            CmpOp::Eq => "=",
            CmpOp::Ne => "!=",
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
        }
    }
}

/// An arithmetic operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArithOp {
    /// `+`
    Add,
    /// `-` (binary; unary minus is `0 - x`)
    Sub,
    /// `*`
    Mul,
    /// `/`: exact division, rounded to the nearest micro-unit (not truncating).
    Div,
    /// `%`: the remainder of the truncated quotient (the sign of the dividend).
    Rem,
}

impl ArithOp {
    /// The operator's text.
    pub fn text(self) -> &'static str {
        match self {
            ArithOp::Add => "+",
            ArithOp::Sub => "-",
            ArithOp::Mul => "*",
            ArithOp::Div => "/",
            ArithOp::Rem => "%",
        }
    }
}

/// An aggregate function (Soufflé's `count`, `sum`, `min`, `max`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AggFunc {
    /// `count : { body }`: how many distinct bindings the body has (0 when none).
    Count,
    /// `sum T : { body }`: the sum of `T` over the body's distinct bindings (0 when none).
    Sum,
    /// `min T : { body }`: the least `T` (no value when the body has no binding).
    Min,
    /// `max T : { body }`: the greatest `T` (no value when the body has no binding).
    Max,
}

impl AggFunc {
    /// The function's name as written.
    pub fn name(self) -> &'static str {
        match self {
            AggFunc::Count => "count",
            AggFunc::Sum => "sum",
            AggFunc::Min => "min",
            AggFunc::Max => "max",
        }
    }
}

/// A body literal.
#[derive(Debug, Clone, PartialEq)]
pub enum Literal {
    /// A positive atom.
    Pos(Atom),
    /// `not atom`.
    Neg(Atom, Span),
    /// `lhs op rhs`.
    Cmp(Term, CmpOp, Term, Span),
    /// `dst = a op b`: one step of an arithmetic expression, as the parser lowers it
    /// (sub-expressions get fresh variables named `#start-end`, which no rule can write).
    Arith {
        /// The result: a variable (bound here, or checked when already bound) or a constant.
        dst: Term,
        /// The operator.
        op: ArithOp,
        /// The left operand.
        a: Term,
        /// The right operand.
        b: Term,
        /// The span of the expression it computes (errors point at it).
        span: Span,
    },
    /// `dst = func target : { body }`: an aggregate over the body's bindings, grouped by the
    /// body's variables that also occur outside it (as the parser lowers an aggregate
    /// written anywhere in an expression).
    Agg {
        /// The result: a variable (bound here, or checked when already bound) or a constant.
        dst: Term,
        /// The function.
        func: AggFunc,
        /// The value aggregated (`sum`, `min`, `max`; `None` for `count`): a term of the
        /// body, or the fresh variable an expression's steps (appended to `body`) compute.
        target: Option<Term>,
        /// The aggregate's body.
        body: Vec<Literal>,
        /// The span of the whole aggregate (`count : { … }`).
        span: Span,
    },
}

impl Literal {
    /// The literal's span.
    pub fn span(&self) -> Span {
        match self {
            Literal::Pos(a) => a.span.clone(),
            Literal::Neg(_, s)
            | Literal::Cmp(_, _, _, s)
            | Literal::Arith { span: s, .. }
            | Literal::Agg { span: s, .. } => s.clone(),
        }
    }
}

/// The type of a declared relation's column (`.decl edge(x: symbol, y: number)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColType {
    /// `symbol`: any text, interned.
    Symbol,
    /// `number` (also `unsigned`, `float`): a number of the engine (see `value.rs`).
    Number,
    /// Not given (`.decl edge/2`): a facts-file field that reads as a number is a number,
    /// any other is a symbol.
    Any,
}

impl ColType {
    /// The type's name as written in a declaration (`any` for an untyped column).
    pub fn name(self) -> &'static str {
        match self {
            ColType::Symbol => "symbol",
            ColType::Number => "number",
            ColType::Any => "any",
        }
    }
}

/// The surface syntax a rule file is written in. The two differ only in their tokens; the
/// language and its meaning are the same.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Dialect {
    /// mimesis's own (`*.rules`): variables start upper-case or with `_`, lower-case names
    /// are symbols, `%` starts a comment, the remainder is `mod`.
    #[default]
    Mimesis,
    /// Soufflé's (`*.dl`): every identifier in an argument is a variable, symbols are
    /// quoted, names may start upper-case, `%` is the remainder.
    Souffle,
}

impl Dialect {
    /// The dialect of a rule file, by its name: `*.dl` is Soufflé's, anything else mimesis's.
    pub fn of_file(name: &str) -> Dialect {
        if std::path::Path::new(name).extension().is_some_and(|e| e.eq_ignore_ascii_case("dl")) {
            Dialect::Souffle
        } else {
            Dialect::Mimesis
        }
    }
}

/// Which I/O directive: `.input`, `.output` or `.printsize`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IoDir {
    /// `.input rel`: the relation's tuples are read from a facts file.
    Input,
    /// `.output rel`: the relation's tuples are written by `mimesis run`.
    Output,
    /// `.printsize rel`: `mimesis run` prints the relation's number of tuples.
    PrintSize,
}

/// One I/O parameter of a `.input`/`.output` relation as written: `key=value` (a quoted
/// value without its quotes).
#[derive(Debug, Clone, PartialEq)]
pub struct IoParam {
    /// The key, e.g. `filename`.
    pub key: String,
    /// The value, e.g. `edge.csv`.
    pub value: String,
    /// The whole `key=value`.
    pub span: Span,
}

/// One top-level item of a rule file.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `.decl name(a: symbol, b: number)` or `.decl name/2`: a relation declared with its
    /// arity (and column types), empty unless rules, facts or a facts file fill it.
    Decl {
        /// The relation's name.
        name: String,
        /// The name's span.
        name_span: Span,
        /// Each column's name (when given) and type.
        cols: Vec<(Option<String>, ColType)>,
        /// Columns whose type is not a primitive (`symbol`, `number`, `unsigned`, `float`):
        /// the column's index, the type's name and span, resolved against the `.type`
        /// declarations by the loader (refused when unknown).
        named_types: Vec<(usize, String, Span)>,
        /// The whole declaration.
        span: Span,
    },
    /// `.type Name <: Parent` or `.type Name = A | B`: a name for a primitive type (what
    /// its parents resolve to, which must agree).
    Type {
        /// The type's name.
        name: String,
        /// The name's span.
        name_span: Span,
        /// The parent types (one for a subtype or an equivalence), with their spans.
        parents: Vec<(String, Span)>,
        /// The whole declaration.
        span: Span,
    },
    /// `.input a, b`, `.output a, b` or `.printsize a, b`; a relation may carry Soufflé's
    /// I/O parameters, `.input edge(IO=file, filename="e.csv", delimiter=",")`.
    Io {
        /// Input or output.
        dir: IoDir,
        /// The relations named, with their spans and parameters.
        names: Vec<(String, Span, Vec<IoParam>)>,
        /// The whole directive.
        span: Span,
    },
    /// `anchored p/1, q/1 in DOMAIN.`
    Anchored {
        /// The declared predicates with their arity and span.
        preds: Vec<(String, usize, Span)>,
        /// The domain name.
        domain: String,
        /// The domain's span.
        domain_span: Span,
        /// The whole declaration.
        span: Span,
    },
    /// A fact `head.` or a rule `head :- body.`
    Rule {
        /// The head.
        head: Atom,
        /// The body (empty for a fact).
        body: Vec<Literal>,
        /// The whole rule.
        span: Span,
    },
    /// `task name(Vars) :- body => plan.`
    Task {
        /// The head: the task name and its variables.
        head: Atom,
        /// The precondition.
        body: Vec<Literal>,
        /// The plan: primitive or composite actions.
        plan: Vec<Atom>,
        /// The whole task.
        span: Span,
    },
    /// `when body => task(args).`: a trigger, firing the task for each binding of the body.
    Trigger {
        /// The condition.
        body: Vec<Literal>,
        /// The task called when it holds; arguments are body variables or constants.
        call: Atom,
        /// Further calls after the first: refused by the loader (a trigger calls one task).
        more: Vec<Atom>,
        /// The whole trigger.
        span: Span,
    },
    /// `action name(Params) => steps.`: a composite action.
    Action {
        /// The head: the action name and its parameters.
        head: Atom,
        /// The steps it expands into.
        steps: Vec<Atom>,
        /// The whole definition.
        span: Span,
    },
}

impl Item {
    /// The item's span.
    pub fn span(&self) -> Span {
        match self {
            Item::Anchored { span, .. }
            | Item::Decl { span, .. }
            | Item::Io { span, .. }
            | Item::Type { span, .. }
            | Item::Rule { span, .. }
            | Item::Task { span, .. }
            | Item::Trigger { span, .. }
            | Item::Action { span, .. } => span.clone(),
        }
    }
}

//! The compiled form of a rule program: predicates, literals and rules as the engines run them,
//! tasks with their expanded plans, composite actions and triggers. Built by the loader
//! (`load.rs`), read by everything after it; the fields are the crate's own.

use std::ops::Range;

use super::ast::{AggFunc, ArithOp, Atom, CmpOp, ColType, Span};
use super::builtin::Builtin;
use super::value::{Val, MAX_ARITY};

/// The conceptual domain an anchored predicate lives in (`anchored p/1 in DOMAIN.`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AnchorDomain {
    /// The Perceptual Space's shape domain (objects).
    Shape,
    /// The Perceptual Space's colour domain (objects).
    Color,
    /// The Action Space (simple motions).
    Action,
}

impl AnchorDomain {
    /// The domain's name as written in rules, kb and JSON.
    pub fn name(self) -> &'static str {
        match self {
            AnchorDomain::Shape => "shape",
            AnchorDomain::Color => "color",
            AnchorDomain::Action => "action",
        }
    }

    /// The domain of this name, if any.
    pub(crate) fn parse(s: &str) -> Option<AnchorDomain> {
        match s {
            "shape" => Some(AnchorDomain::Shape),
            "color" => Some(AnchorDomain::Color),
            "action" => Some(AnchorDomain::Action),
            _ => None,
        }
    }
}

/// What a predicate is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PredKind {
    /// One of the engine's built-ins.
    Builtin(Builtin),
    /// Anchored in a conceptual domain: holds where the concept's region does.
    Anchored(AnchorDomain),
    /// Defined by the user's rules and facts.
    Derived,
}

/// A predicate of the program.
#[derive(Debug, Clone)]
pub struct Pred {
    /// Its name.
    pub(crate) name: String,
    /// Its arity.
    pub(crate) arity: usize,
    /// What it is.
    pub(crate) kind: PredKind,
    /// Its stratum (derived predicates; 0 for the others, which are input to every stratum).
    pub(crate) stratum: usize,
    /// Where it is first declared or defined: file index and span.
    pub(crate) defined_at: Option<(usize, Span)>,
    /// The column types of a `.decl` (`None`: not declared).
    pub(crate) cols: Option<Vec<ColType>>,
    /// Where its `.input` directive is (its tuples come from a facts file), if any.
    pub(crate) input: Option<(usize, Span)>,
    /// Whether an `.output` directive names it (`mimesis run` writes it).
    pub(crate) output: bool,
    /// Whether a `.printsize` directive names it (`mimesis run` prints its size).
    pub(crate) printsize: bool,
    /// The `.input` directive's file parameters.
    pub(crate) input_file: FileIo,
    /// The `.output` directive's file parameters.
    pub(crate) output_file: FileIo,
}

/// Where and how a relation's facts file is read or written, from Soufflé's I/O parameters
/// (`filename`, `delimiter`, `headers`); all unset: `NAME.facts`, tab-separated, no header.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FileIo {
    /// The file, relative to the facts (or output) directory.
    pub filename: Option<String>,
    /// The field separator (default a tab).
    pub delimiter: Option<char>,
    /// Whether the file's first line names the columns (skipped when read, written out).
    pub headers: bool,
    /// `IO=stdout` (outputs only): printed on standard output, not written to a file.
    pub stdout: bool,
}

impl FileIo {
    /// Whether any parameter was given.
    pub fn is_set(&self) -> bool {
        *self != FileIo::default()
    }
}

impl Pred {
    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its number of arguments.
    pub fn arity(&self) -> usize {
        self.arity
    }

    /// What it is: built-in, anchored (in which domain) or derived.
    pub fn kind(&self) -> PredKind {
        self.kind
    }

    /// The declared column types (`None` when no `.decl` declares it).
    pub fn columns(&self) -> Option<&[ColType]> {
        self.cols.as_deref()
    }

    /// Whether `.input` names it: its tuples are read from `NAME.facts` or `NAME.csv`.
    pub fn is_input(&self) -> bool {
        self.input.is_some()
    }

    /// Whether `.output` names it: `mimesis run` writes its tuples to `NAME.facts`.
    pub fn is_output(&self) -> bool {
        self.output
    }
}

/// An argument of a compiled literal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Arg {
    /// Variable number `n` of the rule.
    Var(u8),
    /// A constant.
    Const(Val),
    /// `_` in a negated literal: any value.
    Any,
}

/// How a literal is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LitKind {
    /// A positive literal on facts complete before this stratum (lower strata, anchored,
    /// materialised built-ins): an index join.
    Base,
    /// A positive literal on a predicate of the same stratum (recursion): a join inside crepe.
    Rec,
    /// A dense built-in (left_of, distance, …) computed from poses when reached.
    Lazy(Builtin),
    /// `not p(…)` on complete facts.
    Neg,
    /// `not b(…)` on a dense built-in.
    NegLazy(Builtin),
    /// A comparison; `=` binds an unbound side.
    Cmp(CmpOp),
    /// `args[0] = args[1] op args[2]` on numbers: binds `args[0]` when unbound, checks it
    /// otherwise; `pred` is the index of its site in [`crate::Program`]'s arithmetic sites
    /// (where a division by zero or an overflow is reported).
    Arith(ArithOp),
    /// `args[0] = func … : { … }`: binds (or checks) `args[0]` to the aggregate's value once
    /// its group keys are bound; `pred` is the index of the aggregate in
    /// [`crate::Program`]'s aggregates ([`Aggregate`]).
    Agg(AggFunc),
}

/// A body literal, compiled: Copy, so crepe can hold it as data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CLit {
    /// How it is evaluated.
    pub(crate) kind: LitKind,
    /// The predicate id (0 for comparisons).
    pub(crate) pred: u32,
    /// Number of arguments used.
    pub(crate) arity: u8,
    /// The arguments (comparisons: `args[0] op args[1]`).
    pub(crate) args: [Arg; MAX_ARITY],
    /// Bit i set: argument i is bound (constant or bound variable) when this literal is reached
    /// in the planned order — the lookup shape of its index.
    pub(crate) mask: u16,
    /// Position of the literal in the source body.
    pub(crate) src: u8,
}

/// An aggregate of a rule's body, compiled: its body shares the rule's variable numbering.
#[derive(Debug, Clone)]
pub struct Aggregate {
    /// The function.
    pub(crate) func: AggFunc,
    /// The value aggregated (`sum`, `min`, `max`), bound by the body; `None` for `count`.
    pub(crate) target: Option<Arg>,
    /// The group keys: the body's variables that also occur outside the aggregate, bound
    /// before it is evaluated (each distinct key gives its own value).
    pub(crate) keys: Vec<u8>,
    /// The body in source order.
    pub(crate) src_lits: Vec<CLit>,
    /// The body in the planned join order (the keys bound from the start).
    pub(crate) lits: Vec<CLit>,
    /// The number of variables of the rule it is in.
    pub(crate) nvars: usize,
    /// The aggregate's source text, e.g. `count : { in_zone(X, bin) }`.
    pub(crate) text: String,
    /// The index of its site in [`crate::Program`]'s arithmetic sites (its file and span,
    /// where an overflow of `sum` is reported).
    pub(crate) site: u32,
}

/// A rule (or fact, or task precondition, or trigger condition), compiled.
#[derive(Debug, Clone)]
pub struct CRule {
    /// Index in the program's rules.
    pub(crate) id: u32,
    /// The head predicate (tasks: `u32::MAX`).
    pub(crate) head_pred: u32,
    /// The head arguments (variables or constants).
    pub(crate) head: [Arg; MAX_ARITY],
    /// Head arity.
    pub(crate) head_arity: usize,
    /// Body literals in the planned join order.
    pub(crate) lits: Vec<CLit>,
    /// Body literals in source order (for explanations, independent of the plan).
    pub(crate) src_lits: Vec<CLit>,
    /// Variable names, by number (`_` occurrences get names `_1`, `_2`, …).
    pub(crate) var_names: Vec<String>,
    /// Source text of each body literal, in source order.
    pub(crate) lit_text: Vec<String>,
    /// Span of each body literal, in source order.
    pub(crate) lit_spans: Vec<Span>,
    /// The stratum the rule runs in.
    pub(crate) stratum: usize,
    /// Where it is.
    pub(crate) file: usize,
    /// Its span.
    pub(crate) span: Span,
    /// Whether it runs on the wide path. A rule: its head or a literal (its aggregates'
    /// included) has more than [`crate::value::NARROW_ARITY`] arguments, or it has more than
    /// [`crate::value::NARROW_VARS`] variables. A task precondition or trigger condition: it
    /// has more than [`crate::value::NARROW_VARS`] variables (it is solved on the wide binding;
    /// a literal of any arity is looked up on either).
    pub(crate) wide: bool,
}

impl CLit {
    /// The lookup shape with every argument bound.
    #[inline]
    pub(crate) fn full_mask(&self) -> u16 {
        ((1u32 << self.arity) - 1) as u16
    }

    /// Whether its predicate is wide (more than [`crate::value::NARROW_ARITY`] arguments).
    #[inline]
    pub(crate) fn is_wide(&self) -> bool {
        self.arity as usize > crate::value::NARROW_ARITY
    }
}

/// An argument of a plan step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanArg {
    /// A variable of the task rule.
    Var(u8),
    /// A constant.
    Const(Val),
}

/// A primitive step of a plan, composites already expanded.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanStep {
    /// The primitive action.
    pub(crate) action: &'static str,
    /// Its arguments.
    pub(crate) args: Vec<PlanArg>,
    /// The composite actions it came from, outermost first (empty for a written primitive).
    pub(crate) via: Vec<String>,
}

/// A call of another task in a task's plan (a composite task), expanded inline.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskCall {
    /// The called task.
    pub(crate) task: String,
    /// The call's arguments: variables of the calling task's rule, or constants.
    pub(crate) args: Vec<PlanArg>,
    /// The primitive steps of the calling task's plan the call expanded into.
    pub(crate) steps: Range<usize>,
}

/// A task: a precondition rule and a plan.
#[derive(Debug, Clone)]
pub struct Task {
    /// The task's name.
    pub(crate) name: String,
    /// The precondition; head arguments are the task's variables.
    pub(crate) rule: CRule,
    /// The task's variable names (head order).
    pub(crate) params: Vec<String>,
    /// The plan in primitive actions (called tasks and composite actions expanded).
    pub(crate) plan: Vec<PlanStep>,
    /// The tasks the plan calls directly, in plan order, with the steps each expanded into
    /// (empty for a task whose plan holds only actions).
    pub(crate) calls: Vec<TaskCall>,
}

impl Task {
    /// The task's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its parameters' names, in head order.
    pub fn params(&self) -> &[String] {
        &self.params
    }

    /// The precondition, compiled (what [`crate::Model::solve`] runs).
    pub fn rule(&self) -> &CRule {
        &self.rule
    }

    /// The precondition's literals as written, in source order (e.g. `red(X)`).
    pub fn precondition(&self) -> &[String] {
        &self.rule.lit_text
    }

    /// The byte spans of [`Task::precondition`]'s literals in their file, in the same order.
    pub fn precondition_spans(&self) -> &[std::ops::Range<usize>] {
        &self.rule.lit_spans
    }

    /// Where the task is defined: the index of its file in [`crate::Program::sources`] and
    /// the byte span of the whole task item.
    pub fn defined_at(&self) -> (usize, std::ops::Range<usize>) {
        (self.rule.file, self.rule.span.clone())
    }
}

/// A composite action: parameters and steps (other composites or primitives).
#[derive(Debug, Clone)]
pub struct Composite {
    /// Parameter names.
    pub(crate) params: Vec<String>,
    /// The steps as written.
    pub(crate) steps: Vec<Atom>,
    /// File and span.
    pub(crate) at: (usize, Span),
}

/// A trigger of the program (`when body => task(args).`), compiled.
#[derive(Debug, Clone)]
pub struct Trigger {
    /// Its index in the program's triggers (file order, then source order).
    pub(crate) index: usize,
    /// The task it calls.
    pub(crate) task: String,
    /// The call's arguments: variables of [`Trigger::rule`] or constants.
    pub(crate) args: Vec<PlanArg>,
    /// The condition, as a rule whose head holds the call's distinct variables.
    pub(crate) rule: CRule,
    /// The trigger's source text, e.g. `when red(X), in_zone(X, inbox) => sort_red(X).`
    pub(crate) text: String,
    /// The file it is in (index into the program's sources).
    pub(crate) file: usize,
    /// Its span in that file.
    pub(crate) span: Span,
    /// The predicates its condition rests on, transitively.
    pub(crate) deps: Vec<u32>,
}

impl Trigger {
    /// Its index in [`crate::Program::triggers`].
    pub fn index(&self) -> usize {
        self.index
    }

    /// The task it calls.
    pub fn task(&self) -> &str {
        &self.task
    }

    /// Its source text, e.g. `when red(X), in_zone(X, inbox) => sort_red(X).`
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The condition, compiled.
    pub fn rule(&self) -> &CRule {
        &self.rule
    }
}

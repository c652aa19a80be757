//! Diagnostics in the style of rustc (file:line:col, the source line, a caret, a hint),
//! rendered through ariadne.

use std::fmt;
use std::ops::Range;
use std::sync::Arc;

use ariadne::{Config, IndexType, Label, Report, ReportKind, Source};

/// One source file: its name (as shown in diagnostics) and text.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// The path as given, e.g. `rules/library.rules`.
    pub name: Arc<str>,
    /// The whole text.
    pub text: Arc<str>,
}

impl SourceFile {
    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..floor_char_boundary(&self.text, offset)];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map(|l| l.chars().count()).unwrap_or(0) + 1;
        (line, col)
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// What a diagnostic is about (stable, for tests and tools).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiagKind {
    /// The text does not follow the grammar.
    Syntax,
    /// A predicate nobody defines.
    UnknownPredicate,
    /// A predicate used with another number of arguments than it has.
    Arity,
    /// A variable not bound by a positive literal.
    UnsafeVariable,
    /// Negation through recursion.
    Unstratifiable,
    /// An anchored predicate whose concept the knowledge base lacks, or a bad domain.
    Anchoring,
    /// A plan step that is not an action, or a bad composite action.
    Plan,
    /// Over the engine's caps (arity, variables per rule).
    Caps,
    /// Two definitions that clash (e.g. a task defined twice).
    Duplicate,
    /// A trigger that can never fire (a comparison false whatever the scene).
    Unsatisfiable,
}

/// One diagnostic: a message, the text it points at and a hint.
#[derive(Debug, Clone)]
pub struct Diagnostic {
    /// What kind of problem.
    pub kind: DiagKind,
    /// Index of the file in [`Diagnostics::sources`].
    pub file: usize,
    /// Byte span in that file.
    pub span: Range<usize>,
    /// The headline, e.g. "unknown predicate `redd`".
    pub message: String,
    /// The label at the caret.
    pub label: String,
    /// A hint, e.g. "did you mean `red`?".
    pub hint: Option<String>,
}

/// Diagnostics with the sources they point into; `Display` renders them all.
#[derive(Debug, Clone, Default)]
pub struct Diagnostics {
    /// The files.
    pub sources: Vec<SourceFile>,
    /// The diagnostics, in file and position order.
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// `file:line:col` of a diagnostic.
    pub fn location(&self, d: &Diagnostic) -> String {
        match self.sources.get(d.file) {
            Some(src) => {
                let (l, c) = src.line_col(d.span.start);
                format!("{}:{l}:{c}", src.name)
            }
            None => "<unknown>".to_string(),
        }
    }

    /// Renders one diagnostic: `error: …` headline, `--> file:line:col`, source line, caret,
    /// hint.
    pub fn render(&self, d: &Diagnostic) -> String {
        let Some(src) = self.sources.get(d.file) else {
            return format!("error: {}\n", d.message);
        };
        let name: &str = &src.name;
        let len = src.text.len();
        let start = floor_char_boundary(&src.text, d.span.start.min(len));
        let end = floor_char_boundary(&src.text, d.span.end.clamp(start, len));
        let mut out = Vec::new();
        let mut report = Report::build(ReportKind::Error, (name, start..end))
            .with_config(Config::default().with_color(false).with_index_type(IndexType::Byte))
            .with_message(format!("{} [{}]", d.message, self.location(d)))
            .with_label(Label::new((name, start..end)).with_message(&d.label));
        if let Some(h) = &d.hint {
            report = report.with_help(h);
        }
        let rendered = report
            .finish()
            .write((name, Source::from(src.text.as_ref())), &mut out)
            .map(|_| String::from_utf8_lossy(&out).into_owned());
        match rendered {
            Ok(s) => s,
            Err(_) => format!("error: {} [{}]\n", d.message, self.location(d)),
        }
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for d in &self.items {
            write!(f, "{}", self.render(d))?;
        }
        let n = self.items.len();
        let what = match self.sources.as_slice() {
            [only] if &*only.name == "<query>" => "the query",
            _ => "the rules",
        };
        write!(f, "{n} error{} in {what}", if n == 1 { "" } else { "s" })
    }
}

/// Diagnostics are the error of loading rules or parsing a query.
impl std::error::Error for Diagnostics {}

/// Edit distance, for did-you-mean hints.
pub fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The closest name to `name` among `candidates`, if close enough to be a likely typo.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (levenshtein(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min()
        .map(|(_, c)| c.to_string())
}

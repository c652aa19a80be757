//! The engine's diagnostics as JSON, for the editor: the same message, label, hint and span
//! as the command line prints (`rendered` is the CLI's text), with the span as byte offsets
//! and as 1-based line and column (in characters) at both ends.

use mimesis_logic::{DiagKind, Diagnostics, LoadError};
use serde_json::{json, Value};

/// A stable name for a diagnostic's kind.
pub fn kind_name(k: DiagKind) -> &'static str {
    match k {
        DiagKind::Syntax => "syntax",
        DiagKind::UnknownPredicate => "unknown_predicate",
        DiagKind::Arity => "arity",
        DiagKind::UnsafeVariable => "unsafe_variable",
        DiagKind::Unstratifiable => "unstratifiable",
        DiagKind::Anchoring => "anchoring",
        DiagKind::Plan => "plan",
        DiagKind::Caps => "caps",
        DiagKind::Duplicate => "duplicate",
        DiagKind::Unsatisfiable => "unsatisfiable",
    }
}

/// Every diagnostic as `{"file", "kind", "message", "label", "hint", "start", "end", "line",
/// "column", "end_line", "end_column", "rendered"}`.
pub fn to_json(d: &Diagnostics) -> Value {
    let items: Vec<Value> = d
        .items
        .iter()
        .map(|it| {
            let src = d.sources.get(it.file);
            let (line, column) = src.map(|s| s.line_col(it.span.start)).unwrap_or((0, 0));
            let (end_line, end_column) = src.map(|s| s.line_col(it.span.end)).unwrap_or((0, 0));
            json!({
                "file": src.map(|s| s.name.to_string()),
                "kind": kind_name(it.kind),
                "message": it.message,
                "label": it.label,
                "hint": it.hint,
                "start": it.span.start,
                "end": it.span.end,
                "line": line,
                "column": column,
                "end_line": end_line,
                "end_column": end_column,
                "rendered": d.render(it),
            })
        })
        .collect();
    Value::Array(items)
}

/// A load error as diagnostics JSON: the rule diagnostics, or one item without a span for a
/// file that cannot be read.
pub fn load_error_json(e: &LoadError) -> Value {
    match e {
        LoadError::Rules(d) => to_json(d),
        other => json!([{"file": null, "kind": "io", "message": other.to_string(), "label": "",
                         "hint": null, "start": 0, "end": 0, "line": 0, "column": 0,
                         "end_line": 0, "end_column": 0, "rendered": other.to_string()}]),
    }
}

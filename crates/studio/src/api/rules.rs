//! Rule files: list, read, check as one types, save (`/api/rules`, `/api/check`,
//! `/api/tasks`). A file is checked the way every command loads it — together with all the
//! other rule files and learned tasks — so the diagnostics are the CLI's, and it is saved
//! (atomically) only when no diagnostic points into it and it breaks no other file.

use std::collections::HashSet;
use std::path::PathBuf;
use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::Json;
use mimesis_logic::load::rule_files;
use mimesis_logic::{Diagnostics, LoadError, Program};
use serde::Deserialize;
use serde_json::{json, Value};

use super::{blocking, parse};
use crate::diagnostics::{load_error_json, to_json};
use crate::paths::{inside, parse_rule_name, Root};
use crate::{ApiError, Studio};

/// Largest rule file accepted: 256 KiB.
pub const MAX_RULES: usize = 256 << 10;

/// A rule file named by the API: its name and its path on disk.
struct RuleFile {
    name: String,
    path: PathBuf,
}

fn resolve(st: &Studio, name: &str) -> Result<RuleFile, ApiError> {
    let (root, base) = parse_rule_name(name).map_err(ApiError::bad)?;
    let path = match root {
        Root::Rules => inside(st.rules_dir(), st.rules_dir(), &base, name),
        Root::KbTasks => inside(st.kb_dir(), &st.kb_dir().join("tasks"), &base, name),
    }
    .map_err(ApiError::bad)?;
    Ok(RuleFile { name: name.to_string(), path })
}

/// Every rule file the server loads, as (API name, path).
fn files(st: &Studio) -> Result<Vec<(String, PathBuf)>, ApiError> {
    let io = |e: LoadError| ApiError::internal(e);
    let mut out: Vec<(String, PathBuf)> = Vec::new();
    for p in rule_files(st.rules_dir()).map_err(io)? {
        out.push((p.file_name().unwrap_or_default().to_string_lossy().into_owned(), p));
    }
    for p in rule_files(&st.kb_dir().join("tasks")).map_err(io)? {
        out.push((format!("tasks/{}", p.file_name().unwrap_or_default().to_string_lossy()), p));
    }
    Ok(out)
}

/// `GET /api/rules`: `{"version":1, "files":[{"name", "path", "learned"}]}`.
pub async fn list(State(st): State<Arc<Studio>>) -> Result<Json<Value>, ApiError> {
    let files = files(&st)?;
    let v: Vec<Value> = files
        .iter()
        .map(|(n, p)| json!({"name": n, "path": p.display().to_string(), "learned": n.starts_with("tasks/")}))
        .collect();
    Ok(Json(json!({"version": 1, "files": v})))
}

/// `GET /api/rules/FILE`: `{"version":1, "file", "path", "text"}`.
pub async fn read(
    State(st): State<Arc<Studio>>,
    Path(name): Path<String>,
) -> Result<Json<Value>, ApiError> {
    let f = resolve(&st, &name)?;
    let text = std::fs::read_to_string(&f.path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => ApiError::not_found(format!("no rule file {name}")),
        _ => ApiError::bad(format!("{}: {e}", f.path.display())),
    })?;
    Ok(Json(
        json!({"version": 1, "file": f.name, "path": f.path.display().to_string(), "text": text}),
    ))
}

/// A body carrying a rule text.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextBody {
    /// The whole file's text.
    pub text: String,
}

/// A body of `POST /api/check`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckBody {
    /// The file's API name (`NAME.rules`, `NAME.dl` or `tasks/NAME.rules`); it need not exist yet.
    pub file: String,
    /// The text to check in its place.
    pub text: String,
}

/// The outcome of checking a text in place of a file.
struct Checked {
    /// Diagnostics of the whole program with the text in place (empty: it loads).
    diagnostics: Value,
    /// Whether it may be saved: nothing points into it and nothing new elsewhere.
    saveable: bool,
    /// Concepts the text's anchored declarations name that the kb lacks (a warning: the
    /// tasks resting on them are refused when asked).
    warnings: Value,
}

fn sources(
    st: &Studio,
    replace: &RuleFile,
    text: Option<&str>,
) -> Result<Vec<(String, String)>, ApiError> {
    let mut srcs = Vec::new();
    let mut seen = false;
    for (_, p) in files(st)? {
        let t = if p == replace.path {
            seen = true;
            match text {
                Some(t) => t.to_string(),
                None => continue,
            }
        } else {
            std::fs::read_to_string(&p)
                .map_err(|e| ApiError::internal(format!("{}: {e}", p.display())))?
        };
        srcs.push((p.display().to_string(), t));
    }
    if let (false, Some(t)) = (seen, text) {
        srcs.push((replace.path.display().to_string(), t.to_string()));
    }
    Ok(srcs)
}

fn keys(d: &Diagnostics) -> HashSet<(String, usize, usize, String)> {
    d.items
        .iter()
        .map(|i| {
            let f = d.sources.get(i.file).map(|s| s.name.to_string()).unwrap_or_default();
            (f, i.span.start, i.span.end, i.message.clone())
        })
        .collect()
}

fn check(st: &Studio, f: &RuleFile, text: &str) -> Result<Checked, ApiError> {
    if text.len() > MAX_RULES {
        return Err(ApiError::bad(format!("text: {} bytes, at most {MAX_RULES}", text.len())));
    }
    let name = f.path.display().to_string();
    match Program::from_sources(&sources(st, f, Some(text))?) {
        Ok(prog) => {
            let snap = st.snapshot();
            let warnings = match snap.concepts() {
                Ok(c) => match prog.check_concepts(c, None) {
                    Ok(()) => json!([]),
                    Err(d) => {
                        let mine = Diagnostics {
                            sources: d.sources.clone(),
                            items: d
                                .items
                                .iter()
                                .filter(|i| d.sources.get(i.file).is_some_and(|s| *s.name == *name))
                                .cloned()
                                .collect(),
                        };
                        to_json(&mine)
                    }
                },
                Err(_) => json!([]),
            };
            Ok(Checked { diagnostics: json!([]), saveable: true, warnings })
        }
        Err(after) => {
            let before = match Program::from_sources(&sources(st, f, None)?) {
                Ok(_) => HashSet::new(),
                Err(d) => keys(&d),
            };
            let saveable = keys(&after).iter().all(|k| k.0 != name && before.contains(k));
            Ok(Checked { diagnostics: to_json(&after), saveable, warnings: json!([]) })
        }
    }
}

/// `POST /api/check` `{"file", "text"}`: the diagnostics the text would have in place of the
/// file, without saving: `{"version":1, "file", "loads", "saveable", "diagnostics", "warnings"}`.
pub async fn check_text(
    State(st): State<Arc<Studio>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let b: CheckBody = parse(body)?;
    blocking(move || {
        let f = resolve(&st, &b.file)?;
        let c = check(&st, &f, &b.text)?;
        let loads = c.diagnostics.as_array().is_some_and(|a| a.is_empty());
        Ok(Json(json!({"version": 1, "file": f.name, "loads": loads, "saveable": c.saveable,
                       "diagnostics": c.diagnostics, "warnings": c.warnings})))
    })
    .await
}

/// `PUT /api/rules/FILE` `{"text"}`: checks, then saves atomically when the file loads
/// (`{"version":1, "file", "saved": true, "diagnostics", "warnings"}`), or answers 422 with
/// the diagnostics and writes nothing.
pub async fn save(
    State(st): State<Arc<Studio>>,
    Path(name): Path<String>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let b: TextBody = parse(body)?;
    blocking(move || {
        let f = resolve(&st, &name)?;
        let _w = st.write_lock.lock().unwrap_or_else(|e| e.into_inner());
        let learned = name.starts_with("tasks/");
        // Learned tasks are the kb's: written under its lock, as learners write them.
        let _kb = if learned {
            Some(mimesis_core::kb::lock(st.kb_dir()).map_err(ApiError::internal)?)
        } else {
            None
        };
        let c = check(&st, &f, &b.text)?;
        if !c.saveable {
            return Err(ApiError {
                status: StatusCode::UNPROCESSABLE_ENTITY,
                reason: format!("{name} does not load; nothing was written"),
                diagnostics: Some(c.diagnostics),
            });
        }
        if let Some(d) = f.path.parent() {
            std::fs::create_dir_all(d)
                .map_err(|e| ApiError::internal(format!("{}: {e}", d.display())))?;
        }
        mimesis_core::kb::write_atomic(&f.path, b.text.as_bytes())
            .map_err(|e| ApiError::internal(format!("cannot write {}: {e}", f.path.display())))?;
        Ok(Json(json!({"version": 1, "file": f.name, "saved": true,
                       "diagnostics": c.diagnostics, "warnings": c.warnings})))
    })
    .await
}

/// The rules' diagnostics as a 422 refusal.
pub fn not_loading(e: &LoadError) -> ApiError {
    ApiError {
        status: StatusCode::UNPROCESSABLE_ENTITY,
        reason: format!("the rules do not load\n{e}"),
        diagnostics: Some(load_error_json(e)),
    }
}

/// `GET /api/tasks`: every task of the rules and learned tasks:
/// `{"version":1, "tasks":[{"name", "params", "file", "path", "line", "learned", "source",
/// "literals":[{"text", "start", "end"}]}]}` (offsets in bytes of the file's text).
pub async fn tasks(State(st): State<Arc<Studio>>) -> Result<Json<Value>, ApiError> {
    blocking(move || {
        let snap = st.snapshot();
        let prog = snap.program.as_ref().map_err(not_loading)?;
        let names: Vec<(String, PathBuf)> = files(&st)?;
        let tasks: Vec<Value> = prog
            .tasks()
            .iter()
            .map(|t| {
                let (file, span) = t.defined_at();
                let src = prog.sources().get(file);
                let path = src.map(|s| s.name.to_string()).unwrap_or_default();
                let api = names
                    .iter()
                    .find(|(_, p)| p.display().to_string() == path)
                    .map(|(n, _)| n.clone());
                let line = src.map(|s| s.line_col(span.start).0).unwrap_or(0);
                let source = src.and_then(|s| s.text.get(span.clone())).unwrap_or("");
                let literals: Vec<Value> = t
                    .precondition()
                    .iter()
                    .zip(t.precondition_spans())
                    .map(|(text, sp)| {
                        // The span as parsed may run over the whitespace after the literal.
                        let end = src
                            .and_then(|s| s.text.get(sp.clone()))
                            .map(|t| sp.start + t.trim_end().len())
                            .unwrap_or(sp.end);
                        json!({"text": text, "start": sp.start, "end": end})
                    })
                    .collect();
                json!({"name": t.name(), "params": t.params(), "file": api, "path": path,
                       "line": line, "start": span.start, "end": span.end,
                       "learned": api.as_deref().is_some_and(|n| n.starts_with("tasks/")),
                       "source": source, "literals": literals})
            })
            .collect();
        Ok(Json(json!({"version": 1, "tasks": tasks})))
    })
    .await
}

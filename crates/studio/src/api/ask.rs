//! Asking and inspecting: `/api/scene` (a scene to draw), `/api/query` (can the task be done
//! here? which tuples of a relation hold?), `/api/ground` (what a symbol means), `/api/imitate` (do it on the simulated arm).
//! Each answers the document of the matching command's `--json`.

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::State;
use axum::Json;
use mimesis_logic::query::QueryError;
use mimesis_logic::{Answered, AskError, GroundError, Want};
use serde::Deserialize;
use serde_json::{json, Value};

use super::rules::not_loading;
use super::{blocking, parse};
use crate::scene::{self, SceneRequest};
use crate::{ApiError, Studio};

/// `POST /api/scene`: a scene from one of its sources ([`SceneRequest`]) with what the page
/// draws of it ([`scene::SceneView::to_json`]).
pub async fn scene(
    State(st): State<Arc<Studio>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let req: SceneRequest = parse(body)?;
    blocking(move || {
        let snap = st.snapshot();
        let k = snap.knowledge.as_ref().ok().and_then(|k| k.as_ref());
        Ok(Json(scene::load(req, k)?.to_json()))
    })
    .await
}

/// A body of `POST /api/query`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QueryBody {
    /// The query, e.g. `place_next_to(A, B)`.
    pub query: String,
    /// The scene (or observation) JSON.
    pub scene: Value,
    /// Only the N best bindings.
    #[serde(default)]
    pub limit: Option<usize>,
    /// Only whether it can be done (stops at the first binding).
    #[serde(default)]
    pub exists: bool,
}

/// Answers a query, of a task or a relation, as `mimesis query --json` does.
pub fn answer(st: &Studio, b: &QueryBody) -> Result<Value, ApiError> {
    if b.query.len() > 4096 {
        return Err(ApiError::bad("query: longer than 4096 bytes"));
    }
    let snap = st.snapshot();
    let prog = snap.program.as_ref().map_err(not_loading)?;
    let concepts = snap.concepts().map_err(ApiError::internal)?;
    let sit = scene::situation(&b.scene, "scene")?;
    let want = match (b.exists, b.limit) {
        (true, _) => Want::Exists,
        (_, Some(n)) => Want::Limit(n),
        _ => Want::All,
    };
    let a = mimesis_logic::ask_any(prog, &sit, concepts, &b.query, want).map_err(|e| match e {
        AskError::Model(e) => ApiError::bad(format!("scene: {e}")),
        AskError::Query(QueryError::Syntax(d)) => {
            ApiError::bad(d.to_string()).with_diagnostics(crate::diagnostics::to_json(&d))
        }
        AskError::MissingConcepts { task, relation, diagnostics } => {
            let d = crate::diagnostics::to_json(&diagnostics);
            ApiError::bad(AskError::MissingConcepts { task, relation, diagnostics })
                .with_diagnostics(d)
        }
        other => ApiError::bad(other),
    })?;
    match a {
        Answered::Task(a) => serde_json::to_value(&a).map_err(ApiError::internal),
        Answered::Relation(r) => Ok(r.to_value()),
    }
}

/// `POST /api/query` `{"query", "scene", "limit"?, "exists"?}`: the query JSON of the CLI.
pub async fn query(
    State(st): State<Arc<Studio>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let b: QueryBody = parse(body)?;
    blocking(move || answer(&st, &b).map(Json)).await
}

/// A body of `POST /api/ground`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundBody {
    /// The symbol: a concept of the kb.
    pub symbol: String,
    /// A scene (or observation) JSON: the objects it holds for, and every object's point.
    #[serde(default)]
    pub scene: Option<Value>,
}

/// Grounds a symbol as `mimesis ground --json` does.
pub fn ground(st: &Studio, b: &GroundBody) -> Result<Value, ApiError> {
    let snap = st.snapshot();
    let k = match &snap.knowledge {
        Ok(Some(k)) => k,
        Ok(None) => {
            return Err(ApiError::bad(format!(
                "{} has no concepts (KB/concepts): build them with `mimesis kb build`",
                st.kb_dir().display()
            )))
        }
        Err(e) => return Err(ApiError::internal(e)),
    };
    let sit = b.scene.as_ref().map(|s| scene::situation(s, "scene")).transpose()?;
    let r = mimesis_logic::ground(k, &b.symbol, sit.as_ref()).map_err(|e| match e {
        GroundError::Unknown { symbol, known } => ApiError::bad(format!(
            "no concept {symbol:?} in {}; known: {}",
            st.kb_dir().display(),
            known.join(", ")
        )),
        e => ApiError::bad(e),
    })?;
    Ok(r.to_json())
}

/// `POST /api/ground` `{"symbol", "scene"?}`: the ground JSON of the CLI.
pub async fn ground_symbol(
    State(st): State<Arc<Studio>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let b: GroundBody = parse(body)?;
    blocking(move || ground(&st, &b).map(Json)).await
}

/// A body of `POST /api/imitate`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImitateBody {
    /// The task's name.
    pub task: String,
    /// The scene JSON.
    pub scene: Value,
}

/// `POST /api/imitate` `{"task", "scene"}`: runs imitation on the simulated arm as `mimesis
/// imitate --json --no-prompt` does (in a working directory removed afterwards): the imitate
/// JSON, with `stills` (the execution's frames as PNG data URLs) added.
pub async fn imitate(
    State(st): State<Arc<Studio>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let b: ImitateBody = parse(body)?;
    blocking(move || {
        let snap = st.snapshot();
        snap.program.as_ref().map_err(not_loading)?;
        let sit = scene::situation(&b.scene, "scene")?;
        let im = mimesis_imitation::Imitator::load(st.rules_dir(), st.kb_dir())
            .map_err(ApiError::bad)?;
        im.task_params(&b.task).map_err(ApiError::bad)?;
        let dir = tempfile::Builder::new()
            .prefix("mimesis-studio-")
            .tempdir()
            .map_err(|e| ApiError::internal(format!("cannot make a working directory: {e}")))?;
        let run = mimesis_world::sim::imitate_in_sim(
            &im,
            &b.task,
            &sit.scene,
            dir.path(),
            cfg!(feature = "vision"),
        )
        .map_err(ApiError::bad)?;
        let mut doc = serde_json::to_value(&run.outcome).map_err(ApiError::internal)?;
        let stills: Vec<String> = run
            .files
            .stills
            .iter()
            .filter_map(|p| std::fs::read(p).ok())
            .map(|b| {
                use base64::Engine;
                format!(
                    "data:image/png;base64,{}",
                    base64::engine::general_purpose::STANDARD.encode(b)
                )
            })
            .collect();
        // The run's files are gone with its directory: paths would mislead.
        for k in ["trajectory", "video"] {
            if let Some(v) = doc.get_mut(k) {
                *v = Value::Null;
            }
        }
        doc["stills"] = json!(stills);
        Ok(Json(doc))
    })
    .await
}

/// A body of `POST /api/proof`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProofBody {
    /// A ground literal, e.g. `graspable(o1)` or `near(o1, o2)`.
    pub literal: String,
    /// The scene (or observation) JSON.
    pub scene: Value,
}

/// Splits `name(a, b)` into its name and arguments (quotes around an argument dropped).
pub fn split_literal(text: &str) -> Result<(String, Vec<String>), ApiError> {
    let bad =
        || ApiError::bad(format!("literal: {text:?} is not a ground literal like graspable(o1)"));
    let t = text.trim();
    let (name, rest) = match t.split_once('(') {
        Some((n, r)) => (n.trim(), r.strip_suffix(')').ok_or_else(bad)?),
        None => (t, ""),
    };
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(bad());
    }
    let args: Vec<String> = if rest.trim().is_empty() {
        Vec::new()
    } else {
        rest.split(',').map(|a| a.trim().trim_matches('\'').to_string()).collect()
    };
    if args
        .iter()
        .any(|a| a.is_empty() || a.starts_with(|c: char| c.is_ascii_uppercase() || c == '_'))
    {
        return Err(bad());
    }
    Ok((name.to_string(), args))
}

/// `POST /api/proof` `{"literal", "scene"}`: how a fact holds in the scene, rule by rule down
/// to the anchored facts and built-ins: `{"version":1, "literal", "holds", "proof"}`
/// ([`mimesis_logic::Proof`], null when it does not hold).
pub async fn proof(
    State(st): State<Arc<Studio>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let b: ProofBody = parse(body)?;
    blocking(move || {
        let (name, args) = split_literal(&b.literal)?;
        let snap = st.snapshot();
        let prog = snap.program.as_ref().map_err(not_loading)?;
        if prog.pred_id(&name).is_none() {
            return Err(ApiError::bad(format!("literal: no predicate `{name}` in the rules")));
        }
        let concepts = snap.concepts().map_err(ApiError::internal)?;
        let sit = scene::situation(&b.scene, "scene")?;
        let model = mimesis_logic::Model::build(prog, &sit, concepts)
            .map_err(|e| ApiError::bad(format!("scene: {e}")))?;
        let p = model.proof(&name, &args);
        Ok(Json(json!({"version": 1, "literal": b.literal, "holds": p.is_some(), "proof": p})))
    })
    .await
}

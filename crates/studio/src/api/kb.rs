//! The knowledge base: its concepts and learned tasks (`GET /api/kb`), forgetting a task
//! (`DELETE /api/kb/tasks/NAME`), learning one from a demonstration (`POST /api/kb/learn`, a
//! job whose progress `GET /api/jobs/ID` reports).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::Json;
use mimesis_concepts::{ACTION, COLOR, SHAPE};
use mimesis_imitation::TaskStore;
use serde::Deserialize;
use serde_json::{json, Value};

use super::{blocking, parse};
use crate::paths::plain_name;
use crate::{ApiError, Studio};

/// `GET /api/kb`: `{"version":1, "concepts":{"color":[…], "shape":[…], "action":[…]},
/// "tasks":[learned task names]}`.
pub async fn list(State(st): State<Arc<Studio>>) -> Result<Json<Value>, ApiError> {
    blocking(move || {
        let snap = st.snapshot();
        let mut concepts = serde_json::Map::new();
        if let Ok(Some(k)) = &snap.knowledge {
            for d in [COLOR, SHAPE, ACTION] {
                concepts.insert(d.into(), json!(k.names(d).unwrap_or_default()));
            }
        }
        let tasks = TaskStore::new(st.kb_dir()).list().map_err(ApiError::internal)?;
        Ok(Json(json!({"version": 1, "concepts": concepts, "tasks": tasks,
                       "error": snap.knowledge.as_ref().err()})))
    })
    .await
}

/// `DELETE /api/kb/tasks/NAME`: forgets a learned task, as `mimesis kb forget` does:
/// `{"version":1, "forgot": NAME}`; 404 when the kb has no such task.
pub async fn forget(
    State(st): State<Arc<Studio>>,
    Path(name): Path<String>,
) -> Result<Json<Value>, ApiError> {
    if !plain_name(&name) {
        return Err(ApiError::bad(format!("bad task name {name:?}")));
    }
    blocking(move || {
        let _w = st.write_lock.lock().unwrap_or_else(|e| e.into_inner());
        // `forget` takes the kb's lock itself (a second hold from this process would wait on
        // the first).
        TaskStore::new(st.kb_dir()).forget(&name).map_err(|e| match e {
            mimesis_imitation::TaskError::Unknown { .. } => ApiError::not_found(e),
            e => ApiError::bad(e),
        })?;
        Ok(Json(json!({"version": 1, "forgot": name})))
    })
    .await
}

/// One learning job's state.
#[derive(Debug, Clone)]
enum JobState {
    Running,
    Done(Value),
    Failed { status: u16, reason: String },
}

/// The learning jobs started since the server started, by id.
#[derive(Debug, Default)]
pub struct Jobs {
    next: Mutex<u64>,
    jobs: Mutex<HashMap<u64, (Instant, &'static str, JobState)>>,
}

/// A body of `POST /api/kb/learn`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnBody {
    /// The task's name (a plain identifier the rules do not define).
    pub name: String,
    /// The demonstration video's bytes, base64.
    pub video: String,
    /// Its extension (`avi`, `mp4`, `mkv`, `mov`); default `avi`.
    #[serde(default)]
    pub ext: Option<String>,
    /// The camera's calibration document.
    pub calibration: Value,
}

/// `POST /api/kb/learn`: checks the request, then learns in the background as `mimesis learn
/// --json` does; answers 202 `{"version":1, "job": ID}`.
pub async fn learn(
    State(st): State<Arc<Studio>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<(StatusCode, Json<Value>), ApiError> {
    let b: LearnBody = parse(body)?;
    mimesis_imitation::task::check_name(&b.name).map_err(ApiError::bad)?;
    let ext = b.ext.clone().unwrap_or_else(|| "avi".into());
    if !["avi", "mp4", "mkv", "mov"].contains(&ext.as_str()) {
        return Err(ApiError::bad(format!("ext: {ext:?} is not avi, mp4, mkv or mov")));
    }
    let video = crate::scene::decode_b64(&b.video, "video")?;
    let calib = crate::scene::calibration(b.calibration)?;
    // A name the rules give a meaning would be defined twice once learned.
    let files = mimesis_logic::load::rule_files(st.rules_dir()).map_err(ApiError::internal)?;
    let rules = mimesis_logic::Program::load_files(&files)
        .map_err(|e| ApiError::bad(format!("cannot load the rules\n{e}")))?;
    if let Some(u) = rules.name_use(&b.name) {
        return Err(ApiError::bad(format!(
            "task name `{}` is already {u}; learn it under another name",
            b.name
        )));
    }
    let id = {
        let mut n = st.jobs.next.lock().unwrap_or_else(|e| e.into_inner());
        *n += 1;
        *n
    };
    st.jobs
        .jobs
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(id, (Instant::now(), "observing the demonstration", JobState::Running));
    let st2 = st.clone();
    tokio::task::spawn_blocking(move || {
        let result = run_learn(&st2, &b.name, &ext, &video, &calib);
        let state = match result {
            Ok(v) => JobState::Done(v),
            Err(e) => JobState::Failed { status: e.status.as_u16(), reason: e.reason },
        };
        if let Some(j) = st2.jobs.jobs.lock().unwrap_or_else(|e| e.into_inner()).get_mut(&id) {
            j.1 = "finished";
            j.2 = state;
        }
    });
    Ok((StatusCode::ACCEPTED, Json(json!({"version": 1, "job": id}))))
}

#[cfg(feature = "vision")]
fn run_learn(
    st: &Studio,
    name: &str,
    ext: &str,
    video: &[u8],
    calib: &mimesis_core::scene::Calibration,
) -> Result<Value, ApiError> {
    let dir = tempfile::Builder::new()
        .prefix("mimesis-studio-")
        .tempdir()
        .map_err(|e| ApiError::internal(format!("cannot make a working directory: {e}")))?;
    let io = |e: std::io::Error| ApiError::internal(format!("working directory: {e}"));
    std::fs::write(dir.path().join(format!("demo.{ext}")), video).map_err(io)?;
    std::fs::write(
        dir.path().join("calibration.json"),
        serde_json::to_string(calib).unwrap_or_default(),
    )
    .map_err(io)?;
    let learned = mimesis_imitation::observe::learn_demo_with(dir.path(), name, st.kb_dir(), false)
        .map_err(ApiError::bad)?;
    Ok(learned.to_json())
}

#[cfg(not(feature = "vision"))]
fn run_learn(
    _: &Studio,
    _: &str,
    _: &str,
    _: &[u8],
    _: &mimesis_core::scene::Calibration,
) -> Result<Value, ApiError> {
    Err(ApiError::bad("observing a demonstration needs the `vision` feature (OpenCV)"))
}

/// `GET /api/jobs/ID`: `{"version":1, "job", "state": "running"|"done"|"failed", "stage",
/// "elapsed" (s), "result" (the learn JSON) | "error"}`.
pub async fn job(
    State(st): State<Arc<Studio>>,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    let id: u64 = id.parse().map_err(|_| ApiError::bad(format!("bad job id {id:?}")))?;
    let jobs = st.jobs.jobs.lock().unwrap_or_else(|e| e.into_inner());
    let (start, stage, state) =
        jobs.get(&id).ok_or_else(|| ApiError::not_found(format!("no job {id}")))?;
    let elapsed = start.elapsed().as_secs_f64();
    Ok(Json(match state {
        JobState::Running => {
            json!({"version": 1, "job": id, "state": "running", "stage": stage, "elapsed": elapsed})
        }
        JobState::Done(v) => {
            json!({"version": 1, "job": id, "state": "done", "stage": stage, "result": v})
        }
        JobState::Failed { status, reason } => json!({"version": 1, "job": id, "state": "failed",
            "stage": stage, "status": status, "error": reason}),
    }))
}

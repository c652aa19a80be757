//! The studio's errors: [`StudioError`] when the server cannot start, [`ApiError`] for a
//! request it refuses (rendered as `{"version": 1, "error": REASON}` with its HTTP status).

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum StudioError {
    /// A directory given is missing or not a directory.
    #[error("{}: {reason}", path.display())]
    Dir {
        /// The directory.
        path: std::path::PathBuf,
        /// Why it cannot be served.
        reason: String,
    },
    /// The address could not be bound.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address asked for.
        addr: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The runtime or the server failed.
    #[error("server: {0}")]
    Io(#[from] std::io::Error),
}

/// A refused request: its HTTP status, the reason, and diagnostics when rules are at fault.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    /// 400 bad request, 404 unknown, 413 too large, 422 rules that do not load, 500 a fault
    /// of the server's own files (the kb).
    pub status: StatusCode,
    /// The reason, for people.
    pub reason: String,
    /// The diagnostics JSON ([`crate::diagnostics`]), when rules are at fault.
    pub diagnostics: Option<serde_json::Value>,
}

impl ApiError {
    /// A bad request (400).
    pub fn bad(reason: impl std::fmt::Display) -> Self {
        ApiError { status: StatusCode::BAD_REQUEST, reason: reason.to_string(), diagnostics: None }
    }
    /// Something that does not exist (404).
    pub fn not_found(reason: impl std::fmt::Display) -> Self {
        ApiError { status: StatusCode::NOT_FOUND, reason: reason.to_string(), diagnostics: None }
    }
    /// A fault of the server's side (500): a file of the kb it cannot read or write.
    pub fn internal(reason: impl std::fmt::Display) -> Self {
        ApiError {
            status: StatusCode::INTERNAL_SERVER_ERROR,
            reason: reason.to_string(),
            diagnostics: None,
        }
    }
    /// Adds the diagnostics that explain it.
    pub fn with_diagnostics(mut self, d: serde_json::Value) -> Self {
        self.diagnostics = Some(d);
        self
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut doc = serde_json::json!({"version": 1, "error": self.reason});
        if let (Some(d), Some(o)) = (self.diagnostics, doc.as_object_mut()) {
            o.insert("diagnostics".into(), d);
        }
        (self.status, axum::Json(doc)).into_response()
    }
}

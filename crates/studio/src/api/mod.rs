//! The JSON API (docs/formats.md, "Studio"): every answer is the document the command line
//! prints with `--json`; a refused request is `{"version": 1, "error": REASON}` with status
//! 400 (bad request), 404 (no such file or task), 413 (too large) or 422 (rules that do not
//! load, with their `diagnostics`), and writes nothing.

pub mod ask;
pub mod kb;
pub mod rules;

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use serde::de::DeserializeOwned;

use crate::ApiError;

/// Largest JSON body of most requests: 2 MiB (a rule file, a scene of hundreds of objects).
pub const MAX_JSON: usize = 2 << 20;
/// Largest upload (an image or a demonstration video, base64): 64 MiB.
pub const MAX_UPLOAD: usize = 64 << 20;

/// Reads a request body as `T`: a body too large or unreadable, not JSON, or not of `T`'s
/// shape is a bad request naming the field at fault.
pub fn parse<T: DeserializeOwned>(body: Result<Bytes, BytesRejection>) -> Result<T, ApiError> {
    let bytes = body.map_err(|r| ApiError {
        status: r.status(),
        reason: format!("request body: {}", r.body_text()),
        diagnostics: None,
    })?;
    serde_json::from_slice(&bytes).map_err(|e| ApiError::bad(format!("request body: {e}")))
}

/// Runs blocking work (loading, deriving, rendering) off the server's reactor threads.
pub async fn blocking<T: Send + 'static>(
    f: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(f)
        .await
        .map_err(|e| ApiError::internal(format!("the request's work failed: {e}")))?
}

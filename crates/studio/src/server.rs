//! The router and the listener: which path goes to which handler, the request size limits,
//! and starting the server (blocking for the CLI, on a background thread for tests).

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::sync::Arc;

use axum::extract::DefaultBodyLimit;
use axum::routing::{delete, get, post};
use axum::Router;

use crate::api::{ask, kb, rules, MAX_JSON, MAX_UPLOAD};
use crate::{page, ApiError, Studio, StudioError};

/// Where the server serves from and listens.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// The rules directory (`--rules`).
    pub rules: PathBuf,
    /// The knowledge base (`--kb`).
    pub kb: PathBuf,
    /// The address to listen on (127.0.0.1 unless told otherwise).
    pub bind: IpAddr,
    /// The port (0: any free port).
    pub port: u16,
}

impl ServeConfig {
    /// Serving `rules` and `kb` on 127.0.0.1:`port`.
    pub fn local(rules: impl Into<PathBuf>, kb: impl Into<PathBuf>, port: u16) -> Self {
        ServeConfig {
            rules: rules.into(),
            kb: kb.into(),
            bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
            port,
        }
    }
}

/// The studio's routes over a shared state.
pub fn router(st: Arc<Studio>) -> Router {
    let uploads = Router::new()
        .route("/api/scene", post(ask::scene))
        .route("/api/kb/learn", post(kb::learn))
        .layer(DefaultBodyLimit::max(MAX_UPLOAD));
    let api = Router::new()
        .route("/api/tasks", get(rules::tasks))
        .route("/api/rules", get(rules::list))
        .route("/api/rules/{*file}", get(rules::read).put(rules::save))
        .route("/api/check", post(rules::check_text))
        .route("/api/query", post(ask::query))
        .route("/api/ground", post(ask::ground_symbol))
        .route("/api/proof", post(ask::proof))
        .route("/api/imitate", post(ask::imitate))
        .route("/api/kb", get(kb::list))
        .route("/api/kb/tasks/{name}", delete(kb::forget))
        .route("/api/jobs/{id}", get(kb::job))
        .layer(DefaultBodyLimit::max(MAX_JSON));
    Router::new()
        .route("/", get(page::index))
        .route("/studio.js", get(page::script))
        .route("/studio.css", get(page::style))
        .merge(uploads)
        .merge(api)
        .fallback(|| async { ApiError::not_found("no such page or endpoint") })
        .with_state(st)
}

fn runtime() -> Result<tokio::runtime::Runtime, StudioError> {
    Ok(tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_io().build()?)
}

fn bind(
    rt: &tokio::runtime::Runtime,
    c: &ServeConfig,
) -> Result<(tokio::net::TcpListener, SocketAddr), StudioError> {
    let addr = SocketAddr::new(c.bind, c.port);
    let l = rt
        .block_on(tokio::net::TcpListener::bind(addr))
        .map_err(|source| StudioError::Bind { addr: addr.to_string(), source })?;
    let local = l.local_addr()?;
    Ok((l, local))
}

/// Serves until the process ends; `ready` is told the address listened on (with port 0, the
/// port chosen) once it listens.
pub fn serve(c: ServeConfig, ready: impl FnOnce(SocketAddr)) -> Result<(), StudioError> {
    let st = Arc::new(Studio::new(&c.rules, &c.kb)?);
    let rt = runtime()?;
    let (l, addr) = bind(&rt, &c)?;
    ready(addr);
    rt.block_on(async move { axum::serve(l, router(st)).await })?;
    Ok(())
}

/// A server running on a background thread (for tests and tools).
#[derive(Debug)]
pub struct Running {
    /// The address it listens on.
    pub addr: SocketAddr,
}

/// Starts a server on a background thread and returns once it listens.
pub fn spawn(c: ServeConfig) -> Result<Running, StudioError> {
    let st = Arc::new(Studio::new(&c.rules, &c.kb)?);
    let rt = runtime()?;
    let (l, addr) = bind(&rt, &c)?;
    std::thread::spawn(move || {
        // The thread ends with the process: a test binary's server stops with it.
        let _ = rt.block_on(async move { axum::serve(l, router(st)).await });
    });
    Ok(Running { addr })
}

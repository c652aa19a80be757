//! # mimesis studio
//!
//! A local web server for the three things a user does with mimesis: write task rules (with
//! the engine's diagnostics as they type), ask whether a task can be done in a scene (ranked
//! bindings with plans, or the explanation), and inspect how each symbol is grounded (its
//! region in the conceptual space, the object's point, its pixels). One page, embedded in the
//! binary and working offline, and a JSON API mirroring the command line with the documents of
//! `docs/formats.md` (its "Studio" section lists the endpoints).
//!
//! The server keeps the rules and the knowledge base loaded and re-reads them when one of
//! their files changes (a modification-time check per request). It reads and writes only
//! under its `--rules` and `--kb` directories, by names it checks ([`paths`]), limits request
//! sizes, and runs no shell command.

pub mod api;
pub mod diagnostics;
pub mod error;
mod page;
pub mod paths;
pub mod scene;
pub mod server;
pub mod state;

pub use error::{ApiError, StudioError};
pub use server::{router, serve, spawn, Running, ServeConfig};
pub use state::Studio;

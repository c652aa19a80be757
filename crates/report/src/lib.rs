//! Figures (plotters, embedded font): values over the table ([`draw_table_map`]); and the HTML
//! report.
//!
//! Figures use the DejaVu Sans font compiled into the binary, so no system fonts or fontconfig
//! are needed; call [`register_font`] before drawing text (the figure helpers do).

mod html;
mod table_map;

pub use html::{escape, Block, Figure, Report, Section};
pub use table_map::{draw_table_map, TableMap};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the embedded font as plotters' `sans-serif` (idempotent, thread-safe).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is valid TTF data shipped with the crate, so registration cannot fail.
        let _ =
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT);
    });
}

/// A plotting error as text (plotters' error types are generic over the backend).
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {message}")]
pub struct PlotError {
    /// The figure file.
    pub path: std::path::PathBuf,
    /// What the backend said.
    pub message: String,
}

impl PlotError {
    /// Wraps any displayable drawing error for the figure at `path`.
    pub fn new(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        PlotError { path: path.to_path_buf(), message: e.to_string() }
    }
}

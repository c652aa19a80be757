//! An object's footprint, the region its superellipse covers on the table: whether a piece
//! seen in part lies within it (then it is that object where the footprint lies). Pure Rust,
//! on the table frame (metres).

use mimesis_core::geom::Superellipse;

/// How far outside a footprint an edge point of a piece may lie and still be inside it,
/// metres: the segmentation's pixel (≈ 1 mm at the world's camera) and the fits' error.
pub const FOOTPRINT_MARGIN: f64 = 0.003;
/// The share of a piece's edge points that must lie within a footprint for the piece to be
/// part of that object where it lay.
pub const FOOTPRINT_SHARE: f64 = 0.8;

/// Whether the piece whose edge is `edge` lies within the footprint `s` (grown by
/// [`FOOTPRINT_MARGIN`]): at least [`FOOTPRINT_SHARE`] of its points.
pub fn lies_within(edge: &[[f64; 2]], s: &Superellipse) -> bool {
    if edge.is_empty() {
        return false;
    }
    let inside = edge.iter().filter(|p| s.radial_distance(p[0], p[1]) <= FOOTPRINT_MARGIN).count();
    inside as f64 >= FOOTPRINT_SHARE * edge.len() as f64
}

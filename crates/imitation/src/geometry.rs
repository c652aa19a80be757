//! Pure geometry of placements: an object's pose in another's frame and back (table frame,
//! metres, radians). Both observation (where a demonstrated object went relative to what) and
//! imitation (where it goes in a new scene) speak in these offsets.

use mimesis_core::geom::wrap_angle;
use mimesis_core::scene::SceneObject;

/// The offset of `obj` in the frame of `reference`: `(dx, dy, dθ)` — along the reference's
/// major and minor axes (metres) and the orientation relative to its own (radians).
pub fn relative_offset(obj: &SceneObject, reference: &SceneObject) -> [f64; 3] {
    let r = reference.superellipse();
    let (dx, dy) = r.to_local(obj.pose.x, obj.pose.y);
    [dx, dy, wrap_angle(obj.pose.theta - reference.pose.theta)]
}

/// The table pose `(x, y, θ)` (metres, radians) an offset relative to `reference` stands for:
/// the inverse of [`relative_offset`].
pub fn resolve_offset(reference: &SceneObject, offset: [f64; 3]) -> (f64, f64, f64) {
    let (x, y) = reference.superellipse().to_frame(offset[0], offset[1]);
    (x, y, wrap_angle(reference.pose.theta + offset[2]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape};

    fn obj(id: &str, x: f64, y: f64, theta: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a: 0.05, b: 0.025, m: 6.0 },
            pose: Pose { x, y, theta },
            color: Hsv { h: 55.0, s: 0.9, v: 0.9 },
        }
    }

    #[test]
    fn an_offset_resolves_back_to_the_pose_it_was_read_from() {
        let r = obj("r", 0.8, 0.4, 0.5);
        let o = obj("o", 0.78, 0.47, 0.6);
        let (x, y, t) = resolve_offset(&r, relative_offset(&o, &r));
        assert!((x - 0.78).abs() < 1e-12 && (y - 0.47).abs() < 1e-12 && (t - 0.6).abs() < 1e-12);
    }
}

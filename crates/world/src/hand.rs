//! The teacher's hand and forearm as polygons in the table plane (metres, table frame).
//!
//! The hand is a right hand lying palm down: a rounded palm, four fingers pointing along the
//! hand's direction θ, the thumb on the hand's left (the side at θ + 90°), a short bare wrist,
//! then a sleeved forearm running back to the teacher's shoulder beyond the far edge
//! (y = 0.8). The renderer projects these polygons; the teacher uses them to keep the hand off
//! the objects when it rests.

use mimesis_core::geom::Superellipse;
use mimesis_core::scene::Hsv;

/// A hand pose: palm centre and the direction from the palm to the fingers.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HandPose {
    /// Palm centre, metres, table frame.
    pub x: f64,
    /// Palm centre, metres, table frame.
    pub y: f64,
    /// Direction palm → fingers, radians from +x towards +y.
    pub theta: f64,
}

/// How a teacher's hand looks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandLook {
    /// Skin colour (hue 5–25°, saturation 0.3–0.6, value 0.45–0.95 after lighting).
    pub skin: Hsv,
    /// Sleeve colour (≈ 220°, 0.35, 0.30).
    pub sleeve: Hsv,
    /// Size factor of the hand (1 = a palm 9 cm long and 8.4 cm wide).
    pub scale: f64,
    /// The teacher's shoulder in the table plane, metres (beyond the far edge, y > 0.8): the
    /// forearm points from the wrist towards it.
    pub shoulder: [f64; 2],
}

impl Default for HandLook {
    fn default() -> Self {
        HandLook {
            skin: Hsv { h: 15.0, s: 0.45, v: 0.75 },
            sleeve: Hsv { h: 220.0, s: 0.35, v: 0.30 },
            scale: 1.0,
            shoulder: [0.6, 1.25],
        }
    }
}

/// Which part of the arm a polygon is (the renderer colours by part).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Sleeved forearm.
    Sleeve,
    /// Bare skin between sleeve and palm.
    Wrist,
    /// The palm (seen from above: the back of the hand).
    Palm,
    /// A finger or the thumb.
    Finger,
}

/// A polygon of the hand, table frame, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct HandPolygon {
    /// The part.
    pub part: Part,
    /// Vertices, counter-clockwise or not (filled either way).
    pub points: Vec<[f64; 2]>,
}

/// Half-length of the palm along θ at scale 1, metres.
pub const PALM_HALF_LENGTH: f64 = 0.045;
/// Half-width of the palm at scale 1, metres.
pub const PALM_HALF_WIDTH: f64 = 0.042;

/// Distance from the palm centre to the centre of a grasped object along θ, metres, given the
/// object's radius along θ (`r_along`, metres): the object sits ahead of the palm with only its
/// near 1.5 cm under the fingertips (a pinch grasp from above that leaves most of it in view).
pub fn grasp_offset(look: &HandLook, r_along: f64) -> f64 {
    look.scale * 0.111 + r_along
}

fn rot(theta: f64) -> impl Fn(f64, f64) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    move |u, v| [c * u - s * v, s * u + c * v]
}

/// A capsule (stadium) from `a` to `b` (table frame) of half-width `r`, as a polygon.
pub fn capsule(a: [f64; 2], b: [f64; 2], r: f64) -> Vec<[f64; 2]> {
    let ang = (b[1] - a[1]).atan2(b[0] - a[0]);
    let mut pts = Vec::with_capacity(26);
    for i in 0..=12 {
        let t = ang - std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / 12.0;
        pts.push([b[0] + r * t.cos(), b[1] + r * t.sin()]);
    }
    for i in 0..=12 {
        let t = ang + std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / 12.0;
        pts.push([a[0] + r * t.cos(), a[1] + r * t.sin()]);
    }
    pts
}

/// The hand's polygons, in drawing order (sleeve first, fingers last).
pub fn hand_polygons(pose: &HandPose, look: &HandLook) -> Vec<HandPolygon> {
    let k = look.scale;
    let r = rot(pose.theta);
    let at = |u: f64, v: f64| {
        let d = r(u * k, v * k);
        [pose.x + d[0], pose.y + d[1]]
    };
    let mut out = Vec::new();
    // Wrist at the back of the palm; the forearm runs from it towards the shoulder.
    let wrist = at(-PALM_HALF_LENGTH - 0.005, 0.0);
    let to_sh = [look.shoulder[0] - wrist[0], look.shoulder[1] - wrist[1]];
    let len = to_sh[0].hypot(to_sh[1]).max(1e-6);
    let back = [to_sh[0] / len, to_sh[1] / len];
    let side = [-back[1], back[0]];
    let p = |d: f64, w: f64| {
        [wrist[0] + back[0] * d + side[0] * w, wrist[1] + back[1] * d + side[1] * w]
    };
    let cuff = 0.035 * k;
    // Bare wrist (a tapered quad under the palm's back edge and the cuff).
    out.push(HandPolygon {
        part: Part::Wrist,
        points: vec![
            p(-0.01, 0.031 * k),
            p(cuff + 0.005, 0.033 * k),
            p(cuff + 0.005, -0.033 * k),
            p(-0.01, -0.031 * k),
        ],
    });
    // Sleeve: widening from the cuff to the elbow and beyond (well past the table edge).
    let far = len + 0.25;
    out.push(HandPolygon {
        part: Part::Sleeve,
        points: vec![
            p(cuff, 0.041 * k),
            p(0.30, 0.050 * k),
            p(far, 0.065 * k),
            p(far, -0.065 * k),
            p(0.30, -0.050 * k),
            p(cuff, -0.041 * k),
        ],
    });
    // Palm: a rounded rectangle.
    let palm = Superellipse {
        a: PALM_HALF_LENGTH * k,
        b: PALM_HALF_WIDTH * k,
        m: 3.5,
        x: pose.x,
        y: pose.y,
        theta: pose.theta,
    };
    out.push(HandPolygon { part: Part::Palm, points: palm.outline(48) });
    // Fingers: index (thumb side, +v) to little finger (−v).
    let fingers: [(f64, f64, f64, f64); 4] = [
        (0.029, 0.072, 0.0095, 0.10),
        (0.010, 0.080, 0.0100, 0.03),
        (-0.010, 0.076, 0.0097, -0.03),
        (-0.029, 0.060, 0.0088, -0.10),
    ];
    for (v, l, w, spread) in fingers {
        let base = at(PALM_HALF_LENGTH - 0.008, v);
        let tip = at(PALM_HALF_LENGTH - 0.008 + l * spread.cos(), v + l * spread.sin());
        out.push(HandPolygon { part: Part::Finger, points: capsule(base, tip, w * k) });
    }
    // Thumb: from the palm's side near the wrist, angled forwards and out.
    let tb = at(-0.012, PALM_HALF_WIDTH - 0.006);
    let tt = at(0.030, PALM_HALF_WIDTH + 0.040);
    out.push(HandPolygon { part: Part::Finger, points: capsule(tb, tt, 0.0115 * k) });
    out
}

/// The hand's footprint without the sleeve, as one oriented box `(centre, half-lengths, θ)`:
/// palm, fingers and thumb lie inside it.
pub fn hand_box(pose: &HandPose, look: &HandLook) -> Superellipse {
    let k = look.scale;
    let (s, c) = pose.theta.sin_cos();
    let fwd = 0.5 * (PALM_HALF_LENGTH + 0.08) * k - 0.5 * PALM_HALF_LENGTH * k;
    Superellipse {
        a: 0.5 * (2.0 * PALM_HALF_LENGTH + 0.08) * k + 0.005,
        b: (PALM_HALF_WIDTH + 0.055) * k,
        m: 20.0,
        x: pose.x + fwd * c,
        y: pose.y + fwd * s,
        theta: pose.theta,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_sit_around_the_pose_and_sleeve_reaches_the_teacher() {
        let look = HandLook::default();
        let pose = HandPose { x: 0.5, y: 0.4, theta: -std::f64::consts::FRAC_PI_2 };
        let polys = hand_polygons(&pose, &look);
        let sleeve = polys.iter().find(|p| p.part == Part::Sleeve).unwrap();
        assert!(sleeve.points.iter().any(|p| p[1] > 0.8), "sleeve must come from beyond y = 0.8");
        let b = hand_box(&pose, &look);
        for poly in polys.iter().filter(|p| matches!(p.part, Part::Palm | Part::Finger)) {
            for q in &poly.points {
                assert!(b.contains(q[0], q[1]), "{q:?} outside the hand box");
            }
        }
        // Fingers point along θ (towards −y here): the lowest finger point is well below the palm.
        let min_y = polys.iter().flat_map(|p| p.points.iter()).map(|q| q[1]).fold(1.0, f64::min);
        assert!(min_y < 0.4 - 0.1, "{min_y}");
    }
}

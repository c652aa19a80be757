//! The tracker's model of the demonstrator's hand, and the hand pose from the moments of the
//! skin blob in the table plane. Pure Rust.
//!
//! The skin blob (palm, fingers, thumb; the sleeve is not skin) has its centroid ahead of the
//! palm centre — the fingers pull it forwards, the thumb sideways — and, because of the thumb,
//! its principal axis is turned slightly from the palm → fingers direction. Both offsets are
//! fixed in the hand's own frame and scale with the hand's size, so a model of the hand's
//! proportions turns the blob's moments into the palm centre and the hand direction: the
//! model's moments are measured once (by rasterising it), the hand's size comes from the
//! blob's area. The proportions are those of the rendering contract's hand (docs/world.md):
//! a rounded palm 9 cm long and 8.4 cm wide, four fingers ahead of it, the thumb on the
//! hand's left (the side at θ + 90°), a bare wrist behind it before the sleeve.

use std::sync::OnceLock;

use super::moments::PolygonMoments;
use mimesis_core::geom::point_segment_distance;

/// The hand's proportions at scale 1, metres, in the hand frame (origin at the palm centre,
/// u along palm → fingers, v to the thumb's side).
#[derive(Debug, Clone, PartialEq)]
pub struct HandModel {
    /// Palm half-length along u.
    pub palm_half_length: f64,
    /// Palm half-width along v.
    pub palm_half_width: f64,
    /// Palm superellipse exponent.
    pub palm_m: f64,
    /// Fingers: (v of the base, length, half-width, spread angle in radians).
    pub fingers: Vec<(f64, f64, f64, f64)>,
    /// Thumb: base (u, v), tip (u, v), half-width.
    pub thumb: ([f64; 2], [f64; 2], f64),
}

impl HandModel {
    /// The contract's hand.
    pub fn standard() -> HandModel {
        HandModel {
            palm_half_length: 0.045,
            palm_half_width: 0.042,
            palm_m: 3.5,
            fingers: vec![
                (0.029, 0.072, 0.0095, 0.10),
                (0.010, 0.080, 0.0100, 0.03),
                (-0.010, 0.076, 0.0097, -0.03),
                (-0.029, 0.060, 0.0088, -0.10),
            ],
            thumb: ([-0.012, 0.036], [0.030, 0.082], 0.0115),
        }
    }

    /// The window on the palm whose skin centroid locates it: `[u_min, u_max, |v|_max]`,
    /// hand frame, scale 1. It stops short of the palm's back (beyond it the bare wrist shows,
    /// its extent set by the forearm's angle) and of its front (where the finger bases, drawn
    /// with rims, overlap), and spans the palm's full width (its sides cut symmetrically).
    pub fn palm_window(&self) -> [f64; 3] {
        [-0.75 * self.palm_half_length, 0.6 * self.palm_half_length, self.palm_half_width]
    }

    /// Whether a hand-frame point (scale 1) is skin: palm, a finger or the thumb.
    pub fn contains(&self, u: f64, v: f64) -> bool {
        let palm = (u / self.palm_half_length).abs().powf(self.palm_m)
            + (v / self.palm_half_width).abs().powf(self.palm_m)
            <= 1.0;
        if palm {
            return true;
        }
        let base_u = self.palm_half_length - 0.008;
        for &(fv, l, w, spread) in &self.fingers {
            let a = [base_u, fv];
            let b = [base_u + l * spread.cos(), fv + l * spread.sin()];
            if point_segment_distance([u, v], a, b) <= w {
                return true;
            }
        }
        point_segment_distance([u, v], self.thumb.0, self.thumb.1) <= self.thumb.2
    }

    /// The model's blob moments, measured once by rasterising it on a 0.25 mm grid.
    pub fn template(&self) -> HandTemplate {
        let step = 0.00025;
        let (u0, u1, v0, v1) = (-0.05, 0.13, -0.05, 0.10);
        let (mut s, mut su, mut sv, mut suu, mut suv, mut svv) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut bs, mut bu, mut bv) = (0.0, 0.0, 0.0);
        let nu = ((u1 - u0) / step) as usize;
        let nv = ((v1 - v0) / step) as usize;
        for i in 0..nu {
            let u = u0 + (i as f64 + 0.5) * step;
            for j in 0..nv {
                let v = v0 + (j as f64 + 0.5) * step;
                if self.contains(u, v) {
                    s += 1.0;
                    su += u;
                    sv += v;
                    suu += u * u;
                    suv += u * v;
                    svv += v * v;
                    let w = self.palm_window();
                    if u >= w[0] && u <= w[1] && v.abs() <= w[2] {
                        bs += 1.0;
                        bu += u;
                        bv += v;
                    }
                }
            }
        }
        let (cu, cv) = (su / s, sv / s);
        let m = PolygonMoments {
            area: s * step * step,
            cx: cu,
            cy: cv,
            mu20: suu / s - cu * cu,
            mu11: suv / s - cu * cv,
            mu02: svv / s - cv * cv,
        };
        HandTemplate {
            area: m.area,
            offset: [cu, cv],
            axis_bias: m.orientation(),
            back: self.palm_half_length,
            palm_box: self.palm_window(),
            box_offset: [bu / bs, bv / bs],
        }
    }
}

/// The model's blob at scale 1, as the pose estimate needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandTemplate {
    /// Skin area, m².
    pub area: f64,
    /// Blob centroid in the hand frame, metres: how far the centroid lies ahead of (u) and to
    /// the thumb's side of (v) the palm centre.
    pub offset: [f64; 2],
    /// Angle of the blob's principal axis in the hand frame, radians (the thumb's pull).
    pub axis_bias: f64,
    /// Distance from the palm centre back to the wrist, metres: skin behind it is the bare
    /// wrist, not part of the blob the template describes.
    pub back: f64,
    /// The palm window `[u_min, u_max, |v|_max]`, metres (see [`HandModel::palm_window`]).
    pub palm_box: [f64; 3],
    /// Centroid of the skin inside the palm's box, hand frame, metres: the palm is symmetric,
    /// so only the thumb and the finger bases move it off the palm centre, by little.
    pub box_offset: [f64; 2],
}

/// The standard hand's template (computed on first use).
pub fn standard_template() -> &'static HandTemplate {
    static T: OnceLock<HandTemplate> = OnceLock::new();
    T.get_or_init(|| HandModel::standard().template())
}

/// A hand pose with its estimated size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandEstimate {
    /// Palm centre, metres, table frame.
    pub x: f64,
    /// Palm centre, metres, table frame.
    pub y: f64,
    /// Direction palm → fingers, radians.
    pub theta: f64,
    /// Size relative to the model.
    pub scale: f64,
}

impl HandTemplate {
    /// The pose from the blob's moments: `dir` is the blob's principal axis with its sign
    /// already chosen towards the fingers; `scale` the hand's size (from the area when
    /// `None`).
    pub fn pose(&self, m: &PolygonMoments, dir: f64, scale: Option<f64>) -> HandEstimate {
        let k = scale.unwrap_or_else(|| (m.area / self.area).sqrt());
        let theta = mimesis_core::geom::wrap_angle(dir - self.axis_bias);
        let (s, c) = theta.sin_cos();
        let (du, dv) = (self.offset[0] * k, self.offset[1] * k);
        HandEstimate { x: m.cx - (c * du - s * dv), y: m.cy - (s * du + c * dv), theta, scale: k }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn template_is_ahead_of_the_palm_and_thumb_side() {
        let t = standard_template();
        assert!(t.offset[0] > 0.01 && t.offset[0] < 0.05, "{:?}", t.offset);
        assert!(t.offset[1] > 0.0 && t.offset[1] < 0.02, "{:?}", t.offset);
        assert!(t.axis_bias.abs() < 0.2, "{}", t.axis_bias);
        assert!(t.area > 0.01 && t.area < 0.03, "{}", t.area);
    }

    #[test]
    fn pose_inverts_the_template() {
        let t = standard_template();
        // The template's own blob, scaled by 1.1 and placed at (0.5, 0.4) facing 2 rad.
        let (k, th) = (1.1, 2.0f64);
        let (s, c) = th.sin_cos();
        let (du, dv) = (t.offset[0] * k, t.offset[1] * k);
        let m = PolygonMoments {
            area: t.area * k * k,
            cx: 0.5 + c * du - s * dv,
            cy: 0.4 + s * du + c * dv,
            mu20: 0.0,
            mu11: 0.0,
            mu02: 0.0,
        };
        let e = t.pose(&m, th + t.axis_bias, None);
        assert!((e.x - 0.5).abs() < 1e-12 && (e.y - 0.4).abs() < 1e-12);
        assert!((e.theta - 2.0).abs() < 1e-12 && (e.scale - 1.1).abs() < 1e-12);
    }
}

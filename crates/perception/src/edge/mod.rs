//! Object edges to a fraction of a pixel. Pure Rust (on BGR bytes), so that it can be
//! property-tested without OpenCV.
//!
//! **The tentative edge.** A contour traced through the centres of an object's outermost
//! pixels is moved, point by point, along its outward normal to where the colour profile
//! crosses halfway between the object's colour (2.5 px inside) and the table's (3.5 px
//! outside), on bilinear samples ([`halfway_crossings`]). A superellipse fitted to those
//! points is the first estimate of the outline.
//!
//! **Why that is not the edge yet.** Halfway is the edge only for a plain step seen by a
//! camera that spreads it symmetrically. Cameras spread edges their own way (OpenCV's
//! anti-aliased drawing widens shapes by ≈ 0.7 px; optics blur), and objects' rims are often
//! shaded: an edge that turns away from the light is darker than the face, so the profile
//! falls from the face's colour to the rim's, and only then to the table's. A white object's
//! rim may sit halfway between face and table, which puts the halfway crossing half a pixel
//! or more inside the object (1 mm and more here).
//!
//! **What is done.** The edge spread function (ESF) of the slanted-edge method (ISO 12233):
//! every pixel near a model outline is one sample of the edge's profile, at its signed
//! distance from the outline; the pixels meet the outline at all sub-pixel phases, so their
//! mean per 1/8 px of distance is the profile, sampled far more finely than a pixel, with
//! its noise averaged out ([`spread_profile`]). Two such profiles and a model:
//! - the camera's [`StepResponse`] G(t): the ESF of the calibration markers (black discs of
//!   known radius, placed by the homography), measured once per video;
//!   [`StepResponse::ideal`] (pixels that integrate light over their square) without them;
//! - the object's ESF M(t) around the first estimate of its outline;
//! - M is fitted as seen by that camera: one plain step G(t − t_out), or two steps,
//!   M(t) = (1 − r) G(t − t_in) + r G(t − t_out), from the face to a rim of level r at t_in and
//!   from the rim to the table at the outer edge t_out = t_in + w ([`fit_rim`]). The outline
//!   then moves out by t_out.
//!
//! Only pixels near straight stretches of the outline, with the table outside and the hand
//! away, enter an ESF: near a corner a pixel's coverage no longer follows its distance, and
//! across another object's edge or the hand the profile is not this edge's.

mod blur;
mod profile;
mod response;
mod rim;

pub use blur::blur_shifts;
pub use profile::{
    halfway_crossing, halfway_crossings, halfway_crossings_of, spread_profile, spread_profile_of,
    Esf,
};
pub use response::StepResponse;
pub use rim::{
    fit_rim, luma_levels, luma_sees_rim, EdgeSignal, RimFit, LUMA_MIN_CONTRAST, SHADED_RIM,
};

/// Bilinear sample of a BGR image (continuous, 3 bytes per pixel) at (x, y), pixels (pixel
/// centres at integers). `None` outside the image.
pub fn sample_bgr(bgr: &[u8], w: usize, h: usize, x: f64, y: f64) -> Option<[f64; 3]> {
    if w == 0 || h == 0 || bgr.len() < 3 * w * h {
        return None;
    }
    if !(x >= 0.0 && y >= 0.0 && x <= (w - 1) as f64 && y <= (h - 1) as f64) {
        return None;
    }
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let (fx, fy) = (x - x0 as f64, y - y0 as f64);
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let p = |xx: usize, yy: usize| bgr[3 * (yy * w + xx) + k] as f64;
        *o = (1.0 - fy) * ((1.0 - fx) * p(x0, y0) + fx * p(x1, y0))
            + fy * ((1.0 - fx) * p(x0, y1) + fx * p(x1, y1));
    }
    Some(out)
}

/// First offset of the profile grid, pixels.
const G_START: f64 = -3.0;
/// Step of the profile grid, pixels.
const GRID: f64 = 0.125;
/// Samples of the profile grid (−3 … +3 px).
pub const G_LEN: usize = 49;
/// Largest RMS residual of a kept rim, fraction of the contrast (rims fit the world's
/// normal-difficulty profiles to 0.002–0.01).
const RIM_MAX_RMS: f64 = 0.03;
/// Largest RMS residual of any edge model: noisier profiles (JPEG blocks, soft shadows, a
/// lighting gradient across the object) give no correction.
const EDGE_MAX_RMS: f64 = 0.04;
/// Pixel weight a grid point of an ESF needs.
const MIN_WEIGHT: f64 = 2.0;
/// Largest turn of the outline within ±1.5 px of a straight stretch: 30° (a circle of 6 px
/// radius, as the calibration markers are, still counts; superellipse corners do not).
const STRAIGHT_COS: f64 = 0.866;
/// The range of rim levels fitted (above 1: a rim darker than a face darker than the table;
/// below 0.3 a "rim" would rather be a shadow on the table).
const RIM_LEVEL: (f64, f64) = (0.3, 1.3);
/// Narrowest rim fitted, pixels: narrower rims cannot be told from a shifted plain edge.
const RIM_MIN_WIDTH: f64 = 0.6;
/// A rim is kept only when it lowers the RMS residual of the plain edge's fit to this share
/// of it (the simpler model wins otherwise).
const RIM_GAIN: f64 = 0.7;

/// BT.601 luma weights of B, G and R (they sum to 1).
const LUMA_BGR: [f64; 3] = [0.114, 0.587, 0.299];

/// The offsets of the profile grid, pixels (−3 … +3 in steps of 1/8).
pub fn grid() -> impl Iterator<Item = f64> {
    (0..G_LEN).map(|i| G_START + GRID * i as f64)
}

fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Distance from `p` to the closed polygon, and the vertex nearest to the closest point.
fn nearest(poly: &[[f64; 2]], p: [f64; 2]) -> (f64, usize) {
    let n = poly.len();
    let mut best = (f64::INFINITY, 0);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let l2 = ex * ex + ey * ey;
        let u = if l2 > 0.0 {
            (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = (p[0] - a[0] - u * ex).hypot(p[1] - a[1] - u * ey);
        if d < best.0 {
            best = (d, if u < 0.5 { i } else { (i + 1) % n });
        }
    }
    best
}

/// Whether `p` lies inside the closed polygon (crossing number).
fn inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = poly.len();
    let mut c = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                c = !c;
            }
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::rim::luma;
    use super::*;
    use proptest::prelude::*;

    /// The ESF of an edge at 0 with a rim of `level` and `width`, on the grid (ideal camera).
    fn rim_esf(level: f64, width: f64) -> Vec<f64> {
        let g = StepResponse::ideal();
        grid().map(|t| (1.0 - level) * g.at(t + width) + level * g.at(t)).collect()
    }

    #[test]
    fn the_ideal_camera_puts_halfway_on_the_edge() {
        let g = StepResponse::ideal();
        assert!(g.half_point().abs() < 0.01, "{}", g.half_point());
        assert!((g.at(-3.0) - 1.0).abs() < 1e-9 && g.at(3.0).abs() < 1e-9);
        // A pixel whose centre is on the edge is half covered.
        assert!((g.at(0.0) - 0.5).abs() < 0.01);
    }

    #[test]
    fn blurring_a_response_keeps_its_halfway_and_adds_the_variance() {
        let g = StepResponse::ideal();
        assert!((g.variance() - 1.0 / 12.0).abs() < 0.01, "{}", g.variance());
        let b = g.blurred(1.0);
        assert!(b.half_point().abs() < 0.02, "{}", b.half_point());
        // Variances of independent spreads add (the grid ends at ±3 px clip the tails).
        assert!((b.variance() - (1.0 / 12.0 + 1.0)).abs() < 0.12, "{}", b.variance());
        assert_eq!(g.blurred(0.0), g);
        let half = g.mixed(&b, 0.5);
        for t in grid() {
            assert!((half.at(t) - 0.5 * (g.at(t) + b.at(t))).abs() < 1e-12);
        }
    }

    #[test]
    fn luma_share_tells_brightness_from_colour() {
        let esf = |d: [f64; 3]| Esf { contrast: d, ..Esf::new() };
        // Grey against grey: all luma. A colour change at equal luma: none.
        assert!((esf([80.0, 80.0, 80.0]).luma_share() - 1.0).abs() < 1e-9);
        let w = LUMA_BGR;
        // d with W·d = 0: blue up, green down by the luma-preserving amount.
        let iso = [100.0, -100.0 * w[0] / w[1], 0.0];
        assert!(esf(iso).luma_share() < 1e-9, "{}", esf(iso).luma_share());
        // A pool of edges has no contrast of its own.
        assert_eq!(Esf::new().luma_share(), 1.0);
    }

    #[test]
    fn blur_shifts_restore_corners_not_sides() {
        // A 40 px square with corners rounded to 4 px radius, 1 px apart.
        let mut outline = Vec::new();
        let (h, r) = (20.0, 4.0);
        for q in 0..4 {
            let a0 = std::f64::consts::FRAC_PI_2 * q as f64;
            let (cx, cy) =
                ((h - r) * [1.0, -1.0, -1.0, 1.0][q], (h - r) * [1.0, 1.0, -1.0, -1.0][q]);
            for k in 0..=6 {
                let a = a0 + std::f64::consts::FRAC_PI_2 * k as f64 / 6.0;
                outline.push([cx + r * a.cos(), cy + r * a.sin()]);
            }
        }
        let c = std::f64::consts::FRAC_1_SQRT_2;
        let pts = [[h, 0.0], [(h - r) + r * c, (h - r) + r * c]];
        let s = blur_shifts(&outline, &pts, 1.0);
        assert!(s[0] < 0.05, "side {}", s[0]);
        // κσ²/2 = 1/(2·4) at the corner.
        assert!((s[1] - 0.125).abs() < 0.05, "corner {}", s[1]);
        assert_eq!(blur_shifts(&outline, &pts, 0.0), vec![0.0, 0.0]);
    }

    #[test]
    fn a_plain_edge_is_fitted_where_it_is() {
        for shift in [-0.7, 0.0, 0.33, 1.2] {
            let m: Vec<f64> = grid().map(|t| StepResponse::ideal().at(t - shift)).collect();
            let f = fit_rim(&m, &StepResponse::ideal()).unwrap();
            assert!((f.outer - shift).abs() < 0.01, "{shift}: {f:?}");
        }
    }

    #[test]
    fn a_rim_halfway_to_the_table_is_fitted_on_its_outer_edge() {
        for (level, width) in [(0.48, 1.0), (0.8, 1.0), (0.6, 1.5)] {
            let f = fit_rim(&rim_esf(level, width), &StepResponse::ideal()).unwrap();
            assert!(f.outer.abs() < 0.02, "{level} {width}: {f:?}");
            assert!((f.level - level).abs() < 0.05 && (f.width - width).abs() < 0.1, "{f:?}");
        }
    }

    #[test]
    fn bad_profiles_and_responses_are_refused() {
        let g = StepResponse::ideal();
        assert!(fit_rim(&[0.5; 3], &g).is_none());
        assert!(fit_rim(&[f64::NAN; G_LEN], &g).is_none());
        assert!(StepResponse::from_values(vec![0.5; G_LEN]).is_none());
        assert!(StepResponse::from_values(vec![1.0; 3]).is_none());
        assert_eq!(StepResponse::from_values(g.values.clone()), Some(g));
        assert!(spread_profile(&[0; 12], 2, 2, &[[0.0, 0.0]; 3], |_, _, _| false).is_none());
    }

    /// A synthetic BGR image of a filled disc (exact area coverage, by supersampling) on a
    /// grey table, with a rim 1 px wide.
    fn disc_image(cx: f64, cy: f64, r: f64, face: [f64; 3], rim: [f64; 3]) -> Vec<u8> {
        let (w, h) = (80usize, 80usize);
        let table = [150.0, 150.0, 150.0];
        let mut img = vec![0u8; 3 * w * h];
        const S: usize = 8;
        for y in 0..h {
            for x in 0..w {
                let mut acc = [0.0; 3];
                for sy in 0..S {
                    for sx in 0..S {
                        let px = x as f64 - 0.5 + (sx as f64 + 0.5) / S as f64;
                        let py = y as f64 - 0.5 + (sy as f64 + 0.5) / S as f64;
                        let d = (px - cx).hypot(py - cy);
                        let c = if d <= r - 1.0 {
                            face
                        } else if d <= r {
                            rim
                        } else {
                            table
                        };
                        for k in 0..3 {
                            acc[k] += c[k];
                        }
                    }
                }
                for k in 0..3 {
                    img[3 * (y * w + x) + k] = (acc[k] / (S * S) as f64).round() as u8;
                }
            }
        }
        img
    }

    fn circle(cx: f64, cy: f64, r: f64) -> Vec<[f64; 2]> {
        (0..256)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 256.0;
                [cx + r * a.cos(), cy + r * a.sin()]
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]
        /// Discs with and without a shaded rim, any sub-pixel position (but not centred on a
        /// pixel with a whole radius: then all pixels lie at a few distances from the edge
        /// and the ESF has gaps), measured around an outline that is off by up to ±0.8 px: the
        /// fit finds the true outline (within 0.08 px).
        #[test]
        fn discs_are_found_on_their_outline(
            cx in 38.03f64..41.97, cy in 38.03f64..41.97, r in 14.03f64..21.97,
            off in -0.8f64..0.8, kind in 0usize..3,
        ) {
            let (face, rim) = match kind {
                0 => ([235.0, 235.0, 235.0], [193.0, 193.0, 193.0]),
                1 => ([40.0, 40.0, 200.0], [40.0, 40.0, 200.0]),
                _ => ([40.0, 220.0, 230.0], [33.0, 180.0, 189.0]),
            };
            let img = disc_image(cx, cy, r, face, rim);
            let esf = spread_profile(&img, 80, 80, &circle(cx, cy, r + off), |_, _, _| false)
                .and_then(|e| e.profile());
            prop_assert!(esf.is_some());
            let f = fit_rim(&esf.unwrap(), &StepResponse::ideal()).unwrap();
            prop_assert!((f.outer + off).abs() < 0.08, "outline off by {:.3} px: {:?}", f.outer + off, f);
        }
    }

    #[test]
    fn halfway_crossings_of_a_plain_disc_lie_on_it() {
        let (cx, cy, r) = (40.3, 39.6, 17.2);
        let img = disc_image(cx, cy, r, [40.0, 40.0, 200.0], [40.0, 40.0, 200.0]);
        let contour = outermost(&img, cx, cy, r);
        let normals = crate::contour::outward_normals(&contour, 2);
        let pts = halfway_crossings(&img, 80, 80, &contour, &normals);
        let mean: f64 =
            pts.iter().map(|p| (p[0] - cx).hypot(p[1] - cy) - r).sum::<f64>() / pts.len() as f64;
        assert!(mean.abs() < 0.1, "mean radial error {mean:.3} px");
    }

    /// The contour points of a disc image: the outermost pixels unlike the table, one per ray.
    fn outermost(img: &[u8], cx: f64, cy: f64, r: f64) -> Vec<[f64; 2]> {
        (0..96)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 96.0;
                let mut s = r + 3.0;
                loop {
                    let (x, y) = ((cx + s * a.cos()).round(), (cy + s * a.sin()).round());
                    let v = &img[3 * (y as usize * 80 + x as usize)..][..3];
                    let far = v.iter().map(|c| (*c as f64 - 150.0).abs()).fold(0.0, f64::max);
                    if far > 25.0 {
                        return [x, y];
                    }
                    s -= 0.5;
                }
            })
            .collect()
    }

    /// `img` with its chroma (each pixel's colour less its luma) box-blurred over 5 × 5
    /// pixels, its luma kept: as a video stores chroma at a lower resolution than luma.
    fn chroma_blurred(img: &[u8]) -> Vec<u8> {
        let px = |x: usize, y: usize| {
            let c = &img[3 * (y * 80 + x)..][..3];
            [c[0] as f64, c[1] as f64, c[2] as f64]
        };
        let mut out = img.to_vec();
        for y in 2..78 {
            for x in 2..78 {
                let mut chroma = [0.0; 3];
                for dy in 0..5 {
                    for dx in 0..5 {
                        let c = px(x + dx - 2, y + dy - 2);
                        let l = luma(c);
                        for k in 0..3 {
                            chroma[k] += (c[k] - l) / 25.0;
                        }
                    }
                }
                let l = luma(px(x, y));
                for k in 0..3 {
                    out[3 * (y * 80 + x) + k] = (l + chroma[k]).round().clamp(0.0, 255.0) as u8;
                }
            }
        }
        out
    }

    #[test]
    fn luma_crossings_keep_their_place_when_chroma_is_blurred() {
        let (cx, cy, r) = (40.3, 39.6, 17.2);
        // A red disc, darker than the grey table.
        let img = chroma_blurred(&disc_image(cx, cy, r, [40.0, 40.0, 200.0], [40.0, 40.0, 200.0]));
        let contour = outermost(&img, cx, cy, r);
        let normals = crate::contour::outward_normals(&contour, 2);
        let err = |signal| {
            let pts = halfway_crossings_of(signal, &img, 80, 80, &contour, &normals);
            let e: Vec<f64> = pts.iter().map(|p| (p[0] - cx).hypot(p[1] - cy) - r).collect();
            let mean = e.iter().sum::<f64>() / e.len() as f64;
            let spread =
                (e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / e.len() as f64).sqrt();
            (mean, spread)
        };
        let (mean, spread) = err(EdgeSignal::Luma);
        assert!(mean.abs() < 0.1 && spread < 0.1, "luma: mean {mean:.3}, spread {spread:.3} px");
        assert!(luma_sees_rim(luma_levels(&img, 80, 80, &contour, &normals)));
        // Its luma ESF is all luma.
        let esf =
            spread_profile_of(EdgeSignal::Luma, &img, 80, 80, &circle(cx, cy, r), |_, _, _| false)
                .unwrap();
        assert_eq!(esf.luma_share(), 1.0);
    }

    #[test]
    fn a_face_a_little_brighter_than_the_table_is_located_on_colour() {
        // Table 128: a black face, a white one, and a yellow one (luma 190) whose rim shaded
        // to 70 % would be as bright as the table.
        assert!(luma_sees_rim(Some((30.0, 128.0))));
        assert!(luma_sees_rim(Some((235.0, 128.0))));
        assert!(!luma_sees_rim(Some((190.0, 128.0))));
        // Too little contrast either way, or nothing sampled.
        assert!(!luma_sees_rim(Some((120.0, 128.0))));
        assert!(!luma_sees_rim(None));
    }

    #[test]
    fn images_too_small_or_short_give_no_samples() {
        assert!(sample_bgr(&[0; 5], 2, 2, 0.5, 0.5).is_none());
        assert!(sample_bgr(&[0; 12], 2, 2, 1.5, 0.5).is_none());
        assert_eq!(sample_bgr(&[10; 12], 2, 2, 0.5, 0.5), Some([10.0; 3]));
    }
}

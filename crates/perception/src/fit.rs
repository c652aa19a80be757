//! Robust superellipse fitting (paper §2.1.2): Levenberg–Marquardt on the radial distance of
//! contour points from the curve (Rosin, PAMI 2000: better scaled than the implicit function
//! for large `m`), with Huber weights re-estimated from the residuals (IRLS), so that contour
//! points that do not belong to the object — where the hand hides part of it — count little.
//!
//! Initialisation from moments (docs/perception.md): centre and axis direction from the polygon's
//! second moments, semi-axes from the extents along the principal axes, and the first `m` from
//! the area ratio `A / 4ab = Γ(1 + 1/m)² / Γ(1 + 2/m)`. Squarish outlines have no principal
//! direction; their orientation starts from the minimal-area bounding box. Pure Rust, in
//! whatever unit the points are given (pixels for `mimesis fit`, metres on the table).

use nalgebra::{Matrix6, Vector6};

use super::moments::PolygonMoments;
use mimesis_core::geom::Superellipse;

/// Smallest number of contour points worth fitting (six parameters, and some redundancy).
pub const MIN_POINTS: usize = 12;

/// Why a superellipse could not be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Too few points to determine six parameters.
    #[error("{found} contour points: a superellipse fit needs at least {needed}")]
    TooFewPoints {
        /// Points given.
        found: usize,
        /// Points needed.
        needed: usize,
    },
    /// The points enclose no area (collinear or repeated).
    #[error("the contour encloses no area ({points} points): nothing to fit")]
    NoArea {
        /// Points given.
        points: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("a contour point is not finite (index {index})")]
    NotFinite {
        /// Index of the first bad point.
        index: usize,
    },
}

/// A fitted superellipse and how well it fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// The shape, with `a ≥ b` and `theta` in `(-π/2, π/2]`.
    pub shape: Superellipse,
    /// Root mean square radial distance of the points used (weights > 0), input units.
    pub rms: f64,
    /// Number of points used.
    pub points: usize,
    /// Levenberg–Marquardt iterations of the chosen start.
    pub iterations: usize,
}

/// Ratio `A / (4ab)` of a superellipse of exponent `m`.
pub fn area_ratio(m: f64) -> f64 {
    let g = libm::tgamma(1.0 + 1.0 / m);
    g * g / libm::tgamma(1.0 + 2.0 / m)
}

/// The exponent whose area ratio is `r` (bisection on ln m), clamped to `[M_MIN, M_MAX]`.
pub fn m_from_area_ratio(r: f64) -> f64 {
    let (mut lo, mut hi) = (M_MIN.ln(), M_MAX.ln());
    if r <= area_ratio(M_MIN) {
        return M_MIN;
    }
    if r >= area_ratio(M_MAX) {
        return M_MAX;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if area_ratio(mid.exp()) < r {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// Bounds of the exponent during the fit: below 0.5 the outline is a thin star, above 40 it is
/// a rectangle to well under a pixel.
pub const M_MIN: f64 = 0.5;
/// See [`M_MIN`].
pub const M_MAX: f64 = 40.0;

/// Fits a superellipse to a closed, ordered contour (e.g. from `findContours`), all points used.
pub fn fit_contour(contour: &[[f64; 2]]) -> Result<Fit, FitError> {
    fit_contour_masked(contour, None)
}

/// Fits a superellipse to a closed, ordered contour; where `visible` is given, only the points
/// marked `true` enter the least squares (the others — e.g. the border with the hand that
/// hides the object — still shape the initial guess through the polygon's moments).
pub fn fit_contour_masked(contour: &[[f64; 2]], visible: Option<&[bool]>) -> Result<Fit, FitError> {
    if let Some(i) = contour.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return Err(FitError::NotFinite { index: i });
    }
    let used: Vec<[f64; 2]> = match visible {
        Some(v) => contour.iter().zip(v).filter(|(_, &k)| k).map(|(p, _)| *p).collect(),
        None => contour.to_vec(),
    };
    if used.len() < MIN_POINTS {
        return Err(FitError::TooFewPoints { found: used.len(), needed: MIN_POINTS });
    }
    let mom = PolygonMoments::of(contour).ok_or(FitError::NoArea { points: contour.len() })?;
    let fits: Vec<(Fit, f64)> =
        initial_guesses(contour, &mom).into_iter().map(|s| levenberg_marquardt(&used, s)).collect();
    let best = fits.iter().min_by(|a, b| a.1.total_cmp(&b.1)).expect("at least one start");
    // A squarish outline fitted with a very large m is a sharp-cornered square, which is the
    // outline of an m = 1 diamond turned by π/4: one shape, two parametrisations. The
    // square's large m wins only by rounding its corners as the pixels round the diamond's,
    // so the diamond's is the canonical one, refitted from the square (else a diamond's
    // concept would depend on how its corners fell on the pixel grid). The cost bound only
    // guards against a diamond fit that failed.
    let squarish = |f: &Fit| f.shape.a < SAME_SIDES * f.shape.b;
    if squarish(&best.0) && best.0.shape.m > SHARP_SQUARE_M {
        let s = best.0.shape;
        let start = Superellipse {
            a: s.a * std::f64::consts::SQRT_2,
            b: s.b * std::f64::consts::SQRT_2,
            m: 1.0,
            theta: s.theta + std::f64::consts::FRAC_PI_4,
            ..s
        };
        let (f, c) = levenberg_marquardt(&used, start);
        if squarish(&f) && f.shape.m < DIAMOND_M && c <= DIAMOND_COST * best.1 {
            return Ok(f);
        }
    }
    Ok(best.0)
}

/// Fits a superellipse to points that need not form one ordered contour (the visible
/// outlines of an object seen in part at several key-frames, pooled), from each of `starts`;
/// the fit of smallest RMS radial distance. Units as given.
pub fn fit_points_from(points: &[[f64; 2]], starts: &[Superellipse]) -> Result<Fit, FitError> {
    if let Some(i) = points.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return Err(FitError::NotFinite { index: i });
    }
    if points.len() < MIN_POINTS {
        return Err(FitError::TooFewPoints { found: points.len(), needed: MIN_POINTS });
    }
    starts
        .iter()
        .map(|s| levenberg_marquardt(points, *s).0)
        .min_by(|a, b| a.rms.total_cmp(&b.rms))
        .ok_or(FitError::NoArea { points: points.len() })
}

/// a/b below which an outline's sides count as equal (for [`SHARP_SQUARE_M`]).
const SAME_SIDES: f64 = 1.1;
/// m above which a squarish fit is a sharp-cornered square (the catalogue's squares have m up
/// to 8).
const SHARP_SQUARE_M: f64 = 10.0;
/// m below which a squarish fit is a diamond.
const DIAMOND_M: f64 = 1.6;
/// How much more the diamond's fit may cost than the sharp square's and still be taken (it
/// costs 2–5× on world outlines: it cannot round its corners).
const DIAMOND_COST: f64 = 10.0;

/// Initial guesses: from the principal axes, and for squarish outlines (no principal
/// direction) from the minimal-area bounding box, also turned by π/4 (a square and an `m ≈ 1`
/// diamond of the same outline differ only there).
fn initial_guesses(pts: &[[f64; 2]], mom: &PolygonMoments) -> Vec<Superellipse> {
    let (l1, l2) = mom.principal();
    let mut thetas = vec![mom.orientation()];
    if l1 < 1.15 * l2 {
        let mut best = (f64::INFINITY, 0.0);
        for k in 0..45 {
            let t = std::f64::consts::FRAC_PI_2 * k as f64 / 45.0;
            let (ea, eb) = extents(pts, mom.cx, mom.cy, t);
            if ea * eb < best.0 {
                best = (ea * eb, t);
            }
        }
        thetas = vec![best.1, best.1 + std::f64::consts::FRAC_PI_4];
    }
    thetas
        .into_iter()
        .map(|theta| {
            let (a, b) = extents(pts, mom.cx, mom.cy, theta);
            let m = m_from_area_ratio(mom.area / (4.0 * a * b)).clamp(0.8, 20.0);
            Superellipse { a, b, m, x: mom.cx, y: mom.cy, theta }
        })
        .collect()
}

/// Half extents of the points along the axes at `theta` through `(cx, cy)`.
fn extents(pts: &[[f64; 2]], cx: f64, cy: f64, theta: f64) -> (f64, f64) {
    let (s, c) = theta.sin_cos();
    let (mut ua, mut va) = (0.0f64, 0.0f64);
    for p in pts {
        let (dx, dy) = (p[0] - cx, p[1] - cy);
        ua = ua.max((c * dx + s * dy).abs());
        va = va.max((-s * dx + c * dy).abs());
    }
    (ua.max(1e-12), va.max(1e-12))
}

fn params(s: &Superellipse) -> Vector6<f64> {
    Vector6::new(s.a.ln(), s.b.ln(), s.m.ln(), s.x, s.y, s.theta)
}

fn shape(p: &Vector6<f64>) -> Superellipse {
    Superellipse {
        a: p[0].exp(),
        b: p[1].exp(),
        m: p[2].exp().clamp(M_MIN, M_MAX),
        x: p[3],
        y: p[4],
        theta: p[5],
    }
}

fn residuals(pts: &[[f64; 2]], s: &Superellipse, out: &mut [f64]) {
    for (r, p) in out.iter_mut().zip(pts) {
        *r = s.radial_distance(p[0], p[1]);
    }
}

/// Huber weights with a scale from the median absolute residual; the floor on the scale (a
/// thousandth of the size) keeps exact data from turning every point into an outlier.
fn huber_weights(r: &[f64], size: f64, w: &mut [f64]) {
    let mut abs: Vec<f64> = r.iter().map(|v| v.abs()).collect();
    let mid = abs.len() / 2;
    abs.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    let sigma = (1.4826 * abs[mid]).max(1e-3 * size);
    let k = 2.0 * sigma;
    for (wi, ri) in w.iter_mut().zip(r) {
        *wi = if ri.abs() <= k { 1.0 } else { k / ri.abs() };
    }
}

/// Weighted LM with numeric forward-difference Jacobian; returns the fit and its final
/// robust cost (to compare starts).
fn levenberg_marquardt(pts: &[[f64; 2]], start: Superellipse) -> (Fit, f64) {
    let n = pts.len();
    let mut p = params(&start);
    p[2] = p[2].clamp(M_MIN.ln(), M_MAX.ln());
    let size = start.a.max(start.b);
    let mut r = vec![0.0; n];
    let mut w = vec![1.0; n];
    let mut rt = vec![0.0; n];
    let mut jac = vec![[0.0f64; 6]; n];
    let mut lambda = 1e-3;
    let mut iterations = 0;
    residuals(pts, &shape(&p), &mut r);
    huber_weights(&r, size, &mut w);
    let cost = |r: &[f64], w: &[f64]| r.iter().zip(w).map(|(a, b)| b * a * a).sum::<f64>();
    let mut c = cost(&r, &w);
    for it in 0..60 {
        iterations = it + 1;
        // Jacobian by forward differences, steps scaled to each parameter.
        let steps =
            [1e-6, 1e-6, 1e-6, 1e-7 * size.max(1e-9) * 10.0, 1e-7 * size.max(1e-9) * 10.0, 1e-6];
        for k in 0..6 {
            let mut q = p;
            q[k] += steps[k];
            residuals(pts, &shape(&q), &mut rt);
            for i in 0..n {
                jac[i][k] = (rt[i] - r[i]) / steps[k];
            }
        }
        let mut jtj = Matrix6::<f64>::zeros();
        let mut jtr = Vector6::<f64>::zeros();
        for i in 0..n {
            for a in 0..6 {
                jtr[a] += w[i] * jac[i][a] * r[i];
                for b in a..6 {
                    jtj[(a, b)] += w[i] * jac[i][a] * jac[i][b];
                }
            }
        }
        for a in 0..6 {
            for b in 0..a {
                jtj[(a, b)] = jtj[(b, a)];
            }
        }
        let mut improved = false;
        for _ in 0..12 {
            let mut aug = jtj;
            for a in 0..6 {
                aug[(a, a)] += lambda * jtj[(a, a)].max(1e-12);
            }
            let Some(delta) = aug.cholesky().map(|ch| ch.solve(&(-jtr))) else {
                lambda *= 10.0;
                continue;
            };
            let mut q = p + delta;
            q[2] = q[2].clamp(M_MIN.ln(), M_MAX.ln());
            residuals(pts, &shape(&q), &mut rt);
            let cq = cost(&rt, &w);
            if cq.is_finite() && cq < c {
                let rel = (c - cq) / c.max(1e-300);
                p = q;
                std::mem::swap(&mut r, &mut rt);
                lambda = (lambda * 0.3).max(1e-9);
                improved = true;
                // Re-weight on the new residuals (IRLS); the cost is compared under them.
                huber_weights(&r, size, &mut w);
                c = cost(&r, &w);
                if rel < 1e-10 {
                    return finish(pts, p, &r, &w, iterations, c);
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    finish(pts, p, &r, &w, iterations, c)
}

fn finish(
    pts: &[[f64; 2]],
    p: Vector6<f64>,
    r: &[f64],
    w: &[f64],
    iterations: usize,
    cost: f64,
) -> (Fit, f64) {
    let mut s = shape(&p);
    if s.b > s.a {
        std::mem::swap(&mut s.a, &mut s.b);
        s.theta += std::f64::consts::FRAC_PI_2;
    }
    s.theta = wrap_half_turn(s.theta);
    let used = w.iter().filter(|&&v| v > 0.0).count();
    let rms = (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt();
    let _ = pts;
    (Fit { shape: s, rms, points: used, iterations }, cost)
}

/// Wraps an axis direction (period π) to `(-π/2, π/2]`.
pub fn wrap_half_turn(t: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut r = t.rem_euclid(pi);
    if r > pi / 2.0 {
        r -= pi;
    }
    r
}

/// The largest RMS distance of the visible outline from the known shape for a pose fit to be
/// kept, metres.
pub const POSE_FIT_RMS: f64 = 0.0015;

/// The pose of a known shape that fits a visible outline best: Levenberg–Marquardt on the
/// radial distances of `points` (table frame, metres) over x, y and θ only, from each start's
/// centre and four turns of its angle by π/4. `None` when fewer than 8 points are given or no
/// start converges to an RMS below [`POSE_FIT_RMS`].
pub fn fit_pose(
    points: &[[f64; 2]],
    shape: &Superellipse,
    starts: &[[f64; 3]],
) -> Option<(Superellipse, f64)> {
    if points.len() < 8 {
        return None;
    }
    let place = |p: [f64; 3]| Superellipse { x: p[0], y: p[1], theta: p[2], ..*shape };
    let cost = |p: [f64; 3]| -> f64 {
        let s = place(p);
        points.iter().map(|q| s.radial_distance(q[0], q[1]).powi(2)).sum::<f64>()
    };
    let mut best: Option<([f64; 3], f64)> = None;
    for st in starts {
        for k in 0..4 {
            let mut p = [st[0], st[1], st[2] + k as f64 * std::f64::consts::FRAC_PI_4];
            let mut c = cost(p);
            let mut lambda = 1e-3;
            for _ in 0..50 {
                // Gauss–Newton normal equations from central-difference derivatives.
                let steps = [1e-5, 1e-5, 1e-4];
                let s0 = place(p);
                let r0: Vec<f64> = points.iter().map(|q| s0.radial_distance(q[0], q[1])).collect();
                let mut jac = vec![[0.0; 3]; points.len()];
                for (d, h) in steps.iter().enumerate() {
                    let (mut hi, mut lo) = (p, p);
                    hi[d] += h;
                    lo[d] -= h;
                    let (sh, sl) = (place(hi), place(lo));
                    for (i, q) in points.iter().enumerate() {
                        jac[i][d] = (sh.radial_distance(q[0], q[1])
                            - sl.radial_distance(q[0], q[1]))
                            / (2.0 * h);
                    }
                }
                let mut jtj = nalgebra::Matrix3::<f64>::zeros();
                let mut jtr = nalgebra::Vector3::<f64>::zeros();
                for (j, r) in jac.iter().zip(&r0) {
                    let v = nalgebra::Vector3::new(j[0], j[1], j[2]);
                    jtj += v * v.transpose();
                    jtr += v * *r;
                }
                let mut improved = false;
                while lambda < 1e6 {
                    let mut a = jtj;
                    for d in 0..3 {
                        a[(d, d)] *= 1.0 + lambda;
                        a[(d, d)] += 1e-12;
                    }
                    let Some(delta) = a.lu().solve(&(-jtr)) else { break };
                    let q = [p[0] + delta[0], p[1] + delta[1], p[2] + delta[2]];
                    let cq = cost(q);
                    if cq < c {
                        let small = (c - cq) < 1e-12 * c.max(1e-18);
                        p = q;
                        c = cq;
                        lambda = (lambda / 3.0).max(1e-9);
                        improved = !small;
                        break;
                    }
                    lambda *= 4.0;
                }
                if !improved {
                    break;
                }
            }
            if best.map_or(true, |b| c < b.1) {
                best = Some((p, c));
            }
        }
    }
    let (p, c) = best?;
    let rms = (c / points.len() as f64).sqrt();
    (rms <= POSE_FIT_RMS).then(|| (place(p), rms))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::geom::angle_diff_mod;
    use rand::{Rng, SeedableRng};

    fn noisy_outline(s: &Superellipse, n: usize, noise: f64, seed: u64) -> Vec<[f64; 2]> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        s.outline(n)
            .into_iter()
            .map(|p| {
                [p[0] + noise * rng.gen_range(-1.0..1.0), p[1] + noise * rng.gen_range(-1.0..1.0)]
            })
            .collect()
    }

    #[test]
    fn area_ratio_inverts() {
        for m in [0.8, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0] {
            assert!((m_from_area_ratio(area_ratio(m)) - m).abs() < 1e-6 * m, "m={m}");
        }
        assert!((area_ratio(2.0) - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    }

    #[test]
    fn recovers_shapes_from_noisy_contours() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for case in 0..60 {
            let b = rng.gen_range(0.02..0.04);
            let a = b * rng.gen_range(1.3..2.2);
            let m = rng.gen_range(1.5..5.0);
            let truth = Superellipse {
                a,
                b,
                m,
                x: rng.gen_range(0.2..1.0),
                y: rng.gen_range(0.2..0.6),
                theta: rng.gen_range(-1.5..1.5),
            };
            let pts = noisy_outline(&truth, 150, 0.0003, case);
            let f = fit_contour(&pts).unwrap().shape;
            assert!((f.a / a - 1.0).abs() < 0.02, "case {case}: a {} vs {a}", f.a);
            assert!((f.b / b - 1.0).abs() < 0.02, "case {case}: b {} vs {b}", f.b);
            assert!((f.m / m - 1.0).abs() < 0.08, "case {case}: m {} vs {m}", f.m);
            assert!((f.x - truth.x).hypot(f.y - truth.y) < 5e-4, "case {case}");
            assert!(
                angle_diff_mod(f.theta, truth.theta, std::f64::consts::PI) < 0.02,
                "case {case}"
            );
        }
    }

    #[test]
    fn squares_find_their_orientation() {
        for (k, theta) in [0.0, 0.3, 0.7, -0.5, 1.2].into_iter().enumerate() {
            let truth = Superellipse { a: 0.03, b: 0.03, m: 6.0, x: 0.5, y: 0.4, theta };
            let f = fit_contour(&noisy_outline(&truth, 200, 0.0002, k as u64)).unwrap().shape;
            assert!(
                angle_diff_mod(f.theta, theta, std::f64::consts::FRAC_PI_2) < 0.03,
                "θ {theta}: {}",
                f.theta
            );
            assert!((f.a - 0.03).abs() < 0.001 && (f.b - 0.03).abs() < 0.001);
        }
    }

    #[test]
    fn a_diamond_with_rounded_corners_stays_a_diamond() {
        // A diamond's outline whose corners the pixels rounded: a square of m ≈ 12 fits it a
        // little better, but it is the diamond (m near 1, a = b, turned by π/4).
        let d = Superellipse { a: 0.034, b: 0.034, m: 1.0, x: 0.4, y: 0.3, theta: 0.2 };
        let pts: Vec<[f64; 2]> = d
            .outline(400)
            .into_iter()
            .map(|p| {
                // Pull points near the four corners inwards (rounding them by ≈ 0.6 mm).
                let (u, v) = d.to_local(p[0], p[1]);
                let c = (u.abs().max(v.abs()) / 0.034 - 0.9).max(0.0) / 0.1;
                let k = 1.0 - 0.018 * c * c;
                let (x, y) = d.to_frame(u * k, v * k);
                [x, y]
            })
            .collect();
        let f = fit_contour(&pts).unwrap();
        assert!(f.shape.m < 1.6, "{:?}", f.shape);
        assert!((f.shape.a - 0.034).abs() < 0.002, "{:?}", f.shape);
    }

    #[test]
    fn ignores_hidden_part_of_the_contour() {
        let truth = Superellipse { a: 0.05, b: 0.03, m: 3.0, x: 0.5, y: 0.4, theta: 0.4 };
        let mut pts = truth.outline(200);
        // A bite out of one end, as a hand would make: pull those points towards the centre.
        let mut visible = vec![true; pts.len()];
        for (i, p) in pts.iter_mut().enumerate() {
            let (u, _) = truth.to_local(p[0], p[1]);
            if u > 0.03 {
                let (x, y) = truth.to_frame(0.03, truth.to_local(p[0], p[1]).1);
                *p = [x, y];
                visible[i] = false;
            }
        }
        let f = fit_contour_masked(&pts, Some(&visible)).unwrap().shape;
        assert!((f.a / 0.05 - 1.0).abs() < 0.03, "a {}", f.a);
        assert!((f.x - 0.5).hypot(f.y - 0.4) < 1e-3);
    }

    #[test]
    fn bad_contours_are_errors() {
        assert!(matches!(fit_contour(&[[0.0, 0.0]; 5]), Err(FitError::TooFewPoints { .. })));
        let line: Vec<[f64; 2]> = (0..20).map(|i| [i as f64, 2.0 * i as f64]).collect();
        assert!(matches!(fit_contour(&line), Err(FitError::NoArea { .. })));
        let mut bad =
            Superellipse { a: 2.0, b: 1.0, m: 2.0, x: 0.0, y: 0.0, theta: 0.0 }.outline(20);
        bad[3][1] = f64::NAN;
        assert_eq!(fit_contour(&bad), Err(FitError::NotFinite { index: 3 }));
    }

    #[test]
    fn a_known_shape_is_placed_on_a_visible_outline() {
        let s = Superellipse { a: 0.02, b: 0.012, m: 4.0, x: 0.31, y: 0.17, theta: 0.4 };
        // The part of its outline left of x = 0.315 (the rest hidden).
        let seen: Vec<[f64; 2]> = s.outline(200).into_iter().filter(|p| p[0] < 0.315).collect();
        let (f, rms) = fit_pose(&seen, &s, &[[0.30, 0.165, 0.0]]).unwrap();
        assert!(rms < 1e-4, "rms {rms}");
        assert!((f.x - 0.31).hypot(f.y - 0.17) < 5e-4, "placed at ({}, {})", f.x, f.y);
    }
}

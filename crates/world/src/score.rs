//! Scoring an observation against a world demo's `truth.json`: perception's accuracy figures
//! (hand, key-frames, objects, shapes, outlines), pooled over demos. Used by the perception
//! tests and the `perception_score` example. Perception never reads truth.json; only this
//! scorer does.

use mimesis_core::geom::{angle_diff_mod, wrap_angle, Superellipse};
use mimesis_perception::Observation;

use crate::demo::Truth;

/// Pooled error tallies.
#[derive(Debug, Clone, Default)]
pub struct Score {
    /// Sum of squared hand position errors over visible frames, m².
    pub hand_sq: f64,
    /// Visible frames scored for the hand.
    pub hand_n: usize,
    /// Sum of squared hand orientation errors, rad².
    pub theta_sq: f64,
    /// Worst hand position error, m.
    pub hand_worst: f64,
    /// True key-frames.
    pub kf_truth: usize,
    /// True key-frames with a perceived one within tolerance (recall's numerator).
    pub kf_found: usize,
    /// Perceived key-frames.
    pub kf_pred: usize,
    /// Perceived key-frames near a true one (precision's numerator).
    pub kf_correct: usize,
    /// True objects at the matched key-frames.
    pub obj_truth: usize,
    /// True objects matched by a perceived one.
    pub obj_found: usize,
    /// Perceived objects matching no true one.
    pub phantoms: usize,
    /// Objects whose semi-axis a is off by more than 3 %.
    pub a_bad: usize,
    /// Objects whose semi-axis b is off by more than 3 %.
    pub b_bad: usize,
    /// Objects with a true m in [1.5, 5], where m is scored directly.
    pub m_n: usize,
    /// Of those, m off by more than 10 %.
    pub m_bad: usize,
    /// Objects with a true m outside [1.5, 5], scored by their outline.
    pub outline_n: usize,
    /// Of those, an outline more than 0.5 mm off.
    pub outline_bad: usize,
    /// Cases beyond 0.5 mm once the fitted shape is put at the true pose: the shape's own
    /// share of `outline_bad` (the rest is the centre's and θ's).
    pub outline_shape_bad: usize,
    /// Cases beyond 0.5 mm from the fitted m alone (true a, b and pose): the target's
    /// stand-in for "m within 10 %" where m is beyond 5 and barely changes the outline.
    pub outline_m_bad: usize,
    /// Objects whose centre is more than 2 mm off.
    pub centre_bad: usize,
    /// Objects with a defined orientation (not round), scored for θ.
    pub theta_n: usize,
    /// Of those, θ off by more than 3° (modulo the shape's symmetry).
    pub theta_bad: usize,
    /// Relative errors of a, one per matched object.
    pub a_err: Vec<f64>,
    /// Relative errors of b.
    pub b_err: Vec<f64>,
    /// Relative errors of m (m in [1.5, 5]).
    pub m_err: Vec<f64>,
    /// Centre errors, m.
    pub centre_err: Vec<f64>,
    /// Orientation errors, rad.
    pub theta_err: Vec<f64>,
    /// Outline distances, m.
    pub outline_err: Vec<f64>,
    /// Outliers worth a look, one line each (demo, key-frame, object, what).
    pub notes: Vec<String>,
}

/// Largest distance from the true outline's points to the fitted outline (radially), metres.
pub fn outline_distance(t: &Superellipse, f: &Superellipse) -> f64 {
    t.outline(360).iter().map(|p| f.radial_distance(p[0], p[1]).abs()).fold(0.0, f64::max)
}

impl Score {
    pub fn add(&mut self, name: &str, obs: &Observation, truth: &Truth) {
        for t in truth.hand.iter().filter(|t| t.visible) {
            if let Some(h) = obs.hand.get(t.frame) {
                let e = (h.x - t.x).hypot(h.y - t.y);
                self.hand_sq += e * e;
                self.theta_sq += wrap_angle(h.theta - t.theta).powi(2);
                self.hand_n += 1;
                self.hand_worst = self.hand_worst.max(e);
            }
        }
        self.kf_truth += truth.keyframes.len();
        self.kf_pred += obs.keyframes.len();
        self.kf_found += truth
            .keyframes
            .iter()
            .filter(|&&t| obs.keyframes.iter().any(|&k| k.abs_diff(t) <= 3))
            .count();
        self.kf_correct += obs
            .keyframes
            .iter()
            .filter(|&&k| truth.keyframes.iter().any(|&t| k.abs_diff(t) <= 3))
            .count();
        if obs.keyframes.len() != truth.keyframes.len() {
            self.notes.push(format!(
                "{name}: key-frames {:?} vs truth {:?}",
                obs.keyframes, truth.keyframes
            ));
        }
        for tk in &truth.objects_at_keyframes {
            let Some(ok) = obs
                .objects_at_keyframes
                .iter()
                .filter(|o| o.frame.abs_diff(tk.frame) <= 3)
                .min_by_key(|o| o.frame.abs_diff(tk.frame))
            else {
                self.obj_truth += tk.objects.len();
                continue;
            };
            let mut used = vec![false; ok.objects.len()];
            for t in &tk.objects {
                self.obj_truth += 1;
                let best = ok
                    .objects
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| !used[*i])
                    .map(|(i, o)| (i, (o.pose.x - t.pose.x).hypot(o.pose.y - t.pose.y)))
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                let Some((i, d)) = best.filter(|(_, d)| *d < 0.02) else {
                    self.notes.push(format!(
                        "{name} kf {}: {} not found at ({:.3}, {:.3})",
                        tk.frame, t.id, t.pose.x, t.pose.y
                    ));
                    continue;
                };
                used[i] = true;
                self.obj_found += 1;
                let o = &ok.objects[i];
                let ea = (o.shape.a / t.shape.a - 1.0).abs();
                let eb = (o.shape.b / t.shape.b - 1.0).abs();
                self.a_err.push(ea);
                self.b_err.push(eb);
                self.centre_err.push(d);
                if ea > 0.03 {
                    self.a_bad += 1;
                }
                if eb > 0.03 {
                    self.b_bad += 1;
                }
                if ea > 0.03 || eb > 0.03 {
                    self.notes.push(format!(
                        "{name} kf {}: {} size off (a {:.2} b {:.2} m {:.2} θ {:.1}°, truth {:.2} {:.2} {:.2} {:.1}°; mm; hsv {:.0} {:.2} {:.2})",
                        tk.frame,
                        t.id,
                        o.shape.a * 1e3,
                        o.shape.b * 1e3,
                        o.shape.m,
                        o.pose.theta.to_degrees(),
                        t.shape.a * 1e3,
                        t.shape.b * 1e3,
                        t.shape.m,
                        t.pose.theta.to_degrees(),
                        t.color.h,
                        t.color.s,
                        t.color.v
                    ));
                }
                if d > 0.002 {
                    self.centre_bad += 1;
                    self.notes.push(format!(
                        "{name} kf {}: {} centre off by {:.1} mm (a {:.1} b {:.1} m {:.1} mm/mm/-, truth {:.1} {:.1} {:.1})",
                        tk.frame,
                        t.id,
                        d * 1e3,
                        o.shape.a * 1e3,
                        o.shape.b * 1e3,
                        o.shape.m,
                        t.shape.a * 1e3,
                        t.shape.b * 1e3,
                        t.shape.m
                    ));
                }
                let (ts, os) = (t.superellipse(), o.superellipse());
                if (1.5..=5.0).contains(&t.shape.m) {
                    let em = (o.shape.m / t.shape.m - 1.0).abs();
                    self.m_n += 1;
                    self.m_err.push(em);
                    if em > 0.10 {
                        self.m_bad += 1;
                    }
                } else {
                    let od = outline_distance(&ts, &os);
                    let mut at_truth = o.clone();
                    at_truth.pose = t.pose;
                    let mut turned = at_truth.clone();
                    turned.pose.theta += std::f64::consts::PI;
                    let shape_only = outline_distance(&ts, &at_truth.superellipse())
                        .min(outline_distance(&ts, &turned.superellipse()));
                    if shape_only > 0.0005 {
                        self.outline_shape_bad += 1;
                    }
                    let mut m_only = t.clone();
                    m_only.shape.m = o.shape.m;
                    if outline_distance(&ts, &m_only.superellipse()) > 0.0005 {
                        self.outline_m_bad += 1;
                    }
                    self.outline_n += 1;
                    self.outline_err.push(od);
                    if od > 0.0005 {
                        self.outline_bad += 1;
                    }
                }
                if let Some(p) = t.superellipse().symmetry_period() {
                    let e = angle_diff_mod(o.pose.theta, t.pose.theta, p);
                    self.theta_n += 1;
                    self.theta_err.push(e);
                    if e > 3f64.to_radians() {
                        self.theta_bad += 1;
                    }
                }
            }
            for (o, _) in ok.objects.iter().zip(&used).filter(|(_, u)| !**u) {
                self.phantoms += 1;
                self.notes.push(format!(
                    "{name} kf {}: phantom {} at ({:.3}, {:.3})",
                    ok.frame, o.id, o.pose.x, o.pose.y
                ));
            }
        }
    }

    pub fn hand_rmse(&self) -> f64 {
        (self.hand_sq / self.hand_n.max(1) as f64).sqrt()
    }
    pub fn theta_rmse(&self) -> f64 {
        (self.theta_sq / self.hand_n.max(1) as f64).sqrt()
    }
    pub fn precision(&self) -> f64 {
        self.kf_correct as f64 / self.kf_pred.max(1) as f64
    }
    pub fn recall(&self) -> f64 {
        self.kf_found as f64 / self.kf_truth.max(1) as f64
    }
    pub fn found(&self) -> f64 {
        self.obj_found as f64 / self.obj_truth.max(1) as f64
    }

    pub fn report(&self) -> String {
        let med = |v: &[f64]| {
            let mut s = v.to_vec();
            s.sort_by(|a, b| a.total_cmp(b));
            (
                s.get(s.len() / 2).copied().unwrap_or(0.0),
                s.get(s.len() * 95 / 100).copied().unwrap_or(0.0),
                s.last().copied().unwrap_or(0.0),
            )
        };
        let (a, b, m, c, t, o) = (
            med(&self.a_err),
            med(&self.b_err),
            med(&self.m_err),
            med(&self.centre_err),
            med(&self.theta_err),
            med(&self.outline_err),
        );
        format!(
            "hand RMSE {:.2} mm (worst {:.1} mm), θ RMSE {:.2}° over {} frames\n\
             key-frames precision {:.3} recall {:.3} ({} truth, {} predicted)\n\
             objects found {:.3} ({}/{}), phantoms {}\n\
             a: {} of {} beyond 3 % (median {:.2} %, p95 {:.2} %, max {:.2} %)\n\
             b: {} beyond 3 % (median {:.2} %, p95 {:.2} %, max {:.2} %)\n\
             m: {} of {} beyond 10 % (median {:.1} %, p95 {:.1} %, max {:.1} %)\n\
             outline (m outside [1.5, 5]): {} of {} beyond 0.5 mm (median {:.2} mm, p95 {:.2} mm, max {:.2} mm; {} with the true pose, {} from m alone)\n\
             centre: {} beyond 2 mm (median {:.2} mm, p95 {:.2} mm, max {:.2} mm)\n\
             θ: {} of {} beyond 3° (median {:.2}°, p95 {:.2}°, max {:.2}°)",
            self.hand_rmse() * 1e3,
            self.hand_worst * 1e3,
            self.theta_rmse().to_degrees(),
            self.hand_n,
            self.precision(),
            self.recall(),
            self.kf_truth,
            self.kf_pred,
            self.found(),
            self.obj_found,
            self.obj_truth,
            self.phantoms,
            self.a_bad,
            self.obj_found,
            a.0 * 100.0,
            a.1 * 100.0,
            a.2 * 100.0,
            self.b_bad,
            b.0 * 100.0,
            b.1 * 100.0,
            b.2 * 100.0,
            self.m_bad,
            self.m_n,
            m.0 * 100.0,
            m.1 * 100.0,
            m.2 * 100.0,
            self.outline_bad,
            self.outline_n,
            o.0 * 1e3,
            o.1 * 1e3,
            o.2 * 1e3,
            self.outline_shape_bad,
            self.outline_m_bad,
            self.centre_bad,
            c.0 * 1e3,
            c.1 * 1e3,
            c.2 * 1e3,
            self.theta_bad,
            self.theta_n,
            t.0.to_degrees(),
            t.1.to_degrees(),
            t.2.to_degrees(),
        )
    }
}

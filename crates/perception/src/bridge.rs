//! Bridging the frames where the hand was not seen: linear interpolation of position and of
//! the (unwrapped) orientation between the nearest seen frames, held constant before the first
//! and after the last. Pure Rust.

use super::observation::HandSample;
use mimesis_core::geom::wrap_angle;

/// Fills the samples with `visible == false` in place. Returns the number of seen samples;
/// with none there is nothing to bridge from and the samples are left as they are.
pub fn bridge(samples: &mut [HandSample]) -> usize {
    let seen: Vec<usize> = (0..samples.len()).filter(|&i| samples[i].visible).collect();
    let (Some(&first), Some(&last)) = (seen.first(), seen.last()) else {
        return 0;
    };
    let (f, l) = (samples[first], samples[last]);
    for s in &mut samples[..first] {
        (s.x, s.y, s.theta) = (f.x, f.y, f.theta);
    }
    for s in &mut samples[last + 1..] {
        (s.x, s.y, s.theta) = (l.x, l.y, l.theta);
    }
    for w in seen.windows(2) {
        let (i, j) = (w[0], w[1]);
        if j == i + 1 {
            continue;
        }
        let (p, q) = (samples[i], samples[j]);
        let dth = wrap_angle(q.theta - p.theta);
        for (k, s) in samples.iter_mut().enumerate().take(j).skip(i + 1) {
            let t = (k - i) as f64 / (j - i) as f64;
            s.x = p.x + t * (q.x - p.x);
            s.y = p.y + t * (q.y - p.y);
            s.theta = wrap_angle(p.theta + t * dth);
        }
    }
    seen.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(frame: usize, x: f64, theta: f64, visible: bool) -> HandSample {
        HandSample { frame, x, y: 0.5, theta, visible }
    }

    #[test]
    fn interpolates_across_gaps_and_wraps_angles() {
        let mut v = vec![
            s(0, 0.0, 0.0, false),
            s(1, 0.1, 3.0, true),
            s(2, 0.0, 0.0, false),
            s(3, 0.0, 0.0, false),
            s(4, 0.4, -3.0, true),
            s(5, 0.0, 0.0, false),
        ];
        assert_eq!(bridge(&mut v), 2);
        assert_eq!(v[0].x, 0.1);
        assert!((v[2].x - 0.2).abs() < 1e-12 && (v[3].x - 0.3).abs() < 1e-12);
        // 3.0 → −3.0 goes the short way, through π.
        assert!(v[2].theta.abs() > 3.0 && v[3].theta.abs() > 3.0);
        assert_eq!(v[5].x, 0.4);
        let mut none = vec![s(0, 0.0, 0.0, false)];
        assert_eq!(bridge(&mut none), 0);
    }
}

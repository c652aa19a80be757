//! Timing of a move from rest to rest: the minimum-jerk profile (Flash & Hogan 1985), the
//! bell-shaped speed of a human reach, which the teacher performs, the synthetic training
//! motions imitate and the robot's legs follow.
//!
//! Time is normalised: `τ = t / T` for a move of duration `T`, from `τ = 0` (start) to `τ = 1`
//! (end). The profile is the fraction `s(τ)` of the way covered, so a move from `p` to `q`
//! is at `p + (q − p) · s(τ)`; its derivatives are per unit of normalised time (divide by `T`
//! for per second).

/// Peak of [`min_jerk_rate`] (at `τ = ½`): a minimum-jerk move's top speed is 15/8 = 1.875
/// times its mean speed, so a move of length `L` under a speed limit `v` takes at least
/// `1.875 · L / v`.
pub const MIN_JERK_PEAK_RATE: f64 = 1.875;

/// The minimum-jerk position profile `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`: the fraction of the way
/// covered at normalised time `τ`. `s(0) = 0`, `s(1) = 1`, with zero speed and acceleration at
/// both ends. `τ` outside `[0, 1]` is clamped (at rest before the start and after the end), so
/// sub-movements can be timed on a shared clock.
pub fn min_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    // This evaluation order is the one the teacher's demos and the checked-in kb were made
    // with: another order differs in the last bit and would change them.
    t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
}

/// The profile's rate `ds/dτ = 30τ²(1 − τ)²` (per unit of normalised time; 0 outside
/// `[0, 1]`).
pub fn min_jerk_rate(tau: f64) -> f64 {
    if !(0.0..=1.0).contains(&tau) {
        return 0.0;
    }
    let u = tau * (1.0 - tau);
    30.0 * u * u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_at_rest_and_symmetric() {
        assert_eq!(min_jerk(0.0), 0.0);
        assert_eq!(min_jerk(1.0), 1.0);
        assert_eq!(min_jerk(0.5), 0.5);
        assert_eq!(min_jerk(-0.3), 0.0);
        assert_eq!(min_jerk(1.7), 1.0);
        assert_eq!(min_jerk_rate(0.0), 0.0);
        assert_eq!(min_jerk_rate(1.0), 0.0);
        assert_eq!(min_jerk_rate(1.5), 0.0);
        for i in 0..=100 {
            let t = i as f64 / 100.0;
            assert!((min_jerk(t) + min_jerk(1.0 - t) - 1.0).abs() < 1e-12, "τ = {t}");
        }
    }

    #[test]
    fn matches_the_polynomial_and_its_derivative() {
        for i in 1..100 {
            let t = i as f64 / 100.0;
            let s = 10.0 * t.powi(3) - 15.0 * t.powi(4) + 6.0 * t.powi(5);
            assert!((min_jerk(t) - s).abs() < 1e-12, "τ = {t}");
            let h = 1e-6;
            let numeric = (min_jerk(t + h) - min_jerk(t - h)) / (2.0 * h);
            assert!((min_jerk_rate(t) - numeric).abs() < 1e-6, "τ = {t}");
            assert!(min_jerk(t) > min_jerk(t - 0.01), "increasing at τ = {t}");
        }
    }

    #[test]
    fn peak_rate_is_at_the_middle() {
        assert!((min_jerk_rate(0.5) - MIN_JERK_PEAK_RATE).abs() < 1e-12);
        let top = (0..=1000).map(|i| min_jerk_rate(i as f64 / 1000.0)).fold(0.0, f64::max);
        assert!((top - MIN_JERK_PEAK_RATE).abs() < 1e-12);
    }
}

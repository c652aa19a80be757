//! Accuracy of the closed-form IK over random configurations, and reachability of the whole
//! table with the tool pointing down (run in release: `cargo test --release --test motor -- ik`).

use mimesis::geom::wrap_angle;
use mimesis::motor::{Config, Robot, ToolPose};
use rand::{Rng, SeedableRng};

/// Position error (m) and rotation error (rad, angle of R_aᵀ R_b) between two FK results.
fn pose_error(r: &Robot, a: &Config, b: &Config) -> (f64, f64) {
    let fa = r.fk(a);
    let fb = r.fk(b);
    let dp = (fa.translation.vector - fb.translation.vector).norm();
    let dr = fa.rotation.angle_to(&fb.rotation);
    (dp, dr)
}

#[test]
fn hundred_thousand_random_configurations() {
    let r = Robot::puma560();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20061);
    let (lo, hi) = (*r.lower(), *r.upper());
    let (mut worst_p, mut worst_r, mut worst_q) = (0.0f64, 0.0f64, 0.0f64);
    let mut total = 0usize;
    for _ in 0..100_000 {
        let q: Config = std::array::from_fn(|i| rng.gen_range(lo[i]..hi[i]));
        let sols = r.ik(&r.fk(&q), &[0.0; 6]).expect("a configuration's own pose is reachable");
        total += sols.len();
        let mut found = f64::INFINITY;
        for s in &sols {
            let (dp, dr) = pose_error(&r, &s.q, &q);
            worst_p = worst_p.max(dp);
            worst_r = worst_r.max(dr);
            assert_eq!(s.within_limits, r.within_limits(&s.q, 1e-10));
            let d = (0..6).map(|i| wrap_angle(s.q[i] - q[i]).abs()).fold(0.0, f64::max);
            found = found.min(d);
        }
        // The generating configuration is among the solutions (mod 2π: joint 6 spans more than
        // a turn, so an angle can have two representatives within the limits).
        worst_q = worst_q.max(found);
        assert!(found < 1e-6, "q = {q:?} not among {:?}", sols.as_slice());
        // And the nearest solution to it is itself, representative included.
        let near = r.ik_nearest(&r.fk(&q), &q).unwrap();
        assert!((0..6).all(|i| (near.q[i] - q[i]).abs() < 1e-6), "{q:?} -> {:?}", near.q);
    }
    eprintln!(
        "100000 configurations, {total} solutions: worst position error {worst_p:.2e} m, \
         rotation {worst_r:.2e} rad, generating configuration recovered to {worst_q:.2e} rad"
    );
    assert!(worst_p < 1e-9 && worst_r < 1e-9, "{worst_p} m, {worst_r} rad");
}

#[test]
fn whole_table_reachable_pointing_down_at_any_yaw() {
    let r = Robot::puma560();
    let mut worst_margin = f64::INFINITY;
    let mut checked = 0;
    for ix in 0..=24 {
        for iy in 0..=16 {
            let (x, y) = (1.2 * ix as f64 / 24.0, 0.8 * iy as f64 / 16.0);
            for h in [0.0, 0.03, 0.06, 0.09, 0.12] {
                for k in 0..24 {
                    let yaw = -std::f64::consts::PI + std::f64::consts::TAU * k as f64 / 24.0;
                    let pose = ToolPose::new(x, y, h, yaw);
                    let sols = r
                        .ik(&r.flange_for(&pose), &[0.0; 6])
                        .unwrap_or_else(|e| panic!("({x}, {y}, {h}, {yaw}): {e}"));
                    let best = sols
                        .iter()
                        .filter(|s| s.within_limits)
                        .map(|s| {
                            (0..6)
                                .map(|i| (s.q[i] - r.lower()[i]).min(r.upper()[i] - s.q[i]))
                                .fold(f64::INFINITY, f64::min)
                        })
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!(best >= 0.0, "({x}, {y}, {h}, {yaw}): no solution within limits");
                    worst_margin = worst_margin.min(best);
                    checked += 1;
                }
            }
        }
    }
    eprintln!("{checked} table poses reachable; worst joint-limit margin {worst_margin:.3} rad");
}

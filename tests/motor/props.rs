//! Property tests: the robot-file and poses-file parsers never panic on random or mutated
//! input; no joint trajectory exceeds a velocity limit.

use std::path::Path;

use mimesis::motor::batch::{parse_poses, solve_batch};
use mimesis::motor::primitives::{pick_and_place, MotionParams};
use mimesis::motor::robot::PUMA560_JSON;
use mimesis::motor::{plan_pick_and_place, plan_trajectory, Robot, SamplingParams};
use mimesis::scene::Pose;
use proptest::prelude::*;

/// The built-in robot file with one byte range replaced by `insert`.
fn mutate(base: &str, at: usize, len: usize, insert: &str) -> String {
    let bytes = base.as_bytes();
    let at = at % bytes.len();
    let end = (at + len).min(bytes.len());
    let mut v = bytes[..at].to_vec();
    v.extend_from_slice(insert.as_bytes());
    v.extend_from_slice(&bytes[end..]);
    String::from_utf8_lossy(&v).into_owned()
}

const POSES: &str = r#"{"version": 1, "poses": [{"pose_index": 0, "T": [[1,0,0,0.45],[0,1,0,-0.15],[0,0,1,1.1],[0,0,0,1]]}, {"pose_index": 1, "T": [[0,-1,0,0.3],[1,0,0,0.2],[0,0,1,0.9],[0,0,0,1]]}]}"#;

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn robot_parser_never_panics_on_random_text(s in "\\PC{0,200}") {
        let _ = Robot::from_json_str(&s, Path::new("r.json"));
    }

    #[test]
    fn robot_parser_never_panics_on_mutated_files(
        at in 0usize..4000, len in 0usize..12,
        insert in prop::sample::select(vec!["", "-", "1e308", "NaN", "0", "null", "[]", "{", "\"", ",", "9", "-1e-300", "3.14159"]),
    ) {
        let text = mutate(PUMA560_JSON, at, len, insert);
        if let Ok(r) = Robot::from_json_str(&text, Path::new("r.json")) {
            // Whatever it accepted must be usable.
            let q = r.home();
            prop_assert!(r.fk(&q).translation.vector.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn poses_parser_never_panics(s in "\\PC{0,200}") {
        if let Ok(p) = parse_poses(&s) {
            let _ = solve_batch(&Robot::puma560(), &p);
        }
    }

    #[test]
    fn poses_parser_never_panics_on_mutated_files(
        at in 0usize..400, len in 0usize..8,
        insert in prop::sample::select(vec!["", "-", "1e308", "0", "null", "[]", "{", "\"", ",", "9", "-1e-300", "[[1]]", "true"]),
    ) {
        let text = mutate(POSES, at, len, insert);
        if let Ok(p) = parse_poses(&text) {
            let rep = solve_batch(&Robot::puma560(), &p);
            prop_assert_eq!(rep.version, 1);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Random pick-and-place tasks anywhere an object can lie on the table (its centre at
    /// least 2 cm from the edges; at the very corner the path needs a branch flip): every point
    /// of the joint trajectory lies within the joint limits and no joint moves faster than its
    /// limit.
    #[test]
    fn trajectories_respect_velocity_limits(
        ox in 0.02f64..1.18, oy in 0.02f64..0.78, ot in -3.2f64..3.2,
        tx in 0.02f64..1.18, ty in 0.02f64..0.78, tt in -3.2f64..3.2,
        speed in 0.05f64..0.6,
    ) {
        let r = Robot::puma560();
        let q0 = r.home();
        let params = MotionParams { max_speed: speed, max_yaw_rate: 3.0 * speed / 0.15, ..MotionParams::default() };
        let sampling = SamplingParams { motion: params, ..SamplingParams::default() };
        let (object, target) = (Pose { x: ox, y: oy, theta: ot }, Pose { x: tx, y: ty, theta: tt });
        // The single least-rotation plan may be refused (a branch flip), never made too fast.
        let plan = pick_and_place(r.tool_pose(&q0), &object, &target, r.gripper(), &params);
        if let Ok(t) = plan_trajectory(&r, &q0, &plan, &sampling) {
            check_speeds(&r, &t)?;
        }
        // The planner, trying the plan's free choices, finds one anywhere on the table.
        let t = plan_pick_and_place(&r, &q0, &object, &target, &sampling)
            .map_err(|e| TestCaseError::fail(e.to_string()))?
            .trajectory;
        check_speeds(&r, &t)?;
    }
}

fn check_speeds(r: &Robot, t: &mimesis::motor::JointTrajectory) -> Result<(), TestCaseError> {
    {
        let vmax = r.max_velocity();
        for k in 1..t.points.len() {
            let dt =
                t.points[k].time_from_start.as_secs() - t.points[k - 1].time_from_start.as_secs();
            let (a, b) = (t.q(k - 1), t.q(k));
            prop_assert!(r.within_limits(b.try_into().unwrap(), 1e-9));
            for j in 0..6 {
                prop_assert!(
                    (b[j] - a[j]).abs() / dt <= vmax[j] * (1.0 + 1e-6),
                    "joint {} at point {}",
                    j + 1,
                    k
                );
                prop_assert!(t.points[k].velocities[j].abs() <= vmax[j] * (1.0 + 1e-6));
            }
        }
    }
    Ok(())
}

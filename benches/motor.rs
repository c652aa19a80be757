//! Motor benchmarks (divan): forward kinematics, all-eight-solution IK, and planning a 10 s
//! trajectory for the DH PUMA; FK and IK per pose for each shipped URDF arm (UR5e: closed
//! form of three parallel axes; the PUMA as URDF: the spherical-wrist closed form; Panda:
//! numerical, first and all solutions). Run:
//! `cargo bench --bench motor`.

use divan::black_box;
use mimesis::motor::primitives::{MotionParams, Segment};
use mimesis::motor::{
    load_chain, plan_trajectory, Chain, ChainSolver, Config, Frame, Robot, SamplingParams,
    ToolPose, Xform,
};
use rand::{Rng, SeedableRng};

fn main() {
    divan::main();
}

fn configs(n: usize) -> Vec<Config> {
    let r = Robot::puma560();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    (0..n).map(|_| std::array::from_fn(|i| rng.gen_range(r.lower()[i]..r.upper()[i]))).collect()
}

/// FK to the flange as a rotation matrix + translation (the IK's input type).
#[divan::bench]
fn fk_frame(b: divan::Bencher) {
    let r = Robot::puma560();
    let qs = configs(1024);
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) & 1023;
        black_box(r.fk_frame(black_box(&qs[i])))
    });
}

/// FK to an `Isometry3` (adds the rotation-matrix → quaternion conversion).
#[divan::bench]
fn fk_isometry(b: divan::Bencher) {
    let r = Robot::puma560();
    let qs = configs(1024);
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) & 1023;
        black_box(r.fk(black_box(&qs[i])))
    });
}

/// All distinct IK solutions (8 for a generic pose), shifted into the limits.
#[divan::bench]
fn ik_all_eight(b: divan::Bencher) {
    let r = Robot::puma560();
    let poses: Vec<Frame> = configs(1024).iter().map(|q| r.fk_frame(q)).collect();
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) & 1023;
        black_box(r.ik_frame(black_box(&poses[i]), &[0.0; 6]).unwrap())
    });
}

/// All solutions from an `Isometry3` (adds the quaternion → matrix conversion).
#[divan::bench]
fn ik_all_eight_isometry(b: divan::Bencher) {
    let r = Robot::puma560();
    let poses: Vec<_> = configs(1024).iter().map(|q| r.fk(q)).collect();
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) & 1023;
        black_box(r.ik(black_box(&poses[i]), &[0.0; 6]).unwrap())
    });
}

/// A 10 s joint trajectory at 100 Hz (1000 samples, each an IK + branch check): a square
/// circuit over the table with turns, timed so the legs add up to 10 s.
#[divan::bench(sample_count = 20)]
fn trajectory_10s(b: divan::Bencher) {
    let r = Robot::puma560();
    let q0 = r.home();
    let from = r.tool_pose(&q0);
    let corners = [
        ToolPose::new(0.35, 0.25, 0.08, 0.5),
        ToolPose::new(0.85, 0.25, 0.08, 1.0),
        ToolPose::new(0.85, 0.55, 0.08, 0.5),
        ToolPose::new(0.35, 0.55, 0.08, 0.0),
    ];
    let mut waypoints = vec![from];
    waypoints.extend(corners);
    waypoints.push(from);
    let plan = vec![Segment {
        primitive: mimesis::motor::Primitive::Transfer,
        waypoints,
        gripper: None,
        dwell: 0.0,
    }];
    let params = SamplingParams {
        motion: MotionParams { max_speed: 0.36, ..MotionParams::default() },
        ..SamplingParams::default()
    };
    let t = plan_trajectory(&r, &q0, &plan, &params).unwrap();
    eprintln!("trajectory_10s: {} points, {:.2} s", t.points.len(), t.duration());
    b.bench_local(|| black_box(plan_trajectory(&r, &q0, black_box(&plan), &params).unwrap()));
}

fn urdf_chain(name: &str) -> Chain {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("kb/robots").join(name);
    load_chain(&path, None, None).unwrap()
}

/// Random configurations within the limits (±π for wider joints) and their tip poses.
fn urdf_cases(c: &Chain, n: usize) -> (Vec<Vec<f64>>, Vec<Xform>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
    let qs: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            c.joints.iter().map(|j| rng.gen_range(j.lower.max(-3.1)..j.upper.min(3.1))).collect()
        })
        .collect();
    let poses = qs.iter().map(|q| c.fk_xform(q)).collect();
    (qs, poses)
}

/// FK of each shipped URDF arm to its default tip (rotation matrix + translation).
#[divan::bench(args = ["ur5e.urdf", "panda.urdf", "puma560.urdf"])]
fn urdf_fk(b: divan::Bencher, name: &str) {
    let c = urdf_chain(name);
    let (qs, _) = urdf_cases(&c, 1024);
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) & 1023;
        black_box(c.fk_xform(black_box(&qs[i])))
    });
}

/// Every solution of a pose in closed form: the UR5e (three parallel axes) and the PUMA as
/// URDF (spherical wrist), up to eight, each verified by FK.
#[divan::bench(args = ["ur5e.urdf", "puma560.urdf"])]
fn urdf_ik_all_closed_form(b: divan::Bencher, name: &str) {
    let solver = ChainSolver::new(urdf_chain(name));
    let (_, poses) = urdf_cases(solver.chain(), 1024);
    let seed = solver.chain().mid_configuration();
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) & 1023;
        black_box(solver.ik_xform(black_box(&poses[i]), &seed).ok())
    });
}

/// Every solution of a Panda pose, numerically (up to 8 distinct from up to 40 seeds).
#[divan::bench(sample_count = 30)]
fn urdf_ik_all_numeric_panda(b: divan::Bencher) {
    let solver = ChainSolver::new(urdf_chain("panda.urdf"));
    let (_, poses) = urdf_cases(solver.chain(), 256);
    let seed = solver.chain().mid_configuration();
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) & 255;
        black_box(solver.ik_xform(black_box(&poses[i]), &seed).ok())
    });
}

/// The first solution the solver finds (numerical: the first seed that converges, seeded at
/// the middle of the limits).
#[divan::bench(args = ["ur5e.urdf", "panda.urdf", "puma560.urdf"])]
fn urdf_ik_first(b: divan::Bencher, name: &str) {
    let solver = ChainSolver::new(urdf_chain(name));
    let (_, poses) = urdf_cases(solver.chain(), 1024);
    let seed = solver.chain().mid_configuration();
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) & 1023;
        black_box(solver.ik_first(black_box(&poses[i]), &seed).ok())
    });
}

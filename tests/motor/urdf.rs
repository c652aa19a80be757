//! Arms from URDF: FK against independent formulas (the manufacturers' DH tables, a plain
//! product of 4×4 matrices), the closed form and the numerical IK over random poses, and bad
//! files refused with the element named (never a panic).

use mimesis::motor::ik::numeric::{pose_error, NumericOptions};
use mimesis::motor::{load_chain, Chain, ChainSolver, Method, Robot, UrdfError, UrdfTree, Xform};
use nalgebra::{Matrix4, Rotation3, Unit, Vector3};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::path::Path;

fn robot_file(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("kb/robots").join(name)
}

fn chain(name: &str) -> Chain {
    load_chain(&robot_file(name), None, None).unwrap()
}

fn rz(t: f64) -> Matrix4<f64> {
    Matrix4::new_rotation(Vector3::z() * t)
}
fn rx(t: f64) -> Matrix4<f64> {
    Matrix4::new_rotation(Vector3::x() * t)
}
fn tr(x: f64, y: f64, z: f64) -> Matrix4<f64> {
    Matrix4::new_translation(&Vector3::new(x, y, z))
}

/// UR5e, Universal Robots' standard DH table.
fn ur5e_dh(q: &[f64]) -> Matrix4<f64> {
    let d = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996];
    let a = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0];
    let al = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    (0..6).fold(Matrix4::<f64>::identity(), |t, i| {
        t * rz(q[i]) * tr(0.0, 0.0, d[i]) * tr(a[i], 0.0, 0.0) * rx(al[i])
    })
}

/// Panda, Franka's modified (Craig) DH table, flange, then the hand's TCP.
fn panda_mdh(q: &[f64]) -> Matrix4<f64> {
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088, 0.0];
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0, 0.107];
    let al = [0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, 0.0];
    let t = (0..8).fold(Matrix4::<f64>::identity(), |t, i| {
        let th = q.get(i).copied().unwrap_or(0.0);
        t * rx(al[i]) * tr(a[i], 0.0, 0.0) * rz(th) * tr(0.0, 0.0, d[i])
    });
    t * rz(-FRAC_PI_4) * tr(0.0, 0.0, 0.1034)
}

fn random_q(c: &Chain, rng: &mut impl Rng) -> Vec<f64> {
    c.joints.iter().map(|j| rng.gen_range(j.lower.max(-7.0)..j.upper.min(7.0))).collect()
}

fn max_diff(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).abs().max()
}

/// The Panda as a simulator's package ships it (tests/data/urdf/SOURCES.md): a hand with two
/// sliding fingers after the seventh joint. The default chain is the arm up to the hand (the
/// fingers fork off there), and its FK is Franka's published table.
#[test]
fn a_third_party_panda_with_fingers_is_the_arm_up_to_its_hand() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/franka_panda/panda.urdf");
    let c = load_chain(&path, None, None).unwrap();
    assert_eq!(
        (c.base_link.as_str(), c.tip_link.as_str(), c.dof()),
        ("panda_link0", "panda_hand", 7)
    );
    let names: Vec<String> = (1..=7).map(|i| format!("panda_joint{i}")).collect();
    assert_eq!(c.joint_names(), names);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(16);
    let mut worst = 0.0f64;
    for _ in 0..500 {
        let q = random_q(&c, &mut rng);
        let tcp = c.fk(&q).to_homogeneous() * tr(0.0, 0.0, 0.1034);
        worst = worst.max(max_diff(&tcp, &panda_mdh(&q)));
    }
    // The file writes −π/4 to 12 digits.
    assert!(worst < 1e-9, "largest FK difference {worst:e}");
    // A finger is still a tip one can ask for.
    assert_eq!(load_chain(&path, None, Some("panda_leftfinger")).unwrap().dof(), 8);
}

#[test]
fn fk_equals_the_published_tables() {
    let (ur, panda, puma) = (chain("ur5e.urdf"), chain("panda.urdf"), Robot::puma560());
    let puma_urdf = load_chain(&robot_file("puma560.urdf"), None, Some("flange")).unwrap();
    assert_eq!((ur.dof(), panda.dof(), puma_urdf.dof()), (6, 7, 6));
    assert_eq!((ur.tip_link.as_str(), panda.tip_link.as_str()), ("tool0", "panda_hand_tcp"));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        let q = random_q(&ur, &mut rng);
        worst = worst.max(max_diff(&ur.fk(&q).to_homogeneous(), &ur5e_dh(&q)));
        let q = random_q(&panda, &mut rng);
        worst = worst.max(max_diff(&panda.fk(&q).to_homogeneous(), &panda_mdh(&q)));
        let q = random_q(&puma_urdf, &mut rng);
        let qa: [f64; 6] = std::array::from_fn(|i| q[i]);
        worst =
            worst.max(max_diff(&puma_urdf.fk(&q).to_homogeneous(), &puma.fk(&qa).to_homogeneous()));
    }
    assert!(worst < 1e-12, "largest FK difference {worst:e}");
}

#[test]
fn ur5e_closed_form_gives_all_eight_with_the_generator() {
    let solver = ChainSolver::new(chain("ur5e.urdf"));
    assert_eq!(solver.method(), Method::Parallel);
    let c = solver.chain().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
    let opts = NumericOptions { max_seeds: 60, ..NumericOptions::default() };
    let numeric_only = |t: &Xform, q: &[f64]| mimesis::motor::ik::numeric::solve(&c, t, q, &opts);
    let (mut eight, mut cross_checked, mut worst) = (0, 0, (0.0f64, 0.0f64));
    for _ in 0..3000 {
        let q: Vec<f64> = (0..6).map(|_| rng.gen_range(-3.1..3.1)).collect();
        let t = c.fk_xform(&q);
        let sols = solver.ik_xform(&t, &q).unwrap().solutions;
        assert!(sols.len() <= 8);
        eight += usize::from(sols.len() == 8);
        for s in &sols {
            assert!(s.position_error <= 1e-9 && s.rotation_error <= 1e-9, "{s:?}");
            // The closed form checks itself by its DH model's FK from its own sines and
            // cosines; the chain's FK of the joint values returned agrees.
            let e = pose_error(&c.fk_xform(&s.q), &t);
            let (ep, er) = (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm());
            assert!(ep <= 1e-9 && er <= 1e-9, "{s:?}: chain FK {ep:e} m, {er:e} rad");
            worst = (worst.0.max(ep), worst.1.max(er));
        }
        let back = sols.iter().any(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-7));
        assert!(back, "the generating configuration {q:?} is missing");
        // Fewer than eight: the numerical solver from 60 seeds finds no other one.
        if sols.len() < 8 && cross_checked < 20 {
            cross_checked += 1;
            let same = |a: &[f64], b: &[f64]| {
                a.iter().zip(b).all(|(x, y)| mimesis::geom::wrap_angle(x - y).abs() < 1e-6)
            };
            for n in numeric_only(&t, &q).unwrap() {
                assert!(sols.iter().any(|s| same(&s.q, &n.q)), "{:?} not among {sols:?}", n.q);
            }
        }
    }
    // Measured: 2327 of 3000 random configurations' poses have all eight within reach.
    assert!(eight > 2000, "only {eight} of 3000 poses had eight solutions");
    eprintln!(
        "UR5e closed form: {eight} of 3000 with eight; worst by the chain's FK {:e} m, {:e} rad",
        worst.0, worst.1
    );
}

#[test]
fn panda_numerical_solves_random_reachable_poses() {
    let solver = ChainSolver::new(chain("panda.urdf"));
    assert_eq!(solver.method(), Method::Numeric);
    let c = solver.chain().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut solved, n) = (0, 300);
    for _ in 0..n {
        let q = random_q(&c, &mut rng);
        let t = c.fk_xform(&q);
        if let Ok(s) = solver.ik_first(&t, &c.mid_configuration()) {
            assert!(s.position_error <= 1e-9 && s.rotation_error <= 1e-9);
            let e = pose_error(&c.fk_xform(&s.q), &t);
            assert!(e.norm() < 2e-9);
            solved += 1;
        }
    }
    assert!(solved * 1000 >= n * 995, "{solved} of {n}");
    // All solutions: several distinct ones for a redundant arm.
    let q = c.mid_configuration();
    let all = solver.ik_xform(&c.fk_xform(&q), &q).unwrap();
    assert!(all.solutions.len() >= 2, "{}", all.solutions.len());
    let best = all.best_for(&c, &q).unwrap();
    assert!(best.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6), "{best:?}");
}

#[test]
fn unreachable_poses_say_why() {
    for name in ["ur5e.urdf", "panda.urdf"] {
        let solver = ChainSolver::new(chain(name));
        let far = Xform { p: Vector3::new(3.0, 0.0, 0.5), ..Xform::identity() };
        let seed = solver.chain().mid_configuration();
        let e = solver.ik_xform(&far, &seed).unwrap_err();
        assert!(e.to_string().contains("out of reach"), "{name}: {e}");
    }
}

#[test]
fn bad_files_exit_with_the_element() {
    let text = std::fs::read_to_string(robot_file("ur5e.urdf")).unwrap();
    let p = Path::new("ur5e.urdf");
    let e = UrdfTree::parse(&text, p).unwrap().chain(None, Some("tool9")).unwrap_err();
    assert!(
        matches!(e, UrdfError::NoSuchLink { .. }) && e.to_string().contains("wrist_3_link"),
        "{e}"
    );
    let e = UrdfTree::parse(&text.replace("0.1333", "nan"), p).unwrap_err();
    assert!(
        e.to_string().contains("wrist_2_joint") && e.to_string().contains("<origin xyz>"),
        "{e}"
    );
    // A mesh that does not exist is not read.
    let meshed = text.replace(
        "<link name=\"wrist_1_link\"/>",
        "<link name=\"wrist_1_link\"><visual><geometry><mesh filename=\"package://ur/none.dae\"/></geometry></visual><collision><geometry><mesh filename=\"/no/such.stl\"/></geometry></collision></link>",
    );
    assert_eq!(UrdfTree::parse(&meshed, p).unwrap().chain(None, None).unwrap().dof(), 6);
}

/// A random serial chain as URDF text, and its FK written as a plain product of 4×4 matrices.
fn random_chain_text(joints: &[([f64; 6], [f64; 3], u8)]) -> String {
    let mut s = String::from("<robot name=\"r\">\n<link name=\"l0\"/>\n");
    for (i, (o, a, kind)) in joints.iter().enumerate() {
        let kind = ["revolute", "continuous", "prismatic", "fixed"][*kind as usize % 4];
        s += &format!(
            "<link name=\"l{n}\"/>\n<joint name=\"j{n}\" type=\"{kind}\"><parent link=\"l{i}\"/><child link=\"l{n}\"/><origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/><limit lower=\"-3\" upper=\"3\" velocity=\"1\" effort=\"1\"/></joint>\n",
            o[0], o[1], o[2], o[3], o[4], o[5], a[0], a[1], a[2], n = i + 1
        );
    }
    s + "</robot>\n"
}

fn reference_fk(joints: &[([f64; 6], [f64; 3], u8)], q: &[f64]) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    let mut k = 0;
    for (o, a, kind) in joints {
        let origin =
            tr(o[0], o[1], o[2]) * Rotation3::from_euler_angles(o[3], o[4], o[5]).to_homogeneous();
        t *= origin;
        let axis = Unit::new_normalize(Vector3::new(a[0], a[1], a[2]));
        match kind % 4 {
            0 | 1 => {
                t *= Rotation3::from_axis_angle(&axis, q[k]).to_homogeneous();
                k += 1;
            }
            2 => {
                t *= Matrix4::new_translation(&(axis.into_inner() * q[k]));
                k += 1;
            }
            _ => {}
        }
    }
    t
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn fk_of_random_chains_equals_the_matrix_product(
        joints in prop::collection::vec((prop::array::uniform6(-2.0f64..2.0), prop::array::uniform3(0.1f64..1.0), 0u8..4), 1..9),
        q in prop::collection::vec(-3.0f64..3.0, 9),
    ) {
        let text = random_chain_text(&joints);
        let tree = UrdfTree::parse(&text, Path::new("r.urdf")).unwrap();
        let tip = format!("l{}", joints.len());
        match tree.chain(None, Some(&tip)) {
            Ok(c) => {
                let a = c.fk(&q[..c.dof()]).to_homogeneous();
                let b = reference_fk(&joints, &q);
                prop_assert!(max_diff(&a, &b) < 1e-9, "{} vs {}", a, b);
            }
            Err(UrdfError::NoJoint { .. }) => prop_assert!(joints.iter().all(|j| j.2 % 4 == 3)),
            Err(e) => prop_assert!(false, "{}", e),
        }
    }

    #[test]
    fn damaged_files_are_refused_not_panicked_on(cut in 0usize..4000, len in 0usize..40, junk in "[<>/=\" a-z0-9.]{0,8}") {
        let text = std::fs::read_to_string(robot_file("ur5e.urdf")).unwrap();
        let cut = cut.min(text.len());
        let end = (cut + len).min(text.len());
        if text.is_char_boundary(cut) && text.is_char_boundary(end) {
            let damaged = format!("{}{}{}", &text[..cut], junk, &text[end..]);
            if let Ok(tree) = UrdfTree::parse(&damaged, Path::new("d.urdf")) {
                let _ = tree.chain(None, None);
            }
        }
    }
}

/// The numerical solver's success rate and speed on 10 000 random reachable Panda poses
/// (`cargo test --release --test motor -- --ignored panda_rate --nocapture`; figures in
/// docs/motor.md).
#[test]
#[ignore]
fn panda_rate() {
    let solver = ChainSolver::new(chain("panda.urdf"));
    let c = solver.chain().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let n = 10_000;
    let cases: Vec<(Vec<f64>, Xform)> = (0..n)
        .map(|_| {
            let q = random_q(&c, &mut rng);
            let t = c.fk_xform(&q);
            (q, t)
        })
        .collect();
    let seed = c.mid_configuration();
    let start = std::time::Instant::now();
    let mut failures = Vec::new();
    let mut worst = (0.0f64, 0.0f64);
    for (q, t) in &cases {
        match solver.ik_first(t, &seed) {
            Ok(s) => worst = (worst.0.max(s.position_error), worst.1.max(s.rotation_error)),
            Err(e) => failures.push((q.clone(), e.to_string())),
        }
    }
    let per_pose = start.elapsed().as_secs_f64() / n as f64;
    let start = std::time::Instant::now();
    let mut total = 0;
    for (_, t) in cases.iter().take(1000) {
        total += solver.ik_xform(t, &seed).map_or(0, |s| s.solutions.len());
    }
    let all_per_pose = start.elapsed().as_secs_f64() / 1000.0;
    eprintln!(
        "panda: {} of {n} solved ({:.2} %), first solution {:.1} µs/pose, worst residual {:.1e} m {:.1e} rad; all solutions {:.0} µs/pose, {:.2} per pose",
        n - failures.len(),
        100.0 * (n - failures.len()) as f64 / n as f64,
        per_pose * 1e6,
        worst.0,
        worst.1,
        all_per_pose * 1e6,
        total as f64 / 1000.0
    );
    for (q, e) in failures.iter().take(10) {
        eprintln!("  failed: q = {q:?}: {e}");
    }
    assert!(failures.len() * 1000 <= n * 5);
}

#[test]
fn the_puma_urdf_gets_the_spherical_closed_form_and_flipped_axes_are_still_recognised() {
    let solver = ChainSolver::new(chain("puma560.urdf"));
    assert_eq!(solver.method(), Method::Spherical);
    let c = solver.chain().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(560);
    for _ in 0..500 {
        let q = random_q(&c, &mut rng);
        let sols = solver.ik_xform(&c.fk_xform(&q), &q).unwrap().solutions;
        assert!(sols.iter().any(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-7)));
        assert!(sols.iter().all(|s| s.position_error <= 1e-9 && s.rotation_error <= 1e-9));
    }
    // A UR5e whose elbow and wrist-2 axes point the other way: the same geometry.
    let text = std::fs::read_to_string(robot_file("ur5e.urdf")).unwrap();
    let mut flipped = String::new();
    for (k, part) in text.split("<axis xyz=\"0 0 1\"/>").enumerate() {
        if k > 0 {
            flipped +=
                if k == 3 || k == 5 { "<axis xyz=\"0 0 -1\"/>" } else { "<axis xyz=\"0 0 1\"/>" };
        }
        flipped += part;
    }
    let c = UrdfTree::parse(&flipped, Path::new("f.urdf")).unwrap().chain(None, None).unwrap();
    let solver = ChainSolver::new(c.clone());
    assert_eq!(solver.method(), Method::Parallel);
    let plain = ChainSolver::new(chain("ur5e.urdf"));
    let q = [0.4, -1.1, 1.3, -0.2, 0.8, 0.3];
    let qf = [0.4, -1.1, -1.3, -0.2, -0.8, 0.3];
    let pose = plain.chain().fk_xform(&q);
    assert!(pose_error(&c.fk_xform(&qf), &pose).norm() < 1e-12);
    let sols = solver.ik_xform(&pose, &qf).unwrap().solutions;
    assert_eq!(sols.len(), plain.ik_xform(&pose, &q).unwrap().solutions.len());
    assert!(sols.iter().any(|s| s.q.iter().zip(&qf).all(|(a, b)| (a - b).abs() < 1e-7)));
}

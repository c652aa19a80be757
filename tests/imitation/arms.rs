//! Imitation with another arm than the PUMA: the UR5e from its URDF, placed at the table by
//! its mount file, planned, checked and executed on `SimArm` from the library and the CLI;
//! the reach check of an arm mounted where it cannot reach; the success rate over new scenes
//! (`#[ignore]`: `cargo test --release --test imitation -- arms:: --ignored --nocapture`).

use std::path::Path;
use std::process::{Command, Stdio};

use mimesis::imitation::{Imitator, Outcome};
use mimesis::motor::{load_arm, pose_from_xyz_rpy, Arm, ArmKinematics, ArmModel, ToolPose};
use mimesis::scene::Scene;
use mimesis::world::arm::SimArm;
use mimesis::world::{generate_scene, task};

use crate::support::{kb_with_task, root};

fn arm(name: &str, kb: &Path) -> Imitator {
    let arm = load_arm(Some(name), kb, None, None, None).expect("a built-in arm and mount");
    assert!(matches!(arm, ArmModel::Chain(_)));
    Imitator::load_with_arm(&root().join("rules"), kb, arm).expect("rules and kb load")
}

fn ur5e(kb: &Path) -> Imitator {
    arm("ur5e", kb)
}

fn run(im: &Imitator, task_name: &str, scene: &Scene) -> (Outcome, SimArm) {
    let robot = im.robot.clone();
    let mut arm = SimArm::new(robot.clone(), robot.home(), scene.clone());
    let (o, _) = im
        .imitate(task_name, scene, &mut arm, |a: &SimArm| Ok(a.scene().clone()))
        .unwrap_or_else(|e| panic!("{task_name}: {e}"));
    (o, arm)
}

/// (successes, failures with their explanations) over world scenes of `world_task`.
fn campaign(
    im: &Imitator,
    task_name: &str,
    world_task: &str,
    seeds: std::ops::Range<u64>,
) -> (usize, Vec<String>) {
    let spec = task(world_task).unwrap();
    let mut ok = 0;
    let mut failures = Vec::new();
    for seed in seeds {
        let g = generate_scene(seed, 2 + (seed % 5) as usize, Some(spec)).unwrap();
        let (o, _) = run(im, task_name, &g.scene);
        if o.goal_holds() {
            assert_eq!(o.binding()[0].1, g.role("Obj").unwrap(), "seed {seed}");
            ok += 1;
        } else {
            let why = o.message().unwrap_or_else(|| panic!("seed {seed}: unexplained failure"));
            failures.push(format!("seed {seed}: {why}"));
        }
    }
    (ok, failures)
}

#[test]
fn the_ur5e_imitates_place_next_to_from_the_library() {
    let im = ur5e(&root().join("kb"));
    let spec = task("place_next_to").unwrap();
    for seed in [21u64, 22, 23] {
        let g = generate_scene(seed, 3, Some(spec)).unwrap();
        let (o, arm) = run(&im, "place_next_to", &g.scene);
        assert!(o.goal_holds(), "seed {seed}: {:?}", o.message());
        // The arm drawn is the UR5e's chain: base, six joint frames' origins (some coincide),
        // the tool centre point; the tool point is where the arm's FK puts it.
        let s = arm.samples().last().unwrap();
        assert!(s.links.len() >= 6, "{:?}", s.links);
        let tcp = s.links.last().unwrap();
        let tool: ToolPose = im.robot.tool_pose(&s.q);
        assert!((tcp[0] - tool.x).hypot(tcp[1] - tool.y) < 1e-9 && (tcp[2] - tool.z).abs() < 1e-9);
        let base = s.links[0];
        assert!((base[0] - 0.6).abs() < 1e-12 && (base[2] - 0.55).abs() < 1e-12, "{base:?}");
        assert_eq!(im.robot.joint_names()[0], "shoulder_pan_joint");
    }
}

#[test]
fn an_arm_mounted_out_of_reach_refuses_before_anything_moves() {
    let kb = far_corner_kb(1.15, 0.75);
    // Upright beside the table's left end: the far corner is 1.2 m away, beyond the UR5e.
    let mount = pose_from_xyz_rpy([-0.2, 0.4, 0.0], [0.0; 3]).unwrap();
    let arm = load_arm(Some("ur5e"), kb.path(), None, None, Some(mount)).unwrap();
    let im = Imitator::load_with_arm(&root().join("rules"), kb.path(), arm).unwrap();
    let msg = refused_by_reach(&im, "far_corner");
    assert!(msg.contains("out of reach") || msg.contains("none within"), "{msg}");
}

#[test]
fn the_panda_imitates_with_seven_joints_from_the_library() {
    let im = arm("panda", &root().join("kb"));
    assert_eq!(im.robot.dof(), 7);
    let spec = task("place_next_to").unwrap();
    for seed in [21u64, 22] {
        let g = generate_scene(seed, 3, Some(spec)).unwrap();
        let (o, arm) = run(&im, "place_next_to", &g.scene);
        assert!(o.goal_holds(), "seed {seed}: {:?}", o.message());
        let s = arm.samples().last().unwrap();
        assert_eq!(s.q.len(), 7);
        let tcp = s.links.last().unwrap();
        let tool: ToolPose = im.robot.tool_pose(&s.q);
        assert!((tcp[0] - tool.x).hypot(tcp[1] - tool.y) < 1e-9 && (tcp[2] - tool.z).abs() < 1e-9);
        // Redundancy resolved by the least motion: consecutive samples stay near each other
        // (the speed limits bound it too), every joint within its limits.
        let (lo, hi) = (im.robot.lower(), im.robot.upper());
        for w in arm.samples().windows(2) {
            for j in 0..7 {
                assert!(w[1].q[j] >= lo[j] - 1e-9 && w[1].q[j] <= hi[j] + 1e-9);
                assert!((w[1].q[j] - w[0].q[j]).abs() < 0.05, "{:?} -> {:?}", w[0].q, w[1].q);
            }
        }
    }
}

/// The Panda at its mount cannot point its hand down at the table's far corners beyond the
/// band objects are set in (docs/motor.md): a task placing there is refused with the reach
/// check's reason before anything moves.
#[test]
fn the_panda_refuses_a_place_beyond_its_reach_before_anything_moves() {
    let kb = far_corner_kb(1.12, 0.74);
    let im = arm("panda", kb.path());
    refused_by_reach(&im, "far_corner");
}

/// A kb whose one task, `far_corner`, places a yellow rectangle at `(x, y)` (table frame, m).
fn far_corner_kb(x: f64, y: f64) -> tempfile::TempDir {
    kb_with_task(
        "far_corner",
        &format!(
            "anchored yellow/1 in color.\nanchored rectangle/1 in shape.\n\
             task far_corner(Obj) :- yellow(Obj), rectangle(Obj)\n    \
             => reach(Obj), grasp(Obj), transfer_absolute(Obj, {x}, {y}, 0.0).\n"
        ),
    )
}

/// Imitates `name` in a new scene and checks it was refused by the reach check before the
/// arm moved; the refusal's message.
fn refused_by_reach(im: &Imitator, name: &str) -> String {
    let g = generate_scene(11, 3, Some(task("place_next_to").unwrap())).unwrap();
    let robot = im.robot.clone();
    let home = robot.home();
    let mut sim = SimArm::new(robot, home.clone(), g.scene.clone());
    let (o, plan) =
        im.imitate(name, &g.scene, &mut sim, |a: &SimArm| Ok(a.scene().clone())).unwrap();
    assert!(plan.is_none() && !o.can_do() && !o.executed(), "{o:?}");
    let msg = o.message().unwrap();
    assert!(msg.contains("can't reach") && msg.contains("segment"), "{msg}");
    assert!(sim.samples().is_empty() && sim.current() == home);
    msg
}

#[test]
fn a_urdf_without_mount_or_with_too_few_joints_is_refused_by_name() {
    let kb = root().join("kb");
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("arm.urdf");
    std::fs::copy(root().join("kb/robots/panda.urdf"), &urdf).unwrap();
    let arg = urdf.display().to_string();
    let e = load_arm(Some(&arg), dir.path(), None, None, None).unwrap_err().to_string();
    assert!(e.contains("arm") && e.contains("--mount"), "{e}");
    let m = pose_from_xyz_rpy([0.6, 0.0, 0.0], [0.0; 3]).unwrap();
    let e =
        load_arm(Some("panda"), &kb, None, Some("panda_link5"), Some(m)).unwrap_err().to_string();
    assert!(e.contains("5 movable joints") && e.contains("at least six"), "{e}");
    let e = load_arm(None, &kb, None, None, Some(m)).unwrap_err().to_string();
    assert!(e.contains("--mount"), "{e}");
}

fn mimesis(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn imitate_robot_ur5e_from_the_cli() {
    let tmp = tempfile::tempdir().unwrap();
    let g = generate_scene(31, 3, Some(task("place_next_to").unwrap())).unwrap();
    let scene = tmp.path().join("scene.json");
    g.scene.save(&scene).unwrap();
    let out = tmp.path().join("run");
    let (s, o) = (scene.display().to_string(), out.display().to_string());
    let (code, stdout, stderr) = mimesis(&[
        "imitate",
        "place_next_to",
        "--scene",
        &s,
        "--robot",
        "ur5e",
        "--out",
        &o,
        "--json",
        "--no-video",
    ]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["goal_holds"], true, "{v}");
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trajectory.json")).unwrap())
            .unwrap();
    assert_eq!(t["joint_names"][0], "shoulder_pan_joint");

    // An arm placed where it cannot reach the object: exit 1, explained, nothing executed.
    let (code, stdout, stderr) = mimesis(&[
        "imitate",
        "place_next_to",
        "--scene",
        &s,
        "--robot",
        "ur5e",
        "--mount",
        "3",
        "3",
        "0",
        "0",
        "0",
        "0",
        "--out",
        &o,
        "--json",
        "--no-video",
    ]);
    assert_eq!(code, 1, "{stdout}\n{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["executed"], false, "{v}");
    // Bad input: exit 2 naming it.
    for (args, needle) in [
        (vec!["--robot", "ur5e", "--mount", "0", "0", "nan", "0", "0", "0"], "--mount"),
        (vec!["--robot", "kuka"], "no robot 'kuka'"),
        (vec!["--mount", "0", "0", "0", "0", "0", "0"], "URDF"),
    ] {
        let mut a = vec!["imitate", "place_next_to", "--scene", &s, "--out", &o, "--no-video"];
        a.extend(args);
        let (code, _, stderr) = mimesis(&a);
        assert_eq!(code, 2, "{a:?}: {stderr}");
        assert!(stderr.contains(needle), "{a:?}: {stderr}");
    }
}

#[test]
#[ignore = "100 + 100 scenes on the UR5e: about a minute"]
fn the_ur5e_in_200_new_scenes() {
    let im = ur5e(&root().join("kb"));
    let (a, fa) = campaign(&im, "place_next_to", "place_next_to", 15000..15100);
    eprintln!("UR5e place_next_to: goal holds in {a}/100; failures: {fa:#?}");
    let kb = kb_with_task(
        "put_beside",
        "anchored yellow/1, red/1 in color.\nanchored rectangle/1 in shape.\n\
         task put_beside(Obj, Ref) :-\n    yellow(Obj), rectangle(Obj), red(Ref), rectangle(Ref), Obj != Ref\n    \
         => reach(Obj), grasp(Obj), transfer_relative(Obj, Ref, 0.0200, -0.0800, 0.1000), release(Obj).\n",
    );
    let im = ur5e(kb.path());
    let (b, fb) = campaign(&im, "put_beside", "place_next_to", 17000..17100);
    eprintln!("UR5e put_beside: goal holds in {b}/100; failures: {fb:#?}");
    assert!(a >= 98 && b >= 98, "{a}/100, {b}/100");
}

/// The Panda from its mount file, measured as the UR5e is (the same seeds; the mount was chosen
/// on other seeds, 25000–25039 and 27000–27039, and from the arm's published geometry).
#[test]
#[ignore = "100 + 100 scenes on the Panda: about a minute"]
fn the_panda_in_200_new_scenes() {
    let im = arm("panda", &root().join("kb"));
    let (a, fa) = campaign(&im, "place_next_to", "place_next_to", 15000..15100);
    eprintln!("Panda place_next_to: goal holds in {a}/100; failures: {fa:#?}");
    let kb = kb_with_task(
        "put_beside",
        "anchored yellow/1, red/1 in color.\nanchored rectangle/1 in shape.\n\
         task put_beside(Obj, Ref) :-\n    yellow(Obj), rectangle(Obj), red(Ref), rectangle(Ref), Obj != Ref\n    \
         => reach(Obj), grasp(Obj), transfer_relative(Obj, Ref, 0.0200, -0.0800, 0.1000), release(Obj).\n",
    );
    let im = arm("panda", kb.path());
    let (b, fb) = campaign(&im, "put_beside", "place_next_to", 17000..17100);
    eprintln!("Panda put_beside: goal holds in {b}/100; failures: {fb:#?}");
    assert!(a >= 98 && b >= 98, "{a}/100, {b}/100");
}

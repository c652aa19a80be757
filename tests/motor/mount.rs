//! A URDF arm placed at the table: the UR5e's mount file reaches the whole table with the tool
//! pointing down, the Panda's the band objects are set in, a chain's trajectory and tool pose agree with its FK, and mount files are
//! parsed without panics, bad ones refused naming the file.

use std::path::Path;

use mimesis::motor::{
    load_arm, plan_trajectory, primitives, ArmKinematics, ArmModel, MountFile, SamplingParams,
    ToolPose,
};
use mimesis::scene::{Pose, TABLE_LENGTH, TABLE_WIDTH};
use proptest::prelude::*;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn ur5e() -> ArmModel {
    load_arm(Some("ur5e"), &root().join("kb"), None, None, None).unwrap()
}

#[test]
fn the_ur5e_at_its_mount_reaches_the_whole_table_pointing_down_at_any_yaw() {
    let arm = ur5e();
    let home = arm.home();
    let at_home = arm.tool_pose(&home);
    assert!(at_home.distance(&ToolPose::new(0.6, 0.4, 0.1, 0.0)) < 1e-9, "{at_home:?}");
    let mut missed = Vec::new();
    for i in 0..=24 {
        for j in 0..=16 {
            for z in [0.0, 0.01, 0.06, 0.1, 0.12] {
                for k in 0..12 {
                    let x = TABLE_LENGTH * i as f64 / 24.0;
                    let y = TABLE_WIDTH * j as f64 / 16.0;
                    let p = ToolPose::new(x, y, z, k as f64 * std::f64::consts::PI / 6.0);
                    match arm.ik_tool_nearest(&p, &home) {
                        Ok((q, _)) => {
                            let back = arm.tool_pose(&q);
                            assert!(back.distance(&p) < 1e-9, "{p:?} -> {back:?}");
                        }
                        Err(e) => missed.push(format!("{p:?}: {e}")),
                    }
                }
            }
        }
    }
    assert!(missed.is_empty(), "{} of 25500 out of reach: {:?}", missed.len(), &missed[..5]);
}

/// The Panda at its mount (kb/robots/panda.mount.json) points its hand down over every place an
/// object's centre can be in the world's scenes (outlines within x 0.15–1.05 m, y 0.12–0.68 m,
/// so centres at least the smallest catalogue half-width, 0.02 m, inside), at the grasp and
/// carry heights and any yaw, every pose solved within the limits by the full numerical
/// solver; its patch under the shoulder lies nearer the edge than that.
#[test]
fn the_panda_at_its_mount_reaches_the_object_band_pointing_down_at_any_yaw() {
    let arm = load_arm(Some("panda"), &root().join("kb"), None, None, None).unwrap();
    let ArmModel::Chain(c) = &arm else { panic!("the Panda is a URDF chain") };
    let home = arm.home();
    assert!(arm.tool_pose(&home).distance(&ToolPose::new(0.6, 0.4, 0.1, 0.0)) < 1e-9);
    let (band_x, band_y) = ((0.17, 1.03), (0.14, 0.66));
    let mut missed = Vec::new();
    let mut total = 0;
    for i in 0..=9 {
        for j in 0..=7 {
            for z in [0.01, 0.1] {
                for k in 0..6 {
                    let x = band_x.0 + (band_x.1 - band_x.0) * i as f64 / 9.0;
                    let y = band_y.0 + (band_y.1 - band_y.0) * j as f64 / 7.0;
                    let p = ToolPose::new(x, y, z, k as f64 * std::f64::consts::PI / 3.0);
                    total += 1;
                    let found = c.solver().ik(&c.tip_for(&p), &home).ok().and_then(|s| {
                        s.best_for(c.chain(), &home).map(|s| arm.tool_pose(&s.q).distance(&p))
                    });
                    match found {
                        Some(d) => assert!(d < 1e-9, "{p:?}: {d}"),
                        None => missed.push(p),
                    }
                }
            }
        }
    }
    assert!(missed.is_empty(), "{} of {total} out of reach: {:?}", missed.len(), missed);
    // Right under the shoulder, off the band, the hand cannot point down: refused, not faked.
    let under = ToolPose::new(0.6, 0.083, 0.1, 0.0);
    assert!(c.solver().ik(&c.tip_for(&under), &home).is_err());
}

#[test]
fn a_pick_and_place_on_the_ur5e_follows_its_plan() {
    let arm = ur5e();
    let q0 = arm.home();
    let plan = primitives::pick_and_place(
        arm.tool_pose(&q0),
        &Pose { x: 0.1, y: 0.7, theta: 0.5 },
        &Pose { x: 1.1, y: 0.1, theta: -1.2 },
        arm.gripper(),
        &primitives::MotionParams::default(),
    );
    let t = plan_trajectory(&arm, &q0, &plan, &SamplingParams::default()).unwrap();
    assert_eq!(t.joint_names[0], "shoulder_pan_joint");
    mimesis::motor::check_trajectory(&arm, &t, &q0).unwrap();
    // Where each primitive ends, the tool is where the plan says.
    for (span, seg) in t.segments.iter().zip(&plan) {
        let at = arm.tool_pose(t.q(span.end_index));
        assert!(at.distance(&seg.end()) < 1e-6, "{:?}: {at:?} vs {:?}", span.primitive, seg.end());
    }
}

#[test]
fn bad_mount_files_name_the_file() {
    let p = Path::new("x.mount.json");
    let good = std::fs::read_to_string(root().join("kb/robots/ur5e.mount.json")).unwrap();
    assert!(MountFile::parse(&good, p).is_ok());
    for (text, needle) in [
        (good.replace("\"version\": 1", "\"version\": 2"), "version"),
        (
            good.replace("\"closing_speed\": 0.10", "\"closing_speed\": -1"),
            "gripper.closing_speed = -1",
        ),
        (good.replace("\"tool\"", "\"tol\""), "tol"),
        ("{".to_string(), "x.mount.json:1"),
    ] {
        let e = MountFile::parse(&text, p).unwrap_err().to_string();
        assert!(e.contains("x.mount.json") && e.contains(needle), "{e}");
    }
    // A mount file next to a URDF given by path is used; a broken one is named.
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("arm.urdf");
    std::fs::copy(root().join("kb/robots/ur5e.urdf"), &urdf).unwrap();
    let arg = urdf.display().to_string();
    let e = load_arm(Some(&arg), dir.path(), None, None, None).unwrap_err().to_string();
    assert!(e.contains("arm.mount.json") && e.contains("--mount"), "{e}");
    std::fs::write(dir.path().join("arm.mount.json"), good.replace("0.55", "0.6")).unwrap();
    let ArmModel::Chain(c) = load_arm(Some(&arg), dir.path(), None, None, None).unwrap() else {
        panic!("a URDF arm")
    };
    assert!((c.mount().translation.vector.z - 0.6).abs() < 1e-12);
    std::fs::write(dir.path().join("arm.mount.json"), "{\"version\": 1}").unwrap();
    let e = load_arm(Some(&arg), dir.path(), None, None, None).unwrap_err().to_string();
    assert!(e.contains("arm.mount.json") && e.contains("missing field"), "{e}");
}

/// An arm that cannot point down over the table's centre from its mount starts over the
/// nearest point it can.
#[test]
fn the_home_is_the_reachable_point_nearest_the_centre() {
    let kb = root().join("kb");
    // Upright 0.5 m beyond the table's left end: the centre is 1.1 m away, beyond the UR5e.
    let mount = mimesis::motor::pose_from_xyz_rpy([-0.5, 0.4, 0.0], [0.0; 3]).unwrap();
    let arm = load_arm(Some("ur5e"), &kb, None, None, Some(mount)).unwrap();
    let centre = ToolPose::new(0.6, 0.4, 0.1, 0.0);
    assert!(arm.ik_tool_nearest(&centre, &arm.home()).is_err());
    let at = arm.tool_pose(&arm.home());
    assert!(
        (at.z - 0.1).abs() < 1e-9 && at.x < 0.6 && (0.0..=TABLE_WIDTH).contains(&at.y),
        "{at:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn damaged_mount_files_never_panic(cut in 0usize..600, at in 0usize..600, byte in 0u8..128) {
        let good = std::fs::read_to_string(root().join("kb/robots/ur5e.mount.json")).unwrap();
        let mut b = good.into_bytes();
        let cut = cut.min(b.len());
        b.truncate(b.len() - cut / 2);
        if !b.is_empty() {
            let i = at % b.len();
            b[i] = byte;
        }
        let text = String::from_utf8_lossy(&b);
        let _ = MountFile::parse(&text, Path::new("m.mount.json"));
    }
}

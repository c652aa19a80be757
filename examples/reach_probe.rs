//! How much of the table an arm reaches from a mount, tool pointing down: a grid over the
//! table × heights × yaws, each pose solved by the arm's IK (every seed of the numerical
//! solver) and the solution within limits chosen for the home configuration (what a mount
//! file's placement is chosen with).
//!
//! `cargo run --release --example reach_probe -- ROBOT [X Y Z ROLL PITCH YAW]` (metres and
//! radians, the base link's pose in the table frame; without it, the robot's mount file).
//! Prints the poses reached, the worst joint-limit margin, and the first misses.

use mimesis::motor::{load_arm, pose_from_xyz_rpy, ArmKinematics, ArmModel, ToolPose};
use mimesis::scene::{TABLE_LENGTH, TABLE_WIDTH};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let robot = args.first().ok_or("usage: reach_probe ROBOT [X Y Z ROLL PITCH YAW]")?;
    let mount = match &args[1..] {
        [] => None,
        m if m.len() == 6 => {
            let v: Vec<f64> = m.iter().map(|s| s.parse()).collect::<Result<_, _>>()?;
            Some(pose_from_xyz_rpy([v[0], v[1], v[2]], [v[3], v[4], v[5]])?)
        }
        _ => return Err("the mount is six numbers: X Y Z ROLL PITCH YAW".into()),
    };
    let kb = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("kb");
    let arm = load_arm(Some(robot), &kb, None, None, mount)?;
    let home = arm.home();
    let at_home = arm.tool_pose(&home);
    println!("home {home:.3?} puts the tool at {at_home:?}");
    let (lo, hi) = (arm.lower().to_vec(), arm.upper().to_vec());
    let (mut reached, mut total, mut worst) = (0, 0, f64::INFINITY);
    let mut misses = Vec::new();
    for i in 0..=12 {
        for j in 0..=8 {
            for z in [0.0, 0.06, 0.12] {
                for k in 0..6 {
                    let x = TABLE_LENGTH * i as f64 / 12.0;
                    let y = TABLE_WIDTH * j as f64 / 8.0;
                    let p = ToolPose::new(x, y, z, k as f64 * std::f64::consts::PI / 3.0);
                    total += 1;
                    let solved = match &arm {
                        ArmModel::Chain(c) => c
                            .solver()
                            .ik(&c.tip_for(&p), &home)
                            .map_err(|e| e.to_string())
                            .and_then(|s| {
                                s.best_for(c.chain(), &home)
                                    .map(|s| s.q.clone())
                                    .ok_or_else(|| "none within the limits".to_string())
                            }),
                        ArmModel::Dh(_) => {
                            arm.ik_tool_nearest(&p, &home).map(|s| s.0).map_err(|e| e.to_string())
                        }
                    };
                    match solved {
                        Ok(q) => {
                            reached += 1;
                            let m = q
                                .iter()
                                .zip(lo.iter().zip(&hi))
                                .map(|(v, (l, h))| (v - l).min(h - v))
                                .fold(f64::INFINITY, f64::min);
                            worst = worst.min(m);
                        }
                        Err(e) => misses.push(format!("({x:.2}, {y:.2}, {z:.2}, yaw {k}): {e}")),
                    }
                }
            }
        }
    }
    println!("{reached} of {total} poses reached; worst joint-limit margin {worst:.3} rad");
    for m in misses.iter().take(std::env::var("MISSES").map_or(8, |v| v.parse().unwrap_or(8))) {
        println!("  miss {m}");
    }
    Ok(())
}

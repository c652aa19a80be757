//! `mimesis fk`: forward kinematics from the command line, one configuration or a batch.

use std::path::PathBuf;

use nalgebra::Isometry3;
use serde_json::json;

use super::motor::{angle_out, config, fmt_q, pose_json, values, Kinematics, RobotArgs};
use super::{CliError, CliResult};
use crate::motor::batch::{fk_batch_chain, fk_batch_dh, parse_configurations};
use crate::motor::Chain;

const FK_HELP: &str = "\
Prints the flange pose (the last link's frame, no tool) in the robot's base frame as a 4x4
matrix and roll-pitch-yaw (R = Rz(yaw)*Ry(pitch)*Rx(roll)), and the tool centre point in the
table frame; --json prints {\"version\":1, \"q\", \"within_limits\", \"flange_in_base\":{\"T\",\"xyz\",\"rpy\"},
\"tool_in_table\":{...}}.

With a URDF robot (--robot ur5e, panda, or a .urdf file) the pose is of the tip link in the
base link's frame (--base, --tip; defaults: the root link and the end of the longest chain of
movable joints, stopping at the hand where a gripper's fingers fork off); give one value per movable joint (radians, metres for prismatic joints);
--json prints {\"version\":1, \"q\", \"within_limits\", \"base_link\", \"tip_link\",
\"joint_names\", \"tip_in_base\":{\"T\",\"xyz\",\"rpy\"}}.

Batch: --batch CONFIGS.json with {\"configurations\": [[q1, ..., qn], ...]} prints
{\"version\":1, \"poses\":[{\"q\":[...], \"T\":[[4x4]]}, ...]} (radians only, --deg ignored).

Examples:
  mimesis fk 0 0.5 -0.5 0 0.6 0
  mimesis fk 10 20 -30 40 50 60 --deg --json
  mimesis fk --robot panda 0 -0.3 0 -2.2 0 2 0.8 --json
  mimesis fk --robot ur5e --tip wrist_3_link 0 -1.57 1.57 0 0 0
  mimesis fk --robot ur5e --batch configs.json --json";

/// Arguments of `mimesis fk`.
#[derive(Debug, clap::Args)]
#[command(after_help = FK_HELP)]
pub struct FkArgs {
    /// The joint values, one per joint: radians (degrees with --deg; metres for prismatic
    /// joints).
    #[arg(num_args = 1.., allow_negative_numbers = true, value_name = "Q", required_unless_present = "batch", conflicts_with = "batch")]
    q: Vec<f64>,
    /// A configurations file: {"configurations": [[q1, …, qn], …]} (radians).
    #[arg(long, value_name = "CONFIGS.json")]
    batch: Option<PathBuf>,
    /// Joint angles in degrees; printed angles too.
    #[arg(long)]
    deg: bool,
    #[command(flatten)]
    robot: RobotArgs,
    /// Print only a JSON document on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `mimesis fk`.
pub fn run_fk(a: FkArgs) -> CliResult {
    let kin = a.robot.load()?;
    if let Some(path) = &a.batch {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::bad_input(format!("cannot read {}: {e}", path.display())))?;
        let n = match &kin {
            Kinematics::Dh(_) => 6,
            Kinematics::Chain(s) => s.chain().dof(),
        };
        let configs = parse_configurations(&text, n)
            .map_err(|e| CliError::bad_input(format!("{}: {e}", path.display())))?;
        let report = match &kin {
            Kinematics::Dh(r) => fk_batch_dh(r, &configs),
            Kinematics::Chain(s) => fk_batch_chain(s.chain(), &configs),
        };
        if a.json {
            println!("{}", serde_json::to_string_pretty(&report).expect("a report serialises"));
        } else {
            for p in &report.poses {
                let t = &p.t;
                println!(
                    "q = {}  p = [{:.6}, {:.6}, {:.6}]",
                    fmt_q(&p.q, false),
                    t[0][3],
                    t[1][3],
                    t[2][3]
                );
            }
        }
        return Ok(0);
    }
    let robot = match kin {
        Kinematics::Dh(r) => r,
        Kinematics::Chain(s) => return run_fk_chain(&a, s.chain()),
    };
    let q = config(&a.q, a.deg, "joint angles")?;
    let flange = robot.fk(&q);
    let tool = robot.fk_tool(&q);
    let within = robot.within_limits(&q, 0.0);
    if a.json {
        let doc = json!({"version": 1, "q": q.map(|v| angle_out(v, a.deg)), "within_limits": within,
                         "flange_in_base": pose_json(&flange, a.deg), "tool_in_table": pose_json(&tool, a.deg)});
        println!("{}", serde_json::to_string_pretty(&doc).unwrap());
    } else {
        print_pose("flange pose in the base frame (m):", &flange, a.deg);
        let t = tool.translation.vector;
        println!("tool centre point in the table frame (m): {:.6} {:.6} {:.6}", t.x, t.y, t.z);
        if !within {
            println!("note: the configuration lies outside the joint limits");
        }
    }
    Ok(0)
}

/// Prints a pose for people: `title`, its 4×4 matrix and its roll, pitch, yaw.
fn print_pose(title: &str, pose: &Isometry3<f64>, deg: bool) {
    println!("{title}");
    let m = pose.to_homogeneous();
    for i in 0..4 {
        println!(
            "  [{:>11.7} {:>11.7} {:>11.7} {:>11.7}]",
            m[(i, 0)],
            m[(i, 1)],
            m[(i, 2)],
            m[(i, 3)]
        );
    }
    let (r, p, y) = pose.rotation.euler_angles();
    let u = if deg { "deg" } else { "rad" };
    println!(
        "  rpy ({u}) = {:.6} {:.6} {:.6}",
        angle_out(r, deg),
        angle_out(p, deg),
        angle_out(y, deg)
    );
}

fn run_fk_chain(a: &FkArgs, chain: &Chain) -> CliResult {
    let turns: Vec<bool> = chain.joints.iter().map(|j| j.turns()).collect();
    let q = values(&a.q, chain.dof(), a.deg, &turns, "joint values")?;
    let tip = chain.fk(&q);
    let within = chain.within_limits(&q, 0.0);
    if a.json {
        let shown: Vec<f64> =
            q.iter().zip(&turns).map(|(v, t)| if *t { angle_out(*v, a.deg) } else { *v }).collect();
        let doc = json!({"version": 1, "q": shown, "within_limits": within,
                         "base_link": chain.base_link, "tip_link": chain.tip_link,
                         "joint_names": chain.joint_names(), "tip_in_base": pose_json(&tip, a.deg)});
        println!("{}", serde_json::to_string_pretty(&doc).unwrap());
    } else {
        print_pose(
            &format!("{} in the frame of {} (m):", chain.tip_link, chain.base_link),
            &tip,
            a.deg,
        );
        if !within {
            println!("note: the configuration lies outside the joint limits");
        }
    }
    Ok(0)
}

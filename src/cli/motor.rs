//! `mimesis ik`: inverse kinematics from the command line, and what `ik` and `fk` share (the
//! robot flags, joint values, pose printing).

use std::path::PathBuf;

use nalgebra::{Isometry3, Matrix4};
use serde_json::json;

use super::{CliError, CliResult};
use crate::motor::batch::{parse_poses, solve_batch, solve_batch_chain, BatchReport};
use crate::motor::{
    find_robot, pose_from_xyz_rpy, rigid_from_matrix, ChainIkError, ChainSolver, Config, IkError,
    Robot, RobotSource, ToolPose,
};

const IK_HELP: &str = "\
Poses are of the flange (the last link's frame, no tool) in the robot's base frame, metres and
radians, unless --table gives a tool pose over the table (through the robot file's base pose
and tool). Every distinct solution is listed (up to 8: shoulder right/left x elbow up/down x
wrist no-flip/flip), each joint shifted by a multiple of 2*pi into its limits where possible
(the representative nearest --near, or 0) and flagged \"within_limits\": false where not.

With a URDF robot (--robot ur5e, panda, or a .urdf file) the pose is of the tip link in the
base link's frame (--base, --tip; defaults: the root link and the end of the longest chain of
movable joints, stopping at the hand where a gripper's fingers fork off). Arms with three parallel axes (UR-like) or the PUMA's spherical wrist,
recognised from the axes, are solved in closed form (up to 8 solutions); any other chain
numerically (Levenberg-Marquardt from
several seeds, up to 8 distinct solutions, each within 1e-9 m and 1e-9 rad), seeded with
--near or the middle of the joint limits. --table solves the tip link pointing straight down
over the table, the arm placed by --mount (the base link's pose in the table frame): the
reach check of a placement (exit 1 with the reason when out of reach).

Batch input:  {\"poses\":[{\"pose_index\":0, \"T\":[[r11,r12,r13,px],[r21,r22,r23,py],[r31,r32,r33,pz],[0,0,0,1]]}]}
Batch output: {\"version\":1, \"solutions\":[{\"pose_index\":0, \"q\":[q1,...,q6], \"within_limits\":true}],
               \"errors\":[{\"pose_index\":5, \"error\":\"...\"}]}

Exit status: 0 solved (batch: the file was read, whatever single poses failed - they are in
\"errors\"); 1 the single pose is out of reach; 2 bad input (unusable file, not a rigid transform,
NaN).

Examples:
  mimesis ik --pose 0.45 -0.15 1.1 0 0 0
  mimesis ik --pose 0.5 0.2 0.8 180 0 30 --deg --near 0 30 -150 0 60 0
  mimesis ik --matrix 1 0 0 0.45  0 1 0 -0.15  0 0 1 1.1  0 0 0 1
  mimesis ik --table 0.3 0.2 0.05 0.5 --json
  mimesis ik --batch poses.json --json
  mimesis ik --robot ur5e --pose 0.4 0.2 0.3 180 0 0 --deg
  mimesis ik --robot ur5e --mount 0.6 -0.15 0 0 0 90 --table 0.3 0.2 0.1 0 --deg
  mimesis ik --robot panda --batch poses.json --json";

/// Where the arm's chain starts and ends in a URDF file, and the knowledge base robots are
/// looked up in.
#[derive(Debug, clap::Args)]
pub struct RobotArgs {
    /// Robot: a name (looked up as KB/robots/NAME.json or NAME.urdf, then among the built-in
    /// puma560, ur5e, panda) or a path to a DH robot file (.json) or a URDF file (.urdf).
    /// Default: the built-in PUMA 560.
    #[arg(long, value_name = "NAME|PATH")]
    robot: Option<String>,
    /// URDF only: the base link (default: the root link). Poses are in its frame.
    #[arg(long, value_name = "LINK")]
    base: Option<String>,
    /// URDF only: the tip link (default: the end of the longest chain of movable joints from
    /// the base, fixed tool frames after it included; the hand where a gripper's fingers fork
    /// off it).
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
    /// Knowledge base whose robots/ directory names are looked up in.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
}

/// The arm a command runs on.
pub enum Kinematics {
    /// A six-joint DH robot (closed-form PUMA IK).
    Dh(Box<Robot>),
    /// A URDF chain and its IK solver.
    Chain(Box<ChainSolver>),
}

impl RobotArgs {
    /// Finds and loads the robot (exit 2 with the file and element on any problem).
    pub fn load(&self) -> Result<Kinematics, CliError> {
        match find_robot(self.robot.as_deref(), &self.kb).map_err(CliError::bad_input)? {
            RobotSource::Dh(r) => {
                if self.base.is_some() || self.tip.is_some() {
                    return Err(CliError::bad_input(
                        "--base and --tip apply to URDF robots only (a DH robot file has one chain)",
                    ));
                }
                Ok(Kinematics::Dh(r))
            }
            RobotSource::Urdf(tree) => {
                let chain = tree
                    .chain(self.base.as_deref(), self.tip.as_deref())
                    .map_err(CliError::bad_input)?;
                for w in tree.warnings(&chain) {
                    eprintln!("warning: {w}");
                }
                Ok(Kinematics::Chain(Box::new(ChainSolver::new(chain))))
            }
        }
    }
}

/// Arguments of `mimesis ik`.
#[derive(Debug, clap::Args)]
#[command(after_help = IK_HELP)]
pub struct IkArgs {
    /// A poses file: {"poses":[{"pose_index":0, "T":[[r11,r12,r13,px],…,[0,0,0,1]]}]}.
    #[arg(long, value_name = "POSES.json", conflicts_with_all = ["pose", "matrix", "table"])]
    batch: Option<PathBuf>,
    /// One flange pose: position (m) and roll, pitch, yaw (R = Rz(yaw)·Ry(pitch)·Rx(roll)).
    #[arg(long, num_args = 6, allow_negative_numbers = true,
          value_names = ["X", "Y", "Z", "ROLL", "PITCH", "YAW"], conflicts_with_all = ["matrix", "table"])]
    pose: Option<Vec<f64>>,
    /// One flange pose as a 4×4 homogeneous matrix, 16 numbers row by row.
    #[arg(
        long,
        num_args = 16,
        allow_negative_numbers = true,
        value_name = "T",
        conflicts_with = "table"
    )]
    matrix: Option<Vec<f64>>,
    /// One tool pose over the table: tool centre point (x, y) in the table frame, height z
    /// above the table (m), pointing straight down with yaw THETA; solved through the robot
    /// file's base pose and tool.
    #[arg(long, num_args = 4, allow_negative_numbers = true, value_names = ["X", "Y", "Z", "THETA"])]
    table: Option<Vec<f64>>,
    /// URDF only, with --table: the base link's pose in the table frame, position (m) and
    /// roll, pitch, yaw (the arm's placement relative to the table).
    #[arg(long, num_args = 6, allow_negative_numbers = true,
          value_names = ["X", "Y", "Z", "ROLL", "PITCH", "YAW"])]
    mount: Option<Vec<f64>>,
    /// Angles given (and printed) in degrees instead of radians.
    #[arg(long)]
    deg: bool,
    /// Also report the solution within limits nearest this configuration (one value per
    /// joint; with a URDF chain also the numerical solver's first seed).
    #[arg(long, num_args = 1.., allow_negative_numbers = true, value_name = "Q")]
    near: Option<Vec<f64>>,
    #[command(flatten)]
    robot: RobotArgs,
    /// Print only a JSON document on stdout.
    #[arg(long)]
    json: bool,
}

/// Joint values from the command line: `n` finite numbers, degrees converted for turning
/// joints when `deg` (`turns[i]`).
pub(super) fn values(
    v: &[f64],
    n: usize,
    deg: bool,
    turns: &[bool],
    what: &str,
) -> Result<Vec<f64>, CliError> {
    if v.len() != n {
        return Err(CliError::bad_input(format!(
            "{what}: {} values given; the arm has {n} joints",
            v.len()
        )));
    }
    v.iter()
        .enumerate()
        .map(|(i, x)| {
            if !x.is_finite() {
                return Err(CliError::bad_input(format!(
                    "{what}: Q{} = {x} is not a finite number",
                    i + 1
                )));
            }
            Ok(if deg && turns.get(i).copied().unwrap_or(true) { x.to_radians() } else { *x })
        })
        .collect()
}

pub(super) fn config(v: &[f64], deg: bool, what: &str) -> Result<Config, CliError> {
    let v = values(v, 6, deg, &[true; 6], what)?;
    let mut q = [0.0; 6];
    for (i, x) in v.iter().enumerate() {
        q[i] = *x;
    }
    Ok(q)
}

pub(super) fn angle_out(a: f64, deg: bool) -> f64 {
    if deg {
        a.to_degrees()
    } else {
        a
    }
}

pub(super) fn rows(m: &Matrix4<f64>) -> Vec<Vec<f64>> {
    (0..4).map(|i| (0..4).map(|j| m[(i, j)]).collect()).collect()
}

pub(super) fn pose_json(iso: &Isometry3<f64>, deg: bool) -> serde_json::Value {
    let t = iso.translation.vector;
    let (r, p, y) = iso.rotation.euler_angles();
    json!({"T": rows(&iso.to_homogeneous()), "xyz": [t.x, t.y, t.z],
           "rpy": [angle_out(r, deg), angle_out(p, deg), angle_out(y, deg)]})
}

fn read_poses(path: &std::path::Path) -> Result<Vec<crate::motor::batch::PoseInput>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::bad_input(format!("cannot read {}: {e}", path.display())))?;
    parse_poses(&text).map_err(|e| CliError::bad_input(format!("{}: {e}", path.display())))
}

fn print_batch(report: &BatchReport, poses: usize, json: bool, deg: bool) {
    if json {
        println!("{}", serde_json::to_string_pretty(report).expect("a report serialises"));
        return;
    }
    for s in &report.solutions {
        println!(
            "pose {:>4}  q = {}  {}",
            s.pose_index,
            fmt_q(&s.q, deg),
            limits_word(s.within_limits)
        );
    }
    for e in &report.errors {
        println!("pose {:>4}  error: {}", e.pose_index, e.error);
    }
    println!(
        "{} poses: {} solutions, {} errors",
        poses,
        report.solutions.len(),
        report.errors.len()
    );
}

/// The single pose of --pose or --matrix (flange or tip in the base frame), if given.
fn given_pose(a: &IkArgs) -> Result<Option<Isometry3<f64>>, CliError> {
    let unit = |x: f64| if a.deg { x.to_radians() } else { x };
    if let Some(p) = &a.pose {
        // Named as given: the matrix built from them would put a NaN roll at T[3][0].
        for (name, v) in ["X", "Y", "Z", "ROLL", "PITCH", "YAW"].iter().zip(p) {
            if !v.is_finite() {
                return Err(CliError::bad_input(format!(
                    "--pose: {name} = {v} is not a finite number"
                )));
            }
        }
        return pose_from_xyz_rpy([p[0], p[1], p[2]], [unit(p[3]), unit(p[4]), unit(p[5])])
            .map(Some)
            .map_err(|e| CliError::bad_input(format!("--pose: {e}")));
    }
    if let Some(m) = &a.matrix {
        return rigid_from_matrix(&Matrix4::from_row_slice(m))
            .map(Some)
            .map_err(|e| CliError::bad_input(format!("--matrix: {e}")));
    }
    Ok(None)
}

/// Runs `mimesis ik`.
pub fn run_ik(a: IkArgs) -> CliResult {
    match a.robot.load()? {
        Kinematics::Dh(robot) => run_ik_dh(&a, &robot),
        Kinematics::Chain(solver) => run_ik_chain(&a, &solver),
    }
}

fn run_ik_chain(a: &IkArgs, solver: &ChainSolver) -> CliResult {
    let chain = solver.chain();
    if let Some(path) = &a.batch {
        let poses = read_poses(path)?;
        let report = solve_batch_chain(solver, &poses);
        print_batch(&report, poses.len(), a.json, a.deg);
        return Ok(0);
    }
    let target = if let Some(t) = &a.table {
        let Some(m) = &a.mount else {
            return Err(CliError::bad_input(
                "--table with a URDF robot needs --mount X Y Z ROLL PITCH YAW (the base link's pose in the table frame)",
            ));
        };
        if let Some(v) = t.iter().chain(m).find(|v| !v.is_finite()) {
            return Err(CliError::bad_input(format!(
                "--table/--mount: {v} is not a finite number"
            )));
        }
        let unit = |x: f64| if a.deg { x.to_radians() } else { x };
        let mount = pose_from_xyz_rpy([m[0], m[1], m[2]], [unit(m[3]), unit(m[4]), unit(m[5])])
            .map_err(|e| CliError::bad_input(format!("--mount: {e}")))?;
        mount.inverse() * ToolPose::new(t[0], t[1], t[2], unit(t[3])).isometry()
    } else if a.mount.is_some() {
        return Err(CliError::bad_input("--mount goes with --table"));
    } else {
        match given_pose(a)? {
            Some(t) => t,
            None => {
                return Err(CliError::bad_input(
                    "give one of --pose, --matrix, --table (with --mount) or --batch (see --help)",
                ))
            }
        }
    };
    let turns: Vec<bool> = chain.joints.iter().map(|j| j.turns()).collect();
    let near =
        a.near.as_deref().map(|v| values(v, chain.dof(), a.deg, &turns, "--near")).transpose()?;
    let seed = near.clone().unwrap_or_else(|| chain.mid_configuration());
    let sols = match solver.ik(&target, &seed) {
        Ok(s) => s,
        Err(e) => {
            let bad = matches!(
                e,
                ChainIkError::Pose(_)
                    | ChainIkError::BadSeed { .. }
                    | ChainIkError::SeedLength { .. }
            );
            if a.json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&json!({"version": 1, "solutions": [], "errors": [{"pose_index": 0, "error": e.to_string()}]})).unwrap()
                );
            }
            return Err(CliError { code: if bad { 2 } else { 1 }, message: e.to_string() });
        }
    };
    let out_q = |q: &[f64]| -> Vec<f64> {
        q.iter().zip(&turns).map(|(v, t)| if *t { angle_out(*v, a.deg) } else { *v }).collect()
    };
    let nearest = near.as_ref().and_then(|q| sols.best_for(chain, q));
    if a.json {
        let list: Vec<_> = sols
            .solutions
            .iter()
            .map(|s| json!({"pose_index": 0, "q": out_q(&s.q), "within_limits": s.within_limits}))
            .collect();
        let mut doc = json!({"version": 1, "method": sols.method, "base_link": chain.base_link,
                             "tip_link": chain.tip_link, "joint_names": chain.joint_names(),
                             "solutions": list, "errors": []});
        if near.is_some() {
            doc["nearest"] = nearest.map_or(serde_json::Value::Null, |s| json!({"q": out_q(&s.q)}));
        }
        println!("{}", serde_json::to_string_pretty(&doc).unwrap());
    } else {
        println!(
            "{} distinct solutions ({}, {} → {}, {}):",
            sols.solutions.len(),
            match sols.method {
                crate::motor::Method::Parallel => "closed form, three parallel axes",
                crate::motor::Method::Spherical => "closed form, spherical wrist",
                crate::motor::Method::Numeric => "numerical",
            },
            chain.base_link,
            chain.tip_link,
            if a.deg { "degrees" } else { "radians" }
        );
        for s in &sols.solutions {
            println!("  q = {}  {}", fmt_q(&out_q(&s.q), false), limits_word(s.within_limits));
        }
        if near.is_some() {
            match nearest {
                Some(s) => {
                    println!("best from --near within limits: q = {}", fmt_q(&out_q(&s.q), false))
                }
                None => println!("best from --near within limits: none"),
            }
        }
    }
    Ok(0)
}

fn run_ik_dh(a: &IkArgs, robot: &Robot) -> CliResult {
    if a.mount.is_some() {
        return Err(CliError::bad_input(
            "--mount applies to URDF robots (a DH robot file carries its base pose)",
        ));
    }
    if let Some(path) = &a.batch {
        let poses = read_poses(path)?;
        let report = solve_batch(robot, &poses);
        print_batch(&report, poses.len(), a.json, a.deg);
        return Ok(0);
    }
    let unit = |x: f64| if a.deg { x.to_radians() } else { x };
    let flange = if let Some(f) = given_pose(a)? {
        f
    } else if let Some(t) = &a.table {
        if let Some(v) = t.iter().find(|v| !v.is_finite()) {
            return Err(CliError::bad_input(format!("--table: {v} is not a finite number")));
        }
        robot.flange_for(&ToolPose::new(t[0], t[1], t[2], unit(t[3])))
    } else {
        return Err(CliError::bad_input(
            "give one of --pose, --matrix, --table or --batch (see --help)",
        ));
    };
    let near = a.near.as_deref().map(|v| config(v, a.deg, "--near")).transpose()?;
    let seed = near.unwrap_or([0.0; 6]);
    let sols = match robot.ik(&flange, &seed) {
        Ok(s) => s,
        Err(e) => {
            let code = if matches!(e, IkError::Pose(_)) { 2 } else { 1 };
            if a.json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&json!({"version": 1, "solutions": [], "errors": [{"pose_index": 0, "error": e.to_string()}]})).unwrap()
                );
            }
            return Err(CliError { code, message: e.to_string() });
        }
    };
    let nearest = near.as_ref().and_then(|q| sols.nearest_to(q).copied());
    if a.json {
        let list: Vec<_> = sols
            .iter()
            .map(|s| json!({"pose_index": 0, "q": s.q.map(|v| angle_out(v, a.deg)), "within_limits": s.within_limits, "branch": s.branch}))
            .collect();
        let mut doc = json!({"version": 1, "solutions": list, "errors": []});
        if near.is_some() {
            doc["nearest"] = match nearest {
                Some(s) => json!({"q": s.q.map(|v| angle_out(v, a.deg)), "branch": s.branch}),
                None => serde_json::Value::Null,
            };
        }
        println!("{}", serde_json::to_string_pretty(&doc).unwrap());
    } else {
        println!(
            "{} distinct solutions ({}):",
            sols.len(),
            if a.deg { "degrees" } else { "radians" }
        );
        for s in &sols {
            let b = s.branch;
            println!(
                "  q = {}  {:<5} {:<4} {:<7} {}",
                fmt_q(&s.q, a.deg),
                format!("{:?}", b.shoulder).to_lowercase(),
                format!("{:?}", b.elbow).to_lowercase(),
                format!("{:?}", b.wrist).to_lowercase(),
                limits_word(s.within_limits)
            );
        }
        if near.is_some() {
            match nearest {
                Some(s) => println!("nearest within limits: q = {}", fmt_q(&s.q, a.deg)),
                None => println!("nearest within limits: none"),
            }
        }
    }
    Ok(0)
}

pub(super) fn fmt_q(q: &[f64], deg: bool) -> String {
    let v: Vec<String> = q
        .iter()
        .map(|x| {
            let v = angle_out(*x, deg);
            // No "-0.000000" for round-off around zero.
            format!("{:>10.6}", if v.abs() < 5e-7 { 0.0 } else { v })
        })
        .collect();
    format!("[{}]", v.join(", "))
}

fn limits_word(ok: bool) -> &'static str {
    if ok {
        "within limits"
    } else {
        "OUTSIDE limits"
    }
}

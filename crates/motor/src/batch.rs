//! Batch kinematics (docs/formats.md). IK (`mimesis ik --batch POSES.json`): a file of flange
//! (or tip link) poses in the robot's base frame (no base pose, no tool) → every distinct
//! solution of every pose, with per-pose errors that do not stop the others. FK
//! (`mimesis fk --batch CONFIGS.json`): `{"configurations": [[q1, …, qn], …]}` → the pose of
//! each, `{"version": 1, "poses": [{"q", "T"}]}`.
//!
//! Input `{"poses":[{"pose_index":0, "T":[[r11,r12,r13,px],…,[0,0,0,1]]}]}` (`"version"`
//! optional, 1); output `{"version":1, "solutions":[{"pose_index", "q", "within_limits"}],
//! "errors":[{"pose_index", "error"}]}`.

use nalgebra::Matrix4;
use serde::Serialize;
use serde_json::Value;

use super::chain::Chain;
use super::ik::solve::ChainSolver;
use super::robot::Robot;
use mimesis_core::scene::SCHEMA_VERSION;

/// Why a poses file is unusable as a whole (exit status 2).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PosesFileError {
    /// Not JSON.
    #[error("line {line}, column {column}: not JSON: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// The document's structure is wrong.
    #[error("{0}")]
    Structure(String),
    /// An unsupported version.
    #[error("version {0} is not supported (this program reads version {SCHEMA_VERSION})")]
    Version(String),
}

/// One pose of the file: its index and its matrix, or what is wrong with this entry.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseInput {
    /// `pose_index` as given (or the entry's position in `poses` when it is missing or bad).
    pub pose_index: u64,
    /// The 4×4 matrix, or why this entry has none.
    pub matrix: Result<Matrix4<f64>, String>,
}

/// The array under `key` of a batch document `{"version": 1, KEY: […]}` (`"version"`
/// optional): JSON syntax, the object, the version and the array checked.
fn envelope(text: &str, key: &str) -> Result<Vec<Value>, PosesFileError> {
    let doc: Value = serde_json::from_str(text).map_err(|e| PosesFileError::Json {
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })?;
    let Value::Object(mut obj) = doc else {
        return Err(PosesFileError::Structure(format!(
            "the document must be a JSON object with a \"{key}\" array"
        )));
    };
    if let Some(v) = obj.get("version") {
        if v.as_u64() != Some(u64::from(SCHEMA_VERSION)) {
            return Err(PosesFileError::Version(v.to_string()));
        }
    }
    match obj.remove(key) {
        None => Err(PosesFileError::Structure(format!("missing the \"{key}\" array"))),
        Some(Value::Array(a)) => Ok(a),
        Some(_) => Err(PosesFileError::Structure(format!("\"{key}\" must be an array"))),
    }
}

/// Parses a poses document. Whole-file problems are errors; per-entry problems are kept in
/// [`PoseInput::matrix`] so the other poses are still solved.
pub fn parse_poses(text: &str) -> Result<Vec<PoseInput>, PosesFileError> {
    let poses = &envelope(text, "poses")?;
    let mut entries: Vec<PoseInput> =
        poses.iter().enumerate().map(|(i, p)| parse_entry(i, p)).collect();
    // A pose_index given twice would merge two poses' solutions under one index: the later
    // entry is refused, naming the earlier.
    let mut first: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    for (i, (e, raw)) in entries.iter_mut().zip(poses).enumerate() {
        let given = raw.get("pose_index").and_then(Value::as_u64);
        if let Some(n) = given {
            if let Some(&j) = first.get(&n) {
                e.matrix = Err(format!("poses[{i}].pose_index = {n} is also poses[{j}]'s: each pose needs its own index"));
            } else {
                first.insert(n, i);
            }
        }
    }
    Ok(entries)
}

fn parse_entry(i: usize, p: &Value) -> PoseInput {
    let fallback = i as u64;
    let Some(o) = p.as_object() else {
        return PoseInput {
            pose_index: fallback,
            matrix: Err(format!("poses[{i}] is not an object")),
        };
    };
    let pose_index = match o.get("pose_index") {
        Some(v) => match v.as_u64() {
            Some(n) => n,
            None => {
                return PoseInput {
                    pose_index: fallback,
                    matrix: Err(format!(
                        "poses[{i}].pose_index = {v} is not a non-negative integer"
                    )),
                }
            }
        },
        None => {
            return PoseInput {
                pose_index: fallback,
                matrix: Err(format!("poses[{i}] has no pose_index")),
            }
        }
    };
    PoseInput { pose_index, matrix: parse_matrix(o.get("T"), i) }
}

fn parse_matrix(t: Option<&Value>, i: usize) -> Result<Matrix4<f64>, String> {
    let t = t.ok_or_else(|| format!("poses[{i}] has no T"))?;
    let rows = t
        .as_array()
        .filter(|r| r.len() == 4)
        .ok_or_else(|| format!("poses[{i}].T must be 4 rows of 4 numbers"))?;
    let mut m = Matrix4::zeros();
    for (r, row) in rows.iter().enumerate() {
        let row = row
            .as_array()
            .filter(|c| c.len() == 4)
            .ok_or_else(|| format!("poses[{i}].T[{r}] must be a row of 4 numbers"))?;
        for (c, v) in row.iter().enumerate() {
            m[(r, c)] = v
                .as_f64()
                .ok_or_else(|| format!("poses[{i}].T[{r}][{c}] = {v} is not a number"))?;
        }
    }
    Ok(m)
}

/// One solution in the output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchSolution {
    /// The pose it solves.
    pub pose_index: u64,
    /// Joint values, radians (metres for prismatic joints), base to tip.
    pub q: Vec<f64>,
    /// Whether every joint lies within its limits.
    pub within_limits: bool,
}

/// One failed pose in the output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchError {
    /// The pose.
    pub pose_index: u64,
    /// Why it has no solution.
    pub error: String,
}

/// The output document of `mimesis ik --batch`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchReport {
    /// Schema version (1).
    pub version: u32,
    /// Every distinct solution of every solved pose, in input order.
    pub solutions: Vec<BatchSolution>,
    /// One entry per pose that could not be solved.
    pub errors: Vec<BatchError>,
}

/// Solves every pose (seed: the zero configuration, which picks each joint's representative
/// nearest 0 and θ4 = 0 at a wrist singularity).
pub fn solve_batch(robot: &Robot, poses: &[PoseInput]) -> BatchReport {
    let mut report =
        BatchReport { version: SCHEMA_VERSION, solutions: Vec::new(), errors: Vec::new() };
    for p in poses {
        let result = match &p.matrix {
            Ok(m) => robot.ik_matrix(m, &[0.0; 6]).map_err(|e| e.to_string()),
            Err(e) => Err(e.clone()),
        };
        match result {
            Ok(sols) => report.solutions.extend(sols.iter().map(|s| BatchSolution {
                pose_index: p.pose_index,
                q: s.q.to_vec(),
                within_limits: s.within_limits,
            })),
            Err(error) => report.errors.push(BatchError { pose_index: p.pose_index, error }),
        }
    }
    report
}

/// [`solve_batch`] for a URDF chain: every distinct solution the chain's solver finds (seed:
/// the middle of the joint limits).
pub fn solve_batch_chain(solver: &ChainSolver, poses: &[PoseInput]) -> BatchReport {
    let mut report =
        BatchReport { version: SCHEMA_VERSION, solutions: Vec::new(), errors: Vec::new() };
    let seed = solver.chain().mid_configuration();
    for p in poses {
        let result = match &p.matrix {
            Ok(m) => solver.ik_matrix(m, &seed).map_err(|e| e.to_string()),
            Err(e) => Err(e.clone()),
        };
        match result {
            Ok(sols) => report.solutions.extend(sols.solutions.into_iter().map(|s| {
                BatchSolution { pose_index: p.pose_index, q: s.q, within_limits: s.within_limits }
            })),
            Err(error) => report.errors.push(BatchError { pose_index: p.pose_index, error }),
        }
    }
    report
}

/// Parses a configurations document `{"configurations": [[q1, …, qn], …]}` (`"version"`
/// optional, 1) for an arm of `joints` joints: every entry must have `joints` finite numbers
/// (the first that does not is the error, named by index).
pub fn parse_configurations(text: &str, joints: usize) -> Result<Vec<Vec<f64>>, PosesFileError> {
    let list = envelope(text, "configurations")?;
    list.iter()
        .enumerate()
        .map(|(i, c)| {
            let bad =
                |what: String| PosesFileError::Structure(format!("configurations[{i}]{what}"));
            let vals = c.as_array().ok_or_else(|| bad(" is not an array".into()))?;
            if vals.len() != joints {
                return Err(bad(format!(
                    " has {} values; the arm has {joints} joints",
                    vals.len()
                )));
            }
            vals.iter()
                .enumerate()
                .map(|(k, v)| {
                    v.as_f64()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| bad(format!("[{k}] = {v} is not a finite number")))
                })
                .collect()
        })
        .collect()
}

/// One pose of `mimesis fk --batch`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FkPose {
    /// The configuration, as given.
    pub q: Vec<f64>,
    /// The tip (flange for a DH robot) in the base frame, 4×4 row by row.
    #[serde(rename = "T")]
    pub t: [[f64; 4]; 4],
}

/// The output document of `mimesis fk --batch`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FkReport {
    /// Schema version (1).
    pub version: u32,
    /// One pose per configuration, in input order.
    pub poses: Vec<FkPose>,
}

fn rows(m: &Matrix4<f64>) -> [[f64; 4]; 4] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

/// FK of every configuration of a chain (tip link in the base link's frame).
pub fn fk_batch_chain(chain: &Chain, configurations: &[Vec<f64>]) -> FkReport {
    let poses = configurations
        .iter()
        .map(|q| FkPose { q: q.clone(), t: rows(&chain.fk_xform(q).to_matrix()) })
        .collect();
    FkReport { version: SCHEMA_VERSION, poses }
}

/// FK of every configuration of a DH robot (flange in the base frame; six values each).
pub fn fk_batch_dh(robot: &Robot, configurations: &[Vec<f64>]) -> FkReport {
    let poses = configurations
        .iter()
        .map(|q| {
            let c: [f64; 6] = std::array::from_fn(|i| q.get(i).copied().unwrap_or(0.0));
            FkPose { q: q.clone(), t: rows(&robot.fk_frame(&c).to_matrix()) }
        })
        .collect();
    FkReport { version: SCHEMA_VERSION, poses }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_pose_errors_do_not_stop_the_others() {
        let r = Robot::puma560();
        let good = r.fk(&[0.1, 0.2, -0.3, 0.4, 0.5, 0.6]).to_homogeneous();
        let rows: Vec<Vec<f64>> = (0..4).map(|i| (0..4).map(|j| good[(i, j)]).collect()).collect();
        let doc = serde_json::json!({"poses": [
            {"pose_index": 0, "T": rows},
            {"pose_index": 1, "T": [[1,0,0,5],[0,1,0,0],[0,0,1,0],[0,0,0,1]]},
            {"pose_index": 2, "T": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]},
            {"pose_index": 3, "T": [[1,0,0],[0,1,0,0]]},
            {"T": rows},
            {"pose_index": 5, "T": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,"x",1]]}
        ]});
        let poses = parse_poses(&doc.to_string()).unwrap();
        let rep = solve_batch(&r, &poses);
        assert_eq!(rep.solutions.iter().filter(|s| s.pose_index == 0).count(), 8);
        let errs: Vec<_> = rep.errors.iter().map(|e| (e.pose_index, e.error.as_str())).collect();
        assert_eq!(errs.len(), 5, "{errs:?}");
        assert!(errs[0].1.contains("beyond the arm's reach"));
        assert!(errs[1].1.contains("not orthonormal"));
        assert!(errs[2].1.contains("4 rows"));
        assert!(errs[3].1.contains("poses[4] has no pose_index"));
        assert!(errs[4].1.contains("T[3][2]"));
    }

    #[test]
    fn a_pose_index_given_twice_is_refused_for_the_later_entry() {
        let id = [
            [1.0, 0.0, 0.0, 0.4],
            [0.0, 1.0, 0.0, 0.1],
            [0.0, 0.0, 1.0, 0.5],
            [0.0, 0.0, 0.0, 1.0],
        ];
        let doc = serde_json::json!({"poses": [
            {"pose_index": 7, "T": id}, {"pose_index": 7, "T": id}, {"pose_index": 8, "T": id}
        ]});
        let poses = parse_poses(&doc.to_string()).unwrap();
        assert!(poses[0].matrix.is_ok() && poses[2].matrix.is_ok());
        let e = poses[1].matrix.as_ref().unwrap_err();
        assert!(e.contains("poses[1].pose_index = 7") && e.contains("poses[0]"), "{e}");
    }

    #[test]
    fn unusable_files() {
        assert!(matches!(parse_poses("[1, 2"), Err(PosesFileError::Json { .. })));
        assert!(matches!(parse_poses("[]"), Err(PosesFileError::Structure(_))));
        assert!(matches!(parse_poses("{\"poses\": 3}"), Err(PosesFileError::Structure(_))));
        assert!(matches!(
            parse_poses("{\"version\": 2, \"poses\": []}"),
            Err(PosesFileError::Version(_))
        ));
        assert_eq!(parse_poses("{\"poses\": []}").unwrap(), vec![]);
    }

    #[test]
    fn configurations_files() {
        let c = parse_configurations("{\"configurations\": [[0,1,2],[3,4,5.5]]}", 3).unwrap();
        assert_eq!(c, vec![vec![0.0, 1.0, 2.0], vec![3.0, 4.0, 5.5]]);
        let e = parse_configurations("{\"configurations\": [[0,1,2],[3,4]]}", 3).unwrap_err();
        assert!(e.to_string().contains("configurations[1] has 2 values"), "{e}");
        let e = parse_configurations("{\"configurations\": [[0,\"x\",2]]}", 3).unwrap_err();
        assert!(e.to_string().contains("configurations[0][1]"), "{e}");
        assert!(parse_configurations("{\"version\": 3, \"configurations\": []}", 3).is_err());
        assert!(parse_configurations("{}", 3).is_err());
        let r = Robot::puma560();
        let rep = fk_batch_dh(&r, &[vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6]]);
        let m = r.fk(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]).to_homogeneous();
        assert!((rep.poses[0].t[1][3] - m[(1, 3)]).abs() < 1e-15);
    }
}

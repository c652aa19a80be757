//! Where an arm reaches from its mount: a grid over the table, each cell tried with the tool
//! pointing straight down at several heights and yaws, each pose solved by the arm's inverse
//! kinematics (every solution of a closed form, every seed of the numerical solver) for a
//! solution within the joint limits. What a mount is chosen with: imitation grasps from above,
//! so a cell the arm cannot point down at is a cell it cannot pick from or place on.
//!
//! Frame and units: the table frame (metres, radians), heights of the tool centre point over
//! the table surface.

use serde::Serialize;

use super::arm_model::{ArmKinematics, ArmModel};
use super::table::ToolPose;
use mimesis_core::scene::{TABLE_LENGTH, TABLE_WIDTH};

/// The grid and poses tried.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReachParams {
    /// Cells along the table's length (x).
    pub columns: usize,
    /// Cells across its width (y).
    pub rows: usize,
    /// Heights of the tool centre point over the table, metres.
    pub heights: Vec<f64>,
    /// Yaws tried at each cell and height: this many, evenly over a half turn (a parallel
    /// gripper is symmetric under a half turn).
    pub yaws: usize,
}

impl Default for ReachParams {
    /// 24 × 16 cells (5 cm), the grasp and carry heights of imitation (0, 0.06 and 0.12 m),
    /// 6 yaws (every 30°).
    fn default() -> Self {
        ReachParams { columns: 24, rows: 16, heights: vec![0.0, 0.06, 0.12], yaws: 6 }
    }
}

/// How much of the table an arm reaches pointing down.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReachMap {
    /// What was tried.
    pub params: ReachParams,
    /// Per cell, row-major from the cell at the table frame's origin (`y` outer, `x` inner):
    /// the fraction of its heights × yaws the arm reaches, in [0, 1]. A cell's poses are at its
    /// centre.
    pub cells: Vec<f64>,
    /// Poses reached of all tried.
    pub reached: usize,
    /// Poses tried.
    pub tried: usize,
}

impl ReachMap {
    /// The centre of cell `(column, row)` in the table frame, metres.
    pub fn centre(params: &ReachParams, column: usize, row: usize) -> (f64, f64) {
        (
            TABLE_LENGTH * (column as f64 + 0.5) / params.columns as f64,
            TABLE_WIDTH * (row as f64 + 0.5) / params.rows as f64,
        )
    }

    /// The fraction of tried poses reached, in [0, 1].
    pub fn coverage(&self) -> f64 {
        if self.tried == 0 {
            0.0
        } else {
            self.reached as f64 / self.tried as f64
        }
    }

    /// The fraction of the poses whose cell centre lies in the rectangle `x0..=x1 × y0..=y1`
    /// (table frame, metres) that the arm reaches; `None` when no cell centre lies in it.
    pub fn coverage_within(&self, x0: f64, x1: f64, y0: f64, y1: f64) -> Option<f64> {
        let p = &self.params;
        let (mut sum, mut n) = (0.0, 0usize);
        for r in 0..p.rows {
            for c in 0..p.columns {
                let (x, y) = Self::centre(p, c, r);
                if (x0..=x1).contains(&x) && (y0..=y1).contains(&y) {
                    sum += self.cells[r * p.columns + c];
                    n += 1;
                }
            }
        }
        (n > 0).then(|| sum / n as f64)
    }
}

/// The reach map of `arm` (at its mount): every cell's poses solved from the arm's home
/// configuration; `progress` is called after each row with the rows done.
pub fn reach_map(
    arm: &ArmModel,
    params: &ReachParams,
    mut progress: impl FnMut(usize),
) -> ReachMap {
    let home = arm.home();
    let per_cell = params.heights.len() * params.yaws;
    let mut cells = Vec::with_capacity(params.columns * params.rows);
    let mut reached = 0;
    for r in 0..params.rows {
        for c in 0..params.columns {
            let (x, y) = ReachMap::centre(params, c, r);
            let mut here = 0;
            for &z in &params.heights {
                for k in 0..params.yaws {
                    let yaw = std::f64::consts::PI * k as f64 / params.yaws as f64;
                    if reaches(arm, &ToolPose::new(x, y, z, yaw), &home) {
                        here += 1;
                    }
                }
            }
            reached += here;
            cells.push(if per_cell == 0 { 0.0 } else { here as f64 / per_cell as f64 });
        }
        progress(r + 1);
    }
    ReachMap {
        params: params.clone(),
        cells,
        reached,
        tried: per_cell * params.columns * params.rows,
    }
}

/// Whether some solution within the joint limits puts the tool at `pose`.
fn reaches(arm: &ArmModel, pose: &ToolPose, home: &[f64]) -> bool {
    match arm {
        ArmModel::Chain(c) => c.solve_within_limits(pose, home).is_some(),
        ArmModel::Dh(r) => r.ik_tool_nearest(pose, home).is_ok(),
    }
}

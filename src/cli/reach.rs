//! `mimesis reach`: where an arm reaches over the table from its mount, pointing down — what a
//! mount is chosen with, before imitating.

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use super::robot_args::RobotArgs;
use super::{CliError, CliResult};
use crate::motor::{reach_map, ArmModel, ReachParams};
use crate::report::{draw_table_map, TableMap};
use crate::world::generate::{REACH_X, REACH_Y};

const REACH_HELP: &str = "\
Each cell of a grid over the table (24 × 16 cells of 5 cm) is tried with the tool centre point
pointing straight down at 0, 0.06 and 0.12 m over the table (imitation's grasp and carry
heights) and 6 yaws over a half turn; a pose counts when some inverse-kinematics solution
within the joint limits reaches it. Prints the share of poses reached over the whole table and
over the band where the simulated world puts objects (x 0.15-1.05 m, y 0.12-0.68 m).

--json prints {\"version\":1, \"robot\", \"base\":[x,y,z], \"columns\", \"rows\",
\"heights\", \"yaws\", \"cells\":[fraction per cell, row-major from the origin],
\"reached\", \"tried\", \"coverage\", \"object_band\"}.

Examples:
  mimesis reach --robot ur5e --plot ur5e-reach.png
  mimesis reach --robot arm.urdf --mount 0.6 -0.2 0 0 0 90 --deg";

/// Arguments of `mimesis reach`.
#[derive(Debug, clap::Args)]
#[command(after_help = REACH_HELP)]
pub struct ReachArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Knowledge base whose robots/ directory names are looked up in.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Also draw the map: each cell coloured by the share of its poses reached, the base
    /// marked (PNG).
    #[arg(long, value_name = "PNG")]
    plot: Option<PathBuf>,
    /// Print only a JSON document on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `mimesis reach`.
pub fn run_reach(a: ReachArgs) -> CliResult {
    let arm = a.robot.load(&a.kb)?;
    let params = ReachParams::default();
    let bar = ProgressBar::new(params.rows as u64);
    bar.set_style(
        ProgressStyle::with_template("reach {bar:30} {pos}/{len} rows [{elapsed}]")
            .expect("a valid template"),
    );
    let map = reach_map(&arm, &params, |r| bar.set_position(r as u64));
    bar.finish_and_clear();
    let base = base_position(&arm);
    let band = map.coverage_within(REACH_X.0, REACH_X.1, REACH_Y.0, REACH_Y.1).unwrap_or(0.0);
    if let Some(p) = &a.plot {
        let title = format!(
            "{} pointing down: {:.1} % of the table, {:.1} % of the object band",
            arm.name(),
            100.0 * map.coverage(),
            100.0 * band
        );
        let marks = [((base[0], base[1]), "base")];
        let figure = TableMap {
            title: &title,
            columns: params.columns,
            rows: params.rows,
            values: &map.cells,
            marks: &marks,
        };
        draw_table_map(&figure, p).map_err(|e| CliError::write(p, e))?;
    }
    if a.json {
        let doc = json!({
            "version": 1,
            "robot": arm.name(),
            "base": base,
            "columns": params.columns,
            "rows": params.rows,
            "heights": params.heights,
            "yaws": params.yaws,
            "cells": map.cells,
            "reached": map.reached,
            "tried": map.tried,
            "coverage": map.coverage(),
            "object_band": band,
        });
        say!("{}", serde_json::to_string_pretty(&doc).expect("JSON values serialise"));
    } else {
        say!(
            "{} (base at ({:.3}, {:.3}, {:.3}) m) points its tool down at {} of {} poses: {:.1} % of the table, {:.1} % of the object band",
            arm.name(),
            base[0],
            base[1],
            base[2],
            map.reached,
            map.tried,
            100.0 * map.coverage(),
            100.0 * band
        );
        if let Some(p) = &a.plot {
            say!("wrote {}", p.display());
        }
    }
    Ok(if map.reached > 0 { 0 } else { 1 })
}

/// Where the arm's base stands in the table frame, metres.
fn base_position(arm: &ArmModel) -> [f64; 3] {
    let p = arm.kinematics().link_points(&arm.home())[0];
    [p.x, p.y, p.z]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The help text states the grid, heights, yaws and band: they must be the ones used.
    #[test]
    fn the_help_states_the_parameters_used() {
        let p = ReachParams::default();
        assert_eq!((p.columns, p.rows, p.yaws), (24, 16, 6));
        assert_eq!(p.heights, [0.0, 0.06, 0.12]);
        assert_eq!((REACH_X, REACH_Y), ((0.15, 1.05), (0.12, 0.68)));
        for text in ["24 × 16", "0, 0.06 and 0.12 m", "6 yaws", "x 0.15-1.05 m, y 0.12-0.68 m"] {
            assert!(REACH_HELP.contains(text), "{text}");
        }
    }
}

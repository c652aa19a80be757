//! `mimesis ground`: what a symbol means — its domain, prototype, region and bounds, the
//! points that formed it, and the objects of a scene it holds for.

use std::path::PathBuf;

use super::{CliError, CliResult};
use crate::concepts::{Knowledge, ACTION};
use crate::logic::GroundError;

/// Arguments of `mimesis ground`.
#[derive(Debug, clap::Args)]
pub struct GroundArgs {
    /// The symbol: a concept of the knowledge base (e.g. red, rectangle, move_left).
    symbol: String,
    /// Knowledge-base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// A scene (scene JSON, observation JSON, or an image with --calib): list the objects the
    /// symbol holds for, with their typicality.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// The camera calibration, when --scene is an image.
    #[arg(long)]
    calib: Option<PathBuf>,
    /// Draw the region and its points in the domain's two main dimensions (PNG, or SVG by
    /// extension).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Print the JSON document (stdout carries only it).
    #[arg(long)]
    json: bool,
}

/// Runs `mimesis ground`.
pub fn run(a: GroundArgs) -> CliResult {
    let k = Knowledge::load(&a.kb).map_err(CliError::bad_input)?;
    let situation = match &a.scene {
        Some(p) => Some(
            crate::imitation::input::load_situation(p, a.calib.as_deref())
                .map_err(CliError::bad_input)?,
        ),
        None => None,
    };
    let report = crate::logic::ground(&k, &a.symbol, situation.as_ref()).map_err(|e| match e {
        GroundError::Unknown { symbol, known } => CliError::bad_input(format!(
            "no concept {symbol:?} in {}; known: {}",
            a.kb.display(),
            known.join(", ")
        )),
        e => CliError::bad_input(e),
    })?;
    let (domain, g, holds) = (report.domain, &report.grounding, &report.holds);
    if let Some(p) = &a.plot {
        let objects = situation.as_ref().map(|s| s.scene.objects.clone()).unwrap_or_default();
        if domain == ACTION {
            let space = k.actions.as_ref().ok_or_else(|| CliError::bad_input("no Action Space"))?;
            crate::concepts::plot_action_space(space, p).map_err(CliError::bad_input)?;
        } else {
            crate::concepts::concept_png(&k, domain, &a.symbol, &objects, p)
                .map_err(CliError::bad_input)?;
        }
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report.to_json()).expect("JSON values serialise")
        );
    } else {
        println!("{} is a concept of the {domain} domain ({})", a.symbol, g.dimensions.join(", "));
        for (i, r) in g.regions.iter().enumerate() {
            let p: Vec<String> = r.prototype.iter().map(|v| format!("{v:.3}")).collect();
            println!(
                "  region {}: prototype [{}], ellipsoid radius {:.2}, bounded by {} neighbours, formed from {} points",
                i + 1,
                p.join(", "),
                r.radius,
                r.cell.len(),
                r.members.len()
            );
        }
        if situation.is_some() {
            if holds.is_empty() {
                println!("  holds for nothing in the scene");
            }
            for (o, t) in holds {
                println!("  holds for {o} (typicality {t:.2})");
            }
        }
        if let Some(p) = &a.plot {
            eprintln!("plot: {}", p.display());
        }
    }
    Ok(0)
}

//! `mimesis check`: validate a scene, observation or calibration file.

use std::path::PathBuf;

use super::{CliError, CliResult};
use crate::scene::{Calibration, Scene, Strictness};

/// Arguments of `mimesis check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The file: a scene JSON, an observation JSON (`observe --json`: checked as the scene
    /// commands read it, its last key-frame's objects), or a calibration JSON with `--calib`.
    file: PathBuf,
    /// The file is a calibration (image/table point pairs), not a scene.
    #[arg(long)]
    calib: bool,
    /// Also require a physical scene: every object on the table, none overlapping.
    #[arg(long)]
    physical: bool,
}

/// Runs `mimesis check`.
pub fn run(args: CheckArgs) -> CliResult {
    if args.calib {
        let c = Calibration::load(&args.file).map_err(CliError::bad_input)?;
        println!(
            "{}: calibration with {} point pairs, image {}x{}: ok",
            args.file.display(),
            c.image_points.len(),
            c.image_size[0],
            c.image_size[1]
        );
        return Ok(0);
    }
    // Read once; an unreadable file is left to the scene reader, which names the cause.
    let text = std::fs::read_to_string(&args.file).ok();
    if let Some((text, keyframes)) = text.as_deref().and_then(|t| Some((t, keyframes_of(t)?))) {
        let sit = crate::imitation::input::situation_from_json(text, &args.file)
            .map_err(CliError::bad_input)?;
        if args.physical {
            sit.scene.validate(&args.file, Strictness::Physical).map_err(CliError::bad_input)?;
        }
        println!(
            "{}: observation with {keyframes} key-frames; as a scene, {} objects (its last key-frame's) and {} motions: ok",
            args.file.display(),
            sit.scene.objects.len(),
            sit.motions.len()
        );
    } else {
        let s = match &text {
            Some(t) => Scene::from_json_str(t, &args.file),
            None => Scene::load(&args.file),
        }
        .map_err(CliError::bad_input)?;
        if args.physical {
            s.validate(&args.file, Strictness::Physical).map_err(CliError::bad_input)?;
        }
        println!(
            "{}: scene with {} objects and {} zones: ok",
            args.file.display(),
            s.objects.len(),
            s.zones.len()
        );
    }
    Ok(0)
}

/// The key-frame count of a text that is an observation (JSON with `objects_at_keyframes`);
/// `None` for anything else, which is then read as a scene (and its errors named as such).
fn keyframes_of(text: &str) -> Option<usize> {
    let v: serde_json::Value = serde_json::from_str(text).ok()?;
    Some(v.get("objects_at_keyframes")?.as_array()?.len())
}

//! `mimesis calibrate`, `mimesis fit` and `mimesis observe`: the perception commands.

use std::path::PathBuf;

use super::{CliError, CliResult};

/// The perception commands (flattened into the top level: `mimesis observe …`).
#[derive(Debug, clap::Subcommand)]
pub enum PerceptionCommand {
    /// Calibrate the camera from a photo of a printed chessboard lying on the table.
    ///
    /// The board's first inner corner (as OpenCV orders them) is the table origin, its rows run
    /// along +x. Writes CALIB in the calibration format (image points = the corners found) and
    /// prints the homography (pixels → metres) with the reprojection error.
    Calibrate(CalibrateArgs),
    /// Fit one superellipse per label of an integer-labelled PNG (0 = background), in pixels.
    Fit(FitArgs),
    /// Observe a demonstration video or ROS 2 bag: hand trajectory, key-frames, objects at
    /// key-frames.
    ///
    /// With --scene IMAGE instead of VIDEO: the objects of a single image (a scene JSON) — a
    /// render of the simulator or a photo: without calibration markers in it, the table is
    /// learned from the image (a warning says so). Exit 2 for an image with no table in it.
    Observe(ObserveArgs),
}

/// Arguments of `mimesis calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// Photo of the chessboard on the table.
    pub image: PathBuf,
    /// Inner corners, COLSxROWS (e.g. 9x6).
    #[arg(long, value_parser = parse_board)]
    pub chessboard: (i32, i32),
    /// Side of one square, metres.
    #[arg(long)]
    pub square: f64,
    /// Where to write the calibration JSON.
    #[arg(long)]
    pub out: PathBuf,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `mimesis fit`.
#[derive(Debug, clap::Args)]
pub struct FitArgs {
    /// An integer-labelled image (8- or 16-bit PNG), 0 = background.
    pub labels: PathBuf,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `mimesis observe`.
#[derive(Debug, clap::Args)]
pub struct ObserveArgs {
    /// The demonstration video (e.g. demo.avi), or a ROS 2 bag (MCAP, e.g. demo.mcap) holding
    /// the camera's images.
    #[arg(required_unless_present = "scene", conflicts_with = "scene")]
    pub video: Option<PathBuf>,
    /// The bag's camera topic: sensor_msgs/msg/Image (bgr8, rgb8, mono8, bgra8, rgba8) or
    /// sensor_msgs/msg/CompressedImage (JPEG, PNG). Default: /camera/image_raw, or the bag's
    /// only image topic.
    #[arg(long, conflicts_with = "scene")]
    pub topic: Option<String>,
    /// Perceive a single image instead (a render, or a photo without markers): objects only,
    /// as a scene JSON.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The calibration JSON (image/table point pairs).
    #[arg(long)]
    pub calib: PathBuf,
    /// Print the observation JSON on stdout (warnings inside it and on stderr).
    #[arg(long)]
    pub json: bool,
    /// Where to draw the trajectory plot (PNG) without --json; default: next to the video,
    /// `<video stem>_trajectory.png`.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

fn parse_board(s: &str) -> Result<(i32, i32), String> {
    let (c, r) =
        s.split_once(['x', 'X']).ok_or_else(|| format!("`{s}`: expected COLSxROWS, e.g. 9x6"))?;
    let c: i32 = c.trim().parse().map_err(|_| format!("`{s}`: `{c}` is not a whole number"))?;
    let r: i32 = r.trim().parse().map_err(|_| format!("`{s}`: `{r}` is not a whole number"))?;
    if c < 2 || r < 2 {
        return Err(format!("`{s}`: a chessboard needs at least 2x2 inner corners"));
    }
    Ok((c, r))
}

/// Runs a perception command.
pub fn run(cmd: PerceptionCommand) -> CliResult {
    match cmd {
        PerceptionCommand::Calibrate(a) => vision::calibrate(a),
        PerceptionCommand::Fit(a) => vision::fit(a),
        PerceptionCommand::Observe(a) => vision::observe(a),
    }
}

#[cfg(not(feature = "vision"))]
mod vision {
    use super::*;

    fn unavailable(what: &str) -> CliResult {
        Err(CliError::cannot(format!(
            "`mimesis {what}` reads images through OpenCV: this build has no `vision` feature"
        )))
    }
    pub fn calibrate(_: CalibrateArgs) -> CliResult {
        unavailable("calibrate")
    }
    pub fn fit(_: FitArgs) -> CliResult {
        unavailable("fit")
    }
    pub fn observe(_: ObserveArgs) -> CliResult {
        unavailable("observe")
    }
}

#[cfg(feature = "vision")]
mod vision {
    use super::*;
    use crate::perception::{calibrate as cal, labels};
    use serde_json::json;

    pub fn calibrate(a: CalibrateArgs) -> CliResult {
        if !(a.square.is_finite() && a.square > 0.0) {
            return Err(CliError::bad_input(format!(
                "--square {}: must be a positive length in metres",
                a.square
            )));
        }
        let path = a.image.display().to_string();
        let img = match mimesis_media::read_image(&a.image, mimesis_media::ImageMode::Color) {
            Ok(img) => img,
            Err(e @ mimesis_media::MediaError::Load(_)) => return Err(CliError::cannot(e)),
            Err(_) => return Err(CliError::bad_input(format!("cannot read {path} as an image"))),
        };
        let (cols, rows) = a.chessboard;
        let c = cal::chessboard(&img, cols, rows, a.square, &path).map_err(|e| match e {
            cal::CalibrateError::OpenCv(_) => CliError::cannot(e),
            _ => CliError::bad_input(e),
        })?;
        if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| CliError::write(dir, e))?;
        }
        c.calibration.save(&a.out).map_err(|e| CliError::write(&a.out, e))?;
        let doc = json!({
            "version": 1,
            "corners": c.calibration.image_points.len(),
            "homography": c.view.image_to_table.rows(),
            "reprojection_rms_px": c.view.rms_px,
            "reprojection_max_px": c.view.max_px,
        });
        if a.json {
            println!("{}", serde_json::to_string_pretty(&doc).expect("json"));
        } else {
            println!(
                "{}: {} corners, reprojection error rms {:.3} px, max {:.3} px; calibration written to {}",
                path,
                c.calibration.image_points.len(),
                c.view.rms_px,
                c.view.max_px,
                a.out.display()
            );
        }
        Ok(0)
    }

    pub fn fit(a: FitArgs) -> CliResult {
        let img = labels::read_labels(&a.labels).map_err(CliError::bad_input)?;
        let fits = labels::fit_labels(&img).map_err(CliError::cannot)?;
        for w in &fits.warnings {
            eprintln!("warning: {w}");
        }
        if a.json {
            let doc = json!({"version": 1, "regions": fits.regions, "warnings": fits.warnings});
            println!("{}", serde_json::to_string_pretty(&doc).expect("json"));
        } else {
            println!(
                "{}: {} regions (pixels; x = column, y = row)",
                a.labels.display(),
                fits.regions.len()
            );
            for r in &fits.regions {
                println!(
                    "  label {:>3}: a {:.2} b {:.2} m {:.2} centre ({:.2}, {:.2}) θ {:.1}° rms {:.3}",
                    r.label,
                    r.a,
                    r.b,
                    r.m,
                    r.x,
                    r.y,
                    r.theta.to_degrees(),
                    r.rms
                );
            }
        }
        Ok(0)
    }

    pub fn observe(a: ObserveArgs) -> CliResult {
        use crate::perception::{self as p, plot};
        use crate::scene::Calibration;
        let calib = Calibration::load(&a.calib).map_err(CliError::bad_input)?;
        let bad = |e: p::PerceptionError| match e {
            p::PerceptionError::OpenCv(_) => CliError::cannot(e),
            _ => CliError::bad_input(e),
        };
        if let Some(img) = &a.scene {
            let (scene, warnings) = p::perceive_scene_report(img, &calib).map_err(bad)?;
            for w in &warnings {
                eprintln!("warning: {w}");
            }
            if a.json {
                println!("{}", scene.to_json_pretty());
            } else {
                println!("{}: {} objects", img.display(), scene.objects.len());
                for o in &scene.objects {
                    println!("  {}", describe(o));
                }
            }
            return Ok(0);
        }
        let video = a.video.as_ref().expect("clap requires VIDEO without --scene");
        let opts =
            p::ObserveOptions { progress: !a.quiet, topic: a.topic.clone(), ..Default::default() };
        let obs = p::observe_with(video, &calib, &opts).map_err(bad)?;
        for w in &obs.warnings {
            eprintln!("warning: {w}");
        }
        if a.json {
            println!("{}", obs.to_json_pretty());
            return Ok(0);
        }
        println!(
            "{}: {} frames at {} fps, hand seen in {} frames, {} key-frames {:?}",
            video.display(),
            obs.frames,
            obs.fps,
            obs.hand.iter().filter(|h| h.visible).count(),
            obs.keyframes.len(),
            obs.keyframes
        );
        for k in &obs.objects_at_keyframes {
            println!("key-frame {}: {} objects", k.frame, k.objects.len());
            for o in &k.objects {
                println!("  {}", describe(o));
            }
        }
        for m in &obs.motions {
            println!("motion {} → {}", m.from, m.to);
        }
        println!(
            "{:.0} frames/s end to end ({:.2} s, of which {:.2} s decoding the video); perception alone {:.0} frames/s",
            obs.timing.frames_per_second, obs.timing.seconds, obs.timing.decode_seconds, obs.timing.processing_frames_per_second
        );
        let plot_path = a.plot.clone().unwrap_or_else(|| {
            let stem = video
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "observe".into());
            video.with_file_name(format!("{stem}_trajectory.png"))
        });
        plot::trajectory_png(&obs, &plot_path).map_err(CliError::cannot)?;
        println!("trajectory plot: {}", plot_path.display());
        Ok(0)
    }

    fn describe(o: &crate::scene::SceneObject) -> String {
        format!(
            "{:<5} a {:.1} mm  b {:.1} mm  m {:.2}  at ({:.3}, {:.3}) m  θ {:.1}°  hsv ({:.0}°, {:.2}, {:.2})",
            o.id,
            o.shape.a * 1e3,
            o.shape.b * 1e3,
            o.shape.m,
            o.pose.x,
            o.pose.y,
            o.pose.theta.to_degrees(),
            o.color.h,
            o.color.s,
            o.color.v
        )
    }
}

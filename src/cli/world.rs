//! `mimesis world`: the simulated table world — demonstrations, scenes, training motions.

use std::path::PathBuf;

use clap::{Args, Subcommand};

use super::{CliError, CliResult};
use crate::scene::Hsv;
use crate::world::{self, BagImages, Difficulty, VideoCodec, WorldError};

/// Arguments of `mimesis world`.
#[derive(Debug, Args)]
pub struct WorldArgs {
    #[command(subcommand)]
    command: WorldCommand,
}

#[derive(Debug, Subcommand)]
enum WorldCommand {
    /// Record a teacher demonstrating a task (one step, or several in sequence: line_up,
    /// sort_by_color): demo.avi (or with --bag a ROS 2 bag, demo.mcap), calibration.json,
    /// scene.json, truth.json (with the steps).
    Demo(DemoArgs),
    /// Generate a scene: scene.png, scene.json, calibration.json (with the task's zones).
    Scene(SceneArgs),
    /// Write labelled simple motions of teachers as a trajectory CSV (label,demo,t,x,y,theta).
    Motions(MotionsArgs),
}

/// Arguments of `mimesis world demo`.
#[derive(Debug, Args)]
#[command(after_help = TASKS_HELP)]
struct DemoArgs {
    /// The task: place_next_to, place_next_to_orange, place_at (one step), line_up (two
    /// steps), sort_by_color (2-4 steps).
    #[arg(long)]
    task: String,
    /// Number of steps (pick-and-place moves); only sort_by_color can vary (2-4). Default:
    /// the task's fixed count, or for sort_by_color a count drawn from the seed.
    #[arg(long)]
    steps: Option<usize>,
    /// Seed: the scene, the teacher and the pixels follow from it.
    #[arg(long)]
    seed: u64,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// How hard the pixels are for perception.
    #[arg(long, value_enum, default_value_t = Difficulty::Normal)]
    difficulty: Difficulty,
    /// How demo.avi is stored: h264 (as a phone or camera writes it: CRF 23, YUV 4:2:0, about
    /// 30 KB for a 10 s demo), mjpg (a webcam's: JPEG quality 90), or lossless: raw (1.2 MB a
    /// frame, fastest to read) or ffv1 (2.5x smaller than raw, about 20x slower to decode).
    #[arg(long, value_enum, default_value_t = VideoCodec::H264)]
    codec: VideoCodec,
    /// Record the demonstration as a ROS 2 bag, demo.mcap (rosbag2, MCAP storage), instead of
    /// demo.avi: raw (the default) puts sensor_msgs/msg/Image frames (bgr8, lossless, 0.9 MB
    /// each) on /camera/image_raw; jpeg puts sensor_msgs/msg/CompressedImage frames (JPEG
    /// quality 90) on /camera/image_raw/compressed. Stamped in simulated time from 0 at 30 fps.
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "raw", value_name = "IMAGES", conflicts_with = "codec")]
    bag: Option<BagImages>,
    /// The colour of the teacher's sleeve as H,S,V (hue in degrees 0-360, saturation and value
    /// 0-1), e.g. 0,0.75,0.35 for a dark red or 0,0,0.3 for a grey one; default: the seed's
    /// blue (about 220,0.35,0.30). The scene, the motion and truth.json stay the seed's.
    #[arg(long, value_parser = parse_hsv, value_name = "H,S,V")]
    sleeve: Option<Hsv>,
}

/// A colour `H,S,V`: hue in degrees [0, 360), saturation and value in [0, 1].
fn parse_hsv(text: &str) -> Result<Hsv, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [h, s, v] = parts[..] else {
        return Err(format!("{text:?} is not H,S,V (three numbers separated by commas)"));
    };
    let num = |what: &str, x: &str, max: f64| match x.parse::<f64>() {
        Ok(n) if n.is_finite() && (0.0..=max).contains(&n) => Ok(n),
        _ => Err(format!("{what} {x:?} is not a number in [0, {max}]")),
    };
    let h = num("hue", h, 360.0)?;
    Ok(Hsv { h: h % 360.0, s: num("saturation", s, 1.0)?, v: num("value", v, 1.0)? })
}

/// Arguments of `mimesis world scene`.
#[derive(Debug, Args)]
#[command(after_help = TASKS_HELP)]
struct SceneArgs {
    /// Seed of the scene.
    #[arg(long)]
    seed: u64,
    /// Number of random objects (besides the task's own objects with --task). Required
    /// without --task; with it, the default is the demo's count for the seed (2-4), so the
    /// scene is the initial scene of `world demo` with the same task, steps and seed.
    #[arg(long)]
    objects: Option<usize>,
    /// Also place objects that can fill this task's roles (and, for sort_by_color, the zones
    /// they need).
    #[arg(long)]
    task: Option<String>,
    /// With --task: the step count the scene is made for (sort_by_color: 2-4, one object
    /// and zone per step). Default as for `world demo`.
    #[arg(long, requires = "task")]
    steps: Option<usize>,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// How hard the pixels of scene.png are.
    #[arg(long, value_enum, default_value_t = Difficulty::Normal)]
    difficulty: Difficulty,
}

/// Arguments of `mimesis world motions`.
#[derive(Debug, Args)]
struct MotionsArgs {
    /// Teachers' seeds, an inclusive range A..B (or one seed).
    #[arg(long, allow_hyphen_values = true)]
    seeds: String,
    /// Output CSV file.
    #[arg(long)]
    out: PathBuf,
}

const TASKS_HELP: &str = "\
Tasks:
  place_next_to         1 step: the yellow rectangle next to the red rectangle
  place_next_to_orange  1 step: the yellow rectangle next to the orange rectangle
  place_at              1 step: the blue rectangle to (0.90 m, 0.22 m, 0 rad)
  line_up               2 steps: green circle next to red square, then blue circle next to
                        the green one on the far side, same line
  sort_by_color         2-4 steps (--steps): red square, blue circle, green rectangle,
                        yellow circle (first N) each into its zone red_bin, blue_bin,
                        green_bin, yellow_bin (0.16 m taped squares along the robot's side)

truth.json lists the steps: {from, to, object, reference, zone, target} per step; scene.json
and calibration.json list the zones.";

fn map(e: WorldError) -> CliError {
    match e {
        WorldError::Vision { .. } => CliError::cannot(e),
        _ => CliError::bad_input(e),
    }
}

/// Runs `mimesis world`.
pub fn run(args: WorldArgs) -> CliResult {
    match args.command {
        WorldCommand::Demo(a) => demo(a),
        WorldCommand::Scene(a) => scene(a),
        WorldCommand::Motions(a) => motions(a),
    }
}

fn demo(a: DemoArgs) -> CliResult {
    let d = match a.steps {
        Some(n) => world::Demo::new_with_steps(&a.task, a.seed, a.difficulty, n),
        None => world::Demo::new(&a.task, a.seed, a.difficulty),
    }
    .map_err(map)?;
    let d = match a.sleeve {
        Some(sleeve) => d.with_sleeve(sleeve),
        None => d,
    };
    write_demo(&d, &a)
}

#[cfg(feature = "vision")]
fn write_demo(d: &world::Demo, a: &DemoArgs) -> CliResult {
    let files = match a.bag {
        Some(images) => world::write_demo_bag(d, &a.out, true, images),
        None => world::write_demo_with(d, &a.out, true, a.codec),
    }
    .map_err(map)?;
    eprintln!(
        "{}: {} frames ({:.1} s) of task {} in {} step(s) by teacher {}, key-frames {:?}",
        files.video.display(),
        d.frames(),
        d.frames() as f64 / world::FPS as f64,
        d.task.name,
        d.steps.len(),
        d.seed,
        d.keyframes()
    );
    Ok(0)
}

#[cfg(not(feature = "vision"))]
fn write_demo(d: &world::Demo, a: &DemoArgs) -> CliResult {
    d.write_json_files(&a.out).map_err(map)?;
    Err(CliError::cannot(format!(
        "wrote calibration.json, scene.json and truth.json to {}; demo.avi needs the `vision` feature (OpenCV): rebuild with default features",
        a.out.display()
    )))
}

fn scene(a: SceneArgs) -> CliResult {
    let task = a.task.as_deref().map(world::task).transpose().map_err(map)?;
    let g = match task {
        Some(t) => {
            let steps = a.steps.unwrap_or_else(|| t.steps_for_seed(a.seed));
            t.check_steps(steps).map_err(map)?;
            let objects = a.objects.unwrap_or_else(|| world::demo::distractors_for_seed(a.seed));
            world::generate_task_scene(a.seed, objects, Some((t, steps)))
        }
        None => {
            let objects = a.objects.ok_or_else(|| {
                CliError::bad_input("--objects is required without --task (how many objects?)")
            })?;
            world::generate_scene(a.seed, objects, None)
        }
    }
    .map_err(map)?;
    write_scene(&g, &a)
}

#[cfg(feature = "vision")]
fn write_scene(g: &world::GeneratedScene, a: &SceneArgs) -> CliResult {
    let png = world::write_scene(g, &a.out, a.difficulty, a.seed).map_err(map)?;
    eprintln!(
        "{}: {} objects, {} zone(s){}",
        png.display(),
        g.scene.objects.len(),
        g.scene.zones.len(),
        if g.roles.is_empty() {
            String::new()
        } else {
            let roles: Vec<String> = g.roles.iter().map(|(r, id)| format!("{r}={id}")).collect();
            format!(", roles {}", roles.join(" "))
        }
    );
    Ok(0)
}

#[cfg(not(feature = "vision"))]
fn write_scene(g: &world::GeneratedScene, a: &SceneArgs) -> CliResult {
    world::demo::write_scene_json_files(&a.out, &world::Camera::standard(), &g.scene)
        .map_err(map)?;
    eprintln!("scene.png needs the `vision` feature; wrote scene.json and calibration.json");
    Ok(0)
}

fn motions(a: MotionsArgs) -> CliResult {
    let seeds = world::parse_seed_range(&a.seeds).map_err(map)?;
    let n = seeds.clone().count();
    let csv = world::motions::motions_csv(seeds);
    crate::kb::write_atomic(&a.out, csv.as_bytes()).map_err(|e| CliError::write(&a.out, e))?;
    eprintln!(
        "{}: {} motions of {n} teachers",
        a.out.display(),
        n * 4 * world::motions::REPS_PER_LABEL
    );
    Ok(0)
}

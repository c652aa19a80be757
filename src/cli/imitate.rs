//! `mimesis imitate`: do a task in a new scene on the simulated arm — match, plan from the
//! Action Space, check, execute, judge — writing the trajectory, the execution video, the plan
//! and the outcome; or say why not and ask for a demonstration.

use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};

use super::robot_args::RobotArgs;
use super::{CliError, CliResult};
use crate::imitation::{ImitationError, Imitator, Outcome};
use crate::scene::Scene;
use crate::world::sim::{bag::now_ns, imitate_in_sim_with, ImitateRun, SimError, SimOptions};

/// Arguments of `mimesis imitate`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Writes into DIR: trajectory.json (the joint trajectory, ROS \
JointTrajectory shape), imitation.avi (the world camera's view of the arm, MJPG, 30 fps), stills/*.png (six \
frames of it), \
plan.json (binding, targets, Action Space motions, motor segments) and outcome.json (the \
imitate JSON of docs/formats.md, also printed with --json). A composite task (one whose plan \
calls other tasks, e.g. a learned NAME calling NAME_step1, NAME_step2) is checked step by step \
on the scenes predicted after the earlier steps before anything moves (a step that would fail \
is named with its literal: explanation.failed_step), then executed one step at a time, the \
camera's view perceived again after each step, the step's goal checked and the rest replanned \
(JSON: subtasks). Exit status: 0 done (goal holds), \
1 cannot (explained; needs_demonstration when nothing matched), 2 bad input.\n\n\
Example:\n  mimesis world scene --seed 7 --objects 4 --task place_next_to --out /tmp/s\n  \
mimesis imitate place_next_to --scene /tmp/s/scene.json --out /tmp/run --json\n  \
mimesis imitate place_next_to --scene /tmp/s/scene.json --robot ur5e --out /tmp/run-ur5e")]
pub struct ImitateArgs {
    /// The task: its name as the rules or the learned tasks (KB/tasks) define it, e.g.
    /// place_next_to.
    task: String,
    /// The scene: a scene JSON file, an observation JSON (its last key-frame's objects), or
    /// an image of the table with --calib.
    #[arg(long)]
    scene: PathBuf,
    /// Calibration JSON of the camera that took the scene image (perceives the image).
    #[arg(long)]
    calib: Option<PathBuf>,
    /// Directory of rule files: every *.rules (and *.dl, Soufflé's syntax) there is loaded (plus KB/tasks/*.rules).
    #[arg(long, default_value = "rules")]
    rules: PathBuf,
    /// Knowledge base: concepts, Action Space (actions.json), learned tasks, robots.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Print the imitate JSON of docs/formats.md (stdout carries only it).
    #[arg(long)]
    json: bool,
    /// Never ask for a demonstration: exit 1 with needs_demonstration when nothing matches.
    #[arg(long)]
    no_prompt: bool,
    /// Do not render the execution video (faster; "video" is null).
    #[arg(long)]
    no_video: bool,
    /// Also write the execution as a ROS 2 bag (rosbag2, MCAP storage) at this path:
    /// /joint_trajectory (trajectory_msgs/msg/JointTrajectory), /joint_states
    /// (sensor_msgs/msg/JointState, at the arm's control rate) and /camera/image_raw
    /// (sensor_msgs/msg/Image, bgr8, 30 fps), time-stamped from the wall clock at the start.
    #[arg(long, value_name = "BAG.mcap")]
    bag: Option<PathBuf>,
    #[command(flatten)]
    robot: RobotArgs,
    /// The most objects the scene may hold (more is bad input: matching grows with the
    /// square of the count).
    #[arg(long, value_name = "N", default_value_t = super::DEFAULT_MAX_OBJECTS)]
    max_objects: usize,
    #[command(flatten)]
    bounds: super::logic::EvalBounds,
}

/// The imitator with the arm `--robot`, `--base`, `--tip`, `--mount` ask for.
fn load_imitator(a: &ImitateArgs) -> Result<Imitator, CliError> {
    let arm = a.robot.load(&a.kb)?;
    let mut im = Imitator::load_with_arm(&a.rules, &a.kb, arm).map_err(CliError::bad_input)?;
    a.bounds.apply(&mut im.program);
    Ok(im)
}

/// A failed run for people: an evaluation past its bounds names the flag that raises it.
fn run_error(e: SimError) -> CliError {
    use crate::logic::ModelError;
    match e {
        SimError::Imitation(ImitationError::Scene(
            m @ (ModelError::Limit { .. } | ModelError::Memory { .. }),
        )) => super::logic::model_error("", m),
        e => CliError::bad_input(e),
    }
}

/// Reads the scene as every scene reader does (`imitation::input`): a scene JSON, an
/// observation (its last key-frame's objects), or an image perceived with the calibration.
fn load_scene(scene: &Path, calib: Option<&Path>) -> Result<Scene, CliError> {
    crate::imitation::input::load_situation(scene, calib)
        .map(|s| s.scene)
        .map_err(CliError::bad_input)
}

/// Asks for a demonstration on the terminal; `None` when skipped.
fn ask(message: &str) -> Option<PathBuf> {
    eprint!(
        "{message}. Show me a demonstration (path to a demo directory), or press Enter to skip: "
    );
    let _ = std::io::stderr().flush();
    let mut line = String::new();
    std::io::stdin().lock().read_line(&mut line).ok()?;
    let t = line.trim();
    (!t.is_empty()).then(|| PathBuf::from(t))
}

/// Runs `mimesis imitate`.
pub fn run(a: ImitateArgs) -> CliResult {
    let mut im = load_imitator(&a)?;
    im.task_params(&a.task).map_err(CliError::bad_input)?;
    let scene = load_scene(&a.scene, a.calib.as_deref())?;
    super::check_scene_size(&a.scene, scene.objects.len(), a.max_objects)?;
    let opts = SimOptions { video: !a.no_video, bag: a.bag.clone(), bag_start_ns: now_ns() };
    let mut run = imitate_in_sim_with(&im, &a.task, &scene, &a.out, &opts).map_err(run_error)?;
    let interactive =
        !a.no_prompt && std::io::stdin().is_terminal() && std::io::stderr().is_terminal();
    if run.outcome.needs_demonstration() && interactive {
        let message = run.outcome.message().unwrap_or_default();
        if let Some(demo) = ask(&message) {
            // Learn, then try the query once more with what was learned.
            let learned = learn_demo(&demo, &a.task, &a.kb, &a.rules);
            match learned {
                Ok(()) => {
                    im = load_imitator(&a)?;
                    let opts = SimOptions { bag_start_ns: now_ns(), ..opts };
                    run = imitate_in_sim_with(&im, &a.task, &scene, &a.out, &opts)
                        .map_err(run_error)?;
                }
                Err(e) => run.outcome.warnings_mut().push(e),
            }
        }
    }
    for w in run.outcome.warnings() {
        eprintln!("warning: {w}");
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&run.outcome).unwrap_or_else(|_| "{}".into()));
    } else {
        print!("{}", human(&run));
    }
    Ok(if run.outcome.goal_holds() { 0 } else { 1 })
}

/// Observes a demonstration directory (demo.avi + calibration.json) and learns it as task
/// `task` into `kb` (observation mode: `KB/tasks/TASK.rules`, written atomically; a known
/// task is widened to cover both demonstrations).
fn learn_demo(demo: &Path, task: &str, kb: &Path, rules: &Path) -> Result<(), String> {
    #[cfg(feature = "vision")]
    {
        // A task of the rules learned into the kb would be defined twice.
        super::learn::check_name_free(task, rules).map_err(|e| e.message)?;
        let learned = crate::imitation::observe::learn_demo_with(demo, task, kb, true)
            .map_err(|e| format!("could not learn {task} from {}: {e}", demo.display()))?;
        eprintln!(
            "{} {task} from {} into {}:\n{}",
            if learned.widened { "widened" } else { "learned" },
            demo.display(),
            learned.path.display(),
            learned.text
        );
        Ok(())
    }
    #[cfg(not(feature = "vision"))]
    {
        let _ = (demo, task, kb, rules);
        Err("observing a demonstration needs the `vision` feature (OpenCV)".into())
    }
}

/// The outcome for people.
pub fn human(run: &ImitateRun) -> String {
    let r = match &run.outcome {
        Outcome::Cannot(c) => {
            let mut s = format!("{}\n", c.cannot);
            if c.cannot.needs_demonstration() {
                s +=
                    "  needs a demonstration: mimesis learn DEMO_DIR --name TASK, then try again\n";
            }
            s += &format!("  nothing was executed; see {}\n", run.files.outcome.display());
            return s;
        }
        Outcome::Ran(r) => r,
    };
    let mut s = String::new();
    let vars: Vec<String> = r.binding.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    let verdict = if r.goal_holds() {
        "done, the goal holds"
    } else if r.executed() {
        "executed, but the goal does not hold"
    } else {
        "not executed"
    };
    s += &format!("{}: {verdict} ({}, score {:.3})\n", r.task, vars.join(", "), r.score);
    s += &format!("  plan: {}\n", r.plan.join(", "));
    for st in &r.subtasks {
        s += &format!(
            "  step {} {}{}: {}\n",
            st.index,
            st.call,
            if st.replanned { " (replanned from the scene seen)" } else { "" },
            if st.goal_holds() {
                "done, its goal holds on the scene seen after it".to_string()
            } else {
                st.message()
            }
        );
    }
    for m in &r.motions {
        s += &format!(
            "  {} of {}: {} ({}, typicality {:.2}), {} leg{}\n",
            m.role,
            m.object,
            m.primitive,
            serde_json::to_value(m.choice)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            m.typicality,
            m.legs,
            if m.legs == 1 { "" } else { "s" }
        );
    }
    for st in &r.steps {
        let t = st.target;
        match (st.position_error, st.orientation_error) {
            (Some(d), Some(e)) => {
                s += &format!(
                    "  {} → ({:.3}, {:.3}, {:.2} rad): ended {:.1} mm and {:.1}° off ({})\n",
                    st.object,
                    t.x,
                    t.y,
                    t.theta,
                    d * 1000.0,
                    e.to_degrees(),
                    if st.holds { "holds" } else { "does not hold" }
                )
            }
            _ => s += &format!("  {}: no longer in the scene\n", st.object),
        }
    }
    if let Some(e) = r.message() {
        s += &format!("  {e}\n");
    }
    if let Some(t) = &r.trajectory {
        s += &format!("  trajectory: {t} ({:.1} s)\n", r.duration);
    }
    if let Some(v) = &r.video {
        s += &format!("  video: {v}\n");
    }
    if let Some(b) = &run.files.bag {
        s += &format!("  bag: {}\n", b.display());
    }
    s += &format!("  outcome: {}\n", run.files.outcome.display());
    s
}

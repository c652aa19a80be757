//! `mimesis imitate`: do a task in a new scene on the simulated arm — match, plan from the
//! Action Space, check, execute, judge — writing the trajectory, the execution video, the plan
//! and the outcome; or say why not and ask for a demonstration.

use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};

use super::{CliError, CliResult};
use crate::imitation::execute::{
    cannot_outcome, Cannot, Decision, ImitationPlan, Imitator, Outcome,
};
use crate::scene::Scene;
use crate::world::arm::SimArm;

/// Arguments of `mimesis imitate`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Writes into DIR: trajectory.json (the joint trajectory, ROS \
JointTrajectory shape), imitation.avi (the world camera's view of the arm, MJPG, 30 fps), stills/*.png (six \
frames of it), \
plan.json (binding, targets, Action Space motions, motor segments) and outcome.json (the \
imitate JSON of DESIGN.md §4, also printed with --json). A composite task (one whose plan \
calls other tasks, e.g. a learned NAME calling NAME_step1, NAME_step2) is checked step by step \
on the scenes predicted after the earlier steps before anything moves (a step that would fail \
is named with its literal: explanation.failed_step), then executed one step at a time, the \
camera's view perceived again after each step, the step's goal checked and the rest replanned \
(JSON: subtasks). Exit status: 0 done (goal holds), \
1 cannot (explained; needs_demonstration when nothing matched), 2 bad input.\n\n\
Example:\n  mimesis world scene --seed 7 --objects 4 --task place_next_to --out /tmp/s\n  \
mimesis imitate place_next_to --scene /tmp/s/scene.json --out /tmp/run --json")]
pub struct ImitateArgs {
    /// The task: its name as the rules or the learned tasks (KB/tasks) define it, e.g.
    /// place_next_to.
    task: String,
    /// The scene: a scene JSON file, or an image of the table with --calib.
    #[arg(long)]
    scene: PathBuf,
    /// Calibration JSON of the camera that took the scene image (perceives the image).
    #[arg(long)]
    calib: Option<PathBuf>,
    /// Directory of rule files: every *.rules there is loaded (plus KB/tasks/*.rules).
    #[arg(long, default_value = "rules")]
    rules: PathBuf,
    /// Knowledge base: concepts, Action Space (actions.json), learned tasks, robots.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Print the imitate JSON of DESIGN.md §4 (stdout carries only it).
    #[arg(long)]
    json: bool,
    /// Never ask for a demonstration: exit 1 with needs_demonstration when nothing matches.
    #[arg(long)]
    no_prompt: bool,
    /// Do not render the execution video (faster; "video" is null).
    #[arg(long)]
    no_video: bool,
}

/// The files an imitation wrote.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImitateFiles {
    /// `DIR/trajectory.json`, when executed.
    pub trajectory: Option<PathBuf>,
    /// `DIR/imitation.avi`, when executed and rendered.
    pub video: Option<PathBuf>,
    /// `DIR/stills/still_K.png`: six evenly spaced frames of the video (start to end).
    pub stills: Vec<PathBuf>,
    /// `DIR/plan.json`, when a plan passed the checks.
    pub plan: Option<PathBuf>,
    /// `DIR/outcome.json`.
    pub outcome: PathBuf,
}

/// The result of [`imitate_in_sim`].
#[derive(Debug, Clone)]
pub struct ImitateRun {
    /// The imitate JSON (paths filled in).
    pub outcome: Outcome,
    /// The checked plan, when one passed (trajectory, targets, generated motions).
    pub plan: Option<Box<ImitationPlan>>,
    /// Why not, when it cannot.
    pub cannot: Option<Cannot>,
    /// The files written.
    pub files: ImitateFiles,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |e| CliError::bad_input(format!("cannot write {}: {e}", path.display()))
}

/// Imitates `task` in `scene` on a simulated arm starting at the robot's home configuration,
/// writing into `out` (created): `trajectory.json`, `imitation.avi` (when `video` and the
/// `vision` feature), `plan.json`, `outcome.json` — each complete or absent. "Cannot" is a
/// result (`outcome.can_do == false`, only `outcome.json` written); bad input is an error.
/// This is what `mimesis demo` calls for every scene.
pub fn imitate_in_sim(
    im: &Imitator,
    task: &str,
    scene: &Scene,
    out: &Path,
    video: bool,
) -> Result<ImitateRun, CliError> {
    let robot = im.robot.clone();
    let home = robot.home();
    let decision = im.plan(task, scene, &home).map_err(CliError::bad_input)?;
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let mut files = ImitateFiles { outcome: out.join("outcome.json"), ..Default::default() };
    match decision {
        Decision::Cannot(c) => {
            let outcome = cannot_outcome(&c, scene);
            crate::kb::save_json(&files.outcome, &outcome).map_err(CliError::bad_input)?;
            Ok(ImitateRun { outcome, plan: None, cannot: Some(c), files })
        }
        Decision::Ready(plan) => {
            let mut arm = SimArm::new(robot, home, scene.clone());
            let mut outcome = if plan.calls.is_empty() {
                im.execute(&plan, &mut arm, |a: &SimArm| Ok(a.scene().clone()))
            } else {
                // A composite goes step by step, looking again after each step.
                #[cfg(feature = "vision")]
                {
                    let mut eyes = crate::imitation::eyes::SimEyes::new(scene.zones.clone(), 1)
                        .map_err(CliError::bad_input)?;
                    let mut o =
                        im.execute_steps(&plan, &mut arm, |a: &SimArm| eyes.look(a.scene()));
                    o.warnings.extend(eyes.warnings);
                    o
                }
                #[cfg(not(feature = "vision"))]
                {
                    let mut o =
                        im.execute_steps(&plan, &mut arm, |a: &SimArm| Ok(a.scene().clone()));
                    o.warnings.push(
                        "built without the vision feature: each step was judged on the simulated \
                         arm's scene, not on a perceived image"
                            .into(),
                    );
                    o
                }
            };
            let traj = out.join("trajectory.json");
            // What the arm ran: a composite's steps as replanned after each look.
            outcome
                .executed_trajectory
                .as_ref()
                .unwrap_or(&plan.trajectory)
                .save(&traj)
                .map_err(CliError::bad_input)?;
            outcome.trajectory = Some(traj.display().to_string());
            files.trajectory = Some(traj);
            let plan_file = out.join("plan.json");
            crate::kb::save_json(&plan_file, &*plan).map_err(CliError::bad_input)?;
            files.plan = Some(plan_file);
            if video && outcome.executed {
                #[cfg(feature = "vision")]
                {
                    let v = out.join("imitation.avi");
                    files.stills = video::write(&v, &out.join("stills"), scene, &arm)?;
                    outcome.video = Some(v.display().to_string());
                    files.video = Some(v);
                }
                #[cfg(not(feature = "vision"))]
                outcome.warnings.push("built without the vision feature: no video".into());
            }
            crate::kb::save_json(&files.outcome, &outcome).map_err(CliError::bad_input)?;
            Ok(ImitateRun { outcome, plan: Some(plan), cannot: None, files })
        }
    }
}

/// Reads the scene: a scene JSON, or an image perceived with the calibration.
fn load_scene(scene: &Path, calib: Option<&Path>) -> Result<Scene, CliError> {
    match calib {
        None => {
            let is_image = scene.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                ["png", "jpg", "jpeg", "bmp"].contains(&e.to_ascii_lowercase().as_str())
            });
            if is_image {
                return Err(CliError::bad_input(format!(
                    "{} is an image: give the camera's calibration with --calib",
                    scene.display()
                )));
            }
            Scene::load(scene).map_err(CliError::bad_input)
        }
        #[cfg(feature = "vision")]
        Some(c) => {
            let calib = crate::scene::Calibration::load(c).map_err(CliError::bad_input)?;
            crate::perception::perceive_scene(scene, &calib)
                .map_err(|e| CliError::bad_input(format!("{}: {e}", scene.display())))
        }
        #[cfg(not(feature = "vision"))]
        Some(_) => Err(CliError::bad_input(
            "perceiving a scene image needs the `vision` feature (OpenCV); give a scene JSON",
        )),
    }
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
    let mut im = Imitator::load(&a.rules, &a.kb).map_err(CliError::bad_input)?;
    im.task_params(&a.task).map_err(CliError::bad_input)?;
    let scene = load_scene(&a.scene, a.calib.as_deref())?;
    let mut run = imitate_in_sim(&im, &a.task, &scene, &a.out, !a.no_video)?;
    let interactive =
        !a.no_prompt && std::io::stdin().is_terminal() && std::io::stderr().is_terminal();
    if run.outcome.needs_demonstration && interactive {
        let message = run.cannot.as_ref().map(|c| c.message.clone()).unwrap_or_default();
        if let Some(demo) = ask(&message) {
            // Learn, then try the query once more with what was learned.
            match learn_demo(&demo, &a.task, &a.kb) {
                Ok(()) => {
                    im = Imitator::load(&a.rules, &a.kb).map_err(CliError::bad_input)?;
                    run = imitate_in_sim(&im, &a.task, &scene, &a.out, !a.no_video)?;
                }
                Err(e) => run.outcome.warnings.push(e),
            }
        }
    }
    for w in &run.outcome.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&run.outcome).unwrap_or_else(|_| "{}".into()));
    } else {
        print!("{}", human(&run));
    }
    Ok(if run.outcome.goal_holds { 0 } else { 1 })
}

/// Observes a demonstration directory (demo.avi + calibration.json) and learns it as task
/// `task` into `kb` (observation mode: `KB/tasks/TASK.rules`, written atomically; a known
/// task is widened to cover both demonstrations).
fn learn_demo(demo: &Path, task: &str, kb: &Path) -> Result<(), String> {
    #[cfg(feature = "vision")]
    {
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
        let _ = (demo, task, kb);
        Err("observing a demonstration needs the `vision` feature (OpenCV)".into())
    }
}

/// The outcome for people.
pub fn human(run: &ImitateRun) -> String {
    let o = &run.outcome;
    let mut s = String::new();
    let vars: Vec<String> = o.binding.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    let subtasks = || {
        let mut t = String::new();
        for st in &o.subtasks {
            t += &format!(
                "  step {} {}{}: {}\n",
                st.index,
                st.call,
                if st.replanned { " (replanned from the scene seen)" } else { "" },
                if st.goal_holds {
                    "done, its goal holds on the scene seen after it"
                } else {
                    &st.message
                }
            );
        }
        t
    };
    if !o.can_do {
        let msg = o
            .explanation
            .as_ref()
            .and_then(|e| e["message"].as_str())
            .unwrap_or("it cannot be done here");
        s += &format!("{msg}\n");
        if o.needs_demonstration {
            s += "  needs a demonstration: mimesis learn DEMO_DIR --name TASK, then try again\n";
        }
        s += &format!("  nothing was executed; see {}\n", run.files.outcome.display());
        return s;
    }
    let verdict = if o.goal_holds {
        "done, the goal holds"
    } else if o.executed {
        "executed, but the goal does not hold"
    } else {
        "not executed"
    };
    s += &format!(
        "{}: {verdict} ({}, score {:.3})\n",
        o.task,
        vars.join(", "),
        o.score.unwrap_or(0.0)
    );
    s += &format!("  plan: {}\n", o.plan.join(", "));
    s += &subtasks();
    for m in &o.motions {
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
    for st in &o.steps {
        let t = st.target;
        match (st.position_error, st.orientation_error) {
            (Some(d), Some(r)) => {
                s += &format!(
                    "  {} → ({:.3}, {:.3}, {:.2} rad): ended {:.1} mm and {:.1}° off ({})\n",
                    st.object,
                    t.x,
                    t.y,
                    t.theta,
                    d * 1000.0,
                    r.to_degrees(),
                    if st.holds { "holds" } else { "does not hold" }
                )
            }
            _ => s += &format!("  {}: no longer in the scene\n", st.object),
        }
    }
    if let Some(e) = o.explanation.as_ref().and_then(|e| e["message"].as_str()) {
        s += &format!("  {e}\n");
    }
    if let Some(t) = &o.trajectory {
        s += &format!("  trajectory: {t} ({:.1} s)\n", o.duration.unwrap_or(0.0));
    }
    if let Some(v) = &o.video {
        s += &format!("  video: {v}\n");
    }
    s += &format!("  outcome: {}\n", run.files.outcome.display());
    s
}

#[cfg(feature = "vision")]
mod video {
    //! The execution video: the world camera's view of the table, the objects and the arm.

    use std::path::Path;

    use opencv::core::Size;
    use opencv::prelude::*;
    use opencv::videoio;

    use super::super::CliError;
    use crate::scene::Scene;
    use crate::world::arm::SimArm;
    use crate::world::render::{Actor, ArmPose, Gripper, Renderer};
    use crate::world::{Camera, Difficulty, FPS};

    /// Radius of the arm's links as drawn, metres.
    const LINK_RADIUS: f64 = 0.02;
    /// Jaw length as drawn, metres (the jaws hang from this far above the tool centre point).
    const JAW_LENGTH: f64 = 0.05;
    /// Still frames before and after the motion, seconds.
    const HOLD: f64 = 0.5;

    fn cv(context: &'static str) -> impl Fn(opencv::Error) -> CliError {
        move |e| CliError::bad_input(format!("{context}: {e}"))
    }

    /// Number of stills written beside the video.
    pub const STILLS: usize = 6;

    /// Renders `arm`'s executed samples over `initial` at 30 fps into `path` (MJPG: the video
    /// is for people, and the sensor noise of the world's frames makes lossless FFV1 files
    /// ~0.5 MB a frame), through a temporary file renamed into place; writes [`STILLS`]
    /// evenly spaced frames as PNGs into `stills` and returns their paths.
    pub fn write(
        path: &Path,
        stills: &Path,
        initial: &Scene,
        arm: &SimArm,
    ) -> Result<Vec<std::path::PathBuf>, CliError> {
        let camera = Camera::standard();
        let mut r = Renderer::new(&camera, Difficulty::Normal, 1).map_err(CliError::bad_input)?;
        let tmp = path.with_file_name(format!(
            ".{}.partial.avi",
            path.file_stem().and_then(|s| s.to_str()).unwrap_or("imitation")
        ));
        let fourcc = videoio::VideoWriter::fourcc('M', 'J', 'P', 'G').map_err(cv("video codec"))?;
        let [w, h] = camera.image_size;
        let mut writer = videoio::VideoWriter::new(
            tmp.as_path(),
            fourcc,
            FPS as f64,
            Size::new(w as i32, h as i32),
            true,
        )
        .map_err(cv("opening the video writer"))?;
        if !writer.is_opened().map_err(cv("opening the video writer"))? {
            return Err(CliError::bad_input(format!(
                "cannot open an MJPG video writer for {}",
                tmp.display()
            )));
        }
        let samples = arm.samples();
        // Each trajectory the arm ran (one per step of a composite) counts its time from its
        // own start: one time line for the video.
        let mut times: Vec<f64> = Vec::with_capacity(samples.len());
        let (mut offset, mut prev) = (0.0, 0.0);
        for s in samples {
            if s.time + 1e-9 < prev {
                offset += prev;
            }
            prev = s.time;
            times.push(s.time + offset);
        }
        let mut objects = initial.objects.clone();
        let mut frame = 0usize;
        let duration = times.last().copied().unwrap_or(0.0);
        let still_at: Vec<usize> = (0..STILLS)
            .map(|k| {
                let t = duration * k as f64 / (STILLS - 1) as f64;
                (HOLD * FPS as f64).round() as usize + (t * FPS as f64).round() as usize
            })
            .collect();
        std::fs::create_dir_all(stills)
            .map_err(|e| CliError::bad_input(format!("cannot create {}: {e}", stills.display())))?;
        let mut written = Vec::new();
        let mut write_frame = |objects: &[crate::scene::SceneObject],
                               s: Option<&crate::world::arm::SimSample>|
         -> Result<(), CliError> {
            let actor = match s {
                Some(s) => {
                    let mut points = s.links.clone();
                    if let Some(tcp) = points.pop() {
                        points.push([tcp[0], tcp[1], tcp[2] + JAW_LENGTH]);
                    }
                    Actor::Arm(ArmPose {
                        points,
                        radius: LINK_RADIUS,
                        gripper: Some(Gripper {
                            yaw: s.tool.theta - std::f64::consts::FRAC_PI_2,
                            opening: s.gripper_width.max(0.01),
                            length: JAW_LENGTH,
                        }),
                    })
                }
                None => Actor::None,
            };
            let img = r.render(frame, objects, &actor).map_err(CliError::bad_input)?;
            writer.write(&img).map_err(cv("writing a video frame"))?;
            if let Some(k) = still_at.iter().position(|&f| f == frame) {
                let p = stills.join(format!("still_{k}.png"));
                crate::world::render::write_png(&p, &img).map_err(CliError::bad_input)?;
                written.push(p);
            }
            frame += 1;
            Ok(())
        };
        let hold = (HOLD * FPS as f64).round() as usize;
        for _ in 0..hold {
            write_frame(&objects, samples.first())?;
        }
        let mut next = 0.0;
        for (s, &t) in samples.iter().zip(&times) {
            if let Some((id, pose)) = &s.held {
                for o in objects.iter_mut().filter(|o| o.id == *id) {
                    o.pose = *pose;
                }
            }
            if t + 1e-9 >= next {
                write_frame(&objects, Some(s))?;
                next += 1.0 / FPS as f64;
            }
        }
        for _ in 0..hold {
            write_frame(&objects, samples.last())?;
        }
        writer.release().map_err(cv("closing the video"))?;
        std::fs::rename(&tmp, path).map_err(|e| {
            CliError::bad_input(format!("cannot move the video into {}: {e}", path.display()))
        })?;
        Ok(written)
    }
}

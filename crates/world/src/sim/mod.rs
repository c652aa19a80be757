//! The simulated runner: a task imitated on the simulated arm in a scene, with the robot's
//! eyes on the world's camera ([`eyes`]) and the execution video ([`video`]), writing the
//! files of `mimesis imitate` (docs/formats.md). What `mimesis imitate`, `mimesis watch
//! --execute` and `mimesis demo` run.

pub mod bag;
#[cfg(feature = "vision")]
pub mod eyes;
#[cfg(feature = "vision")]
pub mod video;

use std::path::{Path, PathBuf};

use mimesis_core::kb::KbError;
use mimesis_core::scene::Scene;
use mimesis_imitation::{Decision, ImitationError, ImitationPlan, Imitator, Outcome};

use crate::arm::SimArm;
use crate::WorldError;

/// What stopped a simulated imitation (a "cannot" is not an error: it is an [`Outcome`]).
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The task could not be planned (unknown task, rules, kb).
    #[error("{0}")]
    Imitation(#[from] ImitationError),
    /// A file of the run could not be written.
    #[error("{0}")]
    Kb(#[from] KbError),
    /// The world could not render (eyes or video).
    #[error("{0}")]
    World(#[from] WorldError),
    /// The run's bag could not be written.
    #[error("{0}")]
    Bag(#[from] mimesis_bag::BagError),
    /// A directory or file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The directory or file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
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
    /// The run's ROS 2 bag, when executed and asked for ([`SimOptions::bag`]).
    pub bag: Option<PathBuf>,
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
    /// The files written.
    pub files: ImitateFiles,
}

/// Still frames before and after the motion in the execution video and bag, seconds.
pub const HOLD: f64 = 0.5;

/// The samples' times on one time line, seconds from the start of the motion: each
/// trajectory the arm ran (one per step of a composite) counts its time from its own start.
pub fn timeline(samples: &[crate::arm::SimSample]) -> Vec<f64> {
    let mut times: Vec<f64> = Vec::with_capacity(samples.len());
    let (mut offset, mut prev) = (0.0, 0.0);
    for s in samples {
        if s.time + 1e-9 < prev {
            offset += prev;
        }
        prev = s.time;
        times.push(s.time + offset);
    }
    times
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> SimError + '_ {
    move |source| SimError::Io { path: path.to_path_buf(), source }
}

/// Imitates `task` in `scene` on a simulated arm starting at the robot's home configuration,
/// writing into `out` (created): `trajectory.json`, `imitation.avi` (when `video` and the
/// `vision` feature), `plan.json`, `outcome.json` — each complete or absent. "Cannot" is a
/// result ([`Outcome::Cannot`], only `outcome.json` written); bad input is an error.
/// This is what `mimesis demo` calls for every scene.
pub fn imitate_in_sim(
    im: &Imitator,
    task: &str,
    scene: &Scene,
    out: &Path,
    video: bool,
) -> Result<ImitateRun, SimError> {
    imitate_in_sim_with(im, task, scene, out, &SimOptions { video, ..SimOptions::default() })
}

/// What [`imitate_in_sim_with`] records besides the JSON files.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimOptions {
    /// Render `imitation.avi` and its stills.
    pub video: bool,
    /// Write the execution as a ROS 2 bag at this path ([`bag`]: joint trajectory, joint
    /// states, and the camera's frames when built with `vision`).
    pub bag: Option<PathBuf>,
    /// Where the bag's time line starts, nanoseconds since the epoch (the wall clock at the
    /// start of the run for a recording; any fixed value for reproducible files).
    pub bag_start_ns: u64,
}

/// [`imitate_in_sim`] with the video and the bag as `opts` asks.
pub fn imitate_in_sim_with(
    im: &Imitator,
    task: &str,
    scene: &Scene,
    out: &Path,
    opts: &SimOptions,
) -> Result<ImitateRun, SimError> {
    let video = opts.video;
    let robot = im.robot.clone();
    let home = robot.home();
    let decision = im.plan(task, scene, &home)?;
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let mut files = ImitateFiles { outcome: out.join("outcome.json"), ..Default::default() };
    match decision {
        Decision::Cannot(c) => {
            let outcome = Outcome::cannot(c, scene.clone());
            remove_stale(out, &files)?;
            mimesis_core::kb::save_json(&files.outcome, &outcome)?;
            Ok(ImitateRun { outcome, plan: None, files })
        }
        Decision::Ready(plan) => {
            let mut arm = SimArm::new(robot, home, scene.clone());
            let mut run = if plan.calls.is_empty() {
                im.execute(&plan, &mut arm, |a: &SimArm| Ok(a.scene().clone()))
            } else {
                // A composite goes step by step, looking again after each step.
                #[cfg(feature = "vision")]
                {
                    let mut eyes = eyes::SimEyes::new(scene.zones.clone(), 1)?;
                    let mut r = im.execute_steps(&plan, &mut arm, |a: &SimArm| {
                        eyes.look(a.scene()).map_err(mimesis_imitation::LookError::new)
                    });
                    r.warnings.extend(eyes.warnings);
                    r
                }
                #[cfg(not(feature = "vision"))]
                {
                    let mut r =
                        im.execute_steps(&plan, &mut arm, |a: &SimArm| Ok(a.scene().clone()));
                    r.warnings.push(
                        "built without the vision feature: each step was judged on the simulated \
                         arm's scene, not on a perceived image"
                            .into(),
                    );
                    r
                }
            };
            let traj = out.join("trajectory.json");
            // What the arm ran: a composite's steps as replanned after each look.
            run.executed_trajectory.as_ref().unwrap_or(&plan.trajectory).save(&traj)?;
            run.trajectory = Some(traj.display().to_string());
            files.trajectory = Some(traj);
            let plan_file = out.join("plan.json");
            mimesis_core::kb::save_json(&plan_file, &*plan)?;
            files.plan = Some(plan_file);
            let executed = run.executed_trajectory.as_ref().unwrap_or(&plan.trajectory);
            let mut bag = match (&opts.bag, run.executed()) {
                (Some(path), true) => {
                    let mut b = bag::RunBag::create(path, opts.bag_start_ns)?;
                    b.trajectory(executed)?;
                    b.joint_states(&arm, &executed.joint_names, executed.control_rate_hz)?;
                    Some((b, path.clone()))
                }
                _ => None,
            };
            let has_bag = bag.is_some();
            #[cfg(feature = "vision")]
            let mut to_bag = |t: f64, img: &opencv::core::Mat| -> Result<(), WorldError> {
                if let Some((b, _)) = bag.as_mut() {
                    use opencv::prelude::*;
                    let bytes = img.data_bytes().map_err(|e| WorldError::Vision {
                        context: "a frame for the bag".into(),
                        message: e.to_string(),
                    })?;
                    b.image(t, img.cols() as u32, img.rows() as u32, bytes).map_err(|e| {
                        WorldError::Vision { context: "the bag".into(), message: e.to_string() }
                    })?;
                }
                Ok(())
            };
            if video && run.executed() {
                #[cfg(feature = "vision")]
                {
                    let v = out.join("imitation.avi");
                    files.stills =
                        video::write(&v, &out.join("stills"), scene, &arm, Some(&mut to_bag))?;
                    run.video = Some(v.display().to_string());
                    files.video = Some(v);
                }
                #[cfg(not(feature = "vision"))]
                run.warnings.push("built without the vision feature: no video".into());
            } else if has_bag {
                #[cfg(feature = "vision")]
                video::render(scene, &arm, &mut |k, img| {
                    to_bag(k as f64 / crate::FPS as f64, img)
                })?;
            }
            if let Some((b, path)) = bag.take() {
                #[cfg(not(feature = "vision"))]
                run.warnings
                    .push("built without the vision feature: the bag has no camera frames".into());
                b.finish()?;
                run.bag = Some(path.display().to_string());
                files.bag = Some(path);
            }
            let outcome = Outcome::Ran(Box::new(run));
            remove_stale(out, &files)?;
            mimesis_core::kb::save_json(&files.outcome, &outcome)?;
            Ok(ImitateRun { outcome, plan: Some(plan), files })
        }
    }
}

/// Removes what an earlier run left in `out` and this one did not write (its plan, trajectory,
/// video, stills), so the directory never shows an old plan beside a new outcome. Only the
/// names this module writes are touched.
fn remove_stale(out: &Path, files: &ImitateFiles) -> Result<(), SimError> {
    let written = [&files.trajectory, &files.plan, &files.video];
    for name in ["trajectory.json", "plan.json", "imitation.avi"] {
        let p = out.join(name);
        if !written.iter().any(|w| w.as_deref() == Some(p.as_path())) && p.is_file() {
            std::fs::remove_file(&p).map_err(io_err(&p))?;
        }
    }
    let stills = out.join("stills");
    if files.stills.is_empty() && stills.is_dir() {
        std::fs::remove_dir_all(&stills).map_err(io_err(&stills))?;
    }
    Ok(())
}

//! `mimesis watch`: perceive a video or a live frames directory whenever the scene settles,
//! fire the rules' triggers once per binding, log each firing with its grounding, and with
//! `--execute` run the fired task on the simulated arm.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::robot_args::RobotArgs;
use super::{CliError, CliResult};
use crate::imitation::Imitator;
use crate::scene::{Calibration, Scene};
use crate::watch::event::{Execution, ExecutionStatus, FiredEvent};
use crate::watch::source::Source;
use crate::watch::triggers::TriggerWatch;
use crate::watch::{
    watch, EndReason, Event, OnSettled, Reaction, SettleParams, Snapshot, WatchError, WatchOptions,
    DEFAULT_IDLE_TIMEOUT,
};
use crate::world::sim::imitate_in_sim;

/// Arguments of `mimesis watch`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Logs one event per settled scene (objects with ids stable across \
scenes), per firing (the trigger, the task call, the grounding: concepts, objects, \
typicalities), per warning, and a summary at the end; with --json as JSON Lines (one object \
per line, \"version\": 1, \"event\": settled|fired|warning|end; see docs/watch.md). Exit \
status: 0 the stream ended or stalled (--idle-timeout), 1 a fired task failed in execution \
(the watch stops), 2 bad input (missing or corrupt video, empty directory, bad calibration, \
rules that do not load or a trigger that can never fire, no trigger at all).\n\n\
Example:\n  mimesis world demo --task place_next_to --seed 3 --out /tmp/d\n  \
mimesis watch /tmp/d/demo.avi --calib /tmp/d/calibration.json --rules rules --json")]
pub struct WatchArgs {
    /// A video file, or a directory of frames (PNG/JPEG, read in name order and polled for new
    /// files, e.g. written by a camera process).
    input: PathBuf,
    /// The camera's calibration JSON (its zones are the scenes' zones).
    #[arg(long)]
    calib: PathBuf,
    /// Directory of rule files: every *.rules (and *.dl, Soufflé's syntax) there is loaded (plus KB/tasks/*.rules); the
    /// `when BODY => TASK(ARGS).` rules are the triggers.
    #[arg(long, default_value = "rules")]
    rules: PathBuf,
    /// Knowledge base: concepts (what anchored predicates mean), learned tasks, and for
    /// --execute the Action Space and robot.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Run each fired task on the simulated arm in the perceived scene (writes OUT/fired_N_TASK/).
    #[arg(long, requires = "out")]
    execute: bool,
    /// Output directory: every settled scene as OUT/snapshots/snapshot_N.json (scene JSON) and,
    /// with --execute, each execution's files.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the events as JSON Lines (stdout carries only them).
    #[arg(long)]
    json: bool,
    /// A frames directory with no new frame for this long ends the watch, seconds (0: read
    /// the frames there and stop).
    #[arg(long, value_name = "S", default_value_t = DEFAULT_IDLE_TIMEOUT)]
    idle_timeout: f64,
    /// Frames per second of the stream (default: the video's own, 30 for a directory).
    #[arg(long)]
    fps: Option<f64>,
    /// How long the scene must stay still (hand out of view or at rest) to be perceived,
    /// seconds.
    #[arg(long, value_name = "S", default_value_t = SettleParams::default().still_seconds)]
    settle: f64,
    /// With --execute: do not render the execution videos (faster).
    #[arg(long)]
    no_video: bool,
    /// With --execute: the arm that runs the fired tasks (as `mimesis imitate`).
    #[command(flatten)]
    robot: RobotArgs,
    /// The bounds of each evaluation of the rules (the triggers', and the fired tasks').
    #[command(flatten)]
    bounds: super::logic::EvalBounds,
}

fn watch_err(e: WatchError) -> CliError {
    match e {
        #[cfg(feature = "vision")]
        WatchError::OpenCv(_) => CliError::cannot(e),
        other => CliError::bad_input(other),
    }
}

/// The CLI's reaction to a settled scene: save it, evaluate the triggers (and execute).
struct Cli<'a> {
    triggers: TriggerWatch<'a>,
    out: Option<PathBuf>,
    save_error: Option<String>,
}

impl OnSettled for Cli<'_> {
    fn on_settled(&mut self, snap: &Snapshot, log: &mut dyn FnMut(Event)) -> Reaction {
        if let Some(out) = &self.out {
            let path = out.join("snapshots").join(format!("snapshot_{:03}.json", snap.index));
            if let Err(e) = crate::kb::save_json(&path, &snap.scene) {
                self.save_error = Some(e.to_string());
                return Reaction::Stop {
                    reason: EndReason::WriteFailed,
                    message: format!("cannot write {}: {e}", path.display()),
                };
            }
        }
        self.triggers.on_settled(snap, log)
    }
}

/// Runs a fired task with [`imitate_in_sim`] in the scene it fired in, into
/// `out/fired_N_TASK/`.
fn execute(im: &Imitator, fired: &FiredEvent, scene: &Scene, dir: &Path, video: bool) -> Execution {
    match imitate_in_sim(im, &fired.task, scene, dir, video) {
        Ok(run) => {
            let o = &run.outcome;
            let status = if !o.executed() {
                ExecutionStatus::Cannot
            } else if o.goal_holds() {
                ExecutionStatus::Done
            } else {
                ExecutionStatus::GoalNotHeld
            };
            let mut message = o.message();
            let values: Vec<&str> = o.binding().iter().map(|(_, v)| v.as_str()).collect();
            if o.can_do() && values != fired.args.iter().map(String::as_str).collect::<Vec<_>>() {
                let note = format!(
                    "imitation executed its best binding ({}), not the trigger's ({})",
                    values.join(", "),
                    fired.args.join(", ")
                );
                message = Some(match message {
                    Some(m) => format!("{m}; {note}"),
                    None => note,
                });
            }
            Execution {
                status,
                binding: o.binding().iter().cloned().collect(),
                plan: o.plan().to_vec(),
                message,
                dir: dir.display().to_string(),
            }
        }
        Err(e) => Execution {
            status: ExecutionStatus::Error,
            binding: Default::default(),
            plan: Vec::new(),
            message: Some(e.to_string()),
            dir: dir.display().to_string(),
        },
    }
}

/// Runs `mimesis watch`.
pub fn run(a: WatchArgs) -> CliResult {
    if !(a.settle.is_finite() && a.settle > 0.0) {
        return Err(CliError::bad_input(format!("--settle {}: must be > 0 seconds", a.settle)));
    }
    if let Some(f) = a.fps {
        if !(f.is_finite() && f > 0.0) {
            return Err(CliError::bad_input(format!("--fps {f}: must be > 0")));
        }
    }
    let calib = Calibration::load(&a.calib).map_err(CliError::bad_input)?;
    let mut program = crate::logic::program::Program::load_dirs(&a.rules, &a.kb)
        .map_err(|e| CliError::bad_input(format!("cannot load the rules\n{e}")))?;
    a.bounds.apply(&mut program);
    let concepts = super::logic::concept_source(&a.kb)?;
    let given = a.robot.robot.is_some()
        || a.robot.base.is_some()
        || a.robot.tip.is_some()
        || a.robot.mount.is_some();
    if given && !a.execute {
        return Err(CliError::bad_input(
            "--robot, --base, --tip and --mount choose the arm of --execute: give --execute too",
        ));
    }
    let imitator = if a.execute {
        let arm = a.robot.load(&a.kb)?;
        let mut im = Imitator::load_with_arm(&a.rules, &a.kb, arm).map_err(CliError::bad_input)?;
        a.bounds.apply(&mut im.program);
        Some(im)
    } else {
        None
    };
    let mut triggers =
        TriggerWatch::new(&program, concepts.as_ref()).map_err(CliError::bad_input)?;
    let video = !a.no_video;
    let out = a.out.clone();
    let mut count = 0usize;
    let mut exec = |f: &FiredEvent, scene: &Scene| -> Execution {
        count += 1;
        let im = imitator.as_ref().expect("--execute loads the imitator");
        let base = out.as_deref().unwrap_or(Path::new("."));
        let dir = base.join(format!("fired_{count:03}_{}", f.task));
        execute(im, f, scene, &dir, video)
    };
    if a.execute {
        triggers = triggers.with_executor(&mut exec);
    }
    let mut source = Source::open(&a.input, a.idle_timeout).map_err(watch_err)?;
    let opts = WatchOptions {
        settle: SettleParams { still_seconds: a.settle, ..Default::default() },
        fps: a.fps,
        idle_timeout: a.idle_timeout,
        ..Default::default()
    };
    let mut handler = Cli { triggers, out: a.out.clone(), save_error: None };
    let json = a.json;
    let mut log = |e: &Event| {
        let mut so = std::io::stdout().lock();
        if let Event::Warning(_) = e {
            eprint!("{}", e.human());
            if !json {
                return;
            }
        }
        // A consumer reads the log live: one flushed line per event.
        let _ = if json { writeln!(so, "{}", e.json_line()) } else { write!(so, "{}", e.human()) };
        let _ = so.flush();
    };
    let end = watch(&mut source, &calib, &opts, &mut handler, &mut log).map_err(watch_err)?;
    if let Some(e) = handler.save_error {
        return Err(CliError::cannot(e));
    }
    Ok(match end.reason {
        EndReason::ExecutionFailed => 1,
        _ => 0,
    })
}

//! `mimesis learn`: observation mode — learn a task from one demonstration: one task for a
//! single pick-and-place, or, for a demonstration of several steps, one file holding a
//! sub-task per step (`NAME_step1`, …) and the composite `NAME` calling them.

use std::path::{Path, PathBuf};

use super::{CliError, CliResult};
use crate::imitation::observe::{learn_demo_with, ObserveError};
use crate::logic::load::rule_files;
use crate::logic::program::Program;

/// Arguments of `mimesis learn`.
#[derive(Debug, clap::Args)]
#[command(after_help = "A demonstration of several pick-and-places is segmented into its steps \
(each reach-grasp-transfer-release) and written as ONE file KB/tasks/NAME.rules: NAME_step1 … \
NAME_stepK (each step's roles and placement: into a zone, next to an object, or at a pose) \
and the composite NAME whose plan calls them, one variable per object across the steps. \
Learning a known NAME again widens it. --json adds `composite` and `steps` (with the key-frames \
`from`/`to` of each). Exit status: 0 learned, 1 no task in the demonstration, 2 bad input.")]
pub struct LearnArgs {
    /// The demonstration directory: demo.avi (or a camera's demo.mp4, .mkv or .mov, or a ROS 2
    /// bag: demo.mcap, or the only *.mcap there, camera topic /camera/image_raw) and
    /// calibration.json (as `mimesis world demo`
    /// writes them; truth.json, if present, is never read).
    demo: PathBuf,
    /// The task's name: a plain identifier (lower-case letter, then letters, digits, '_').
    #[arg(long)]
    name: String,
    /// Knowledge base directory: its concepts name the roles, the task goes to KB/tasks/.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Directory of rule files the task will be loaded with: NAME must not be a task or
    /// action they define (nor a primitive or built-in).
    #[arg(long, default_value = "rules")]
    rules: PathBuf,
    /// Print a JSON document instead of the rule text.
    #[arg(long)]
    json: bool,
}

/// Refuses, before anything is observed or written, a name the rules already give a meaning:
/// the learned task would be defined twice (or shadow an action), and every command loading
/// the rules would then fail.
pub(crate) fn check_name_free(name: &str, rules: &Path) -> Result<(), CliError> {
    let prog = rule_files(rules)
        .and_then(|files| Program::load_files(&files))
        .map_err(|e| CliError::bad_input(format!("cannot load the rules\n{e}")))?;
    match prog.name_use(name) {
        Some(u) => Err(CliError::bad_input(format!(
            "task name `{name}` is already {u}; learn it under another name"
        ))),
        None => Ok(()),
    }
}

/// Runs `mimesis learn`.
pub fn run(a: LearnArgs) -> CliResult {
    check_name_free(&a.name, &a.rules)?;
    let learned = learn_demo_with(&a.demo, &a.name, &a.kb, !a.json).map_err(|e| match e {
        // A demonstration without a task is a well-formed request that cannot be met.
        ObserveError::Learn { .. } => CliError::cannot(e),
        e => CliError::bad_input(e),
    })?;
    for w in &learned.observation.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        let doc = learned.to_json();
        println!("{}", serde_json::to_string_pretty(&doc).expect("JSON values serialise"));
    } else {
        print!("{}", learned.text);
        let how = if learned.widened { "widened" } else { "learned" };
        let n = learned.task.steps.len();
        let what = if n > 1 { format!(" ({n} steps)") } else { String::new() };
        eprintln!("{how} {}{what} → {}", learned.task.name, learned.path.display());
    }
    Ok(0)
}

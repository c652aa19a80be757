//! `mimesis demo`: the paper's story end to end in the simulated world.

use std::path::PathBuf;

use super::{CliError, CliResult};
use crate::demo::{run, DemoOptions};

/// Arguments of `mimesis demo` (all optional).
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output directory: videos, learned rules, figures and index.html.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    /// Seed of the story (the teacher and the scenes).
    #[arg(long, default_value_t = 3)]
    seed: u64,
    /// Number of new scenes to imitate the task in.
    #[arg(long, default_value_t = 3)]
    scenes: usize,
    /// Knowledge base to start from (concepts, Action Space, robot; its tasks are not used).
    /// Built afresh when the directory has no concepts.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Rules directory; the rules shipped in the binary when missing.
    #[arg(long, default_value = "rules")]
    rules: PathBuf,
    /// Number of new scenes to imitate the task of several steps in (step by step).
    #[arg(long, default_value_t = 2)]
    composite_scenes: usize,
    /// Skip rendering the execution videos (faster).
    #[arg(long)]
    no_video: bool,
}

/// Runs `mimesis demo`.
pub fn run_demo(a: DemoArgs) -> CliResult {
    if a.scenes == 0 {
        return Err(CliError::bad_input("--scenes must be at least 1"));
    }
    let opts = DemoOptions {
        out: a.out,
        seed: a.seed,
        scenes: a.scenes,
        composite_scenes: a.composite_scenes,
        kb: Some(a.kb),
        rules: Some(a.rules),
        video: !a.no_video,
    };
    let s = run(&opts).map_err(CliError::bad_input)?;
    let m = &s.multistep;
    let composite = m.segmented == m.demonstrated
        && m.runs.iter().all(|r| r.goal_holds)
        && m.refusal.as_ref().is_some_and(|r| r.nothing_moved && r.failed_step.is_some());
    let all = s.imitations.iter().all(|(_, ok)| *ok)
        && s.other_arms.iter().all(|a| a.2)
        && s.refused
        && s.after_teaching
        && composite;
    Ok(if all { 0 } else { 1 })
}

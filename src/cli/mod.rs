//! The `mimesis` command line: one file per area, errors rendered for people.
//!
//! Exit status: 0 success (or "can do"), 1 a well-formed request the system cannot satisfy
//! ("cannot do", with the explanation), 2 bad input (the reason on stderr).

use clap::{Parser, Subcommand};

/// Prints a line on stdout; a closed pipe (`| head`) ends the output quietly, not in a panic.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}

mod actions;
mod check;
mod concepts;
#[cfg(feature = "vision")]
mod demo;
mod explain;
mod fk;
mod ground;
pub mod imitate;
mod kb;
#[cfg(feature = "vision")]
mod learn;
mod logic;
mod motor;
mod perception;
mod reach;
mod robot_args;
mod serve;
#[cfg(feature = "vision")]
mod watch;
mod world;

/// An error that ends a command, with its exit status.
#[derive(Debug)]
pub struct CliError {
    /// Exit status: 2 for bad input, 1 for "cannot".
    pub code: i32,
    /// The message for people.
    pub message: String,
}

impl CliError {
    /// Bad input: exit status 2.
    pub fn bad_input(e: impl std::fmt::Display) -> Self {
        CliError { code: 2, message: e.to_string() }
    }
    /// An output that cannot be written (no permission, a file where a directory must be, a
    /// full disk): the path given is bad input, exit status 2.
    pub fn write(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        CliError::bad_input(format!("cannot write {}: {e}", path.display()))
    }
    /// A request that cannot be satisfied: exit status 1.
    pub fn cannot(e: impl std::fmt::Display) -> Self {
        CliError { code: 1, message: e.to_string() }
    }
}

/// The default of `--max-objects`: the most objects a scene may hold for `query` and
/// `imitate`. The spatial relations are between pairs of objects, so time and memory grow with
/// the square of the count (2,000 objects answer in under a second; 10,000 took minutes and
/// gigabytes).
pub const DEFAULT_MAX_OBJECTS: usize = 2000;

/// Refuses a scene of more than `max` objects, naming the limit and how to raise it.
pub fn check_scene_size(
    scene: &std::path::Path,
    objects: usize,
    max: usize,
) -> Result<(), CliError> {
    if objects > max {
        return Err(CliError::bad_input(format!(
            "{}: {objects} objects, more than the limit of {max} (the spatial relations grow with the square of the count; --max-objects N raises the limit)",
            scene.display()
        )));
    }
    Ok(())
}

/// Result of a command: its exit status on success.
pub type CliResult = Result<i32, CliError>;

/// mimesis: learn manipulation tasks by watching a person, repeat them in a new scene.
///
/// An implementation of Chella, Dindo & Infantino, "A cognitive framework for imitation
/// learning" (Robotics and Autonomous Systems 54, 2006), with a simulated table world.
#[derive(Debug, Parser)]
#[command(name = "mimesis", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The paper's story end to end: demonstrate, observe, learn, imitate in new scenes, ask
    /// when it cannot; writes OUT/index.html.
    #[cfg(feature = "vision")]
    Demo(demo::DemoArgs),
    /// What a symbol means: its region, prototype, points, and the objects it holds for.
    Ground(ground::GroundArgs),
    /// Check a scene or calibration file against the formats of docs/formats.md.
    Check(check::CheckArgs),
    /// Perceptual concepts (colour, shape): train, classify, list, show, sample.
    Concepts(concepts::ConceptsArgs),
    /// The Action Space: train, classify, generate, sample, plot.
    Actions(actions::ActionsArgs),
    /// Learn a task from one demonstration (observation mode), written to KB/tasks/NAME.rules.
    #[cfg(feature = "vision")]
    Learn(learn::LearnArgs),
    /// Manage what was learned: list, show or forget tasks.
    #[command(subcommand)]
    Kb(kb::KbCommand),
    /// Inverse kinematics: every distinct joint solution (up to 8) for a flange or tip pose, any
    /// arm (DH file or URDF).
    Ik(motor::IkArgs),
    /// Forward kinematics: the flange (or URDF tip link) pose for joint values, one or a batch.
    Fk(fk::FkArgs),
    /// Where an arm reaches over the table from its mount, pointing down (what a mount is
    /// chosen with): the share of poses per cell, optionally as a figure.
    Reach(reach::ReachArgs),
    #[command(flatten)]
    Perception(perception::PerceptionCommand),
    /// The simulated table world: teacher demonstrations, scenes, training motions.
    World(world::WorldArgs),
    /// Ask whether a task can be done in a scene: bindings with plans, or why not; or ask
    /// any relation for its tuples.
    Query(logic::QueryArgs),
    /// Why a task can be done (the proof of its best binding down to the scene's facts and
    /// the concepts' typicality) or why not; or the proof of a relation's tuple.
    Explain(explain::ExplainArgs),
    /// Evaluate a Datalog program: read its `.input` relations' facts files, write its
    /// `.output` relations (NAME.facts, tab-separated).
    Run(logic::RunArgs),
    /// Which triggers (`when … => task(…).`) fire in a scene, or a sequence of scenes (each
    /// binding once), with their grounding.
    Triggers(logic::TriggersArgs),
    /// Do a task in a new scene on the simulated arm: match, plan from the Action Space,
    /// check, execute, judge; or say why not and ask for a demonstration.
    Imitate(imitate::ImitateArgs),
    /// The studio: a local web page to write rules (diagnostics as you type), pick a scene,
    /// ask whether a task can be done there and see each symbol's grounding; with its JSON API.
    Serve(serve::ServeArgs),
    /// Watch a video or a live frames directory: perceive the scene whenever it settles, fire
    /// the rules' triggers once per binding (with their grounding), optionally execute.
    #[cfg(feature = "vision")]
    Watch(watch::WatchArgs),
}

/// Runs the command line; returns the process exit status.
pub fn main() -> i32 {
    let cli = Cli::parse();
    let result = match cli.command {
        #[cfg(feature = "vision")]
        Command::Demo(a) => demo::run_demo(a),
        Command::Ground(a) => ground::run(a),
        Command::Check(a) => check::run(a),
        Command::Concepts(a) => concepts::run_concepts(a),
        Command::Actions(a) => actions::run_actions(a),
        #[cfg(feature = "vision")]
        Command::Learn(a) => learn::run(a),
        Command::Kb(c) => kb::run(c),
        Command::Ik(a) => motor::run_ik(a),
        Command::Fk(a) => fk::run_fk(a),
        Command::Reach(a) => reach::run_reach(a),
        Command::Perception(c) => perception::run(c),
        Command::World(a) => world::run(a),
        Command::Query(a) => logic::run(a),
        Command::Explain(a) => explain::run(a),
        Command::Run(a) => logic::run_program(a),
        Command::Triggers(a) => logic::run_triggers(a),
        Command::Imitate(a) => imitate::run(a),
        Command::Serve(a) => serve::run(a),
        #[cfg(feature = "vision")]
        Command::Watch(a) => watch::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", e.message);
            e.code
        }
    }
}

//! `mimesis kb`: manage what was learned (the tasks in `KB/tasks/`).

use std::path::PathBuf;

use super::{CliError, CliResult};
use crate::imitation::TaskStore;

/// Subcommands of `mimesis kb`.
#[derive(Debug, clap::Subcommand)]
pub enum KbCommand {
    /// List the learned tasks.
    List(KbArgs),
    /// Print a learned task's rule text.
    Show(NamedArgs),
    /// Delete a learned task.
    Forget(NamedArgs),
    /// Build the default concepts (colour, shape) and Action Space from a seed, deterministically.
    Build(super::concepts::KbBuildArgs),
}

/// The knowledge base directory.
#[derive(Debug, clap::Args)]
pub struct KbArgs {
    /// Knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
}

/// A task name and the knowledge base.
#[derive(Debug, clap::Args)]
pub struct NamedArgs {
    /// The task's name.
    name: String,
    /// Knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
}

/// A knowledge base that is not there is bad input: a typo in `--kb` must not read as "nothing
/// learned yet".
fn existing(kb: &std::path::Path) -> Result<(), CliError> {
    if kb.is_dir() {
        Ok(())
    } else {
        Err(CliError::bad_input(format!(
            "no knowledge base at {}: not a directory (give it with --kb DIR)",
            kb.display()
        )))
    }
}

/// Runs `mimesis kb …`.
pub fn run(c: KbCommand) -> CliResult {
    match &c {
        KbCommand::List(KbArgs { kb })
        | KbCommand::Show(NamedArgs { kb, .. })
        | KbCommand::Forget(NamedArgs { kb, .. }) => existing(kb)?,
        KbCommand::Build(_) => {}
    }
    match c {
        KbCommand::Build(a) => return super::concepts::run_kb_build(a),
        KbCommand::List(a) => {
            let store = TaskStore::new(&a.kb);
            let names = store.list().map_err(CliError::bad_input)?;
            if names.is_empty() {
                eprintln!("no learned tasks in {}", store.dir().display());
            }
            for n in names {
                println!("{n}");
            }
        }
        KbCommand::Show(a) => {
            let text = TaskStore::new(&a.kb).read(&a.name).map_err(CliError::bad_input)?;
            print!("{text}");
        }
        KbCommand::Forget(a) => {
            let p = TaskStore::new(&a.kb).forget(&a.name).map_err(CliError::bad_input)?;
            eprintln!("forgot {} ({})", a.name, p.display());
        }
    }
    Ok(0)
}

//! `mimesis serve`: the studio, a local web server with one page and a JSON API.

use std::net::IpAddr;
use std::path::PathBuf;

use super::{CliError, CliResult};
use crate::studio::{serve, ServeConfig, StudioError};

/// Arguments of `mimesis serve`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Open the address printed (http://127.0.0.1:8080/ by default) in a \
browser. The page edits the files of RULES and KB/tasks (saved atomically, only when they load), \
asks queries in a scene (a scene JSON, an image with its calibration, a demonstration, or a \
simulated scene by seed), shows each symbol's grounding and manages the kb. The JSON API is in \
docs/formats.md (\"Studio\"). The server reads and writes only under RULES and KB, re-reads them \
when their files change, and stops with Ctrl-C.")]
pub struct ServeArgs {
    /// Knowledge-base directory: concepts, Action Space, learned tasks (KB/tasks).
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Directory of rule files (every *.rules and *.dl there, plus KB/tasks/*.rules).
    #[arg(long, default_value = "rules")]
    rules: PathBuf,
    /// The port to listen on (0: any free port, printed).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// The address to listen on. Only loopback by default: anything else lets other machines
    /// read and write your rules.
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
}

/// Runs `mimesis serve` until the process is stopped.
pub fn run(a: ServeArgs) -> CliResult {
    let c = ServeConfig { rules: a.rules, kb: a.kb, bind: a.bind, port: a.port };
    serve(c, |addr| {
        eprintln!("mimesis studio: http://{addr}/ (Ctrl-C stops it)");
        if !addr.ip().is_loopback() {
            eprintln!(
                "warning: listening on {}, not loopback: anyone who can reach this machine can read and change the rules and the kb",
                addr.ip()
            );
        }
    })
    .map_err(|e| match e {
        StudioError::Dir { .. } | StudioError::Bind { .. } => CliError::bad_input(e),
        e => CliError::cannot(e),
    })?;
    Ok(0)
}

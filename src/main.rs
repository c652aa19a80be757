//! The `mimesis` command: see `mimesis --help`.

/// The heap is counted, so the rule engine's evaluations stop at `--max-memory` with an error
/// instead of growing until the system kills the process.
#[global_allocator]
static HEAP: mimesis::memory::CountingAlloc = mimesis::memory::CountingAlloc;

fn main() {
    // Rust ignores SIGPIPE, so a write to a closed pipe (`mimesis observe … --json | head -1`)
    // would panic in `println!` (exit 101). Like any Unix tool, end quietly instead: the
    // default action ends the process by SIGPIPE (a shell reports 141), docs/formats.md.
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(mimesis::cli::main());
}

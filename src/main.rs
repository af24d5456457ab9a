//! The `cspace` command: a thin layer over the library (see `cli/`).

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so that `cspace info F.npz | head -1` made every print panic
    // once the reader had gone; the default action ends the process quietly, as Unix tools do.
    #[cfg(unix)]
    // SAFETY: restoring a signal's default disposition at start-up, before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // SIGINT and SIGTERM: temporaries being written are removed, so that an interrupted
    // command leaves nothing behind; finished checkpoints stay for the next run.
    let _ = ctrlc::set_handler(|| {
        cspace::files::remove_temporaries();
        eprintln!("interrupted");
        std::process::exit(130);
    });
    match cli::run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

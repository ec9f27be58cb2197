//! The `quakespec` command: parse the command line, run the subcommand, map the outcome to
//! an exit code (0 all good, 1 some records failed, 2 usage or fatal error).

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    quiet_vulkan_loader();
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(outcome) => outcome.exit_code(),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// The Vulkan loader prints "error: XDG_RUNTIME_DIR is invalid or not set" on stderr when
/// probing adapters without it (headless servers, CI), which reads like a quakespec error.
/// Point it at the temporary directory when it is unset.
fn quiet_vulkan_loader() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: called first thing in main, before any thread exists, so no other thread
        // can read the environment concurrently.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
}

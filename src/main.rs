//! The `quakespec` command: parse the command line, run the subcommand, map the outcome to
//! an exit code (0 all good, 1 some records failed, 2 usage or fatal error).

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(outcome) => outcome.exit_code(),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

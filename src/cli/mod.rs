//! Subcommands, one file each. Library errors are typed; here they become anyhow errors
//! with context for the user.

mod bench;
mod compute;
mod design;
mod plot;
mod scale;
mod suite;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "quakespec",
    version,
    about = "Earthquake response spectra for many records at once, on the GPU or the CPU"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Compute response spectra of record files (and write CSVs and plots).
    Compute(compute::ComputeArgs),
    /// Measure oscillator-steps per second on a fixed synthetic workload.
    Bench(bench::BenchArgs),
    /// Plot spectra from an existing spectra.csv without recomputing.
    Plot(plot::PlotArgs),
    /// Suite statistics of an existing spectra.csv.
    Suite(suite::SuiteArgs),
    /// Write a code design spectrum (ASCE 7, Eurocode 8, Newmark-Hall) or a user target.
    Design(design::DesignArgs),
    /// Scale records to a target spectrum.
    Scale(scale::ScaleArgs),
}

/// How a command ended when it did not fail outright.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    AllGood,
    /// Some records failed (reported, skipped); the rest were written.
    SomeFailed,
}

impl Outcome {
    pub fn exit_code(self) -> ExitCode {
        match self {
            Outcome::AllGood => ExitCode::SUCCESS,
            Outcome::SomeFailed => ExitCode::from(1),
        }
    }
}

/// The files a command wrote, for its closing line.
pub fn path_list(paths: &[std::path::PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

pub fn run(cli: Cli) -> anyhow::Result<Outcome> {
    match cli.command {
        Command::Compute(a) => compute::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Suite(a) => suite::run(a),
        Command::Design(a) => design::run(a),
        Command::Scale(a) => scale::run(a),
    }
}

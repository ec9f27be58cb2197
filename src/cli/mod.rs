//! Subcommands, one file each. Library errors are typed; here they become anyhow errors
//! with context for the user.

mod bench;
mod compute;
mod design;
mod inelastic;
mod inelastic_args;
mod input;
mod merge;
mod modal;
mod plot;
mod read_args;
mod rha;
mod rsa;
mod rsa_code;
mod scale;
mod structure_input;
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
    /// Join the output folders of a sharded run (compute --shard I/N) into one.
    Merge(merge::MergeArgs),
    /// Measure oscillator-steps per second on a fixed synthetic workload.
    Bench(bench::BenchArgs),
    /// Plot spectra from an existing spectra.csv or rotd.csv without recomputing.
    Plot(plot::PlotArgs),
    /// Suite statistics of an existing spectra.csv or rotd.csv.
    Suite(suite::SuiteArgs),
    /// Write a code design spectrum (ASCE 7, Eurocode 8, Newmark-Hall) or a user target.
    Design(design::DesignArgs),
    /// Scale records (spectra.csv) or horizontal pairs (rotd.csv) to a target spectrum.
    Scale(scale::ScaleArgs),
    /// Natural modes of a structure: periods, participation, effective masses, shapes.
    Modal(modal::ModalArgs),
    /// Modal response-spectrum analysis of a structure: per mode and combined (SRSS, CQC,
    /// ABS) floor displacements, drifts, forces, storey shears, overturning moments.
    Rsa(rsa::RsaArgs),
    /// Response-history analysis of a structure under records, by modal superposition.
    Rha(rha::RhaArgs),
    /// Inelastic spectra: constant-ductility and constant-strength spectra of yielding
    /// (EPP or bilinear) oscillators, written as inelastic.csv.
    Inelastic(inelastic::InelasticArgs),
}

/// How a command ended when it did not fail outright.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    AllGood,
    /// Some records failed (reported, skipped); the rest were written.
    SomeFailed,
    /// Nothing in the inputs was a record: nothing was computed.
    NothingComputed,
    /// Stopped by a signal after committing what was done: the shell's 128 + signal.
    Interrupted(u8),
}

impl Outcome {
    pub fn exit_code(self) -> ExitCode {
        match self {
            Outcome::AllGood => ExitCode::SUCCESS,
            Outcome::SomeFailed => ExitCode::from(1),
            Outcome::NothingComputed => ExitCode::from(2),
            Outcome::Interrupted(code) => ExitCode::from(code),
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
        Command::Merge(a) => merge::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Suite(a) => suite::run(a),
        Command::Design(a) => design::run(a),
        Command::Scale(a) => scale::run(a),
        Command::Modal(a) => modal::run(a),
        Command::Rsa(a) => rsa::run(a),
        Command::Rha(a) => rha::run(a),
        Command::Inelastic(a) => inelastic::run(a),
    }
}

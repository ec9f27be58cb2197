//! `quakespec bench`: placeholder until its issue lands.

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct BenchArgs {}

pub fn run(_args: BenchArgs) -> anyhow::Result<Outcome> {
    anyhow::bail!("'bench' is not available in this build yet")
}

//! `quakespec suite`: placeholder until its issue lands.

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct SuiteArgs {}

pub fn run(_args: SuiteArgs) -> anyhow::Result<Outcome> {
    anyhow::bail!("'suite' is not available in this build yet")
}

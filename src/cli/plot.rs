//! `quakespec plot`: placeholder until its issue lands.

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct PlotArgs {}

pub fn run(_args: PlotArgs) -> anyhow::Result<Outcome> {
    anyhow::bail!("'plot' is not available in this build yet")
}

//! `quakespec scale`: placeholder until its issue lands.

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct ScaleArgs {}

pub fn run(_args: ScaleArgs) -> anyhow::Result<Outcome> {
    anyhow::bail!("'scale' is not available in this build yet")
}

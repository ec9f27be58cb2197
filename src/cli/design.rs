//! `quakespec design`: placeholder until its issue lands.

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct DesignArgs {}

pub fn run(_args: DesignArgs) -> anyhow::Result<Outcome> {
    anyhow::bail!("'design' is not available in this build yet")
}

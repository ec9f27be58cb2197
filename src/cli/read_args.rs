//! The record-reading options every command that reads records shares (`compute`, `rha`,
//! `inelastic`): what sniffing cannot tell from the file itself.

use quakespec::record::{Format, ReadOptions};
use quakespec::units::AccelUnit;

#[derive(Debug, Clone, clap::Args)]
pub struct ReadArgs {
    /// Skip format sniffing: peer-at2, cosmos-v2, csmip-v2, smc, knet, text2, text1.
    #[arg(long)]
    pub format: Option<Format>,
    /// Time step (s) of single-column text files.
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Units of text files whose header does not state them: g, gal (cm/s2), m/s2, ...
    #[arg(long)]
    pub units: Option<AccelUnit>,
}

impl ReadArgs {
    /// The readers' options, `--dt` checked.
    pub fn options(&self) -> anyhow::Result<ReadOptions> {
        if let Some(dt) = self.dt {
            anyhow::ensure!(
                dt > 0.0 && dt.is_finite(),
                "--dt {dt}: the time step must be a positive number of seconds"
            );
        }
        Ok(ReadOptions {
            format: self.format,
            dt_s: self.dt,
            units: self.units,
        })
    }
}

//! `quakespec merge`: join the folders of a sharded run (`compute --shard I/N`) into what
//! one unsharded run would have written.

use std::path::PathBuf;

use anyhow::Context;
use quakespec::run::merge;

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shard folders, every shard of the run once (`compute --shard I/N --out DIR`).
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// The merged folder (not one of the shards).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: MergeArgs) -> anyhow::Result<Outcome> {
    let r = merge::merge(&args.shards, &args.out)
        .with_context(|| format!("merge --out {}", args.out.display()))?;
    eprintln!(
        "merged {} shards into {}: {} records, {} failed inputs (problems.csv), {} per-record files moved in",
        r.shards,
        args.out.display(),
        r.records,
        r.failed_sources,
        r.moved_files
    );
    Ok(if r.failed_sources > 0 {
        Outcome::SomeFailed
    } else {
        Outcome::AllGood
    })
}

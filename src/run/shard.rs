//! `--shard I/N`: a deterministic slice of a run's inputs, for job arrays.
//!
//! Every shard expands all inputs the same way (sorted by path) and keeps input k when
//! k mod N = I. An input is a file: a file with several channels, or an archive, stays whole
//! in one shard. I counts from 0, as `SLURM_ARRAY_TASK_ID` does for `--array=0-(N-1)`.
//!
//! A horizontal pair is only formed from records one shard reads, so when a run pairs
//! records the shards deal out *groups* of inputs instead of single inputs: consecutive
//! files of one folder whose names differ only in the component ([`group_key`]:
//! `RSN6_IMPVALL.I_I-ELC180-hor1.AT2` and `..._I-ELC270-hor2.AT2`, `AOM0031801241951.NS`
//! and `.EW`, `A-CAT090.AT2.smc` and `A-CAT180.AT2.smc`) go to one shard together.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole run as one shard.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Whether input `k` (0-based, in the run's sorted order) belongs to this shard.
    pub fn includes(&self, k: usize) -> bool {
        k % self.count == self.index
    }
}

/// Extensions a record file's name can end in (any case), stripped by [`group_key`] before
/// the component is: archives, then formats, then K-NET's component extensions.
const EXTENSIONS: [&str; 19] = [
    "gz", "zip", "tgz", "tar", "at2", "vt2", "dt2", "smc", "v1", "v2", "v2c", "acc", "txt", "csv",
    "dat", "asc", "ns", "ew", "ud",
];

/// The part of an input's name its partner components share: the path without the record
/// extensions, a trailing `-hor1`/`_hor2` (PEER's NGA-West2 downloads), a K-NET component
/// extension (`.NS`, `.EW2`), and then the trailing azimuth digits (`ELC180` → `ELC`,
/// `13849360` → empty). Only the sharding uses it; which records pair is decided from the
/// records themselves ([`crate::pairs`]). Two components whose names differ elsewhere land
/// in different shards and stay unpaired there (the summary says so).
pub fn group_key(path: &std::path::Path) -> String {
    let dir = path
        .parent()
        .map(|p| p.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    loop {
        let Some((stem, ext)) = name.rsplit_once('.') else {
            break;
        };
        let e = ext.to_ascii_lowercase();
        // `.NS2`/`.EW2` (KiK-net's surface channels) are component extensions too.
        let component =
            ["ns", "ew", "ud"].contains(&e.trim_end_matches(|c: char| c.is_ascii_digit()));
        if stem.is_empty() || !(component || EXTENSIONS.contains(&e.as_str())) {
            break;
        }
        name = stem.to_string();
    }
    let lower = name.to_ascii_lowercase();
    for sep in ["-hor", "_hor"] {
        if let Some(i) = lower.rfind(sep)
            && lower[i + sep.len()..].chars().all(|c| c.is_ascii_digit())
        {
            name.truncate(i);
            break;
        }
    }
    let stem = name.trim_end_matches(|c: char| c.is_ascii_digit());
    format!("{dir}\u{0}{stem}")
}

/// Each input's group (0, 1, ...), for [`Shard::includes`] on pairing runs: consecutive
/// inputs with one [`group_key`] share a group.
pub fn groups(paths: &[&std::path::Path]) -> Vec<usize> {
    let mut out = Vec::with_capacity(paths.len());
    let mut last: Option<String> = None;
    let mut g = 0;
    for p in paths {
        let k = group_key(p);
        if last.as_ref().is_some_and(|l| *l != k) {
            g += 1;
        }
        out.push(g);
        last = Some(k);
    }
    out
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || {
            format!(
                "'{s}': give I/N with 0 <= I < N, e.g. 0/10 for the first of 10 shards \
                 (I is SLURM_ARRAY_TASK_ID for --array=0-9)"
            )
        };
        let (i, n) = s.trim().split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_inputs() {
        let shards: Vec<Shard> = (0..3).map(|i| format!("{i}/3").parse().unwrap()).collect();
        for k in 0..10 {
            assert_eq!(
                shards.iter().filter(|s| s.includes(k)).count(),
                1,
                "input {k}"
            );
        }
        assert!(shards[1].includes(4) && !shards[1].includes(5));
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert_eq!(" 2 / 5 ".parse::<Shard>().unwrap().to_string(), "2/5");
    }

    /// The partner files of data/records group together; different stations do not.
    #[test]
    fn partner_components_share_a_group() {
        use std::path::Path;
        let names = [
            "d/peer_at2/NGA_no_1063_RRS228.AT2",
            "d/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2",
            "d/peer_at2/RSN1690_NORTH151_SYL360-hor2.AT2",
            "d/peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2",
            "d/peer_at2/RSN6_IMPVALL.I_I-ELC270-hor2.AT2",
            "d/peer_at2/RSN753_LOMAP_CLS000-hor1.AT2",
            "d/peer_at2/RSN753_LOMAP_CLS090-hor2.AT2",
            "d/peer_at2/RSN8883_14383980_13849090.AT2",
            "d/peer_at2/RSN8883_14383980_13849360.AT2",
            "d/smc/A-CAT090.AT2.smc",
            "d/smc/A-CAT180.AT2.smc",
            "d/knet/AICH040010061330.EW2",
            "d/knet/AICH040010061330.NS2",
            "d/knet/AICH040010061330.UD2",
            "d/knet/AOM0031801241951.EW",
            "d/knet/AOM0031801241951.NS",
            "d/other/AOM0031801241951.NS",
        ];
        let paths: Vec<&Path> = names.iter().map(Path::new).collect();
        assert_eq!(
            groups(&paths),
            vec![0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 6, 7, 7, 8]
        );
        assert_eq!(
            group_key(Path::new("a/RSN6_IMPVALL.I_I-ELC180-hor1.AT2.gz")),
            "a\u{0}RSN6_IMPVALL.I_I-ELC"
        );
    }
}

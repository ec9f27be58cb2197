//! `--shard I/N`: a deterministic slice of a run's inputs, for job arrays.
//!
//! Every shard expands all inputs the same way (sorted by path) and keeps input k when
//! k mod N = I. An input is a file: a file with several channels, or an archive, stays whole
//! in one shard. I counts from 0, as `SLURM_ARRAY_TASK_ID` does for `--array=0-(N-1)`.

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
}

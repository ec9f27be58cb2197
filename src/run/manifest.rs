//! `run.json`: what a compute run was asked to do and how far it got, kept in its output
//! folder. `compute --resume` reads it to continue the same run (refusing, naming the
//! options, when they differ); `merge` reads every shard's to check they are the shards of
//! one run and to interleave their records in the whole run's order.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::shard::Shard;
use crate::output::{OutputError, atomic};

/// The manifest's file name in an output folder.
pub const MANIFEST_FILE: &str = "run.json";

/// The options that decide what a run writes. Two runs with equal settings over the same
/// inputs write the same files (the backend and batch size change timings, not results,
/// beyond the backend's stated tolerance, so they are recorded but not compared).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// The inputs as given on the command line.
    pub inputs: Vec<String>,
    pub periods_s: Vec<f64>,
    pub dampings: Vec<f64>,
    pub method: String,
    pub substeps: String,
    pub tail_s: f64,
    pub length_unit: String,
    pub format: Option<String>,
    pub dt_s: Option<f64>,
    pub units: Option<String>,
    pub plots: String,
    pub axes: String,
    pub suite: bool,
}

impl Settings {
    /// The names of the settings that differ, with both values, for a refusal message.
    pub fn differences(&self, other: &Settings) -> Vec<String> {
        let (a, b) = (
            serde_json::to_value(self).unwrap_or_default(),
            serde_json::to_value(other).unwrap_or_default(),
        );
        let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
            return vec!["settings".into()];
        };
        a.iter()
            .filter(|(k, v)| b.get(*k) != Some(*v))
            .map(|(k, v)| {
                let w = b.get(k).cloned().unwrap_or_default();
                format!("{k}: {} here, {w} there", short(v))
            })
            .collect()
    }
}

/// A long list (periods) shown by its length and ends.
fn short(v: &serde_json::Value) -> String {
    match v.as_array() {
        Some(a) if a.len() > 6 => format!(
            "[{} values, {} .. {}]",
            a.len(),
            a.first().cloned().unwrap_or_default(),
            a.last().cloned().unwrap_or_default()
        ),
        _ => v.to_string(),
    }
}

/// How far a run got.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Started and not finished: still running, or killed without a chance to say so.
    Running,
    /// Stopped by a signal after committing the records finished so far.
    Interrupted,
    /// Every input was tried (some may have failed: `failed_sources`).
    Complete,
}

/// One record written, in output order.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Written {
    /// Index of its input in the whole run's sorted input list.
    pub input: usize,
    /// Its source (`file`, or `archive.zip!member`).
    pub source: String,
    pub id: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The quakespec version that wrote the folder.
    pub quakespec: String,
    pub status: Status,
    pub settings: Settings,
    pub shard: Shard,
    /// Inputs in the whole run (all shards), and a digest of their sorted paths: shards of
    /// one run agree on both.
    pub run_inputs: usize,
    pub run_digest: String,
    /// The backend that computed the records, for the record.
    pub backend: String,
    pub written: Vec<Written>,
    /// Sources that failed (retried by `--resume`).
    pub failed_sources: Vec<String>,
}

impl Manifest {
    pub fn path(dir: &Path) -> PathBuf {
        dir.join(MANIFEST_FILE)
    }

    /// Read `DIR/run.json`; `Ok(None)` when the folder has none.
    pub fn read(dir: &Path) -> Result<Option<Manifest>, OutputError> {
        let path = Self::path(dir);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(OutputError::io(&path, e)),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| OutputError::Parse {
                path,
                line: e.line(),
                message: format!(
                    "{e}: not a run.json this quakespec can read (written by quakespec {}?)",
                    text.split("\"quakespec\"")
                        .nth(1)
                        .and_then(|r| r.split('"').nth(1))
                        .unwrap_or("unknown")
                ),
            })
    }

    /// Write `DIR/run.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), OutputError> {
        let mut text = serde_json::to_string_pretty(self).expect("a manifest serializes");
        text.push('\n');
        atomic::write(&Self::path(dir), text.as_bytes())
    }
}

/// A digest of a run's sorted input paths: FNV-1a, 64 bits (Fowler, Noll & Vo), stable
/// across platforms and Rust versions, unlike `std`'s hasher. It only tells shard folders
/// of different runs apart; it is not a security measure.
pub fn digest_paths<'a>(paths: impl IntoIterator<Item = &'a str>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in paths {
        for b in p.bytes().chain(std::iter::once(b'\n')) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> Settings {
        Settings {
            inputs: vec!["data".into()],
            periods_s: (1..=20).map(|i| i as f64 * 0.1).collect(),
            dampings: vec![0.05],
            method: "exact".into(),
            substeps: "auto".into(),
            tail_s: 0.0,
            length_unit: "m".into(),
            format: None,
            dt_s: None,
            units: None,
            plots: "svg".into(),
            axes: "log".into(),
            suite: false,
        }
    }

    #[test]
    fn manifest_round_trips_and_differences_are_named() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(Manifest::read(dir.path()).unwrap(), None);
        let m = Manifest {
            quakespec: "0.1.0".into(),
            status: Status::Interrupted,
            settings: settings(),
            shard: Shard { index: 1, count: 3 },
            run_inputs: 7,
            run_digest: digest_paths(["a", "b"]),
            backend: "cpu".into(),
            written: vec![Written {
                input: 4,
                source: "a.zip!x.AT2".into(),
                id: "x".into(),
            }],
            failed_sources: vec!["b".into()],
        };
        m.write(dir.path()).unwrap();
        assert_eq!(Manifest::read(dir.path()).unwrap(), Some(m.clone()));
        let mut other = settings();
        other.dampings = vec![0.02];
        other.periods_s.push(3.0);
        let d = m.settings.differences(&other);
        assert_eq!(d.len(), 2, "{d:?}");
        assert!(
            d.iter()
                .any(|s| s.starts_with("dampings: [0.05] here, [0.02] there"))
        );
        assert!(
            d.iter().any(|s| s.contains("[20 values, 0.1 .. 2.0]")),
            "{d:?}"
        );
        assert!(m.settings.differences(&settings()).is_empty());
    }

    #[test]
    fn digest_is_fnv1a_and_order_sensitive() {
        // FNV-1a 64 of "a\n": the published offset basis and prime, computed by hand.
        let mut h: u64 = 0xcbf29ce484222325;
        for b in b"a\n" {
            h = (h ^ u64::from(*b)).wrapping_mul(0x100000001b3);
        }
        assert_eq!(digest_paths(["a"]), format!("{h:016x}"));
        assert_ne!(digest_paths(["a", "b"]), digest_paths(["b", "a"]));
        // The separator keeps ["ab"] and ["a", "b"] apart.
        assert_ne!(digest_paths(["ab"]), digest_paths(["a", "b"]));
    }

    #[test]
    fn a_foreign_run_json_is_refused_with_its_version() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("run.json"),
            "{\"quakespec\": \"9.0\", \"x\": 1}",
        )
        .unwrap();
        let e = Manifest::read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("9.0") && e.contains("run.json"), "{e}");
    }
}

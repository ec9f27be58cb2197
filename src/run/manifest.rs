//! `run.json`'s content: what a compute run was asked to do and how far it got, kept in
//! its output folder (written and read by [`crate::output::run_json`]). `compute --resume` reads it to continue the same run (refusing, naming the
//! options, when they differ); `merge` reads every shard's to check they are the shards of
//! one run and to interleave their records in the whole run's order.

use serde::{Deserialize, Serialize};

use super::shard::Shard;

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
    /// Where peaks are read (`--peaks`). A run.json from before the option read them at
    /// the samples, so that is what a missing field means.
    #[serde(default = "samples")]
    pub peaks: String,
    pub tail_s: f64,
    pub length_unit: String,
    pub format: Option<String>,
    pub dt_s: Option<f64>,
    pub units: Option<String>,
    pub plots: String,
    pub axes: String,
    pub suite: bool,
    /// `--pairs`: auto, none, or the pairs file as given.
    pub pairs: String,
    /// `--angles`: rotation angles over 180°.
    pub angles: u32,
    /// `--gmroti-tmax`, s.
    pub gmroti_tmax_s: f64,
    /// The inelastic stage (`--ductility`, `--strength-reduction`): `None` (`null`) when
    /// the run computes no inelastic spectra, and for a run.json from before the stage.
    /// Always written, `null` included, so that [`Settings::differences`] sees a stage
    /// turned on or off from either side.
    #[serde(default)]
    pub inelastic: Option<InelasticSettings>,
}

/// The inelastic stage's options as run.json keeps them (its method and sub-steps are the
/// run's `method` and `substeps`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InelasticSettings {
    /// `epp` or `bilinear:ALPHA`.
    pub hysteresis: String,
    pub ductilities: Vec<f64>,
    pub strength_reductions: Vec<f64>,
    pub scan_points: usize,
    pub scan_floor: f64,
    /// `--scan-stop` as written ("4", "inf": JSON has no infinity); absent in run.json from
    /// before the option, which ran the default.
    #[serde(default = "default_scan_stop")]
    pub scan_stop: String,
}

fn default_scan_stop() -> String {
    crate::inelastic::Scan::default().stop_factor.to_string()
}

impl Settings {
    /// The names of the settings that differ, with both values, for a refusal message:
    /// `"{name}: {mine} {mine_is}, {theirs} {theirs_is}"`, the labels saying whose value is
    /// whose (a bare "here"/"there" read the wrong way round to users).
    pub fn differences(&self, other: &Settings, (mine_is, theirs_is): (&str, &str)) -> Vec<String> {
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
                format!("{k}: {} {mine_is}, {} {theirs_is}", short(v), short(&w))
            })
            .collect()
    }
}

fn samples() -> String {
    "samples".into()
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
    /// On a pairing run: whether the record was still waiting for its partner when the run
    /// stopped (so `--resume` must read it again to pair it).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub waiting: bool,
}

/// One horizontal pair written to rotd.csv and pairs.csv, in output order.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct WrittenPair {
    pub id: String,
    /// Record ids of its components.
    pub h1: String,
    pub h2: String,
    /// The input index of its later component: where the pair's rows sit in the whole
    /// run's order (a pair is written when its second component has been read).
    pub input: usize,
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
    /// Pairs written, in rotd.csv's order.
    #[serde(default)]
    pub pairs: Vec<WrittenPair>,
    /// Sources that failed (retried by `--resume`).
    pub failed_sources: Vec<String>,
}

/// A digest of a run's input paths in order: the first 64 bits of the SHA-256 of the
/// paths, each ended by a newline (the hash [`crate::output::layout::stable_hash_hex`] uses,
/// stable across platforms and Rust versions). It tells shard folders of different runs
/// apart; it is not a security measure.
pub fn digest_paths<'a>(paths: impl IntoIterator<Item = &'a str>) -> String {
    let mut joined = String::new();
    for p in paths {
        joined.push_str(p);
        joined.push('\n');
    }
    crate::output::layout::stable_hash_hex(&joined)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn settings() -> Settings {
        Settings {
            inputs: vec!["data".into()],
            periods_s: (1..=20).map(|i| i as f64 * 0.1).collect(),
            dampings: vec![0.05],
            method: "exact".into(),
            substeps: "auto".into(),
            peaks: "peer".into(),
            tail_s: 0.0,
            length_unit: "m".into(),
            format: None,
            dt_s: None,
            units: None,
            plots: "svg".into(),
            axes: "log".into(),
            suite: false,
            pairs: "auto".into(),
            angles: 180,
            gmroti_tmax_s: 10.0,
            inelastic: None,
        }
    }

    pub(crate) fn manifest() -> Manifest {
        Manifest {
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
                waiting: false,
            }],
            pairs: vec![],
            failed_sources: vec!["b".into()],
        }
    }

    /// Labels for the tests that do not read them.
    const L: (&str, &str) = ("in A", "in B");

    #[test]
    fn differences_are_named() {
        let m = manifest();
        let mut other = settings();
        other.dampings = vec![0.02];
        other.periods_s.push(3.0);
        let d = m.settings.differences(&other, ("in A", "in B"));
        assert_eq!(d.len(), 2, "{d:?}");
        assert!(
            d.iter()
                .any(|s| s.starts_with("dampings: [0.05] in A, [0.02] in B")),
            "{d:?}"
        );
        assert!(
            d.iter().any(|s| s.contains("[20 values, 0.1 .. 2.0]")),
            "{d:?}"
        );
        assert!(m.settings.differences(&settings(), L).is_empty());
        let mut other = settings();
        other.peaks = "exact".into();
        assert_eq!(
            m.settings.differences(&other, ("in A", "in B")),
            vec!["peaks: \"peer\" in A, \"exact\" in B".to_string()]
        );
    }

    /// A run.json written before `--peaks` existed read its peaks at the samples.
    #[test]
    fn settings_without_peaks_read_at_the_samples() {
        let mut v = serde_json::to_value(settings()).unwrap();
        v.as_object_mut().unwrap().remove("peaks");
        let old: Settings = serde_json::from_value(v).unwrap();
        assert_eq!(old.peaks, "samples");
    }

    /// A stage turned on, off or changed is a difference seen from either side; a
    /// run.json from before the stage reads as a run without it.
    #[test]
    fn inelastic_options_are_compared() {
        let on = Settings {
            inelastic: Some(InelasticSettings {
                hysteresis: "epp".into(),
                ductilities: vec![2.0, 4.0],
                strength_reductions: vec![],
                scan_points: 61,
                scan_floor: 0.01,
                scan_stop: "4".into(),
            }),
            ..settings()
        };
        let off = settings();
        for (a, b) in [(&on, &off), (&off, &on)] {
            let d = a.differences(b, L);
            assert_eq!(d.len(), 1, "{d:?}");
            assert!(d[0].starts_with("inelastic: "), "{d:?}");
        }
        let mut other = on.clone();
        other.inelastic.as_mut().unwrap().ductilities = vec![2.0];
        assert_eq!(on.differences(&other, L).len(), 1);
        assert!(on.differences(&on.clone(), L).is_empty());
        let mut v = serde_json::to_value(settings()).unwrap();
        v.as_object_mut().unwrap().remove("inelastic");
        let old: Settings = serde_json::from_value(v).unwrap();
        assert_eq!(old.inelastic, None);
    }

    #[test]
    fn digest_is_order_sensitive() {
        // SHA-256("a\n") = 87428fc522803d31065e7bce3cf03fe475096631e5e07bbd7a0fde60c4cf25c7.
        assert_eq!(digest_paths(["a"]), "87428fc522803d31");
        assert_ne!(digest_paths(["a", "b"]), digest_paths(["b", "a"]));
        // The separator keeps ["ab"] and ["a", "b"] apart.
        assert_ne!(digest_paths(["ab"]), digest_paths(["a", "b"]));
    }
}

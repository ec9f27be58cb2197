//! The spectrum a response-spectrum analysis is run on: a design spectrum (`period_s,psa_g`,
//! as `design` writes), one record of a `spectra.csv`, one pair and measure of a
//! `rotd.csv`, or one statistic of a `suite.csv`, told apart by the first column of the
//! header (`period_s`, `record`, `pair`, `damping`).
//!
//! Record, pair and suite files hold a curve per damping ratio; a mode is taken from the
//! curve at its own damping, never from an interpolation between dampings (spectra are not
//! linear in damping, and how they vary is the record's, not a formula's). A design
//! spectrum is one curve, defined by its code at 5 % damping, and is used as given for
//! every mode whatever the modes' damping (which then enters only the CQC correlation).
//! Between periods PSA is interpolated linearly in ln T – ln PSA ([`DesignSpectrum::psa_g_at`]),
//! never extrapolated.

use std::io::Read;
use std::path::Path;

use crate::design::{DesignError, DesignSpectrum, target};
use crate::output::OutputError;
use crate::output::rotd_csv::first_column;
use crate::output::suite_csv::{self, SUITE_VALUE_STATISTICS};
use crate::output::{rotd_csv, spectra_csv};
use crate::spectra::SpectraTable;
use crate::stats::PairMeasure;
use crate::units::G_MPS2;

/// Two damping ratios closer than this are the same (files print them to round-trip, so
/// 0.05 reads back as 0.05; Rayleigh's anchors come out within ~1e-17 of theirs).
pub const DAMPING_TOLERANCE: f64 = 1e-9;

/// The curves of a spectrum.
#[derive(Debug, Clone, PartialEq)]
pub enum SpectrumCurves {
    /// A design spectrum: the code's 5 %-damped PSA, used for every mode.
    Design(DesignSpectrum),
    /// One curve per damping ratio (in order of first appearance in the file).
    ByDamping(Vec<(f64, DesignSpectrum)>),
}

/// A PSA spectrum to analyse a structure on.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseSpectrum {
    /// What it is, for messages, summaries and plots: `target.csv (design spectrum, 5 %)`,
    /// `spectra.csv, record X`, `rotd.csv, pair P, RotD50`, `suite.csv, p84 of psa_g`.
    pub label: String,
    pub curves: SpectrumCurves,
}

/// Which spectrum of a file: `record` names the record (spectra.csv), the pair
/// (rotd.csv) or the statistic (suite.csv); `measure` the pair measure (rotd.csv; default
/// RotD50).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SpectrumChoice {
    pub record: Option<String>,
    pub measure: Option<String>,
}

/// The spectrum file could not be read, or does not hold the spectrum asked for.
#[derive(Debug, thiserror::Error)]
pub enum SpectrumError {
    #[error(transparent)]
    Input(#[from] OutputError),
    #[error("{path}: {source}")]
    Design {
        path: String,
        #[source]
        source: DesignError,
    },
    /// The file holds no such record, pair, statistic or measure; the message says what
    /// it does hold.
    #[error("{0}")]
    Choice(String),
}

/// Bytes read ahead to tell the files apart: far more than a header line.
const SNIFF_BYTES: u64 = 4096;

/// How many ids a message lists before "and N more".
const IDS_LISTED: usize = 10;

impl ResponseSpectrum {
    /// A design spectrum (e.g. `DesignSpectrum::tabulate` of a code), at its 5 %.
    pub fn design(spectrum: DesignSpectrum) -> Self {
        ResponseSpectrum {
            label: format!("{} (design spectrum, 5 %)", spectrum.label),
            curves: SpectrumCurves::Design(spectrum),
        }
    }

    /// The damping ratios it holds curves for; `None` for a design spectrum.
    pub fn dampings(&self) -> Option<Vec<f64>> {
        match &self.curves {
            SpectrumCurves::Design(_) => None,
            SpectrumCurves::ByDamping(c) => Some(c.iter().map(|(d, _)| *d).collect()),
        }
    }

    /// The curve a mode of damping ratio `damping` reads: the design spectrum, or the
    /// curve at that damping (within [`DAMPING_TOLERANCE`]).
    pub fn curve(&self, damping: f64) -> Option<&DesignSpectrum> {
        match &self.curves {
            SpectrumCurves::Design(d) => Some(d),
            SpectrumCurves::ByDamping(c) => c
                .iter()
                .find(|(d, _)| (d - damping).abs() <= DAMPING_TOLERANCE)
                .map(|(_, s)| s),
        }
    }

    /// Read `path` (a design, spectra, rotd or suite CSV, sniffed from its header) and
    /// take the spectrum `choice` names.
    pub fn read(path: &Path, choice: &SpectrumChoice) -> Result<Self, SpectrumError> {
        let mut file = std::fs::File::open(path).map_err(|e| OutputError::io(path, e))?;
        let mut head = Vec::new();
        (&mut file)
            .take(SNIFF_BYTES)
            .read_to_end(&mut head)
            .map_err(|e| OutputError::io(path, e))?;
        let first = first_column(&head).map(str::to_string);
        Self::read_from(path, first.as_deref(), head.as_slice().chain(file), choice)
    }

    /// [`read`](Self::read) on bytes from `reader` whose header starts with column `first`.
    fn read_from(
        path: &Path,
        first: Option<&str>,
        reader: impl Read,
        choice: &SpectrumChoice,
    ) -> Result<Self, SpectrumError> {
        let name = path.display().to_string();
        let file = path
            .file_name()
            .map_or_else(|| name.clone(), |f| f.to_string_lossy().into_owned());
        let refuse = |what: &str, kind: &str| {
            SpectrumError::Choice(format!(
                "{name}: {what} does not apply to a {kind}; leave it out"
            ))
        };
        match first {
            Some("period_s") => {
                if choice.record.is_some() {
                    return Err(refuse("--record", "design spectrum (period_s,psa_g)"));
                }
                if choice.measure.is_some() {
                    return Err(refuse("--measure", "design spectrum (period_s,psa_g)"));
                }
                let d = target::read_from(path, reader).map_err(|source| match source {
                    DesignError::Output(e) => SpectrumError::Input(e),
                    source => SpectrumError::Design {
                        path: name.clone(),
                        source,
                    },
                })?;
                Ok(ResponseSpectrum::design(d))
            }
            Some("record") => {
                if let Some(m) = &choice.measure
                    && !m.trim().eq_ignore_ascii_case("psa")
                {
                    return Err(SpectrumError::Choice(format!(
                        "{name}: --measure {m}: a spectra.csv offers its records' own PSA (psa); the pair measures rotd50, rotd100, ... are in a rotd.csv"
                    )));
                }
                let table = spectra_csv::read_from(path, reader)?;
                let id = pick_id(&name, &table, choice.record.as_deref(), "record")?;
                let label = format!("{file}, record {id}");
                of_table(&name, &table, &id, label)
            }
            Some("pair") => {
                let measure = match &choice.measure {
                    None => PairMeasure::RotD50,
                    Some(m) => m
                        .parse::<PairMeasure>()
                        .map_err(|e| SpectrumError::Choice(format!("{name}: --measure: {e}")))?,
                };
                let table = rotd_csv::read_from(path, reader)?.spectra_of(measure);
                let id = pick_id(&name, &table, choice.record.as_deref(), "pair")?;
                let label = format!("{file}, pair {id}, {}", measure.label());
                of_table(&name, &table, &id, label)
            }
            Some("damping") => of_suite(&name, &file, suite_csv::read_from(path, reader)?, choice),
            _ => Err(SpectrumError::Choice(format!(
                "{name}: not a spectrum file quakespec reads: its header should start with period_s (a design spectrum, `quakespec design`), record (spectra.csv), pair (rotd.csv) or damping (suite.csv)"
            ))),
        }
    }
}

/// The id `asked` for (a record or pair) of `table`, or, when none is asked for, its only
/// one; errors list the ids the file holds.
fn pick_id(
    name: &str,
    table: &SpectraTable,
    asked: Option<&str>,
    what: &str,
) -> Result<String, SpectrumError> {
    let ids = table.record_ids();
    let listed = || list_ids(&ids);
    match asked {
        Some(id) if ids.contains(&id) => Ok(id.to_string()),
        Some(id) => Err(SpectrumError::Choice(format!(
            "{name}: no {what} '{id}'; the file holds {} {what}s: {}",
            ids.len(),
            listed()
        ))),
        None if ids.len() == 1 => Ok(ids[0].to_string()),
        None if ids.is_empty() => Err(SpectrumError::Choice(format!(
            "{name}: the file holds no {what}s"
        ))),
        None => Err(SpectrumError::Choice(format!(
            "{name}: holds {} {what}s: name one with --record ({})",
            ids.len(),
            listed()
        ))),
    }
}

fn list_ids(ids: &[&str]) -> String {
    let mut s = ids
        .iter()
        .take(IDS_LISTED)
        .map(|id| format!("'{id}'"))
        .collect::<Vec<_>>()
        .join(", ");
    if ids.len() > IDS_LISTED {
        s.push_str(&format!(" and {} more", ids.len() - IDS_LISTED));
    }
    s
}

/// Curves by damping from (damping, period, PSA g) points in file order.
fn curves_of(
    name: &str,
    label: &str,
    points: impl Iterator<Item = (f64, f64, f64)>,
) -> Result<Vec<(f64, DesignSpectrum)>, SpectrumError> {
    let mut by_damping: Vec<(f64, Vec<(f64, f64)>)> = Vec::new();
    for (d, t, a) in points {
        match by_damping.iter_mut().find(|(x, _)| *x == d) {
            Some((_, pts)) => pts.push((t, a)),
            None => by_damping.push((d, vec![(t, a)])),
        }
    }
    by_damping
        .into_iter()
        .map(|(d, mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (t, a): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            DesignSpectrum::new(label, t, a)
                .map(|s| (d, s))
                .map_err(|source| SpectrumError::Design {
                    path: format!("{name} ({label}, damping {d})"),
                    source,
                })
        })
        .collect()
}

fn of_table(
    name: &str,
    table: &SpectraTable,
    id: &str,
    label: String,
) -> Result<ResponseSpectrum, SpectrumError> {
    let points = table
        .rows
        .iter()
        .filter(|r| r.record == id)
        .map(|r| (r.point.damping, r.point.period_s, r.point.psa_mps2 / G_MPS2));
    let curves = curves_of(name, &label, points)?;
    Ok(ResponseSpectrum {
        label,
        curves: SpectrumCurves::ByDamping(curves),
    })
}

/// One statistic of a suite's PSA: the rows whose measure is `psa_g` (a suite of records)
/// or `<pair measure>_psa_g` (a suite of pairs).
fn of_suite(
    name: &str,
    file: &str,
    rows: Vec<suite_csv::SuiteFileRow>,
    choice: &SpectrumChoice,
) -> Result<ResponseSpectrum, SpectrumError> {
    let statistics = SUITE_VALUE_STATISTICS.join(", ");
    let Some(stat) = choice.record.as_deref() else {
        return Err(SpectrumError::Choice(format!(
            "{name}: a suite.csv holds statistics: name one with --record ({statistics})"
        )));
    };
    let stat = stat.trim().to_ascii_lowercase();
    if !SUITE_VALUE_STATISTICS.contains(&stat.as_str()) {
        return Err(SpectrumError::Choice(format!(
            "{name}: --record {stat}: a suite.csv's spectra are its statistics {statistics}"
        )));
    }
    let psa_measure = |m: &str| m == "psa_g" || m.ends_with("_psa_g");
    let mut measures: Vec<&str> = Vec::new();
    for r in rows.iter().filter(|r| psa_measure(&r.measure)) {
        if !measures.contains(&r.measure.as_str()) {
            measures.push(&r.measure);
        }
    }
    let measure = match (measures.as_slice(), &choice.measure) {
        ([], _) => {
            return Err(SpectrumError::Choice(format!(
                "{name}: no PSA rows (measure psa_g or <pair measure>_psa_g): response-spectrum analysis reads PSA"
            )));
        }
        ([one], None) => one.to_string(),
        (_, Some(m)) => {
            let m = m.trim().to_ascii_lowercase();
            let want = if m == "psa" {
                "psa_g".to_string()
            } else {
                format!("{m}_psa_g")
            };
            if !measures.contains(&want.as_str()) {
                return Err(SpectrumError::Choice(format!(
                    "{name}: --measure {m}: the suite summarizes {}",
                    measures.join(", ")
                )));
            }
            want
        }
        (many, None) => {
            return Err(SpectrumError::Choice(format!(
                "{name}: the suite has PSA of {}: choose one with --measure",
                many.join(", ")
            )));
        }
    };
    let label = format!("{file}, {stat} of {measure}");
    let mut points = Vec::new();
    for r in rows.iter().filter(|r| r.measure == measure) {
        match r.statistic(&stat).flatten() {
            Some(v) => points.push((r.damping, r.period_s, v)),
            None => {
                return Err(SpectrumError::Choice(format!(
                    "{name}: {stat} of {measure} is empty at damping {}, period {} s (undefined: not every value > 0); choose another statistic",
                    r.damping, r.period_s
                )));
            }
        }
    }
    let curves = curves_of(name, &label, points.into_iter())?;
    Ok(ResponseSpectrum {
        label,
        curves: SpectrumCurves::ByDamping(curves),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_text(
        text: &str,
        record: Option<&str>,
        measure: Option<&str>,
    ) -> Result<ResponseSpectrum, SpectrumError> {
        let choice = SpectrumChoice {
            record: record.map(String::from),
            measure: measure.map(String::from),
        };
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("in.csv");
        std::fs::write(&p, text).unwrap();
        ResponseSpectrum::read(&p, &choice)
    }

    const SPECTRA: &str = "record,damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g\n\
        a,0.05,1,0,0,0,0,0.5\n\
        a,0.05,0.1,0,0,0,0,1.5\n\
        a,0.02,0.1,0,0,0,0,2\n\
        a,0.02,1,0,0,0,0,0.7\n\
        b,0.05,0.1,0,0,0,0,9\n\
        b,0.05,1,0,0,0,0,9\n";

    /// Values read back through m/s² (the tables are SI): one rounding each way.
    fn close(got: &[f64], want: &[f64]) {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (a, b) in got.iter().zip(want) {
            assert!(
                (a - b).abs() <= 4.0 * f64::EPSILON * b.abs(),
                "{got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn a_record_is_taken_per_damping_with_its_rows_sorted() {
        let s = read_text(SPECTRA, Some("a"), None).unwrap();
        assert_eq!(s.label, "in.csv, record a");
        assert_eq!(s.dampings(), Some(vec![0.05, 0.02]));
        let c = s.curve(0.05).unwrap();
        assert_eq!(c.periods_s, vec![0.1, 1.0]);
        close(&c.psa_g, &[1.5, 0.5]);
        close(&s.curve(0.02 + 1e-12).unwrap().psa_g, &[2.0, 0.7]);
        assert!(s.curve(0.03).is_none());
    }

    #[test]
    fn a_missing_or_unnamed_record_lists_the_file_s() {
        let e = read_text(SPECTRA, Some("zz"), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("no record 'zz'; the file holds 2 records: 'a', 'b'"),
            "{e}"
        );
        let e = read_text(SPECTRA, None, None).unwrap_err().to_string();
        assert!(e.contains("name one with --record ('a', 'b')"), "{e}");
        let e = read_text(SPECTRA, Some("a"), Some("rotd50"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("--measure rotd50"), "{e}");
    }

    #[test]
    fn design_suite_and_unknown_files_are_told_apart() {
        let d = read_text("period_s,psa_g\n0,0.4\n0.1,1\n1,0.6\n", None, None).unwrap();
        assert_eq!(d.label, "in.csv (design spectrum, 5 %)");
        assert_eq!(d.dampings(), None);
        assert!(
            d.curve(0.02).is_some(),
            "a design spectrum serves any damping"
        );
        let e = read_text("period_s,psa_g\n0.1,1\n1,0.6\n", Some("x"), None).unwrap_err();
        assert!(e.to_string().contains("--record does not apply"), "{e}");

        let suite = "damping,period_s,measure,count,mean,geomean,sigma_ln,min,p16,p50,p84,max\n\
            0.05,0.1,sd_m,3,1,1,0.1,1,1,1,1,1\n\
            0.05,0.1,rotd50_psa_g,3,1,0.9,0.1,0.5,0.6,0.8,1.2,2\n\
            0.05,1,rotd50_psa_g,3,0.3,,0.1,0,0.2,0.25,0.4,0.5\n";
        let s = read_text(suite, Some("p84"), None).unwrap();
        assert_eq!(s.label, "in.csv, p84 of rotd50_psa_g");
        assert_eq!(s.curve(0.05).unwrap().psa_g, vec![1.2, 0.4]);
        assert!(read_text(suite, Some("p84"), Some("rotd50")).is_ok());
        let e = read_text(suite, Some("p84"), Some("rotd100"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("the suite summarizes rotd50_psa_g"), "{e}");
        let e = read_text(suite, Some("geomean"), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("geomean of rotd50_psa_g is empty at damping 0.05, period 1 s"),
            "{e}"
        );
        let e = read_text(suite, Some("sigma_ln"), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("mean, geomean, min, p16, p50, p84, max"), "{e}");
        let e = read_text(suite, None, None).unwrap_err().to_string();
        assert!(e.contains("name one with --record"), "{e}");

        let e = read_text("t,a\n1,2\n", None, None).unwrap_err().to_string();
        assert!(e.contains("not a spectrum file"), "{e}");
    }

    #[test]
    fn a_pair_defaults_to_rotd50() {
        let head = rotd_csv::columns(crate::units::LengthUnit::M).join(",");
        let text = format!(
            "{head}\np,h1,h2,0.05,0.1,0.1,0.2,0.3,10,0.19,0.18,0.001,0.002\np,h1,h2,0.05,1,0.1,0.25,0.35,10,0.19,0.18,0.001,0.002\n"
        );
        let s = read_text(&text, None, None).unwrap();
        assert_eq!(s.label, "in.csv, pair p, RotD50");
        close(&s.curve(0.05).unwrap().psa_g, &[0.2, 0.25]);
        let s = read_text(&text, Some("p"), Some("rotd100")).unwrap();
        close(&s.curve(0.05).unwrap().psa_g, &[0.3, 0.35]);
        let e = read_text(&text, Some("q"), None).unwrap_err().to_string();
        assert!(
            e.contains("no pair 'q'; the file holds 1 pairs: 'p'"),
            "{e}"
        );
    }
}

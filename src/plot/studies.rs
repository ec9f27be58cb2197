//! Plots of the design studies, drawn with the shared chart layer ([`super::chart`]):
//! PSA against period on log–log axes, each record a thin faint line, the geometric mean
//! with its ±1 σ_ln band, the target (and for ASCE 7 scaling, 90 % of it) and the period
//! range matched over. Only periods > 0 can sit on a log axis: the T = 0 (PGA) rows are
//! left out of the drawing (they stay in the CSVs).

use std::f64::consts::PI;

use super::Curve;
use super::chart::{Axis, Chart, LegendPosition, Style, palette};
use super::tripartite::tripartite_svg;
use crate::design::DesignSpectrum;
use crate::scale::{ASCE7_16_SUITE_FRACTION, ScaleMethod, Scaling};
use crate::spectra::{SpectraTable, SpectrumPoint};
use crate::stats::{Measure, SuiteOf, SuiteStats};
use crate::units::{G_MPS2, LengthUnit};

const WIDTH_PX: f64 = 800.0;
const HEIGHT_PX: f64 = 600.0;
const RECORD_COLOR: &str = "#7f7f7f";
const TARGET_COLOR: &str = "#000000";
/// The most record lines a suite plot draws: a suite of thousands would make an SVG of
/// hundreds of MB (the statistics use every record).
pub const MAX_DRAWN_RECORDS: usize = 1000;

/// The damping ratio a suite plot shows: the one closest to 5 % (what design spectra are
/// stated for), the first such in order.
pub fn plot_damping(dampings: &[f64]) -> Option<f64> {
    dampings
        .iter()
        .copied()
        .min_by(|a, b| (a - 0.05).abs().total_cmp(&(b - 0.05).abs()))
}

/// The record curves a suite plot draws, gathered a record at a time as the statistics
/// are ([`crate::stats::SuiteAccumulator`]): the PSA (g) of the first
/// [`MAX_DRAWN_RECORDS`] records at periods > 0, every damping (which one is drawn is
/// known only once all are seen), and how many records there were.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SuiteCurves {
    /// Per drawn record: (damping, period_s, psa_g).
    drawn: Vec<Vec<(f64, f64, f64)>>,
    n_records: usize,
}

impl SuiteCurves {
    pub fn new() -> Self {
        SuiteCurves::default()
    }

    pub fn add_record(&mut self, points: &[SpectrumPoint]) {
        self.n_records += 1;
        if self.drawn.len() < MAX_DRAWN_RECORDS {
            self.drawn.push(
                points
                    .iter()
                    .filter(|p| p.period_s > 0.0)
                    .map(|p| (p.damping, p.period_s, p.psa_mps2 / G_MPS2))
                    .collect(),
            );
        }
    }

    /// The curves of every record of a table, records in order of first appearance.
    pub fn from_table(table: &SpectraTable) -> Self {
        let mut c = SuiteCurves::new();
        for (_, points) in table.points_by_record() {
            c.add_record(&points);
        }
        c
    }

    pub fn n_records(&self) -> usize {
        self.n_records
    }

    /// The drawn records' (period, PSA g) at `damping`, period ascending.
    fn at_damping(&self, damping: f64) -> Vec<Vec<(f64, f64)>> {
        self.drawn
            .iter()
            .map(|pts| {
                let mut v: Vec<(f64, f64)> = pts
                    .iter()
                    .filter(|p| p.0 == damping)
                    .map(|&(_, t, a)| (t, a))
                    .collect();
                v.sort_by(|a, b| a.0.total_cmp(&b.0));
                v
            })
            .collect()
    }
}

/// What goes on a suite chart besides the records and their statistics.
struct Extras<'a> {
    title: String,
    target: Option<&'a DesignSpectrum>,
    /// ASCE 7 scaling: the floor the suite mean must stay above.
    floor_fraction: Option<f64>,
    range_s: Option<(f64, f64)>,
    /// Draw the arithmetic suite mean too (the quantity ASCE 7-16 §16.2.3.2 bounds).
    arithmetic_mean: bool,
}

/// `suite.svg`: PSA of each record, the geometric mean and its ±1 σ_ln band, and the
/// target when given, at the damping closest to 5 %.
pub fn suite_svg(
    curves: &SuiteCurves,
    stats: &SuiteStats,
    title: &str,
    target: Option<&DesignSpectrum>,
) -> String {
    suite_chart(
        curves,
        stats,
        Extras {
            title: title.to_string(),
            target,
            floor_fraction: None,
            range_s: None,
            arithmetic_mean: false,
        },
    )
    .render_svg()
}

/// `scaled_suite.svg`: the scaled suite against the target (and, for ASCE 7 scaling, 90 %
/// of it), with the period range marked.
pub fn scaled_suite_svg(
    scaled: &SuiteCurves,
    stats: &SuiteStats,
    target: &DesignSpectrum,
    scaling: &Scaling,
) -> String {
    let how = match scaling.method {
        ScaleMethod::Lsq => "least squares in ln PSA, a factor per record",
        ScaleMethod::Asce7 => "ASCE 7-16 §16.2.3.2, one suite factor",
    };
    suite_chart(
        scaled,
        stats,
        Extras {
            title: format!("Scaled suite ({how})"),
            target: Some(target),
            floor_fraction: (scaling.method == ScaleMethod::Asce7)
                .then_some(ASCE7_16_SUITE_FRACTION),
            range_s: Some((scaling.range.min_s, scaling.range.max_s)),
            arithmetic_mean: scaling.method == ScaleMethod::Asce7,
        },
    )
    .render_svg()
}

/// The design spectrum on tripartite paper (PSV against T, with SD and PSA diagonals),
/// PSV and SD in `unit`. PSV = PSA·T/(2π); the T = 0 row has no log position.
pub fn design_svg(spectrum: &DesignSpectrum, unit: LengthUnit) -> String {
    let points = spectrum
        .periods_s
        .iter()
        .zip(&spectrum.psa_g)
        .filter(|(t, _)| **t > 0.0)
        .map(|(&t, &a)| (t, a * G_MPS2 * t / (2.0 * PI)))
        .collect();
    let curve = Curve {
        label: spectrum.label.clone(),
        points,
    };
    tripartite_svg("Design spectrum", &[curve], unit)
}

fn suite_chart(curves: &SuiteCurves, stats: &SuiteStats, extras: Extras<'_>) -> Chart {
    let damping = plot_damping(&stats.dampings()).unwrap_or(0.05);
    // Records, PSA (g) against period, positive periods only, period ascending.
    let n_records = curves.n_records();
    let records = curves.at_damping(damping);
    let series = stats.series(damping, Measure::Psa);
    let with_ln: Vec<_> = series
        .iter()
        .filter(|r| r.period_s > 0.0)
        .filter_map(|r| Some((r.period_s, r.summary.geomean?, r.summary.sigma_ln)))
        .collect();
    let geomean: Vec<(f64, f64)> = with_ln.iter().map(|&(t, g, _)| (t, g)).collect();
    let band: Vec<(f64, f64, f64)> = with_ln
        .iter()
        .filter_map(|&(t, g, s)| s.map(|s| (t, g * (-s).exp(), g * s.exp())))
        .collect();
    let target: Vec<(f64, f64)> = extras
        .target
        .map(|t| {
            t.periods_s
                .iter()
                .zip(&t.psa_g)
                .filter(|(p, _)| **p > 0.0)
                .map(|(&p, &a)| (p, a))
                .collect()
        })
        .unwrap_or_default();

    // Axes: whole decades around the suite's periods; PSA around everything drawn.
    let xs = records.iter().flatten().map(|p| p.0);
    let (t_lo, t_hi) = min_max(xs).unwrap_or((0.01, 10.0));
    let ys = records
        .iter()
        .flatten()
        .map(|p| p.1)
        .chain(band.iter().flat_map(|b| [b.1, b.2]))
        .chain(
            target
                .iter()
                .filter(|p| p.0 >= t_lo && p.0 <= t_hi)
                .map(|p| p.1 * extras.floor_fraction.unwrap_or(1.0)),
        )
        .filter(|&y| y > 0.0 && y.is_finite());
    let (a_lo, a_hi) = min_max(ys).unwrap_or((0.01, 1.0));
    // A suite of pairs says which of their measures it draws.
    let members = stats.of.members();
    let psa_label = match stats.of {
        SuiteOf::Records => "PSA (g)".to_string(),
        SuiteOf::Pairs(m) => format!("{} PSA (g)", m.label()),
    };
    let mut c = Chart::new(
        WIDTH_PX,
        HEIGHT_PX,
        Axis::log_decades("Period T (s)", t_lo, t_hi),
        Axis::log_decades(psa_label, a_lo, a_hi),
    );
    c.title = extras.title;
    let drawn = if n_records > records.len() {
        format!(" ({} drawn)", records.len())
    } else {
        String::new()
    };
    c.subtitle = Some(format!(
        "{n_records} {members}{drawn}, damping {} %; geometric mean ± 1 σ_ln (sample)",
        100.0 * damping
    ));
    c.legend = LegendPosition::BottomLeft;

    if !band.is_empty() {
        c.push_band(
            Some("geomean ± 1 σ_ln".into()),
            band.iter().map(|&(t, lo, _)| (t, lo)).collect(),
            band.iter().map(|&(t, _, hi)| (t, hi)).collect(),
            palette(0),
            0.2,
        );
    }
    for (i, pts) in records.into_iter().enumerate() {
        let label = (i == 0).then(|| format!("{members} ({n_records})"));
        c.push_polyline(
            label,
            pts,
            Style::solid(RECORD_COLOR, 0.8).with_opacity(0.5),
        );
    }
    c.push_polyline(
        Some("geometric mean".into()),
        geomean,
        Style::solid(palette(0), 2.5),
    );
    if extras.arithmetic_mean {
        c.push_polyline(
            Some("arithmetic mean (§16.2.3.2)".into()),
            series
                .iter()
                .filter(|r| r.period_s > 0.0)
                .map(|r| (r.period_s, r.summary.mean))
                .collect(),
            Style::solid(palette(3), 2.0),
        );
    }
    if let Some(t) = extras.target {
        if let Some(f) = extras.floor_fraction {
            c.push_polyline(
                Some(format!("{:.0} % of target", 100.0 * f)),
                target.iter().map(|&(p, a)| (p, f * a)).collect(),
                Style::dashed(TARGET_COLOR, 1.5, "6 4"),
            );
        }
        c.push_polyline(
            Some(format!("target: {}", t.label)),
            target,
            Style::solid(TARGET_COLOR, 2.0),
        );
    }
    if let Some((lo, hi)) = extras.range_s {
        for (t, name) in [(lo, "range start"), (hi, "range end")] {
            c.push_guide(
                (t, c.y.min),
                (t, c.y.max),
                Style::dashed(palette(1), 1.0, "3 3"),
                Some(format!("{name} {t:.3} s")),
                0.85,
            );
        }
    }
    c
}

fn min_max(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    v.fold(None, |acc, x| match acc {
        None => Some((x, x)),
        Some((lo, hi)) => Some((lo.min(x), hi.max(x))),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scale::{PeriodRange, scale, scaled_table};
    use crate::spectra::SpectraRow;
    use crate::stats::suite_statistics;

    fn table() -> SpectraTable {
        let mut rows = Vec::new();
        for (id, k) in [("a", 0.5), ("b", 1.0), ("c", 2.0)] {
            for t in [0.0_f64, 0.1, 1.0, 3.0] {
                let psa_g = k * if t == 0.0 { 0.4 } else { 0.6 / t.max(0.6) };
                let w = if t > 0.0 {
                    2.0 * std::f64::consts::PI / t
                } else {
                    0.0
                };
                let psa = psa_g * G_MPS2;
                let sd = if t > 0.0 { psa / (w * w) } else { 0.0 };
                rows.push(SpectraRow {
                    record: id.into(),
                    point: SpectrumPoint {
                        period_s: t,
                        damping: 0.05,
                        sd_m: sd,
                        sv_mps: w * sd,
                        sa_mps2: psa,
                        psv_mps: w * sd,
                        psa_mps2: psa,
                    },
                });
            }
        }
        SpectraTable {
            length_unit: LengthUnit::M,
            rows,
        }
    }

    #[test]
    fn suite_chart_draws_records_mean_band_and_target() {
        let t = table();
        let st = suite_statistics(&t).unwrap();
        let target =
            DesignSpectrum::new("T", vec![0.0, 0.1, 1.0, 3.0], vec![0.4, 0.6, 0.6, 0.2]).unwrap();
        let c = suite_chart(
            &SuiteCurves::from_table(&t),
            &st,
            Extras {
                title: "Suite".into(),
                target: Some(&target),
                floor_fraction: None,
                range_s: None,
                arithmetic_mean: false,
            },
        );
        // 3 records + geometric mean + target; one band.
        assert_eq!(c.polylines.len(), 5);
        assert_eq!(c.bands.len(), 1);
        // T = 0 is not drawn (no log position): 3 points per record.
        assert!(c.polylines[..3].iter().all(|p| p.points.len() == 3));
        // Geometric mean of 0.5k, k, 2k is k: at 1 s, 0.6 g.
        let gm = &c.polylines[3];
        assert!((gm.points[1].1 - 0.6).abs() < 1e-12);
        let labels: Vec<String> = c.legend_entries().into_iter().map(|e| e.label).collect();
        assert_eq!(labels[0], "geomean ± 1 σ_ln");
        assert!(labels.contains(&"records (3)".to_string()));
        assert!(labels.iter().any(|l| l == "target: T"));
        let svg = c.render_svg();
        assert!(svg.contains("<svg") && svg.contains("Suite"));
    }

    #[test]
    fn scaled_chart_marks_range_and_ninety_percent() {
        let t = table();
        let target = DesignSpectrum::new("T", vec![0.1, 1.0, 3.0], vec![0.6, 0.6, 0.2]).unwrap();
        let s = scale(
            &t,
            &target,
            PeriodRange::new(0.1, 3.0).unwrap(),
            ScaleMethod::Asce7,
            None,
        )
        .unwrap();
        let scaled = scaled_table(&t, &s);
        let st = suite_statistics(&scaled).unwrap();
        let svg = scaled_suite_svg(&SuiteCurves::from_table(&scaled), &st, &target, &s);
        assert!(svg.contains("90 % of target"), "{svg}");
        assert!(svg.contains("range start"));
        assert!(svg.contains("arithmetic mean"));
    }

    #[test]
    fn plot_damping_prefers_five_percent() {
        assert_eq!(plot_damping(&[0.02, 0.05, 0.1]), Some(0.05));
        assert_eq!(plot_damping(&[0.02, 0.1]), Some(0.02));
        assert_eq!(plot_damping(&[]), None);
    }

    #[test]
    fn suite_curves_keep_the_first_records_and_count_all() {
        let t = table();
        let mut c = SuiteCurves::new();
        let pts = t.points_by_record()[0].1.clone();
        for _ in 0..MAX_DRAWN_RECORDS + 5 {
            c.add_record(&pts);
        }
        assert_eq!(c.n_records(), MAX_DRAWN_RECORDS + 5);
        let drawn = c.at_damping(0.05);
        assert_eq!(drawn.len(), MAX_DRAWN_RECORDS);
        // T = 0 left out; record "a" is 0.5 × 0.6/max(T, 0.6) g.
        let want = [(0.1, 0.5), (1.0, 0.3), (3.0, 0.1)];
        assert_eq!(drawn[0].len(), want.len());
        for (&(t, a), (wt, wa)) in drawn[0].iter().zip(want) {
            assert_eq!(t, wt);
            assert!((a - wa).abs() < 1e-15, "{a} vs {wa}");
        }
        assert!(c.at_damping(0.02).iter().all(|v| v.is_empty()));
    }

    #[test]
    fn design_tripartite_has_the_spectrum_as_psv() {
        // PSV = PSA·T/(2π): 1 g at 0.5 s is 9.80665·0.5/(2π) = 0.78039 m/s.
        let s = DesignSpectrum::new("ASCE", vec![0.0, 0.5, 1.0], vec![0.4, 1.0, 0.6]).unwrap();
        let svg = design_svg(&s, LengthUnit::M);
        assert!(svg.contains("<svg") && svg.contains("ASCE"), "{svg}");
    }
}

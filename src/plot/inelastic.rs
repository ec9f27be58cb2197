//! What `quakespec inelastic` draws.
//!
//! - Per record ([`record_inelastic_svg`]): for each damping, two panels against period
//!   (log axis): the yield pseudo-acceleration Ay/g, one curve per target μ (the form of
//!   Chopra, *Dynamics of Structures*, 5th ed., Fig. 7.5.2: μ = 1 is the elastic
//!   spectrum), and the strength reduction factor Ry = 1/f̄y, one curve per μ. Where μ is
//!   not reached above the scan's floor the curve breaks.
//! - Per suite ([`inelastic_suite_svg`]): for each damping, the suite's median Ry
//!   (geometric mean over the records that reached μ), one solid curve per μ, beside the
//!   Newmark–Hall R–μ–T relation for the same μ, dashed in the same colour (Chopra §7.10,
//!   eq. 7.10.2), where the suite has a Tc for that damping.

use super::chart::{Axis, Chart, LegendPosition, Style, palette};
use super::{RecordLabel, damping_label};
use crate::design::r_mu_t::{newmark_hall_corners_s, newmark_hall_ry};
use crate::inelastic::Hysteresis;
use crate::inelastic::cpu::RecordSpectra;
use crate::inelastic::suite::InelasticSuite;
use crate::units::G_MPS2;

const PANEL_WIDTH_PX: f64 = 620.0;
const PANEL_HEIGHT_PX: f64 = 480.0;

/// Points of the Newmark–Hall curve between its corners (log-spaced over the axis).
const RELATION_SAMPLES: usize = 200;

const PERIOD_LABEL: &str = "Period Tn (s)";

/// "μ = 4", and "μ = 1 (elastic)".
pub fn ductility_label(mu: f64) -> String {
    if mu == 1.0 {
        "μ = 1 (elastic)".into()
    } else {
        format!("μ = {mu}")
    }
}

/// A panel of curves (label, points (period_s, value)) on a log period axis and a linear
/// value axis from 0; non-finite points break a curve.
fn panel(title: String, y_label: &str, t_range: (f64, f64), curves: Vec<Curve>) -> Chart {
    let y_max = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let mut chart = Chart::new(
        PANEL_WIDTH_PX,
        PANEL_HEIGHT_PX,
        Axis::log_decades(PERIOD_LABEL, t_range.0, t_range.1),
        Axis::linear_nice(y_label, 0.0, if y_max > 0.0 { y_max } else { 1.0 }),
    );
    chart.title = title;
    chart.legend = LegendPosition::Auto;
    for c in curves {
        chart.push_polyline(Some(c.label), c.points, c.style);
    }
    chart
}

struct Curve {
    label: String,
    points: Vec<(f64, f64)>,
    style: Style,
}

/// The smallest and largest period, s (1 s twice if there is none).
fn period_range(periods: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = periods
        .filter(|t| t.is_finite() && *t > 0.0)
        .fold((f64::MAX, 0.0_f64), |(lo, hi), t| (lo.min(t), hi.max(t)));
    if hi > 0.0 { (lo, hi) } else { (1.0, 1.0) }
}

fn first_appearances(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for x in values {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

/// The panels of one record's plot: for each damping (first appearance order), Ay/g then
/// Ry against period, a curve per target μ (NaN where μ is not reached).
pub fn record_inelastic_charts(
    label: &RecordLabel,
    spectra: &RecordSpectra,
    hysteresis: Hysteresis,
) -> Vec<Chart> {
    let oscs = &spectra.oscillators;
    let dampings = first_appearances(oscs.iter().map(|o| o.damping));
    let targets = first_appearances(
        oscs.iter()
            .flat_map(|o| o.ductility.iter().map(|p| p.target_ductility)),
    );
    let t_range = period_range(oscs.iter().map(|o| o.period_s));
    let mut charts = Vec::new();
    for &d in &dampings {
        let mut at_d: Vec<_> = oscs.iter().filter(|o| o.damping == d).collect();
        at_d.sort_by(|a, b| a.period_s.total_cmp(&b.period_s));
        let curves = |value: &dyn Fn(f64, f64) -> f64| -> Vec<Curve> {
            targets
                .iter()
                .enumerate()
                .map(|(k, &mu)| Curve {
                    label: ductility_label(mu),
                    points: at_d
                        .iter()
                        .map(|o| {
                            let v = o
                                .ductility
                                .iter()
                                .find(|p| p.target_ductility == mu)
                                .map_or(f64::NAN, |p| value(p.fy_norm, o.f0_mps2));
                            (o.period_s, v)
                        })
                        .collect(),
                    style: Style::solid(palette(k), 1.8),
                })
                .collect()
        };
        let what = format!("{hysteresis}, {}", damping_label(d));
        charts.push(panel(
            format!("{}: yield strength Ay/g", label.id),
            "Ay/g",
            t_range,
            curves(&|fy_norm, f0| fy_norm * f0 / G_MPS2),
        ));
        charts.push(panel(
            format!("{}: strength reduction Ry", label.id),
            "Ry = f0/fy",
            t_range,
            curves(&|fy_norm, _| 1.0 / fy_norm),
        ));
        let n = charts.len();
        charts[n - 2].subtitle = Some(match label.subtitle() {
            Some(s) => format!("{s}; {what}"),
            None => what.clone(),
        });
        charts[n - 1].subtitle = Some(what);
    }
    charts
}

/// [`record_inelastic_charts`] as one SVG, the panels side by side.
pub fn record_inelastic_svg(
    label: &RecordLabel,
    spectra: &RecordSpectra,
    hysteresis: Hysteresis,
) -> String {
    Chart::render_svg_row(&record_inelastic_charts(label, spectra, hysteresis))
}

/// Periods at which the R–μ–T relation is drawn over `[lo, hi]`: log-spaced, with its
/// corners inside the range added so the kinks are drawn exactly.
pub fn relation_periods_s(mu: f64, tc_s: f64, lo: f64, hi: f64) -> Vec<f64> {
    let mut t: Vec<f64> = (0..RELATION_SAMPLES)
        .map(|i| lo * (hi / lo).powf(i as f64 / (RELATION_SAMPLES - 1) as f64))
        .collect();
    t.extend(
        newmark_hall_corners_s(mu, tc_s)
            .into_iter()
            .filter(|&c| lo < c && c < hi),
    );
    t.sort_by(f64::total_cmp);
    t.dedup();
    t
}

/// The suite figure's panels: for each damping, the median Ry (geomean) per μ, solid,
/// and the Newmark–Hall relation per μ, dashed in the same colour, where the suite has a
/// Tc for that damping.
pub fn inelastic_suite_charts(suite: &InelasticSuite) -> Vec<Chart> {
    let t_range = period_range(suite.rows.iter().map(|r| r.period_s));
    suite
        .dampings()
        .into_iter()
        .map(|d| {
            let tc = suite.tc_s(d);
            let mut curves = Vec::new();
            for (k, mu) in suite.targets().into_iter().enumerate() {
                curves.push(Curve {
                    label: format!("{}, suite median", ductility_label(mu)),
                    points: suite
                        .series(d, mu)
                        .iter()
                        .map(|r| {
                            let median = r.r_y.and_then(|s| s.geomean).unwrap_or(f64::NAN);
                            (r.period_s, median)
                        })
                        .collect(),
                    style: Style::solid(palette(k), 2.0),
                });
                if let Some(tc) = tc {
                    curves.push(Curve {
                        label: format!("{}, Newmark–Hall", ductility_label(mu)),
                        points: relation_periods_s(mu, tc, t_range.0, t_range.1)
                            .into_iter()
                            .map(|t| (t, newmark_hall_ry(mu, t, tc)))
                            .collect(),
                        style: Style::dashed(palette(k), 1.4, "6 4"),
                    });
                }
            }
            let mut chart = panel(
                format!(
                    "Median Ry of {} records, {}",
                    suite.records,
                    damping_label(d)
                ),
                "Ry = f0/fy (geometric mean)",
                t_range,
                curves,
            );
            chart.subtitle = Some(match tc {
                Some(tc) => format!(
                    "{}; dashed: Newmark–Hall R–μ–T (Chopra eq. 7.10.2), Tc = {tc:.3} s",
                    suite.hysteresis
                ),
                None => format!("{}; no Tc for Newmark–Hall", suite.hysteresis),
            });
            chart
        })
        .collect()
}

/// [`inelastic_suite_charts`] as one SVG, the panels side by side.
pub fn inelastic_suite_svg(suite: &InelasticSuite) -> String {
    Chart::render_svg_row(&inelastic_suite_charts(suite))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inelastic::spectrum::{DuctilityPoint, OscillatorSpectra};
    use crate::inelastic::suite::inelastic_suite;

    fn osc(period_s: f64, damping: f64, fy: &[(f64, f64)]) -> OscillatorSpectra {
        let f0 = 2.0 * G_MPS2;
        OscillatorSpectra {
            period_s,
            damping,
            u0_m: 1.0,
            f0_mps2: f0,
            ductility: fy
                .iter()
                .map(|&(mu, fy_norm)| DuctilityPoint {
                    target_ductility: mu,
                    fy_norm,
                    fy_mps2: fy_norm * f0,
                    uy_m: fy_norm,
                    um_m: mu * fy_norm,
                    ductility: mu,
                    multiple_solutions: false,
                    ill_conditioned: false,
                })
                .collect(),
            strength: Vec::new(),
            system_steps: 0,
        }
    }

    fn spectra() -> RecordSpectra {
        RecordSpectra {
            record_id: "r1".into(),
            oscillators: vec![
                osc(0.5, 0.05, &[(1.0, 1.0), (4.0, 0.25)]),
                osc(0.5, 0.02, &[(1.0, 1.0), (4.0, 0.2)]),
                osc(1.0, 0.05, &[(1.0, 1.0), (4.0, f64::NAN)]),
                osc(1.0, 0.02, &[(1.0, 1.0), (4.0, 0.125)]),
                osc(2.0, 0.05, &[(1.0, 1.0), (4.0, 0.5)]),
                osc(2.0, 0.02, &[(1.0, 1.0), (4.0, 0.5)]),
            ],
        }
    }

    #[test]
    fn a_curve_per_mu_per_panel_broken_where_mu_is_not_reached() {
        let label = RecordLabel {
            id: "r1".into(),
            ..Default::default()
        };
        let charts = record_inelastic_charts(&label, &spectra(), Hysteresis::Epp);
        // Two dampings × (Ay, Ry).
        assert_eq!(charts.len(), 4);
        for c in &charts {
            assert_eq!(c.polylines.len(), 2, "{}: a curve per μ", c.title);
            assert_eq!(c.x.scale, crate::plot::chart::Scale::Log);
        }
        // 5 %, Ay/g = f̄y·f0/g = 2 f̄y, periods ascending; Ry = 1/f̄y.
        let ay4 = &charts[0].polylines[1].points;
        assert_eq!(ay4[0], (0.5, 0.5));
        assert!(ay4[1].1.is_nan());
        assert_eq!(ay4[2], (2.0, 1.0));
        assert_eq!(charts[1].polylines[1].points[0], (0.5, 4.0));
        assert_eq!(charts[1].polylines[0].points[2], (2.0, 1.0));
        // The NaN breaks the μ = 4 curve in two runs; each lone point is a run.
        assert_eq!(charts[0].polyline_px(1).len(), 2);
        assert_eq!(charts[2].polyline_px(1).len(), 1);
        assert_eq!(charts[3].polylines[1].points[1], (1.0, 8.0));
        assert!(charts[2].subtitle.as_deref().unwrap().contains("ξ = 2%"));
        let svg = record_inelastic_svg(&label, &spectra(), Hysteresis::Epp);
        assert!(svg.contains("μ = 1 (elastic)") && svg.contains("Ay/g"));
        crate::plot::png::parse_svg(&svg).unwrap();
    }

    #[test]
    fn suite_median_beside_the_relation() {
        let mut suite = inelastic_suite(Hysteresis::Epp, &[spectra()]);
        suite.newmark_hall_tc_s = vec![(0.05, 0.6)];
        let charts = inelastic_suite_charts(&suite);
        assert_eq!(charts.len(), 2);
        // 5 %: median and relation per μ; 2 %: no Tc, medians only.
        assert_eq!(charts[0].polylines.len(), 4);
        assert_eq!(charts[1].polylines.len(), 2);
        let nh4 = &charts[0].polylines[3];
        assert_eq!(nh4.style.dash.as_deref(), Some("6 4"));
        for &(t, r) in &nh4.points {
            assert_eq!(r, newmark_hall_ry(4.0, t, 0.6), "T = {t}");
        }
        // The corners inside 0.5..2 s are sampled: Tc = 0.6 (Tc' = 0.397 is below).
        assert!(nh4.points.iter().any(|p| p.0 == 0.6));
        // One record: its median is its own Ry (exp ln, to rounding).
        let median4 = &charts[0].polylines[2].points;
        assert_eq!(median4[0].0, 0.5);
        assert!((median4[0].1 - 4.0).abs() < 1e-14, "{:?}", median4[0]);
        assert!(median4[1].1.is_nan());
        crate::plot::png::parse_svg(&inelastic_suite_svg(&suite)).unwrap();
    }

    #[test]
    fn relation_periods_cover_the_range_and_corners() {
        let t = relation_periods_s(4.0, 0.66, 0.02, 5.0);
        assert_eq!(t[0], 0.02);
        assert!((t.last().unwrap() - 5.0).abs() < 1e-12);
        for c in newmark_hall_corners_s(4.0, 0.66) {
            assert!(t.contains(&c), "corner {c} missing");
        }
        assert!(t.windows(2).all(|w| w[0] < w[1]));
    }
}

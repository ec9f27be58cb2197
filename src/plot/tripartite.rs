//! Tripartite (four-way logarithmic) spectrum paper: PSV against period on log–log axes,
//! crossed by diagonals of constant SD and of constant PSA, so one curve reads as all
//! three spectra (Chopra, *Dynamics of Structures*, §6.6).
//!
//! With ω = 2π/T, PSV = ω·SD = 2π·SD/T and PSV = PSA/ω = PSA·T/(2π). So on log–log axes
//! with *period* to the right, a line of constant SD has slope −1 (log PSV = log 2πSD −
//! log T) and a line of constant PSA slope +1. (Against *frequency* the signs swap, which
//! is how the slopes are often quoted; the issue quotes them that way too. The tests check
//! both readings.)

use super::Curve;
use super::chart::{
    Axis, Chart, GUIDE_FONT_SCALE, Guide, LegendPosition, Style, Tick, decade, decade_span,
    fmt_decade, label_width_px,
};
use crate::units::{G_MPS2, LengthUnit};
use std::f64::consts::PI;

/// Which family a diagonal belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiagonalKind {
    /// Constant spectral displacement SD (PSV = 2π·SD/T).
    Sd,
    /// Constant pseudo-acceleration PSA (PSV = PSA·T/(2π)).
    Psa,
}

/// One labelled diagonal of the paper, clipped to the plotting area.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagonal {
    pub kind: DiagonalKind,
    /// The constant the line stands for, in the unit of its label: SD in the plot's length
    /// unit, PSA in g.
    pub value: f64,
    pub label: String,
    /// Clipped endpoints (period_s, PSV in length-unit/s), `from` at the shorter period.
    pub from: (f64, f64),
    pub to: (f64, f64),
}

/// A tripartite plot: the chart plus the geometry tests and callers may want to query.
#[derive(Debug, Clone, PartialEq)]
pub struct Tripartite {
    pub chart: Chart,
    /// Length unit of PSV (per second) and SD on this paper.
    pub unit: LengthUnit,
    pub sd_lines: Vec<Diagonal>,
    pub psa_lines: Vec<Diagonal>,
}

/// Largest plotting area side, px; the decade size follows from the decade counts so
/// decades are square and the diagonals run at 45°.
const MAX_PLOT_W_PX: f64 = 660.0;
const MAX_PLOT_H_PX: f64 = 580.0;

/// PSV shown below this fraction of the largest is cut off: at T = 0.01 s PSV is tiny
/// (≈ PGA·T/2π), and showing five empty decades for it squeezes the part that matters.
const MIN_PSV_FRACTION: f64 = 1e-4;

/// Stroke colours of the two diagonal families (muted, so the curves stand out; the
/// label takes the line's colour, so the families are told apart by colour and label).
const SD_COLOR: &str = "#2b6f8a";
const PSA_COLOR: &str = "#9a5426";

/// Space between a diagonal's label and the frame, px.
const LABEL_END_GAP_PX: f64 = 10.0;

/// PSV (length unit/s) on the SD line of `sd` (length unit) at `period_s`.
pub fn psv_on_sd_line(sd: f64, period_s: f64) -> f64 {
    2.0 * PI * sd / period_s
}

/// PSV (length unit/s) on the PSA line of `psa_g` at `period_s`.
pub fn psv_on_psa_line(psa_g: f64, period_s: f64, unit: LengthUnit) -> f64 {
    unit.from_m(psa_g * G_MPS2 * period_s / (2.0 * PI))
}

impl Tripartite {
    /// Draw `curves` (points are (period_s, psv_mps), SI) on tripartite paper in `unit`.
    /// Points at T ≤ 0 or PSV ≤ 0 cannot be shown on log axes and break the curve.
    pub fn new(title: &str, curves: &[Curve], unit: LengthUnit) -> Self {
        let converted: Vec<Vec<(f64, f64)>> = curves
            .iter()
            .map(|c| {
                c.points
                    .iter()
                    .map(|&(t, psv_mps)| (t, unit.from_m(psv_mps)))
                    .collect()
            })
            .collect();
        let drawable = converted
            .iter()
            .flatten()
            .filter(|(t, v)| t.is_finite() && *t > 0.0 && v.is_finite() && *v > 0.0);
        let (mut t_lo, mut t_hi, mut v_lo, mut v_hi) = (f64::MAX, 0.0_f64, f64::MAX, 0.0_f64);
        for &(t, v) in drawable {
            t_lo = t_lo.min(t);
            t_hi = t_hi.max(t);
            v_lo = v_lo.min(v);
            v_hi = v_hi.max(v);
        }
        if t_hi == 0.0 {
            // Nothing drawable: blank paper over the usual range (0.01-10 s, 1 mm/s-10 m/s).
            (t_lo, t_hi, v_lo, v_hi) = (0.01, 10.0, unit.from_m(1e-3), unit.from_m(10.0));
        }
        let v_lo = v_lo.max(v_hi * MIN_PSV_FRACTION);
        let (tx0, tx1) = decade_span(t_lo, t_hi);
        let (vy0, vy1) = decade_span(v_lo, v_hi);
        let decade_px = (MAX_PLOT_W_PX / f64::from(tx1 - tx0))
            .min(MAX_PLOT_H_PX / f64::from(vy1 - vy0))
            .min(220.0);
        let suffix = unit.suffix();
        let mut chart = Chart::with_plot_size(
            decade_px * f64::from(tx1 - tx0),
            decade_px * f64::from(vy1 - vy0),
            Axis::log("Period T (s)", decade(tx0), decade(tx1)),
            Axis::log(
                format!("Pseudo-velocity PSV ({suffix}/s)"),
                decade(vy0),
                decade(vy1),
            ),
        );
        chart.title = title.to_string();
        chart.legend = LegendPosition::Auto;
        chart.top_axis = Some(frequency_axis(tx0, tx1));

        let (t_min, t_max) = (chart.x.min, chart.x.max);
        let (v_min, v_max) = (chart.y.min, chart.y.max);
        // The decades of SD and PSA whose lines can cross the area: SD = PSV·T/2π is
        // smallest at the bottom-left corner and largest at the top-right; PSA ∝ PSV/T
        // smallest at the bottom-right and largest at the top-left.
        let sd_at = |t: f64, v: f64| v * t / (2.0 * PI);
        let psa_g_at = |t: f64, v: f64| 2.0 * PI * unit.to_m(v) / (t * G_MPS2);
        let sd_exps = exps(sd_at(t_min, v_min), sd_at(t_max, v_max));
        let psa_exps = exps(psa_g_at(t_max, v_min), psa_g_at(t_min, v_max));

        let families = [
            (DiagonalKind::Sd, sd_exps, SD_COLOR),
            (DiagonalKind::Psa, psa_exps, PSA_COLOR),
        ];
        let mut sd_lines = Vec::new();
        let mut psa_lines = Vec::new();
        for (kind, exponents, color) in families {
            for k in exponents {
                let value = decade(k);
                let (label, psv_at): (String, Box<dyn Fn(f64) -> f64>) = match kind {
                    DiagonalKind::Sd => (
                        format!("{} {suffix}", fmt_decade(k)),
                        Box::new(move |t| psv_on_sd_line(value, t)),
                    ),
                    DiagonalKind::Psa => (
                        format!("{} g", fmt_decade(k)),
                        Box::new(move |t| psv_on_psa_line(value, t, unit)),
                    ),
                };
                let Some((from, to)) =
                    chart.clip_segment((t_min, psv_at(t_min)), (t_max, psv_at(t_max)))
                else {
                    continue;
                };
                // A line that only cuts a corner has no room for its label; an unlabelled
                // diagonal cannot be read, so it is left out altogether.
                let (Some(a), Some(b)) = (chart.to_px(from), chart.to_px(to)) else {
                    continue;
                };
                let length_px = (b.0 - a.0).hypot(b.1 - a.1);
                let label_px = label_width_px(&label, chart.font_px * GUIDE_FONT_SCALE);
                if length_px < label_px + 2.0 * LABEL_END_GAP_PX {
                    continue;
                }
                // SD labels near the short-period (upper-left) end, PSA labels near the
                // long-period (upper-right) end: the top corners are where a spectrum
                // never is (its rising branch follows a PSA line below the upper-left,
                // its falling branch an SD line below the upper-right).
                let from_end_px = label_px / 2.0 + LABEL_END_GAP_PX;
                let label_at = match kind {
                    DiagonalKind::Sd => from_end_px / length_px,
                    DiagonalKind::Psa => 1.0 - from_end_px / length_px,
                };
                chart.guides.push(Guide {
                    from,
                    to,
                    style: Style::solid(color, 0.7).with_opacity(0.75),
                    label: Some(label.clone()),
                    label_at,
                });
                let d = Diagonal {
                    kind,
                    value,
                    label,
                    from,
                    to,
                };
                match kind {
                    DiagonalKind::Sd => sd_lines.push(d),
                    DiagonalKind::Psa => psa_lines.push(d),
                }
            }
        }

        for (i, (c, pts)) in curves.iter().zip(converted).enumerate() {
            chart.push_polyline(
                Some(c.label.clone()),
                pts,
                Style::solid(super::chart::palette(i), 1.8),
            );
        }
        Tripartite {
            chart,
            unit,
            sd_lines,
            psa_lines,
        }
    }

    pub fn render_svg(&self) -> String {
        self.chart.render_svg()
    }
}

/// Tripartite paper with `curves` ((period_s, psv_mps) points) as an SVG document: the
/// entry point for anything else that wants four-way paper (a design spectrum).
pub fn tripartite_svg(title: &str, curves: &[Curve], unit: LengthUnit) -> String {
    Tripartite::new(title, curves, unit).render_svg()
}

/// Decade exponents whose values lie within [lo, hi] (both positive).
fn exps(lo: f64, hi: f64) -> std::ops::RangeInclusive<i32> {
    let lo_exp = (lo.log10() - 1e-9).floor() as i32;
    let hi_exp = (hi.log10() + 1e-9).ceil() as i32;
    lo_exp..=hi_exp
}

/// Frequency f = 1/T along the top: a labelled tick at each frequency decade, minor
/// ticks at 2…9 × 10^k Hz, all placed on the period axis at T = 1/f.
fn frequency_axis(t_exp_lo: i32, t_exp_hi: i32) -> super::chart::TopAxis {
    let mut ticks = Vec::new();
    // Periods 10^a…10^b are frequencies 10^-b…10^-a.
    for k in -t_exp_hi..=-t_exp_lo {
        let f_hz = decade(k);
        ticks.push(Tick {
            value: 1.0 / f_hz,
            label: Some(fmt_decade(k)),
            major: true,
        });
        if k < -t_exp_lo {
            for m in 2..=9 {
                ticks.push(Tick {
                    value: 1.0 / (m as f64 * f_hz),
                    label: None,
                    major: false,
                });
            }
        }
    }
    super::chart::TopAxis {
        label: "Frequency (Hz)".into(),
        ticks,
    }
}

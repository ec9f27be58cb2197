//! Spectra against period on ordinary axes: PSA in g (what codes and GMPEs speak) or SD
//! in the length unit, log–log or linear.

use super::chart::{Axis, Chart, LegendPosition, Style, palette};
use super::{Axes, Curve};
use crate::units::{G_MPS2, LengthUnit};

/// The quantity a period plot shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Pseudo-spectral acceleration, plotted in g (curve values in m/s²).
    Psa,
    /// Spectral displacement, plotted in the length unit (curve values in m).
    Sd,
}

impl Quantity {
    /// Convert an SI curve value (m/s² or m) to the plotted unit.
    pub fn display(self, value_si: f64, unit: LengthUnit) -> f64 {
        match self {
            Quantity::Psa => value_si / G_MPS2,
            Quantity::Sd => unit.from_m(value_si),
        }
    }

    pub fn axis_label(self, unit: LengthUnit) -> String {
        match self {
            Quantity::Psa => "Pseudo-acceleration PSA (g)".into(),
            Quantity::Sd => format!("Spectral displacement SD ({})", unit.suffix()),
        }
    }
}

/// Smallest value shown on a log value axis, as a fraction of the largest (as on the
/// tripartite paper: a tiny SD at 0.01 s would otherwise eat the whole axis).
const MIN_LOG_FRACTION: f64 = 1e-4;

/// A chart of `curves` (points (period_s, value in SI: m/s² for PSA, m for SD)) against
/// period. On log axes the T = 0 (PGA) point cannot be shown and is left out; on linear
/// axes it is drawn at T = 0.
pub fn period_chart(
    title: &str,
    curves: &[Curve],
    quantity: Quantity,
    axes: Axes,
    unit: LengthUnit,
) -> Chart {
    let converted: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|c| {
            c.points
                .iter()
                .map(|&(t, v)| (t, quantity.display(v, unit)))
                .collect()
        })
        .collect();
    let log = axes == Axes::Log;
    let drawable =
        |&&(t, v): &&(f64, f64)| t.is_finite() && v.is_finite() && (!log || (t > 0.0 && v > 0.0));
    let pts = || converted.iter().flatten().filter(drawable);
    let t_max = pts().map(|p| p.0).fold(0.0_f64, f64::max);
    let v_max = pts().map(|p| p.1).fold(0.0_f64, f64::max);
    let t_label = "Period T (s)";
    let v_label = quantity.axis_label(unit);
    let (x, y) = if log {
        let t_min = pts().map(|p| p.0).fold(f64::MAX, f64::min);
        let v_min = pts()
            .map(|p| p.1)
            .fold(f64::MAX, f64::min)
            .max(v_max * MIN_LOG_FRACTION);
        if t_max > 0.0 && v_max > 0.0 {
            (
                Axis::log_decades(t_label, t_min, t_max),
                Axis::log_decades(v_label, v_min, v_max),
            )
        } else {
            (
                Axis::log(t_label, 0.01, 10.0),
                Axis::log(v_label, 0.001, 1.0),
            )
        }
    } else {
        (
            Axis::linear_nice(t_label, 0.0, if t_max > 0.0 { t_max } else { 4.0 }),
            Axis::linear_nice(v_label, 0.0, if v_max > 0.0 { v_max } else { 1.0 }),
        )
    };
    let mut chart = Chart::new(820.0, 600.0, x, y);
    chart.title = title.to_string();
    chart.legend = LegendPosition::Auto;
    for (i, (c, pts)) in curves.iter().zip(converted).enumerate() {
        chart.push_polyline(Some(c.label.clone()), pts, Style::solid(palette(i), 1.8));
    }
    chart
}

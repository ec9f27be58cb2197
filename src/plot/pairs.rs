//! The plots of a horizontal pair, as `compute` draws them per pair: PSA against period
//! with both as-recorded components, RotD50 and RotD100 (`plots/<pair-stem>.rotd.<ext>`),
//! and RotD50 on tripartite paper (`plots/<pair-stem>.rotd-tripartite.<ext>`).
//!
//! A curve per damping ratio of the pair's rows (in order of first appearance). The four
//! kinds of curve keep one colour each (H1, H2, RotD50, RotD100); a second or third
//! damping is told by its dash pattern and its legend label, so RotD100 ≥ RotD50 reads
//! the same at every damping. Components are drawn thinner: they are what the measures
//! are made of.

use super::chart::{Chart, palette};
use super::psa::{Quantity, period_chart};
use super::tripartite::Tripartite;
use super::{Curve, Image, PlotError, PlotFormat, PlotOptions, damping_label};
use crate::response::coefficients::omega;
use crate::spectra::SpectrumPoint;
use crate::spectra::rotd::RotdRow;

/// What a pair's plot titles say about it.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct PairLabel {
    pub pair: String,
    /// Record ids of the components (h1: the one angles are measured from).
    pub h1: String,
    pub h2: String,
    pub event: Option<String>,
    pub station: Option<String>,
}

impl PairLabel {
    /// "H1 <id> · H2 <id>", then event and station where known.
    pub fn subtitle(&self) -> String {
        let mut parts = vec![format!("H1 {}", self.h1), format!("H2 {}", self.h2)];
        parts.extend(
            [&self.event, &self.station]
                .into_iter()
                .flatten()
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty()),
        );
        parts.join(" · ")
    }
}

/// A pair's two plots, rendered.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PairPlots {
    /// PSA against period: H1, H2, RotD50, RotD100.
    pub rotd: Image,
    /// RotD50 on tripartite paper.
    pub tripartite: Image,
}

/// Dash patterns of the second, third, ... damping (the first is solid).
const DAMPING_DASHES: [&str; 3] = ["7 4", "2 3", "9 3 2 3"];

/// The dampings of `rows`, in order of first appearance.
fn dampings(rows: &[RotdRow]) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for r in rows {
        if !v.contains(&r.damping) {
            v.push(r.damping);
        }
    }
    v
}

/// (period_s, value) of the rows at `damping`, period ascending.
fn series<T>(rows: &[T], at: impl Fn(&T) -> Option<(f64, f64)>) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = rows.iter().filter_map(at).collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// The PSA-against-period curves (values in m/s², as [`period_chart`] takes them): per
/// damping H1, H2, RotD50, RotD100, in that order. Component points at dampings the
/// pair's rows do not have are not drawn.
pub fn rotd_curves(
    label: &PairLabel,
    rows: &[RotdRow],
    h1: &[SpectrumPoint],
    h2: &[SpectrumPoint],
) -> Vec<Curve> {
    let ds = dampings(rows);
    let suffix = |d: f64| {
        if ds.len() > 1 {
            format!(", {}", damping_label(d))
        } else {
            String::new()
        }
    };
    let (id1, id2) = (&label.h1, &label.h2);
    let mut out = Vec::with_capacity(4 * ds.len());
    for &d in &ds {
        let comp = |pts: &[SpectrumPoint]| {
            series(pts, |p| {
                (p.damping == d).then_some((p.period_s, p.psa_mps2))
            })
        };
        let rotd = |f: fn(&RotdRow) -> f64| {
            series(rows, |r| (r.damping == d).then_some((r.period_s, f(r))))
        };
        out.push(Curve {
            label: format!("H1 {id1}{}", suffix(d)),
            points: comp(h1),
        });
        out.push(Curve {
            label: format!("H2 {id2}{}", suffix(d)),
            points: comp(h2),
        });
        out.push(Curve {
            label: format!("RotD50{}", suffix(d)),
            points: rotd(|r| r.rotd50_psa_mps2),
        });
        out.push(Curve {
            label: format!("RotD100{}", suffix(d)),
            points: rotd(|r| r.rotd100_psa_mps2),
        });
    }
    out
}

/// RotD50 as PSV = ω·SD (m/s) per damping, for tripartite paper; T = 0 has no PSV.
pub fn rotd50_psv_curves(rows: &[RotdRow]) -> Vec<Curve> {
    dampings(rows)
        .into_iter()
        .map(|d| Curve {
            label: format!("RotD50, {}", damping_label(d)),
            points: series(rows, |r| {
                (r.damping == d && r.period_s > 0.0)
                    .then(|| (r.period_s, omega(r.period_s) * r.rotd50_sd_m))
            }),
        })
        .collect()
}

/// The two charts of a pair: PSA against period (axes as `opts.axes`) and RotD50 on
/// tripartite paper (PSV and SD in `opts.length_unit`). `rows` are the pair's rotd.csv
/// rows (SI: the measures' rows, or [`crate::output::rotd_csv::RotdTable::rows_by_pair`]'s),
/// `h1` and `h2` its components' spectra (SI, as spectra.csv's rows).
pub fn pair_charts(
    label: &PairLabel,
    rows: &[RotdRow],
    h1: &[SpectrumPoint],
    h2: &[SpectrumPoint],
    opts: &PlotOptions,
) -> (Chart, Tripartite) {
    let curves = rotd_curves(label, rows, h1, h2);
    let mut chart = period_chart(
        &label.pair,
        &curves,
        Quantity::Psa,
        opts.axes,
        opts.length_unit,
    );
    chart.subtitle = Some(label.subtitle());
    for (i, line) in chart.polylines.iter_mut().enumerate() {
        let (kind, damping) = (i % 4, i / 4);
        line.style.color = palette(kind).to_string();
        line.style.width_px = if kind < 2 { 1.2 } else { 2.2 };
        line.style.dash = damping
            .checked_sub(1)
            .map(|k| DAMPING_DASHES[k % DAMPING_DASHES.len()].to_string());
    }
    let mut tri = Tripartite::new(&label.pair, &rotd50_psv_curves(rows), opts.length_unit);
    tri.chart.subtitle = Some(format!("RotD50 · {}", label.subtitle()));
    (chart, tri)
}

/// Render a pair's two plots in the formats `opts.format` asks for (`None` for `--plots
/// none`); `output::pair_plot_files::PairPlotFiles` writes them.
pub fn pair_plots(
    label: &PairLabel,
    rows: &[RotdRow],
    h1: &[SpectrumPoint],
    h2: &[SpectrumPoint],
    opts: &PlotOptions,
) -> Result<Option<PairPlots>, PlotError> {
    if opts.format == PlotFormat::None {
        return Ok(None);
    }
    let (rotd, tri) = pair_charts(label, rows, h1, h2, opts);
    Ok(Some(PairPlots {
        rotd: Image::render(rotd.render_svg(), opts.format)?,
        tripartite: Image::render(tri.render_svg(), opts.format)?,
    }))
}

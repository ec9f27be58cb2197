//! Plots: tripartite (four-way log) spectrum paper, PSA/SD against period, the suite and
//! scaling plots, and their PNG rasterization. [`chart`] is the generic SVG layer every
//! plot is drawn with. Plots are rendered here (SVG text, PNG bytes) and written by
//! `output` (`output::RecordPlotFiles`, `output::SvgFile`, `output::PngFile`).
//!
//! - [`record_plots`]: what `quakespec compute` draws per record.
//! - [`overlay_chart`]: what `quakespec plot` draws from a spectra.csv.
//! - [`studies`]: the suite, scaled-suite and design-spectrum plots.
//! - [`pairs::pair_plots`]: what `quakespec compute` draws per horizontal pair.
//! - [`tripartite::tripartite_svg`]: four-way paper for arbitrary curves (design spectra).
//! - [`modes::mode_shapes_svg`]: what `quakespec modal` draws.
//! - [`rsa::rsa_profile_svg`]: what `quakespec rsa` draws.
//! - [`rha::rha_suite_svg`]: what `quakespec rha --suite` draws.
//! - [`inelastic::record_inelastic_svg`], [`inelastic::inelastic_suite_svg`]: what
//!   `quakespec inelastic` draws per record and per suite.

pub mod chart;
pub mod inelastic;
pub mod modes;
pub mod pairs;
pub mod png;
pub mod psa;
pub mod rha;
pub mod rsa;
pub mod studies;
pub mod tripartite;

use std::fmt;
use std::str::FromStr;

use crate::record::Record;
use crate::spectra::{SpectrumPoint, dampings_in_order};
use crate::units::LengthUnit;

pub use chart::Chart;
pub use psa::Quantity;
pub use studies::{SuiteCurves, design_svg, scaled_suite_svg, suite_svg};
pub use tripartite::{Tripartite, tripartite_svg};

/// A plot could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The SVG could not be parsed or rasterized (a bug, or an image too large).
    #[error("rendering a plot: {0}")]
    Render(String),
}

/// Which image files to write (`--plots`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlotFormat {
    #[default]
    Svg,
    Png,
    Both,
    None,
}

impl PlotFormat {
    pub fn svg(self) -> bool {
        matches!(self, PlotFormat::Svg | PlotFormat::Both)
    }

    pub fn png(self) -> bool {
        matches!(self, PlotFormat::Png | PlotFormat::Both)
    }
}

impl FromStr for PlotFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "svg" => Ok(PlotFormat::Svg),
            "png" => Ok(PlotFormat::Png),
            "both" => Ok(PlotFormat::Both),
            "none" => Ok(PlotFormat::None),
            other => Err(format!(
                "unknown plot format '{other}': use svg, png, both or none"
            )),
        }
    }
}

impl fmt::Display for PlotFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PlotFormat::Svg => "svg",
            PlotFormat::Png => "png",
            PlotFormat::Both => "both",
            PlotFormat::None => "none",
        })
    }
}

/// Axes of the PSA/SD-against-period plots (`--axes`). Tripartite paper is always log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Axes {
    #[default]
    Log,
    Linear,
}

impl FromStr for Axes {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "log" => Ok(Axes::Log),
            "linear" | "lin" => Ok(Axes::Linear),
            other => Err(format!("unknown axes '{other}': use log or linear")),
        }
    }
}

impl fmt::Display for Axes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Axes::Log => "log",
            Axes::Linear => "linear",
        })
    }
}

/// What a plot shows (`quakespec plot --kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlotKind {
    /// PSV on four-way log paper.
    #[default]
    Tripartite,
    /// PSA (g) against period.
    Psa,
    /// SD (length unit) against period.
    Sd,
}

impl PlotKind {
    pub fn name(self) -> &'static str {
        match self {
            PlotKind::Tripartite => "tripartite",
            PlotKind::Psa => "psa",
            PlotKind::Sd => "sd",
        }
    }

    /// The SI value of `p` this kind plots: PSV m/s, PSA m/s², SD m.
    pub fn value_si(self, p: &SpectrumPoint) -> f64 {
        match self {
            PlotKind::Tripartite => p.psv_mps,
            PlotKind::Psa => p.psa_mps2,
            PlotKind::Sd => p.sd_m,
        }
    }
}

impl FromStr for PlotKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "tripartite" | "psv" => Ok(PlotKind::Tripartite),
            "psa" => Ok(PlotKind::Psa),
            "sd" => Ok(PlotKind::Sd),
            other => Err(format!(
                "unknown plot kind '{other}': use tripartite, psa or sd"
            )),
        }
    }
}

impl fmt::Display for PlotKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How `compute` draws each record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlotOptions {
    pub format: PlotFormat,
    /// Axes of `plots/<stem>.spectra.svg`.
    pub axes: Axes,
    /// Unit of SD and PSV on the plots and in `plots/<stem>.tripartite.csv` (`--length-unit`).
    pub length_unit: LengthUnit,
}

/// What a record's plot titles say about it.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RecordLabel {
    pub id: String,
    pub event: Option<String>,
    pub station: Option<String>,
    pub component: Option<String>,
}

impl RecordLabel {
    /// "event · station · component", whichever are known; `None` if none is.
    pub fn subtitle(&self) -> Option<String> {
        let parts: Vec<&str> = [&self.event, &self.station, &self.component]
            .into_iter()
            .flatten()
            .map(|s| s.trim())
            .filter(|s| !s.is_empty())
            .collect();
        (!parts.is_empty()).then(|| parts.join(" · "))
    }
}

impl From<&Record> for RecordLabel {
    fn from(r: &Record) -> Self {
        RecordLabel {
            id: r.id.clone(),
            event: r.meta.event.clone(),
            station: r.meta.station.clone(),
            component: r.component.clone(),
        }
    }
}

/// One curve to plot: a legend label and (period_s, value) points, the value in SI units
/// of what the plot shows (PSV in m/s on tripartite paper, PSA in m/s², SD in m).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// "5%", "2%", "0.5%": a damping ratio as engineers say it.
pub fn damping_label(damping: f64) -> String {
    let pct = (damping * 100.0 * 1e6).round() / 1e6;
    format!("ξ = {pct}%")
}

/// One curve per damping ratio (in order of first appearance), sorted by period, of the
/// quantity `kind` plots. Labels are the damping ("ξ = 5%"), prefixed by `prefix` and a
/// comma when given (an overlay of records). Both the per-record plots and
/// `quakespec plot` build their curves here, so they draw the same coordinates.
pub fn curves(points: &[SpectrumPoint], kind: PlotKind, prefix: Option<&str>) -> Vec<Curve> {
    dampings_in_order(points)
        .into_iter()
        .map(|d| {
            let mut pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.damping == d)
                .map(|p| (p.period_s, kind.value_si(p)))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = match prefix {
                Some(id) => format!("{id}, {}", damping_label(d)),
                None => damping_label(d),
            };
            Curve { label, points: pts }
        })
        .collect()
}

/// A chart of `kind` for already-built curves (tripartite ignores `axes`: it is log–log
/// by definition).
pub fn kind_chart(
    title: &str,
    curves: &[Curve],
    kind: PlotKind,
    axes: Axes,
    unit: LengthUnit,
) -> Chart {
    match kind {
        PlotKind::Tripartite => Tripartite::new(title, curves, unit).chart,
        PlotKind::Psa => psa::period_chart(title, curves, Quantity::Psa, axes, unit),
        PlotKind::Sd => psa::period_chart(title, curves, Quantity::Sd, axes, unit),
    }
}

/// Several records' spectra on one chart, a curve per record and damping, legend "id,
/// ξ = 5%": `quakespec plot`.
pub fn overlay_chart(
    title: &str,
    records: &[(&str, &[SpectrumPoint])],
    kind: PlotKind,
    axes: Axes,
    unit: LengthUnit,
) -> Chart {
    let all: Vec<Curve> = records
        .iter()
        .flat_map(|(id, pts)| curves(pts, kind, Some(id)))
        .collect();
    kind_chart(title, &all, kind, axes, unit)
}

/// An image as `--plots` asks for it: the SVG document, its PNG rendering, or both.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Image {
    pub svg: Option<String>,
    pub png: Option<Vec<u8>>,
}

impl Image {
    /// `svg` in the formats `format` asks for (PNG rasterized here, with the embedded font).
    pub fn render(svg: String, format: PlotFormat) -> Result<Image, PlotError> {
        let png = if format.png() {
            Some(png::svg_to_png(&svg, png::DEFAULT_SCALE)?)
        } else {
            None
        };
        Ok(Image {
            svg: format.svg().then_some(svg),
            png,
        })
    }
}

/// A record's two plots, rendered.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecordPlots {
    /// PSV on tripartite paper, a curve per damping.
    pub tripartite: Image,
    /// PSA against period, a curve per damping.
    pub spectra: Image,
}

/// The two charts `compute` draws per record (tripartite, and PSA against period), titled
/// with the record's id and, below it, what is known of event, station and component.
pub fn record_charts(
    label: &RecordLabel,
    points: &[SpectrumPoint],
    opts: &PlotOptions,
) -> (Tripartite, Chart) {
    let subtitle = label.subtitle();
    let mut tri = Tripartite::new(
        &label.id,
        &curves(points, PlotKind::Tripartite, None),
        opts.length_unit,
    );
    tri.chart.subtitle = subtitle.clone();
    let mut spectra = psa::period_chart(
        &label.id,
        &curves(points, PlotKind::Psa, None),
        Quantity::Psa,
        opts.axes,
        opts.length_unit,
    );
    spectra.subtitle = subtitle;
    (tri, spectra)
}

/// Render a record's two plots in the formats `opts.format` asks for (`None` for
/// `--plots none`); `output::RecordPlotFiles` writes them with their coordinates.
pub fn record_plots(
    label: &RecordLabel,
    points: &[SpectrumPoint],
    opts: &PlotOptions,
) -> Result<Option<RecordPlots>, PlotError> {
    if opts.format == PlotFormat::None {
        return Ok(None);
    }
    let (tri, spectra) = record_charts(label, points, opts);
    Ok(Some(RecordPlots {
        tripartite: Image::render(tri.render_svg(), opts.format)?,
        spectra: Image::render(spectra.render_svg(), opts.format)?,
    }))
}

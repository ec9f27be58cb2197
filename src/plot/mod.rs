//! Plots: tripartite (four-way log) spectrum paper, PSA/SD against period, and their PNG
//! rasterization. [`chart`] is the generic SVG layer every plot is drawn with.
//!
//! - [`write_record_plots`]: what `quakespec compute` writes per record.
//! - [`overlay_chart`]: what `quakespec plot` draws from a spectra.csv.
//! - [`tripartite::tripartite_svg`]: four-way paper for arbitrary curves (design spectra).

pub mod chart;
pub mod png;
pub mod psa;
pub mod tripartite;

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::output::{OutputError, atomic, fmt_f64};
use crate::record::Record;
use crate::spectra::SpectrumPoint;
use crate::units::{G_MPS2, LengthUnit};

pub use chart::Chart;
pub use psa::Quantity;
pub use tripartite::{Tripartite, tripartite_svg};

/// A plot could not be made or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error(transparent)]
    Output(#[from] OutputError),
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
    /// Axes of `<id>.spectra.svg`.
    pub axes: Axes,
    /// Unit of SD and PSV on the plots and in `<id>.tripartite.csv` (`--length-unit`).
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
    let mut dampings: Vec<f64> = Vec::new();
    for p in points {
        if !dampings.contains(&p.damping) {
            dampings.push(p.damping);
        }
    }
    dampings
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

/// `<id>.tripartite.csv`: the coordinates of the tripartite curves, so the plot can be
/// redrawn elsewhere. Rows in the curves' order (damping, then period); T = 0 (PGA) is
/// left out as it is from the plot (no frequency, no place on a log axis).
pub fn tripartite_csv(points: &[SpectrumPoint], unit: LengthUnit) -> String {
    let l = unit.suffix();
    let mut s = format!("period_s,frequency_hz,damping,psv_{l}ps,sd_{l},psa_g\n");
    let mut rows: Vec<&SpectrumPoint> = points.iter().filter(|p| p.period_s > 0.0).collect();
    let mut dampings: Vec<f64> = Vec::new();
    for p in points {
        if !dampings.contains(&p.damping) {
            dampings.push(p.damping);
        }
    }
    rows.sort_by(|a, b| {
        let da = dampings.iter().position(|&d| d == a.damping);
        let db = dampings.iter().position(|&d| d == b.damping);
        da.cmp(&db).then(a.period_s.total_cmp(&b.period_s))
    });
    for p in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            fmt_f64(p.period_s),
            fmt_f64(1.0 / p.period_s),
            fmt_f64(p.damping),
            fmt_f64(unit.from_m(p.psv_mps)),
            fmt_f64(unit.from_m(p.sd_m)),
            fmt_f64(p.psa_mps2 / G_MPS2)
        ));
    }
    s
}

/// A record id made safe as a file-name stem (ids come from file names, but a channel
/// suffix or a user's `--out` should never turn one into a path).
pub fn file_stem(id: &str) -> String {
    let s: String = id
        .chars()
        .map(|c| {
            if c == '/' || c == '\\' || c == '\0' {
                '_'
            } else {
                c
            }
        })
        .collect();
    if s.is_empty() || s == "." || s == ".." {
        format!("record{s}")
    } else {
        s
    }
}

/// Write `svg` to `path_svg` and/or its PNG to the same path with a `.png` extension, as
/// `format` says, atomically; returns the paths written.
pub fn write_svg_png(
    path_svg: &Path,
    svg: &str,
    format: PlotFormat,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    if format.svg() {
        atomic::write(path_svg, svg.as_bytes())?;
        written.push(path_svg.to_path_buf());
    }
    if format.png() {
        let path_png = path_svg.with_extension("png");
        let bytes = png::svg_to_png(svg, png::DEFAULT_SCALE)?;
        atomic::write(&path_png, &bytes)?;
        written.push(path_png);
    }
    Ok(written)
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

/// Writes `<id>.tripartite.svg`, `<id>.spectra.svg`, `<id>.tripartite.csv` (+ `.png`
/// variants for Png/Both; Png alone writes the PNGs instead of the SVGs); nothing for
/// None. Returns the paths written. Every file is written whole or not at all.
pub fn write_record_plots(
    out_dir: &Path,
    label: &RecordLabel,
    points: &[SpectrumPoint],
    opts: &PlotOptions,
) -> Result<Vec<PathBuf>, PlotError> {
    if opts.format == PlotFormat::None {
        return Ok(Vec::new());
    }
    let stem = file_stem(&label.id);
    let (tri, spectra) = record_charts(label, points, opts);
    let mut written = write_svg_png(
        &out_dir.join(format!("{stem}.tripartite.svg")),
        &tri.render_svg(),
        opts.format,
    )?;
    written.extend(write_svg_png(
        &out_dir.join(format!("{stem}.spectra.svg")),
        &spectra.render_svg(),
        opts.format,
    )?);
    let csv_path = out_dir.join(format!("{stem}.tripartite.csv"));
    atomic::write(
        &csv_path,
        tripartite_csv(points, opts.length_unit).as_bytes(),
    )?;
    written.push(csv_path);
    Ok(written)
}

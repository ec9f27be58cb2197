//! A small, generic SVG chart layer: one rectangular plotting area with a log or linear
//! axis each way, decade gridlines with labels, polylines, filled bands, straight "guide"
//! lines with their own labels (the tripartite diagonals, a design spectrum's corner
//! periods), a legend and a title. Everything outside the plotting area is clipped by an
//! SVG `clipPath`, so a curve that leaves the axes never scribbles over the labels.
//!
//! The chart is a plain data model ([`Chart`]) that tests can query — the axis mapping
//! ([`Chart::to_px`]), the pixel runs of each polyline ([`Chart::polyline_px`]), the
//! clipped guides — and that [`Chart::render_svg`] turns into a self-contained SVG
//! document. Data coordinates are whatever the caller's axes are in (period in s, PSA in
//! g, ...); the chart never converts units, it only maps.
//!
//! ```
//! use quakespec::plot::chart::{Axis, Chart, Style, palette};
//! let mut c = Chart::new(
//!     720.0,
//!     540.0,
//!     Axis::log_decades("Period T (s)", 0.01, 10.0),
//!     Axis::linear_nice("PSA (g)", 0.0, 1.2),
//! );
//! c.title = "Suite".into();
//! c.push_polyline(Some("mean".into()), vec![(0.1, 0.5), (1.0, 0.3)], Style::solid(palette(0), 2.0));
//! let svg = c.render_svg();
//! assert!(svg.starts_with("<?xml"));
//! ```

use std::fmt::Write as _;

/// The font family every text element names. The PNG rasterizer ([`super::png`]) loads
/// an embedded copy of this font, so text renders on a machine with no system fonts;
/// SVG viewers fall back to the generic families listed after it.
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// Colours for successive curves (the Tableau 10 palette: distinguishable, colour-blind
/// tolerable, prints acceptably in grey).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// The `i`-th palette colour, cycling.
pub fn palette(i: usize) -> &'static str {
    PALETTE[i % PALETTE.len()]
}

/// How an axis maps values to positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Position proportional to log10(value); only positive values can be drawn.
    Log,
    /// Position proportional to value.
    Linear,
}

/// One axis: a label (with its unit, e.g. "Period T (s)"), a scale and the data range
/// shown, `min` at the left/bottom and `max` at the right/top.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
    pub min: f64,
    pub max: f64,
}

/// A tick (and its gridline) at `value`, in the axis's data units. Major ticks carry a
/// label and a darker gridline; minor ticks (2…9 × 10^k on a log axis) neither.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    pub value: f64,
    pub label: Option<String>,
    pub major: bool,
}

impl Axis {
    /// A log axis from `min` to `max` exactly (both must be positive).
    pub fn log(label: impl Into<String>, min: f64, max: f64) -> Self {
        Axis {
            label: label.into(),
            scale: Scale::Log,
            min,
            max,
        }
    }

    /// A linear axis from `min` to `max` exactly.
    pub fn linear(label: impl Into<String>, min: f64, max: f64) -> Self {
        Axis {
            label: label.into(),
            scale: Scale::Linear,
            min,
            max,
        }
    }

    /// A log axis widened to whole decades around the positive data range `[lo, hi]`, so
    /// that both ends carry a labelled gridline (and spanning at least one decade).
    pub fn log_decades(label: impl Into<String>, lo: f64, hi: f64) -> Self {
        let (lo_exp, hi_exp) = decade_span(lo, hi);
        Axis::log(label, decade(lo_exp), decade(hi_exp))
    }

    /// A linear axis from `lo` to `hi`, both rounded outwards to a multiple of a round
    /// tick step (1, 2 or 5 × 10^k).
    pub fn linear_nice(label: impl Into<String>, lo: f64, hi: f64) -> Self {
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
        let step = nice_step((hi - lo) / 6.0);
        Axis::linear(
            label,
            step_multiple((lo / step + 1e-9).floor() as i64, step),
            step_multiple((hi / step - 1e-9).ceil() as i64, step),
        )
    }

    /// Whether `v` can be drawn on this axis at all (finite; positive on a log axis).
    /// It may still lie outside `[min, max]`: that is clipping's business.
    pub fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (self.scale == Scale::Linear || v > 0.0)
    }

    /// Position of `v` along the axis: 0 at `min`, 1 at `max`, outside [0, 1] beyond the
    /// range; NaN when the axis cannot show `v` (see [`Axis::accepts`]).
    pub fn fraction(&self, v: f64) -> f64 {
        if !self.accepts(v) {
            return f64::NAN;
        }
        match self.scale {
            Scale::Linear => (v - self.min) / (self.max - self.min),
            Scale::Log => (v.log10() - self.min.log10()) / (self.max.log10() - self.min.log10()),
        }
    }

    /// The value at position `fraction` (the inverse of [`Axis::fraction`]).
    pub fn value_at(&self, fraction: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.min + fraction * (self.max - self.min),
            Scale::Log => {
                10f64.powf(self.min.log10() + fraction * (self.max.log10() - self.min.log10()))
            }
        }
    }

    /// Ticks within the range. Log: a labelled major tick at every decade 10^k, minor
    /// ticks at 2…9 × 10^k (left out when the axis spans more than 6 decades: they would
    /// merge into a grey smear). Linear: labelled ticks at a round step.
    pub fn ticks(&self) -> Vec<Tick> {
        let inside = |v: f64| {
            let f = self.fraction(v);
            (-1e-9..=1.0 + 1e-9).contains(&f)
        };
        let mut ticks = Vec::new();
        match self.scale {
            Scale::Log => {
                let (lo_exp, hi_exp) = decade_span(self.min, self.max);
                let minor = hi_exp - lo_exp <= 6;
                for k in lo_exp..=hi_exp {
                    let major = decade(k);
                    if inside(major) {
                        ticks.push(Tick {
                            value: major,
                            label: Some(fmt_decade(k)),
                            major: true,
                        });
                    }
                    if minor {
                        for m in 2..=9 {
                            let v = m as f64 * major;
                            if inside(v) {
                                ticks.push(Tick {
                                    value: v,
                                    label: None,
                                    major: false,
                                });
                            }
                        }
                    }
                }
            }
            Scale::Linear => {
                let step = nice_step((self.max - self.min) / 6.0);
                let first = (self.min / step - 1e-9).ceil() as i64;
                let last = (self.max / step + 1e-9).floor() as i64;
                for i in first..=last {
                    let v = step_multiple(i, step);
                    ticks.push(Tick {
                        value: v,
                        label: Some(fmt_step_value(v, step)),
                        major: true,
                    });
                }
            }
        }
        ticks
    }
}

/// 10^k, exactly as the decimal literal would parse (powi accumulates rounding for k < 0,
/// and a gridline at 0.0010000000000000002 would print as such).
pub fn decade(k: i32) -> f64 {
    format!("1e{k}").parse().unwrap_or(f64::NAN)
}

/// The decade exponents `[floor(log10 lo), ceil(log10 hi)]`, at least one decade apart;
/// values within a part in 10^9 of a decade count as that decade (rounding noise).
pub fn decade_span(lo: f64, hi: f64) -> (i32, i32) {
    let lo = if lo.is_finite() && lo > 0.0 { lo } else { 1.0 };
    let hi = if hi.is_finite() && hi > lo {
        hi
    } else {
        lo * 10.0
    };
    let lo_exp = (lo.log10() + 1e-9).floor() as i32;
    let hi_exp = ((hi.log10() - 1e-9).ceil() as i32).max(lo_exp + 1);
    (lo_exp, hi_exp)
}

/// "0.001", "0.1", "1", "100", and "1e-5" / "1e7" beyond that: decade labels the way they
/// are written on spectrum paper.
pub fn fmt_decade(k: i32) -> String {
    match k {
        0..=6 => format!("1{}", "0".repeat(k as usize)),
        -4..=-1 => format!("0.{}1", "0".repeat((-k - 1) as usize)),
        _ => format!("1e{k}"),
    }
}

/// A round tick step (1, 2 or 5 × 10^k) near `raw`.
pub fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let k = raw.log10().floor() as i32;
    let base = decade(k);
    let m = raw / base;
    // Nearest in log terms (the geometric midpoints 1.41, 3.16, 7.07): closer to `raw`
    // than always rounding up, so a range gets 5-9 ticks rather than 3-4.
    let nice = if m < 1.5 {
        1.0
    } else if m < 3.2 {
        2.0
    } else if m < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * base
}

/// `i` × `step` as the decimal it stands for (7 × 0.2 is 1.4000000000000001 in binary;
/// an axis ending there would print and compare badly).
fn step_multiple(i: i64, step: f64) -> f64 {
    let decimals = (-(step.log10().floor())).max(0.0) as usize;
    format!("{:.decimals$}", i as f64 * step)
        .parse()
        .unwrap_or(i as f64 * step)
}

/// A linear tick value printed with as many decimals as its step needs (0.25 → "0.25",
/// not "0.25000000000000006").
fn fmt_step_value(v: f64, step: f64) -> String {
    let decimals = (-(step.log10().floor())).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_string()
    } else {
        s
    }
}

/// A pixel rectangle, SVG convention (y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub x_px: f64,
    pub y_px: f64,
    pub width_px: f64,
    pub height_px: f64,
}

/// Stroke style of a line.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Any SVG colour ("#1f77b4", "black").
    pub color: String,
    pub width_px: f64,
    /// SVG `stroke-dasharray` ("6 4"), or solid.
    pub dash: Option<String>,
    /// 0 (invisible) … 1 (opaque).
    pub opacity: f64,
}

impl Style {
    pub fn solid(color: &str, width_px: f64) -> Self {
        Style {
            color: color.to_string(),
            width_px,
            dash: None,
            opacity: 1.0,
        }
    }

    pub fn dashed(color: &str, width_px: f64, dash: &str) -> Self {
        Style {
            dash: Some(dash.to_string()),
            ..Style::solid(color, width_px)
        }
    }

    /// The same style at another opacity (thin, faint lines for the records of a suite).
    pub fn with_opacity(mut self, opacity: f64) -> Self {
        self.opacity = opacity;
        self
    }
}

/// A curve through `points` (data coordinates, in order). Points the axes cannot show
/// (non-finite, or ≤ 0 on a log axis — a PGA row at T = 0) break the line there rather
/// than being joined across.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    /// Legend text; `None` keeps it out of the legend (one thin line per suite record).
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

/// A filled area between two curves (a ±1σ band): `upper` left to right, then `lower`
/// back. Points the axes cannot show are dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    pub label: Option<String>,
    pub lower: Vec<(f64, f64)>,
    pub upper: Vec<(f64, f64)>,
    pub fill: String,
    pub opacity: f64,
}

/// A straight segment in data coordinates with an optional label written along it — a
/// reference line rather than data: the diagonals of tripartite paper, a corner period.
/// Not in the legend. Straight in *pixel* space, so on log axes a power law.
#[derive(Debug, Clone, PartialEq)]
pub struct Guide {
    pub from: (f64, f64),
    pub to: (f64, f64),
    pub style: Style,
    pub label: Option<String>,
    /// Where along the segment (0 = `from`, 1 = `to`) the label's centre sits.
    pub label_at: f64,
}

/// Ticks along the top edge for a second quantity that is a function of x (frequency
/// 1/T over period T). Tick values are in *x-axis* data units: the tick for 10 Hz on a
/// period axis has value 0.1.
#[derive(Debug, Clone, PartialEq)]
pub struct TopAxis {
    pub label: String,
    pub ticks: Vec<Tick>,
}

/// Which corner of the plotting area the legend box sits in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendPosition {
    TopLeft,
    TopRight,
    BottomLeft,
    BottomRight,
    /// The corner where the box covers the least of the polylines (checked along every
    /// segment), top corners first on a tie.
    Auto,
    /// No legend drawn.
    Hidden,
}

/// Space around the plotting area, pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    pub left_px: f64,
    pub right_px: f64,
    pub top_px: f64,
    pub bottom_px: f64,
}

impl Default for Margins {
    /// Room for tick labels and an axis label left and below, a title (two lines) and a
    /// top axis above.
    fn default() -> Self {
        Margins {
            left_px: 80.0,
            right_px: 28.0,
            top_px: 92.0,
            bottom_px: 60.0,
        }
    }
}

/// Legends longer than this are cut with a "… N more" line (an overlay of a whole suite
/// would otherwise push the legend off the chart).
pub const MAX_LEGEND_ENTRIES: usize = 16;

/// One chart. Fields are public: build it, adjust anything, render.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    pub width_px: f64,
    pub height_px: f64,
    /// The plotting area; the axes' ranges map onto its edges.
    pub plot: Rect,
    pub x: Axis,
    pub y: Axis,
    pub title: String,
    pub subtitle: Option<String>,
    pub top_axis: Option<TopAxis>,
    pub bands: Vec<Band>,
    pub guides: Vec<Guide>,
    pub polylines: Vec<Polyline>,
    pub legend: LegendPosition,
    /// Font size of tick labels, guide labels and the legend, px (axis labels are 1.15×,
    /// the title 1.4×).
    pub font_px: f64,
}

/// Guide labels are this fraction of the chart's font size.
pub const GUIDE_FONT_SCALE: f64 = 0.9;

/// Estimated width of `text` at `font_px`: there are no text metrics without a font
/// engine, and 0.6 em per character is a safe upper estimate for DejaVu Sans.
pub fn label_width_px(text: &str, font_px: f64) -> f64 {
    text.chars().count() as f64 * font_px * 0.6
}

/// Font size used unless a chart sets its own.
pub const DEFAULT_FONT_PX: f64 = 12.0;

impl Chart {
    /// A chart of `width_px` × `height_px` with the default [`Margins`].
    pub fn new(width_px: f64, height_px: f64, x: Axis, y: Axis) -> Self {
        let m = Margins::default();
        Chart {
            width_px,
            height_px,
            plot: Rect {
                x_px: m.left_px,
                y_px: m.top_px,
                width_px: (width_px - m.left_px - m.right_px).max(1.0),
                height_px: (height_px - m.top_px - m.bottom_px).max(1.0),
            },
            x,
            y,
            title: String::new(),
            subtitle: None,
            top_axis: None,
            bands: Vec::new(),
            guides: Vec::new(),
            polylines: Vec::new(),
            legend: LegendPosition::TopRight,
            font_px: DEFAULT_FONT_PX,
        }
    }

    /// A chart whose plotting area is exactly `plot_width_px` × `plot_height_px`, the
    /// overall size following from the default margins (tripartite paper wants square
    /// decades, so it sizes the area, not the picture).
    pub fn with_plot_size(plot_width_px: f64, plot_height_px: f64, x: Axis, y: Axis) -> Self {
        let m = Margins::default();
        Chart::new(
            plot_width_px + m.left_px + m.right_px,
            plot_height_px + m.top_px + m.bottom_px,
            x,
            y,
        )
    }

    /// Pixel x of data x (may lie outside the plotting area; NaN if not drawable).
    pub fn x_px(&self, x: f64) -> f64 {
        self.plot.x_px + self.x.fraction(x) * self.plot.width_px
    }

    /// Pixel y of data y (SVG y grows downwards: `max` is at the top edge).
    pub fn y_px(&self, y: f64) -> f64 {
        self.plot.y_px + (1.0 - self.y.fraction(y)) * self.plot.height_px
    }

    /// The axis mapping: data point → pixel point, `None` when an axis cannot show it.
    pub fn to_px(&self, (x, y): (f64, f64)) -> Option<(f64, f64)> {
        (self.x.accepts(x) && self.y.accepts(y)).then(|| (self.x_px(x), self.y_px(y)))
    }

    /// The inverse mapping, pixel → data.
    pub fn from_px(&self, (px, py): (f64, f64)) -> (f64, f64) {
        (
            self.x.value_at((px - self.plot.x_px) / self.plot.width_px),
            self.y
                .value_at(1.0 - (py - self.plot.y_px) / self.plot.height_px),
        )
    }

    /// Clip the segment `a`–`b` (data coordinates; straight in pixel space) to the axis
    /// ranges. Returns the part inside, in data coordinates, or `None` when the segment
    /// misses the plotting area (or only touches it at a point).
    pub fn clip_segment(&self, a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
        let (ax, ay) = (self.x.fraction(a.0), self.y.fraction(a.1));
        let (bx, by) = (self.x.fraction(b.0), self.y.fraction(b.1));
        if ![ax, ay, bx, by].iter().all(|v| v.is_finite()) {
            return None;
        }
        // Liang–Barsky on the unit square of axis fractions.
        let (dx, dy) = (bx - ax, by - ay);
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for (p, q) in [(-dx, ax), (dx, 1.0 - ax), (-dy, ay), (dy, 1.0 - ay)] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if t1 - t0 <= 1e-9 {
            return None;
        }
        let at = |t: f64| (self.x.value_at(ax + t * dx), self.y.value_at(ay + t * dy));
        Some((at(t0), at(t1)))
    }

    pub fn push_polyline(&mut self, label: Option<String>, points: Vec<(f64, f64)>, style: Style) {
        self.polylines.push(Polyline {
            label,
            points,
            style,
        });
    }

    pub fn push_band(
        &mut self,
        label: Option<String>,
        lower: Vec<(f64, f64)>,
        upper: Vec<(f64, f64)>,
        fill: &str,
        opacity: f64,
    ) {
        self.bands.push(Band {
            label,
            lower,
            upper,
            fill: fill.to_string(),
            opacity,
        });
    }

    /// Add a guide clipped to the plotting area; returns the clipped segment (data
    /// coordinates), or `None` (and adds nothing) when it misses the area.
    pub fn push_guide(
        &mut self,
        from: (f64, f64),
        to: (f64, f64),
        style: Style,
        label: Option<String>,
        label_at: f64,
    ) -> Option<((f64, f64), (f64, f64))> {
        let (a, b) = self.clip_segment(from, to)?;
        self.guides.push(Guide {
            from: a,
            to: b,
            style,
            label,
            label_at,
        });
        Some((a, b))
    }

    /// Pixel coordinates of polyline `index`, split into runs at points the axes cannot
    /// show. What the SVG draws, before clipping.
    pub fn polyline_px(&self, index: usize) -> Vec<Vec<(f64, f64)>> {
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for &p in &self.polylines[index].points {
            match self.to_px(p) {
                Some(q) => runs.last_mut().expect("never empty").push(q),
                None => {
                    if !runs.last().expect("never empty").is_empty() {
                        runs.push(Vec::new());
                    }
                }
            }
        }
        runs.retain(|r| !r.is_empty());
        runs
    }

    /// Legend entries in drawing order: labelled bands, then labelled polylines.
    pub fn legend_entries(&self) -> Vec<LegendEntry> {
        let bands = self.bands.iter().filter_map(|b| {
            b.label.as_ref().map(|l| LegendEntry {
                label: l.clone(),
                swatch: Swatch::Fill(b.fill.clone(), b.opacity),
            })
        });
        let lines = self.polylines.iter().filter_map(|p| {
            p.label.as_ref().map(|l| LegendEntry {
                label: l.clone(),
                swatch: Swatch::Line(p.style.clone()),
            })
        });
        bands.chain(lines).collect()
    }

    /// The whole chart as a standalone SVG document.
    pub fn render_svg(&self) -> String {
        self.render_svg_in(None)
    }

    /// The SVG document, or (`panel`: its index and left edge, px) an `<svg>` element
    /// placed inside another one, its clip path named apart from the other panels'.
    fn render_svg_in(&self, panel: Option<(usize, f64)>) -> String {
        let mut s = String::with_capacity(64 * 1024);
        let (w, h) = (self.width_px, self.height_px);
        let p = self.plot;
        let f = self.font_px;
        let clip = match panel {
            None => "qs-plot-area".to_string(),
            Some((k, _)) => format!("qs-plot-area-{k}"),
        };
        match panel {
            None => {
                let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
                let _ = writeln!(
                    s,
                    r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" font-family="{FONT_FAMILY}, Verdana, Arial, Helvetica, sans-serif" font-size="{}">"#,
                    n(w),
                    n(h),
                    n(w),
                    n(h),
                    n(f)
                );
            }
            Some((_, x)) => {
                let _ = writeln!(
                    s,
                    r#"<svg x="{}" y="0" width="{}" height="{}" viewBox="0 0 {} {}" font-size="{}">"#,
                    n(x),
                    n(w),
                    n(h),
                    n(w),
                    n(h),
                    n(f)
                );
            }
        }
        let _ = writeln!(
            s,
            r#"<defs><clipPath id="{clip}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>"#,
            n(p.x_px),
            n(p.y_px),
            n(p.width_px),
            n(p.height_px)
        );
        let _ = writeln!(
            s,
            r#"<rect x="0" y="0" width="{}" height="{}" fill="white"/>"#,
            n(w),
            n(h)
        );

        // Gridlines first, minor under major, all clipped.
        let _ = writeln!(s, r#"<g clip-path="url(#{clip})" fill="none">"#);
        let x_ticks = self.x.ticks();
        let y_ticks = self.y.ticks();
        for major in [false, true] {
            let (color, width) = if major {
                ("#b8b8b8", 0.8)
            } else {
                ("#e6e6e6", 0.6)
            };
            for t in x_ticks.iter().filter(|t| t.major == major) {
                let x = self.x_px(t.value);
                let _ = writeln!(
                    s,
                    r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{color}" stroke-width="{width}"/>"#,
                    n(x),
                    n(p.y_px),
                    n(x),
                    n(p.y_px + p.height_px)
                );
            }
            for t in y_ticks.iter().filter(|t| t.major == major) {
                let y = self.y_px(t.value);
                let _ = writeln!(
                    s,
                    r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{color}" stroke-width="{width}"/>"#,
                    n(p.x_px),
                    n(y),
                    n(p.x_px + p.width_px),
                    n(y)
                );
            }
        }

        for b in &self.bands {
            let pts: Vec<(f64, f64)> = b
                .upper
                .iter()
                .chain(b.lower.iter().rev())
                .filter_map(|&q| self.to_px(q))
                .collect();
            if pts.len() >= 3 {
                let _ = writeln!(
                    s,
                    r#"<polygon points="{}" fill="{}" fill-opacity="{}" stroke="none"/>"#,
                    points_attr(&pts),
                    esc(&b.fill),
                    n(b.opacity)
                );
            }
        }

        for g in &self.guides {
            let (Some(a), Some(b)) = (self.to_px(g.from), self.to_px(g.to)) else {
                continue;
            };
            // A labelled guide is drawn in two pieces with a gap for its label (a halo
            // alone leaves the line showing through the spaces between words).
            let length_px = (b.0 - a.0).hypot(b.1 - a.1);
            let pieces = match &g.label {
                Some(l) if length_px > 0.0 => {
                    let half_gap =
                        (label_width_px(l, f * GUIDE_FONT_SCALE) / 2.0 + 3.0) / length_px;
                    let t = g.label_at.clamp(0.0, 1.0);
                    vec![
                        (0.0, (t - half_gap).max(0.0)),
                        ((t + half_gap).min(1.0), 1.0),
                    ]
                }
                _ => vec![(0.0, 1.0)],
            };
            for (t0, t1) in pieces.into_iter().filter(|(t0, t1)| t1 > t0) {
                let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                let (p0, p1) = (at(t0), at(t1));
                let _ = writeln!(
                    s,
                    r#"<line x1="{}" y1="{}" x2="{}" y2="{}"{}/>"#,
                    n(p0.0),
                    n(p0.1),
                    n(p1.0),
                    n(p1.1),
                    stroke_attrs(&g.style)
                );
            }
        }

        for (i, pl) in self.polylines.iter().enumerate() {
            for run in self.polyline_px(i) {
                let _ = writeln!(
                    s,
                    r#"<polyline points="{}" stroke-linejoin="round" stroke-linecap="round"{}/>"#,
                    points_attr(&run),
                    stroke_attrs(&pl.style)
                );
            }
        }
        s.push_str("</g>\n");

        // Guide labels after the curves, on a white halo, so they stay readable where a
        // curve crosses them; inside the plotting area by construction (on the clipped
        // segment), so they need no clipping.
        for g in &self.guides {
            let (Some(label), Some(a), Some(b)) = (&g.label, self.to_px(g.from), self.to_px(g.to))
            else {
                continue;
            };
            let t = g.label_at.clamp(0.0, 1.0);
            let (cx, cy) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            let mut angle_deg = (b.1 - a.1).atan2(b.0 - a.0).to_degrees();
            // Keep text upright whichever way the segment was given.
            if angle_deg > 90.0 {
                angle_deg -= 180.0;
            } else if angle_deg < -90.0 {
                angle_deg += 180.0;
            }
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" dy="0.35em" text-anchor="middle" transform="rotate({} {} {})" fill="{}" stroke="white" stroke-width="5" stroke-linejoin="round" paint-order="stroke" font-size="{}">{}</text>"#,
                n(cx),
                n(cy),
                n(angle_deg),
                n(cx),
                n(cy),
                esc(&g.style.color),
                n(f * GUIDE_FONT_SCALE),
                esc(label)
            );
        }

        // Frame, ticks and labels.
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black" stroke-width="1"/>"#,
            n(p.x_px),
            n(p.y_px),
            n(p.width_px),
            n(p.height_px)
        );
        let bottom = p.y_px + p.height_px;
        for t in &x_ticks {
            let x = self.x_px(t.value);
            let len = if t.major { 6.0 } else { 3.0 };
            let _ = writeln!(
                s,
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="black" stroke-width="1"/>"#,
                n(x),
                n(bottom),
                n(x),
                n(bottom + len)
            );
            if let Some(l) = &t.label {
                let _ = writeln!(
                    s,
                    r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
                    n(x),
                    n(bottom + 8.0 + f),
                    esc(l)
                );
            }
        }
        for t in &y_ticks {
            let y = self.y_px(t.value);
            let len = if t.major { 6.0 } else { 3.0 };
            let _ = writeln!(
                s,
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="black" stroke-width="1"/>"#,
                n(p.x_px - len),
                n(y),
                n(p.x_px),
                n(y)
            );
            if let Some(l) = &t.label {
                let _ = writeln!(
                    s,
                    r#"<text x="{}" y="{}" dy="0.35em" text-anchor="end">{}</text>"#,
                    n(p.x_px - 9.0),
                    n(y),
                    esc(l)
                );
            }
        }
        let axis_font = f * 1.15;
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle" font-size="{}">{}</text>"#,
            n(p.x_px + p.width_px / 2.0),
            n(bottom + 16.0 + f + axis_font),
            n(axis_font),
            esc(&self.x.label)
        );
        let (yl_x, yl_y) = (p.x_px - 52.0 - f, p.y_px + p.height_px / 2.0);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle" transform="rotate(-90 {} {})" font-size="{}">{}</text>"#,
            n(yl_x),
            n(yl_y),
            n(yl_x),
            n(yl_y),
            n(axis_font),
            esc(&self.y.label)
        );
        if let Some(top) = &self.top_axis {
            for t in &top.ticks {
                let x = self.x_px(t.value);
                if !(p.x_px - 0.5..=p.x_px + p.width_px + 0.5).contains(&x) {
                    continue;
                }
                let len = if t.major { 6.0 } else { 3.0 };
                let _ = writeln!(
                    s,
                    r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="black" stroke-width="1"/>"#,
                    n(x),
                    n(p.y_px - len),
                    n(x),
                    n(p.y_px)
                );
                if let Some(l) = &t.label {
                    let _ = writeln!(
                        s,
                        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
                        n(x),
                        n(p.y_px - 9.0),
                        esc(l)
                    );
                }
            }
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" text-anchor="middle" font-size="{}">{}</text>"#,
                n(p.x_px + p.width_px / 2.0),
                n(p.y_px - 14.0 - f),
                n(axis_font),
                esc(&top.label)
            );
        }
        let title_font = f * 1.4;
        if !self.title.is_empty() {
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" text-anchor="middle" font-size="{}" font-weight="bold">{}</text>"#,
                n(w / 2.0),
                n(8.0 + title_font),
                n(title_font),
                esc(&self.title)
            );
        }
        if let Some(sub) = &self.subtitle {
            let _ = writeln!(
                s,
                r##"<text x="{}" y="{}" text-anchor="middle" fill="#444444">{}</text>"##,
                n(w / 2.0),
                n(14.0 + title_font + f),
                esc(sub)
            );
        }
        self.render_legend(&mut s);
        s.push_str("</svg>\n");
        s
    }

    /// Charts side by side, left to right, in one SVG: the panels of one figure, each
    /// with its own axes, title and legend (their clip paths named apart), the figure as
    /// tall as the tallest.
    pub fn render_svg_row(charts: &[Chart]) -> String {
        let w: f64 = charts.iter().map(|c| c.width_px).sum();
        let h = charts.iter().map(|c| c.height_px).fold(0.0, f64::max);
        let mut s = String::with_capacity(64 * 1024 * charts.len().max(1));
        let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" font-family="{FONT_FAMILY}, Verdana, Arial, Helvetica, sans-serif" font-size="{}">"#,
            n(w),
            n(h),
            n(w),
            n(h),
            n(DEFAULT_FONT_PX)
        );
        let _ = writeln!(
            s,
            r#"<rect x="0" y="0" width="{}" height="{}" fill="white"/>"#,
            n(w),
            n(h)
        );
        let mut x = 0.0;
        for (k, c) in charts.iter().enumerate() {
            s.push_str(&c.render_svg_in(Some((k, x))));
            x += c.width_px;
        }
        s.push_str("</svg>\n");
        s
    }

    fn render_legend(&self, s: &mut String) {
        let mut entries = self.legend_entries();
        if self.legend == LegendPosition::Hidden || entries.is_empty() {
            return;
        }
        let mut more = None;
        if entries.len() > MAX_LEGEND_ENTRIES {
            more = Some(entries.len() - (MAX_LEGEND_ENTRIES - 1));
            entries.truncate(MAX_LEGEND_ENTRIES - 1);
        }
        let f = self.font_px;
        let row_px = f * 1.45;
        let swatch_px = 26.0;
        let pad_px = 7.0;
        let longest_px = entries
            .iter()
            .map(|e| label_width_px(&e.label, f))
            .chain(more.map(|_| label_width_px("… 999 more", f)))
            .fold(0.0, f64::max);
        let box_w = pad_px * 3.0 + swatch_px + longest_px;
        let rows = entries.len() + usize::from(more.is_some());
        let box_h = pad_px * 2.0 + rows as f64 * row_px;
        let Some((bx, by)) = self.legend_corner(self.legend, box_w, box_h) else {
            return;
        };
        let _ = writeln!(
            s,
            r##"<g class="legend"><rect x="{}" y="{}" width="{}" height="{}" fill="white" fill-opacity="0.9" stroke="#888888" stroke-width="0.8"/>"##,
            n(bx),
            n(by),
            n(box_w),
            n(box_h)
        );
        for (i, e) in entries.iter().enumerate() {
            let cy = by + pad_px + (i as f64 + 0.5) * row_px;
            let sx = bx + pad_px;
            match &e.swatch {
                Swatch::Line(st) => {
                    let _ = writeln!(
                        s,
                        r#"<line x1="{}" y1="{}" x2="{}" y2="{}"{}/>"#,
                        n(sx),
                        n(cy),
                        n(sx + swatch_px),
                        n(cy),
                        stroke_attrs(st)
                    );
                }
                Swatch::Fill(fill, opacity) => {
                    let _ = writeln!(
                        s,
                        r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}" fill-opacity="{}"/>"#,
                        n(sx),
                        n(cy - f * 0.4),
                        n(swatch_px),
                        n(f * 0.8),
                        esc(fill),
                        n(*opacity)
                    );
                }
            }
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" dy="0.35em">{}</text>"#,
                n(sx + swatch_px + pad_px),
                n(cy),
                esc(&e.label)
            );
        }
        if let Some(m) = more {
            let cy = by + pad_px + (entries.len() as f64 + 0.5) * row_px;
            let _ = writeln!(
                s,
                r##"<text x="{}" y="{}" dy="0.35em" fill="#444444">… {m} more</text>"##,
                n(bx + pad_px),
                n(cy)
            );
        }
        s.push_str("</g>\n");
    }
}

impl Chart {
    /// Top-left pixel corner of a `box_w` × `box_h` legend at `pos` (`None`: hidden).
    fn legend_corner(&self, pos: LegendPosition, box_w: f64, box_h: f64) -> Option<(f64, f64)> {
        let p = self.plot;
        let inset = 10.0;
        let left = p.x_px + inset;
        let right = p.x_px + p.width_px - inset - box_w;
        let top = p.y_px + inset;
        let bottom = p.y_px + p.height_px - inset - box_h;
        match pos {
            LegendPosition::TopLeft => Some((left, top)),
            LegendPosition::TopRight => Some((right, top)),
            LegendPosition::BottomLeft => Some((left, bottom)),
            LegendPosition::BottomRight => Some((right, bottom)),
            LegendPosition::Hidden => None,
            LegendPosition::Auto => {
                let corners = [(right, top), (left, top), (right, bottom), (left, bottom)];
                corners.into_iter().min_by_key(|&(x, y)| {
                    self.covered_samples(Rect {
                        x_px: x,
                        y_px: y,
                        width_px: box_w,
                        height_px: box_h,
                    })
                })
            }
        }
    }

    /// How many samples (every 4 px along each polyline segment) fall inside `r`, plus a
    /// heavy weight for each guide label the box would hide.
    fn covered_samples(&self, r: Rect) -> usize {
        let inside = |(x, y): (f64, f64)| {
            (r.x_px..=r.x_px + r.width_px).contains(&x)
                && (r.y_px..=r.y_px + r.height_px).contains(&y)
        };
        let mut count = 0;
        for g in self.guides.iter().filter(|g| g.label.is_some()) {
            if let (Some(a), Some(b)) = (self.to_px(g.from), self.to_px(g.to)) {
                let t = g.label_at.clamp(0.0, 1.0);
                if inside((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))) {
                    count += 100;
                }
            }
        }
        for i in 0..self.polylines.len() {
            for run in self.polyline_px(i) {
                for w in run.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    let steps =
                        ((b.0 - a.0).hypot(b.1 - a.1) / 4.0).ceil().clamp(1.0, 1e4) as usize;
                    count += (0..steps)
                        .map(|k| {
                            let t = k as f64 / steps as f64;
                            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                        })
                        .filter(|&q| inside(q))
                        .count();
                }
                count += run.last().map_or(0, |&q| usize::from(inside(q)));
            }
        }
        count
    }
}

/// One legend line.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    pub label: String,
    pub swatch: Swatch,
}

/// What a legend entry shows next to its text.
#[derive(Debug, Clone, PartialEq)]
pub enum Swatch {
    Line(Style),
    /// Fill colour and opacity.
    Fill(String, f64),
}

/// A coordinate for SVG: two decimals (a hundredth of a pixel is far below what any
/// renderer shows) and no "-0.00".
fn n(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn points_attr(pts: &[(f64, f64)]) -> String {
    let mut s = String::with_capacity(pts.len() * 14);
    for (i, (x, y)) in pts.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{},{}", n(*x), n(*y));
    }
    s
}

fn stroke_attrs(st: &Style) -> String {
    let mut s = format!(
        r#" fill="none" stroke="{}" stroke-width="{}""#,
        esc(&st.color),
        n(st.width_px)
    );
    if let Some(d) = &st.dash {
        let _ = write!(s, r#" stroke-dasharray="{}""#, esc(d));
    }
    if st.opacity < 1.0 {
        let _ = write!(s, r#" stroke-opacity="{}""#, n(st.opacity));
    }
    s
}

/// Escape text for XML content and attribute values (record ids are file names: `&` and
/// `<` happen).
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters are not allowed in XML 1.0 at all.
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => out.push('?'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        Chart::new(
            700.0,
            600.0,
            Axis::log("T (s)", 0.01, 10.0),
            Axis::log("PSV", 0.001, 10.0),
        )
    }

    #[test]
    fn log_mapping_hits_the_edges_and_inverts() {
        let c = chart();
        let p = c.plot;
        assert!((c.x_px(0.01) - p.x_px).abs() < 1e-9);
        assert!((c.x_px(10.0) - (p.x_px + p.width_px)).abs() < 1e-9);
        assert!((c.y_px(10.0) - p.y_px).abs() < 1e-9);
        assert!((c.y_px(0.001) - (p.y_px + p.height_px)).abs() < 1e-9);
        // 1 s is 2 of the 3 decades along.
        assert!((c.x_px(1.0) - (p.x_px + p.width_px * 2.0 / 3.0)).abs() < 1e-9);
        let (x, y) = c.from_px(c.to_px((0.37, 0.042)).unwrap());
        assert!((x / 0.37 - 1.0).abs() < 1e-12 && (y / 0.042 - 1.0).abs() < 1e-12);
        assert!(c.to_px((0.0, 1.0)).is_none());
    }

    #[test]
    fn decade_ticks_all_labelled() {
        let a = Axis::log_decades("x", 0.013, 19.0);
        assert_eq!((a.min, a.max), (0.01, 100.0));
        let majors: Vec<_> = a.ticks().into_iter().filter(|t| t.major).collect();
        let labels: Vec<_> = majors.iter().map(|t| t.label.clone().unwrap()).collect();
        assert_eq!(labels, ["0.01", "0.1", "1", "10", "100"]);
        assert_eq!(a.ticks().iter().filter(|t| !t.major).count(), 4 * 8);
        assert_eq!(fmt_decade(-6), "1e-6");
    }

    #[test]
    fn linear_ticks_are_round() {
        let a = Axis::linear_nice("x", 0.0, 1.23);
        assert_eq!((a.min, a.max), (0.0, 1.4));
        let labels: Vec<_> = a.ticks().into_iter().map(|t| t.label.unwrap()).collect();
        assert_eq!(
            labels,
            ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0", "1.2", "1.4"]
        );
    }

    #[test]
    fn clipping_keeps_the_inside_part_only() {
        let c = chart();
        // From far outside bottom-left to far outside top-right along PSV = T.
        let (a, b) = c.clip_segment((1e-4, 1e-4), (1e3, 1e3)).unwrap();
        assert!((a.0 / 0.01 - 1.0).abs() < 1e-9 && (a.1 / 0.01 - 1.0).abs() < 1e-9);
        assert!((b.0 / 10.0 - 1.0).abs() < 1e-9 && (b.1 / 10.0 - 1.0).abs() < 1e-9);
        assert!(c.clip_segment((1e-4, 100.0), (1e-3, 1000.0)).is_none());
    }

    #[test]
    fn polylines_break_at_undrawable_points() {
        let mut c = chart();
        c.push_polyline(
            Some("a & b".into()),
            vec![(0.0, 1.0), (0.1, 1.0), (0.2, 0.0), (0.3, 1.0), (0.4, 2.0)],
            Style::solid(palette(0), 1.5),
        );
        let runs = c.polyline_px(0);
        assert_eq!(runs.iter().map(Vec::len).collect::<Vec<_>>(), [1, 2]);
        let svg = c.render_svg();
        assert!(svg.contains("a &amp; b"));
        assert_eq!(svg.matches("<polyline").count(), 2);
    }

    #[test]
    fn a_row_of_panels_is_one_document_with_a_clip_path_each() {
        let mut a = chart();
        a.push_polyline(
            Some("x".into()),
            vec![(0.1, 0.1), (1.0, 1.0)],
            Style::solid(palette(0), 2.0),
        );
        let mut b = Chart::new(
            300.0,
            500.0,
            Axis::linear("u", 0.0, 1.0),
            Axis::linear("z", 0.0, 1.0),
        );
        b.push_polyline(
            None,
            vec![(0.0, 0.0), (1.0, 1.0)],
            Style::solid(palette(1), 2.0),
        );
        let svg = Chart::render_svg_row(&[a, b]);
        assert!(
            svg.contains(r#"width="1000" height="600""#),
            "the row's size"
        );
        assert!(
            svg.contains(r#"<svg x="700" y="0" width="300""#),
            "the second panel at x = 700"
        );
        for k in 0..2 {
            assert_eq!(
                svg.matches(&format!(r#"id="qs-plot-area-{k}""#)).count(),
                1,
                "panel {k}"
            );
            assert!(
                svg.contains(&format!("url(#qs-plot-area-{k})")),
                "panel {k}"
            );
        }
        assert_eq!(svg.matches("<?xml").count(), 1);
        assert_eq!(svg.matches("<polyline").count(), 2);
        let tree = super::super::png::parse_svg(&svg).unwrap();
        assert_eq!(tree.size().width(), 1000.0);
    }
}

//! Plot geometry, checked on the chart model and the SVG text, not by eye: the axis
//! mapping, the diagonals of tripartite paper, labels, clipping, valid SVG, a PNG that is
//! not blank, and `quakespec plot`'s curves equal to the per-record plot's.

use std::f64::consts::PI;

use quakespec::output::{RecordPlotFiles, RunLayout, SpectraCsvWriter, TripartiteCsv, spectra_csv};
use quakespec::plot::chart::{Chart, fmt_decade, palette};
use quakespec::plot::tripartite::{DiagonalKind, Tripartite, psv_on_psa_line, psv_on_sd_line};
use quakespec::plot::{
    self, Axes, Curve, PlotFormat, PlotKind, PlotOptions, RecordLabel, png, record_charts,
};
use quakespec::spectra::SpectrumPoint;
use quakespec::units::{G_MPS2, LengthUnit};

/// A smooth, spectrum-like synthetic record: PSV rises as T at short periods (constant
/// PSA), falls as 1/T at long ones (constant SD), peaks near 0.5-1 s; more damping, less
/// response. Includes the T = 0 (PGA) row, which log axes must skip.
fn synthetic_points(scale: f64) -> Vec<SpectrumPoint> {
    let mut pts = Vec::new();
    for &damping in &[0.02, 0.05] {
        let amp = scale * (0.05_f64 / damping).powf(0.3);
        pts.push(SpectrumPoint {
            period_s: 0.0,
            damping,
            sd_m: 0.0,
            sv_mps: 0.0,
            sa_mps2: 0.3 * G_MPS2 * scale,
            psv_mps: 0.0,
            psa_mps2: 0.3 * G_MPS2 * scale,
        });
        for i in 0..=60 {
            let period_s = 0.01 * 10f64.powf(i as f64 * 3.3 / 60.0);
            let psv_mps = amp * 2.0 * period_s / (1.0 + period_s * period_s);
            let psa_g = psv_mps * 2.0 * PI / period_s / G_MPS2;
            pts.push(SpectrumPoint::from_psa_g(period_s, damping, psa_g));
        }
    }
    pts
}

fn label() -> RecordLabel {
    RecordLabel {
        id: "syn<1>&co".into(),
        event: Some("Synthetic 2024".into()),
        station: Some("Nowhere".into()),
        component: None,
    }
}

/// The SVG's coordinate format (two decimals, trailing zeros trimmed).
fn svg_num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

#[test]
fn known_point_lands_where_the_axis_mapping_says() {
    let curve = Curve {
        label: "one".into(),
        points: vec![(0.1, 0.2), (1.0, 1.0), (2.0, 3.0), (5.0, 0.3)],
    };
    let tri = Tripartite::new("t", &[curve], LengthUnit::M);
    let c = &tri.chart;
    // Independent of the chart's own functions: log-linear interpolation between edges.
    let fx = (1.0f64.log10() - c.x.min.log10()) / (c.x.max.log10() - c.x.min.log10());
    let fy = (1.0f64.log10() - c.y.min.log10()) / (c.y.max.log10() - c.y.min.log10());
    let want = (
        c.plot.x_px + fx * c.plot.width_px,
        c.plot.y_px + (1.0 - fy) * c.plot.height_px,
    );
    // The axes were fitted to whole decades around the data (0.1-10 s, 0.1-10 m/s): the
    // point is strictly inside, so a mapping that is right only at the edges fails.
    assert_eq!((c.x.min, c.x.max, c.y.min, c.y.max), (0.1, 10.0, 0.1, 10.0));
    assert!(fx > 0.1 && fx < 0.9 && fy > 0.1 && fy < 0.9, "{fx} {fy}");
    let got = c.to_px((1.0, 1.0)).unwrap();
    assert!((got.0 - want.0).abs() < 1e-9 && (got.1 - want.1).abs() < 1e-9);
    let runs = c.polyline_px(0);
    assert_eq!(runs.len(), 1);
    assert!((runs[0][1].0 - want.0).abs() < 1e-9 && (runs[0][1].1 - want.1).abs() < 1e-9);
    let svg = tri.render_svg();
    let pair = format!("{},{}", svg_num(want.0), svg_num(want.1));
    assert!(svg.contains(&pair), "SVG lacks the point {pair}");
    // 1 Hz on the top axis sits on 1 s.
    let top = c.top_axis.as_ref().unwrap();
    let one_hz = top
        .ticks
        .iter()
        .find(|t| t.label.as_deref() == Some("1"))
        .unwrap();
    assert!((c.x_px(one_hz.value) - want.0).abs() < 1e-9);
    // Square decades: the diagonals really are at 45°.
    let decade_x = c.plot.width_px / (c.x.max / c.x.min).log10();
    let decade_y = c.plot.height_px / (c.y.max / c.y.min).log10();
    assert!((decade_x - decade_y).abs() < 1e-9);
}

fn slope(d: &quakespec::plot::tripartite::Diagonal) -> f64 {
    (d.to.1.log10() - d.from.1.log10()) / (d.to.0.log10() - d.from.0.log10())
}

#[test]
fn diagonals_have_unit_slopes_pass_through_their_values_and_are_clipped() {
    for unit in [LengthUnit::M, LengthUnit::Cm, LengthUnit::In] {
        let pts = synthetic_points(1.0);
        let curves = plot::curves(&pts, PlotKind::Tripartite, None);
        let tri = Tripartite::new("t", &curves, unit);
        let c = &tri.chart;
        assert!(tri.sd_lines.len() >= 3, "{unit}: {:?}", tri.sd_lines);
        assert!(tri.psa_lines.len() >= 3, "{unit}: {:?}", tri.psa_lines);
        for d in tri.sd_lines.iter().chain(&tri.psa_lines) {
            let s = slope(d);
            // Against period: SD lines fall (PSV = 2π·SD/T), PSA lines rise (PSV =
            // PSA·T/2π). Against frequency 1/T the signs swap: +1 for SD, -1 for PSA, the
            // way the issue states them.
            let (want_t, want_f) = match d.kind {
                DiagonalKind::Sd => (-1.0, 1.0),
                DiagonalKind::Psa => (1.0, -1.0),
            };
            assert!((s - want_t).abs() < 1e-9, "{} slope {s}", d.label);
            let s_f = (d.to.1.log10() - d.from.1.log10())
                / ((1.0 / d.to.0).log10() - (1.0 / d.from.0).log10());
            assert!((s_f - want_f).abs() < 1e-9, "{} slope vs f {s_f}", d.label);
            for &(t, v) in &[d.from, d.to] {
                let on_line = match d.kind {
                    DiagonalKind::Sd => 2.0 * PI * d.value / t,
                    DiagonalKind::Psa => unit.from_m(d.value * G_MPS2 * t / (2.0 * PI)),
                };
                assert!(
                    (v / on_line - 1.0).abs() < 1e-9,
                    "{}: {v} vs {on_line}",
                    d.label
                );
                // Clipped: inside the axis ranges, and (as the lines are drawn across the
                // whole period range first) both ends on the frame.
                let (fx, fy) = (c.x.fraction(t), c.y.fraction(v));
                assert!((-1e-9..=1.0 + 1e-9).contains(&fx), "{} x {fx}", d.label);
                assert!((-1e-9..=1.0 + 1e-9).contains(&fy), "{} y {fy}", d.label);
                let on_frame = [fx, 1.0 - fx, fy, 1.0 - fy].iter().any(|e| e.abs() < 1e-9);
                assert!(on_frame, "{} end ({t}, {v}) is not on the frame", d.label);
            }
            assert!(d.from.0 < d.to.0);
            // The label states the value, in the unit.
            let k = d.value.log10().round() as i32;
            assert!((d.value / 10f64.powi(k) - 1.0).abs() < 1e-12, "{}", d.value);
            let want_label = match d.kind {
                DiagonalKind::Sd => format!("{} {}", fmt_decade(k), unit.suffix()),
                DiagonalKind::Psa => format!("{} g", fmt_decade(k)),
            };
            assert_eq!(d.label, want_label);
        }
        // The labelled helper functions agree with the formulas.
        assert!((psv_on_sd_line(0.1, 2.0) - PI * 0.1).abs() < 1e-15);
        assert!((psv_on_psa_line(1.0, 2.0 * PI, LengthUnit::M) - G_MPS2).abs() < 1e-12);
        // Every diagonal is drawn with its label, and each label is in the SVG.
        assert_eq!(c.guides.len(), tri.sd_lines.len() + tri.psa_lines.len());
        let svg = tri.render_svg();
        for g in &c.guides {
            let l = g.label.as_ref().expect("every diagonal is labelled");
            assert!(svg.contains(&format!(">{l}</text>")), "{l} not in the SVG");
            // The label's centre is inside the plotting area.
            let (a, b) = (c.to_px(g.from).unwrap(), c.to_px(g.to).unwrap());
            let t = g.label_at;
            let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            assert!(inside(c, (x, y)), "{l} label at ({x}, {y})");
        }
        // Diagonals and curves are drawn inside the clip path.
        assert!(svg.contains(r#"<clipPath id="qs-plot-area">"#));
    }
}

fn inside(c: &Chart, (x, y): (f64, f64)) -> bool {
    let p = c.plot;
    (p.x_px..=p.x_px + p.width_px).contains(&x) && (p.y_px..=p.y_px + p.height_px).contains(&y)
}

#[test]
fn every_decade_gridline_is_labelled() {
    let pts = synthetic_points(1.0);
    let (tri, spectra) = record_charts(
        &label(),
        &pts,
        &PlotOptions {
            format: PlotFormat::Svg,
            axes: Axes::Log,
            length_unit: LengthUnit::Cm,
        },
    );
    for c in [&tri.chart, &spectra] {
        let svg = c.render_svg();
        for axis in [&c.x, &c.y] {
            let lo = axis.min.log10().round() as i32;
            let hi = axis.max.log10().round() as i32;
            let majors: Vec<_> = axis.ticks().into_iter().filter(|t| t.major).collect();
            assert_eq!(majors.len(), (hi - lo + 1) as usize, "{}", axis.label);
            for (t, k) in majors.iter().zip(lo..=hi) {
                assert!((t.value / 10f64.powi(k) - 1.0).abs() < 1e-12);
                let l = t.label.as_ref().expect("decade without a label");
                assert_eq!(l, &fmt_decade(k));
                assert!(svg.contains(&format!(">{l}</text>")));
            }
        }
    }
    // Title and subtitle (escaped), legend entries.
    let svg = tri.render_svg();
    assert!(svg.contains("syn&lt;1&gt;&amp;co"));
    assert!(svg.contains("Synthetic 2024 · Nowhere"));
    assert!(svg.contains(">ξ = 2%</text>") && svg.contains(">ξ = 5%</text>"));
    assert!(svg.contains("PSV (cm/s)"));
    assert!(spectra.render_svg().contains("PSA (g)"));
}

#[test]
fn svgs_parse_and_png_is_not_blank() {
    let pts = synthetic_points(1.0);
    for axes in [Axes::Log, Axes::Linear] {
        let (tri, spectra) = record_charts(
            &label(),
            &pts,
            &PlotOptions {
                format: PlotFormat::Both,
                axes,
                length_unit: LengthUnit::M,
            },
        );
        for svg in [tri.render_svg(), spectra.render_svg()] {
            let tree = png::parse_svg(&svg).expect("usvg parses the SVG");
            assert!(tree.size().width() > 100.0);
        }
    }
    // Blank paper (no drawable points) still makes a valid plot.
    let empty = plot::tripartite_svg("empty", &[], LengthUnit::Ft);
    png::parse_svg(&empty).unwrap();

    let curves = plot::curves(&pts, PlotKind::Tripartite, None);
    let bytes = png::svg_to_png(&plot::tripartite_svg("t", &curves, LengthUnit::M), 1.0).unwrap();
    let decoder = ::png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, ::png::ColorType::Rgb);
    let px: Vec<[u8; 3]> = buf[..info.buffer_size()]
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let total = px.len();
    let non_white = px.iter().filter(|p| **p != [255, 255, 255]).count();
    assert!(
        non_white * 20 > total,
        "only {non_white} of {total} pixels drawn"
    );
    // The first curve's colour (#1f77b4) is there, in a quantity a curve makes.
    let curve = palette(0);
    let rgb = [
        u8::from_str_radix(&curve[1..3], 16).unwrap(),
        u8::from_str_radix(&curve[3..5], 16).unwrap(),
        u8::from_str_radix(&curve[5..7], 16).unwrap(),
    ];
    let close = |p: &[u8; 3]| (0..3).all(|i| (p[i] as i32 - rgb[i] as i32).abs() <= 12);
    let curve_px = px.iter().filter(|p| close(p)).count();
    assert!(curve_px > 200, "curve colour on {curve_px} pixels");
    // Text was rendered (black glyphs exist: tick labels, title).
    assert!(px.iter().filter(|p| p.iter().all(|&c| c < 40)).count() > 500);
}

#[test]
fn linear_axes_draw_pga_at_zero_period() {
    let pts = synthetic_points(1.0);
    let c = quakespec::plot::psa::period_chart(
        "t",
        &plot::curves(&pts, PlotKind::Psa, None),
        plot::Quantity::Psa,
        Axes::Linear,
        LengthUnit::M,
    );
    assert_eq!(c.x.min, 0.0);
    let run = &c.polyline_px(0)[0];
    assert!((run[0].0 - c.plot.x_px).abs() < 1e-9, "PGA not at T = 0");
    // 0.3 g at T = 0, on the axis mapping.
    assert!((run[0].1 - c.y_px(0.3)).abs() < 1e-9);
    // On log axes the T = 0 row is skipped, not drawn at -infinity.
    let log = quakespec::plot::psa::period_chart(
        "t",
        &plot::curves(&pts, PlotKind::Psa, None),
        plot::Quantity::Psa,
        Axes::Log,
        LengthUnit::M,
    );
    assert_eq!(log.polyline_px(0).len(), 1);
    assert_eq!(log.polyline_px(0)[0].len(), 61);
}

#[test]
fn spectra_file_plot_reproduces_the_record_plot_curves() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("spectra.csv");
    let unit = LengthUnit::Cm;
    let (a, b) = (synthetic_points(1.0), synthetic_points(0.5));
    let mut w = SpectraCsvWriter::create(&csv, unit).unwrap();
    w.write_record("a", &a).unwrap();
    w.write_record("b", &b).unwrap();
    w.finish().unwrap();
    let table = spectra_csv::read(&csv).unwrap();
    let by_record = table.points_by_record();
    let (back, back_b) = (&by_record[0].1, &by_record[1].1);
    let opts = PlotOptions {
        format: PlotFormat::Svg,
        axes: Axes::Log,
        length_unit: unit,
    };
    let (tri, spectra) = record_charts(&label(), &a, &opts);
    for (kind, direct) in [
        (PlotKind::Tripartite, &tri.chart),
        (PlotKind::Psa, &spectra),
    ] {
        let overlay = plot::overlay_chart(
            "from file",
            &[("a", back)],
            kind,
            Axes::Log,
            table.length_unit,
        );
        assert_eq!(overlay.polylines.len(), direct.polylines.len());
        assert_eq!((overlay.x.min, overlay.x.max), (direct.x.min, direct.x.max));
        assert_eq!((overlay.y.min, overlay.y.max), (direct.y.min, direct.y.max));
        assert_eq!(overlay.plot, direct.plot);
        for i in 0..direct.polylines.len() {
            let (p, q) = (&overlay.polylines[i], &direct.polylines[i]);
            assert_eq!(
                p.label.as_deref().unwrap(),
                format!("a, {}", q.label.as_ref().unwrap())
            );
            assert_eq!(p.points.len(), q.points.len());
            for (u, v) in p.points.iter().zip(&q.points) {
                // cm -> m -> cm and g -> m/s² -> g: a rounding or two.
                assert_eq!(u.0, v.0);
                assert!((u.1 - v.1).abs() <= 1e-13 * v.1.abs(), "{u:?} vs {v:?}");
            }
            for (ru, rv) in overlay.polyline_px(i).iter().zip(direct.polyline_px(i)) {
                for (u, v) in ru.iter().zip(&rv) {
                    assert!((u.0 - v.0).abs() < 1e-9 && (u.1 - v.1).abs() < 1e-9);
                }
            }
        }
    }
    // Two records overlaid: a curve per record and damping, both ids in the legend.
    let both = plot::overlay_chart(
        "x",
        &[("a", back), ("b", back_b)],
        PlotKind::Sd,
        Axes::Log,
        unit,
    );
    assert_eq!(both.polylines.len(), 4);
    assert_eq!(both.legend_entries()[3].label, "b, ξ = 5%");
}

#[test]
fn record_plots_are_rendered_as_format_asks_and_written_where_the_layout_says() {
    let dir = tempfile::tempdir().unwrap();
    let layout = RunLayout::new(dir.path());
    let pts = synthetic_points(1.0);
    let mut opts = PlotOptions {
        format: PlotFormat::None,
        axes: Axes::Log,
        length_unit: LengthUnit::Mm,
    };
    let lab = RecordLabel {
        id: "rec1".into(),
        ..RecordLabel::default()
    };
    assert!(plot::record_plots(&lab, &pts, &opts).unwrap().is_none());

    let tripartite = TripartiteCsv {
        points: &pts,
        unit: LengthUnit::Mm,
    };
    let write = |opts: &PlotOptions| -> Vec<String> {
        let plots = plot::record_plots(&lab, &pts, opts).unwrap().unwrap();
        let written = RecordPlotFiles {
            plots: &plots,
            tripartite,
        }
        .write(&layout, &lab.id)
        .unwrap();
        written
            .iter()
            .map(|p| {
                assert!(p.exists(), "{}", p.display());
                p.strip_prefix(dir.path())
                    .unwrap()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect()
    };
    opts.format = PlotFormat::Svg;
    assert_eq!(
        write(&opts),
        [
            "plots/rec1.tripartite.svg",
            "plots/rec1.spectra.svg",
            "plots/rec1.tripartite.csv"
        ]
    );
    opts.format = PlotFormat::Png;
    assert_eq!(
        write(&opts),
        [
            "plots/rec1.tripartite.png",
            "plots/rec1.spectra.png",
            "plots/rec1.tripartite.csv"
        ]
    );
    opts.format = PlotFormat::Both;
    assert_eq!(write(&opts).len(), 5);
    let png = std::fs::read(dir.path().join("plots/rec1.spectra.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");

    let text = std::fs::read_to_string(dir.path().join("plots/rec1.tripartite.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "period_s,frequency_hz,damping,psv_mmps,sd_mm,psa_g"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    // Two dampings of 61 periods; the T = 0 rows are left out.
    assert_eq!(rows.len(), 122);
    for r in &rows {
        let (t, f, psv_mmps, sd_mm, psa_g) = (r[0], r[1], r[3], r[4], r[5]);
        assert!((f * t - 1.0).abs() < 1e-12);
        assert!((psv_mmps - 2.0 * PI * sd_mm / t).abs() <= 1e-9 * psv_mmps);
        assert!(
            (psa_g * G_MPS2 * 1000.0 - 2.0 * PI * psv_mmps / t).abs() <= 1e-9 * psv_mmps / t * 7.0
        );
    }
    assert_eq!(rows[0][2], 0.02);
    assert_eq!(rows[121][2], 0.05);
}

//! Regenerates the README's sample plot: El Centro 1940 N-S (Chopra's digitization, bundled
//! as data/records/csv/elcentro_chopra.csv) on tripartite paper at 2, 5 and 10 % damping,
//! in cm, as docs/elcentro.tripartite.svg and .png (plus the PSA plot and the CSV).
//!
//! Run from the repository root: `cargo run --release --example sample_plot`.
//!
//! The record is parsed here rather than by the readers, and the spectra are computed with
//! the serial reference integrator, so the sample depends on nothing but the plot code and
//! the root of trust.

use std::path::{Path, PathBuf};

use quakespec::grid::{NGA_WEST2_PERIODS_S, OscillatorGrid};
use quakespec::output::{TripartiteCsv, WholeFile, image::write_image};
use quakespec::plot::{self, Axes, PlotFormat, PlotOptions, RecordLabel};
use quakespec::record::{Format, Record, RecordMeta};
use quakespec::response::{Method, ResponseOptions, Substeps, reference};
use quakespec::spectra;
use quakespec::units::{G_MPS2, LengthUnit};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let source = PathBuf::from("data/records/csv/elcentro_chopra.csv");
    let text = std::fs::read_to_string(&source)?;
    // "time,acc (g)": a header, then t (s) and acceleration (g); dt 0.02 s.
    let accel_g: Vec<f64> = text
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .nth(1)
                .ok_or("missing column")?
                .trim()
                .parse::<f64>()
                .map_err(|e| e.to_string())
        })
        .collect::<Result<_, _>>()?;
    let record = Record {
        id: "elcentro".into(),
        source,
        format: Format::Text2,
        component: Some("S00E (N-S)".into()),
        dt_s: 0.02,
        accel_mps2: accel_g.iter().map(|a| a * G_MPS2).collect(),
        meta: RecordMeta {
            event: Some("Imperial Valley 1940".into()),
            station: Some("El Centro".into()),
            ..RecordMeta::default()
        },
    };
    record.validate()?;

    let grid = OscillatorGrid::new(NGA_WEST2_PERIODS_S.to_vec(), vec![0.02, 0.05, 0.10])?;
    let opts = ResponseOptions {
        method: Method::Exact,
        tail_s: 0.0,
        substeps: Substeps::Auto,
        peaks: quakespec::response::PeakMode::default(),
    };
    let peaks = reference::record_peaks(&record, &grid, &opts);
    let points = spectra::from_peaks(&grid, &peaks);

    // The docs keep these files side by side (not in a run folder's plots/): written
    // here with the output layer's file kinds.
    let out = Path::new("docs");
    let unit = LengthUnit::Cm;
    let plots = plot::record_plots(
        &RecordLabel::from(&record),
        &points,
        &PlotOptions {
            format: PlotFormat::Both,
            axes: Axes::Log,
            length_unit: unit,
        },
    )?
    .ok_or("no plots")?;
    let mut written = Vec::new();
    for (name, image) in [
        ("tripartite", &plots.tripartite),
        ("spectra", &plots.spectra),
    ] {
        written.extend(write_image(
            image,
            out.join(format!("elcentro.{name}.svg")),
            out.join(format!("elcentro.{name}.png")),
        )?);
    }
    let csv = out.join("elcentro.tripartite.csv");
    TripartiteCsv {
        points: &points,
        unit,
    }
    .write(&csv)?;
    written.push(csv);
    for p in written {
        println!("{}", p.display());
    }
    Ok(())
}

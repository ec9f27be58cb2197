//! `quakespec plot`: overlay records of an existing spectra.csv on one chart without
//! recomputing anything.

use std::path::PathBuf;

use anyhow::Context;
use quakespec::output::{atomic, spectra_csv};
use quakespec::plot::{self, Axes, PlotKind};
use quakespec::spectra::SpectrumPoint;

use super::Outcome;

/// Image format of `quakespec plot` (one file: no "both" or "none").
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ImageFormat {
    Svg,
    Png,
}

#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// A spectra.csv written by `quakespec compute` (any --length-unit).
    pub spectra_csv: PathBuf,
    /// Records to draw, comma-separated ids (default: every record in the file).
    #[arg(long, value_delimiter = ',')]
    pub records: Vec<String>,
    /// What to draw: tripartite (PSV on four-way log paper), psa (g) or sd against period.
    #[arg(long, default_value = "tripartite")]
    pub kind: PlotKind,
    /// Output file (default: plot.<kind>.<format> next to the spectra file).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Axes of the psa and sd plots: log or linear (tripartite paper is always log).
    #[arg(long, default_value = "log")]
    pub axes: Axes,
    /// Image format.
    #[arg(long, value_enum, default_value = "svg")]
    pub format: ImageFormat,
}

pub fn run(args: PlotArgs) -> anyhow::Result<Outcome> {
    let table = spectra_csv::read(&args.spectra_csv)?;
    let available = table.record_ids();
    let ids: Vec<String> = if args.records.is_empty() {
        available.clone()
    } else {
        let wanted: Vec<String> = args
            .records
            .iter()
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect();
        let missing: Vec<&String> = wanted.iter().filter(|w| !available.contains(w)).collect();
        if !missing.is_empty() {
            let list = |v: &[&String]| {
                v.iter()
                    .map(|s| format!("'{s}'"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let shown: Vec<&String> = available.iter().take(10).collect();
            anyhow::bail!(
                "{}: no record {} (records in the file: {}{})",
                args.spectra_csv.display(),
                list(&missing),
                list(&shown),
                if available.len() > 10 { ", ..." } else { "" }
            );
        }
        wanted
    };
    if ids.is_empty() {
        anyhow::bail!("{}: the file holds no records", args.spectra_csv.display());
    }

    let points: Vec<(String, Vec<SpectrumPoint>)> = ids
        .iter()
        .map(|id| (id.clone(), table.record(id)))
        .collect();
    let records: Vec<(&str, &[SpectrumPoint])> = points
        .iter()
        .map(|(id, p)| (id.as_str(), p.as_slice()))
        .collect();
    let file_name = args
        .spectra_csv
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| args.spectra_csv.display().to_string());
    let title = match ids.as_slice() {
        [one] => one.clone(),
        many => format!("{} records from {file_name}", many.len()),
    };
    let chart = plot::overlay_chart(&title, &records, args.kind, args.axes, table.length_unit);

    let ext = match args.format {
        ImageFormat::Svg => "svg",
        ImageFormat::Png => "png",
    };
    let out = args.out.clone().unwrap_or_else(|| {
        args.spectra_csv
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join(format!("plot.{}.{ext}", args.kind))
    });
    let svg = chart.render_svg();
    let bytes = match args.format {
        ImageFormat::Svg => svg.into_bytes(),
        ImageFormat::Png => plot::png::svg_to_png(&svg, plot::png::DEFAULT_SCALE)?,
    };
    atomic::write(&out, &bytes).with_context(|| format!("writing {}", out.display()))?;
    println!(
        "{}: {} record(s), {} curve(s)",
        out.display(),
        ids.len(),
        chart.polylines.len()
    );
    Ok(Outcome::AllGood)
}

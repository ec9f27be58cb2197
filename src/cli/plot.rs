//! `quakespec plot`: overlay records of an existing spectra.csv, or pairs of a rotd.csv
//! (one measure, `--measure`), on one chart without recomputing anything.

use std::collections::HashMap;
use std::path::PathBuf;

use anyhow::Context;
use quakespec::output::{PngFile, RunLayout, SvgFile, WholeFile};
use quakespec::plot::{self, Axes, PlotKind};
use quakespec::spectra::SpectrumPoint;
use quakespec::stats::{PairMeasure, SuiteOf};

use super::Outcome;

/// Image format of `quakespec plot` (one file: no "both" or "none").
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ImageFormat {
    Svg,
    Png,
}

#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// A spectra.csv or a rotd.csv written by `quakespec compute` (any --length-unit).
    pub spectra_csv: PathBuf,
    /// Records (or, in a rotd.csv, pairs) to draw (default: every one in the file). Give it once per id, or a
    /// comma list of ids; a value that is itself an id of the file (one with a comma in
    /// it) names that record whole.
    #[arg(long)]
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
    /// What of a rotd.csv to draw: rotd00, rotd50 (the default), rotd100, gmroti50, gm
    /// (a spectra.csv offers psa, its records' own spectra).
    #[arg(long)]
    pub measure: Option<String>,
}

/// The ids `--records` names, in the order given, each once. A value that is an id of
/// the file is that id, commas and all; any other value is a comma list of ids (pieces
/// trimmed, empty pieces ignored). Returns the ids and the pieces that name no record.
pub fn selected_ids(values: &[String], available: &[&str]) -> (Vec<String>, Vec<String>) {
    let mut ids: Vec<String> = Vec::new();
    let mut missing = Vec::new();
    for v in values {
        let pieces: Vec<&str> = if available.contains(&v.as_str()) {
            vec![v.as_str()]
        } else {
            v.split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .collect()
        };
        for p in pieces {
            if !available.contains(&p) {
                missing.push(p.to_string());
            } else if !ids.iter().any(|i| i == p) {
                ids.push(p.to_string());
            }
        }
    }
    (ids, missing)
}

pub fn run(args: PlotArgs) -> anyhow::Result<Outcome> {
    let input = super::input::read(
        &args.spectra_csv,
        args.measure.as_deref(),
        PairMeasure::RotD50,
    )?;
    let table = input.table;
    let members = input.of.members();
    let by_record: HashMap<&str, Vec<SpectrumPoint>> =
        table.points_by_record().into_iter().collect();
    let available = table.record_ids();
    let ids: Vec<String> = if args.records.is_empty() {
        available.iter().map(|s| s.to_string()).collect()
    } else {
        let (ids, missing) = selected_ids(&args.records, &available);
        if !missing.is_empty() {
            let list = |v: &mut dyn Iterator<Item = &str>| {
                v.map(|s| format!("'{s}'")).collect::<Vec<_>>().join(", ")
            };
            anyhow::bail!(
                "{}: no {} {} ({members} in the file: {}{})",
                args.spectra_csv.display(),
                input.of.member(),
                list(&mut missing.iter().map(String::as_str)),
                list(&mut available.iter().take(10).copied()),
                if available.len() > 10 { ", ..." } else { "" }
            );
        }
        ids
    };
    if ids.is_empty() {
        anyhow::bail!(
            "{}: the file holds no {members}",
            args.spectra_csv.display()
        );
    }

    let records: Vec<(&str, &[SpectrumPoint])> = ids
        .iter()
        .map(|id| (id.as_str(), by_record[id.as_str()].as_slice()))
        .collect();
    let file_name = args
        .spectra_csv
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| args.spectra_csv.display().to_string());
    let title = match ids.as_slice() {
        [one] => one.clone(),
        many => format!("{} {members} from {file_name}", many.len()),
    };
    let title = match input.of {
        SuiteOf::Records => title,
        SuiteOf::Pairs(m) => format!("{title}, {}", m.label()),
    };
    let chart = plot::overlay_chart(&title, &records, args.kind, args.axes, table.length_unit);

    let ext = match args.format {
        ImageFormat::Svg => "svg",
        ImageFormat::Png => "png",
    };
    let out = args.out.clone().unwrap_or_else(|| {
        let dir = args
            .spectra_csv
            .parent()
            .unwrap_or(std::path::Path::new("."));
        RunLayout::new(dir).overlay_plot(args.kind.name(), ext)
    });
    let svg = chart.render_svg();
    match args.format {
        ImageFormat::Svg => SvgFile(&svg).write(&out),
        ImageFormat::Png => {
            PngFile(&plot::png::svg_to_png(&svg, plot::png::DEFAULT_SCALE)?).write(&out)
        }
    }
    .with_context(|| format!("writing {}", out.display()))?;
    println!(
        "{}: {} {}(s), {} curve(s)",
        out.display(),
        ids.len(),
        input.of.member(),
        chart.polylines.len()
    );
    Ok(Outcome::AllGood)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_whole_or_as_comma_lists() {
        let avail = ["a", "b", "a,b", "c d"];
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        // An id with a comma, named whole; the others by a list and a repeat.
        assert_eq!(
            selected_ids(&s(&["a,b", "c d, a", "b"]), &avail),
            (s(&["a,b", "c d", "a", "b"]), vec![])
        );
        // Not an id: split; unknown pieces reported.
        assert_eq!(
            selected_ids(&s(&["b, x,", "y"]), &avail),
            (s(&["b"]), s(&["x", "y"]))
        );
    }
}

//! `quakespec rha STRUCTURE RECORD... --out DIR`: response-history analysis by modal
//! superposition of a structure under each record ([`quakespec::structure::rha`]), written
//! as `rha.csv` (a row per record and storey) and `rha_records.csv` (a row per record);
//! with `--suite`, `rha_suite.csv` and `rha_suite.svg` too. Records are read as `compute`
//! reads them (files, folders, archives); one that cannot be read is reported and skipped,
//! and the exit code is then 1.

use std::path::PathBuf;

use anyhow::Context;
use quakespec::output::{RhaCsv, RhaRecordsCsv, RhaSuiteCsv, SvgFile, WholeFile};
use quakespec::plot::rha::{ProfileOverlay, ProfileQuantity, rha_suite_svg};
use quakespec::structure::rsa::{self, Combination, ModeSelection};

use quakespec::response::gpu::{GpuBackend, Precision};
use quakespec::run::collect::read_records;
use quakespec::structure::rha::{self, CpuHistories, HistoryBackend, RhaModel, RhaSuite};
use quakespec::structure::{Modes, ReportUnits};

use super::Outcome;
use super::read_args::ReadArgs;
use super::structure_input::{DampingArgs, StructureInput};

#[derive(Debug, clap::Args)]
pub struct RhaArgs {
    /// The shear-building CSV, then the records (files, folders walked recursively,
    /// archives). With --mass and --stiffness every path is a record.
    #[arg(required = true, value_name = "STRUCTURE RECORD")]
    pub paths: Vec<PathBuf>,
    /// General mass matrix M, kg (then STRUCTURE is left out).
    #[arg(long, requires = "stiffness")]
    pub mass: Option<PathBuf>,
    /// General stiffness matrix K, N/m, laid out as --mass.
    #[arg(long, requires = "mass")]
    pub stiffness: Option<PathBuf>,
    /// Influence vector r of the general matrices (default: all 1).
    #[arg(long, requires = "mass")]
    pub influence: Option<PathBuf>,
    #[command(flatten)]
    pub damping: DampingArgs,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the suite's statistics over the records (rha_suite.csv) and its profile
    /// plot (rha_suite.svg).
    #[arg(long)]
    pub suite: bool,
    /// Where the modal histories are integrated: cpu (f64, rayon) or gpu (wgpu,
    /// shaders/history.wgsl; records × modes in batches within the adapter's limits).
    #[arg(long, default_value = "cpu", value_parser = ["cpu", "gpu"])]
    pub backend: String,
    /// Precision of the GPU kernel: f32 (everywhere) or f64 (where the adapter has
    /// SHADER_F64).
    #[arg(long, default_value = "f32")]
    pub precision: Precision,
    #[command(flatten)]
    pub read: ReadArgs,
}

pub fn run(args: RhaArgs) -> anyhow::Result<Outcome> {
    let (structure_path, record_paths) = if args.mass.is_some() {
        (None, &args.paths[..])
    } else {
        anyhow::ensure!(
            args.paths.len() >= 2,
            "give the structure CSV, then at least one record (file, folder or archive)"
        );
        (Some(args.paths[0].clone()), &args.paths[1..])
    };
    let input = StructureInput {
        structure: structure_path,
        mass: args.mass.clone(),
        stiffness: args.stiffness.clone(),
        influence: args.influence.clone(),
    };
    let structure = input.read()?;
    let modes = Modes::solve(&structure)?;
    let damping = args.damping.damping()?;
    let model = RhaModel::new(&structure, &modes, &damping)?;
    let read = args.read.options()?;
    let collected = read_records(record_paths, std::slice::from_ref(&args.out), &read);
    for n in &collected.notes {
        eprintln!("note: {n}");
    }
    for (_, message) in &collected.failures {
        eprintln!("error: {message} (skipped)");
    }
    for (source, reason) in &collected.not_records {
        eprintln!("not a record: {source}: {reason}");
    }
    let records = collected.records;
    if records.is_empty() {
        eprintln!("error: no records in the inputs given");
        return Ok(Outcome::NothingComputed);
    }
    let gpu;
    let backend: &dyn HistoryBackend = match args.backend.as_str() {
        "gpu" => {
            gpu = GpuBackend::new(args.precision).context("--backend gpu")?;
            &gpu
        }
        _ => &CpuHistories,
    };
    let (peaks, timings) = rha::analyse(&model, &records, backend, rha::DEFAULT_BATCH)?;
    let mut written = vec![args.out.join("rha.csv"), args.out.join("rha_records.csv")];
    RhaCsv {
        structure: &structure,
        records: &records,
        peaks: &peaks,
    }
    .write(&written[0])
    .context("writing rha.csv")?;
    RhaRecordsCsv {
        structure: &structure,
        records: &records,
        peaks: &peaks,
    }
    .write(&written[1])
    .context("writing rha_records.csv")?;
    if args.suite {
        let suite = RhaSuite::of(&peaks).expect("at least one record");
        let path = args.out.join("rha_suite.csv");
        RhaSuiteCsv {
            structure: &structure,
            suite: &suite,
        }
        .write(&path)
        .context("writing rha_suite.csv")?;
        written.push(path);
        // Beside the suite: the RSA (CQC, every mode) of the records' geomean spectrum at
        // the modes' own periods and damping, what a code analysis would set against it.
        let ratios = damping.ratios(&modes)?;
        let spectrum = rsa::suite_spectrum(&records, &modes, &ratios)?;
        let r = rsa::analyse(&structure, &modes, &ratios, &spectrum, ModeSelection::All)?;
        let overlays = suite_rsa_overlays(r.combined(Combination::Cqc));
        let u = ReportUnits::of(structure.mass_unit);
        println!(
            "suite: geomean peak base shear {:.6} {f}; RSA (CQC) of the {} {:.6} {f}",
            suite.base_shear_n.geomean.unwrap_or(f64::NAN) / u.force_n,
            spectrum.label,
            r.cqc.base_shear_n / u.force_n,
            f = u.force
        );
        match rha_suite_svg(&structure, &peaks, &suite, &overlays) {
            Some(svg) => {
                let path = args.out.join("rha_suite.svg");
                SvgFile(&svg)
                    .write(&path)
                    .context("writing rha_suite.svg")?;
                written.push(path);
            }
            None => eprintln!(
                "note: rha_suite.svg is not drawn for general matrices (no floor elevations)"
            ),
        }
    }
    let u = ReportUnits::of(structure.mass_unit);
    println!(
        "{}: {} modes (T1 = {:.4} s), {} records",
        structure.name,
        modes.modes.len(),
        modes.modes[0].period_s,
        records.len()
    );
    println!(
        "record  peak_base_shear_{}  peak_roof_displacement_{}",
        u.force, u.length
    );
    for (r, p) in records.iter().zip(&peaks).take(20) {
        println!(
            "{}  {:.6e}  {:.6e}",
            r.id,
            p.base_shear_n / u.force_n,
            p.roof_displacement_m() / u.length_m
        );
    }
    if records.len() > 20 {
        println!("... rha_records.csv lists all {}", records.len());
    }
    eprintln!(
        "{} records x {} modes in {:.3} s (integration {:.3} s, superposition {:.3} s); peaks read at the record's samples; backend {}",
        records.len(),
        modes.modes.len(),
        timings.integration_s + timings.superposition_s,
        timings.integration_s,
        timings.superposition_s,
        backend.describe()
    );
    println!("written to {}", super::path_list(&written));
    Ok(if collected.failures.is_empty() {
        Outcome::AllGood
    } else {
        Outcome::SomeFailed
    })
}

/// The RSA profiles drawn beside the suite's: the same four quantities, SI.
fn suite_rsa_overlays(r: &quakespec::structure::StaticResponse) -> Vec<ProfileOverlay> {
    let label = "RSA (CQC) of the suite's geomean spectrum".to_string();
    let mut out = vec![ProfileOverlay {
        label: label.clone(),
        quantity: ProfileQuantity::FloorDisplacement,
        values_si: r.displacement_m.clone(),
    }];
    if let Some(st) = &r.storeys {
        for (quantity, values) in [
            (ProfileQuantity::DriftRatio, &st.drift_ratio),
            (ProfileQuantity::StoreyShear, &st.shear_n),
            (
                ProfileQuantity::OverturningMoment,
                &st.overturning_moment_nm,
            ),
        ] {
            out.push(ProfileOverlay {
                label: label.clone(),
                quantity,
                values_si: values.clone(),
            });
        }
    }
    out
}

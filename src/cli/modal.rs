//! `quakespec modal STRUCTURE --out DIR` (or `--mass M.csv --stiffness K.csv [--influence
//! r.csv]`): the natural modes of a shear building or of general matrices, written as
//! `modes.csv`, `mode_shapes.csv` and the plot `mode_shapes.svg` in DIR, with a summary on
//! stdout.

use std::path::PathBuf;

use anyhow::Context;
use quakespec::output::{ModeShapesCsv, ModesCsv, SvgFile, WholeFile};
use quakespec::plot::modes::mode_shapes_svg;
use quakespec::structure::Modes;

use super::Outcome;
use super::structure_input::StructureInput;

#[derive(Debug, clap::Args)]
pub struct ModalArgs {
    #[command(flatten)]
    pub input: StructureInput,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: ModalArgs) -> anyhow::Result<Outcome> {
    let structure = args.input.read()?;
    let modes = Modes::solve(&structure)?;
    let modes_path = args.out.join("modes.csv");
    let shapes_path = args.out.join("mode_shapes.csv");
    ModesCsv {
        structure: &structure,
        modes: &modes,
    }
    .write(&modes_path)
    .context("writing modes.csv")?;
    ModeShapesCsv {
        structure: &structure,
        modes: &modes,
    }
    .write(&shapes_path)
    .context("writing mode_shapes.csv")?;
    let svg_path = args.out.join("mode_shapes.svg");
    SvgFile(&mode_shapes_svg(&structure, &modes))
        .write(&svg_path)
        .context("writing mode_shapes.svg")?;
    let unit = structure.mass_unit;
    println!(
        "{}: {} degrees of freedom, total mass {:.6} {}",
        structure.name,
        structure.n_dof(),
        modes.total_mass_kg / unit.kg(),
        unit.suffix()
    );
    println!("mode  period_s  frequency_hz  mass_ratio  cumulative");
    for (k, m) in modes.modes.iter().enumerate() {
        println!(
            "{:>4}  {:>8.4}  {:>12.4}  {:>10.4}  {:>10.4}",
            k + 1,
            m.period_s,
            m.frequency_hz,
            m.effective_mass_ratio,
            m.cumulative_mass_ratio
        );
    }
    println!(
        "written to {}",
        super::path_list(&[modes_path, shapes_path, svg_path])
    );
    Ok(Outcome::AllGood)
}

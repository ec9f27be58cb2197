//! What `quakespec modal` writes: `modes.csv`, a row per mode, and `mode_shapes.csv`, a row
//! per degree of freedom (storey) with a column per mode. Masses, participation factors
//! and mass-normalized shapes are in the structure's input mass unit M: effective mass in
//! M, Γn in √M and φn in 1/√M, so Γn φn (dimensionless) is the same in any unit.

use super::{WholeFile, csv_writer, fmt_f64};
use crate::structure::{Modes, Structure};

/// The columns of `modes.csv` for mass unit suffix `mass` (`kg`, `kip_s2/in`).
pub fn modes_columns(mass: &str) -> Vec<String> {
    [
        "mode",
        "period_s",
        "frequency_hz",
        "participation_factor",
        &format!("effective_mass_{mass}"),
        "effective_mass_ratio",
        "cumulative_mass_ratio",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// `modes.csv` of a structure's modes.
#[derive(Debug, Clone, Copy)]
pub struct ModesCsv<'a> {
    pub structure: &'a Structure,
    pub modes: &'a Modes,
}

impl WholeFile for ModesCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let unit = self.structure.mass_unit;
        let mut w = csv_writer(buf);
        w.write_record(modes_columns(unit.suffix()))?;
        for (k, m) in self.modes.modes.iter().enumerate() {
            w.write_record([
                (k + 1).to_string(),
                fmt_f64(m.period_s),
                fmt_f64(m.frequency_hz),
                fmt_f64(m.participation_factor / unit.kg().sqrt()),
                fmt_f64(m.effective_mass_kg / unit.kg()),
                fmt_f64(m.effective_mass_ratio),
                fmt_f64(m.cumulative_mass_ratio),
            ])?;
        }
        w.flush()?;
        Ok(())
    }
}

/// The columns of `mode_shapes.csv` for `n` modes: the storey and its elevation (a shear
/// building) or the degree of freedom (general matrices), then `phi_1..phi_n`
/// (mass-normalized) and `phi_1_roof..phi_n_roof` (1 at the roof, the last degree of
/// freedom).
pub fn mode_shapes_columns(n: usize, storeys: bool) -> Vec<String> {
    let mut cols = if storeys {
        vec!["storey".to_string(), "elevation_m".to_string()]
    } else {
        vec!["dof".to_string()]
    };
    cols.extend((1..=n).map(|k| format!("phi_{k}")));
    cols.extend((1..=n).map(|k| format!("phi_{k}_roof")));
    cols
}

/// `mode_shapes.csv` of a structure's modes.
#[derive(Debug, Clone, Copy)]
pub struct ModeShapesCsv<'a> {
    pub structure: &'a Structure,
    pub modes: &'a Modes,
}

impl WholeFile for ModeShapesCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let s = self.structure;
        let sqrt_unit = s.mass_unit.kg().sqrt();
        let roof: Vec<_> = self.modes.modes.iter().map(|m| m.phi_roof()).collect();
        let mut w = csv_writer(buf);
        let elevations = s.elevations_m();
        w.write_record(mode_shapes_columns(
            self.modes.modes.len(),
            elevations.is_some(),
        ))?;
        for j in 0..s.n_dof() {
            let mut row = vec![s.dof_labels[j].clone()];
            if let Some(z) = &elevations {
                row.push(fmt_f64(z[j]));
            }
            row.extend(
                self.modes
                    .modes
                    .iter()
                    .map(|m| fmt_f64(m.phi[j] * sqrt_unit)),
            );
            row.extend(roof.iter().map(|r| fmt_f64(r[j])));
            w.write_record(&row)?;
        }
        w.flush()?;
        Ok(())
    }
}

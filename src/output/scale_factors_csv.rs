//! `scale_factors.csv`: a row per scaled (record, damping), ranked by misfit.

use super::{Num, WholeFile, render_rows};
use crate::scale::Scaling;

/// The `scale_factors.csv` columns.
pub const SCALE_FACTORS_COLUMNS: [&str; 4] = ["record", "damping", "scale_factor", "misfit_ln_rms"];

#[derive(serde::Serialize)]
struct Row<'a> {
    record: &'a str,
    damping: Num,
    scale_factor: Num,
    misfit_ln_rms: Num,
}

/// `scale_factors.csv` of a scaling run, in its ranking order.
#[derive(Debug, Clone, Copy)]
pub struct ScaleFactorsCsv<'a>(pub &'a Scaling);

impl WholeFile for ScaleFactorsCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let rows = self.0.records.iter().map(|r| Row {
            record: &r.record,
            damping: Num(r.damping),
            scale_factor: Num(r.scale_factor),
            misfit_ln_rms: Num(r.misfit_ln_rms),
        });
        render_rows(buf, &SCALE_FACTORS_COLUMNS, rows)
    }
}

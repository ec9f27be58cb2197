//! `scale_factors.csv` of pairs: a row per scaled (pair, damping), ranked by misfit, with
//! both component record ids, since the one factor scales both components' accelerations
//! (ASCE/SEI 7-16 §16.2.3.2 scales each pair as a whole).

use super::rotd_csv::RotdTable;
use super::{Num, WholeFile, render_rows};
use crate::scale::Scaling;

/// The columns.
pub const PAIR_SCALE_FACTORS_COLUMNS: [&str; 6] = [
    "pair",
    "h1",
    "h2",
    "damping",
    "scale_factor",
    "misfit_ln_rms",
];

#[derive(serde::Serialize)]
struct Row<'a> {
    pair: &'a str,
    h1: &'a str,
    h2: &'a str,
    damping: Num,
    scale_factor: Num,
    misfit_ln_rms: Num,
}

/// `scale_factors.csv` of a scaling of `pairs`' spectra (the scaling's "records" are the
/// pair ids), in its ranking order.
#[derive(Debug, Clone, Copy)]
pub struct PairScaleFactorsCsv<'a> {
    pub scaling: &'a Scaling,
    pub pairs: &'a RotdTable,
}

impl WholeFile for PairScaleFactorsCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let components = self.pairs.components();
        let rows = self.scaling.records.iter().map(|r| {
            // Every scaled pair comes from the table; "" would mark a caller's mix-up.
            let (h1, h2) = components
                .get(r.record.as_str())
                .copied()
                .unwrap_or(("", ""));
            Row {
                pair: &r.record,
                h1,
                h2,
                damping: Num(r.damping),
                scale_factor: Num(r.scale_factor),
                misfit_ln_rms: Num(r.misfit_ln_rms),
            }
        });
        render_rows(buf, &PAIR_SCALE_FACTORS_COLUMNS, rows)
    }
}

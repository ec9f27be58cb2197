//! The target file, `period_s,psa_g`: what `design` writes and `suite --target` and
//! `scale --target` read (the reader is `design::target::read`).

use super::{Num, WholeFile, render_rows};

/// The columns of a target file.
pub const TARGET_COLUMNS: [&str; 2] = ["period_s", "psa_g"];

#[derive(serde::Serialize)]
struct Row {
    period_s: Num,
    psa_g: Num,
}

/// A target file of PSA (g) at periods (s). Takes the two columns rather than a
/// `DesignSpectrum`, so output depends on nothing the design module builds on it.
#[derive(Debug, Clone, Copy)]
pub struct TargetCsv<'a> {
    pub periods_s: &'a [f64],
    pub psa_g: &'a [f64],
}

impl WholeFile for TargetCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let rows = self.periods_s.iter().zip(self.psa_g).map(|(&t, &a)| Row {
            period_s: Num(t),
            psa_g: Num(a),
        });
        render_rows(buf, &TARGET_COLUMNS, rows)
    }
}

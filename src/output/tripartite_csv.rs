//! `plots/<stem>.tripartite.csv`: the coordinates of a record's tripartite curves, so the
//! plot can be redrawn elsewhere. Rows in the curves' order (damping in order of first
//! appearance, then period); T = 0 (PGA) is left out as it is from the plot (no
//! frequency, no place on a log axis).

use super::{Num, WholeFile, render_rows};
use crate::spectra::{SpectrumPoint, dampings_in_order};
use crate::units::{G_MPS2, LengthUnit};

#[derive(serde::Serialize)]
struct Row {
    period_s: Num,
    frequency_hz: Num,
    damping: Num,
    psv: Num,
    sd: Num,
    psa_g: Num,
}

/// A record's tripartite coordinates, PSV and SD in `unit`.
#[derive(Debug, Clone, Copy)]
pub struct TripartiteCsv<'a> {
    pub points: &'a [SpectrumPoint],
    pub unit: LengthUnit,
}

impl WholeFile for TripartiteCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let l = self.unit.suffix();
        let (psv, sd) = (format!("psv_{l}ps"), format!("sd_{l}"));
        let header = ["period_s", "frequency_hz", "damping", &psv, &sd, "psa_g"];
        let dampings = dampings_in_order(self.points);
        let mut pts: Vec<&SpectrumPoint> =
            self.points.iter().filter(|p| p.period_s > 0.0).collect();
        let at = |p: &SpectrumPoint| dampings.iter().position(|&d| d == p.damping);
        pts.sort_by(|a, b| at(a).cmp(&at(b)).then(a.period_s.total_cmp(&b.period_s)));
        let rows = pts.into_iter().map(|p| Row {
            period_s: Num(p.period_s),
            frequency_hz: Num(1.0 / p.period_s),
            damping: Num(p.damping),
            psv: Num(self.unit.from_m(p.psv_mps)),
            sd: Num(self.unit.from_m(p.sd_m)),
            psa_g: Num(p.psa_mps2 / G_MPS2),
        });
        render_rows(buf, &header, rows)
    }
}

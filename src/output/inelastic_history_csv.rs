//! `histories/<stem>.csv` (`quakespec inelastic --histories`): the response history of
//! every system a record's inelastic spectra report, tidy, a row per (system, sample):
//! `record,hysteresis,damping,period_s,target_ductility,strength_reduction,fy_norm,time_s,u_<L>,u_max_<L>,yield_excursions,hysteretic_energy_jpkg`
//! (target_ductility empty on a constant-strength system's rows, strength_reduction on a
//! constant-ductility one's). u is the relative displacement at the sample, u_max the
//! running continuous-time peak |u| (docs/INELASTIC.md, "Peaks in continuous time").

use super::{WholeFile, csv_writer, fmt_f64};
use crate::inelastic::Hysteresis;
use crate::inelastic::history::SystemHistory;
use crate::units::LengthUnit;

/// The columns with lengths in `unit`, in order.
pub fn columns(unit: LengthUnit) -> [String; 12] {
    let l = unit.suffix();
    [
        "record".into(),
        "hysteresis".into(),
        "damping".into(),
        "period_s".into(),
        "target_ductility".into(),
        "strength_reduction".into(),
        "fy_norm".into(),
        "time_s".into(),
        format!("u_{l}"),
        format!("u_max_{l}"),
        "yield_excursions".into(),
        "hysteretic_energy_jpkg".into(),
    ]
}

/// One record's histories.
#[derive(Debug, Clone, Copy)]
pub struct InelasticHistoryCsv<'a> {
    pub record_id: &'a str,
    pub hysteresis: Hysteresis,
    pub dt_s: f64,
    pub length_unit: LengthUnit,
    pub histories: &'a [SystemHistory],
}

impl WholeFile for InelasticHistoryCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let mut w = csv_writer(buf);
        w.write_record(columns(self.length_unit))?;
        let hyst = self.hysteresis.name();
        let opt = |x: Option<f64>| x.map(fmt_f64).unwrap_or_default();
        for h in self.histories {
            let head = [
                self.record_id.to_string(),
                hyst.clone(),
                fmt_f64(h.damping),
                fmt_f64(h.period_s),
                opt(h.target_ductility),
                opt(h.strength_reduction),
                fmt_f64(h.fy_norm),
            ];
            for (k, s) in h.samples.iter().enumerate() {
                w.write_record(head.iter().cloned().chain([
                    fmt_f64(k as f64 * self.dt_s),
                    fmt_f64(self.length_unit.from_m(s.u_m)),
                    fmt_f64(self.length_unit.from_m(s.u_max_m)),
                    s.yield_excursions.to_string(),
                    fmt_f64(s.hysteretic_energy_jpkg),
                ]))?;
            }
        }
        w.flush()?;
        Ok(())
    }
}

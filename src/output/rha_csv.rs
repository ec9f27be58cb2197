//! What `quakespec rha` writes: `rha.csv`, a row per (record, storey) with the peak over
//! time of each quantity; `rha_records.csv`, a row per record; `rha_suite.csv` (`--suite`),
//! a row per storey with the statistics of each quantity over the records. Units follow
//! the structure's input ([`ReportUnits`]: m, N, N·m for SI masses, in, kip, kip·in for
//! US ones); every peak is an absolute value read at the record's samples.

use super::{WholeFile, csv_writer, fmt_f64};
use crate::record::Record;
use crate::stats::Summary;
use crate::structure::rha::{ProfileStats, RhaPeaks, RhaSuite};
use crate::structure::{ReportUnits, Structure};

/// The columns of `rha.csv`: a shear building's storey quantities, or for general
/// matrices the degree of freedom and its displacement only.
pub fn rha_columns(u: &ReportUnits, storeys: bool) -> Vec<String> {
    if !storeys {
        return vec![
            "record".into(),
            "dof".into(),
            format!("displacement_{}", u.length),
        ];
    }
    vec![
        "record".into(),
        "storey".into(),
        format!("elevation_{}", u.length),
        format!("floor_displacement_{}", u.length),
        format!("drift_{}", u.length),
        "drift_ratio".into(),
        format!("storey_shear_{}", u.force),
        format!("overturning_moment_{}", u.moment),
    ]
}

/// `rha.csv`: every record's peaks, storey by storey (base up).
#[derive(Debug, Clone, Copy)]
pub struct RhaCsv<'a> {
    pub structure: &'a Structure,
    pub records: &'a [Record],
    pub peaks: &'a [RhaPeaks],
}

impl WholeFile for RhaCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let s = self.structure;
        let u = ReportUnits::of(s.mass_unit);
        let z = s.elevations_m();
        let mut w = csv_writer(buf);
        w.write_record(rha_columns(&u, z.is_some()))?;
        for (r, p) in self.records.iter().zip(self.peaks) {
            for j in 0..s.n_dof() {
                let mut row = vec![r.id.clone(), s.dof_labels[j].clone()];
                match (&z, &p.storeys) {
                    (Some(z), Some(st)) => row.extend([
                        fmt_f64(z[j] / u.length_m),
                        fmt_f64(p.displacement_m[j] / u.length_m),
                        fmt_f64(st.drift_m[j] / u.length_m),
                        fmt_f64(st.drift_ratio[j]),
                        fmt_f64(st.shear_n[j] / u.force_n),
                        fmt_f64(u.moment_from_nm(st.overturning_moment_nm[j])),
                    ]),
                    _ => row.push(fmt_f64(p.displacement_m[j] / u.length_m)),
                }
                w.write_record(&row)?;
            }
        }
        w.flush()?;
        Ok(())
    }
}

/// The columns of `rha_records.csv`.
pub fn rha_records_columns(u: &ReportUnits) -> Vec<String> {
    vec![
        "record".into(),
        "dt_s".into(),
        "npts".into(),
        format!("peak_base_shear_{}", u.force),
        format!("peak_roof_displacement_{}", u.length),
        format!("peak_base_overturning_moment_{}", u.moment),
    ]
}

/// `rha_records.csv`: a row per record. The base overturning moment is empty for general
/// matrices (their degrees of freedom have no elevations); the roof is the last degree of
/// freedom.
#[derive(Debug, Clone, Copy)]
pub struct RhaRecordsCsv<'a> {
    pub structure: &'a Structure,
    pub records: &'a [Record],
    pub peaks: &'a [RhaPeaks],
}

impl WholeFile for RhaRecordsCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let u = ReportUnits::of(self.structure.mass_unit);
        let mut w = csv_writer(buf);
        w.write_record(rha_records_columns(&u))?;
        for (r, p) in self.records.iter().zip(self.peaks) {
            w.write_record([
                r.id.clone(),
                fmt_f64(r.dt_s),
                r.npts().to_string(),
                fmt_f64(p.base_shear_n / u.force_n),
                fmt_f64(p.roof_displacement_m() / u.length_m),
                p.base_overturning_moment_nm()
                    .map(|m| fmt_f64(u.moment_from_nm(m)))
                    .unwrap_or_default(),
            ])?;
        }
        w.flush()?;
        Ok(())
    }
}

/// The statistics of `rha_suite.csv`, in column order (the definitions are
/// [`crate::stats`]'s).
pub const SUITE_STATISTICS: [&str; 7] = ["mean", "geomean", "sigma_ln", "p16", "p50", "p84", "max"];

fn statistic(s: &Summary, k: usize, scale: f64) -> String {
    let v = match k {
        0 => Some(s.mean),
        1 => s.geomean,
        // sigma_ln is of ln x: dimensionless, the same in any unit.
        2 => return s.sigma_ln.map(fmt_f64).unwrap_or_default(),
        3 => Some(s.p16),
        4 => Some(s.p50),
        5 => Some(s.p84),
        _ => Some(s.max),
    };
    v.map(|x| fmt_f64(x / scale)).unwrap_or_default()
}

/// The quantities of `rha_suite.csv`: (name, unit suffix, statistics, SI per unit).
fn suite_quantities<'a>(
    suite: &'a RhaSuite,
    u: &ReportUnits,
) -> Vec<(&'static str, &'static str, &'a ProfileStats, f64)> {
    let mut q = vec![(
        "floor_displacement",
        u.length,
        &suite.displacement_m,
        u.length_m,
    )];
    let storeys = [
        ("drift", u.length, &suite.drift_m, u.length_m),
        ("drift_ratio", "", &suite.drift_ratio, 1.0),
        ("storey_shear", u.force, &suite.shear_n, u.force_n),
        (
            "overturning_moment",
            u.moment,
            &suite.overturning_moment_nm,
            u.force_n * u.length_m,
        ),
    ];
    for (name, unit, stats, scale) in storeys {
        if let Some(s) = stats {
            q.push((name, unit, s, scale));
        }
    }
    q
}

/// The columns of `rha_suite.csv`: storey (and elevation), the number of records, then
/// `<quantity>_<statistic>_<unit>` for every quantity and statistic (`sigma_ln`, of ln x,
/// and the drift ratio have no unit).
pub fn rha_suite_columns(suite: &RhaSuite, u: &ReportUnits, storeys: bool) -> Vec<String> {
    let mut cols = if storeys {
        vec!["storey".to_string(), format!("elevation_{}", u.length)]
    } else {
        vec!["dof".to_string()]
    };
    cols.push("records".into());
    for (name, unit, _, _) in suite_quantities(suite, u) {
        for st in SUITE_STATISTICS {
            cols.push(if unit.is_empty() || st == "sigma_ln" {
                format!("{name}_{st}")
            } else {
                format!("{name}_{st}_{unit}")
            });
        }
    }
    cols
}

/// `rha_suite.csv`: a row per storey with each quantity's statistics over the records.
#[derive(Debug, Clone, Copy)]
pub struct RhaSuiteCsv<'a> {
    pub structure: &'a Structure,
    pub suite: &'a RhaSuite,
}

impl WholeFile for RhaSuiteCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let s = self.structure;
        let u = ReportUnits::of(s.mass_unit);
        let z = s.elevations_m();
        let quantities = suite_quantities(self.suite, &u);
        let mut w = csv_writer(buf);
        w.write_record(rha_suite_columns(self.suite, &u, z.is_some()))?;
        for j in 0..s.n_dof() {
            let mut row = vec![s.dof_labels[j].clone()];
            if let Some(z) = &z {
                row.push(fmt_f64(z[j] / u.length_m));
            }
            row.push(self.suite.records.to_string());
            for (_, _, stats, scale) in &quantities {
                let st = &stats.per_storey[j];
                row.extend((0..SUITE_STATISTICS.len()).map(|k| statistic(st, k, *scale)));
            }
            w.write_record(&row)?;
        }
        w.flush()?;
        Ok(())
    }
}

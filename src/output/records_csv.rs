//! `records.csv`: one row per record read, with its ground-motion peaks.
//! Columns: `record,source,format,component,npts,dt_s,duration_s,pga_g,pgv_<L>ps,pgd_<L>`.

use std::path::Path;

use super::{Num, OutputError, atomic::AtomicFile};
use crate::record::{Record, ground::ground_peaks};
use crate::units::{G_MPS2, LengthUnit};

#[derive(serde::Serialize)]
struct Row<'a> {
    record: &'a str,
    source: String,
    format: &'a str,
    component: &'a str,
    npts: usize,
    dt_s: Num,
    duration_s: Num,
    pga_g: Num,
    pgv: Num,
    pgd: Num,
}

/// Streams `records.csv` a record at a time; renamed into place on `finish`.
pub struct RecordsCsvWriter {
    csv: csv::Writer<AtomicFile>,
    unit: LengthUnit,
}

impl RecordsCsvWriter {
    pub fn create(path: &Path, unit: LengthUnit) -> Result<Self, OutputError> {
        let l = unit.suffix();
        let (pgv, pgd) = (format!("pgv_{l}ps"), format!("pgd_{l}"));
        let header = [
            "record",
            "source",
            "format",
            "component",
            "npts",
            "dt_s",
            "duration_s",
            "pga_g",
            &pgv,
            &pgd,
        ];
        Ok(RecordsCsvWriter {
            csv: super::create_csv(path, header)?,
            unit,
        })
    }

    pub fn write_record(&mut self, r: &Record) -> Result<(), OutputError> {
        let (pgv, pgd) = ground_peaks(&r.accel_mps2, r.dt_s);
        let row = Row {
            record: &r.id,
            source: r.source.display().to_string(),
            format: r.format.name(),
            component: r.component.as_deref().unwrap_or(""),
            npts: r.npts(),
            dt_s: Num(r.dt_s),
            // (npts − 1)·dt carries binary noise (127.99000000000001): nanoseconds suffice.
            duration_s: Num((r.duration_s() * 1e9).round() / 1e9),
            pga_g: Num(r.pga_mps2() / G_MPS2),
            pgv: Num(self.unit.from_m(pgv)),
            pgd: Num(self.unit.from_m(pgd)),
        };
        if let Err(e) = self.csv.serialize(row) {
            return Err(OutputError::csv(self.csv.get_ref().path(), e));
        }
        Ok(())
    }

    /// Append rows as another run wrote them (resume, merge), byte for byte.
    pub fn write_raw(&mut self, rows: &[csv::ByteRecord]) -> Result<(), OutputError> {
        super::write_raw(&mut self.csv, rows)
    }

    /// Flush, sync and rename into place.
    pub fn finish(self) -> Result<(), OutputError> {
        super::commit_csv(self.csv)
    }
}

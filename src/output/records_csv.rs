//! `records.csv`: one row per record read, with its ground-motion peaks and the horizontal
//! pair it belongs to.
//! Columns: `record,source,format,component,pair,npts,dt_s,duration_s,pga_g,pgv_<L>ps,pgd_<L>`.
//!
//! A record's pair is known only once its partner has been read, perhaps batches later, so
//! the rows are kept (a few hundred bytes a record) and written on `finish`, still
//! atomically and in the order they came.

use std::collections::HashMap;
use std::path::Path;

use super::{Num, OutputError, atomic::AtomicFile};
use crate::record::{Record, ground::ground_peaks};
use crate::units::{G_MPS2, LengthUnit};

#[derive(serde::Serialize)]
struct Row {
    record: String,
    source: String,
    format: &'static str,
    component: String,
    pair: String,
    npts: usize,
    dt_s: Num,
    duration_s: Num,
    pga_g: Num,
    pgv: Num,
    pgd: Num,
}

/// A row to write: computed by this run, or as another run wrote it (resume, merge).
enum Kept {
    Row(Row),
    Raw(csv::ByteRecord),
}

/// Collects `records.csv` a record at a time; written and renamed into place on `finish`.
pub struct RecordsCsvWriter {
    csv: csv::Writer<AtomicFile>,
    unit: LengthUnit,
    rows: Vec<Kept>,
    /// Row of each record computed here, by id, for [`RecordsCsvWriter::set_pair`].
    by_id: HashMap<String, usize>,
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
            "pair",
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
            rows: Vec::new(),
            by_id: HashMap::new(),
        })
    }

    pub fn write_record(&mut self, r: &Record) -> Result<(), OutputError> {
        let (pgv, pgd) = ground_peaks(&r.accel_mps2, r.dt_s);
        let row = Row {
            record: r.id.clone(),
            source: r.source.display().to_string(),
            format: r.format.name(),
            component: r.component.clone().unwrap_or_default(),
            pair: String::new(),
            npts: r.npts(),
            dt_s: Num(r.dt_s),
            // (npts − 1)·dt carries binary noise (127.99000000000001): nanoseconds suffice.
            duration_s: Num((r.duration_s() * 1e9).round() / 1e9),
            pga_g: Num(r.pga_mps2() / G_MPS2),
            pgv: Num(self.unit.from_m(pgv)),
            pgd: Num(self.unit.from_m(pgd)),
        };
        self.by_id.insert(r.id.clone(), self.rows.len());
        self.rows.push(Kept::Row(row));
        Ok(())
    }

    /// Record `record_id` (written by [`Self::write_record`]) belongs to pair `pair_id`.
    pub fn set_pair(&mut self, record_id: &str, pair_id: &str) {
        if let Some(&i) = self.by_id.get(record_id)
            && let Kept::Row(row) = &mut self.rows[i]
        {
            row.pair = pair_id.to_string();
        }
    }

    /// Append rows as another run wrote them (resume, merge), byte for byte.
    pub fn write_raw(&mut self, rows: &[csv::ByteRecord]) -> Result<(), OutputError> {
        self.rows.extend(rows.iter().cloned().map(Kept::Raw));
        Ok(())
    }

    /// Write every row, flush, sync and rename into place.
    pub fn finish(mut self) -> Result<(), OutputError> {
        for kept in std::mem::take(&mut self.rows) {
            match kept {
                Kept::Row(row) => {
                    if let Err(e) = self.csv.serialize(row) {
                        return Err(OutputError::csv(self.csv.get_ref().path(), e));
                    }
                }
                Kept::Raw(raw) => super::write_raw(&mut self.csv, std::slice::from_ref(&raw))?,
            }
        }
        super::commit_csv(self.csv)
    }
}

/// A record's ground-motion peaks as records.csv gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordPeaks {
    pub record: String,
    pub pga_g: f64,
    /// PGV, m/s (from `pgv_<L>ps` in its unit).
    pub pgv_mps: f64,
}

/// Each record's PGA and PGV from a `records.csv` written by quakespec (any
/// `--length-unit`, from the `pgv_<L>ps` column's name).
pub fn read_peaks(path: &Path) -> Result<Vec<RecordPeaks>, OutputError> {
    let mut r = super::csv_read::CsvTableReader::open(path, "a records.csv header")?;
    let find = |r: &super::csv_read::CsvTableReader, name: &dyn Fn(&str) -> bool| {
        r.header().iter().position(|c| name(c))
    };
    let pgv_unit = |c: &str| {
        c.strip_prefix("pgv_")
            .and_then(|u| u.strip_suffix("ps"))
            .and_then(|u| u.parse::<LengthUnit>().ok())
    };
    let (Some(id), Some(pga), Some(pgv)) = (
        find(&r, &|c| c == "record"),
        find(&r, &|c| c == "pga_g"),
        find(&r, &|c| pgv_unit(c).is_some()),
    ) else {
        return Err(r.header_error(
            "expected the columns record, pga_g and pgv_<L>ps (<L> m, cm, mm, in or ft): is this a quakespec records.csv?".into(),
        ));
    };
    let unit = pgv_unit(&r.header()[pgv]).unwrap_or(LengthUnit::M);
    let mut out = Vec::new();
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        out.push(RecordPeaks {
            record: row.field(id).to_string(),
            pga_g: row.number(pga)?,
            pgv_mps: unit.to_m(row.number(pgv)?),
        });
    }
    Ok(out)
}

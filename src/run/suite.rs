//! `--suite` in a run: statistics and the suite plot built as records finish, written at
//! the end (compute, and merge from the merged rows).

use std::path::Path;

use crate::output::{OutputError, RunLayout, SuiteCsv, SvgFile, WholeFile, spectra_csv};
use crate::plot::{self, SuiteCurves};
use crate::spectra::SpectrumPoint;
use crate::stats::{SuiteAccumulator, SuiteError};
use crate::units::LengthUnit;

/// The suite statistics could not be made, or their files written.
#[derive(Debug, thiserror::Error)]
pub enum SuiteOutputError {
    #[error(transparent)]
    Stats(#[from] SuiteError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The suite of a run so far.
pub struct SuiteBuilder {
    stats: SuiteAccumulator,
    curves: SuiteCurves,
}

impl SuiteBuilder {
    pub fn new(unit: LengthUnit) -> Self {
        SuiteBuilder {
            stats: SuiteAccumulator::new(unit),
            curves: SuiteCurves::new(),
        }
    }

    pub fn add(&mut self, id: &str, points: &[SpectrumPoint]) -> Result<(), SuiteError> {
        self.stats.add_record(id, points)?;
        self.curves.add_record(points);
        Ok(())
    }

    /// [`add`](Self::add) a record from its spectra.csv rows taken back raw (a resumed
    /// run's carried-over records, a merge's shards), in `unit`; `path` names the file
    /// they came from in messages.
    pub fn add_raw(
        &mut self,
        path: &Path,
        id: &str,
        rows: &[csv::ByteRecord],
        unit: LengthUnit,
    ) -> Result<(), SuiteOutputError> {
        let points =
            spectra_csv::points_from_raw(rows, unit).map_err(|message| OutputError::Parse {
                path: path.to_path_buf(),
                line: 0,
                message: format!("record '{id}': {message}"),
            })?;
        Ok(self.add(id, &points)?)
    }

    /// Write suite.csv and suite.svg; nothing when no record was added.
    pub fn write(self, layout: &RunLayout) -> Result<(), SuiteOutputError> {
        if self.stats.n_records() == 0 {
            return Ok(());
        }
        let stats = self.stats.finish()?;
        SuiteCsv(&stats).write(&layout.suite_csv())?;
        SvgFile(&plot::suite_svg(&self.curves, &stats, "Suite", None))
            .write(&layout.suite_svg())?;
        Ok(())
    }
}

//! `problems.csv`: every input a run could not compute, and why, a row each:
//! `source,status,problem`. A 20,000-file run is read unattended; this is the list to work
//! through afterwards (the same lines went to stderr as they happened).
//!
//! `status` is `failed` (a record file that could not be read or computed: the run's exit
//! code is 1) or `not_a_record` (a file in a folder or archive that is plainly not an
//! acceleration record: counted, not a failure).

use std::path::Path;

use super::{OutputError, atomic::AtomicFile};

/// What became of a source that gave no spectra.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProblemStatus {
    Failed,
    NotARecord,
}

impl ProblemStatus {
    pub fn name(self) -> &'static str {
        match self {
            ProblemStatus::Failed => "failed",
            ProblemStatus::NotARecord => "not_a_record",
        }
    }
}

/// Streams `problems.csv`; renamed into place on `finish`.
pub struct ProblemsCsvWriter {
    csv: csv::Writer<AtomicFile>,
}

impl ProblemsCsvWriter {
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        Ok(ProblemsCsvWriter {
            csv: super::create_csv(path, ["source", "status", "problem"])?,
        })
    }

    pub fn write(
        &mut self,
        source: &str,
        status: ProblemStatus,
        problem: &str,
    ) -> Result<(), OutputError> {
        let row = csv::ByteRecord::from(vec![source, status.name(), problem]);
        self.write_raw(std::slice::from_ref(&row))
    }

    /// Append rows as another run wrote them (merge).
    pub fn write_raw(&mut self, rows: &[csv::ByteRecord]) -> Result<(), OutputError> {
        super::write_raw(&mut self.csv, rows)
    }

    pub fn finish(self) -> Result<(), OutputError> {
        super::commit_csv(self.csv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problems_quote_what_needs_it() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("problems.csv");
        let mut w = ProblemsCsvWriter::create(&p).unwrap();
        w.write("a.AT2", ProblemStatus::Failed, "a.AT2:4: NPTS, DT: bad")
            .unwrap();
        w.write("README", ProblemStatus::NotARecord, "prose")
            .unwrap();
        w.finish().unwrap();
        assert_eq!(
            std::fs::read_to_string(&p).unwrap(),
            "source,status,problem\na.AT2,failed,\"a.AT2:4: NPTS, DT: bad\"\nREADME,not_a_record,prose\n"
        );
    }
}

//! The rows of a run's tidy files (spectra.csv, records.csv), taken back record by record
//! to be written again unchanged: `--resume` copies the records an interrupted run
//! finished, `merge` interleaves the shards' records in the whole run's order.
//!
//! Rows are kept as the csv crate's raw records (fields as written, unparsed), and written
//! again through the same csv settings, so what comes out is byte for byte what went in:
//! no value is parsed and reprinted.

use std::fs::File;
use std::path::{Path, PathBuf};

use csv::ByteRecord;

use crate::output::OutputError;

/// A tidy file read a record at a time: consecutive rows sharing their first field.
pub struct RecordRows {
    path: PathBuf,
    reader: csv::Reader<File>,
    header: ByteRecord,
    peeked: Option<ByteRecord>,
    /// A whole record read ahead and put back by [`take_if_next`](Self::take_if_next).
    put_back: Option<(String, Vec<ByteRecord>)>,
}

impl RecordRows {
    pub fn open(path: &Path) -> Result<Self, OutputError> {
        let file = File::open(path).map_err(|e| OutputError::io(path, e))?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            // The csv crate buffers its reader itself.
            .from_reader(file);
        let header = reader
            .byte_headers()
            .map_err(|e| csv_error(path, &e))?
            .clone();
        Ok(RecordRows {
            path: path.to_path_buf(),
            reader,
            header,
            peeked: None,
            put_back: None,
        })
    }

    /// The header row as written.
    pub fn header(&self) -> &ByteRecord {
        &self.header
    }

    /// Refuse a file whose header is not `want`, the header the rows are to be copied
    /// under (raw rows under another header would be mislabelled: a folder written by a
    /// quakespec whose columns were other than this one's). `what` says what to do instead.
    pub fn expect_header<S: AsRef<str>>(&self, want: &[S], what: &str) -> Result<(), OutputError> {
        let same = self.header.len() == want.len()
            && self
                .header
                .iter()
                .zip(want)
                .all(|(h, w)| h == w.as_ref().as_bytes());
        if same {
            return Ok(());
        }
        let show = |cols: Vec<String>| cols.join(",");
        Err(OutputError::Parse {
            path: self.path.clone(),
            line: 1,
            message: format!(
                "the columns are {}, where this run writes {}: {what}",
                show(
                    self.header
                        .iter()
                        .map(|h| String::from_utf8_lossy(h).into_owned())
                        .collect()
                ),
                show(want.iter().map(|w| w.as_ref().to_string()).collect()),
            ),
        })
    }

    fn next_row(&mut self) -> Result<Option<ByteRecord>, OutputError> {
        if let Some(r) = self.peeked.take() {
            return Ok(Some(r));
        }
        let mut r = ByteRecord::new();
        match self.reader.read_byte_record(&mut r) {
            Ok(true) => Ok(Some(r)),
            Ok(false) => Ok(None),
            Err(e) => Err(csv_error(&self.path, &e)),
        }
    }

    /// The next record's id and rows, or `None` at the end of the file.
    pub fn next_record(&mut self) -> Result<Option<(String, Vec<ByteRecord>)>, OutputError> {
        if let Some(r) = self.put_back.take() {
            return Ok(Some(r));
        }
        let Some(first) = self.next_row()? else {
            return Ok(None);
        };
        let id = first.get(0).unwrap_or_default().to_vec();
        let mut rows = vec![first];
        while let Some(r) = self.next_row()? {
            if r.get(0) == Some(id.as_slice()) {
                rows.push(r);
            } else {
                self.peeked = Some(r);
                break;
            }
        }
        Ok(Some((String::from_utf8_lossy(&id).into_owned(), rows)))
    }

    /// The rows of record `id`, skipping the records before it (records the caller does not
    /// want: ones that failed then, or whose input is gone). An error when the file ends
    /// first: the file does not hold what its run.json says it does.
    pub fn take(&mut self, id: &str) -> Result<Vec<ByteRecord>, OutputError> {
        while let Some((got, rows)) = self.next_record()? {
            if got == id {
                return Ok(rows);
            }
        }
        Err(OutputError::Parse {
            path: self.path.clone(),
            line: 0,
            message: format!(
                "record '{id}' is not in this file though run.json lists it: the folder was \
                 changed after the run; start the run again without --resume"
            ),
        })
    }
}

impl RecordRows {
    /// The rows of record `id` when it is the next record in the file; `None`, reading
    /// nothing away, when another record (or the end) comes first. For a file that holds
    /// rows for only some of the records its run.json lists, in that order (inelastic.csv
    /// lacks the records whose inelastic spectra failed).
    pub fn take_if_next(&mut self, id: &str) -> Result<Option<Vec<ByteRecord>>, OutputError> {
        match self.next_record()? {
            Some((got, rows)) if got == id => Ok(Some(rows)),
            other => {
                self.put_back = other;
                Ok(None)
            }
        }
    }

    /// The rows of record `id` in a file whose records come in the order `rank` gives
    /// (run.json's), some of them with no rows at all (inelastic.csv: a record of zeros
    /// has none): records ranked before `id` are passed over (ones the caller does not
    /// want), and `None`, reading nothing away, when a record ranked after it (or the end)
    /// comes first. Rows of a record `rank` does not know are passed over too.
    pub fn take_ranked(
        &mut self,
        id: &str,
        rank: &dyn Fn(&str) -> Option<usize>,
    ) -> Result<Option<Vec<ByteRecord>>, OutputError> {
        let wanted = rank(id);
        while let Some((got, rows)) = self.next_record()? {
            if got == id {
                return Ok(Some(rows));
            }
            match (rank(&got), wanted) {
                (Some(g), Some(w)) if g > w => {
                    self.put_back = Some((got, rows));
                    return Ok(None);
                }
                _ => {}
            }
        }
        Ok(None)
    }
}

fn csv_error(path: &Path, e: &csv::Error) -> OutputError {
    OutputError::Parse {
        path: path.to_path_buf(),
        line: e.position().map_or(0, |p| p.line() as usize),
        message: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_come_back_as_written() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        let text = "record,x\na,1\na,2\n\"b,\nc\",3\nd,4\nd,5\n";
        std::fs::write(&p, text).unwrap();
        let mut rows = RecordRows::open(&p).unwrap();
        assert_eq!(rows.header().get(1), Some(&b"x"[..]));
        let (id, a) = rows.next_record().unwrap().unwrap();
        assert_eq!((id.as_str(), a.len()), ("a", 2));
        // Skips what is not asked for; a quoted id with a comma and a newline is one field.
        let d = rows.take("d").unwrap();
        assert_eq!(d.len(), 2);
        assert!(rows.take("zz").is_err());

        // Asked for a record that is not next: nothing read away.
        let mut rows = RecordRows::open(&p).unwrap();
        assert!(rows.take_if_next("d").unwrap().is_none());
        assert_eq!(rows.take_if_next("a").unwrap().map(|r| r.len()), Some(2));
        assert!(rows.take_if_next("a").unwrap().is_none());
        assert_eq!(
            rows.take_if_next("b,\nc").unwrap().map(|r| r.len()),
            Some(1)
        );
        assert_eq!(rows.take_if_next("d").unwrap().map(|r| r.len()), Some(2));
        assert!(rows.take_if_next("d").unwrap().is_none());

        // In a known order: what comes before is passed over, what comes after is kept.
        let order = ["a", "x", "b,\nc", "y", "d"];
        let rank = |id: &str| order.iter().position(|o| *o == id);
        let mut rows = RecordRows::open(&p).unwrap();
        assert!(rows.take_ranked("x", &rank).unwrap().is_none());
        assert!(rows.take_ranked("y", &rank).unwrap().is_none());
        assert_eq!(
            rows.take_ranked("d", &rank).unwrap().map(|r| r.len()),
            Some(2)
        );
        assert!(rows.take_ranked("d", &rank).unwrap().is_none());

        // Written again through the csv crate's defaults: the same bytes.
        let mut rows = RecordRows::open(&p).unwrap();
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_byte_record(rows.header()).unwrap();
        while let Some((_, rs)) = rows.next_record().unwrap() {
            for r in rs {
                w.write_byte_record(&r).unwrap();
            }
        }
        assert_eq!(String::from_utf8(w.into_inner().unwrap()).unwrap(), text);
    }
}

//! The reading skeleton every CSV reader shares (spectra.csv here, target files in
//! `design::target`): the csv crate over the file, a UTF-8 BOM before the header accepted
//! (the crate strips it), blank lines skipped, the header checked against the expected
//! column names with a message that shows the difference (invisible characters escaped),
//! and errors that name the file and the line.
//!
//! Line numbers: the csv crate's own `line()` does not count blank lines it skipped or
//! line ends inside quoted fields, so a row keeps its byte offset and the line is counted
//! from the file only when an error needs it (errors are rare, rows are many).

use std::io::Read;
use std::path::{Path, PathBuf};

use super::OutputError;

/// A CSV file being read: its header read and trimmed, rows on demand.
pub struct CsvTableReader {
    path: PathBuf,
    csv: csv::Reader<std::io::BufReader<std::fs::File>>,
    header: Vec<String>,
    header_byte: u64,
    record: csv::StringRecord,
}

impl CsvTableReader {
    /// Open `path` and read its header (the first non-blank line); `expected` says what a
    /// header should be, for the message when the file is empty.
    pub fn open(path: &Path, expected: &str) -> Result<Self, OutputError> {
        let file = std::fs::File::open(path).map_err(|e| OutputError::io(path, e))?;
        let csv = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .buffer_capacity(256 * 1024)
            .from_reader(std::io::BufReader::new(file));
        let mut r = CsvTableReader {
            path: path.to_path_buf(),
            csv,
            header: Vec::new(),
            header_byte: 0,
            record: csv::StringRecord::new(),
        };
        if !r.advance()? {
            return Err(OutputError::Parse {
                path: r.path.clone(),
                line: 1,
                message: format!("file is empty: expected {expected}"),
            });
        }
        r.header = r.record.iter().map(|c| c.trim().to_string()).collect();
        r.header_byte = r.byte();
        Ok(r)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The header's column names, trimmed.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// Refuse a header other than `want`, showing where it differs; `hint` says what the
    /// columns mean (appended to the message).
    pub fn expect_header(&self, want: &[&str], hint: &str) -> Result<(), OutputError> {
        if self
            .header
            .iter()
            .map(String::as_str)
            .eq(want.iter().copied())
        {
            return Ok(());
        }
        Err(self.header_error(format!("{}{hint}", header_difference(&self.header, want))))
    }

    /// An error about the header line.
    pub fn header_error(&self, message: String) -> OutputError {
        error_at(&self.path, self.header_byte, message)
    }

    /// The next non-blank row, or `None` at the end of the file.
    pub fn next_row(&mut self) -> Result<Option<Row<'_>>, OutputError> {
        if !self.advance()? {
            return Ok(None);
        }
        Ok(Some(Row {
            record: &self.record,
            byte: self.byte(),
            path: &self.path,
            columns: &self.header,
        }))
    }

    fn byte(&self) -> u64 {
        self.record.position().map_or(0, |p| p.byte())
    }

    /// Read the next record that is not blank (the crate skips empty lines; a line of
    /// spaces is one blank field).
    fn advance(&mut self) -> Result<bool, OutputError> {
        loop {
            match self.csv.read_record(&mut self.record) {
                Ok(false) => return Ok(false),
                Ok(true) => {
                    if !(self.record.len() == 1 && self.record[0].trim().is_empty()) {
                        return Ok(true);
                    }
                }
                Err(e) => {
                    let byte = e.position().map_or(self.byte(), |p| p.byte());
                    let message = match e.into_kind() {
                        csv::ErrorKind::Utf8 { .. } => "not UTF-8 text".to_string(),
                        csv::ErrorKind::Io(io) => return Err(OutputError::io(&self.path, io)),
                        other => format!("{other:?}"),
                    };
                    return Err(error_at(&self.path, byte, message));
                }
            }
        }
    }
}

/// One row of a [`CsvTableReader`].
pub struct Row<'a> {
    record: &'a csv::StringRecord,
    byte: u64,
    path: &'a Path,
    columns: &'a [String],
}

impl Row<'_> {
    pub fn len(&self) -> usize {
        self.record.len()
    }

    pub fn is_empty(&self) -> bool {
        self.record.is_empty()
    }

    /// Field `k` as written (not trimmed: record ids keep their spaces).
    pub fn field(&self, k: usize) -> &str {
        &self.record[k]
    }

    /// Refuse a row without as many fields as the header has columns.
    pub fn expect_columns(&self) -> Result<(), OutputError> {
        if self.record.len() == self.columns.len() {
            return Ok(());
        }
        Err(self.error(format!(
            "{} fields, expected {} ({})",
            self.record.len(),
            self.columns.len(),
            self.columns.join(",")
        )))
    }

    /// Field `k` as a number (surrounding spaces allowed), or an error naming its column.
    pub fn number(&self, k: usize) -> Result<f64, OutputError> {
        let raw = &self.record[k];
        raw.trim().parse().map_err(|_| {
            let col = self.columns.get(k).map_or("field", String::as_str);
            self.error(format!("{col} '{}' is not a number", escape_invisible(raw)))
        })
    }

    /// An error about this row, naming its line.
    pub fn error(&self, message: String) -> OutputError {
        error_at(self.path, self.byte, message)
    }
}

fn error_at(path: &Path, byte: u64, message: String) -> OutputError {
    OutputError::Parse {
        path: path.to_path_buf(),
        line: line_at(path, byte).unwrap_or(0),
        message,
    }
}

/// The 1-based line of the row the csv crate places at byte `offset`: line ends before it
/// (LF, CRLF or a lone CR), plus the blank lines the crate skipped from there.
fn line_at(path: &Path, offset: u64) -> Option<usize> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .ok()?
        .take(offset + 4096)
        .read_to_end(&mut bytes)
        .ok()?;
    let cut = (offset as usize).min(bytes.len());
    let blank = bytes[cut..]
        .iter()
        .take_while(|b| matches!(b, b'\r' | b'\n'))
        .count();
    Some(1 + line_ends(&bytes, cut + blank))
}

/// Line ends (LF, CRLF, lone CR) that end before `end` in `b`; a CR at `end - 1` is
/// judged by the byte after it.
fn line_ends(b: &[u8], end: usize) -> usize {
    (0..end)
        .filter(|&i| b[i] == b'\n' || (b[i] == b'\r' && b.get(i + 1) != Some(&b'\n')))
        .count()
}

/// What differs between a header and the expected columns, column by column.
pub fn header_difference(got: &[String], want: &[&str]) -> String {
    let shown = |cols: &mut dyn Iterator<Item = &str>| {
        cols.map(escape_invisible).collect::<Vec<_>>().join(",")
    };
    let mut diffs = Vec::new();
    for k in 0..got.len().max(want.len()) {
        match (got.get(k), want.get(k)) {
            (Some(g), Some(w)) if g == w => {}
            (Some(g), Some(w)) => diffs.push(format!(
                "column {} is '{}', not '{w}'",
                k + 1,
                escape_invisible(g)
            )),
            (None, Some(w)) => diffs.push(format!("column {} '{w}' is missing", k + 1)),
            (Some(g), None) => diffs.push(format!(
                "column {} '{}' is one too many",
                k + 1,
                escape_invisible(g)
            )),
            (None, None) => unreachable!("k < max of the two lengths"),
        }
    }
    format!(
        "header is '{}', expected '{}': {}",
        shown(&mut got.iter().map(String::as_str)),
        shown(&mut want.iter().copied()),
        diffs.join("; ")
    )
}

/// `s` with characters one cannot see escaped as `\u{..}`: controls, white space other
/// than the plain space, and the invisible format characters (BOM, zero-width and
/// direction marks) that a spreadsheet or a copy from a web page leaves in a header.
pub fn escape_invisible(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        let invisible = c.is_control()
            || (c.is_whitespace() && c != ' ')
            || matches!(c, '\u{ad}' | '\u{200b}'..='\u{200f}' | '\u{202a}'..='\u{202e}'
                | '\u{2060}'..='\u{2064}' | '\u{2066}'..='\u{2069}' | '\u{feff}');
        if invisible {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file's header, and each row's line and fields.
    type Read = (Vec<String>, Vec<(usize, Vec<String>)>);

    fn read_all(text: &[u8]) -> Result<Read, OutputError> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, text).unwrap();
        let mut r = CsvTableReader::open(&p, "a header")?;
        let header = r.header().to_vec();
        let mut rows = Vec::new();
        while let Some(row) = r.next_row()? {
            // The line as an error would name it.
            let line = match row.error(String::new()) {
                OutputError::Parse { line, .. } => line,
                other => panic!("{other}"),
            };
            rows.push((
                line,
                (0..row.len()).map(|k| row.field(k).to_string()).collect(),
            ));
        }
        Ok((header, rows))
    }

    #[test]
    fn bom_blank_lines_quotes_and_line_numbers() {
        // BOM, CRLF, a blank line, a line of spaces, a quoted field spanning two lines, a
        // lone-CR line end: every row is named by the line it starts on.
        let text = "\u{feff}a,b\r\n\r\n1,2\r\n   \r\n\"x\ny\",3\n4,5\r6,7\n";
        let (header, rows) = read_all(text.as_bytes()).unwrap();
        assert_eq!(header, ["a", "b"]);
        let got: Vec<(usize, Vec<&str>)> = rows
            .iter()
            .map(|(l, f)| (*l, f.iter().map(String::as_str).collect()))
            .collect();
        assert_eq!(
            got,
            vec![
                (3, vec!["1", "2"]),
                (5, vec!["x\ny", "3"]),
                (7, vec!["4", "5"]),
                (8, vec!["6", "7"]),
            ]
        );
        let e = read_all(b"\n\n").unwrap_err().to_string();
        assert!(e.contains(":1: file is empty: expected a header"), "{e}");
    }

    #[test]
    fn header_difference_escapes_what_cannot_be_seen() {
        let got = ["period_s".to_string(), "psa_g\u{200b}".to_string()];
        let m = header_difference(&got, &["period_s", "psa_g"]);
        assert_eq!(
            m,
            "header is 'period_s,psa_g\\u{200b}', expected 'period_s,psa_g': column 2 is 'psa_g\\u{200b}', not 'psa_g'"
        );
        let m = header_difference(&["a".into()], &["a", "b"]);
        assert!(m.ends_with("column 2 'b' is missing"), "{m}");
        let m = header_difference(&["a".into(), "b\tc".into()], &["a"]);
        assert!(m.ends_with("column 2 'b\\u{9}c' is one too many"), "{m}");
        assert_eq!(escape_invisible("é µ\u{a0}\u{feff}"), "é µ\\u{a0}\\u{feff}");
    }
}

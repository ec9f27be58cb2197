//! The reading skeleton every CSV reader shares (spectra.csv here, target files in
//! `design::target`): the csv crate over a file or any reader (a fuzz target, a test, an
//! archive member), a UTF-8 BOM before the header accepted (the crate strips it), blank
//! lines skipped, the header checked against the expected column names with a message that
//! shows the difference (invisible characters escaped), and errors that name the file and
//! the line.
//!
//! Line numbers: the csv crate's own `line()` does not count blank lines it skipped or
//! line ends inside quoted fields, so a row keeps its byte offset and the line is counted
//! from the bytes only when an error needs it (errors are rare, rows are many). The bytes
//! are those the reader has handed out since the row before the current one
//! ([`LineIndex`]): no file is opened twice, and memory stays bounded by a row and the
//! crate's read-ahead, however long the input.

use std::io::Read;
use std::path::{Path, PathBuf};

use super::OutputError;
use crate::units::LengthUnit;

/// The csv crate's read-ahead: a buffer this size is filled at a time.
const BUFFER: usize = 256 * 1024;

/// A CSV table being read: its header read and trimmed, rows on demand.
pub struct CsvTableReader<R: Read = std::fs::File> {
    path: PathBuf,
    csv: csv::Reader<Tracked<R>>,
    header: Vec<String>,
    header_line: usize,
    record: csv::StringRecord,
}

impl CsvTableReader<std::fs::File> {
    /// Open `path` and read its header (the first non-blank line); `expected` says what a
    /// header should be, for the message when the file is empty.
    pub fn open(path: &Path, expected: &str) -> Result<Self, OutputError> {
        let file = std::fs::File::open(path).map_err(|e| OutputError::io(path, e))?;
        Self::from_reader(path, file, expected)
    }
}

impl<R: Read> CsvTableReader<R> {
    /// Read a table from `reader` as [`open`](CsvTableReader::open) reads a file: `name`
    /// stands for the file in every message (`NAME:LINE: ...`).
    pub fn from_reader(name: &Path, reader: R, expected: &str) -> Result<Self, OutputError> {
        let csv = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .buffer_capacity(BUFFER)
            .from_reader(Tracked {
                inner: reader,
                index: LineIndex::default(),
            });
        let mut r = CsvTableReader {
            path: name.to_path_buf(),
            csv,
            header: Vec::new(),
            header_line: 0,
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
        // Counted now: the bytes before a later row are let go.
        r.header_line = r.index().line_at(r.byte());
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

    /// The length unit of a tidy file whose column names carry it: `unit_of(column)`
    /// gives a column's `<L>` (`sd_<L>` → `<L>`), the first that parses is the file's unit
    /// (metres where none does), and the header must then be `columns(unit)`
    /// ([`Self::expect_header`], with `hint`).
    pub fn expect_unit_header<C: AsRef<str>>(
        &self,
        unit_of: impl Fn(&str) -> Option<&str>,
        columns: impl FnOnce(LengthUnit) -> Vec<C>,
        hint: &str,
    ) -> Result<LengthUnit, OutputError> {
        let unit = self
            .header
            .iter()
            .find_map(|c| unit_of(c).and_then(|u| u.parse::<LengthUnit>().ok()))
            .unwrap_or(LengthUnit::M);
        let want = columns(unit);
        let want: Vec<&str> = want.iter().map(AsRef::as_ref).collect();
        self.expect_header(&want, hint)?;
        Ok(unit)
    }

    /// An error about the header line.
    pub fn header_error(&self, message: String) -> OutputError {
        OutputError::Parse {
            path: self.path.clone(),
            line: self.header_line,
            message,
        }
    }

    /// The next non-blank row, or `None` at the end of the file.
    pub fn next_row(&mut self) -> Result<Option<Row<'_>>, OutputError> {
        // No error will name a line before the row read last (this one's start is after it).
        let done = self.byte();
        self.csv.get_mut().index.forget_before(done);
        if !self.advance()? {
            return Ok(None);
        }
        Ok(Some(Row {
            record: &self.record,
            byte: self.byte(),
            path: &self.path,
            columns: &self.header,
            index: &self.csv.get_ref().index,
        }))
    }

    fn index(&self) -> &LineIndex {
        &self.csv.get_ref().index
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
                    return Err(error_at(&self.path, self.index(), byte, message));
                }
            }
        }
    }
}

/// The reader under the csv crate: hands bytes on and keeps them in its [`LineIndex`].
struct Tracked<R> {
    inner: R,
    index: LineIndex,
}

impl<R: Read> Read for Tracked<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.index.window.extend_from_slice(&buf[..n]);
        Ok(n)
    }
}

/// The bytes read from offset `base` on, and the line ends before `base`: enough to name
/// the line of any offset from `base` to what has been read.
#[derive(Default)]
struct LineIndex {
    window: Vec<u8>,
    base: u64,
    lines_before: usize,
}

impl LineIndex {
    /// Let go of the bytes before `offset`, counting their line ends. Only once they are
    /// most of the window (so each byte is moved O(1) times) and past a few KiB.
    fn forget_before(&mut self, offset: u64) {
        // Keep one byte at least: a CR at the cut is judged by the byte after it.
        let cut = usize::try_from(offset.saturating_sub(self.base))
            .unwrap_or(usize::MAX)
            .min(self.window.len().saturating_sub(1));
        if cut < 8192 || cut < self.window.len() / 2 {
            return;
        }
        self.lines_before += line_ends(&self.window, cut);
        self.window.drain(..cut);
        self.base += cut as u64;
    }

    /// The 1-based line of the row the csv crate places at byte `offset`: line ends before
    /// it (LF, CRLF or a lone CR), plus the blank lines the crate skipped from there.
    fn line_at(&self, offset: u64) -> usize {
        let cut = usize::try_from(offset.saturating_sub(self.base))
            .unwrap_or(usize::MAX)
            .min(self.window.len());
        let blank = self.window[cut..]
            .iter()
            .take_while(|b| matches!(b, b'\r' | b'\n'))
            .count();
        1 + self.lines_before + line_ends(&self.window, cut + blank)
    }
}

/// One row of a [`CsvTableReader`].
pub struct Row<'a> {
    record: &'a csv::StringRecord,
    byte: u64,
    path: &'a Path,
    columns: &'a [String],
    index: &'a LineIndex,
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

    /// The row's 1-based line in the file (for a message about it given later).
    pub fn line(&self) -> usize {
        self.index.line_at(self.byte)
    }

    /// An error about this row, naming its line.
    pub fn error(&self, message: String) -> OutputError {
        error_at(self.path, self.index, self.byte, message)
    }
}

fn error_at(path: &Path, index: &LineIndex, byte: u64, message: String) -> OutputError {
    OutputError::Parse {
        path: path.to_path_buf(),
        line: index.line_at(byte),
        message,
    }
}

/// Line ends (LF, CRLF, lone CR) that end before `end` in `b`; a CR at `end - 1` is
/// judged by the byte after it.
fn line_ends(b: &[u8], end: usize) -> usize {
    // memchr: this runs over every byte a reader hands out (forget_before), not only on
    // errors.
    memchr::memchr2_iter(b'\n', b'\r', &b[..end])
        .filter(|&i| b[i] == b'\n' || b.get(i + 1) != Some(&b'\n'))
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
        let from_file = rows_of(CsvTableReader::open(&p, "a header")?);
        // The same bytes through a reader, named as the file: the same rows, lines and
        // messages.
        let from_bytes = rows_of(CsvTableReader::from_reader(&p, text, "a header")?);
        match (&from_file, &from_bytes) {
            (Ok(a), Ok(b)) => assert_eq!(a, b),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            _ => panic!("file {from_file:?}, bytes {from_bytes:?}"),
        }
        from_file
    }

    /// A few bytes a read, as a pipe or a socket may hand them out.
    struct Trickle<'a>(&'a [u8], usize);

    impl std::io::Read for Trickle<'_> {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            self.1 += 1;
            let n = (1 + self.1 % 7).min(buf.len()).min(self.0.len());
            buf[..n].copy_from_slice(&self.0[..n]);
            self.0 = &self.0[n..];
            Ok(n)
        }
    }

    fn rows_of(mut r: CsvTableReader<impl std::io::Read>) -> Result<Read, OutputError> {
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
    fn lines_far_into_a_stream_are_counted_in_bounded_memory() {
        // 1.3 MB of rows with every line end, blank lines and quoted line ends, read a few
        // bytes at a time: every row is named by the line it starts on (counted here as
        // the text is built), while the bytes kept stay within a few read-aheads.
        let mut text = String::from("a,b\n");
        let mut line = 2;
        let mut want = Vec::new();
        for i in 0..30_000 {
            let end = ["\n", "\r\n", "\r"][i % 3];
            if i % 7 == 0 {
                text.push_str("\r\n\n");
                line += 2;
            }
            want.push(line);
            if i % 13 == 0 {
                text.push_str(&format!("\"p\r\nq\",{i}{end}"));
                line += 2;
            } else {
                text.push_str(&format!("{i},{:x<40}{end}", "x"));
                line += 1;
            }
        }
        let mut r =
            CsvTableReader::from_reader(Path::new("s.csv"), Trickle(text.as_bytes(), 0), "h")
                .unwrap();
        let mut got = Vec::new();
        let mut most = 0;
        let mut k = 0;
        while let Some(row) = r.next_row().unwrap() {
            // Every 37th row (counting a line costs the bytes kept): a miscount at a cut
            // shifts every line after it.
            if k % 37 == 0 {
                match row.error(String::new()) {
                    OutputError::Parse { line, .. } => got.push(line),
                    other => panic!("{other}"),
                }
            }
            k += 1;
            most = most.max(row.index.window.len());
        }
        let want: Vec<usize> = want.into_iter().step_by(37).collect();
        assert_eq!(got, want);
        assert!(text.len() > 4 * BUFFER, "{}", text.len());
        assert!(most <= 3 * BUFFER, "{most} bytes kept");
        // An error on the last line of a long stream names it.
        let bad = format!("{text}1,\"x\"y\"\n");
        let mut r = CsvTableReader::from_reader(Path::new("s.csv"), bad.as_bytes(), "h").unwrap();
        let mut last = None;
        while let Some(row) = r.next_row().unwrap() {
            last = Some(row.number(1).map(|_| ()).map_err(|e| e.to_string()));
        }
        let e = last.unwrap().unwrap_err();
        assert!(e.starts_with(&format!("s.csv:{line}: b ")), "{e}");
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

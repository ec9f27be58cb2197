//! What a file that is not an acceleration record is, so that a run can say so and count it.
//!
//! [`read_bytes`](super::read_bytes) asks, in order: [`by_name`] (names that never hold a
//! record), then, unless `--format` forces a reader, [`by_bytes`] (compressed, binary, UTF-16),
//! [`own_output`] (quakespec's own CSV files), the sniffers, and last [`by_content`] for what
//! no sniffer recognized. [`companion`] catches the velocity/displacement files that look like
//! a record format but are not acceleration. Each [`NotRecord`] says what the file is, what
//! quakespec reads instead and which option would help.

use std::fmt;
use std::path::Path;

use super::{Format, peer_at2, smc, text_lines};

/// Why a file is not an acceleration record. `Display` is the message for the user;
/// [`NotRecord::label`] a short name to count by.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NotRecord {
    /// A velocity or displacement series (PEER .VT2/.DT2, SMC types 3-5) beside the record.
    Companion {
        format: Format,
        quantity: &'static str,
    },
    /// PEER's `*_SearchResults.csv`, the table of a download's records.
    PeerSearchResults,
    /// README, Markdown, reStructuredText.
    Documentation,
    /// JSON.
    Json,
    /// A CSV file quakespec writes (spectra.csv, records.csv, suite.csv, ...).
    OwnOutput { file: &'static str },
    /// A table whose header names other columns than a record's.
    Table { columns: Vec<String> },
    /// A header line and no numeric data below it.
    HeaderOnly { header: String },
    /// Numeric lines with more columns than a record's two.
    NumericColumns { columns: usize, line: usize },
    /// Two numeric columns whose first is not increasing time.
    TwoColumnsNoTime { line: usize },
    /// Numeric columns after more header lines than the text sniffer allows.
    LongHeader { header_lines: usize },
    /// Compressed data or an archive where a plain file was expected.
    Compressed { kind: &'static str },
    /// A spreadsheet or office document.
    Spreadsheet,
    /// Binary data; `kind` when the first bytes tell what it is.
    Binary { kind: Option<&'static str> },
    /// UTF-16 text (Windows "Unicode").
    Utf16,
    /// Words, not numbers.
    Prose,
    /// Nothing here recognizes it.
    Unrecognized { first_line: String },
}

impl NotRecord {
    /// A short name for counting ("3 not records: 2 companion, 1 documentation").
    pub fn label(&self) -> &'static str {
        match self {
            NotRecord::Companion { .. } => "companion",
            NotRecord::PeerSearchResults => "peer-search-results",
            NotRecord::Documentation => "documentation",
            NotRecord::Json => "json",
            NotRecord::OwnOutput { .. } => "quakespec-output",
            NotRecord::Table { .. } => "table",
            NotRecord::HeaderOnly { .. } => "header-only",
            NotRecord::NumericColumns { .. } => "numeric-columns",
            NotRecord::TwoColumnsNoTime { .. } => "no-time-column",
            NotRecord::LongHeader { .. } => "long-header",
            NotRecord::Compressed { .. } => "compressed",
            NotRecord::Spreadsheet => "spreadsheet",
            NotRecord::Binary { .. } => "binary",
            NotRecord::Utf16 => "utf-16",
            NotRecord::Prose => "prose",
            NotRecord::Unrecognized { .. } => "unrecognized",
        }
    }
}

/// What quakespec reads, for the messages.
const READS: &str = "quakespec reads PEER AT2, COSMOS V2, CSMIP V2, SMC, K-NET/KiK-net and \
                     text with two columns (time, acceleration) or one (acceleration, with \
                     --dt and --units)";

impl fmt::Display for NotRecord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NotRecord::Companion { format, quantity } => {
                let beside = match format {
                    Format::PeerAt2 => "PEER's .VT2/.DT2 companion of an .AT2",
                    Format::Smc => "the SMC companion of an accelerogram",
                    _ => "a companion of an acceleration record",
                };
                write!(
                    f,
                    "a {quantity} time series ({beside}), not acceleration: quakespec reads the \
                     acceleration file beside it"
                )
            }
            NotRecord::PeerSearchResults => f.write_str(
                "PEER's search-results table (_SearchResults.csv), not a record: the records \
                 are the .AT2 files beside it",
            ),
            NotRecord::Documentation => {
                f.write_str("documentation (README, Markdown), not a record")
            }
            NotRecord::Json => write!(f, "JSON, not a record: {READS}"),
            NotRecord::OwnOutput { file } => write!(
                f,
                "quakespec's own output ({file}), not a record: do not give an output folder \
                 as an input"
            ),
            NotRecord::Table { columns } => write!(
                f,
                "a table with columns {}, not a record: {READS}",
                list(columns)
            ),
            NotRecord::HeaderOnly { header } => write!(
                f,
                "a header line ('{}') with no numeric data below it: an empty export? A record \
                 needs its samples, one line each, below the header",
                clip(header)
            ),
            NotRecord::NumericColumns { columns, line } => write!(
                f,
                "{columns} numeric columns (line {line}), not a record: quakespec reads two \
                 columns (time, acceleration) or one (acceleration, with --dt and --units); \
                 keep the time and the one component you want. If the file writes decimal \
                 commas with commas between columns, separate the columns with ';' or tabs"
            ),
            NotRecord::TwoColumnsNoTime { line } => write!(
                f,
                "two numeric columns but the first does not increase (line {line}), so it is \
                 not time: quakespec reads (time, acceleration); for one column of \
                 acceleration give a file of that column with --dt and --units"
            ),
            NotRecord::LongHeader { header_lines } => write!(
                f,
                "numeric columns after {header_lines} header lines, more than a text record's \
                 10: if it is a record, force the reader with --format text2 (or text1)"
            ),
            NotRecord::Compressed { kind } => write!(
                f,
                "{kind} data, not a plain record file: give the file itself as an input \
                 (quakespec reads .gz, .zip, .tar and .tar.gz/.tgz inputs directly), or \
                 extract it first"
            ),
            NotRecord::Spreadsheet => f.write_str(
                "a spreadsheet or office document, not a record: save the sheet as CSV (two \
                 columns: time, acceleration)",
            ),
            NotRecord::Binary { kind } => match kind {
                Some(k) => write!(f, "{k}, not a record: {READS}"),
                None => write!(f, "binary data, not text: {READS}"),
            },
            NotRecord::Utf16 => f.write_str(
                "UTF-16 text (Windows \"Unicode\"): save it as UTF-8 or ASCII text and give \
                 that file",
            ),
            NotRecord::Prose => write!(f, "prose (words, not numbers), not a record: {READS}"),
            NotRecord::Unrecognized { first_line } => write!(
                f,
                "no reader recognizes this content (first line '{}'): {READS}; if it is one of \
                 these, force the reader with --format",
                clip(first_line)
            ),
        }
    }
}

fn clip(s: &str) -> String {
    const MAX: usize = 60;
    let t = s.trim();
    match t.char_indices().nth(MAX) {
        Some((i, _)) => format!("{}...", &t[..i]),
        None => t.to_string(),
    }
}

fn list(columns: &[String]) -> String {
    const MAX: usize = 6;
    let shown: Vec<String> = columns.iter().take(MAX).map(|c| clip(c)).collect();
    let more = columns.len().saturating_sub(MAX);
    if more > 0 {
        format!("{} and {more} more", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

/// Names that never hold an acceleration record. Checked even when `--format` forces a
/// reader, so a forced run over a PEER download does not fail on its .VT2 files.
pub fn by_name(source: &Path) -> Option<NotRecord> {
    let name = super::own_file_name(source)?.to_ascii_lowercase();
    let ext = name.rsplit_once('.').map_or("", |(_, e)| e);
    if name.ends_with("_searchresults.csv") {
        return Some(NotRecord::PeerSearchResults);
    }
    if name.starts_with("readme") || matches!(ext, "md" | "markdown" | "rst") {
        return Some(NotRecord::Documentation);
    }
    match ext {
        "json" | "geojson" => Some(NotRecord::Json),
        "vt2" => Some(NotRecord::Companion {
            format: Format::PeerAt2,
            quantity: "velocity",
        }),
        "dt2" => Some(NotRecord::Companion {
            format: Format::PeerAt2,
            quantity: "displacement",
        }),
        "xlsx" | "xlsm" | "xls" | "ods" | "numbers" | "docx" | "doc" | "odt" => {
            Some(NotRecord::Spreadsheet)
        }
        _ => None,
    }
}

/// Bytes a sniffer looks at to tell binary from text.
const BINARY_SNIFF: usize = 8192;

/// Compressed, binary or UTF-16 content, from the first bytes.
pub fn by_bytes(bytes: &[u8]) -> Option<NotRecord> {
    let magic: [(&[u8], NotRecord); 12] = [
        (b"\x1f\x8b", NotRecord::Compressed { kind: "gzip" }),
        (b"PK\x03\x04", NotRecord::Compressed { kind: "zip" }),
        (b"PK\x05\x06", NotRecord::Compressed { kind: "zip" }),
        (b"BZh", NotRecord::Compressed { kind: "bzip2" }),
        (b"\xfd7zXZ\x00", NotRecord::Compressed { kind: "xz" }),
        (
            b"7z\xbc\xaf\x27\x1c",
            NotRecord::Compressed { kind: "7-zip" },
        ),
        (b"\x28\xb5\x2f\xfd", NotRecord::Compressed { kind: "zstd" }),
        (b"\xd0\xcf\x11\xe0", NotRecord::Spreadsheet),
        (b"%PDF", binary("a PDF document")),
        (b"\x89PNG", binary("a PNG image")),
        (b"\xff\xd8\xff", binary("a JPEG image")),
        (b"\x7fELF", binary("a program (ELF)")),
    ];
    if let Some((_, reason)) = magic.into_iter().find(|(m, _)| bytes.starts_with(m)) {
        return Some(reason);
    }
    if bytes.get(257..262) == Some(b"ustar") {
        return Some(NotRecord::Compressed { kind: "tar" });
    }
    let head = &bytes[..bytes.len().min(BINARY_SNIFF)];
    if head.starts_with(b"\xff\xfe") || head.starts_with(b"\xfe\xff") {
        return Some(NotRecord::Utf16);
    }
    let nuls = head.iter().filter(|&&b| b == 0).count();
    // ASCII text in UTF-16 without a byte-order mark: every other byte is NUL.
    if head.len() >= 4 && nuls * 5 >= head.len() * 2 {
        let odd = head.iter().skip(1).step_by(2).filter(|&&b| b == 0).count();
        let even = head.iter().step_by(2).filter(|&&b| b == 0).count();
        if odd.max(even) * 10 >= head.len() / 2 * 9 {
            return Some(NotRecord::Utf16);
        }
    }
    // Text has no NUL and few control characters (tab, line ends, form feed and DOS's
    // end-of-file mark are text).
    let control = head
        .iter()
        .filter(|&&b| b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r' | 0x0c | 0x1a))
        .count();
    (nuls > 0 || control * 100 > head.len()).then_some(NotRecord::Binary { kind: None })
}

fn binary(kind: &'static str) -> NotRecord {
    NotRecord::Binary { kind: Some(kind) }
}

/// quakespec's own CSV outputs, by their header line (see src/output, stats.rs, scale.rs and
/// design/target.rs for the writers). Checked before sniffing: a design target
/// (`period_s,psa_g`) has the shape of a two-column record.
pub fn own_output(text: &str) -> Option<NotRecord> {
    let first = text_lines(text).find(|l| !l.trim().is_empty())?.trim();
    let file = if first.starts_with("record,damping,period_s,") {
        "spectra.csv"
    } else if first.starts_with("record,source,format,component,pair,npts,")
        // records.csv as quakespec 0.1 wrote it before pairs.
        || first.starts_with("record,source,format,component,npts,")
    {
        "records.csv"
    } else if first.starts_with("pair,h1,h2,damping,period_s,") {
        "rotd.csv"
    } else if first.starts_with("pair,h1,h2,damping,gmroti50_angle_deg,") {
        "pairs.csv"
    } else if first.starts_with("damping,period_s,measure,count,") {
        "suite.csv"
    } else if first.starts_with("damping,period_s,sd_") {
        "a per-record spectra file"
    } else if first.starts_with("period_s,frequency_hz,damping,") {
        "a tripartite plot's data"
    } else if first.starts_with("record,damping,scale_factor") {
        "scale_factors.csv"
    } else if first == "period_s,psa_g" {
        "a design target spectrum"
    } else {
        return None;
    };
    Some(NotRecord::OwnOutput { file })
}

/// A velocity/displacement file in a record format (sniffed or forced).
pub fn companion(format: Format, text: &str) -> Option<NotRecord> {
    let quantity = match format {
        Format::PeerAt2 => peer_at2::companion(text),
        Format::Smc => smc::companion(text),
        _ => None,
    }?;
    Some(NotRecord::Companion { format, quantity })
}

/// Lines [`by_content`] looks at.
const CONTENT_LINES: usize = 200;

/// What a text no sniffer recognized is.
pub fn by_content(text: &str) -> NotRecord {
    let trimmed = text.trim_start();
    if (trimmed.starts_with('{') || trimmed.starts_with('['))
        && matches!(text.trim_end().chars().last(), Some('}' | ']'))
    {
        return NotRecord::Json;
    }
    let lines: Vec<(usize, &str)> = text_lines(text)
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .take(CONTENT_LINES)
        .collect();
    let Some(&(_, first)) = lines.first() else {
        return NotRecord::Unrecognized {
            first_line: String::new(),
        };
    };
    let style = super::text::style(text);
    let data: Vec<(usize, &str)> = lines
        .iter()
        .copied()
        .filter(|(_, l)| !super::text::is_comment(l))
        .collect();
    let numeric: Vec<(usize, usize, Option<f64>)> = data
        .iter()
        .filter_map(|&(i, l)| {
            let fs = super::text::numeric_fields(l, style)?;
            Some((i + 1, fs.len(), fs.first().copied()))
        })
        .collect();
    if let Some(&(line, columns, _)) = numeric.first() {
        let header_lines = data.iter().take_while(|(i, _)| i + 1 < line).count();
        let same = numeric.iter().filter(|(_, c, _)| *c == columns).count();
        if same * 10 >= numeric.len() * 9 {
            if columns >= 3 {
                return NotRecord::NumericColumns { columns, line };
            }
            if header_lines > 10 {
                return NotRecord::LongHeader { header_lines };
            }
            if columns == 2
                && let Some(w) = numeric.windows(2).find(|w| match (w[0].2, w[1].2) {
                    (Some(a), Some(b)) => b.partial_cmp(&a) != Some(std::cmp::Ordering::Greater),
                    _ => true,
                })
            {
                return NotRecord::TwoColumnsNoTime { line: w[1].0 };
            }
        }
    }
    let delimited = |l: &str| -> Vec<String> {
        let sep = [',', ';', '\t']
            .into_iter()
            .max_by_key(|c| l.matches(*c).count())
            .filter(|c| l.contains(*c));
        match sep {
            Some(c) => l.split(c).map(|f| f.trim().to_string()).collect(),
            None => vec![l.trim().to_string()],
        }
    };
    if numeric.is_empty() && data.len() == 1 {
        let header = data[0].1;
        if delimited(header).len() >= 2 {
            return NotRecord::HeaderOnly {
                header: header.trim().to_string(),
            };
        }
    }
    if numeric.is_empty() && data.len() >= 2 {
        let columns = delimited(data[0].1);
        let same = data[1..]
            .iter()
            .filter(|(_, l)| delimited(l).len() == columns.len())
            .count();
        if columns.len() >= 2 && same * 2 >= data.len() - 1 {
            return NotRecord::Table { columns };
        }
    }
    let (letters, visible) = lines
        .iter()
        .flat_map(|(_, l)| l.chars())
        .filter(|c| !c.is_whitespace())
        .fold((0usize, 0usize), |(a, n), c| {
            (a + usize::from(c.is_alphabetic()), n + 1)
        });
    if letters * 2 >= visible {
        return NotRecord::Prose;
    }
    NotRecord::Unrecognized {
        first_line: first.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_are_never_records() {
        let by = |n: &str| by_name(Path::new(n)).map(|r| r.label());
        assert_eq!(by("d/README"), Some("documentation"));
        assert_eq!(by("d/readme.txt"), Some("documentation"));
        assert_eq!(by("SOURCES.md"), Some("documentation"));
        assert_eq!(by("a.zip!x/meta.json"), Some("json"));
        assert_eq!(by("RSN6_IMPVALL.I_I-ELC180.VT2"), Some("companion"));
        assert_eq!(by("RSN6_IMPVALL.I_I-ELC180.DT2"), Some("companion"));
        assert_eq!(by("x/_SearchResults.csv"), Some("peer-search-results"));
        assert_eq!(
            by("PEERNGARecords_SearchResults.csv"),
            Some("peer-search-results")
        );
        assert_eq!(by("book.xlsx"), Some("spreadsheet"));
        assert_eq!(by("a.zip!README.txt"), Some("documentation"));
        assert_eq!(by("RSN6.AT2"), None);
        assert_eq!(by("x.csv"), None);
    }

    #[test]
    fn bytes_that_are_not_text() {
        let by = |b: &[u8]| by_bytes(b).map(|r| r.to_string());
        assert!(
            by(b"\x1f\x8b\x08\x00rest")
                .unwrap()
                .starts_with("gzip data")
        );
        assert!(by(b"PK\x03\x04rest").unwrap().starts_with("zip data"));
        assert!(by(b"%PDF-1.4\n").unwrap().starts_with("a PDF document"));
        assert_eq!(by_bytes(b"\xff\xfe0\x00,\x001\x00"), Some(NotRecord::Utf16));
        assert_eq!(by_bytes(b"0\x00,\x001\x00\n\x00"), Some(NotRecord::Utf16));
        assert_eq!(
            by_bytes(b"\x00\x01\x02\x03\x04binary"),
            Some(NotRecord::Binary { kind: None })
        );
        let mut tar = vec![b'x'; 600];
        tar[257..262].copy_from_slice(b"ustar");
        assert_eq!(by_bytes(&tar), Some(NotRecord::Compressed { kind: "tar" }));
        // Text, Latin-1 comments, CR-only line ends and DOS's EOF mark are text.
        assert_eq!(by_bytes(b"time,acc (g)\r0,1\r0.01,2\r\x1a"), None);
        assert_eq!(by_bytes(b"# Stati\xf3n\n0 1\n"), None);
    }

    #[test]
    fn own_outputs_by_header() {
        let own = |t: &str| own_output(t).map(|r| r.to_string());
        assert!(
            own("record,damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g\nx,0.05,0.1,1,2,3,4,5\n")
                .unwrap()
                .contains("spectra.csv")
        );
        assert!(
            own("record,source,format,component,npts,dt_s\n")
                .unwrap()
                .contains("records")
        );
        assert!(
            own("damping,period_s,measure,count,mean\n")
                .unwrap()
                .contains("suite.csv")
        );
        assert!(
            own("period_s,psa_g\n0.1,0.5\n0.2,0.6\n")
                .unwrap()
                .contains("design target")
        );
        assert_eq!(own("time,acc (g)\n0,1\n0.01,2\n"), None);
    }

    #[test]
    fn content_kinds() {
        assert_eq!(by_content("{\"a\": [1, 2]}\n"), NotRecord::Json);
        assert_eq!(
            by_content("time,acc (g)\n"),
            NotRecord::HeaderOnly {
                header: "time,acc (g)".into()
            }
        );
        assert_eq!(
            by_content("t,x,y\n0,1,2\n0.01,3,4\n"),
            NotRecord::NumericColumns {
                columns: 3,
                line: 2
            }
        );
        assert_eq!(
            by_content("1,2\n3,4\n2,5\n"),
            NotRecord::TwoColumnsNoTime { line: 3 }
        );
        assert_eq!(
            by_content(&("h\n".repeat(12) + "0,1\n0.01,2\n")),
            NotRecord::LongHeader { header_lines: 12 }
        );
        assert_eq!(
            by_content("station,lat,lon\nABC,41.0,142.5\nDEF,40.1,141.9\n"),
            NotRecord::Table {
                columns: vec!["station".into(), "lat".into(), "lon".into()]
            }
        );
        assert_eq!(
            by_content("This is a README.\nIt has words, and 2 numbers 3.\n"),
            NotRecord::Prose
        );
        assert!(matches!(
            by_content("&&& 1 ** 2\n"),
            NotRecord::Unrecognized { .. }
        ));
    }

    #[test]
    fn every_reason_says_what_to_do() {
        // Each message names what the file is and what quakespec reads or which option helps.
        let reasons = [
            by_content("time,acc (g)\n"),
            by_content("t,x,y\n0,1,2\n0.01,3,4\n"),
            by_bytes(b"\x1f\x8b\x08").unwrap(),
            by_bytes(b"\x00\x01\x02junk").unwrap(),
            by_content("Some prose here.\nMore words.\n"),
        ];
        let wants = [
            "below the header",
            "two columns (time, acceleration)",
            ".gz, .zip",
            "quakespec reads PEER AT2",
            "quakespec reads PEER AT2",
        ];
        for (r, want) in reasons.iter().zip(wants) {
            assert!(r.to_string().contains(want), "{r}");
        }
    }
}

//! Ground-motion records: one validated [`Record`] in SI units, whatever file it came from.
//!
//! Each format has its own file with a `sniff(text) -> bool` that recognizes the format from
//! the content and a `read(path, text, opts) -> Result<Vec<Record>, ReadError>`. A file can
//! hold several channels (CSMIP V2), so readers return a list.

pub mod cosmos_v2;
pub mod csmip_v2;
pub mod ground;
pub mod knet;
pub mod peer_at2;
pub mod smc;
pub mod text;

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::units::AccelUnit;

/// Record file formats quakespec reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    PeerAt2,
    CosmosV2,
    CsmipV2,
    Smc,
    Knet,
    /// Two-column time/acceleration text or CSV.
    Text2,
    /// Single-column text, needs `--dt` and `--units`.
    Text1,
}

impl Format {
    pub const ALL: [Format; 7] = [
        Format::PeerAt2,
        Format::CosmosV2,
        Format::CsmipV2,
        Format::Smc,
        Format::Knet,
        Format::Text2,
        Format::Text1,
    ];

    /// Name used on the command line (`--format`) and in `records.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Format::PeerAt2 => "peer-at2",
            Format::CosmosV2 => "cosmos-v2",
            Format::CsmipV2 => "csmip-v2",
            Format::Smc => "smc",
            Format::Knet => "knet",
            Format::Text2 => "text2",
            Format::Text1 => "text1",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        let alias = match t.as_str() {
            "at2" | "peer" => Some(Format::PeerAt2),
            "cosmos" | "v2c" => Some(Format::CosmosV2),
            "csmip" | "dmg" | "v2" => Some(Format::CsmipV2),
            "kiknet" | "k-net" => Some(Format::Knet),
            "csv" | "txt" | "text" => Some(Format::Text2),
            "single" | "column" => Some(Format::Text1),
            _ => None,
        };
        alias
            .or_else(|| Format::ALL.into_iter().find(|f| f.name() == t))
            .ok_or_else(|| {
                let names: Vec<_> = Format::ALL.iter().map(|f| f.name()).collect();
                format!("unknown format '{s}': use one of {}", names.join(", "))
            })
    }
}

/// Header facts worth keeping; every field optional because formats differ in what they say.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordMeta {
    pub event: Option<String>,
    pub station: Option<String>,
    /// The units the file itself states for its values (verbatim-ish, for the user).
    pub stated_units: Option<String>,
    /// Peak acceleration stated in the header, converted to m/s², when the header gives one.
    pub stated_peak_mps2: Option<f64>,
}

/// One validated acceleration time series, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Unique within a run (see [`record_id`]).
    pub id: String,
    pub source: PathBuf,
    pub format: Format,
    /// Component or channel as the file names it (e.g. "180", "NS", "Chan 1: 360 Deg").
    pub component: Option<String>,
    pub dt_s: f64,
    pub accel_mps2: Vec<f64>,
    pub meta: RecordMeta,
}

impl Record {
    pub fn npts(&self) -> usize {
        self.accel_mps2.len()
    }

    /// Duration covered by the samples, (npts − 1)·dt.
    pub fn duration_s(&self) -> f64 {
        (self.npts().saturating_sub(1)) as f64 * self.dt_s
    }

    pub fn pga_mps2(&self) -> f64 {
        self.accel_mps2.iter().fold(0.0_f64, |m, a| m.max(a.abs()))
    }

    /// Validate invariants every reader must give: dt > 0 and finite, at least 2 samples,
    /// every value finite. Readers call this last.
    pub fn validate(&self) -> Result<(), ReadError> {
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return Err(ReadError::new(
                &self.source,
                None,
                format!(
                    "time step dt = {} s: it must be a positive number",
                    self.dt_s
                ),
            ));
        }
        if self.accel_mps2.len() < 2 {
            return Err(ReadError::new(
                &self.source,
                None,
                format!(
                    "record has {} sample(s): at least 2 are needed",
                    self.accel_mps2.len()
                ),
            ));
        }
        if let Some(i) = self.accel_mps2.iter().position(|a| !a.is_finite()) {
            return Err(ReadError::new(
                &self.source,
                None,
                format!(
                    "sample {} is {}: values must be finite",
                    i + 1,
                    self.accel_mps2[i]
                ),
            ));
        }
        Ok(())
    }
}

/// A record file that could not be read. `line` is 1-based when known.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ReadError {
    pub path: PathBuf,
    pub line: Option<usize>,
    pub message: String,
}

impl ReadError {
    pub fn new(path: &Path, line: Option<usize>, message: impl Into<String>) -> Self {
        ReadError {
            path: path.to_path_buf(),
            line,
            message: message.into(),
        }
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}: {}", self.path.display(), l, self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

/// What the user said about files whose headers do not say it themselves.
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    /// `--format`: skip sniffing.
    pub format: Option<Format>,
    /// `--dt`: time step for single-column text.
    pub dt_s: Option<f64>,
    /// `--units`: units of text files whose header does not state them.
    pub units: Option<AccelUnit>,
}

/// Outcome of trying to read one file.
#[derive(Debug)]
pub enum FileOutcome {
    Records(Vec<Record>),
    /// No reader recognized the content.
    Unrecognized,
    Failed(ReadError),
}

/// Sniff a file's format from its content, first match wins. The order goes from the most
/// specific signatures to the loosest (text).
pub fn sniff(text: &str) -> Option<Format> {
    if peer_at2::sniff(text) {
        Some(Format::PeerAt2)
    } else if cosmos_v2::sniff(text) {
        Some(Format::CosmosV2)
    } else if csmip_v2::sniff(text) {
        Some(Format::CsmipV2)
    } else if smc::sniff(text) {
        Some(Format::Smc)
    } else if knet::sniff(text) {
        Some(Format::Knet)
    } else if text::sniff_two_column(text) {
        Some(Format::Text2)
    } else if text::sniff_one_column(text) {
        Some(Format::Text1)
    } else {
        None
    }
}

/// Read one file: sniff (unless `opts.format`), then parse. Ids are the base ids of
/// [`record_id`]; [`make_ids_unique`] settles collisions across a run.
pub fn read_file(path: &Path, opts: &ReadOptions) -> FileOutcome {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            return FileOutcome::Failed(ReadError::new(path, None, format!("cannot read: {e}")));
        }
    };
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return FileOutcome::Failed(ReadError::new(path, None, "file is empty"));
    }
    // Strong-motion files are ASCII; tolerate stray Latin-1 bytes in comments.
    let text = String::from_utf8(bytes)
        .unwrap_or_else(|e| e.into_bytes().iter().map(|&b| b as char).collect());
    let format = match opts.format.or_else(|| sniff(&text)) {
        Some(f) => f,
        None => return FileOutcome::Unrecognized,
    };
    let result = match format {
        Format::PeerAt2 => peer_at2::read(path, &text, opts),
        Format::CosmosV2 => cosmos_v2::read(path, &text, opts),
        Format::CsmipV2 => csmip_v2::read(path, &text, opts),
        Format::Smc => smc::read(path, &text, opts),
        Format::Knet => knet::read(path, &text, opts),
        Format::Text2 => text::read_two_column(path, &text, opts),
        Format::Text1 => text::read_one_column(path, &text, opts),
    };
    match result.and_then(|recs| {
        for r in &recs {
            r.validate()?;
        }
        Ok(recs)
    }) {
        Ok(recs) => FileOutcome::Records(recs),
        Err(e) => FileOutcome::Failed(e),
    }
}

/// Extensions that only name the format and are dropped from the id. K-NET component
/// extensions (.NS, .EW2, ...) are kept: they tell the channels of a station apart.
const FORMAT_EXTENSIONS: [&str; 6] = ["at2", "v2", "v2c", "smc", "csv", "txt"];

/// Record id: the file name without its folder, minus an extension that only names the
/// format; `channel` (1-based, in file order) is appended as `_<n>` for multi-channel files.
pub fn record_id(path: &Path, channel: Option<usize>) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    let mut base = name.as_str();
    // Strip format extensions repeatedly: "A-CAT090.AT2.smc" -> "A-CAT090".
    while let Some((stem, ext)) = base.rsplit_once('.') {
        if !stem.is_empty() && FORMAT_EXTENSIONS.contains(&ext.to_ascii_lowercase().as_str()) {
            base = stem;
        } else {
            break;
        }
    }
    match channel {
        Some(n) => format!("{base}_{n}"),
        None => base.to_string(),
    }
}

/// Make ids unique within a run, in order: a repeated id gets `~2`, `~3`, ...
pub fn make_ids_unique(ids: &mut HashMap<String, usize>, id: &str) -> String {
    let count = ids.entry(id.to_string()).or_insert(0);
    *count += 1;
    if *count == 1 {
        id.to_string()
    } else {
        let new = format!("{id}~{count}");
        ids.insert(new.clone(), 1);
        new
    }
}

/// Expand inputs: files as given, directories walked recursively (sorted, so runs are
/// reproducible). Hidden files are skipped.
pub fn collect_inputs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, ReadError> {
    let mut out = Vec::new();
    for input in inputs {
        let meta = std::fs::metadata(input)
            .map_err(|e| ReadError::new(input, None, format!("cannot open input: {e}")))?;
        if meta.is_dir() {
            walk(input, &mut out)?;
        } else {
            out.push(input.clone());
        }
    }
    Ok(out)
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), ReadError> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| ReadError::new(dir, None, format!("cannot list directory: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for p in entries {
        let hidden = p
            .file_name()
            .map(|n| n.to_string_lossy().starts_with('.'))
            .unwrap_or(false);
        if hidden {
            continue;
        }
        if p.is_dir() {
            walk(&p, out)?;
        } else if !is_known_non_record(&p) {
            out.push(p);
        }
    }
    Ok(())
}

/// Documentation that sits beside records in a data folder (SOURCES.md, README) is not a
/// record and not worth a "skipped" line.
fn is_known_non_record(p: &Path) -> bool {
    matches!(
        p.extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .as_deref(),
        Some("md") | Some("json") | Some("gz") | Some("zip")
    )
}

/// Parse a Fortran-style fixed-width field ("  .0100", "1.1365572E-02", "-5.7981615D-03").
/// Blank fields are `None`.
pub fn parse_fortran_f64(field: &str) -> Option<Result<f64, String>> {
    let t = field.trim_ascii();
    if t.is_empty() {
        return None;
    }
    // Fortran's D exponent; most files have none, so allocate only when there is one.
    let parsed = if t.bytes().any(|b| b == b'D' || b == b'd') {
        t.replace(['D', 'd'], "E").parse::<f64>()
    } else {
        t.parse::<f64>()
    };
    Some(parsed.map_err(|_| format!("'{t}' is not a number")))
}

/// Split a line into fixed-width fields of `width` characters (values can touch in
/// Fortran formats, so whitespace splitting is wrong). Trailing partial field included.
pub fn fixed_width_fields(line: &str, width: usize) -> impl Iterator<Item = &str> {
    let line = line.trim_end_matches(['\r', '\n']);
    (0..line.len().div_ceil(width)).map(move |i| {
        let start = i * width;
        let end = (start + width).min(line.len());
        line.get(start..end).unwrap_or("")
    })
}

/// Parse one numeric field that sits on 1-based line `line`: it must be a number and finite.
/// `what` names the value in messages ("acceleration value", "real-header #62").
/// `what` names the value for the error message; it is only formatted on error (this runs
/// once per sample, millions of times a suite).
pub fn parse_value(
    path: &Path,
    line: usize,
    field: &str,
    what: &dyn fmt::Display,
) -> Result<f64, ReadError> {
    match parse_fortran_f64(field) {
        None => Err(ReadError::new(
            path,
            Some(line),
            format!("{what} is blank where a number was expected"),
        )),
        Some(Err(e)) => Err(ReadError::new(
            path,
            Some(line),
            format!("{what}: {e}; the line must hold numbers only"),
        )),
        Some(Ok(v)) if !v.is_finite() => Err(ReadError::new(
            path,
            Some(line),
            format!(
                "{what} is {}: every value must be a finite number",
                field.trim()
            ),
        )),
        Some(Ok(v)) => Ok(v),
    }
}

/// Layout of a Fortran edit descriptor such as `(8f10.6)`: `per_line` fields of `width`
/// characters on each full line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FixedLayout {
    pub per_line: usize,
    pub width: usize,
}

/// Parse the layout out of a Fortran format as record headers state it: `(8f10.6)`,
/// `Format=(1E15.6)`, `(10I8)`, `(1p5e15.7)`, `5(es14.7e1)`. `None` when there is no
/// recognizable descriptor.
pub fn parse_fortran_format(s: &str) -> Option<FixedLayout> {
    // "units=cm/sec2(04),Format=(1E15.6)": the format is what follows "Format".
    let s = match s.to_ascii_lowercase().rfind("format") {
        Some(p) => &s[p..],
        None => s,
    };
    let open = s.find('(')?;
    let close = s.rfind(')')?;
    if close <= open {
        return None;
    }
    // A repeat count can sit outside the parentheses: "5(es14.7e1)".
    let outer_repeat: String = {
        let before = s[..open].trim_end();
        let k = before
            .chars()
            .rev()
            .take_while(|c| c.is_ascii_digit())
            .count();
        before[before.len() - k..].to_string()
    };
    let inner: String = outer_repeat
        .chars()
        .chain(s[open + 1..close].chars())
        .filter(|c| !matches!(c, '(' | ')' | ' ' | ','))
        .collect::<String>()
        .to_ascii_lowercase();
    let mut rest = inner.as_str();
    // A leading scale factor ("1p") only moves the decimal point.
    if let Some(p) = rest.find('p')
        && rest[..p].chars().all(|c| c.is_ascii_digit() || c == '-')
    {
        rest = &rest[p + 1..];
    }
    let digits = |t: &str| t.chars().take_while(|c| c.is_ascii_digit()).count();
    let n = digits(rest);
    let per_line = if n == 0 { 1 } else { rest[..n].parse().ok()? };
    rest = &rest[n..];
    let letters = rest.chars().take_while(|c| c.is_ascii_alphabetic()).count();
    if letters == 0 || !matches!(rest.as_bytes()[0], b'e' | b'f' | b'i' | b'd' | b'g') {
        return None;
    }
    rest = &rest[letters..];
    let w = digits(rest);
    let width: usize = rest[..w].parse().ok()?;
    (per_line > 0 && width > 0).then_some(FixedLayout { per_line, width })
}

/// Read `n` values written in fixed-width fields (`layout`), starting at 0-based line index
/// `start` of `lines`. Every line holds `layout.per_line` values except the block's last one,
/// which holds the rest. Fields are split by column, never by whitespace, because Fortran
/// values can touch (`1.1365572E-02-5.7981615E-03`). Returns the values and the index of the
/// first line after the block. `what` names the block in messages ("acceleration data").
pub fn read_fixed_block(
    path: &Path,
    lines: &[&str],
    start: usize,
    n: usize,
    layout: FixedLayout,
    what: &str,
) -> Result<(Vec<f64>, usize), ReadError> {
    let FixedLayout { per_line, width } = layout;
    let mut values = Vec::with_capacity(n);
    let mut idx = start;
    while values.len() < n {
        let Some(line) = lines.get(idx) else {
            return Err(ReadError::new(
                path,
                Some(lines.len().max(1)),
                format!(
                    "file ends after {} of the {n} {what} values the header announces: \
                     the file is truncated (download it again) or the header count is wrong",
                    values.len()
                ),
            ));
        };
        let line_no = idx + 1;
        if is_text_line(line) {
            return Err(ReadError::new(
                path,
                Some(line_no),
                format!(
                    "{what} stops after {} of the {n} values the header announces (this line \
                     is text): data are missing or the header count is wrong",
                    values.len()
                ),
            ));
        }
        let expected = per_line.min(n - values.len());
        let fields: Vec<&str> = fixed_width_fields(line, width).collect();
        for k in 0..expected {
            let field = fields.get(k).copied().unwrap_or("");
            if field.trim_ascii().is_empty() {
                return Err(ReadError::new(
                    path,
                    Some(line_no),
                    format!(
                        "{what}: this line holds {} value(s) where {expected} (format {per_line} \
                         per line, {width} columns each) are needed to reach the {n} values the \
                         header announces: the file is truncated or the header count is wrong",
                        fields.iter().filter(|f| !f.trim().is_empty()).count()
                    ),
                ));
            }
            let n = values.len() + 1;
            let what_k = format_args!(
                "{what}, value {n} (columns {}-{})",
                k * width + 1,
                (k + 1) * width
            );
            values.push(parse_value(path, line_no, field, &what_k)?);
        }
        if fields.iter().skip(expected).any(|f| !f.trim().is_empty()) {
            return Err(ReadError::new(
                path,
                Some(line_no),
                format!(
                    "{what}: more values than the {n} the header announces (this line should \
                     hold {expected}): the header count is wrong or the line is not in the \
                     stated format"
                ),
            ));
        }
        idx += 1;
    }
    Ok((values, idx))
}

/// A line of words rather than numbers: it holds a word of three or more letters that is not
/// NaN/Inf (Fortran exponents have one letter, E or D). Marks where a data block ends.
pub fn is_text_line(line: &str) -> bool {
    line.split(|c: char| !c.is_ascii_alphabetic())
        .filter(|w| w.len() >= 3)
        .any(|w| !matches!(w.to_ascii_lowercase().as_str(), "nan" | "inf" | "infinity"))
}

/// Read whitespace-separated values from line index `start` to the end of `lines` (blank
/// lines allowed). With `expected`, the count must match exactly: extra values are reported
/// at the line where the first one sits, missing ones as a truncated file.
pub fn read_free_values(
    path: &Path,
    lines: &[&str],
    start: usize,
    expected: Option<usize>,
    what: &str,
) -> Result<Vec<f64>, ReadError> {
    let mut values = Vec::with_capacity(expected.unwrap_or(0));
    for (idx, line) in lines.iter().enumerate().skip(start) {
        for tok in line.split_ascii_whitespace() {
            if let Some(n) = expected
                && values.len() == n
            {
                return Err(ReadError::new(
                    path,
                    Some(idx + 1),
                    format!(
                        "{what}: the header announces {n} values but the file has more \
                             (value {} is on this line): fix the header count or remove the \
                             extra values",
                        n + 1
                    ),
                ));
            }
            let n = values.len() + 1;
            values.push(parse_value(
                path,
                idx + 1,
                tok,
                &format_args!("{what}, value {n}"),
            )?);
        }
    }
    if let Some(n) = expected
        && values.len() < n
    {
        return Err(ReadError::new(
            path,
            Some(lines.len().max(1)),
            format!(
                "file ends after {} of the {n} {what} values the header announces: the \
                     file is truncated (download it again) or the header count is wrong",
                values.len()
            ),
        ));
    }
    Ok(values)
}

/// The number that follows `key` in `hay` (case-insensitive), skipping blanks, `=` and `:`:
/// `number_after("NPTS=   5372, DT=", "npts") == Some(5372.0)`, `"200Hz"` gives 200.
pub fn number_after(hay: &str, key: &str) -> Option<f64> {
    let pos = hay.to_ascii_lowercase().find(&key.to_ascii_lowercase())?;
    let rest = hay[pos + key.len()..].trim_start_matches([' ', '\t', '=', ':']);
    leading_number(rest)
}

/// The longest prefix of `s` that parses as a number (`".0100 SEC"` gives 0.01).
pub fn leading_number(s: &str) -> Option<f64> {
    let s = s.trim_start();
    let end = s
        .char_indices()
        .find(|(_, c)| !(c.is_ascii_digit() || matches!(c, '.' | '+' | '-' | 'e' | 'E')))
        .map_or(s.len(), |(i, _)| i);
    (1..=end)
        .rev()
        .find_map(|k| s[..k].parse::<f64>().ok())
        .filter(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_drop_format_extensions_only() {
        assert_eq!(
            record_id(Path::new("a/b/RSN6_IMPVALL.I_I-ELC180-hor1.AT2"), None),
            "RSN6_IMPVALL.I_I-ELC180-hor1"
        );
        assert_eq!(record_id(Path::new("A-CAT090.AT2.smc"), None), "A-CAT090");
        assert_eq!(
            record_id(Path::new("AICH040010061330.NS2"), None),
            "AICH040010061330.NS2"
        );
        assert_eq!(record_id(Path::new("CE58667.V2"), Some(3)), "CE58667_3");
        assert_eq!(record_id(Path::new("x.csv"), None), "x");
    }

    #[test]
    fn duplicate_ids_get_suffixes() {
        let mut seen = HashMap::new();
        assert_eq!(make_ids_unique(&mut seen, "a"), "a");
        assert_eq!(make_ids_unique(&mut seen, "a"), "a~2");
        assert_eq!(make_ids_unique(&mut seen, "a"), "a~3");
        assert_eq!(make_ids_unique(&mut seen, "b"), "b");
    }

    #[test]
    fn fixed_width_splits_touching_values() {
        // E14.7: a positive value has a leading blank, a negative one fills all 14 columns.
        let f: Vec<_> = fixed_width_fields(" 1.1365572E-02-5.7981615E-03", 14).collect();
        assert_eq!(f, vec![" 1.1365572E-02", "-5.7981615E-03"]);
        assert_eq!(parse_fortran_f64("  .0100").unwrap().unwrap(), 0.01);
        assert_eq!(parse_fortran_f64("1.5D+01").unwrap().unwrap(), 15.0);
        assert!(parse_fortran_f64("    ").is_none());
        assert!(parse_fortran_f64("abc").unwrap().is_err());
    }

    #[test]
    fn fortran_formats_parse() {
        let l = |per_line, width| Some(FixedLayout { per_line, width });
        assert_eq!(parse_fortran_format("(8f10.6)"), l(8, 10));
        assert_eq!(parse_fortran_format("Format= (10I8)"), l(10, 8));
        assert_eq!(
            parse_fortran_format("units=cm/sec2(04),Format=(1E15.6)"),
            l(1, 15)
        );
        assert_eq!(parse_fortran_format("(1p5e15.7)"), l(5, 15));
        assert_eq!(parse_fortran_format("5(es14.7e1)"), l(5, 14));
        assert_eq!(parse_fortran_format("(E15.6)"), l(1, 15));
        assert_eq!(parse_fortran_format("no format here"), None);
    }

    #[test]
    fn fixed_block_reads_across_lines_and_reports_lines() {
        let p = Path::new("f");
        let lines = ["header", " 1.0E+00-2.0E+00", " 3.0E+00", "next"];
        let lay = FixedLayout {
            per_line: 2,
            width: 8,
        };
        let (v, next) = read_fixed_block(p, &lines, 1, 3, lay, "data").unwrap();
        assert_eq!(v, vec![1.0, -2.0, 3.0]);
        assert_eq!(next, 3);
        // Four announced: line 3 is not the block's last line, so it must be full.
        let e = read_fixed_block(p, &lines, 1, 4, lay, "data").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("holds 1 value(s) where 2"), "{e}");
        // Three announced but the block stops after two: line 3 is text.
        let short = ["header", " 1.0E+00-2.0E+00", "next"];
        let e = read_fixed_block(p, &short, 1, 3, lay, "data").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("after 2 of the 3"), "{e}");
        // Announced 1: the rest of line 2 is extra.
        let e = read_fixed_block(p, &lines, 1, 1, lay, "data").unwrap_err();
        assert_eq!(e.line, Some(2));
        // Runs off the end of the file.
        let e = read_fixed_block(p, &lines[..3], 1, 4, lay, "data").unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
        let bad = [" 1.0E+00     NaN"];
        let e = read_fixed_block(p, &bad, 0, 2, lay, "data").unwrap_err();
        assert_eq!(e.line, Some(1));
        assert!(e.message.contains("finite"), "{e}");
    }

    #[test]
    fn free_values_count_exactly() {
        let p = Path::new("f");
        let lines = ["h", "1 2 3", "", "4"];
        assert_eq!(
            read_free_values(p, &lines, 1, Some(4), "x").unwrap(),
            vec![1.0, 2.0, 3.0, 4.0]
        );
        assert_eq!(
            read_free_values(p, &lines, 1, Some(3), "x")
                .unwrap_err()
                .line,
            Some(4)
        );
        let e = read_free_values(p, &lines, 1, Some(5), "x").unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
        assert_eq!(
            read_free_values(p, &["1 2x"], 0, None, "x")
                .unwrap_err()
                .line,
            Some(1)
        );
    }

    #[test]
    fn numbers_after_keys() {
        assert_eq!(
            number_after("NPTS=   5372, DT=   .0100 SEC,", "npts"),
            Some(5372.0)
        );
        assert_eq!(
            number_after("NPTS=   5372, DT=   .0100 SEC,", "DT"),
            Some(0.01)
        );
        assert_eq!(
            number_after("Sampling Freq(Hz) 200Hz", "Freq(Hz)"),
            Some(200.0)
        );
        assert_eq!(
            number_after("Max =   -6.852 cm/sec2", "Max ="),
            Some(-6.852)
        );
        assert_eq!(number_after("nothing", "DT"), None);
        assert!(is_text_line("End-of-data for ChanBNZ acceleration"));
        assert!(is_text_line("  7500 points of veloc data"));
        assert!(!is_text_line(" 1.0E+00  NaN  -inf"));
    }
}

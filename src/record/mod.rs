//! Ground-motion records: one validated [`Record`] in SI units, whatever file it came from.
//!
//! Each format has its own file with a `sniff(text) -> bool` that recognizes the format from
//! the content and a `read(path, text, opts) -> Result<Vec<Record>, ReadError>`. A file can
//! hold several channels (CSMIP V2), so readers return a list. [`read_bytes`] sniffs, reads and
//! validates one file's content in memory; [`classify`] says what a file that is not a record
//! is; [`archive`] reads .gz, .zip, .tar and .tar.gz; [`inputs`] turns the command line's paths
//! into files and archive members, each read by [`read_input`]. The Fortran number toolkit the
//! readers share is in [`fortran`].

pub mod archive;
pub mod classify;
pub mod cosmos_v2;
pub mod csmip_v2;
pub mod fortran;
pub mod ground;
pub mod inputs;
pub mod knet;
pub mod orientation;
pub mod peer_at2;
pub mod smc;
pub mod text;

use std::borrow::Cow;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

pub use classify::NotRecord;
pub use inputs::{
    ExpandedInputs, InputFile, InputNote, SourceOutcome, expand_inputs, read_input, read_input_each,
};
pub use orientation::Orientation;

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
    /// Which way the component points, as the file says (pairing reads it: verticals are
    /// never paired, h1 is the smaller azimuth).
    pub orientation: Orientation,
    /// Where at the station the sensor sits, when a station has several: KiK-net
    /// "surface"/"borehole", a CSMIP structure location, a COSMOS/SEED location code.
    /// Components pair only within one location.
    pub location: Option<String>,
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

/// The largest file quakespec reads as one record, plain or decompressed from an archive:
/// 256 MiB. The longest real records are a few tens of MB (hours at 200 Hz); a reader holds a
/// few times the file's size while it parses, so this bounds the memory one file can take.
pub const MAX_FILE_BYTES: u64 = 256 * 1024 * 1024;

/// What one file (or archive member) turned out to be.
#[derive(Debug)]
pub enum FileOutcome {
    /// A record file, validated; several records for multi-channel formats.
    Records(Vec<Record>),
    /// Plainly not an acceleration record (a README, a PEER velocity companion, a table of
    /// something else, binary data...). Whether that is a failure is the caller's rule: a
    /// failure when the user named the file, "not a record" when it was found in a folder.
    NotRecord { reason: NotRecord },
    /// A file a reader recognizes (or `--format` forced) but cannot read.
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

/// Lines of `text` ended by `\n`, `\r\n` or a lone `\r` (classic Mac OS, some loggers), without
/// their ends; like [`str::lines`], a final line end does not start another line. A run of
/// `\r` before `\n` ("\r\r\n", a CRLF file converted twice) is one line end.
pub fn text_lines(text: &str) -> TextLines<'_> {
    TextLines { rest: text }
}

/// Iterator of [`text_lines`].
#[derive(Debug, Clone)]
pub struct TextLines<'a> {
    rest: &'a str,
}

impl<'a> Iterator for TextLines<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        if self.rest.is_empty() {
            return None;
        }
        let bytes = self.rest.as_bytes();
        // memchr's vectorized search: a byte-at-a-time scan for two line ends cost more
        // than parsing the numbers on the line (callgrind, 100 AT2 files).
        let Some(i) = memchr::memchr2(b'\n', b'\r', bytes) else {
            let line = self.rest;
            self.rest = "";
            return Some(line);
        };
        let mut end = i + 1;
        if bytes[i] == b'\r' {
            let crs = bytes[i..].iter().take_while(|&&b| b == b'\r').count();
            if bytes.get(i + crs) == Some(&b'\n') {
                end = i + crs + 1;
            }
        }
        let line = &self.rest[..i];
        self.rest = &self.rest[end..];
        Some(line)
    }
}

/// The lines of a file whose format begins with a fixed header of `header_lines` lines,
/// or the error that the file ends inside it (`format` names the format in the message).
pub fn lines_after_header<'a>(
    path: &Path,
    text: &'a str,
    header_lines: usize,
    format: &str,
) -> Result<Vec<&'a str>, ReadError> {
    let lines: Vec<&str> = text_lines(text).collect();
    if lines.len() < header_lines {
        return Err(ReadError::new(
            path,
            Some(lines.len().max(1)),
            format!(
                "{format} file ends inside its {header_lines}-line header: the file is truncated"
            ),
        ));
    }
    Ok(lines)
}

/// The text of a record file: a UTF-8 byte-order mark dropped (spreadsheets write one; left
/// in, it makes the first data line text), UTF-8 as is, anything else read as Latin-1
/// (strong-motion files are ASCII; stray Latin-1 bytes sit in comments).
pub fn decode_text(bytes: &[u8]) -> Cow<'_, str> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match std::str::from_utf8(bytes) {
        Ok(s) => Cow::Borrowed(s),
        Err(_) => Cow::Owned(bytes.iter().map(|&b| b as char).collect()),
    }
}

/// Read one file's content from memory: what it is ([`FileOutcome`]), with records validated.
///
/// `source` names the file in records and messages (a path, or `archive.zip!dir/x.AT2`).
/// Names that never hold a record (README, `*.md`, `*.json`, PEER's `.VT2`/`.DT2` and
/// `_SearchResults.csv`) are classified by name. Otherwise, unless `opts.format` forces a
/// reader, the content is sniffed; content no reader recognizes gets a [`NotRecord`] reason.
/// Never panics and allocates at most a few times `bytes.len()`, whatever the bytes.
pub fn read_bytes(source: &Path, bytes: &[u8], opts: &ReadOptions) -> FileOutcome {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return FileOutcome::Failed(too_big(source, bytes.len() as u64));
    }
    if let Some(reason) = classify::by_name(source) {
        return FileOutcome::NotRecord { reason };
    }
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return FileOutcome::Failed(ReadError::new(
            source,
            None,
            "file is empty: nothing but blanks (a failed download or copy?); fetch it again",
        ));
    }
    if opts.format.is_none()
        && let Some(reason) = classify::by_bytes(bytes)
    {
        return FileOutcome::NotRecord { reason };
    }
    let text = decode_text(bytes);
    let format = match opts.format {
        Some(f) => f,
        None => {
            if let Some(reason) = classify::own_output(&text) {
                return FileOutcome::NotRecord { reason };
            }
            match sniff(&text) {
                Some(f) => f,
                None => {
                    return FileOutcome::NotRecord {
                        reason: classify::by_content(&text),
                    };
                }
            }
        }
    };
    if let Some(reason) = classify::companion(format, &text) {
        return FileOutcome::NotRecord { reason };
    }
    let result = match format {
        Format::PeerAt2 => peer_at2::read(source, &text, opts),
        Format::CosmosV2 => cosmos_v2::read(source, &text, opts),
        Format::CsmipV2 => csmip_v2::read(source, &text, opts),
        Format::Smc => smc::read(source, &text, opts),
        Format::Knet => knet::read(source, &text, opts),
        Format::Text2 => text::read_two_column(source, &text, opts),
        Format::Text1 => text::read_one_column(source, &text, opts),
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

/// Read one plain file from disk with [`read_bytes`]. Files larger than [`MAX_FILE_BYTES`] are
/// refused before they are read. Archives are read by [`inputs::read_input`], not here.
pub fn read_file(path: &Path, opts: &ReadOptions) -> FileOutcome {
    match read_file_bytes(path) {
        Ok(bytes) => read_bytes(path, &bytes, opts),
        Err(e) => FileOutcome::Failed(e),
    }
}

/// The bytes of a plain file, refused above [`MAX_FILE_BYTES`] (checked on the size the file
/// system states, and again while reading, for a file that grows).
pub(crate) fn read_file_bytes(path: &Path) -> Result<Vec<u8>, ReadError> {
    let file = std::fs::File::open(path)
        .map_err(|e| ReadError::new(path, None, format!("cannot read: {e}")))?;
    read_open_file(path, file)
}

/// [`read_file_bytes`] of a file already open at its start (`path` names it in messages).
pub(crate) fn read_open_file(path: &Path, file: std::fs::File) -> Result<Vec<u8>, ReadError> {
    use std::io::Read;
    let cannot = |e: std::io::Error| ReadError::new(path, None, format!("cannot read: {e}"));
    let len = file.metadata().map_err(cannot)?.len();
    if len > MAX_FILE_BYTES {
        return Err(too_big(path, len));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_big(path, bytes.len() as u64));
    }
    Ok(bytes)
}

fn too_big(path: &Path, len: u64) -> ReadError {
    ReadError::new(
        path,
        None,
        format!(
            "{len} bytes is more than the {} MiB quakespec reads as one record file: no record \
             is that large, so this is not one (or split it into one record per file)",
            MAX_FILE_BYTES >> 20
        ),
    )
}

/// Extensions that only name the format and are dropped from the id. K-NET component
/// extensions (.NS, .EW2, ...) are kept: they tell the channels of a station apart.
const FORMAT_EXTENSIONS: [&str; 6] = ["at2", "v2", "v2c", "smc", "csv", "txt"];

/// Record id: the file name without its folder, minus a trailing `.gz` and then an extension
/// that only names the format; `channel` (1-based, in file order) is appended as `_<n>` for
/// multi-channel files. An archive member `a.zip!dir/X.AT2` gets the id of `X.AT2`.
pub fn record_id(path: &Path, channel: Option<usize>) -> String {
    let name = own_file_name(path).unwrap_or_else(|| path.display().to_string());
    let mut base = name.as_str();
    // "X.AT2.gz" is X.AT2, compressed: the id is X.AT2's.
    if let Some((stem, ext)) = base.rsplit_once('.')
        && !stem.is_empty()
        && ext.eq_ignore_ascii_case("gz")
    {
        base = stem;
    }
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

/// A file's own name, without its folder: for an archive member at the archive's top level
/// (`d/a.zip!x.AT2`, one path component) the member's, `x.AT2`.
pub fn own_file_name(path: &Path) -> Option<String> {
    let name = path.file_name()?.to_string_lossy();
    if let Some((archive, member)) = name.rsplit_once('!') {
        let archive = archive.to_ascii_lowercase();
        if !member.is_empty()
            && [".zip", ".tar", ".tgz", ".gz"]
                .iter()
                .any(|e| archive.ends_with(e))
        {
            return Some(member.to_string());
        }
    }
    Some(name.into_owned())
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
        // Compressed files and archive members: the id of the file inside.
        assert_eq!(record_id(Path::new("d/RSN6.AT2.gz"), None), "RSN6");
        assert_eq!(record_id(Path::new("AICH04.NS2.gz"), None), "AICH04.NS2");
        assert_eq!(record_id(Path::new("CE58667.V2.GZ"), Some(2)), "CE58667_2");
        assert_eq!(record_id(Path::new("d/a.zip!x/RSN6.AT2"), None), "RSN6");
        assert_eq!(record_id(Path::new("d/a.tar.gz!RSN6.AT2"), None), "RSN6");
        assert_eq!(record_id(Path::new("d/wow!.AT2"), None), "wow!");
        assert_eq!(record_id(Path::new(".gz"), None), ".gz");
    }
}

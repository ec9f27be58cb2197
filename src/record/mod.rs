//! Ground-motion records: one validated [`Record`] in SI units, whatever file it came from.
//!
//! Each format has its own file with a `sniff(text) -> bool` that recognizes the format from
//! the content and a `read(path, text, opts) -> Result<Vec<Record>, ReadError>`. A file can
//! hold several channels (CSMIP V2), so readers return a list.

pub mod cosmos_v2;
pub mod csmip_v2;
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
    let t = field.trim();
    if t.is_empty() {
        return None;
    }
    let normalized = t.replace(['D', 'd'], "E");
    Some(
        normalized
            .parse::<f64>()
            .map_err(|_| format!("'{t}' is not a number")),
    )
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
}

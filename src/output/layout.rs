//! Where a run's files go: the one place that maps a run folder and record ids to paths.
//!
//! ```text
//! OUT/spectra.csv  records.csv  problems.csv  run.json
//!     suite.csv  suite.svg                                  run-level files, fixed names
//!     rotd.csv  pairs.csv  inelastic.csv                    (pairs; --ductility/--strength-reduction)
//! OUT/records/<stem>.csv                                    a record's spectra
//! OUT/plots/<stem>.tripartite.{svg,png,csv}                 its tripartite plot and data
//! OUT/plots/<stem>.spectra.{svg,png}                        its PSA plot
//! OUT/inelastic_suite.{csv,svg,png}                         `quakespec inelastic`'s suite
//! OUT/plots/<stem>.inelastic.{svg,png}                      and its per-record plot
//! ```
//!
//! No id can reach a run-level file: per-record files live only in `records/` and
//! `plots/`, and a stem never holds a path separator and is never `.` or `..`. Nor can two
//! ids meet in one file: [`record_stem`] is injective (below), and in `plots/` the kind
//! and extension after the stem come from a fixed set of dot-free names, so a file name
//! gives back its stem, kind and extension.
//!
//! A stem is the id itself when the id is safe as a file name everywhere: not empty, at
//! most [`MAX_STEM_BYTES`] bytes, no leading `.`, no path separator, NUL or other control
//! or invisible character, none of Windows' reserved `<>:"|?*`, not a Windows device name
//! (`CON`, `NUL`, `COM1`, ... before the first dot, any case), and not ending in what
//! looks like a hash (`~` and 16 hex digits). Any other id gets the safe stem: unsafe
//! characters replaced by `_`, cut to fit, then `~` and a stable hash of the whole id
//! (the first 64 bits of its SHA-256, hex: the same on every run, platform and Rust
//! version). Plain stems never end in a hash and hashed ones always do, so a plain and a
//! hashed stem never meet, and two hashed ones only if SHA-256's first 64 bits do.
//!
//! Case: stems keep the id's case, so on a case-sensitive file system (Linux, where batch
//! runs run) ids equal but for case (`A`, `a`) get files of their own. On a
//! case-insensitive one (macOS and Windows by default) they would share them; a layout
//! that folded case would have to hash nearly every id (most hold capitals), and one that
//! decided per run would give an id different paths in different runs, shards and
//! resumes. Ids that differ only by case are told apart where ids are made unique in a
//! run ([`crate::run::ids`]: `A` then `a` gives `a~2`).

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use super::OutputError;

use sha2::{Digest, Sha256};

/// The longest stem, bytes: with the longest suffix (`.tripartite.png`) a file name stays
/// well under the 255-byte limit of common file systems.
pub const MAX_STEM_BYTES: usize = 200;

/// Hex digits of the hash a safe stem ends with.
const HASH_HEX: usize = 16;

/// The files a record can have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RecordFile {
    /// `records/<stem>.csv`: the record's spectra (spectra.csv's columns without `record`).
    SpectraCsv,
    /// `plots/<stem>.tripartite.svg`
    TripartiteSvg,
    /// `plots/<stem>.tripartite.png`
    TripartitePng,
    /// `plots/<stem>.tripartite.csv`: the tripartite plot's coordinates.
    TripartiteCsv,
    /// `plots/<stem>.spectra.svg`: PSA against period.
    SpectraSvg,
    /// `plots/<stem>.spectra.png`
    SpectraPng,
}

impl RecordFile {
    pub const ALL: [RecordFile; 6] = [
        RecordFile::SpectraCsv,
        RecordFile::TripartiteSvg,
        RecordFile::TripartitePng,
        RecordFile::TripartiteCsv,
        RecordFile::SpectraSvg,
        RecordFile::SpectraPng,
    ];

    /// The sub-folder and what follows the stem.
    fn place(self) -> (&'static str, &'static str) {
        match self {
            RecordFile::SpectraCsv => (RECORDS_DIR, ".csv"),
            RecordFile::TripartiteSvg => (PLOTS_DIR, ".tripartite.svg"),
            RecordFile::TripartitePng => (PLOTS_DIR, ".tripartite.png"),
            RecordFile::TripartiteCsv => (PLOTS_DIR, ".tripartite.csv"),
            RecordFile::SpectraSvg => (PLOTS_DIR, ".spectra.svg"),
            RecordFile::SpectraPng => (PLOTS_DIR, ".spectra.png"),
        }
    }
}

/// The plots a horizontal pair can have (`compute` with pairs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PairFile {
    /// `plots/<pair stem>.rotd.svg`: both components, RotD50 and RotD100 against period.
    RotdSvg,
    /// `plots/<pair stem>.rotd.png`
    RotdPng,
    /// `plots/<pair stem>.rotd-tripartite.svg`: RotD50 on tripartite paper.
    RotdTripartiteSvg,
    /// `plots/<pair stem>.rotd-tripartite.png`
    RotdTripartitePng,
}

impl PairFile {
    pub const ALL: [PairFile; 4] = [
        PairFile::RotdSvg,
        PairFile::RotdPng,
        PairFile::RotdTripartiteSvg,
        PairFile::RotdTripartitePng,
    ];

    /// What follows the stem; the suffixes differ from every [`RecordFile`]'s, so a pair
    /// whose id equals a record's id cannot overwrite that record's plots.
    fn suffix(self) -> &'static str {
        match self {
            PairFile::RotdSvg => ".rotd.svg",
            PairFile::RotdPng => ".rotd.png",
            PairFile::RotdTripartiteSvg => ".rotd-tripartite.svg",
            PairFile::RotdTripartitePng => ".rotd-tripartite.png",
        }
    }
}

const RECORDS_DIR: &str = "records";
const PLOTS_DIR: &str = "plots";

/// A run folder (`compute --out`, `suite --out`, `scale --out`, or the folder of a
/// spectra.csv given to `plot`) and the paths of everything in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunLayout {
    root: PathBuf,
}

impl RunLayout {
    pub fn new(root: impl Into<PathBuf>) -> Self {
        RunLayout { root: root.into() }
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    pub fn spectra_csv(&self) -> PathBuf {
        self.root.join("spectra.csv")
    }

    pub fn records_csv(&self) -> PathBuf {
        self.root.join("records.csv")
    }

    /// `problems.csv`: the inputs that gave no spectra, and why.
    pub fn problems_csv(&self) -> PathBuf {
        self.root.join("problems.csv")
    }

    /// `run.json`: the run's options and progress (resume, merge).
    pub fn run_json(&self) -> PathBuf {
        self.root.join("run.json")
    }

    /// `rotd.csv`: RotD00/50/100 and GMRotI50 of the horizontal pairs, a row per (pair,
    /// damping, period).
    pub fn rotd_csv(&self) -> PathBuf {
        self.root.join("rotd.csv")
    }

    /// `pairs.csv`: a row per (pair, damping): the GMRotI50 angle, PGA and PGV RotD.
    pub fn pairs_csv(&self) -> PathBuf {
        self.root.join("pairs.csv")
    }

    /// `inelastic.csv`: the constant-ductility and constant-strength spectra, a row per
    /// (record, damping, period, μ or R) (`compute --ductility/--strength-reduction`,
    /// `inelastic`).
    pub fn inelastic_csv(&self) -> PathBuf {
        self.root.join("inelastic.csv")
    }

    /// `inelastic_suite.csv` (`quakespec inelastic` with two records or more).
    pub fn inelastic_suite_csv(&self) -> PathBuf {
        self.root.join("inelastic_suite.csv")
    }

    /// `inelastic_suite.svg` or `.png` (`ext` without the dot).
    pub fn inelastic_suite_plot(&self, ext: &str) -> PathBuf {
        self.root.join(format!("inelastic_suite.{ext}"))
    }

    /// The files `quakespec inelastic` writes besides inelastic.csv that are in the folder
    /// now: inelastic_suite.{csv,svg,png}, plots/*.inelastic.{svg,png} and histories/*.csv,
    /// names no other command writes (every other per-record plot's name ends in another
    /// kind: module docs). A rerun removes those it did not write, so that no earlier run's
    /// suite, record plot or history is left beside its own files.
    pub fn inelastic_extras(&self) -> Result<Vec<PathBuf>, OutputError> {
        let mut found: Vec<PathBuf> = ["csv", "svg", "png"]
            .iter()
            .map(|ext| self.root.join(format!("inelastic_suite.{ext}")))
            .filter(|p| p.is_file())
            .collect();
        let plots = self.plots_dir();
        if plots.is_dir() {
            for entry in std::fs::read_dir(&plots).map_err(|e| OutputError::io(&plots, e))? {
                let path = entry.map_err(|e| OutputError::io(&plots, e))?.path();
                let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
                if (name.ends_with(".inelastic.svg") || name.ends_with(".inelastic.png"))
                    && path.is_file()
                {
                    found.push(path);
                }
            }
        }
        // histories/*.csv: only `quakespec inelastic --histories` writes that folder.
        let histories = self.histories_dir();
        if histories.is_dir() {
            for entry in
                std::fs::read_dir(&histories).map_err(|e| OutputError::io(&histories, e))?
            {
                let path = entry.map_err(|e| OutputError::io(&histories, e))?.path();
                if path.extension().is_some_and(|e| e == "csv") && path.is_file() {
                    found.push(path);
                }
            }
        }
        found.sort();
        Ok(found)
    }

    /// `histories/<stem>.csv` (`quakespec inelastic --histories`): record `id`'s systems'
    /// response histories.
    pub fn inelastic_history_csv(&self, id: &str) -> PathBuf {
        self.histories_dir()
            .join(format!("{}.csv", record_stem(id)))
    }

    /// `histories/`, the folder of [`Self::inelastic_history_csv`].
    fn histories_dir(&self) -> PathBuf {
        self.root.join("histories")
    }

    /// `plots/<stem>.inelastic.svg` or `.png`: record `id`'s Ay and Ry spectra (a suffix
    /// no other per-record file has, so they share `plots/` with `compute`'s).
    pub fn inelastic_record_plot(&self, id: &str, ext: &str) -> PathBuf {
        self.plots_dir()
            .join(format!("{}.inelastic.{ext}", record_stem(id)))
    }

    pub fn suite_csv(&self) -> PathBuf {
        self.root.join("suite.csv")
    }

    pub fn suite_svg(&self) -> PathBuf {
        self.root.join("suite.svg")
    }

    pub fn scale_factors_csv(&self) -> PathBuf {
        self.root.join("scale_factors.csv")
    }

    pub fn scaled_suite_csv(&self) -> PathBuf {
        self.root.join("scaled_suite.csv")
    }

    pub fn scaled_suite_svg(&self) -> PathBuf {
        self.root.join("scaled_suite.svg")
    }

    /// `plot.<kind>.<ext>`: what `quakespec plot` writes by default beside spectra.csv.
    pub fn overlay_plot(&self, kind: &str, ext: &str) -> PathBuf {
        self.root.join(format!("plot.{kind}.{ext}"))
    }

    /// The folder of the per-record spectra CSVs.
    pub fn records_dir(&self) -> PathBuf {
        self.root.join(RECORDS_DIR)
    }

    /// The folder of the per-record plots.
    pub fn plots_dir(&self) -> PathBuf {
        self.root.join(PLOTS_DIR)
    }

    /// The path of one of record `id`'s files.
    pub fn record_file(&self, id: &str, file: RecordFile) -> PathBuf {
        let (dir, suffix) = file.place();
        let mut name = record_stem(id).into_owned();
        name.push_str(suffix);
        self.root.join(dir).join(name)
    }
}

impl RunLayout {
    /// The path of one of pair `id`'s plots (stems as for records: [`record_stem`]).
    pub fn pair_file(&self, id: &str, file: PairFile) -> PathBuf {
        let mut name = record_stem(id).into_owned();
        name.push_str(file.suffix());
        self.root.join(PLOTS_DIR).join(name)
    }
}

/// The file-name stem of record `id` (see the module notes): the id itself when it is
/// safe everywhere, else a sanitized, shortened stem carrying a stable hash of the id.
pub fn record_stem(id: &str) -> Cow<'_, str> {
    if is_plain(id) {
        return Cow::Borrowed(id);
    }
    let mut safe: String = id
        .chars()
        .map(|c| if unsafe_char(c) { '_' } else { c })
        .collect();
    if safe.starts_with('.') {
        safe.replace_range(..1, "_");
    }
    if is_windows_device(&safe) {
        safe.insert(0, '_');
    }
    let room = MAX_STEM_BYTES - 1 - HASH_HEX;
    if safe.len() > room {
        let mut cut = room;
        while !safe.is_char_boundary(cut) {
            cut -= 1;
        }
        safe.truncate(cut);
    }
    safe.push('~');
    safe.push_str(&stable_hash_hex(id));
    Cow::Owned(safe)
}

/// The first 64 bits of SHA-256 of the id's UTF-8 bytes, as 16 lowercase hex digits.
pub fn stable_hash_hex(id: &str) -> String {
    let digest = Sha256::digest(id.as_bytes());
    digest[..HASH_HEX / 2]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn is_plain(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= MAX_STEM_BYTES
        && !id.starts_with('.')
        && !id.chars().any(unsafe_char)
        && !is_windows_device(id)
        && !looks_hashed(id)
}

/// Characters no stem may hold: path separators, NUL and other controls, Windows'
/// reserved punctuation, and invisible format characters (direction overrides would make
/// a listing lie about a name).
fn unsafe_char(c: char) -> bool {
    c.is_control()
        || matches!(c, '/' | '\\' | '<' | '>' | ':' | '"' | '|' | '?' | '*')
        || matches!(c, '\u{ad}' | '\u{200b}'..='\u{200f}' | '\u{2028}'..='\u{202e}'
            | '\u{2060}'..='\u{2064}' | '\u{2066}'..='\u{2069}' | '\u{feff}')
}

/// Windows reserves these device names whatever the extension (`CON.csv` is `CON`), in
/// any case, with trailing spaces ignored.
fn is_windows_device(id: &str) -> bool {
    let base = id.split('.').next().unwrap_or("").trim_end_matches(' ');
    let upper = base.to_ascii_uppercase();
    matches!(
        upper.as_str(),
        "CON" | "PRN" | "AUX" | "NUL" | "CONIN$" | "CONOUT$"
    ) || ((upper.starts_with("COM") || upper.starts_with("LPT"))
        && upper.len() == 4
        && upper.as_bytes()[3].is_ascii_digit())
}

fn looks_hashed(id: &str) -> bool {
    let b = id.as_bytes();
    b.len() > HASH_HEX
        && b[b.len() - HASH_HEX - 1] == b'~'
        && b[b.len() - HASH_HEX..]
            .iter()
            .all(|c| c.is_ascii_digit() || (b'a'..=b'f').contains(c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn ordinary_ids_are_their_own_stems() {
        for id in [
            "RSN1690_NORTH151_SYL090-hor1",
            "AICH040010061330.NS2",
            "CE58667_2",
            "x~2",
            "a b,c'd",
            "Kocaeli_1999_ATS-090",
            "ÉTÉ_東京",
            "CONSOLE",
            "COM10",
        ] {
            assert_eq!(record_stem(id), id);
        }
    }

    #[test]
    fn the_hash_is_stable() {
        // SHA-256("") = e3b0c442 98fc1c14 ...; SHA-256("abc") = ba7816bf 8f01cfea ...
        // (FIPS 180-2, appendix B.1): the stem's hash is these first 8 bytes.
        assert_eq!(stable_hash_hex(""), "e3b0c44298fc1c14");
        assert_eq!(stable_hash_hex("abc"), "ba7816bf8f01cfea");
        assert_eq!(record_stem(""), "~e3b0c44298fc1c14");
        assert_eq!(
            record_stem("a/b"),
            format!("a_b~{}", stable_hash_hex("a/b"))
        );
    }

    #[test]
    fn hostile_ids_stay_inside_their_folders_and_apart() {
        let long = "x".repeat(300);
        let long2 = format!("{}y", "x".repeat(299));
        let ids: Vec<String> = [
            "spectra",
            "records",
            "suite",
            "plots",
            "plot.tripartite",
            "X",
            "X.tripartite",
            "X.spectra",
            "X.tripartite.csv",
            "../x",
            "..",
            ".",
            ".hidden",
            "a/b",
            "a_b",
            "a\\b",
            "a\0b",
            "a\nb",
            "a\rb",
            "a,b",
            "a\"b",
            "a:b",
            "a*b?",
            "\u{202e}gpj.exe",
            &long,
            &long2,
            "naïve_東京",
            "CON",
            "con.txt",
            "LPT1",
            "nul ",
            "A",
            "a",
            "x~0123456789abcdef",
            "",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let run = Path::new("/run");
        let layout = RunLayout::new(run);
        let run_level: HashSet<PathBuf> = [
            layout.spectra_csv(),
            layout.records_csv(),
            layout.suite_csv(),
            layout.suite_svg(),
            layout.scale_factors_csv(),
            layout.scaled_suite_csv(),
            layout.scaled_suite_svg(),
        ]
        .into_iter()
        .collect();
        let mut seen: HashSet<PathBuf> = HashSet::new();
        for id in &ids {
            let stem = record_stem(id);
            assert!(stem.len() <= MAX_STEM_BYTES, "{id:?}: {} bytes", stem.len());
            assert!(!stem.is_empty() && stem != "." && stem != "..");
            assert!(!stem.starts_with('.'), "{id:?} -> {stem:?}");
            assert!(!stem.chars().any(unsafe_char), "{id:?} -> {stem:?}");
            assert!(!is_windows_device(&stem), "{id:?} -> {stem:?}");
            // Sanitized or shortened stems carry the hash of the id.
            if stem != id.as_str() {
                assert!(stem.ends_with(&stable_hash_hex(id)), "{id:?} -> {stem:?}");
            }
            for f in RecordFile::ALL {
                let p = layout.record_file(id, f);
                // Exactly two components below the run folder: the sub-folder and the name.
                let rel = p.strip_prefix(run).unwrap();
                let parts: Vec<_> = rel.components().collect();
                assert_eq!(parts.len(), 2, "{id:?}: {p:?}");
                assert!(
                    matches!(parts[0], std::path::Component::Normal(d) if d == "records" || d == "plots")
                );
                assert!(matches!(parts[1], std::path::Component::Normal(_)));
                assert!(p.file_name().unwrap().len() < 255);
                assert!(!run_level.contains(&p));
                assert!(seen.insert(p.clone()), "{id:?}: {p:?} taken twice");
            }
        }
        assert_eq!(seen.len(), ids.len() * RecordFile::ALL.len());
        // Ids equal but for case keep distinct stems (see the module notes on case).
        assert_ne!(record_stem("A"), record_stem("a"));
        // Long ids keep a readable prefix.
        assert!(record_stem(&long).starts_with("xxxxxxxx"));
    }
}

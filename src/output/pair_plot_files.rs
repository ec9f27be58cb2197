//! A horizontal pair's plot files, beside the records' in `plots/`:
//! `plots/<stem>.rotd.{svg,png}` (PSA of both components, RotD50 and RotD100) and
//! `plots/<stem>.rotd-tripartite.{svg,png}` (RotD50 on tripartite paper), the stem the
//! pair id's as [`record_stem`] makes it. The kinds `rotd` and `rotd-tripartite` are
//! dot-free and differ from the records' (`spectra`, `tripartite`), so a pair and a
//! record of the same id never share a file, and a file name still gives back its stem,
//! kind and extension (the layout's rule, `output::layout`).

use std::path::PathBuf;

use super::OutputError;
use super::image::write_image;
use super::layout::{RunLayout, record_stem};
use crate::plot::pairs::PairPlots;

/// The files a pair can have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PairFile {
    RotdSvg,
    RotdPng,
    RotdTripartiteSvg,
    RotdTripartitePng,
}

impl PairFile {
    pub const ALL: [PairFile; 4] = [
        PairFile::RotdSvg,
        PairFile::RotdPng,
        PairFile::RotdTripartiteSvg,
        PairFile::RotdTripartitePng,
    ];

    /// What follows the stem.
    pub fn suffix(self) -> &'static str {
        match self {
            PairFile::RotdSvg => ".rotd.svg",
            PairFile::RotdPng => ".rotd.png",
            PairFile::RotdTripartiteSvg => ".rotd-tripartite.svg",
            PairFile::RotdTripartitePng => ".rotd-tripartite.png",
        }
    }
}

/// The path of one of pair `pair`'s files in the run folder of `layout`.
pub fn pair_file(layout: &RunLayout, pair: &str, file: PairFile) -> PathBuf {
    let mut name = record_stem(pair).into_owned();
    name.push_str(file.suffix());
    layout.plots_dir().join(name)
}

/// A pair's plots as rendered, to be written where the layout puts them.
#[derive(Debug, Clone, Copy)]
pub struct PairPlotFiles<'a>(pub &'a PairPlots);

impl PairPlotFiles<'_> {
    /// Write them for pair `pair`; returns the paths written.
    pub fn write(&self, layout: &RunLayout, pair: &str) -> Result<Vec<PathBuf>, OutputError> {
        let path = |f| pair_file(layout, pair, f);
        let mut written = write_image(
            &self.0.rotd,
            path(PairFile::RotdSvg),
            path(PairFile::RotdPng),
        )?;
        written.extend(write_image(
            &self.0.tripartite,
            path(PairFile::RotdTripartiteSvg),
            path(PairFile::RotdTripartitePng),
        )?);
        Ok(written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::RecordFile;

    #[test]
    fn pair_files_sit_beside_record_files_and_never_meet_them() {
        let layout = RunLayout::new("/out");
        assert_eq!(
            pair_file(&layout, "RSN6_IMPVALL.I_I-ELC", PairFile::RotdSvg),
            PathBuf::from("/out/plots/RSN6_IMPVALL.I_I-ELC.rotd.svg")
        );
        assert_eq!(
            pair_file(&layout, "A-CAT", PairFile::RotdTripartitePng),
            PathBuf::from("/out/plots/A-CAT.rotd-tripartite.png")
        );
        // An id that is not a safe file name gets the records' hashed stem.
        let p = pair_file(&layout, "a/b", PairFile::RotdPng);
        assert_eq!(p.parent().unwrap(), layout.plots_dir());
        assert!(p.to_string_lossy().contains(&*record_stem("a/b")));
        // A pair and a record of one id: no file in common.
        for f in PairFile::ALL {
            for r in RecordFile::ALL {
                assert_ne!(pair_file(&layout, "x", f), layout.record_file("x", r));
            }
        }
    }
}

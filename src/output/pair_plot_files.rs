//! A horizontal pair's plot files, where the layout puts them ([`RunLayout::pair_file`]):
//! `plots/<stem>.rotd.{svg,png}` (PSA of both components, RotD50 and RotD100) and
//! `plots/<stem>.rotd-tripartite.{svg,png}` (RotD50 on tripartite paper).

use std::path::PathBuf;

use super::OutputError;
use super::image::write_image;
use super::layout::{PairFile, RunLayout};
use crate::plot::pairs::PairPlots;

/// A pair's plots as rendered, to be written where the layout puts them.
#[derive(Debug, Clone, Copy)]
pub struct PairPlotFiles<'a>(pub &'a PairPlots);

impl PairPlotFiles<'_> {
    /// Write them for pair `pair`; returns the paths written.
    pub fn write(&self, layout: &RunLayout, pair: &str) -> Result<Vec<PathBuf>, OutputError> {
        let path = |f| layout.pair_file(pair, f);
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

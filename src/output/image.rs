//! Plot files: an SVG document or PNG bytes rendered by `plot`, written here; and a
//! record's plot files placed by the run layout.

use std::path::{Path, PathBuf};

use super::layout::{RecordFile, RunLayout};
use super::{OutputError, TripartiteCsv, WholeFile, atomic};
use crate::plot::{Image, RecordPlots};

/// An SVG file.
#[derive(Debug, Clone, Copy)]
pub struct SvgFile<'a>(pub &'a str);

impl WholeFile for SvgFile<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        buf.extend_from_slice(self.0.as_bytes());
        Ok(())
    }

    fn write(&self, path: &Path) -> Result<(), OutputError> {
        atomic::write(path, self.0.as_bytes())
    }
}

/// A PNG file.
#[derive(Debug, Clone, Copy)]
pub struct PngFile<'a>(pub &'a [u8]);

impl WholeFile for PngFile<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        buf.extend_from_slice(self.0);
        Ok(())
    }

    fn write(&self, path: &Path) -> Result<(), OutputError> {
        atomic::write(path, self.0)
    }
}

/// Write whichever of an image's renderings exist to `svg_path` / `png_path`; returns
/// the paths written.
pub fn write_image(
    image: &Image,
    svg_path: PathBuf,
    png_path: PathBuf,
) -> Result<Vec<PathBuf>, OutputError> {
    let mut written = Vec::new();
    if let Some(svg) = &image.svg {
        SvgFile(svg).write(&svg_path)?;
        written.push(svg_path);
    }
    if let Some(png) = &image.png {
        PngFile(png).write(&png_path)?;
        written.push(png_path);
    }
    Ok(written)
}

/// A record's plot files: its two plots as rendered, and the tripartite coordinates.
#[derive(Debug, Clone, Copy)]
pub struct RecordPlotFiles<'a> {
    pub plots: &'a RecordPlots,
    pub tripartite: TripartiteCsv<'a>,
}

impl RecordPlotFiles<'_> {
    /// Write them where `layout` puts record `id`'s plots; returns the paths written.
    pub fn write(&self, layout: &RunLayout, id: &str) -> Result<Vec<PathBuf>, OutputError> {
        let path = |f| layout.record_file(id, f);
        let mut written = write_image(
            &self.plots.tripartite,
            path(RecordFile::TripartiteSvg),
            path(RecordFile::TripartitePng),
        )?;
        written.extend(write_image(
            &self.plots.spectra,
            path(RecordFile::SpectraSvg),
            path(RecordFile::SpectraPng),
        )?);
        let csv = path(RecordFile::TripartiteCsv);
        self.tripartite.write(&csv)?;
        written.push(csv);
        Ok(written)
    }
}

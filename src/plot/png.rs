//! SVG → PNG with resvg (pure Rust: usvg parses, tiny-skia rasterizes). Text needs a
//! font, and a fresh machine or a container may have none, so the font is compiled into
//! the binary (DejaVu Sans, assets/fonts/, Bitstream Vera licence) and loaded from bytes;
//! system fonts are never consulted, so a PNG looks the same everywhere.

use std::sync::{Arc, OnceLock};

use resvg::{tiny_skia, usvg};

use super::PlotError;
use super::chart::FONT_FAMILY;

/// DejaVu Sans, the font every chart names ([`FONT_FAMILY`]).
pub static FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Device pixels per SVG pixel: 2 gives crisp text on a screen and in a report, at a
/// size (≈1600 px wide) that is still quick to write.
pub const DEFAULT_SCALE: f32 = 2.0;

/// The font database, built once: parsing the font's tables is the slow part of setting
/// usvg up, and a run may rasterize thousands of plots.
fn fontdb() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(FONT_TTF.to_vec());
        // Generic families resolve to the embedded font too, so an SVG naming only
        // "sans-serif" (or nothing) still gets text.
        db.set_sans_serif_family(FONT_FAMILY);
        db.set_serif_family(FONT_FAMILY);
        db.set_monospace_family(FONT_FAMILY);
        Arc::new(db)
    })
    .clone()
}

fn options() -> usvg::Options<'static> {
    usvg::Options {
        font_family: FONT_FAMILY.to_string(),
        fontdb: fontdb(),
        ..usvg::Options::default()
    }
}

/// Parse an SVG document with the embedded font (text is converted to outlines here, so
/// a parse that succeeds has found glyphs for it). Also the validity check of the tests.
pub fn parse_svg(svg: &str) -> Result<usvg::Tree, PlotError> {
    usvg::Tree::from_str(svg, &options()).map_err(|e| PlotError::Render(e.to_string()))
}

/// Rasterize an SVG document to an RGBA pixmap at `scale` device pixels per SVG pixel,
/// on white.
pub fn rasterize(svg: &str, scale: f32) -> Result<tiny_skia::Pixmap, PlotError> {
    let tree = parse_svg(svg)?;
    let size = tree
        .size()
        .to_int_size()
        .scale_by(scale)
        .ok_or_else(|| PlotError::Render(format!("cannot scale the image by {scale}")))?;
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| {
        PlotError::Render(format!(
            "cannot allocate a {}x{} image",
            size.width(),
            size.height()
        ))
    })?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    Ok(pixmap)
}

/// An SVG document as PNG bytes: 8-bit RGB (the image is opaque, on white, so an alpha
/// channel would only add a quarter to the file), best compression (plots are mostly flat
/// colour; a 2× tripartite plot shrinks to about a third of tiny-skia's default RGBA).
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>, PlotError> {
    let pixmap = rasterize(svg, scale)?;
    let rgb: Vec<u8> = pixmap
        .pixels()
        .iter()
        .flat_map(|p| {
            // Opaque pixels: premultiplied and straight colour are the same.
            let c = p.demultiply();
            [c.red(), c.green(), c.blue()]
        })
        .collect();
    let mut bytes = Vec::new();
    let mut enc = ::png::Encoder::new(&mut bytes, pixmap.width(), pixmap.height());
    enc.set_color(::png::ColorType::Rgb);
    enc.set_depth(::png::BitDepth::Eight);
    enc.set_compression(::png::Compression::Best);
    enc.set_filter(::png::FilterType::Paeth);
    let encode = |e: ::png::EncodingError| PlotError::Render(format!("encoding PNG: {e}"));
    let mut w = enc.write_header().map_err(encode)?;
    w.write_image_data(&rgb).map_err(encode)?;
    w.finish().map_err(encode)?;
    Ok(bytes)
}

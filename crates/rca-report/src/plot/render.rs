//! Backends: PNG (plotters' bitmap backend into a buffer, encoded with the `png` crate) and
//! SVG (plotters' SVG backend into a string). Each writes the file only once drawing has
//! succeeded, and names it in every error.

use std::io::BufWriter;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, DrawingBackend, IntoDrawingArea, SVGBackend};

use super::ImageFormat;
use super::text::GlyphBackend;
use crate::ReportError;

/// Something that draws itself on any backend.
pub(crate) trait Figure {
    /// Draw on `area` (the whole image) under `title`.
    fn draw<DB: DrawingBackend>(
        &self,
        title: &str,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), String>;
}

/// Draw `figure` into `path` as `format`, `size` = (width, height) in pixels.
pub(crate) fn render(
    path: &Path,
    format: ImageFormat,
    size: (u32, u32),
    title: &str,
    figure: &impl Figure,
) -> Result<(), ReportError> {
    let draw_err = |message: String| ReportError::Draw {
        path: path.to_path_buf(),
        message,
    };
    let io_err = |source: std::io::Error| ReportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let (w, h) = size;
    if w < 200 || h < 150 || w > 20_000 || h > 20_000 {
        return Err(draw_err(format!(
            "image size {w}×{h} px is outside 200×150 to 20000×20000"
        )));
    }
    match format {
        ImageFormat::Png => {
            let mut rgb = vec![0u8; w as usize * h as usize * 3];
            {
                let font = super::font::font_ref().map_err(draw_err)?;
                let backend = GlyphBackend::new(BitMapBackend::with_buffer(&mut rgb, size), font);
                let area = backend.into_drawing_area();
                figure.draw(title, &area).map_err(draw_err)?;
                area.present().map_err(|e| draw_err(e.to_string()))?;
            }
            let file = std::fs::File::create(path).map_err(io_err)?;
            let mut enc = png::Encoder::new(BufWriter::new(file), w, h);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let png_err = |e: png::EncodingError| match e {
                png::EncodingError::IoError(io) => io_err(io),
                other => draw_err(other.to_string()),
            };
            let mut writer = enc.write_header().map_err(png_err)?;
            writer.write_image_data(&rgb).map_err(png_err)?;
            writer.finish().map_err(png_err)?;
        }
        ImageFormat::Svg => {
            let mut svg = String::new();
            {
                let area = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                figure.draw(title, &area).map_err(draw_err)?;
                area.present().map_err(|e| draw_err(e.to_string()))?;
            }
            std::fs::write(path, svg).map_err(io_err)?;
        }
    }
    Ok(())
}

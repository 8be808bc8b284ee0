//! Turning a figure into files: an SVG (text as text, for papers and browsers) and a PNG
//! (pixels, for READMEs and quick looks), both drawn by the same code.
//!
//! Text is laid out and rasterised with DejaVu Sans (`assets/fonts/DejaVuSans.ttf`, its
//! licence beside it), embedded in the binary and registered with plotters as
//! `sans-serif`, so that figures need no system fonts or libraries. The PNG is encoded
//! with the `png` crate from plotters' RGB buffer (plotters' own encoder would bring a
//! second image crate). Both outputs depend only on the figure's data: the same data
//! gives the same bytes.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::PlotError;
use spikewalk_engine::runs::{write_atomic, RunError};

/// The font family every figure's text uses.
pub const FONT: &str = "sans-serif";

/// DejaVu Sans, drawn into every PNG and measured for every layout.
static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// A figure that can draw itself on any plotters backend.
pub trait Figure {
    /// Width and height in pixels (the SVG's user units).
    fn size(&self) -> (u32, u32);

    /// Draws the figure onto `root`, already filled white.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// A plotters drawing error as text.
pub fn draw_error<E: std::error::Error + Send + Sync>(error: DrawingAreaErrorKind<E>) -> String {
    error.to_string()
}

/// Registers the embedded font with plotters, once per process.
fn register_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// The figure as an SVG document.
pub fn render_svg(figure: &impl Figure, name: &str) -> Result<String, PlotError> {
    register_font()?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, figure.size()).into_drawing_area();
        draw_on(figure, &root).map_err(|what| PlotError::Draw {
            figure: name.to_owned(),
            what,
        })?;
    }
    Ok(text)
}

/// The figure as a PNG file's bytes (8-bit RGB).
pub fn render_png(figure: &impl Figure, name: &str) -> Result<Vec<u8>, PlotError> {
    register_font()?;
    let (width, height) = figure.size();
    let mut pixels = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        draw_on(figure, &root).map_err(|what| PlotError::Draw {
            figure: name.to_owned(),
            what,
        })?;
    }
    encode_png(&pixels, width, height).map_err(|what| PlotError::Draw {
        figure: name.to_owned(),
        what,
    })
}

fn draw_on<DB: DrawingBackend>(
    figure: &impl Figure,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(draw_error)?;
    figure.draw(root)?;
    root.present().map_err(draw_error)
}

fn encode_png(pixels: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder
        .write_header()
        .map_err(|error| format!("PNG encoding: {error}"))?;
    writer
        .write_image_data(pixels)
        .map_err(|error| format!("PNG encoding: {error}"))?;
    writer
        .finish()
        .map_err(|error| format!("PNG encoding: {error}"))?;
    Ok(bytes)
}

/// Writes `figure` as `DIR/<stem>.svg` and `DIR/<stem>.png` (`dir` is created if needed)
/// and returns both paths.
pub fn write_figure(
    figure: &impl Figure,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let svg = render_svg(figure, stem)?;
    let png = render_png(figure, stem)?;
    let mut written = Vec::new();
    for (extension, bytes) in [("svg", svg.into_bytes()), ("png", png)] {
        let path = dir.join(format!("{stem}.{extension}"));
        // Atomically: an interrupted write or a full disk leaves the old figure or none.
        write_atomic(&path, &bytes).map_err(|error| match error {
            RunError::Io { path, source } => PlotError::Io { path, source },
            other => PlotError::Io {
                path: path.clone(),
                source: std::io::Error::other(other.to_string()),
            },
        })?;
        written.push(path);
    }
    Ok(written)
}

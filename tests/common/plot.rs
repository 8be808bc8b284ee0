//! Checks of figure files for the plot and study tests: PNGs decoded with the png crate,
//! SVGs checked for balanced tags and read for their text.
#![allow(dead_code)]

use std::collections::HashSet;
use std::path::Path;

/// A decoded 8-bit RGB image.
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// Row-major RGB pixels.
    pub pixels: Vec<[u8; 3]>,
}

impl Image {
    /// Distinct colours in the image.
    pub fn colours(&self) -> HashSet<[u8; 3]> {
        self.pixels.iter().copied().collect()
    }

    /// The fraction of pixels that are not white.
    pub fn inked(&self) -> f64 {
        let inked = self
            .pixels
            .iter()
            .filter(|&&p| p != [255, 255, 255])
            .count();
        inked as f64 / self.pixels.len() as f64
    }

    /// How many pixels have exactly `colour`.
    pub fn count(&self, colour: [u8; 3]) -> usize {
        self.pixels.iter().filter(|&&p| p == colour).count()
    }
}

/// Decodes the PNG at `path`, which must be 8-bit RGB.
pub fn decode_png(path: &Path) -> Image {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{} is not a PNG: {e}", path.display()));
    let mut buffer = vec![0; reader.output_buffer_size().expect("a sane size")];
    let info = reader
        .next_frame(&mut buffer)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    assert_eq!(info.bit_depth, png::BitDepth::Eight, "{}", path.display());
    let pixels = buffer[..info.buffer_size()]
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    Image {
        width: info.width,
        height: info.height,
        pixels,
    }
}

/// Asserts that `svg` is one `<svg>` element whose tags all close in order, and returns
/// the contents of its `<text>` elements.
pub fn svg_texts(svg: &str) -> Vec<String> {
    assert!(
        svg.trim_start().starts_with("<svg"),
        "not an SVG: {:.80}",
        svg
    );
    let mut open: Vec<String> = Vec::new();
    let mut texts = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find('<') {
        let content = &rest[..start];
        if open.last().is_some_and(|tag| tag == "text") {
            texts.push(unescape(content.trim()));
        }
        let after = &rest[start + 1..];
        let end = after.find('>').expect("every tag closes");
        let tag = &after[..end];
        if tag.starts_with('?') || tag.starts_with('!') || tag.ends_with('/') {
            // A declaration, a comment or a self-closing element.
        } else if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(
                open.pop().as_deref(),
                Some(name.trim()),
                "a closing tag that closes nothing open"
            );
        } else {
            open.push(tag.split_whitespace().next().unwrap_or_default().to_owned());
        }
        rest = &after[end + 1..];
        if open.is_empty() {
            assert!(rest.trim().is_empty(), "content after </svg>");
            break;
        }
    }
    assert!(open.is_empty(), "unclosed elements: {open:?}");
    texts
}

/// Text with XML's five entities replaced by their characters.
fn unescape(text: &str) -> String {
    text.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Reads the SVG at `path` and returns its texts (see [`svg_texts`]).
pub fn read_svg_texts(path: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    svg_texts(&svg)
}

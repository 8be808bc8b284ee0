//! Heatmaps of a lesion study's matrices: one cell per (row, column) pair, labelled on both
//! edges (`a0`…), its value written in it (3 significant digits; the CSV keeps them all),
//! and a colour scale beside it.
//!
//! The colour scale (viridis, dark = low) spans the off-diagonal cells only: the diagonal
//! of a lesion matrix is the silenced network itself, whose change dwarfs the others', and
//! the question is how the *other* networks change. Diagonal cells are grey, with their
//! values written in them; cells without a value (NaN) are white and say `n/a`.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::output::{draw_error, Figure, FONT};
use spikewalk_engine::lesion::matrix::LabelledMatrix;

/// One matrix as a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatmapFigure {
    /// The matrix.
    pub matrix: LabelledMatrix,
    /// A line about the study it comes from (genome, mode, steps).
    pub subtitle: String,
}

/// Several matrices side by side, three to a row, under one title.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatmapGrid {
    /// The title.
    pub title: String,
    /// A line about the study (genome, mode, steps).
    pub subtitle: String,
    /// The matrices.
    pub matrices: Vec<LabelledMatrix>,
}

const PANEL: (u32, u32) = (620, 600);
const COLUMNS: usize = 3;
const GREY: RGBColor = RGBColor(222, 222, 222);
const DARK_TEXT: RGBColor = RGBColor(20, 20, 20);
const FAINT_TEXT: RGBColor = RGBColor(90, 90, 90);

/// Viridis at nine evenly spaced points (matplotlib's table), interpolated between.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 82, 139),
    (44, 114, 142),
    (33, 145, 140),
    (40, 174, 128),
    (94, 201, 98),
    (173, 220, 48),
    (253, 231, 37),
];

/// The colour of `t` in [0, 1] (clamped) on the viridis scale.
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let position = t * (VIRIDIS.len() - 1) as f64;
    let below = (position.floor() as usize).min(VIRIDIS.len() - 2);
    let fraction = position - below as f64;
    let (a, b) = (VIRIDIS[below], VIRIDIS[below + 1]);
    let mix = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * fraction).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// `value` with 3 significant digits (scientific below 0.001 and from 10000), `n/a` for NaN.
pub fn format_value(value: f64) -> String {
    if value.is_nan() {
        return "n/a".into();
    }
    if value == 0.0 {
        return "0".into();
    }
    let magnitude = value.abs();
    if !magnitude.is_finite() {
        return value.to_string();
    }
    if !(1e-3..1e4).contains(&magnitude) {
        return format!("{value:.2e}");
    }
    let digits = magnitude.log10().floor() as i32;
    let decimals = (2 - digits).max(0) as usize;
    format!("{value:.decimals$}")
}

/// The range the colour scale spans: the off-diagonal finite values, from 0 when none is
/// negative; `(0, 1)` when there are none, and one unit wide when all are equal.
pub fn colour_range(matrix: &LabelledMatrix) -> (f64, f64) {
    let values = (0..matrix.rows())
        .flat_map(|row| (0..matrix.columns()).map(move |column| (row, column)))
        .filter(|&(row, column)| !on_diagonal(matrix, row, column))
        .map(|(row, column)| matrix.get(row, column))
        .filter(|value| value.is_finite());
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !low.is_finite() {
        return (0.0, 1.0);
    }
    let low = low.min(0.0);
    if high > low {
        (low, high)
    } else {
        (low, low + 1.0)
    }
}

/// Whether a cell is on the diagonal of a matrix whose rows and columns are the same
/// networks.
fn on_diagonal(matrix: &LabelledMatrix, row: usize, column: usize) -> bool {
    row == column && matrix.row_labels == matrix.column_labels
}

fn diagonal_note(matrix: &LabelledMatrix) -> Option<&'static str> {
    if matrix.row_labels != matrix.column_labels {
        return None;
    }
    Some(if matrix.row_axis == "lesioned" {
        "grey diagonal: the silenced network itself, not on the colour scale"
    } else {
        "grey diagonal: each network with itself, not on the colour scale"
    })
}

impl Figure for HeatmapFigure {
    fn size(&self) -> (u32, u32) {
        (PANEL.0 + 140, PANEL.1 + 80)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (header, body) = root.split_vertically(90);
        draw_header(&header, &self.matrix.name, &self.subtitle, 24)?;
        let (width, _) = header.dim_in_pixel();
        let description = wrap(&self.matrix.description, (width as usize - 40) / 7);
        let style = TextStyle::from((FONT, 13).into_font())
            .color(&FAINT_TEXT)
            .pos(Pos::new(HPos::Center, VPos::Top));
        for (line, text) in description.iter().take(2).enumerate() {
            header
                .draw(&Text::new(
                    text.clone(),
                    ((width / 2) as i32, 56 + 16 * line as i32),
                    style.clone(),
                ))
                .map_err(draw_error)?;
        }
        let body = body.margin(0, 0, 40, 40);
        draw_panel(&body, &self.matrix, false)
    }
}

impl Figure for HeatmapGrid {
    fn size(&self) -> (u32, u32) {
        let rows = self.matrices.len().div_ceil(COLUMNS).max(1);
        let columns = self.matrices.len().clamp(1, COLUMNS);
        (PANEL.0 * columns as u32, PANEL.1 * rows as u32 + 70)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (header, body) = root.split_vertically(70);
        draw_header(&header, &self.title, &self.subtitle, 26)?;
        let rows = self.matrices.len().div_ceil(COLUMNS).max(1);
        let columns = self.matrices.len().clamp(1, COLUMNS);
        let panels = body.split_evenly((rows, columns));
        for (panel, matrix) in panels.iter().zip(&self.matrices) {
            draw_panel(panel, matrix, true)?;
        }
        Ok(())
    }
}

fn draw_header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    size: u32,
) -> Result<(), String> {
    let (width, _) = area.dim_in_pixel();
    let centre = (width / 2) as i32;
    let title_style =
        TextStyle::from((FONT, size).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    area.draw(&Text::new(title.to_owned(), (centre, 8), title_style))
        .map_err(draw_error)?;
    let subtitle_style = TextStyle::from((FONT, 15).into_font())
        .color(&FAINT_TEXT)
        .pos(Pos::new(HPos::Center, VPos::Top));
    area.draw(&Text::new(
        subtitle.to_owned(),
        (centre, 14 + size as i32),
        subtitle_style,
    ))
    .map_err(draw_error)
}

/// Draws one matrix into `area`: (with `named`) its name on top, the column axis and
/// labels, the row axis and labels, the cells, the colour scale and the diagonal's note.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    matrix: &LabelledMatrix,
    named: bool,
) -> Result<(), String> {
    let (width, height) = area.dim_in_pixel();
    let (rows, columns) = (matrix.rows(), matrix.columns());
    if rows == 0 || columns == 0 {
        return Ok(());
    }
    let top = if named { 92 } else { 56 };
    let (left, right, bottom) = (78, 110, 40);
    let cell = ((width as i32 - left - right) / columns as i32)
        .min((height as i32 - top - bottom) / rows as i32)
        .max(8);
    let grid_width = cell * columns as i32;
    let grid_height = cell * rows as i32;
    // Centre the grid and its colour bar horizontally.
    let x0 = left + ((width as i32 - left - right - grid_width) / 2).max(0);
    let y0 = top;
    let text = |size: i32, colour: RGBColor, h: HPos, v: VPos| TextStyle {
        font: (FONT, size as u32).into_font(),
        color: colour.to_backend_color(),
        pos: Pos::new(h, v),
    };
    let draw_text = |content: String, at: (i32, i32), style: TextStyle| {
        area.draw(&Text::new(content, at, style))
            .map_err(draw_error)
    };

    if named {
        draw_text(
            matrix.name.clone(),
            (x0 + grid_width / 2, 10),
            text(20, DARK_TEXT, HPos::Center, VPos::Top),
        )?;
    }
    // Column axis and labels above the grid, row axis (rotated) and labels left of it.
    draw_text(
        format!("{} network", matrix.column_axis),
        (x0 + grid_width / 2, y0 - 48),
        text(15, DARK_TEXT, HPos::Center, VPos::Top),
    )?;
    let label_size = (cell / 4).clamp(11, 15);
    for (column, label) in matrix.column_labels.iter().enumerate() {
        draw_text(
            label.clone(),
            (x0 + cell * column as i32 + cell / 2, y0 - 8),
            text(label_size, DARK_TEXT, HPos::Center, VPos::Bottom),
        )?;
    }
    let axis_style = text(15, DARK_TEXT, HPos::Center, VPos::Top)
        .transform(plotters::style::FontTransform::Rotate270);
    draw_text(
        format!("{} network", matrix.row_axis),
        (x0 - 70, y0 + grid_height / 2),
        axis_style,
    )?;
    for (row, label) in matrix.row_labels.iter().enumerate() {
        draw_text(
            label.clone(),
            (x0 - 8, y0 + cell * row as i32 + cell / 2),
            text(label_size, DARK_TEXT, HPos::Right, VPos::Center),
        )?;
    }

    let (low, high) = colour_range(matrix);
    let value_size = (cell / 4).clamp(9, 15);
    for row in 0..rows {
        for column in 0..columns {
            let value = matrix.get(row, column);
            let (fill, ink) = if value.is_nan() {
                (WHITE, FAINT_TEXT)
            } else if on_diagonal(matrix, row, column) {
                (GREY, DARK_TEXT)
            } else {
                let t = (value - low) / (high - low);
                let ink = if t < 0.6 { WHITE } else { DARK_TEXT };
                (viridis(t), ink)
            };
            let cx = x0 + cell * column as i32;
            let cy = y0 + cell * row as i32;
            area.draw(&Rectangle::new(
                [(cx, cy), (cx + cell, cy + cell)],
                fill.filled(),
            ))
            .map_err(draw_error)?;
            area.draw(&Rectangle::new(
                [(cx, cy), (cx + cell, cy + cell)],
                WHITE.stroke_width(1),
            ))
            .map_err(draw_error)?;
            draw_text(
                format_value(value),
                (cx + cell / 2, cy + cell / 2),
                text(value_size, ink, HPos::Center, VPos::Center),
            )?;
        }
    }

    // The colour scale: a vertical bar of 4-pixel bands, high at the top, with five
    // labelled ticks.
    let bar_x = x0 + grid_width + 22;
    let bar_width = 18;
    let bands = (grid_height / 4).max(2);
    for band in 0..bands {
        let t = 1.0 - band as f64 / (bands - 1) as f64;
        let top = y0 + grid_height * band / bands;
        let bottom = y0 + grid_height * (band + 1) / bands;
        area.draw(&Rectangle::new(
            [(bar_x, top), (bar_x + bar_width, bottom)],
            viridis(t).filled(),
        ))
        .map_err(draw_error)?;
    }
    area.draw(&Rectangle::new(
        [(bar_x, y0), (bar_x + bar_width, y0 + grid_height)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))
    .map_err(draw_error)?;
    for tick in 0..5 {
        let fraction = tick as f64 / 4.0;
        let y = y0 + grid_height - (fraction * grid_height as f64).round() as i32;
        area.draw(&PathElement::new(
            [(bar_x + bar_width, y), (bar_x + bar_width + 5, y)],
            RGBColor(120, 120, 120).stroke_width(1),
        ))
        .map_err(draw_error)?;
        draw_text(
            format_value(low + fraction * (high - low)),
            (bar_x + bar_width + 8, y),
            text(12, DARK_TEXT, HPos::Left, VPos::Center),
        )?;
    }
    if let Some(note) = diagonal_note(matrix) {
        draw_text(
            note.to_owned(),
            (x0 + grid_width / 2, y0 + grid_height + 12),
            text(12, FAINT_TEXT, HPos::Center, VPos::Top),
        )?;
    }
    Ok(())
}

/// `text` cut into lines of at most `width` characters at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(line) if line.len() + 1 + word.len() <= width.max(1) => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_owned()),
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_keep_three_significant_digits() {
        assert_eq!(format_value(0.0), "0");
        assert_eq!(format_value(0.001234), "0.00123");
        assert_eq!(format_value(0.5), "0.500");
        assert_eq!(format_value(12.345), "12.3");
        assert_eq!(format_value(1234.4), "1234");
        assert_eq!(format_value(0.0000123), "1.23e-5");
        assert_eq!(format_value(f64::NAN), "n/a");
    }

    #[test]
    fn the_colour_scale_spans_the_off_diagonal_cells_from_zero() {
        let labels = vec!["a0".to_owned(), "a1".to_owned(), "a2".to_owned()];
        let matrix = LabelledMatrix::square(
            "m",
            "d",
            ("lesioned", "affected"),
            &labels,
            |row, column| {
                if row == column {
                    100.0
                } else {
                    (row + column) as f64
                }
            },
        );
        assert_eq!(colour_range(&matrix), (0.0, 3.0));
        let flat = LabelledMatrix::square("m", "d", ("source", "target"), &labels, |_, _| 0.5);
        assert_eq!(colour_range(&flat), (0.0, 0.5));
        let zeros = LabelledMatrix::square("m", "d", ("source", "target"), &labels, |_, _| 0.0);
        assert_eq!(colour_range(&zeros), (0.0, 1.0));
    }

    #[test]
    fn viridis_runs_from_dark_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 145, 140));
        assert_eq!(viridis(2.0), viridis(1.0));
    }
}

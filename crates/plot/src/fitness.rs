//! The fitness figure: fitness over generations, lower is better. The populations' best so
//! far as a median line inside a 25-75 % band inside a min-max band, and one line per run
//! for the run's best so far (one run for a run directory, one per seed for a study, whose
//! bands then pool every seed's populations). Thin dashed lines mark fitness 30 and 90, the
//! study table's thresholds.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::output::{draw_error, Figure, FONT};
use spikewalk_engine::runs::history::{pooled_spread, FitnessHistory, GenerationSpread};
use spikewalk_engine::study::{REACHED_FITNESS, STUCK_FITNESS};

/// One run's best so far per generation.
#[derive(Debug, Clone, PartialEq)]
pub struct FitnessLine {
    /// The legend's text.
    pub label: String,
    /// `(generation, best so far)`.
    pub points: Vec<(usize, f64)>,
}

/// The fitness figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct FitnessFigure {
    /// The title.
    pub title: String,
    /// The line under the title (what was run).
    pub subtitle: String,
    /// Per generation, the spread of the populations' best so far.
    pub spread: Vec<GenerationSpread>,
    /// What the spread is taken over, for the legend ("30 populations").
    pub spread_label: String,
    /// The runs' best so far.
    pub lines: Vec<FitnessLine>,
}

/// The median and the band fills: one hue, two strengths.
const BAND: RGBColor = RGBColor(31, 119, 180);
/// The runs' lines: the first is the run's (or the first seed's) best so far.
const LINE_COLOURS: [RGBColor; 8] = [
    RGBColor(214, 39, 40),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(23, 190, 207),
];

impl FitnessFigure {
    /// The figure of one run.
    pub fn of_run(history: &FitnessHistory, title: String, subtitle: String) -> Self {
        let spread = history.spread();
        let line = FitnessLine {
            label: "run's best so far".into(),
            points: spread
                .iter()
                .map(|generation| (generation.generation, generation.best_so_far))
                .collect(),
        };
        Self {
            title,
            subtitle,
            spread,
            spread_label: format!("{} populations", history.populations.len()),
            lines: vec![line],
        }
    }

    /// The figure of a study: one best-so-far line per seed, the bands over all seeds'
    /// populations together.
    pub fn of_study(
        seeds: &[u64],
        histories: &[FitnessHistory],
        title: String,
        subtitle: String,
    ) -> Self {
        let lines = seeds
            .iter()
            .zip(histories)
            .map(|(seed, history)| FitnessLine {
                label: format!("seed {seed}: run's best so far"),
                points: history
                    .spread()
                    .iter()
                    .map(|generation| (generation.generation, generation.best_so_far))
                    .collect(),
            })
            .collect();
        let populations: usize = histories.iter().map(|h| h.populations.len()).sum();
        Self {
            title,
            subtitle,
            spread: pooled_spread(histories),
            spread_label: format!("{populations} populations of {} seeds", histories.len()),
            lines,
        }
    }

    /// The fitness range shown: every plotted value, 100 (a robot that stands still) and a
    /// margin, in steps of 10 below.
    fn y_range(&self) -> (f64, f64) {
        let values = self
            .spread
            .iter()
            .flat_map(|g| [g.populations.min, g.populations.max])
            .chain(self.lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)))
            .filter(|v| v.is_finite());
        let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let low = if low.is_finite() { low } else { 0.0 };
        let high = high.max(100.0);
        // Values beyond ±1e300 (a damaged or hostile file) are drawn at the edge: a wider
        // range would overflow to an infinite span, on which the axis never ends.
        let low = low.max(-MAX_SHOWN_FITNESS);
        let high = high.min(MAX_SHOWN_FITNESS);
        (((low - 2.0) / 10.0).floor() * 10.0, high + 2.0)
    }
}

/// The largest fitness magnitude the axis spans.
const MAX_SHOWN_FITNESS: f64 = 1e300;

impl Figure for FitnessFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 620)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (header, body) = root.split_vertically(64);
        let (width, _) = header.dim_in_pixel();
        let centre = (width / 2) as i32;
        let title = TextStyle::from((FONT, 24).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
        header
            .draw(&Text::new(self.title.clone(), (centre, 10), title))
            .map_err(draw_error)?;
        let subtitle = TextStyle::from((FONT, 15).into_font())
            .color(&RGBColor(80, 80, 80))
            .pos(Pos::new(HPos::Center, VPos::Top));
        header
            .draw(&Text::new(self.subtitle.clone(), (centre, 40), subtitle))
            .map_err(draw_error)?;

        let generations = self.spread.last().map_or(1, |g| g.generation + 1);
        let x_max = (generations - 1).max(1);
        let (y_min, y_max) = self.y_range();
        // The legend has a column of its own beside the chart: it never covers a curve,
        // wherever the curves go.
        let (body_width, _) = body.dim_in_pixel();
        let (plot_area, legend_area) =
            body.split_horizontally(body_width.saturating_sub(LEGEND_WIDTH));
        let shown = |v: f64| v.clamp(y_min, y_max);
        let mut chart = ChartBuilder::on(&plot_area)
            .margin_left(10)
            .margin_right(30)
            .margin_bottom(10)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0..x_max, y_min..y_max)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_desc("generation")
            .y_desc("best fitness so far (lower is better)")
            .axis_desc_style((FONT, 16))
            .label_style((FONT, 14))
            .x_labels(12)
            .y_labels(10)
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()
            .map_err(draw_error)?;

        for threshold in [REACHED_FITNESS, STUCK_FITNESS] {
            if threshold > y_min && threshold < y_max {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(0, threshold), (x_max, threshold)],
                        6,
                        6,
                        RGBColor(150, 150, 150).stroke_width(1),
                    ))
                    .map_err(draw_error)?;
            }
        }

        let band = |upper: fn(&GenerationSpread) -> f64, lower: fn(&GenerationSpread) -> f64| {
            let mut points: Vec<(usize, f64)> = self
                .spread
                .iter()
                .map(|g| (g.generation, shown(upper(g))))
                .collect();
            points.extend(
                self.spread
                    .iter()
                    .rev()
                    .map(|g| (g.generation, shown(lower(g)))),
            );
            points
        };
        let outer = BAND.mix(0.14);
        chart
            .draw_series(std::iter::once(Polygon::new(
                band(|g| g.populations.max, |g| g.populations.min),
                outer.filled(),
            )))
            .map_err(draw_error)?;
        let inner = BAND.mix(0.32);
        chart
            .draw_series(std::iter::once(Polygon::new(
                band(|g| g.populations.q75, |g| g.populations.q25),
                inner.filled(),
            )))
            .map_err(draw_error)?;
        chart
            .draw_series(LineSeries::new(
                self.spread
                    .iter()
                    .map(|g| (g.generation, shown(g.populations.median))),
                BAND.stroke_width(2),
            ))
            .map_err(draw_error)?;
        for (index, line) in self.lines.iter().enumerate() {
            let colour = LINE_COLOURS[index % LINE_COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    line.points.iter().map(|&(g, v)| (g, shown(v))),
                    colour.stroke_width(2),
                ))
                .map_err(draw_error)?;
        }

        let mut entries = vec![
            (
                format!("min-max of {}", self.spread_label),
                Swatch::Fill(outer),
            ),
            ("25-75 %".to_owned(), Swatch::Fill(inner)),
            ("median".to_owned(), Swatch::Line(BAND.to_rgba())),
        ];
        entries.extend(self.lines.iter().enumerate().map(|(index, line)| {
            let colour = LINE_COLOURS[index % LINE_COLOURS.len()];
            (line.label.clone(), Swatch::Line(colour.to_rgba()))
        }));
        // The chart's plotting area starts below its top margin; the legend lines up.
        let top = chart.plotting_area().get_pixel_range().1.start - legend_area.get_base_pixel().1;
        draw_legend(&legend_area, top.max(0), &entries)?;
        Ok(())
    }
}

/// Width of the legend's column, right of the chart.
const LEGEND_WIDTH: u32 = 250;
/// Height of one legend row: more than the text's, so rows never touch.
const LEGEND_ROW: i32 = 22;
/// The legend's text size.
const LEGEND_FONT: u32 = 14;

/// How a legend entry is marked.
#[derive(Debug, Clone, Copy)]
enum Swatch {
    /// A filled box (a band).
    Fill(RGBAColor),
    /// A short line (a curve).
    Line(RGBAColor),
}

/// Draws `entries` one per row, `top` pixels down `area`, in a frame: rows a fixed height
/// apart so that no two labels meet, a label too wide for the column wrapped onto the
/// next row. Entries beyond what the column holds are counted in a last row ("... and 3
/// more").
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    top: i32,
    entries: &[(String, Swatch)],
) -> Result<(), String> {
    let (width, height) = area.dim_in_pixel();
    let fits = ((height as i32 - top - 12) / LEGEND_ROW).max(1) as usize;
    let text_style =
        TextStyle::from((FONT, LEGEND_FONT).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let (left, swatch_width, gap) = (12, 20, 8);
    let room = width as i32 - left - swatch_width - gap - 16;
    let measure = |text: &str| {
        area.estimate_text_size(text, &text_style)
            .map_or(0, |(w, _)| w as i32)
    };
    // Each entry's rows: its swatch on the first.
    let mut rows: Vec<(String, Option<Swatch>)> = Vec::new();
    let mut shown = 0;
    for (index, (label, swatch)) in entries.iter().enumerate() {
        let lines = wrap(label, room, &measure);
        let after = rows.len() + lines.len();
        // Room must stay for the count of what is left out, unless this is the last entry.
        let last = index + 1 == entries.len();
        if after > fits || (!last && after == fits) {
            break;
        }
        for (line_index, line) in lines.into_iter().enumerate() {
            rows.push((line, (line_index == 0).then_some(*swatch)));
        }
        shown += 1;
    }
    if shown < entries.len() {
        rows.push((format!("... and {} more", entries.len() - shown), None));
    }
    let widest = rows
        .iter()
        .map(|(line, _)| measure(line))
        .max()
        .unwrap_or(0);
    let frame_right = left + swatch_width + gap + widest + 16;
    let frame_bottom = top + LEGEND_ROW * rows.len() as i32 + 8;
    area.draw(&Rectangle::new(
        [(left - 6, top), (frame_right, frame_bottom)],
        ShapeStyle::from(RGBColor(200, 200, 200)).stroke_width(1),
    ))
    .map_err(draw_error)?;
    for (index, (label, swatch)) in rows.iter().enumerate() {
        let y = top + 4 + LEGEND_ROW * index as i32 + LEGEND_ROW / 2;
        match swatch {
            Some(Swatch::Fill(colour)) => area
                .draw(&Rectangle::new(
                    [(left, y - 6), (left + swatch_width, y + 6)],
                    colour.filled(),
                ))
                .map_err(draw_error)?,
            Some(Swatch::Line(colour)) => area
                .draw(&PathElement::new(
                    [(left, y), (left + swatch_width, y)],
                    colour.stroke_width(2),
                ))
                .map_err(draw_error)?,
            None => {}
        }
        area.draw(&Text::new(
            label.clone(),
            (left + swatch_width + gap, y),
            text_style.clone(),
        ))
        .map_err(draw_error)?;
    }
    Ok(())
}

/// `text` in lines at most `room` pixels wide by `measure`, broken at spaces; a word wider
/// than a line is cut with an ellipsis.
fn wrap(text: &str, room: i32, measure: &impl Fn(&str) -> i32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let joined = if line.is_empty() {
            word.to_owned()
        } else {
            format!("{line} {word}")
        };
        if measure(&joined) <= room || line.is_empty() {
            line = joined;
        } else {
            lines.push(std::mem::take(&mut line));
            line = word.to_owned();
        }
    }
    lines.push(line);
    lines
        .into_iter()
        .map(|line| fit_text(&line, room, measure))
        .collect()
}

/// `text`, cut with an ellipsis to at most `room` pixels wide by `measure`.
fn fit_text(text: &str, room: i32, measure: &impl Fn(&str) -> i32) -> String {
    if measure(text) <= room {
        return text.to_owned();
    }
    let mut chars: Vec<char> = text.chars().collect();
    while !chars.is_empty() {
        chars.pop();
        let cut: String = chars.iter().collect::<String>() + "...";
        if measure(&cut) <= room {
            return cut;
        }
    }
    "...".to_owned()
}

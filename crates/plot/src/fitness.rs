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
        (((low - 2.0) / 10.0).floor() * 10.0, high + 2.0)
    }
}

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
        let mut chart = ChartBuilder::on(&body)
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
                .map(|g| (g.generation, upper(g)))
                .collect();
            points.extend(self.spread.iter().rev().map(|g| (g.generation, lower(g))));
            points
        };
        let outer = BAND.mix(0.14);
        chart
            .draw_series(std::iter::once(Polygon::new(
                band(|g| g.populations.max, |g| g.populations.min),
                outer.filled(),
            )))
            .map_err(draw_error)?
            .label(format!("min-max of {}", self.spread_label))
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], outer.filled()));
        let inner = BAND.mix(0.32);
        chart
            .draw_series(std::iter::once(Polygon::new(
                band(|g| g.populations.q75, |g| g.populations.q25),
                inner.filled(),
            )))
            .map_err(draw_error)?
            .label("25-75 %")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], inner.filled()));
        chart
            .draw_series(LineSeries::new(
                self.spread
                    .iter()
                    .map(|g| (g.generation, g.populations.median)),
                BAND.stroke_width(2),
            ))
            .map_err(draw_error)?
            .label("median")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BAND.stroke_width(2)));
        for (index, line) in self.lines.iter().enumerate() {
            let colour = LINE_COLOURS[index % LINE_COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    line.points.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(draw_error)?
                .label(line.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .label_font((FONT, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(draw_error)?;
        Ok(())
    }
}

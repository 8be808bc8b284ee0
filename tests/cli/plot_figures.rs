//! The figures' data and drawing, through the library: the fitness figure's quartiles on a
//! hand-made summary.csv, and figures that render to the same bytes every time.

use crate::support::plot::svg_texts;
use spikewalk_engine::runs::history::Spread;
use spikewalk_plot::{render_png, render_svg, run_figure};

const HEADER: &str = "generation,population,best,mean,median,worst,best_so_far,sigma";

/// Four populations over three generations; population 3 stops after generation 0, so its
/// best so far (60) carries over. Best so far per generation and population:
///
/// | gen | p0 | p1 | p2  | p3 |
/// |-----|----|----|-----|----|
/// | 0   | 90 | 80 | 100 | 60 |
/// | 1   | 70 | 80 | 95  | (60) |
/// | 2   | 70 | 50 | 95  | (60) |
fn hand_made_run(name: &str) -> crate::support::TestDir {
    let dir = crate::support::fresh_dir(name);
    let rows = [
        "0,0,90.0,95.0,95.0,99.0,90.0,1.0",
        "0,1,80.0,95.0,95.0,99.0,80.0,1.0",
        "0,2,101.0,105.0,105.0,110.0,100.0,1.0",
        "0,3,60.0,70.0,70.0,80.0,60.0,1.0",
        "1,0,70.0,95.0,95.0,99.0,70.0,0.9",
        "1,1,85.0,95.0,95.0,99.0,80.0,0.9",
        "1,2,95.0,105.0,105.0,110.0,95.0,0.9",
        "2,0,75.0,95.0,95.0,99.0,70.0,0.8",
        "2,1,50.0,95.0,95.0,99.0,50.0,0.8",
        "2,2,96.0,105.0,105.0,110.0,95.0,0.8",
    ];
    std::fs::write(
        dir.join("summary.csv"),
        format!("{HEADER}\n{}\n", rows.join("\n")),
    )
    .unwrap();
    dir
}

#[test]
fn the_fitness_figure_draws_the_quartiles_of_the_populations_best_so_far() {
    let dir = hand_made_run("plot-quartiles");
    let figure = run_figure(&dir).unwrap();
    let spread: Vec<(usize, Spread, usize)> = figure
        .spread
        .iter()
        .map(|g| (g.generation, g.populations, g.count))
        .collect();
    // numpy.quantile(values, [0, .25, .5, .75, 1]) of each generation's column above.
    let expected = [
        (0, [60.0, 75.0, 85.0, 92.5, 100.0]),
        (1, [60.0, 67.5, 75.0, 83.75, 95.0]),
        (2, [50.0, 57.5, 65.0, 76.25, 95.0]),
    ];
    assert_eq!(spread.len(), expected.len());
    for ((generation, spread, count), (want_generation, want)) in spread.iter().zip(expected) {
        assert_eq!(*generation, want_generation);
        assert_eq!(*count, 4, "generation {generation} counts every population");
        assert_eq!(
            [
                spread.min,
                spread.q25,
                spread.median,
                spread.q75,
                spread.max
            ],
            want,
            "generation {generation}"
        );
    }
    assert_eq!(figure.lines.len(), 1);
    assert_eq!(
        figure.lines[0].points,
        vec![(0, 60.0), (1, 60.0), (2, 50.0)]
    );
    assert_eq!(figure.spread_label, "4 populations");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_figure_renders_to_the_same_svg_and_png_every_time() {
    let dir = hand_made_run("plot-same-bytes");
    let figure = run_figure(&dir).unwrap();
    let svg = render_svg(&figure, "fitness").unwrap();
    assert_eq!(svg, render_svg(&figure, "fitness").unwrap());
    let png = render_png(&figure, "fitness").unwrap();
    assert_eq!(png, render_png(&figure, "fitness").unwrap());
    let texts = svg_texts(&svg);
    for label in [
        "generation",
        "best fitness so far (lower is better)",
        "median",
    ] {
        assert!(
            texts.iter().any(|t| t == label),
            "no {label:?} in {texts:?}"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// An axis-aligned box in SVG pixels: left, top, right, bottom.
type PixelBox = [f64; 4];

fn attribute(tag: &str, name: &str) -> Option<String> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    let end = start + tag[start..].find('"')?;
    Some(tag[start..end].to_owned())
}

fn number(tag: &str, name: &str) -> f64 {
    attribute(tag, name)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number {name} in {tag}"))
}

/// The opening tags named `name` in `svg`, with the text each `<text>` holds.
fn tags<'a>(svg: &'a str, name: &str) -> Vec<(&'a str, &'a str)> {
    let open = format!("<{name} ");
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find(&open) {
        let tag_end = start + rest[start..].find('>').unwrap();
        let after = &rest[tag_end + 1..];
        let content = &after[..after.find('<').unwrap_or(0)];
        out.push((&rest[start..tag_end], content.trim()));
        rest = after;
    }
    out
}

fn points(tag: &str) -> Vec<(f64, f64)> {
    attribute(tag, "points")
        .unwrap_or_default()
        .split_whitespace()
        .map(|pair| {
            let (x, y) = pair.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

fn inside(b: &PixelBox, (x, y): (f64, f64)) -> bool {
    x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3]
}

fn intersect(a: &PixelBox, b: &PixelBox) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Checks the fitness figure's SVG: its legend's labels (boxes measured generously, 0.58
/// of the font size per character, above DejaVu Sans's 0.55 average) do not meet each other
/// or leave the legend's frame, and no point of a curve or band lies in the frame. Returns
/// the labels.
fn assert_legend_clear(svg: &str) -> Vec<String> {
    let frames: Vec<PixelBox> = tags(svg, "rect")
        .into_iter()
        .filter(|(tag, _)| {
            attribute(tag, "fill").as_deref() == Some("none")
                && attribute(tag, "stroke").as_deref() == Some("#C8C8C8")
        })
        .map(|(tag, _)| {
            let (x, y) = (number(tag, "x"), number(tag, "y"));
            [x, y, x + number(tag, "width"), y + number(tag, "height")]
        })
        .collect();
    assert_eq!(frames.len(), 1, "one legend frame");
    let frame = frames[0];
    let labels: Vec<(PixelBox, String)> = tags(svg, "text")
        .into_iter()
        .filter(|(tag, _)| inside(&frame, (number(tag, "x"), number(tag, "y"))))
        .map(|(tag, text)| {
            let text = text
                .replace("&apos;", "'")
                .replace("&quot;", "\"")
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&amp;", "&");
            let size = number(tag, "font-size");
            let (x, y) = (number(tag, "x"), number(tag, "y"));
            let width = 0.58 * size * text.chars().count() as f64;
            ([x, y - 0.6 * size, x + width, y + 0.6 * size], text)
        })
        .collect();
    assert!(labels.len() >= 4, "legend labels: {labels:?}");
    for (i, (a, text_a)) in labels.iter().enumerate() {
        assert!(
            a[2] <= frame[2] + 1.0 && a[3] <= frame[3] && a[1] >= frame[1],
            "{text_a:?} leaves the legend frame {frame:?}: {a:?}"
        );
        for (b, text_b) in &labels[i + 1..] {
            assert!(!intersect(a, b), "{text_a:?} {a:?} meets {text_b:?} {b:?}");
        }
    }
    // Curves (three or more points: the swatches in the legend have two) and bands.
    let curves = tags(svg, "polyline")
        .into_iter()
        .chain(tags(svg, "polygon"))
        .map(|(tag, _)| points(tag))
        .filter(|p| p.len() >= 3);
    let mut checked = 0;
    for curve in curves {
        for &point in &curve {
            assert!(
                !inside(&frame, point),
                "{point:?} is under the legend {frame:?}"
            );
            checked += 1;
        }
    }
    assert!(checked > 0, "no curve found");
    labels.into_iter().map(|(_, text)| text).collect()
}

#[test]
fn the_legend_covers_no_curve_and_its_labels_never_meet() {
    // Fitness below 10 from the first generation: the curves run along the bottom, where
    // the legend used to be drawn over them.
    let dir = crate::support::fresh_dir("plot-legend");
    let mut rows = Vec::new();
    for generation in 0..6 {
        for population in 0..3 {
            let best = 9.0 - generation as f64 - population as f64;
            rows.push(format!(
                "{generation},{population},{best},50,50,90,{best},1.0"
            ));
        }
    }
    std::fs::write(
        dir.join("summary.csv"),
        format!("{HEADER}\n{}\n", rows.join("\n")),
    )
    .unwrap();
    let svg = render_svg(&run_figure(&dir).unwrap(), "fitness").unwrap();
    let labels = assert_legend_clear(&svg);
    assert_eq!(labels[3], "run's best so far");

    // A study of 40 seeds: more lines than the column holds are counted, not overlapped.
    let history = spikewalk_engine::runs::history::FitnessHistory::read(&dir).unwrap();
    let seeds: Vec<u64> = (1000..1040).collect();
    let histories = vec![history; seeds.len()];
    let figure = spikewalk_plot::FitnessFigure::of_study(
        &seeds,
        &histories,
        "a study".into(),
        "40 seeds".into(),
    );
    let svg = render_svg(&figure, "fitness").unwrap();
    let labels = assert_legend_clear(&svg);
    assert!(
        labels.last().unwrap().starts_with("... and ") && labels.last().unwrap().ends_with(" more"),
        "{labels:?}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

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

//! `spikewalk plot` as a user runs it: the fitness figure of a real small run and of a
//! merged --population-index run, the heatmaps of a real small lesion study, and one-line
//! errors for directories it cannot draw.

use crate::support::cli::arg as path_arg;
use crate::support::cli::spikewalk;
use std::path::Path;
use std::process::Output;

use crate::support::plot::{decode_png, read_svg_texts};
use crate::support::{fresh_dir, robot_file};

fn run_ok(args: &[&str]) -> Output {
    let out = spikewalk(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A real small run: 3 populations of 4 over 3 generations of 48-step episodes.
fn small_run(out: &Path, extra: &[&str]) {
    let robot = path_arg(&robot_file("ubot.json"));
    let world = path_arg(&robot_file("platform.json"));
    let out = path_arg(out);
    let mut args = vec![
        "evolve",
        "--robot",
        &robot,
        "--world",
        &world,
        "--steps",
        "48",
        "--popsize",
        "4",
        "--populations",
        "3",
        "--generations",
        "3",
        "--no-viz",
        "--out",
        &out,
    ];
    args.extend_from_slice(extra);
    run_ok(&args);
}

/// Asserts a failure whose stderr is one line naming the problem, without a panic.
fn assert_one_line_error(args: &[&str], needle: &str) {
    let out = spikewalk(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "{args:?}: not one line: {stderr}"
    );
    assert!(
        stderr.starts_with("error: ") && stderr.contains(needle),
        "{args:?}: stderr lacks {needle:?}: {stderr}"
    );
}

#[test]
fn plot_writes_the_fitness_figure_of_a_run_as_svg_and_png() {
    let dir = fresh_dir("plot-run");
    let run = dir.join("run");
    small_run(&run, &[]);
    let out = run_ok(&["plot", &path_arg(&run)]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.starts_with("run "), "{stdout}");
    let figures = run.join("figures");
    let texts = read_svg_texts(&figures.join("fitness.svg"));
    for label in [
        "Fitness over generations",
        "generation",
        "best fitness so far (lower is better)",
        "run's best so far",
        "min-max of 3 populations",
        "25-75 %",
        "median",
    ] {
        assert!(
            texts.iter().any(|t| t == label),
            "no {label:?} in {texts:?}"
        );
    }
    // Generations 0, 1 and 2 are labelled on the x axis.
    for tick in ["0", "1", "2"] {
        assert!(
            texts.iter().any(|t| t == tick),
            "no tick {tick} in {texts:?}"
        );
    }
    let image = decode_png(&figures.join("fitness.png"));
    assert_eq!((image.width, image.height), (1000, 620));
    assert!(image.inked() > 0.02, "nearly blank: {}", image.inked());
    assert!(
        image.colours().len() > 20,
        "too few colours for text and bands"
    );
    // The run's best-so-far line in its colour, and the median in the bands' hue.
    assert!(image.count([214, 39, 40]) > 200, "no run best-so-far line");
    assert!(image.count([31, 119, 180]) > 200, "no median line");

    // --out puts them elsewhere.
    let elsewhere = dir.join("elsewhere");
    run_ok(&["plot", &path_arg(&run), "--out", &path_arg(&elsewhere)]);
    for file in ["fitness.svg", "fitness.png"] {
        assert!(elsewhere.join(file).is_file(), "--out lacks {file}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn plot_of_a_population_index_run_needs_the_merge_and_then_draws_it() {
    let dir = fresh_dir("plot-tasks");
    for index in ["0", "1", "2"] {
        small_run(&dir, &["--population-index", index]);
    }
    assert_one_line_error(&["plot", &path_arg(&dir)], "spikewalk merge");
    run_ok(&["merge", &path_arg(&dir)]);
    run_ok(&["plot", &path_arg(&dir)]);
    let texts = read_svg_texts(&dir.join("figures/fitness.svg"));
    assert!(
        texts.iter().any(|t| t == "min-max of 3 populations"),
        "{texts:?}"
    );
    decode_png(&dir.join("figures/fitness.png"));
    std::fs::remove_dir_all(dir).unwrap();
}

/// The cells of a matrix CSV: column labels and rows of (label, values as written).
fn matrix_csv(path: &Path) -> (Vec<String>, Vec<(String, Vec<f64>)>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|line| {
            let mut cells = line.split(',');
            let label = cells.next().unwrap().to_owned();
            (label, cells.map(|c| c.parse().unwrap()).collect())
        })
        .collect();
    (header[1..].to_vec(), rows)
}

#[test]
fn plot_draws_every_matrix_of_a_lesion_study_as_a_labelled_heatmap() {
    let dir = fresh_dir("plot-lesion");
    let run = dir.join("run");
    small_run(&run, &[]);
    let lesion = dir.join("lesion");
    run_ok(&[
        "lesion",
        "--genome",
        &path_arg(&run.join("best.json")),
        "--steps",
        "120",
        "--out",
        &path_arg(&lesion),
    ]);
    let out = run_ok(&["plot", &path_arg(&lesion)]);
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("lesion study "));
    let figures = lesion.join("figures");
    let matrices = [
        ("input_mad", "lesioned", "affected"),
        ("output_mad", "lesioned", "affected"),
        ("spike_difference", "lesioned", "affected"),
        ("neuron_spike_difference", "lesioned", "affected"),
        ("van_rossum", "lesioned", "affected"),
        ("transfer_entropy", "source", "target"),
    ];
    for (name, rows, columns) in matrices {
        let texts = read_svg_texts(&figures.join(format!("{name}.svg")));
        let has = |text: &str| texts.iter().any(|t| t == text);
        assert!(has(name), "{name}: no title in {texts:?}");
        assert!(has(&format!("{rows} network")), "{name}: no row axis");
        assert!(has(&format!("{columns} network")), "{name}: no column axis");
        let (labels, cells) = matrix_csv(&lesion.join(format!("{name}.csv")));
        assert_eq!(labels.len(), 8, "the Ubot has 8 actuators");
        for label in &labels {
            let count = texts.iter().filter(|t| *t == label).count();
            assert_eq!(count, 2, "{name}: {label} labels one row and one column");
        }
        // Every cell's value is written in it, with 3 significant digits.
        for (row, values) in &cells {
            for value in values {
                let shown = spikewalk_plot::heatmap::format_value(*value);
                assert!(
                    has(&shown),
                    "{name}: row {row}: {value} not shown as {shown}"
                );
            }
        }
        let image = decode_png(&figures.join(format!("{name}.png")));
        assert_eq!((image.width, image.height), (760, 680), "{name}");
        assert!(image.inked() > 0.2, "{name}: nearly blank");
        // The colour scale's two ends are drawn.
        assert!(
            image.colours().contains(&[68, 1, 84]),
            "{name}: no dark end"
        );
        assert!(
            image.colours().contains(&[253, 231, 37]),
            "{name}: no light end"
        );
    }
    let overview = decode_png(&figures.join("matrices.png"));
    assert_eq!((overview.width, overview.height), (3 * 620, 2 * 600 + 70));
    let texts = read_svg_texts(&figures.join("matrices.svg"));
    for (name, _, _) in matrices {
        assert!(texts.iter().any(|t| t == name), "the overview lacks {name}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn plot_refuses_what_it_cannot_draw_with_one_line() {
    let dir = fresh_dir("plot-errors");
    let missing = dir.join("missing");
    assert_one_line_error(&["plot", &path_arg(&missing)], "missing");
    let file = dir.join("file.txt");
    std::fs::write(&file, "x").unwrap();
    assert_one_line_error(&["plot", &path_arg(&file)], "is not a directory");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_one_line_error(
        &["plot", &path_arg(&empty)],
        "is neither a run directory (summary.csv), a study directory",
    );
    let started = dir.join("started");
    std::fs::create_dir_all(&started).unwrap();
    std::fs::write(
        started.join("summary.csv"),
        "generation,population,best,mean,median,worst,best_so_far,sigma\n",
    )
    .unwrap();
    assert_one_line_error(
        &["plot", &path_arg(&started)],
        "no generation is complete yet",
    );
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("summary.csv"), "a,b\n1,2\n").unwrap();
    assert_one_line_error(&["plot", &path_arg(&foreign)], "not a run's summary");
    let lesion = dir.join("lesion");
    std::fs::create_dir_all(&lesion).unwrap();
    std::fs::write(lesion.join("summary.json"), "{}").unwrap();
    std::fs::write(lesion.join("input_mad.csv"), "a0,a1\nx,1\n").unwrap();
    assert_one_line_error(
        &["plot", &path_arg(&lesion)],
        "expected row_axis\\column_axis",
    );
    // Nothing was drawn for any of them.
    for bad in [&empty, &started, &foreign, &lesion] {
        assert!(
            !bad.join("figures").exists(),
            "{} got figures",
            bad.display()
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// A summary.csv of two populations over three generations, with `last` as the last row.
fn summary_dir(name: &str, last: &str) -> crate::support::TestDir {
    let dir = fresh_dir(name);
    let rows = [
        "0,0,99.0,99.5,99.5,100.0,99.0,1.0",
        "0,1,98.0,99.5,99.5,100.0,98.0,1.0",
        "1,0,97.0,99.5,99.5,100.0,97.0,1.0",
        "1,1,96.0,99.5,99.5,100.0,96.0,1.0",
        last,
    ];
    std::fs::write(
        dir.join("summary.csv"),
        format!(
            "generation,population,best,mean,median,worst,best_so_far,sigma\n{}\n",
            rows.join("\n")
        ),
    )
    .unwrap();
    dir
}

#[test]
fn plot_of_absurd_generations_or_fitness_ends_with_a_figure_or_one_line() {
    // Generation 2^64-1 overflowed, 10^12 asked for a 16 TB table: both are refused.
    for generation in ["18446744073709551615", "1000000000000"] {
        let dir = summary_dir("plot-generation", &format!("{generation},0,1,1,1,1,1,1"));
        assert_one_line_error(
            &["plot", &path_arg(&dir)],
            "is not a generation number (0 to 999999, limits::MAX_GENERATIONS)",
        );
    }
    // Fitness of ±1e308 spans an infinite range: drawn at the axis's edge, in finite time.
    let dir = summary_dir("plot-fitness", "2,0,1e308,1,1,1,-1e308,1");
    run_ok(&["plot", &path_arg(&dir)]);
    let png = decode_png(&dir.join("figures/fitness.png"));
    assert!(png.inked() > 0.01);
    // Many populations over many generations: refused by the table's limit, not allocated.
    // (2 + 19 populations over 10^6 generations are 2.1e7 cells.)
    let extra: Vec<String> = (2..21)
        .map(|p| format!("1,{p},1,1,1,1,1,1"))
        .chain(["999999,0,1,1,1,1,1,1".to_owned()])
        .collect();
    let dir = summary_dir("plot-cells", &extra.join("\n"));
    assert_one_line_error(&["plot", &path_arg(&dir)], "limits::MAX_HISTORY_CELLS");
}

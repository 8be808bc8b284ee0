//! Figures of run, study and lesion directories, as SVG and PNG (the `plot` feature).
//!
//! - [`data`]: which kind of directory it is and the data its figures are drawn from.
//! - [`fitness`]: fitness over generations: the runs' best so far, the populations' best
//!   so far as a median with a 25-75 % band and a min-max band.
//! - [`heatmap`]: a lesion study's matrices as labelled heatmaps with a colour scale.
//! - [`output`]: drawing a figure into an SVG and a PNG, with the embedded font.
//!
//! [`plot_directory`] draws whatever a directory holds:
//!
//! | directory | figures |
//! |---|---|
//! | run (`summary.csv`) | `fitness.svg`, `fitness.png` |
//! | study (`study.json`) | `fitness.svg`, `fitness.png`: every seed's run best so far, the bands over all seeds' populations |
//! | lesion study (`summary.json`, matrix CSVs) | `<matrix>.svg`, `<matrix>.png` per matrix, and `matrices.svg`, `matrices.png` with all of them |

use std::path::{Path, PathBuf};

pub mod data;
pub mod fitness;
pub mod heatmap;
pub mod output;

pub use data::{default_out_dir, detect, DirectoryKind};
pub use fitness::{FitnessFigure, FitnessLine};
pub use heatmap::{HeatmapFigure, HeatmapGrid};
pub use output::{render_png, render_svg, write_figure, Figure};

use spikewalk_engine::runs::history::{FitnessHistory, HistoryError};
use spikewalk_engine::study::StudyError;

/// The figure of a run's or a study's fitness: `fitness.svg` and `fitness.png`.
pub const FITNESS_STEM: &str = "fitness";
/// The figure with all of a lesion study's matrices: `matrices.svg` and `matrices.png`.
pub const MATRICES_STEM: &str = "matrices";

/// Why figures could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The directory holds neither a run, a study nor a lesion study.
    #[error(
        "{} is neither a run directory (summary.csv), a study directory (study.json) nor a \
         lesion study directory (summary.json with input_mad.csv and the other matrices)",
        dir.display()
    )]
    Unrecognised {
        /// The directory.
        dir: PathBuf,
    },
    /// A `--population-index` run whose tasks are not merged yet.
    #[error(
        "{} holds --population-index tasks but no summary.csv: run `spikewalk merge {}` first",
        dir.display(), dir.display()
    )]
    Unmerged {
        /// The run directory.
        dir: PathBuf,
    },
    /// The path is a file.
    #[error("{} is not a directory", path.display())]
    NotADirectory {
        /// The path.
        path: PathBuf,
    },
    /// A study none of whose seeds has a complete generation yet.
    #[error("{}: no seed of the study has a complete generation yet", dir.display())]
    NothingYet {
        /// The study directory.
        dir: PathBuf,
    },
    /// A run's `summary.csv` could not be read.
    #[error(transparent)]
    History(#[from] HistoryError),
    /// A study's `study.json` could not be read.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// A lesion study's file is not what `spikewalk lesion` writes.
    #[error("{}: {what}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// A file or directory could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The embedded font could not be loaded (a broken build).
    #[error("the embedded font (assets/fonts/DejaVuSans.ttf) cannot be loaded")]
    Font,
    /// Drawing failed.
    #[error("cannot draw the {figure} figure: {what}")]
    Draw {
        /// The figure's name.
        figure: String,
        /// What plotters said.
        what: String,
    },
}

/// What [`plot_directory`] drew.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotReport {
    /// The kind of directory.
    pub kind: DirectoryKind,
    /// The files written, SVG before PNG for each figure.
    pub files: Vec<PathBuf>,
}

/// Draws the figures of the run, study or lesion study in `dir` into `out` (created if
/// needed; [`default_out_dir`] is `DIR/figures`). Existing figures of the same names are
/// replaced.
pub fn plot_directory(dir: &Path, out: &Path) -> Result<PlotReport, PlotError> {
    let kind = detect(dir)?;
    let files = match kind {
        DirectoryKind::Run => plot_run(dir, out)?,
        DirectoryKind::Study => plot_study(dir, out)?,
        DirectoryKind::Lesion => plot_lesion(dir, out)?,
    };
    Ok(PlotReport { kind, files })
}

/// The fitness figure of the run in `dir`.
pub fn run_figure(dir: &Path) -> Result<FitnessFigure, PlotError> {
    let history = FitnessHistory::read(dir)?;
    Ok(FitnessFigure::of_run(
        &history,
        "Fitness over generations".into(),
        data::run_description(dir),
    ))
}

/// The fitness figure of the study in `dir`: its seeds with a complete generation.
pub fn study_figure(dir: &Path) -> Result<FitnessFigure, PlotError> {
    let (file, histories) = data::study_histories(dir)?;
    let (seeds, histories): (Vec<u64>, Vec<FitnessHistory>) = histories.into_iter().unzip();
    let config = serde_json::to_value(&file.config).expect("a Config always serialises");
    let seed_list = seeds
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(", ");
    let description = data::config_description(&config, &format!("seeds {seed_list}"));
    Ok(FitnessFigure::of_study(
        &seeds,
        &histories,
        format!("Fitness over generations, {} seeds", seeds.len()),
        description,
    ))
}

/// Writes the run's fitness figure.
pub fn plot_run(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    write_figure(&run_figure(dir)?, out, FITNESS_STEM)
}

/// Writes the study's fitness figure.
pub fn plot_study(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    write_figure(&study_figure(dir)?, out, FITNESS_STEM)
}

/// Writes one heatmap per matrix of the lesion study in `dir`, and one with all of them.
pub fn plot_lesion(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let (matrices, description) = data::lesion_matrices(dir)?;
    let mut files = Vec::new();
    for matrix in &matrices {
        let figure = HeatmapFigure {
            matrix: matrix.clone(),
            subtitle: description.clone(),
        };
        files.extend(write_figure(&figure, out, &matrix.name)?);
    }
    let grid = HeatmapGrid {
        title: "Lesion study: how each network changes when another is silenced".into(),
        subtitle: description,
        matrices,
    };
    files.extend(write_figure(&grid, out, MATRICES_STEM)?);
    Ok(files)
}

//! Studies over seeds: the same configuration evolved once per base seed, each seed an
//! ordinary run directory, and one table of the numbers the paper reports per seed.
//!
//! ```text
//! DIR/study.json      what the study is: format version, seeds, the configuration
//! DIR/seed-<S>/       the run of seed S (manifest, run_<i>.csv, summary.csv, best.json, checkpoint)
//! DIR/study.csv       one row per seed (see [`table`]), written once every seed is complete
//! ```
//!
//! - [`runner`]: [`Study`], which opens or continues a study and runs its seeds one after
//!   another; a seed left unfinished continues from its checkpoint, a finished one is
//!   skipped, so re-running the same study continues it.
//! - [`table`]: [`StudyTable`], the per-seed numbers, from the seeds' `summary.csv`.
//!
//! ```no_run
//! use std::sync::atomic::AtomicBool;
//! use spikewalk_engine::config::Config;
//! use spikewalk_engine::evolve::NoObserver;
//! use spikewalk_engine::study::{NoStudyObserver, Study, StudySettings};
//!
//! let mut config = Config::builtin("paper").unwrap();
//! config.optimizer.populations = 3;
//! config.optimizer.generations = 5;
//! let settings = StudySettings { config, seeds: vec![42, 43], dir: "runs/study".into(), threads: 2, program: Default::default() };
//! let study = Study::open(settings).unwrap();
//! study.run(&mut NoStudyObserver, &mut NoObserver, &AtomicBool::new(false)).unwrap();
//! print!("{}", study.table().unwrap().to_text());
//! ```

use std::path::PathBuf;

use crate::config::ConfigError;
use crate::evaluate::EvaluateError;
use crate::evolve::EvolveError;
use crate::runs::history::HistoryError;
use crate::runs::RunError;

pub mod runner;
pub mod table;

pub use runner::{
    read_histories, seed_dir, NoStudyObserver, SeedPlan, SeedStart, SeedState, Study, StudyFile,
    StudyObserver, StudyOutcome, StudySettings, STUDY_FILE, STUDY_FORMAT_VERSION, TABLE_FILE,
};
pub use table::{SeedRow, StudyTable, REACHED_FITNESS, STUCK_FITNESS};

/// Why a study could not start, go on or be tabulated.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A seed's run failed.
    #[error(transparent)]
    Evolve(#[from] EvolveError),
    /// A file of the study could not be written or read.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A seed's `summary.csv` could not be read.
    #[error(transparent)]
    History(#[from] HistoryError),
    /// The configuration is inconsistent.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The world, robot or controller cannot evaluate genomes.
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    /// A study setting that cannot work.
    #[error("{what}")]
    Invalid {
        /// What is wrong.
        what: String,
    },
    /// The study in the directory was made with other settings.
    #[error("cannot continue the study in {}: {what}", dir.display())]
    Mismatch {
        /// The study directory.
        dir: PathBuf,
        /// What differs, with both values.
        what: String,
    },
    /// The directory holds something other than a study.
    #[error(
        "{} is not empty and holds no study.json: choose another directory for a new study",
        dir.display()
    )]
    NotAStudy {
        /// The directory.
        dir: PathBuf,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A study file is not what this version writes.
    #[error("{}: {what}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        what: String,
    },
}

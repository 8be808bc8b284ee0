//! Why an evolution run could not start, go on, resume or merge.

use std::path::PathBuf;

use crate::config::ConfigError;
use crate::evaluate::EvaluateError;
use crate::genome::GenomeError;
use crate::optim::OptimError;

/// Errors of the evolution driver, its files and `merge`.
#[derive(Debug, thiserror::Error)]
pub enum EvolveError {
    /// The configuration is inconsistent.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The world, robot or controller cannot evaluate genomes.
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    /// A genome file or published-layout CSV is unusable.
    #[error(transparent)]
    Genome(#[from] GenomeError),
    /// A population's optimizer could not be built, driven or restored.
    #[error("population {population}: {source}")]
    Optimizer {
        /// The population.
        population: usize,
        /// What the optimizer said.
        source: OptimError,
    },
    /// A run setting that cannot work.
    #[error("{what}")]
    Invalid {
        /// What is wrong.
        what: String,
    },
    /// `--population-index` names no population of the run.
    #[error(
        "population index {index} is out of range: the run has {populations} populations \
         (indices 0..={})", populations.saturating_sub(1)
    )]
    PopulationIndex {
        /// The index asked for.
        index: usize,
        /// Populations in the run.
        populations: usize,
    },
    /// A new run would overwrite an existing one.
    #[error("{} already holds {what}; continue it with --resume or choose another --out", dir.display())]
    AlreadyARun {
        /// The run directory.
        dir: PathBuf,
        /// What was found there.
        what: String,
    },
    /// `--resume` of a directory without a checkpoint.
    #[error("cannot resume {}: no checkpoint at {}", dir.display(), checkpoint.display())]
    NoCheckpoint {
        /// The run directory.
        dir: PathBuf,
        /// Where the checkpoint was expected.
        checkpoint: PathBuf,
    },
    /// `--resume` with a configuration other than the checkpoint's.
    #[error(
        "cannot resume {}: the requested config differs from the checkpoint's in {differences}",
        dir.display()
    )]
    ConfigMismatch {
        /// The run directory.
        dir: PathBuf,
        /// The differing keys, with both values.
        differences: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A run file is not what this version writes.
    #[error("{}: {what}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        what: String,
    },
    /// Another process holds the run directory's lock.
    #[error("{}: {message}", dir.display())]
    Locked {
        /// The run directory.
        dir: PathBuf,
        /// What this process wanted and who holds the lock.
        message: String,
    },
    /// The evaluation thread pool could not be built.
    #[error("cannot start {threads} evaluation threads: {reason}")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// Why.
        reason: String,
    },
}

//! Why an evolution run could not start, go on or resume.

use crate::config::ConfigError;
use crate::evaluate::EvaluateError;
use crate::optim::OptimError;
use crate::runs::genome_file::GenomeError;
use crate::runs::RunError;

/// Errors of the evolution driver (its files' own are [`RunError`]s).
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
    /// The run directory's files: creating, reading, checking, writing or locking them.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The evaluation thread pool could not be built.
    #[error("cannot start {threads} evaluation threads: {reason}")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// Why.
        reason: String,
    },
}

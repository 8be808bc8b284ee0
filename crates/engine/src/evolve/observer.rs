//! What an evolution run tells the outside world while it runs: the [`EvolutionObserver`]
//! trait and the plain reports it receives. The driver never prints; the command line shows
//! these as a progress bar or log lines, and a recorder can log them (they carry every
//! population's statistics, the generation's best genome and the best so far).

use std::fmt;
use std::path::PathBuf;
use std::time::Duration;

use crate::config::{Config, OptimizerKind};
use crate::numeric::quantile_sorted;
use crate::optim::StopReason;
pub use crate::runs::records::{BestRecord, PruneRecord, RunStatus};
use crate::runs::Program;

/// Receives a run's progress. Every method has an empty default, so an observer implements
/// only what it shows. All calls come from the thread that called
/// [`Evolution::run`](super::Evolution::run), in this order: `on_start`, then per generation
/// any number of `on_evaluation`, one `on_generation` and its events, and finally `on_finish`.
pub trait EvolutionObserver {
    /// The run's properties, once before the first generation (also when resuming).
    fn on_start(&mut self, _start: &RunStart) {}
    /// One more evaluation of the generation in flight has finished.
    fn on_evaluation(&mut self, _progress: &EvaluationProgress) {}
    /// A generation is complete and on disk.
    fn on_generation(&mut self, _report: &GenerationReport) {}
    /// Something worth a log line happened (new best, resume, a population stopping, an
    /// interrupt).
    fn on_event(&mut self, _event: &RunEvent) {}
    /// The run ended (complete or interrupted); the same outcome `run` returns.
    fn on_finish(&mut self, _outcome: &RunOutcome) {}
}

/// An observer that ignores everything.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoObserver;

impl EvolutionObserver for NoObserver {}

/// The properties of a run, as it starts.
#[derive(Debug, Clone)]
pub struct RunStart {
    /// The resolved configuration (its `optimizer` section holds the seed, populations,
    /// generations and popsize).
    pub config: Config,
    /// The run directory.
    pub out_dir: PathBuf,
    /// How many populations the whole run has (N).
    pub population_count: usize,
    /// The populations this process runs: all of them, or one with `--population-index`.
    pub populations: Vec<usize>,
    /// Each of those populations' optimizer seed, derived from (base seed, index).
    pub population_seeds: Vec<u64>,
    /// Generations per population.
    pub generations: usize,
    /// The first generation this process runs: 0, or where a resumed run continues.
    pub first_generation: usize,
    /// Evaluations per population and generation (the popsize; 1 for the hill climber).
    pub evaluations_per_population: usize,
    /// Genes per genome.
    pub genome_len: usize,
    /// Threads evaluating candidates.
    pub threads: usize,
    /// The optimizer.
    pub optimizer: OptimizerKind,
    /// The program running it (version and git commit).
    pub program: Program,
}

impl RunStart {
    /// Evaluations in one generation over all populations this process runs (fewer once
    /// some have stopped).
    pub fn evaluations_per_generation(&self) -> usize {
        self.evaluations_per_population * self.populations.len()
    }
}

/// Progress within the generation in flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EvaluationProgress {
    /// The generation being evaluated (0-based).
    pub generation: usize,
    /// Evaluations of this generation finished so far.
    pub done: usize,
    /// Evaluations this generation needs.
    pub total: usize,
}

/// Statistics of one population's fitness values in one generation (minimised; a
/// diverged episode counts as +inf). Quantiles interpolate linearly between order
/// statistics, as NumPy's default does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitnessStats {
    /// The lowest fitness.
    pub best: f64,
    /// The mean.
    pub mean: f64,
    /// The 25th percentile.
    pub q25: f64,
    /// The median.
    pub median: f64,
    /// The 75th percentile.
    pub q75: f64,
    /// The highest fitness.
    pub worst: f64,
}

impl FitnessStats {
    /// The statistics of a non-empty set of fitness values.
    pub fn of(values: &[f64]) -> Self {
        assert!(!values.is_empty(), "statistics of no values");
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        Self {
            best: sorted[0],
            mean: values.iter().sum::<f64>() / values.len() as f64,
            q25: quantile_sorted(&sorted, 0.25),
            median: quantile_sorted(&sorted, 0.5),
            q75: quantile_sorted(&sorted, 0.75),
            worst: sorted[sorted.len() - 1],
        }
    }
}

/// One population in one generation.
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationReport {
    /// The population's index in the run.
    pub population: usize,
    /// This generation's fitness statistics.
    pub fitness: FitnessStats,
    /// The best fitness of this population so far, in the published convention: it starts
    /// at 100 (a robot that does not move), so it never exceeds 100.
    pub best_so_far: f64,
    /// The step size this generation was sampled with (`None` for the hill climber).
    pub sigma: Option<f64>,
    /// This generation's best genome in this population (the first in ask order on ties).
    pub best_genome: Vec<f64>,
    /// Set when the optimizer's own termination test fired after this generation: the
    /// population is finished and is not evaluated again.
    pub stopped: Option<StopReason>,
}

/// A complete generation over all populations this process runs.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerationReport {
    /// The generation (0-based).
    pub generation: usize,
    /// Generations per population in this run.
    pub generations: usize,
    /// Every population evaluated in this generation, by ascending index (a population
    /// whose optimizer stopped earlier is absent).
    pub populations: Vec<PopulationReport>,
    /// This generation's best genome over all its populations (the lowest index on ties).
    pub best: BestRecord,
    /// The best genome so far over all populations and generations.
    pub best_so_far: BestRecord,
    /// Whether `best_so_far` improved in this generation.
    pub new_best: bool,
    /// Evaluations in this generation.
    pub evaluations: usize,
    /// Evaluations by this process since it started (or resumed).
    pub session_evaluations: u64,
    /// Wall time of this generation.
    pub elapsed: Duration,
    /// Wall time of this process since it started (or resumed).
    pub session_elapsed: Duration,
    /// The prunings that followed this generation (docs/optimizer.md §8.3).
    pub pruned: Vec<PruneRecord>,
}

impl GenerationReport {
    /// The `q` quantile over the populations' best fitness of this generation (for a
    /// percentile band across populations).
    pub fn population_best_quantile(&self, q: f64) -> f64 {
        let mut bests: Vec<f64> = self.populations.iter().map(|p| p.fitness.best).collect();
        bests.sort_by(f64::total_cmp);
        quantile_sorted(&bests, q)
    }
}

/// How much a run event matters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventLevel {
    /// Normal progress.
    Info,
    /// Something the user should notice.
    Warn,
}

/// A notable moment of a run.
#[derive(Debug, Clone, PartialEq)]
pub enum RunEvent {
    /// The run continues from a checkpoint.
    Resumed {
        /// The first generation to run now.
        from_generation: usize,
    },
    /// A lower fitness than any before, over all populations.
    NewBest {
        /// The generation.
        generation: usize,
        /// The population.
        population: usize,
        /// The new best fitness.
        fitness: f64,
    },
    /// A population's optimizer met its termination criterion; it is no longer evaluated.
    PopulationStopped {
        /// The generation after which it stopped.
        generation: usize,
        /// The population.
        population: usize,
        /// Which criterion.
        reason: StopReason,
    },
    /// Pruning replaced an unfit population by a copy of a fit one (docs/optimizer.md §8.3).
    Pruned(PruneRecord),
    /// The run was cancelled; the generation in flight was dropped.
    Interrupted {
        /// Generations complete on disk.
        completed_generations: usize,
    },
}

impl RunEvent {
    /// How much the event matters.
    pub fn level(&self) -> EventLevel {
        match self {
            RunEvent::Interrupted { .. } => EventLevel::Warn,
            _ => EventLevel::Info,
        }
    }

    /// The generation the event belongs to.
    pub fn generation(&self) -> usize {
        match *self {
            RunEvent::Resumed { from_generation } => from_generation,
            RunEvent::NewBest { generation, .. } => generation,
            RunEvent::PopulationStopped { generation, .. } => generation,
            RunEvent::Pruned(PruneRecord { generation, .. }) => generation,
            RunEvent::Interrupted {
                completed_generations,
            } => completed_generations,
        }
    }
}

impl fmt::Display for RunEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunEvent::Resumed { from_generation } => {
                write!(
                    f,
                    "resumed from the checkpoint at generation {from_generation}"
                )
            }
            RunEvent::NewBest {
                generation,
                population,
                fitness,
            } => write!(
                f,
                "gen {generation} pop{population:02}: new best {fitness:.3}"
            ),
            RunEvent::PopulationStopped {
                generation,
                population,
                reason,
            } => write!(
                f,
                "gen {generation} pop{population:02}: optimizer stopped ({reason}); \
                 the population is finished"
            ),
            RunEvent::Pruned(PruneRecord {
                generation,
                population,
                best,
                donor,
                donor_best,
                ..
            }) => write!(
                f,
                "gen {generation} pop{population:02}: pruned (best {best:.3}), continues from \
                 a copy of pop{donor:02} (best {donor_best:.3})"
            ),
            RunEvent::Interrupted {
                completed_generations,
            } => write!(
                f,
                "interrupted: {completed_generations} complete generations on disk, \
                 the generation in flight was dropped"
            ),
        }
    }
}

/// The result of [`Evolution::run`](super::Evolution::run).
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// Complete or interrupted.
    pub status: RunStatus,
    /// Generations complete on disk.
    pub completed_generations: usize,
    /// Generations per population.
    pub generations: usize,
    /// The best genome so far, if any generation is complete.
    pub best: Option<BestRecord>,
    /// Evaluations by this process.
    pub session_evaluations: u64,
    /// Wall time of this process's run.
    pub session_elapsed: Duration,
    /// The run directory.
    pub out_dir: PathBuf,
    /// The population this process ran alone (`--population-index`), if so.
    pub population_index: Option<usize>,
}

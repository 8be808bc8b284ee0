//! One independent population of a run: its optimizer (any of the optimizers'
//! [`OptimizerState`]s, which checkpoints as it is), the bounds the driver clips to, its best
//! genome so far and its counters.

use std::path::Path;

use crate::config::{Config, OptimizerKind};
use crate::optim::{Bounds, Optimizer, OptimizerState, StopReason};
use crate::runs::checkpoint::PopulationState;
use crate::runs::writer::best_so_far;
use crate::runs::{BestRecord, RunError};

use super::error::EvolveError;

/// One independent population.
#[derive(Debug)]
pub(super) struct Population {
    pub index: usize,
    pub seed: u64,
    pub optimizer: OptimizerState,
    /// Bounds the driver enforces by clipping (the hill climber has none of its own; the
    /// CMA-ES variants resample within theirs).
    pub clip: Option<Bounds>,
    pub best: Option<BestRecord>,
    pub completed_generations: usize,
    pub evaluations: u64,
    pub stopped: Option<StopReason>,
}

impl Population {
    /// A new population `index` of a run of `config`, starting at `mean`.
    pub fn new(
        config: &Config,
        index: usize,
        seed: u64,
        mean: Vec<f64>,
        bounds: Option<Bounds>,
    ) -> Result<Self, EvolveError> {
        let optimizer = &config.optimizer;
        let clip = match optimizer.kind {
            OptimizerKind::Rmhc => bounds.clone(),
            _ => None,
        };
        let optimizer = OptimizerState::new(
            optimizer.kind,
            mean,
            optimizer.sigma,
            optimizer.popsize,
            bounds,
            seed,
        )
        .map_err(|source| EvolveError::Optimizer {
            population: index,
            source,
        })?;
        Ok(Population {
            index,
            seed,
            optimizer,
            clip,
            best: None,
            completed_generations: 0,
            evaluations: 0,
            stopped: None,
        })
    }

    /// The population a checkpoint (at `checkpoint`) saved, which must run `config`'s
    /// optimizer over genomes of `genome_len` genes.
    pub fn restore(
        state: PopulationState,
        config: &Config,
        genome_len: usize,
        clip: Option<Bounds>,
        checkpoint: &Path,
    ) -> Result<Self, EvolveError> {
        let population = state.population;
        state
            .optimizer
            .validate()
            .map_err(|source| EvolveError::Optimizer { population, source })?;
        if state.optimizer.kind() != Some(config.optimizer.kind)
            || state.optimizer.dim() != genome_len
        {
            return Err(RunError::corrupt(
                checkpoint,
                format!("population {population}'s optimizer does not match the config"),
            )
            .into());
        }
        Ok(Population {
            index: population,
            seed: state.seed,
            optimizer: state.optimizer,
            clip,
            best: state.best,
            completed_generations: state.completed_generations,
            evaluations: state.evaluations,
            stopped: state.stopped,
        })
    }

    /// What the checkpoint keeps of it.
    pub fn state(&self) -> PopulationState {
        PopulationState {
            population: self.index,
            seed: self.seed,
            completed_generations: self.completed_generations,
            evaluations: self.evaluations,
            stopped: self.stopped,
            best: self.best.clone(),
            optimizer: self.optimizer.clone(),
        }
    }

    /// The published best-so-far: the lowest fitness so far, starting at 100.
    pub fn best_so_far(&self) -> f64 {
        best_so_far(self.best.as_ref())
    }
}

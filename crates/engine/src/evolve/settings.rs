//! What an evolution run is asked to do: [`EvolutionSettings`], checked before any file is
//! touched.

use std::path::PathBuf;

use super::error::EvolveError;
use super::population::Population;
use crate::config::Config;
use crate::optim::Optimizer;
use crate::runs::{Program, RunLayout};

/// What to run and where.
#[derive(Debug, Clone, PartialEq)]
pub struct EvolutionSettings {
    /// The resolved configuration; its `optimizer` section says how many populations,
    /// generations and candidates, and the base seed.
    pub config: Config,
    /// The run directory.
    pub out_dir: PathBuf,
    /// Run only this population of the configured N (same seed as in the full run).
    pub population_index: Option<usize>,
    /// Threads evaluating candidates (at least 1). The results do not depend on it.
    pub threads: usize,
    /// The program writing the run, as the manifest names it.
    pub program: Program,
}

impl EvolutionSettings {
    /// Where the run's files go.
    pub fn layout(&self) -> RunLayout {
        RunLayout {
            dir: self.out_dir.clone(),
            task: self.population_index,
        }
    }

    /// The populations this process runs.
    pub(super) fn population_indices(&self) -> Vec<usize> {
        match self.population_index {
            Some(index) => vec![index],
            None => (0..self.config.optimizer.populations).collect(),
        }
    }

    /// No more threads than candidates in a generation: more could never run at once.
    pub(super) fn with_threads_capped(self, populations: &[Population]) -> Self {
        let candidates: usize = populations
            .iter()
            .map(|p| p.optimizer.population_size())
            .sum();
        Self {
            threads: self.threads.min(candidates.max(1)),
            ..self
        }
    }

    pub(super) fn check(&self) -> Result<(), EvolveError> {
        self.config.validate("config")?;
        let optimizer = &self.config.optimizer;
        if optimizer.generations == 0 {
            return Err(EvolveError::Invalid {
                what: "optimizer.generations (--generations) must be at least 1".into(),
            });
        }
        if self.out_dir.exists() && !self.out_dir.is_dir() {
            return Err(EvolveError::Invalid {
                what: format!(
                    "the run directory {} (--out) is a file, not a directory",
                    self.out_dir.display()
                ),
            });
        }
        if self.threads == 0 {
            return Err(EvolveError::Invalid {
                what: "the number of evaluation threads (--threads) must be at least 1".into(),
            });
        }
        if let Some(index) = self.population_index {
            if optimizer.pruning.is_some() {
                return Err(EvolveError::Invalid {
                    what: "--population-index cannot run a pruned run: pruning copies one \
                           population's optimizer into another after each generation, so the \
                           populations must run in one process (drop --prune or \
                           --population-index)"
                        .into(),
                });
            }
            if index >= optimizer.populations {
                return Err(EvolveError::PopulationIndex {
                    index,
                    populations: optimizer.populations,
                });
            }
        }
        Ok(())
    }
}

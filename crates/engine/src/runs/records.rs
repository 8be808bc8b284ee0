//! The records a run's files keep besides rows: the best genome so far, the prunings, and
//! how the run stands.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::runs::genome_file::GenomeFile;
use crate::stored_scene::StoredScene;

/// The best genome found so far, and where.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestRecord {
    /// Its fitness (minimised; may be +inf if every episode diverged).
    #[serde(with = "crate::optim::serde_f64::scalar")]
    pub fitness: f64,
    /// The genes.
    #[serde(with = "crate::optim::serde_f64::vec")]
    pub genome: Vec<f64>,
    /// The generation it was evaluated in (0-based).
    pub generation: usize,
    /// The population it came from.
    pub population: usize,
}

impl BestRecord {
    /// Whether `self` should replace `current` as the best: strictly lower fitness, so the
    /// earliest of equal values is kept.
    pub fn beats(&self, current: Option<&BestRecord>) -> bool {
        current.is_none_or(|current| self.fitness < current.fitness)
    }

    /// The genome file a run's `best.json` holds for this record: the genome with the run's
    /// config and its robot and world files, its fitness and where it was found.
    pub fn genome_file(&self, config: &Config, scene: &StoredScene) -> GenomeFile {
        GenomeFile {
            fitness: Some(self.fitness),
            generation: Some(self.generation),
            population: Some(self.population),
            seed: Some(config.optimizer.seed),
            scene: Some(scene.clone()),
            ..GenomeFile::new(config.clone(), self.genome.clone())
        }
    }
}

/// One pruning (docs/optimizer.md §8.3): after `generation`, population `population`
/// continued from a copy of population `donor`'s optimizer state under a generator seeded
/// with `seed`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PruneRecord {
    /// The generation after which it happened.
    pub generation: usize,
    /// The population replaced.
    pub population: usize,
    /// Its best so far, not below the threshold.
    #[serde(with = "crate::optim::serde_f64::scalar")]
    pub best: f64,
    /// The population copied.
    pub donor: usize,
    /// The donor's best so far.
    #[serde(with = "crate::optim::serde_f64::scalar")]
    pub donor_best: f64,
    /// The seed of the copy's new generator.
    pub seed: u64,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// Still running (or killed without a chance to say so).
    Running,
    /// Cancelled; resumable from the checkpoint.
    Interrupted,
    /// Every generation ran, or every population's optimizer stopped.
    Complete,
    /// Stopped by an error (in the manifest's `error`); resumable from the checkpoint once
    /// the cause is fixed.
    Failed,
}

impl fmt::Display for RunStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            RunStatus::Running => "running",
            RunStatus::Interrupted => "interrupted",
            RunStatus::Complete => "complete",
            RunStatus::Failed => "failed",
        })
    }
}

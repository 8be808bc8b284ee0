//! The checkpoint: after every complete generation, the full state of every population
//! (optimizer with its generator, best genome, counters), written atomically. It is the
//! commit point of a generation: a resumed run continues from it bit for bit, and rows the
//! CSV files hold beyond it are cut off.

use std::fs;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::atomic::write_atomic;
use super::error::RunError;
use super::manifest::{check_format_version, PopulationProgress};
use super::records::{BestRecord, PruneRecord};
use crate::config::Config;
use crate::optim::{OptimizerState, StopReason};
use crate::stored_scene::StoredScene;

/// One population's state after its last complete generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationState {
    /// The population's index in the run.
    pub population: usize,
    /// Its optimizer seed.
    pub seed: u64,
    /// Generations it has completed.
    pub completed_generations: usize,
    /// Evaluations it has made.
    pub evaluations: u64,
    /// Set once its optimizer's termination criterion has ended it.
    pub stopped: Option<StopReason>,
    /// Its best genome so far.
    pub best: Option<BestRecord>,
    /// The optimizer, generator included.
    pub optimizer: OptimizerState,
}

impl PopulationState {
    /// Where the population stands, as the manifest lists it.
    pub fn progress(&self) -> PopulationProgress {
        PopulationProgress {
            population: self.population,
            seed: self.seed,
            completed_generations: self.completed_generations,
            stopped: self.stopped,
        }
    }
}

/// Everything needed to continue a run (or one task of it) exactly where it stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// The run file format version.
    pub format_version: u32,
    /// The run's identity, as in its manifest.
    pub run_id: String,
    /// The resolved configuration the run was started with.
    pub config: Config,
    /// The world and robot files the run simulates, with their content: a resumed run
    /// uses these copies, whatever happened to the files since.
    pub scene: StoredScene,
    /// Generations complete over the populations here.
    pub completed_generations: usize,
    /// The populations this checkpoint covers, by ascending index.
    pub populations: Vec<PopulationState>,
    /// Every pruning so far, in order (docs/optimizer.md §8.3).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub prunings: Vec<PruneRecord>,
}

impl Checkpoint {
    /// Reads a checkpoint.
    pub fn read(path: &Path) -> Result<Self, RunError> {
        let text = fs::read_to_string(path).map_err(RunError::io(path))?;
        check_format_version(path, &text, "checkpoint")?;
        serde_json::from_str(&text)
            .map_err(|source| RunError::corrupt(path, format!("not a valid checkpoint: {source}")))
    }

    /// Writes the checkpoint atomically.
    pub fn write(&self, path: &Path) -> Result<(), RunError> {
        let text = serde_json::to_string(self).expect("a checkpoint always serialises");
        write_atomic(path, text.as_bytes())
    }
}

/// The keys in which `requested` differs from `stored`, as `key: stored → requested`
/// items separated by `; ` (empty when they are equal). `optimizer.generations` is left
/// out: a resumed run may be given more (or fewer) generations.
pub fn resume_differences(stored: &Config, requested: &Config) -> String {
    let mut stored = serde_json::to_value(stored).expect("a Config always serialises");
    let mut requested = serde_json::to_value(requested).expect("a Config always serialises");
    for value in [&mut stored, &mut requested] {
        if let Some(optimizer) = value.get_mut("optimizer").and_then(Value::as_object_mut) {
            optimizer.remove("generations");
        }
    }
    let mut differences = Vec::new();
    diff_values(&stored, &requested, "", &mut differences);
    differences.join("; ")
}

fn diff_values(stored: &Value, requested: &Value, path: &str, out: &mut Vec<String>) {
    match (stored, requested) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for key in keys {
                let child = if path.is_empty() {
                    key.clone()
                } else {
                    format!("{path}.{key}")
                };
                match (a.get(key), b.get(key)) {
                    (Some(x), Some(y)) => diff_values(x, y, &child, out),
                    (x, y) => out.push(format!("{child}: {} -> {}", show(x), show(y))),
                }
            }
        }
        _ if stored != requested => out.push(format!(
            "{path}: {stored} in the checkpoint, {requested} requested"
        )),
        _ => {}
    }
}

fn show(value: Option<&Value>) -> String {
    value.map_or_else(|| "absent".into(), Value::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resume_differences_name_the_key_and_both_values_but_allow_more_generations() {
        let stored = Config::builtin("paper").unwrap();
        let mut requested = stored.clone();
        requested.optimizer.generations = 500;
        assert_eq!(resume_differences(&stored, &requested), "");
        requested.optimizer.sigma = 2.0;
        requested.steps = 200;
        assert_eq!(
            resume_differences(&stored, &requested),
            "optimizer.sigma: 1.0 in the checkpoint, 2.0 requested; \
             steps: 1000 in the checkpoint, 200 requested"
        );
    }
}

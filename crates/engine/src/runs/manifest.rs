//! `manifest.json`: what a run is and how far it got, and the program that wrote it.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::atomic::write_atomic;
use super::error::RunError;
use super::layout::RUN_FORMAT_VERSION;
use super::records::{PruneRecord, RunStatus};
use crate::config::Config;
use crate::limits::{MAX_GENERATIONS, MAX_GENOME_LEN, MAX_POPULATIONS};
use crate::optim::StopReason;
use crate::stored_scene::StoredScene;

/// The program that writes a run: its version and, if known, the git commit it was built
/// from. The binary that writes the run says (the command line, the Python package), so
/// that the engine need not be rebuilt on every commit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Program {
    /// Its version.
    pub version: String,
    /// The git commit it was built from, if known.
    pub git_revision: Option<String>,
}

impl Default for Program {
    /// The engine itself, its commit unknown (a library user's own program).
    fn default() -> Self {
        Program {
            version: crate::VERSION.to_owned(),
            git_revision: None,
        }
    }
}

/// One process's work on a run directory.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Session {
    /// When it started (UTC, RFC 3339).
    pub started: String,
    /// When it ended, if it did.
    pub finished: Option<String>,
    /// Threads that evaluated candidates.
    pub threads: usize,
    /// The populations it ran.
    pub populations: Vec<usize>,
    /// The generation it started at (0, or where it resumed).
    pub first_generation: usize,
    /// Generations complete when it last wrote the manifest.
    pub completed_generations: usize,
    /// How it ended (`running` while it runs, or if it was killed).
    pub status: RunStatus,
}

/// Where one population stands.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PopulationProgress {
    /// The population.
    pub population: usize,
    /// Its optimizer seed, derived from (base seed, index).
    pub seed: u64,
    /// Generations it has completed.
    pub completed_generations: usize,
    /// Set when its optimizer's termination criterion ended it early.
    pub stopped: Option<StopReason>,
}

/// `manifest.json`: what a run is and how far it got. Everything but `sessions` is
/// determined by the configuration and the results, so two runs of the same configuration
/// have equal manifests apart from their sessions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`RUN_FORMAT_VERSION`].
    pub format_version: u32,
    /// spikewalk's version.
    pub spikewalk_version: String,
    /// The git commit of the build, if known.
    pub git_revision: Option<String>,
    /// The base seed (also in the config).
    pub seed: u64,
    /// Populations in the whole run (N).
    pub population_count: usize,
    /// Generations per population.
    pub generations: usize,
    /// Evaluations per population and generation.
    pub evaluations_per_population: usize,
    /// Genes per genome.
    pub genome_len: usize,
    /// The run's identity (see `identity`): equal in the manifest and the checkpoint of
    /// one run, and in every task of one job array.
    pub run_id: String,
    /// The world and robot files the run simulates, with their content.
    pub scene: StoredScene,
    /// `complete` once every generation ran (or every optimizer stopped).
    pub status: RunStatus,
    /// Why the run stopped, when its status is `failed`.
    pub error: Option<RunFailure>,
    /// Generations complete: of a run of all populations, the generations it has done (a
    /// population whose optimizer stopped early has done fewer); of a merged run, those of
    /// its least advanced population.
    pub completed_generations: usize,
    /// The populations this manifest covers (all of them, or one task's).
    pub populations: Vec<PopulationProgress>,
    /// The resolved configuration.
    pub config: Config,
    /// Every process that worked on the run, oldest first.
    pub sessions: Vec<Session>,
    /// Every pruning so far, in order (docs/optimizer.md §8.3); absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub prunings: Vec<PruneRecord>,
}

/// The error that stopped a failed run, and when.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFailure {
    /// The error, as the command printed it.
    pub message: String,
    /// When it happened (UTC, RFC 3339).
    pub time: String,
}

impl Manifest {
    /// Reads a manifest.
    pub fn read(path: &Path) -> Result<Self, RunError> {
        let text = std::fs::read_to_string(path).map_err(RunError::io(path))?;
        check_format_version(path, &text, "manifest")?;
        let manifest: Manifest = serde_json::from_str(&text)
            .map_err(|source| RunError::corrupt(path, format!("not a valid manifest: {source}")))?;
        manifest.check(path)?;
        Ok(manifest)
    }

    /// Refuses counts no run can have (a damaged or hand-edited file), before anything loops
    /// over them.
    fn check(&self, path: &Path) -> Result<(), RunError> {
        let bad = |what: String| Err(RunError::corrupt(path, what));
        if self.population_count == 0 || self.population_count > MAX_POPULATIONS {
            return bad(format!(
                "population_count {} is not between 1 and {MAX_POPULATIONS} \
                 (limits::MAX_POPULATIONS)",
                self.population_count
            ));
        }
        if let Some(p) = self
            .populations
            .iter()
            .find(|p| p.population >= self.population_count)
        {
            return bad(format!(
                "lists population {} of a run of {} populations",
                p.population, self.population_count
            ));
        }
        if self.generations > MAX_GENERATIONS || self.completed_generations > self.generations {
            return bad(format!(
                "{} of {} generations complete is not a run's progress (at most {} \
                 generations, limits::MAX_GENERATIONS)",
                self.completed_generations, self.generations, MAX_GENERATIONS
            ));
        }
        if self.genome_len == 0 || self.genome_len > MAX_GENOME_LEN {
            return bad(format!(
                "genome_len {} is not between 1 and {MAX_GENOME_LEN} (limits::MAX_GENOME_LEN)",
                self.genome_len
            ));
        }
        Ok(())
    }

    /// Writes the manifest atomically.
    pub fn write(&self, path: &Path) -> Result<(), RunError> {
        let text = serde_json::to_string_pretty(self).expect("a manifest always serialises");
        write_atomic(path, format!("{text}\n").as_bytes())
    }
}

/// Refuses a manifest or checkpoint of another format version with a message that says
/// why, before its fields are read (so an old file is never misread as a damaged one).
pub(crate) fn check_format_version(path: &Path, text: &str, what: &str) -> Result<(), RunError> {
    #[derive(Deserialize)]
    struct Versioned {
        format_version: u32,
    }
    let version = serde_json::from_str::<Versioned>(text).map(|v| v.format_version);
    match version {
        Ok(RUN_FORMAT_VERSION) | Err(_) => Ok(()),
        Ok(1) => Err(RunError::Corrupt {
            path: path.to_path_buf(),
            what: format!(
                "this {what} is of run format 1, written by spikewalk 0.1 before runs had an \
                 identity and kept their robot and world files; this version (run format \
                 {RUN_FORMAT_VERSION}) cannot continue or merge it: finish it with the \
                 spikewalk that started it, or start the run again"
            ),
        }),
        Ok(found) => Err(RunError::Corrupt {
            path: path.to_path_buf(),
            what: format!(
                "{what} format version {found} is not supported (this spikewalk reads \
                 version {RUN_FORMAT_VERSION})"
            ),
        }),
    }
}

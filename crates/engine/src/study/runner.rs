//! Opening, continuing and running a study: one evolution run per seed, one after another,
//! each in its own run directory `DIR/seed-<S>/`, made and resumed with the
//! [`Evolution`] API exactly as `spikewalk evolve` makes and resumes runs.
//!
//! `DIR/study.json` pins what the study is: its seeds and the configuration every seed
//! runs (with `optimizer.seed` replaced by the seed). Opening the directory again with
//! other seeds or another configuration is an error that names the difference; only
//! `optimizer.generations` may change, as for a resumed run, and then every seed is
//! continued to the new length.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use serde::{Deserialize, Serialize};

use super::table::StudyTable;
use super::StudyError;
use crate::config::Config;
use crate::evaluate::Evaluator;
use crate::evolve::{Evolution, EvolutionObserver, EvolutionSettings, RunOutcome, RunStatus};
use crate::limits::MAX_SEEDS;
use crate::runs::checkpoint::resume_differences;
use crate::runs::history::FitnessHistory;
use crate::runs::layout::{RunLayout, CHECKPOINT_FILE, MANIFEST_FILE};
use crate::runs::lock::{LockScope, RunLock, LOCK_FILE};
use crate::runs::writer::read_checkpoint;
use crate::runs::{write_atomic, Program};

/// The study file's name.
pub const STUDY_FILE: &str = "study.json";
/// The table's file name.
pub const TABLE_FILE: &str = "study.csv";
/// Version written into `study.json`; other versions are refused.
pub const STUDY_FORMAT_VERSION: u32 = 1;

/// The run directory of seed `seed` in the study directory `dir`: `DIR/seed-<S>`.
pub fn seed_dir(dir: &Path, seed: u64) -> PathBuf {
    dir.join(format!("seed-{seed}"))
}

/// What to run and where.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySettings {
    /// The configuration of every seed's run; its `optimizer.seed` is replaced by each seed.
    pub config: Config,
    /// The base seeds, one run each, in this order.
    pub seeds: Vec<u64>,
    /// The study directory.
    pub dir: PathBuf,
    /// Threads evaluating candidates (at least 1). The results do not depend on it.
    pub threads: usize,
    /// The program running the study, as its runs' manifests and `study.json` name it.
    pub program: Program,
}

/// `study.json`: what a study is. It holds nothing that changes while the study runs, so
/// an interrupted and continued study ends with the same file as an uninterrupted one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// [`STUDY_FORMAT_VERSION`].
    pub format_version: u32,
    /// The spikewalk version that started the study.
    pub spikewalk_version: String,
    /// The base seeds, in run order.
    pub seeds: Vec<u64>,
    /// The configuration of every seed's run, with `optimizer.seed` set to the first seed
    /// (each run replaces it by its own).
    pub config: Config,
}

impl StudyFile {
    /// Reads `DIR/study.json`.
    pub fn read(dir: &Path) -> Result<Self, StudyError> {
        let path = dir.join(STUDY_FILE);
        let text = std::fs::read_to_string(&path).map_err(|source| StudyError::Io {
            path: path.clone(),
            source,
        })?;
        let file: StudyFile = serde_json::from_str(&text).map_err(|error| StudyError::Corrupt {
            path: path.clone(),
            what: format!("not a valid study file: {error}"),
        })?;
        if file.format_version != STUDY_FORMAT_VERSION {
            return Err(StudyError::Corrupt {
                path,
                what: format!(
                    "study format version {} is not supported (expected {STUDY_FORMAT_VERSION})",
                    file.format_version
                ),
            });
        }
        Ok(file)
    }

    /// Writes `DIR/study.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), StudyError> {
        let text = serde_json::to_string_pretty(self).expect("a study file always serialises");
        Ok(write_atomic(
            &dir.join(STUDY_FILE),
            format!("{text}\n").as_bytes(),
        )?)
    }

    /// The configuration of seed `seed`'s run.
    pub fn config_of(&self, seed: u64) -> Config {
        let mut config = self.config.clone();
        config.optimizer.seed = seed;
        config
    }
}

/// Where one seed's run stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeedState {
    /// Not started: its run directory holds no checkpoint.
    New,
    /// Started and not finished: it continues from its checkpoint.
    Unfinished {
        /// Generations complete.
        completed_generations: usize,
    },
    /// Complete at the study's number of generations: it is skipped.
    Finished,
}

/// One seed of a study and where its run stands.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeedPlan {
    /// The base seed.
    pub seed: u64,
    /// Its run directory.
    pub dir: PathBuf,
    /// Where it stands.
    pub state: SeedState,
}

/// What [`StudyObserver::on_seed`] receives before each seed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeedStart {
    /// The seed's place in the study, from 0.
    pub index: usize,
    /// Seeds in the study.
    pub count: usize,
    /// The seed and where its run stands (a finished one is skipped).
    pub plan: SeedPlan,
}

/// Receives a study's progress between its seeds' runs (each run reports to its own
/// [`EvolutionObserver`]). Both methods have empty defaults.
pub trait StudyObserver {
    /// A seed is about to run, continue or be skipped.
    fn on_seed(&mut self, _start: &SeedStart) {}
    /// A seed's run ended (complete or interrupted).
    fn on_seed_finished(&mut self, _start: &SeedStart, _outcome: &RunOutcome) {}
}

/// A study observer that ignores everything.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoStudyObserver;

impl StudyObserver for NoStudyObserver {}

/// How a call of [`Study::run`] ended.
#[derive(Debug, Clone)]
pub enum StudyOutcome {
    /// Every seed's run is complete and `study.csv` is written.
    Complete {
        /// The table written.
        table: StudyTable,
    },
    /// Stopped by the cancel flag; running the study again continues it.
    Interrupted {
        /// The seed whose run was stopped (or would have started next).
        seed: u64,
        /// Seeds complete before it.
        seeds_complete: usize,
        /// The stopped run's outcome, if it had started.
        run: Option<RunOutcome>,
    },
}

/// A study opened in its directory, ready to run its seeds.
#[derive(Debug)]
pub struct Study {
    file: StudyFile,
    dir: PathBuf,
    threads: usize,
    program: Program,
    /// Held for the life of the study: no other process writes it meanwhile.
    _lock: RunLock,
}

impl Study {
    /// Opens the study in `settings.dir`: a new one (the directory missing or empty) gets
    /// its `study.json`; an existing one must have the same seeds and configuration
    /// (except `optimizer.generations`, which may change and is then stored).
    pub fn open(settings: StudySettings) -> Result<Self, StudyError> {
        check(&settings)?;
        let dir = settings.dir.clone();
        let mut requested = StudyFile {
            format_version: STUDY_FORMAT_VERSION,
            spikewalk_version: settings.program.version.clone(),
            seeds: settings.seeds.clone(),
            config: settings.config.clone(),
        };
        requested.config.optimizer.seed = settings.seeds[0];
        let occupied = match std::fs::read_dir(&dir) {
            // The study's own lock file does not make the directory anyone else's.
            Ok(entries) => entries
                .flatten()
                .any(|entry| entry.file_name() != std::ffi::OsStr::new(LOCK_FILE)),
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => false,
            Err(source) => return Err(StudyError::Io { path: dir, source }),
        };
        if occupied && !dir.join(STUDY_FILE).exists() {
            // Refused before anything, even a lock file, is written into someone else's directory.
            return Err(StudyError::NotAStudy { dir });
        }
        if !occupied {
            // A configuration that cannot evaluate genomes fails here, before anything is
            // created.
            Evaluator::new(&requested.config)?;
        }
        std::fs::create_dir_all(&dir).map_err(|source| StudyError::Io {
            path: dir.clone(),
            source,
        })?;
        // One process writes a study at a time: a second one started on the same
        // directory is refused, naming the first; everything below is decided under it.
        let lock = RunLock::acquire(&dir, LockScope::Study)?;
        if dir.join(STUDY_FILE).exists() {
            let mut stored = StudyFile::read(&dir)?;
            if stored.seeds != requested.seeds {
                return Err(StudyError::Mismatch {
                    dir,
                    what: format!(
                        "its seeds are {}, not {}",
                        list(&stored.seeds),
                        list(&requested.seeds)
                    ),
                });
            }
            let differences = resume_differences(&stored.config, &requested.config)
                .replace("in the checkpoint", "in the study");
            if !differences.is_empty() {
                return Err(StudyError::Mismatch {
                    dir,
                    what: format!("the configuration differs in {differences}"),
                });
            }
            let generations = requested.config.optimizer.generations;
            if stored.config.optimizer.generations != generations {
                // Refused before study.json changes: a study is extended, not shortened.
                for &seed in &stored.seeds {
                    let run = RunLayout {
                        dir: seed_dir(&dir, seed),
                        task: None,
                    };
                    if !run.checkpoint().exists() {
                        continue;
                    }
                    let done = read_checkpoint(&run)?.completed_generations;
                    if done > generations {
                        return Err(StudyError::Mismatch {
                            dir,
                            what: format!(
                                "seed {seed} has {done} generations complete, more than the \
                                 {generations} asked for; a study can be extended, not shortened"
                            ),
                        });
                    }
                }
                stored.config.optimizer.generations = generations;
                stored.write(&dir)?;
            }
            return Ok(Self {
                file: stored,
                dir,
                threads: settings.threads,
                program: settings.program,
                _lock: lock,
            });
        }
        requested.write(&dir)?;
        Ok(Self {
            file: requested,
            dir,
            threads: settings.threads,
            program: settings.program,
            _lock: lock,
        })
    }

    /// The study's `study.json`.
    pub fn file(&self) -> &StudyFile {
        &self.file
    }

    /// The study directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Every seed and where its run stands, in run order.
    pub fn plan(&self) -> Result<Vec<SeedPlan>, StudyError> {
        let generations = self.file.config.optimizer.generations;
        self.file
            .seeds
            .iter()
            .map(|&seed| {
                let dir = seed_dir(&self.dir, seed);
                let state = seed_state(&dir, generations)?;
                Ok(SeedPlan { seed, dir, state })
            })
            .collect()
    }

    /// Runs the seeds in order: a new one from scratch, an unfinished one from its
    /// checkpoint; a finished one is skipped. When all are complete, writes `study.csv`.
    /// Setting `cancel` stops the seed in flight as it stops `spikewalk evolve` (its last
    /// complete generation stays on disk); running the study again continues it and ends
    /// with the files an uninterrupted study writes.
    pub fn run(
        &self,
        observer: &mut dyn StudyObserver,
        evolution_observer: &mut dyn EvolutionObserver,
        cancel: &AtomicBool,
    ) -> Result<StudyOutcome, StudyError> {
        let plans = self.plan()?;
        let count = plans.len();
        for (index, plan) in plans.into_iter().enumerate() {
            let start = SeedStart { index, count, plan };
            observer.on_seed(&start);
            let plan = &start.plan;
            if plan.state == SeedState::Finished {
                continue;
            }
            if cancel.load(Ordering::SeqCst) {
                return Ok(StudyOutcome::Interrupted {
                    seed: plan.seed,
                    seeds_complete: index,
                    run: None,
                });
            }
            let settings = EvolutionSettings {
                config: self.file.config_of(plan.seed),
                out_dir: plan.dir.clone(),
                population_index: None,
                threads: self.threads,
                program: self.program.clone(),
            };
            let evolution = match plan.state {
                SeedState::New => Evolution::create(settings)?,
                _ => Evolution::resume(settings)?,
            };
            let outcome = evolution.run(evolution_observer, cancel)?;
            observer.on_seed_finished(&start, &outcome);
            if outcome.status != RunStatus::Complete {
                return Ok(StudyOutcome::Interrupted {
                    seed: plan.seed,
                    seeds_complete: index,
                    run: Some(outcome),
                });
            }
        }
        let table = self.table()?;
        table.write_csv(&self.dir.join(TABLE_FILE))?;
        Ok(StudyOutcome::Complete { table })
    }

    /// Every seed's fitness history, in run order (each needs at least one complete
    /// generation).
    pub fn histories(&self) -> Result<Vec<FitnessHistory>, StudyError> {
        read_histories(&self.dir, &self.file.seeds)
    }

    /// The table of the seeds' runs as they are on disk.
    pub fn table(&self) -> Result<StudyTable, StudyError> {
        Ok(StudyTable::of(&self.file.seeds, &self.histories()?))
    }
}

/// The fitness histories of `seeds`' runs in the study directory `dir`.
pub fn read_histories(dir: &Path, seeds: &[u64]) -> Result<Vec<FitnessHistory>, StudyError> {
    seeds
        .iter()
        .map(|&seed| Ok(FitnessHistory::read(&seed_dir(dir, seed))?))
        .collect()
}

fn check(settings: &StudySettings) -> Result<(), StudyError> {
    let invalid = |what: String| Err(StudyError::Invalid { what });
    if settings.seeds.is_empty() {
        return invalid("a study needs at least one seed (--seeds)".into());
    }
    if settings.seeds.len() > MAX_SEEDS {
        return invalid(format!(
            "{} seeds are more than the limit of {MAX_SEEDS} (limits::MAX_SEEDS)",
            settings.seeds.len()
        ));
    }
    let mut sorted = settings.seeds.clone();
    sorted.sort_unstable();
    if let Some(pair) = sorted.windows(2).find(|pair| pair[0] == pair[1]) {
        return invalid(format!("seed {} is listed twice (--seeds)", pair[0]));
    }
    if settings.threads == 0 {
        return invalid("the number of evaluation threads (--threads) must be at least 1".into());
    }
    if settings.config.optimizer.generations == 0 {
        return invalid("optimizer.generations (--generations) must be at least 1".into());
    }
    settings.config.validate("study")?;
    Ok(())
}

/// Where the run in `dir` stands against a study of `generations` generations, from its
/// checkpoint and manifest. Only the manifest's `status` and `generations` are read, so
/// that manifests with more fields (a newer run format) are understood too.
fn seed_state(dir: &Path, generations: usize) -> Result<SeedState, StudyError> {
    if !dir.join(CHECKPOINT_FILE).exists() {
        return Ok(SeedState::New);
    }
    let path = dir.join(MANIFEST_FILE);
    let text = std::fs::read_to_string(&path).map_err(|source| StudyError::Io {
        path: path.clone(),
        source,
    })?;
    let manifest: serde_json::Value =
        serde_json::from_str(&text).map_err(|error| StudyError::Corrupt {
            path: path.clone(),
            what: format!("not a valid manifest: {error}"),
        })?;
    let field = |name: &str| {
        manifest[name].as_u64().ok_or_else(|| StudyError::Corrupt {
            path: path.clone(),
            what: format!("the manifest has no {name}"),
        })
    };
    let complete = manifest["status"] == "complete";
    let stored_generations = field("generations")? as usize;
    let completed_generations = field("completed_generations")? as usize;
    if complete && stored_generations == generations {
        Ok(SeedState::Finished)
    } else {
        Ok(SeedState::Unfinished {
            completed_generations,
        })
    }
}

fn list(seeds: &[u64]) -> String {
    seeds
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(",")
}

//! The run driver (docs/optimizer.md §8): independent populations, each with its own
//! optimizer seeded from (base seed, population index), advanced in lockstep one
//! generation at a time. All candidates of all populations of a generation are evaluated
//! in parallel on a local thread pool and told back in ask order, so the results do not
//! depend on the number of threads or on scheduling.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime};

use rayon::prelude::*;

use super::checkpoint::{resume_differences, Checkpoint, PopulationState};
use super::error::EvolveError;
use super::identity::{run_identity, short};
use super::lock::RunLock;
use super::observer::{
    BestRecord, EvaluationProgress, EvolutionObserver, FitnessStats, GenerationReport,
    PopulationReport, PruneRecord, RunEvent, RunOutcome, RunStart, RunStatus,
};
use super::outputs::{
    check_committed_rows, format_float, io_error, run_csv_header, run_csv_row, summary_row,
    truncate_csv, utc_timestamp, write_atomic, CsvAppender, Manifest, OutputLayout,
    PopulationProgress, Program, RowKey, RunFailure, Session, BEST_SO_FAR_START,
    RUN_FORMAT_VERSION, SUMMARY_HEADER,
};
use crate::config::{Config, OptimizerKind};
use crate::evaluate::{lockstep_chunks, EvaluateError, Evaluator, Job};
use crate::genome::GenomeFile;
use crate::optim::{
    Bounds, Cma, CmaOptions, Initializer, OptimError, Optimizer, OptimizerState, Rmhc, RmhcOptions,
    RngMode, SepCma, StopReason,
};
use crate::stored_scene::StoredScene;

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
    pub fn layout(&self) -> OutputLayout {
        OutputLayout {
            dir: self.out_dir.clone(),
            task: self.population_index,
        }
    }

    /// The populations this process runs.
    fn population_indices(&self) -> Vec<usize> {
        match self.population_index {
            Some(index) => vec![index],
            None => (0..self.config.optimizer.populations).collect(),
        }
    }

    /// No more threads than candidates in a generation: more could never run at once.
    fn with_threads_capped(self, populations: &[Population]) -> Self {
        let candidates: usize = populations
            .iter()
            .map(|p| p.optimizer.get().population_size())
            .sum();
        Self {
            threads: self.threads.min(candidates.max(1)),
            ..self
        }
    }

    fn check(&self) -> Result<(), EvolveError> {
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

/// The optimizer seed of population `index` in a run with base seed `base_seed`.
pub fn population_seed(base_seed: u64, index: usize) -> u64 {
    RngMode::default().derive_seed(base_seed, index as u64)
}

/// Tells pruning's streams from the populations' own (docs/optimizer.md §8.8).
const PRUNING_STREAM: u64 = 0x5052_554E_4544_0000;

/// The seed of the generator population `index` continues with when it is pruned after
/// generation `generation` of a run with base seed `base_seed`: derived from those three
/// alone, so a pruned run is as reproducible as any other.
pub fn pruning_seed(base_seed: u64, index: usize, generation: usize) -> u64 {
    let mode = RngMode::default();
    let population = mode.derive_seed(base_seed ^ PRUNING_STREAM, index as u64);
    mode.derive_seed(population, generation as u64)
}

/// The concrete optimizer of a population (the driver needs σ, which the trait lacks).
#[derive(Debug, Clone)]
enum PopulationOptimizer {
    Cma(Cma),
    SepCma(SepCma),
    Rmhc(Rmhc),
}

impl PopulationOptimizer {
    fn new(
        config: &Config,
        mean: Vec<f64>,
        bounds: Option<Bounds>,
        seed: u64,
    ) -> Result<Self, OptimError> {
        let optimizer = &config.optimizer;
        let options = CmaOptions {
            bounds,
            population_size: Some(optimizer.popsize),
            ..CmaOptions::default()
        };
        match optimizer.kind {
            OptimizerKind::Cma => Cma::new(&mean, optimizer.sigma, seed, options).map(Self::Cma),
            OptimizerKind::SepCma => {
                SepCma::new(&mean, optimizer.sigma, seed, options).map(Self::SepCma)
            }
            // The choice of docs/optimizer.md §7 for SNN genomes: the climber starts from
            // N(m0, sigma0² I) and resamples mutated genes from the same distribution.
            OptimizerKind::Rmhc => Rmhc::new(
                Initializer::Gaussian {
                    mean,
                    sigma: optimizer.sigma,
                },
                RmhcOptions::default(),
                seed,
            )
            .map(Self::Rmhc),
        }
    }

    fn from_state(state: OptimizerState) -> Result<Self, OptimError> {
        Ok(match state {
            OptimizerState::Cma(o) => {
                o.validate()?;
                Self::Cma(o)
            }
            OptimizerState::SepCma(o) => {
                o.validate()?;
                Self::SepCma(o)
            }
            OptimizerState::Rmhc(o) => {
                o.validate()?;
                Self::Rmhc(o)
            }
            OptimizerState::Ipop(_) => {
                return Err(OptimError::InvalidState {
                    what: "an IPOP state, which evolve does not run".into(),
                })
            }
        })
    }

    fn kind(&self) -> OptimizerKind {
        match self {
            Self::Cma(_) => OptimizerKind::Cma,
            Self::SepCma(_) => OptimizerKind::SepCma,
            Self::Rmhc(_) => OptimizerKind::Rmhc,
        }
    }

    fn get(&self) -> &dyn Optimizer {
        match self {
            Self::Cma(o) => o,
            Self::SepCma(o) => o,
            Self::Rmhc(o) => o,
        }
    }

    fn get_mut(&mut self) -> &mut dyn Optimizer {
        match self {
            Self::Cma(o) => o,
            Self::SepCma(o) => o,
            Self::Rmhc(o) => o,
        }
    }

    /// A copy of this optimizer continuing under a generator seeded with `seed`.
    fn copy_reseeded(&self, seed: u64) -> Result<Self, OptimError> {
        let mut copy = self.clone();
        match &mut copy {
            Self::Cma(o) => o.reseed(seed)?,
            Self::SepCma(o) => o.reseed(seed)?,
            Self::Rmhc(o) => o.reseed(seed)?,
        }
        Ok(copy)
    }

    fn sigma(&self) -> Option<f64> {
        match self {
            Self::Cma(o) => Some(o.sigma()),
            Self::SepCma(o) => Some(o.sigma()),
            Self::Rmhc(_) => None,
        }
    }
}

fn bounds_of(config: &Config, actuators: usize) -> Result<Option<Bounds>, EvolveError> {
    config
        .gene_bounds(actuators)?
        .map(|rows| Bounds::from_rows(&rows))
        .transpose()
        .map_err(|error| EvolveError::Invalid {
            what: format!("the configured gene bounds are unusable: {error}"),
        })
}

/// One independent population.
#[derive(Debug)]
struct Population {
    index: usize,
    seed: u64,
    optimizer: PopulationOptimizer,
    /// Bounds the driver enforces by clipping (the hill climber has none of its own; the
    /// CMA-ES variants resample within theirs).
    clip: Option<Bounds>,
    best: Option<BestRecord>,
    completed_generations: usize,
    evaluations: u64,
    stopped: Option<StopReason>,
}

impl Population {
    fn state(&self) -> PopulationState {
        PopulationState {
            population: self.index,
            seed: self.seed,
            completed_generations: self.completed_generations,
            evaluations: self.evaluations,
            stopped: self.stopped,
            best: self.best.clone(),
            optimizer: self.optimizer.get().state(),
        }
    }

    fn progress(&self) -> PopulationProgress {
        PopulationProgress {
            population: self.index,
            seed: self.seed,
            completed_generations: self.completed_generations,
            stopped: self.stopped,
        }
    }

    /// The published best-so-far: the lowest fitness so far, starting at 100.
    fn best_so_far(&self) -> f64 {
        self.best.as_ref().map_or(BEST_SO_FAR_START, |best| {
            best.fitness.min(BEST_SO_FAR_START)
        })
    }
}

/// A run in progress: its populations, files and evaluation threads. Build it with
/// [`Evolution::create`] or [`Evolution::resume`], then [`run`](Evolution::run) it.
pub struct Evolution {
    /// Held for the life of the run: no other process writes its files meanwhile.
    _lock: RunLock,
    run_id: String,
    scene: StoredScene,
    scene_changes: Vec<String>,
    config: Config,
    layout: OutputLayout,
    threads: usize,
    pool: rayon::ThreadPool,
    evaluator: Evaluator,
    populations: Vec<Population>,
    completed_generations: usize,
    best: Option<BestRecord>,
    manifest: Manifest,
    run_csvs: Vec<CsvAppender>,
    summary: CsvAppender,
    resumed_from: Option<usize>,
    evaluations_per_population: usize,
    program: Program,
}

impl std::fmt::Debug for Evolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Evolution")
            .field("out_dir", &self.layout.dir)
            .field("task", &self.layout.task)
            .field("completed_generations", &self.completed_generations)
            .finish_non_exhaustive()
    }
}

impl Evolution {
    /// Starts a new run in `settings.out_dir` (created if needed): builds every population's
    /// optimizer, writes the CSV headers, the manifest and a generation-0 checkpoint (so even
    /// a run interrupted in its first generation can be resumed). Refuses a directory that
    /// already holds this run's files.
    pub fn create(settings: EvolutionSettings) -> Result<Self, EvolveError> {
        settings.check()?;
        let layout = settings.layout();
        let scene = StoredScene::read(&settings.config.world, &settings.config.robot)
            .map_err(EvaluateError::from)?;
        let evaluator = Evaluator::from_files(&settings.config, scene.clone())?;
        let population_count = settings.population_indices().len();
        settings
            .config
            .check_optimizer_memory(evaluator.genome_len(), population_count)?;
        let config = settings.config.clone();
        let actuators = evaluator.actuator_count();
        let mean = config.initial_mean(actuators)?;
        let bounds = bounds_of(&config, actuators)?;
        let clip = match config.optimizer.kind {
            OptimizerKind::Rmhc => bounds.clone(),
            _ => None,
        };
        let mut populations = Vec::new();
        for index in settings.population_indices() {
            let seed = population_seed(config.optimizer.seed, index);
            let optimizer = PopulationOptimizer::new(&config, mean.clone(), bounds.clone(), seed)
                .map_err(|source| EvolveError::Optimizer {
                population: index,
                source,
            })?;
            populations.push(Population {
                index,
                seed,
                optimizer,
                clip: clip.clone(),
                best: None,
                completed_generations: 0,
                evaluations: 0,
                stopped: None,
            });
        }
        // Everything that can fail without touching the disk comes first.
        let settings = settings.with_threads_capped(&populations);
        let pool = thread_pool(settings.threads)?;
        let state_dir = layout.state_dir();
        std::fs::create_dir_all(&state_dir).map_err(io_error(&state_dir))?;
        // Checked under the lock, so that two processes started at once cannot both pass.
        let lock = RunLock::acquire(&layout.dir, layout.lock_scope())?;
        check_fresh(&layout, config.optimizer.populations)?;
        let run_id = run_identity(&config, &scene);
        let header = run_csv_header(evaluator.genome_len());
        let run_csvs = populations
            .iter()
            .map(|p| CsvAppender::create(&layout.run_csv(p.index), &header))
            .collect::<Result<Vec<_>, _>>()?;
        let summary = CsvAppender::create(&layout.summary(), SUMMARY_HEADER)?;
        let evaluations_per_population = populations[0].optimizer.get().population_size();
        let manifest = Manifest {
            format_version: RUN_FORMAT_VERSION,
            spikewalk_version: settings.program.version.clone(),
            git_revision: settings.program.git_revision.clone(),
            seed: config.optimizer.seed,
            population_count: config.optimizer.populations,
            generations: config.optimizer.generations,
            evaluations_per_population,
            genome_len: evaluator.genome_len(),
            run_id: run_id.clone(),
            scene: scene.clone(),
            status: RunStatus::Running,
            error: None,
            completed_generations: 0,
            populations: populations.iter().map(Population::progress).collect(),
            config: config.clone(),
            sessions: vec![new_session(&settings, 0)],
            prunings: Vec::new(),
        };
        let evolution = Evolution {
            _lock: lock,
            run_id,
            scene,
            scene_changes: Vec::new(),
            pool,
            threads: settings.threads,
            config,
            layout,
            evaluator,
            populations,
            completed_generations: 0,
            best: None,
            manifest,
            run_csvs,
            summary,
            resumed_from: None,
            evaluations_per_population,
            program: settings.program.clone(),
        };
        evolution.manifest.write(&evolution.layout.manifest())?;
        evolution
            .checkpoint()
            .write(&evolution.layout.checkpoint())?;
        Ok(evolution)
    }

    /// The configuration stored in the checkpoint of the run in `out_dir` (of task
    /// `population_index`, if given), to resolve a `--resume` command line against.
    pub fn stored_config(
        out_dir: &Path,
        population_index: Option<usize>,
    ) -> Result<Config, EvolveError> {
        let layout = OutputLayout {
            dir: out_dir.to_path_buf(),
            task: population_index,
        };
        Ok(read_checkpoint(&layout)?.config)
    }

    /// Continues the run in `settings.out_dir` from its checkpoint. The configuration must
    /// equal the checkpoint's except for `optimizer.generations`, which may change. CSV
    /// rows written after the checkpoint (by a killed process) are dropped; the run then
    /// ends bit-identical to one that was never interrupted.
    pub fn resume(settings: EvolutionSettings) -> Result<Self, EvolveError> {
        settings.check()?;
        let layout = settings.layout();
        if !layout.checkpoint().exists() {
            return Err(EvolveError::NoCheckpoint {
                dir: layout.dir.clone(),
                checkpoint: layout.checkpoint(),
            });
        }
        let lock = RunLock::acquire(&layout.dir, layout.lock_scope())?;
        let checkpoint = read_checkpoint(&layout)?;
        if settings.config.optimizer.generations < checkpoint.completed_generations {
            return Err(EvolveError::Invalid {
                what: format!(
                    "--generations {} is fewer than the {} generations already complete in {}; \
                     a run can be extended, not shortened",
                    settings.config.optimizer.generations,
                    checkpoint.completed_generations,
                    layout.dir.display()
                ),
            });
        }
        let differences = resume_differences(&checkpoint.config, &settings.config);
        if !differences.is_empty() {
            return Err(EvolveError::ConfigMismatch {
                dir: layout.dir.clone(),
                differences,
            });
        }
        let checkpoint_path = layout.checkpoint();
        let corrupt = |what: String| EvolveError::Corrupt {
            path: checkpoint_path.clone(),
            what,
        };
        let expected = settings.population_indices();
        let found: Vec<usize> = checkpoint
            .populations
            .iter()
            .map(|p| p.population)
            .collect();
        if found != expected {
            return Err(corrupt(format!(
                "holds populations {found:?}, this run needs {expected:?}"
            )));
        }
        let config = settings.config.clone();
        let scene = checkpoint.scene.clone();
        let run_id = run_identity(&config, &scene);
        if checkpoint.run_id != run_id {
            return Err(corrupt(format!(
                "its run identity {} does not match its own config and files ({}): it was \
                 edited or damaged; resume refused",
                short(&checkpoint.run_id),
                short(&run_id)
            )));
        }
        let mut manifest = Manifest::read(&layout.manifest())?;
        if manifest.run_id != run_id {
            return Err(EvolveError::Corrupt {
                path: layout.manifest(),
                what: format!(
                    "belongs to another run (identity {}: seed {}, popsize {}, {} steps) than \
                     the checkpoint (identity {}: seed {}, popsize {}, {} steps), which was \
                     probably copied from another run directory; resume refused",
                    short(&manifest.run_id),
                    manifest.config.optimizer.seed,
                    manifest.config.optimizer.popsize,
                    manifest.config.steps,
                    short(&run_id),
                    config.optimizer.seed,
                    config.optimizer.popsize,
                    config.steps,
                ),
            });
        }
        let evaluator = Evaluator::from_files(&config, scene.clone())?;
        config.check_optimizer_memory(evaluator.genome_len(), expected.len())?;
        let actuators = evaluator.actuator_count();
        let clip = match config.optimizer.kind {
            OptimizerKind::Rmhc => bounds_of(&config, actuators)?,
            _ => None,
        };
        let mut populations = Vec::new();
        for state in checkpoint.populations {
            let population = state.population;
            let optimizer = PopulationOptimizer::from_state(state.optimizer)
                .map_err(|source| EvolveError::Optimizer { population, source })?;
            if optimizer.kind() != config.optimizer.kind
                || optimizer.get().dim() != evaluator.genome_len()
            {
                return Err(corrupt(format!(
                    "population {population}'s optimizer does not match the config"
                )));
            }
            populations.push(Population {
                index: population,
                seed: state.seed,
                optimizer,
                clip: clip.clone(),
                best: state.best,
                completed_generations: state.completed_generations,
                evaluations: state.evaluations,
                stopped: state.stopped,
            });
        }
        let settings = settings.with_threads_capped(&populations);
        let pool = thread_pool(settings.threads)?;
        let completed = checkpoint.completed_generations;
        // Rows beyond the checkpoint (from a killed process) are dropped; every committed
        // row must then be there, in order, and agree with the checkpoint.
        let header = run_csv_header(evaluator.genome_len());
        let mut run_csvs = Vec::new();
        for population in &populations {
            let path = layout.run_csv(population.index);
            truncate_csv(&path, &header, completed)?;
            let keys: Vec<RowKey> = (0..population.completed_generations)
                .map(|generation| RowKey {
                    generation,
                    population: None,
                })
                .collect();
            let rows = check_committed_rows(&path, &keys, false)?;
            if let Some(last) = rows.last() {
                let best_so_far = format_float(population.best_so_far());
                if last.get(2) != Some(&best_so_far) {
                    return Err(EvolveError::Corrupt {
                        path: path.clone(),
                        what: format!(
                            "its last committed row says best_so_far {}, the checkpoint {}: \
                             the file belongs to another run; resume refused",
                            last.get(2).map_or("nothing", String::as_str),
                            best_so_far
                        ),
                    });
                }
            }
            run_csvs.push(CsvAppender::open(&path)?);
        }
        truncate_csv(&layout.summary(), SUMMARY_HEADER, completed)?;
        let summary_keys: Vec<RowKey> = (0..completed)
            .flat_map(|generation| {
                populations
                    .iter()
                    .filter(move |p| p.completed_generations > generation)
                    .map(move |p| RowKey {
                        generation,
                        population: Some(p.index),
                    })
            })
            .collect();
        check_committed_rows(&layout.summary(), &summary_keys, true)?;
        let summary = CsvAppender::open(&layout.summary())?;
        manifest.generations = config.optimizer.generations;
        manifest.config = config.clone();
        manifest.status = RunStatus::Running;
        manifest.error = None;
        manifest.completed_generations = completed;
        manifest.populations = populations.iter().map(Population::progress).collect();
        manifest.sessions.push(new_session(&settings, completed));
        // The checkpoint is the commit point: a manifest written by a killed process may
        // lag it by a generation. From here on the manifest holds the run's prunings.
        manifest.prunings = checkpoint.prunings;
        let evaluations_per_population = populations[0].optimizer.get().population_size();
        let best = overall_best(&populations);
        let scene_changes = scene.changes_on_disk();
        let evolution = Evolution {
            _lock: lock,
            run_id,
            scene,
            scene_changes,
            pool,
            threads: settings.threads,
            config,
            layout,
            evaluator,
            populations,
            completed_generations: completed,
            best,
            manifest,
            run_csvs,
            summary,
            resumed_from: Some(completed),
            evaluations_per_population,
            program: settings.program.clone(),
        };
        evolution.manifest.write(&evolution.layout.manifest())?;
        evolution.write_best()?;
        Ok(evolution)
    }

    /// The run's identity (see `identity`).
    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    /// For a resumed run, each robot or world file that differs now from the copy the run
    /// keeps (and continues with).
    pub fn scene_changes(&self) -> &[String] {
        &self.scene_changes
    }

    /// Where this process keeps the run's state: the run directory, or a task's
    /// `population_<i>/`.
    pub fn state_dir(&self) -> PathBuf {
        self.layout.state_dir()
    }

    /// The run's resolved configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The evaluator the run scores genomes with (shared, cheap to clone).
    pub fn evaluator(&self) -> &Evaluator {
        &self.evaluator
    }

    /// The run directory.
    pub fn out_dir(&self) -> &std::path::Path {
        &self.layout.dir
    }

    /// The run's properties, as [`EvolutionObserver::on_start`] receives them.
    pub fn start_report(&self) -> RunStart {
        RunStart {
            config: self.config.clone(),
            out_dir: self.layout.dir.clone(),
            population_count: self.config.optimizer.populations,
            populations: self.populations.iter().map(|p| p.index).collect(),
            population_seeds: self.populations.iter().map(|p| p.seed).collect(),
            generations: self.config.optimizer.generations,
            first_generation: self.completed_generations,
            evaluations_per_population: self.evaluations_per_population,
            genome_len: self.evaluator.genome_len(),
            threads: self.threads,
            optimizer: self.config.optimizer.kind,
            program: self.program.clone(),
        }
    }

    /// Runs generations until the configured number is complete, every population's
    /// optimizer has stopped, or `cancel` is set. On cancel, the generation in flight is
    /// dropped (evaluations not yet started are skipped) and the last complete generation
    /// stays on disk; the outcome says `Interrupted` and the run can be resumed.
    pub fn run(
        mut self,
        observer: &mut dyn EvolutionObserver,
        cancel: &AtomicBool,
    ) -> Result<RunOutcome, EvolveError> {
        observer.on_start(&self.start_report());
        if let Some(from_generation) = self.resumed_from {
            observer.on_event(&RunEvent::Resumed { from_generation });
        }
        let session_start = Instant::now();
        let mut session_evaluations = 0u64;
        let status = loop {
            let generations = self.config.optimizer.generations;
            if self.completed_generations >= generations
                || self.populations.iter().all(|p| p.stopped.is_some())
            {
                break RunStatus::Complete;
            }
            if cancel.load(Ordering::SeqCst) {
                break RunStatus::Interrupted;
            }
            let generation_start = Instant::now();
            let report = match self.generation(observer, cancel) {
                Ok(report) => report,
                Err(error) => return Err(self.fail(error)),
            };
            let Some(mut report) = report else {
                break RunStatus::Interrupted;
            };
            session_evaluations += report.evaluations as u64;
            report.session_evaluations = session_evaluations;
            report.elapsed = generation_start.elapsed();
            report.session_elapsed = session_start.elapsed();
            observer.on_generation(&report);
            if report.new_best {
                observer.on_event(&RunEvent::NewBest {
                    generation: report.generation,
                    population: report.best_so_far.population,
                    fitness: report.best_so_far.fitness,
                });
            }
            for pruning in &report.pruned {
                observer.on_event(&RunEvent::Pruned(*pruning));
            }
            for population in &report.populations {
                if let Some(reason) = population.stopped {
                    observer.on_event(&RunEvent::PopulationStopped {
                        generation: report.generation,
                        population: population.population,
                        reason,
                    });
                }
            }
        };
        self.manifest.status = status;
        self.manifest.error = None;
        let session = self
            .manifest
            .sessions
            .last_mut()
            .expect("this run's session");
        session.status = status;
        session.finished = Some(utc_timestamp(SystemTime::now()));
        self.manifest.write(&self.layout.manifest())?;
        if status == RunStatus::Interrupted {
            observer.on_event(&RunEvent::Interrupted {
                completed_generations: self.completed_generations,
            });
        }
        let outcome = RunOutcome {
            status,
            completed_generations: self.completed_generations,
            generations: self.config.optimizer.generations,
            best: self.best.clone(),
            session_evaluations,
            session_elapsed: session_start.elapsed(),
            out_dir: self.layout.dir.clone(),
            population_index: self.layout.task,
        };
        observer.on_finish(&outcome);
        Ok(outcome)
    }

    /// Marks the run failed in its manifest (with the error and the time), then hands the
    /// error back. The checkpoint still holds the last complete generation, so the run can
    /// be resumed once the cause is fixed. If the manifest cannot be written either (a full
    /// disk), the original error is still the one reported.
    fn fail(&mut self, error: EvolveError) -> EvolveError {
        let now = utc_timestamp(SystemTime::now());
        self.manifest.status = RunStatus::Failed;
        self.manifest.error = Some(RunFailure {
            message: error.to_string(),
            time: now.clone(),
        });
        if let Some(session) = self.manifest.sessions.last_mut() {
            session.status = RunStatus::Failed;
            session.finished = Some(now);
        }
        let _ = self.manifest.write(&self.layout.manifest());
        error
    }

    /// Asks, evaluates, tells and writes one generation; `None` if it was cancelled before
    /// every candidate was evaluated (nothing is written then).
    fn generation(
        &mut self,
        observer: &mut dyn EvolutionObserver,
        cancel: &AtomicBool,
    ) -> Result<Option<GenerationReport>, EvolveError> {
        let generation = self.completed_generations;
        // Ask every active population, in index order; each owns its generator.
        let mut asked: Vec<(usize, Option<f64>, Vec<Vec<f64>>)> = Vec::new();
        for (slot, population) in self.populations.iter_mut().enumerate() {
            if population.stopped.is_some() {
                continue;
            }
            let sigma = population.optimizer.sigma();
            let mut candidates = population.optimizer.get_mut().ask_population();
            if let Some(bounds) = &population.clip {
                candidates.iter_mut().for_each(|x| bounds.clip(x));
            }
            asked.push((slot, sigma, candidates));
        }
        let genomes: Vec<&[f64]> = asked
            .iter()
            .flat_map(|(_, _, candidates)| candidates.iter().map(Vec::as_slice))
            .collect();
        let Some(fitness) = self.evaluate(&genomes, generation, observer, cancel)? else {
            return Ok(None);
        };

        let mut reports = Vec::new();
        let mut generation_best: Option<BestRecord> = None;
        let mut offset = 0;
        for (slot, sigma, candidates) in asked {
            let population = &mut self.populations[slot];
            let values = &fitness[offset..offset + candidates.len()];
            offset += candidates.len();
            let told: Vec<(Vec<f64>, f64)> =
                candidates.into_iter().zip(values.iter().copied()).collect();
            population
                .optimizer
                .get_mut()
                .tell(&told)
                .map_err(|source| EvolveError::Optimizer {
                    population: population.index,
                    source,
                })?;
            population.evaluations += told.len() as u64;
            population.completed_generations = generation + 1;
            population.stopped = population.optimizer.get_mut().stop_reason();
            // The first of equal values in ask order is the generation's best.
            let best_index =
                (1..values.len()).fold(
                    0,
                    |best, i| {
                        if values[i] < values[best] {
                            i
                        } else {
                            best
                        }
                    },
                );
            let candidate = BestRecord {
                fitness: values[best_index],
                genome: told[best_index].0.clone(),
                generation,
                population: population.index,
            };
            if candidate.beats(population.best.as_ref()) {
                population.best = Some(candidate.clone());
            }
            if candidate.beats(generation_best.as_ref()) {
                generation_best = Some(candidate.clone());
            }
            reports.push(PopulationReport {
                population: population.index,
                fitness: FitnessStats::of(values),
                best_so_far: population.best_so_far(),
                sigma,
                best_genome: candidate.genome,
                stopped: population.stopped,
            });
        }
        let generation_best = generation_best.expect("at least one population ran");
        let new_best = generation_best.beats(self.best.as_ref());
        if new_best {
            self.best = Some(generation_best.clone());
        }
        self.completed_generations = generation + 1;
        let pruned = self.prune(generation)?;
        self.write_generation(generation, &reports)?;
        Ok(Some(GenerationReport {
            generation,
            generations: self.config.optimizer.generations,
            evaluations: fitness.len(),
            populations: reports,
            best: generation_best,
            best_so_far: self
                .best
                .clone()
                .expect("set by this generation at the latest"),
            new_best,
            session_evaluations: 0,
            elapsed: Duration::ZERO,
            session_elapsed: Duration::ZERO,
            pruned,
        }))
    }

    /// Pruning after `generation` (docs/optimizer.md §8.8), once the configured number of
    /// generations is complete: every population whose best so far is not below the
    /// threshold continues from a copy of a fit population's optimizer under a fresh
    /// generator (populations whose optimizer has stopped take no part). The donors are the
    /// fit populations, fittest first (lowest best so far, ties to the lower index), taken
    /// round-robin by the pruned ones in index order. Nothing happens while no population is
    /// fit. A pruned population keeps its own best so far, counters and files; it is pruned
    /// again after a later generation if it has still found nothing below the threshold.
    fn prune(&mut self, generation: usize) -> Result<Vec<PruneRecord>, EvolveError> {
        let Some(pruning) = self.config.optimizer.pruning else {
            return Ok(Vec::new());
        };
        if self.completed_generations < pruning.after {
            return Ok(Vec::new());
        }
        let threshold = pruning.threshold;
        let (mut donors, pruned): (Vec<usize>, Vec<usize>) = (0..self.populations.len())
            .filter(|&slot| self.populations[slot].stopped.is_none())
            .partition(|&slot| self.populations[slot].best_so_far() < threshold);
        donors.sort_by(|&a, &b| {
            let (a, b) = (&self.populations[a], &self.populations[b]);
            a.best_so_far()
                .total_cmp(&b.best_so_far())
                .then(a.index.cmp(&b.index))
        });
        if donors.is_empty() {
            return Ok(Vec::new());
        }
        let mut records = Vec::new();
        for (k, &slot) in pruned.iter().enumerate() {
            let donor = &self.populations[donors[k % donors.len()]];
            let index = self.populations[slot].index;
            let seed = pruning_seed(self.config.optimizer.seed, index, generation);
            let optimizer =
                donor
                    .optimizer
                    .copy_reseeded(seed)
                    .map_err(|source| EvolveError::Optimizer {
                        population: index,
                        source,
                    })?;
            let record = PruneRecord {
                generation,
                population: index,
                best: self.populations[slot].best_so_far(),
                donor: donor.index,
                donor_best: donor.best_so_far(),
                seed,
            };
            self.populations[slot].optimizer = optimizer;
            records.push(record);
        }
        self.manifest.prunings.extend(records.iter().copied());
        Ok(records)
    }

    /// Evaluates `genomes` on the pool, in parallel, reporting each finished evaluation to
    /// the observer from this thread. Results come back in the order of `genomes`; `None`
    /// if `cancel` made some evaluation skip.
    fn evaluate(
        &self,
        genomes: &[&[f64]],
        generation: usize,
        observer: &mut dyn EvolutionObserver,
        cancel: &AtomicBool,
    ) -> Result<Option<Vec<f64>>, EvolveError> {
        let total = genomes.len();
        let (done_sender, done_receiver) = crossbeam_channel::unbounded::<()>();
        let evaluator = &self.evaluator;
        let pool = &self.pool;
        let chunks = lockstep_chunks(genomes, pool.current_num_threads());
        let results = std::thread::scope(|scope| {
            let worker = scope.spawn(move || {
                let done_sender = done_sender;
                pool.install(|| {
                    chunks
                        .par_iter()
                        .map(|chunk| {
                            if cancel.load(Ordering::SeqCst) {
                                return Ok(vec![None; chunk.len()]);
                            }
                            // A diverged episode already scores +inf; NaN must not reach
                            // the statistics either.
                            let outcomes = match evaluator.run(Job::many(chunk).cancel(cancel)) {
                                Ok(outcomes) => outcomes,
                                Err(EvaluateError::Cancelled) => {
                                    return Ok(vec![None; chunk.len()]);
                                }
                                Err(error) => return Err(error),
                            };
                            for _ in chunk.iter() {
                                let _ = done_sender.send(());
                            }
                            Ok(outcomes
                                .into_iter()
                                .map(|o| o.fitness)
                                .map(|f| Some(if f.is_nan() { f64::INFINITY } else { f }))
                                .collect())
                        })
                        .collect::<Result<Vec<Vec<Option<f64>>>, EvaluateError>>()
                })
            });
            // The sender lives as long as the worker, so this ends when it is done.
            for (done, ()) in done_receiver.iter().enumerate() {
                observer.on_evaluation(&EvaluationProgress {
                    generation,
                    done: done + 1,
                    total,
                });
            }
            match worker.join() {
                Ok(results) => results,
                Err(panic) => std::panic::resume_unwind(panic),
            }
        })?;
        Ok(results.into_iter().flatten().collect())
    }

    /// Appends the generation's rows, then commits it: best genome, checkpoint, manifest.
    fn write_generation(
        &mut self,
        generation: usize,
        reports: &[PopulationReport],
    ) -> Result<(), EvolveError> {
        let mut summary = String::new();
        for report in reports {
            let slot = self
                .populations
                .iter()
                .position(|p| p.index == report.population)
                .expect("reports come from these populations");
            self.run_csvs[slot].append(&run_csv_row(generation, report))?;
            summary.push_str(&summary_row(generation, report));
        }
        self.summary.append(&summary)?;
        self.write_best()?;
        self.checkpoint().write(&self.layout.checkpoint())?;
        self.manifest.completed_generations = self.completed_generations;
        self.manifest.populations = self.populations.iter().map(Population::progress).collect();
        let session = self
            .manifest
            .sessions
            .last_mut()
            .expect("this run's session");
        session.completed_generations = self.completed_generations;
        self.manifest.write(&self.layout.manifest())
    }

    fn write_best(&self) -> Result<(), EvolveError> {
        let Some(best) = &self.best else {
            return Ok(());
        };
        let text = best_genome_file(&self.config, &self.scene, best).to_json_string();
        write_atomic(&self.layout.best(), format!("{text}\n").as_bytes())
    }

    fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            format_version: RUN_FORMAT_VERSION,
            run_id: self.run_id.clone(),
            config: self.config.clone(),
            scene: self.scene.clone(),
            completed_generations: self.completed_generations,
            populations: self.populations.iter().map(Population::state).collect(),
            prunings: self.manifest.prunings.clone(),
        }
    }
}

/// The genome file `best.json` holds for `best`, with the run's robot and world files.
pub(crate) fn best_genome_file(
    config: &Config,
    scene: &StoredScene,
    best: &BestRecord,
) -> GenomeFile {
    GenomeFile {
        fitness: Some(best.fitness),
        generation: Some(best.generation),
        population: Some(best.population),
        seed: Some(config.optimizer.seed),
        scene: Some(scene.clone()),
        ..GenomeFile::new(config.clone(), best.genome.clone())
    }
}

/// The best over populations' records: the lowest fitness, then the earliest generation,
/// then the lowest population index (what the generation loop keeps).
fn overall_best(populations: &[Population]) -> Option<BestRecord> {
    best_of(populations.iter().filter_map(|p| p.best.clone()))
}

/// The lowest fitness, then the earliest generation, then the lowest population.
pub(crate) fn best_of(records: impl IntoIterator<Item = BestRecord>) -> Option<BestRecord> {
    records.into_iter().min_by(|a, b| {
        a.fitness
            .total_cmp(&b.fitness)
            .then(a.generation.cmp(&b.generation))
            .then(a.population.cmp(&b.population))
    })
}

fn read_checkpoint(layout: &OutputLayout) -> Result<Checkpoint, EvolveError> {
    let path = layout.checkpoint();
    if !path.exists() {
        return Err(EvolveError::NoCheckpoint {
            dir: layout.dir.clone(),
            checkpoint: path,
        });
    }
    Checkpoint::read(&path)
}

fn new_session(settings: &EvolutionSettings, first_generation: usize) -> Session {
    Session {
        started: utc_timestamp(SystemTime::now()),
        finished: None,
        threads: settings.threads,
        populations: settings.population_indices(),
        first_generation,
        completed_generations: first_generation,
        status: RunStatus::Running,
    }
}

fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, EvolveError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("spikewalk-eval-{i}"))
        .build()
        .map_err(|error| EvolveError::ThreadPool {
            threads,
            reason: error.to_string(),
        })
}

/// Refuses to start a run over files of an existing one.
fn check_fresh(layout: &OutputLayout, population_count: usize) -> Result<(), EvolveError> {
    let dir = &layout.dir;
    let taken = |what: String| EvolveError::AlreadyARun {
        dir: dir.clone(),
        what,
    };
    let top = OutputLayout {
        dir: dir.clone(),
        task: None,
    };
    if top.checkpoint().exists() {
        return Err(taken("a run of all populations (a checkpoint)".into()));
    }
    match layout.task {
        Some(index) => {
            if layout.run_csv(index).exists() || layout.checkpoint().exists() {
                return Err(taken(format!("population {index} of a run")));
            }
        }
        None => {
            if top.manifest().exists() {
                return Err(taken("a run (a manifest)".into()));
            }
            if let Some(index) = (0..population_count).find(|&i| layout.run_csv(i).exists()) {
                return Err(taken(format!("population {index} of a run")));
            }
        }
    }
    Ok(())
}

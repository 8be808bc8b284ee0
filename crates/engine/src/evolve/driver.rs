//! The generation loop (docs/optimizer.md §8): independent populations, each with its own
//! optimizer seeded from (base seed, population index), advanced in lockstep one
//! generation at a time. All candidates of all populations of a generation are evaluated
//! in parallel on a local thread pool and told back in ask order, so the results do not
//! depend on the number of threads or on scheduling. The run's files are the run
//! directory's ([`crate::runs::writer::RunWriter`]): this loop hands it each generation.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::error::EvolveError;
use super::observer::{
    BestRecord, EvaluationProgress, EvolutionObserver, FitnessStats, GenerationReport,
    PopulationReport, PruneRecord, RunEvent, RunOutcome, RunStart, RunStatus,
};
use super::population::Population;
use super::pruning::prune;
use super::settings::EvolutionSettings;
use crate::config::{Config, OptimizerKind};
use crate::evaluate::{lockstep_chunks, EvaluateError, Evaluator, Job};
use crate::optim::{Bounds, Optimizer};
use crate::runs::rows::{RunCsvRow, SummaryRow};
use crate::runs::writer::{best_of, stored_config, NewRun, RunWriter};
use crate::runs::{population_seed, Program};
use crate::stored_scene::StoredScene;

fn bounds_of(config: &Config, actuators: usize) -> Result<Option<Bounds>, EvolveError> {
    config
        .gene_bounds(actuators)?
        .map(|rows| Bounds::from_rows(&rows))
        .transpose()
        .map_err(|error| EvolveError::Invalid {
            what: format!("the configured gene bounds are unusable: {error}"),
        })
}

/// A run in progress: its populations, its run directory and evaluation threads. Build it
/// with [`Evolution::create`] or [`Evolution::resume`], then [`run`](Evolution::run) it.
pub struct Evolution {
    writer: RunWriter,
    scene_changes: Vec<String>,
    config: Config,
    threads: usize,
    pool: rayon::ThreadPool,
    evaluator: Evaluator,
    populations: Vec<Population>,
    completed_generations: usize,
    best: Option<BestRecord>,
    prunings: Vec<PruneRecord>,
    resumed_from: Option<usize>,
    evaluations_per_population: usize,
    program: Program,
}

impl std::fmt::Debug for Evolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let layout = self.writer.layout();
        f.debug_struct("Evolution")
            .field("out_dir", &layout.dir)
            .field("task", &layout.task)
            .field("completed_generations", &self.completed_generations)
            .finish_non_exhaustive()
    }
}

impl Evolution {
    /// Starts a new run in `settings.out_dir` (created if needed): builds every population's
    /// optimizer, then the run's files (CSV headers, the manifest and a generation-0
    /// checkpoint, so even a run interrupted in its first generation can be resumed).
    /// Refuses a directory that already holds this run's files.
    pub fn create(settings: EvolutionSettings) -> Result<Self, EvolveError> {
        settings.check()?;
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
        let populations = settings
            .population_indices()
            .into_iter()
            .map(|index| {
                let seed = population_seed(config.optimizer.seed, index);
                Population::new(&config, index, seed, mean.clone(), bounds.clone())
            })
            .collect::<Result<Vec<_>, _>>()?;
        // Everything that can fail without touching the disk comes first.
        let settings = settings.with_threads_capped(&populations);
        let pool = thread_pool(settings.threads)?;
        let evaluations_per_population = populations[0].optimizer.population_size();
        let writer = RunWriter::create(
            NewRun {
                layout: settings.layout(),
                config: &config,
                scene: &scene,
                program: &settings.program,
                genome_len: evaluator.genome_len(),
                evaluations_per_population,
                threads: settings.threads,
            },
            populations.iter().map(Population::state).collect(),
        )?;
        Ok(Evolution {
            writer,
            scene_changes: Vec::new(),
            config,
            threads: settings.threads,
            pool,
            evaluator,
            populations,
            completed_generations: 0,
            best: None,
            prunings: Vec::new(),
            resumed_from: None,
            evaluations_per_population,
            program: settings.program,
        })
    }

    /// The configuration stored in the checkpoint of the run in `out_dir` (of task
    /// `population_index`, if given), to resolve a `--resume` command line against.
    pub fn stored_config(
        out_dir: &Path,
        population_index: Option<usize>,
    ) -> Result<Config, EvolveError> {
        Ok(stored_config(out_dir, population_index)?)
    }

    /// Continues the run in `settings.out_dir` from its checkpoint. The configuration must
    /// equal the checkpoint's except for `optimizer.generations`, which may change. CSV
    /// rows written after the checkpoint (by a killed process) are dropped; the run then
    /// ends bit-identical to one that was never interrupted.
    pub fn resume(settings: EvolutionSettings) -> Result<Self, EvolveError> {
        settings.check()?;
        let config = settings.config.clone();
        let expected = settings.population_indices();
        let (writer, checkpoint) =
            RunWriter::resume(settings.layout(), &config, &expected, settings.threads)?;
        let evaluator = Evaluator::from_files(&config, checkpoint.scene.clone())?;
        config.check_optimizer_memory(evaluator.genome_len(), expected.len())?;
        let actuators = evaluator.actuator_count();
        let clip = match config.optimizer.kind {
            OptimizerKind::Rmhc => bounds_of(&config, actuators)?,
            _ => None,
        };
        let checkpoint_path = writer.layout().checkpoint();
        let populations = checkpoint
            .populations
            .into_iter()
            .map(|state| {
                Population::restore(
                    state,
                    &config,
                    evaluator.genome_len(),
                    clip.clone(),
                    &checkpoint_path,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let settings = settings.with_threads_capped(&populations);
        let pool = thread_pool(settings.threads)?;
        let completed = checkpoint.completed_generations;
        let evaluations_per_population = populations[0].optimizer.population_size();
        let best = best_of(populations.iter().filter_map(|p| p.best.clone()));
        let scene_changes = checkpoint.scene.changes_on_disk();
        if let Some(best) = &best {
            writer.write_best(best)?;
        }
        Ok(Evolution {
            writer,
            scene_changes,
            config,
            threads: settings.threads,
            pool,
            evaluator,
            populations,
            completed_generations: completed,
            best,
            prunings: checkpoint.prunings,
            resumed_from: Some(completed),
            evaluations_per_population,
            program: settings.program,
        })
    }

    /// The run's identity (see [`crate::runs::identity`]).
    pub fn run_id(&self) -> &str {
        self.writer.run_id()
    }

    /// For a resumed run, each robot or world file that differs now from the copy the run
    /// keeps (and continues with).
    pub fn scene_changes(&self) -> &[String] {
        &self.scene_changes
    }

    /// Where this process keeps the run's state: the run directory, or a task's
    /// `population_<i>/`.
    pub fn state_dir(&self) -> PathBuf {
        self.writer.layout().state_dir()
    }

    /// The resolved configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The evaluator of the run's configuration.
    pub fn evaluator(&self) -> &Evaluator {
        &self.evaluator
    }

    /// The run directory.
    pub fn out_dir(&self) -> &Path {
        &self.writer.layout().dir
    }

    /// The run's properties, as [`EvolutionObserver::on_start`] receives them.
    pub fn start_report(&self) -> RunStart {
        RunStart {
            config: self.config.clone(),
            out_dir: self.writer.layout().dir.clone(),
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
            let mut candidates = population.optimizer.ask_population();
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
                .tell(&told)
                .map_err(|source| EvolveError::Optimizer {
                    population: population.index,
                    source,
                })?;
            population.evaluations += told.len() as u64;
            population.completed_generations = generation + 1;
            population.stopped = population.optimizer.stop_reason();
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
        let pruned = match self.config.optimizer.pruning {
            Some(pruning) => prune(
                &mut self.populations,
                pruning,
                self.config.optimizer.seed,
                self.completed_generations,
                generation,
            )?,
            None => Vec::new(),
        };
        self.prunings.extend(pruned.iter().copied());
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
                Err(error) => {
                    self.writer.fail(error.to_string());
                    return Err(error);
                }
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
        self.writer.finish(status)?;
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
            out_dir: self.writer.layout().dir.clone(),
            population_index: self.writer.layout().task,
        };
        observer.on_finish(&outcome);
        Ok(outcome)
    }

    /// Appends the generation's rows, then commits it: best genome, checkpoint, manifest.
    fn write_generation(
        &mut self,
        generation: usize,
        reports: &[PopulationReport],
    ) -> Result<(), EvolveError> {
        let rows: Vec<(RunCsvRow, SummaryRow)> = reports
            .iter()
            .map(|report| {
                let stats = &report.fitness;
                (
                    RunCsvRow {
                        generation,
                        best_fitness: stats.best,
                        best_so_far: report.best_so_far,
                        genome: report.best_genome.clone(),
                    },
                    SummaryRow {
                        generation,
                        population: report.population,
                        best: stats.best,
                        mean: stats.mean,
                        median: stats.median,
                        worst: stats.worst,
                        best_so_far: report.best_so_far,
                        sigma: report.sigma,
                    },
                )
            })
            .collect();
        self.writer.commit(
            &rows,
            self.best.as_ref(),
            self.completed_generations,
            self.populations.iter().map(Population::state).collect(),
            &self.prunings,
        )?;
        Ok(())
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

//! An [`EvolutionObserver`] that records the run for Rerun: per-population fitness and
//! step size every generation, their spread across populations (min, quartiles, max of
//! the populations' best fitness; min, median, max of sigma), best so far, events, and
//! replays of the best
//! genome every `replay_every` generations and at the end (docs/recording.md §2.1). It only
//! sends plain messages; the logging thread owns the recording.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::replay::{record_replay, ReplayError, ReplayRequest};
use crate::{paths, EventLevel, RunInfo, VizError, VizMsg, VizSender};
use spikewalk_engine::evaluate::Evaluator;
use spikewalk_engine::evolve::observer::{
    EvaluationProgress, EvolutionObserver, GenerationReport, RunEvent, RunOutcome, RunStart,
    RunStatus,
};
use spikewalk_engine::numeric::quantile_sorted;

/// Records an evolution run and forwards every call to `inner` (the progress display).
pub struct RecordingObserver<'a> {
    inner: &'a mut dyn EvolutionObserver,
    sender: VizSender,
    evaluator: Evaluator,
    replay_every: Option<usize>,
    log_quantiles: bool,
    cancel: Arc<AtomicBool>,
    last_best: Option<(usize, Vec<f64>, f64)>,
    error: Option<ReplayError>,
}

impl<'a> RecordingObserver<'a> {
    /// Records through `sender`; replays re-simulate with `evaluator` (the run's config).
    pub fn new(
        inner: &'a mut dyn EvolutionObserver,
        sender: VizSender,
        evaluator: Evaluator,
        replay_every: Option<usize>,
        cancel: Arc<AtomicBool>,
    ) -> Self {
        RecordingObserver {
            inner,
            sender,
            evaluator,
            replay_every: replay_every.filter(|&every| every > 0),
            log_quantiles: true,
            cancel,
            last_best: None,
            error: None,
        }
    }

    /// The first recording error, if any (the run itself is not affected by it).
    pub fn into_error(self) -> Option<ReplayError> {
        self.error
    }

    fn keep(&mut self, result: Result<(), impl Into<ReplayError>>) {
        if let Err(error) = result {
            self.error.get_or_insert(error.into());
        }
    }

    fn send(&mut self, message: VizMsg) {
        let result: Result<(), VizError> = self.sender.send(message);
        self.keep(result);
    }

    /// Replays the best genome so far under the prefix of `generation`.
    fn replay_best(&mut self) {
        let Some((generation, genome, fitness)) = self.last_best.clone() else {
            return;
        };
        let request = ReplayRequest {
            prefix: paths::replay_of_generation(generation as u64),
            generation: generation as u64,
            genome,
            evaluated_fitness: Some(fitness),
        };
        let result = record_replay(&self.sender, &self.evaluator, &request, 1, &self.cancel);
        self.keep(result.map(|_| ()));
    }
}

impl EvolutionObserver for RecordingObserver<'_> {
    fn on_start(&mut self, start: &RunStart) {
        let config = &start.config;
        let info = RunInfo {
            seed: config.optimizer.seed,
            preset: config.preset.clone(),
            git_rev: start
                .program
                .git_revision
                .clone()
                .unwrap_or_else(|| "unknown".to_owned()),
            genome_len: start.genome_len as u64,
            populations: start.population_count as u32,
            popsize: config.optimizer.popsize as u32,
            generations: start.generations as u64,
            robot: config.robot.display().to_string(),
            world: config.world.display().to_string(),
            controller: format!("{:?}", config.controller).to_lowercase(),
            optimizer: format!("{:?}", config.optimizer.kind).to_lowercase(),
            spikewalk_version: start.program.version.clone(),
            every: 1,
            log_quantiles: self.log_quantiles,
        };
        self.send(VizMsg::RunStart(Box::new(info)));
        self.inner.on_start(start);
    }

    fn on_evaluation(&mut self, progress: &EvaluationProgress) {
        self.inner.on_evaluation(progress);
    }

    fn on_generation(&mut self, report: &GenerationReport) {
        let generation = report.generation as u64;
        for population in &report.populations {
            let stats = &population.fitness;
            self.send(VizMsg::PopGeneration {
                pop: population.population as u32,
                generation,
                best: stats.best,
                mean: stats.mean,
                quantiles: self.log_quantiles.then_some([stats.q25, stats.q75]),
                sigma: population.sigma,
            });
        }
        let mut sigmas: Vec<f64> = report.populations.iter().filter_map(|p| p.sigma).collect();
        sigmas.sort_by(f64::total_cmp);
        let sigma = (!sigmas.is_empty()).then(|| {
            [
                sigmas[0],
                quantile_sorted(&sigmas, 0.5),
                sigmas[sigmas.len() - 1],
            ]
        });
        self.send(VizMsg::PopulationBand {
            generation,
            min: report.population_best_quantile(0.0),
            q25: report.population_best_quantile(0.25),
            median: report.population_best_quantile(0.5),
            q75: report.population_best_quantile(0.75),
            max: report.population_best_quantile(1.0),
            sigma,
        });
        let best = &report.best_so_far;
        self.send(VizMsg::BestSoFar {
            generation,
            pop: best.population as u32,
            fitness: best.fitness,
        });
        self.last_best = Some((report.generation, best.genome.clone(), best.fitness));
        if let Some(every) = self.replay_every {
            if (report.generation + 1).is_multiple_of(every) {
                self.replay_best();
            }
        }
        self.inner.on_generation(report);
    }

    fn on_event(&mut self, event: &RunEvent) {
        match event {
            // The logger announces a new best itself when the best-so-far series improves.
            RunEvent::NewBest { .. } => {}
            RunEvent::Interrupted { .. } => self.send(VizMsg::Interrupted {
                generation: event.generation() as u64,
                step: None,
            }),
            _ => self.send(VizMsg::Event {
                generation: event.generation() as u64,
                level: match event.level() {
                    spikewalk_engine::evolve::EventLevel::Info => EventLevel::Info,
                    spikewalk_engine::evolve::EventLevel::Warn => EventLevel::Warn,
                },
                text: event.to_string(),
            }),
        }
        self.inner.on_event(event);
    }

    fn on_finish(&mut self, outcome: &RunOutcome) {
        if outcome.status == RunStatus::Complete {
            let replayed_last = self.replay_every.is_some_and(|every| {
                outcome.completed_generations > 0
                    && outcome.completed_generations.is_multiple_of(every)
            });
            if !replayed_last {
                self.replay_best();
            }
            self.send(VizMsg::RunEnd {
                generations: outcome.completed_generations as u64,
            });
        }
        self.inner.on_finish(outcome);
    }
}

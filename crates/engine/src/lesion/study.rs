//! The lesion study: the intact episode, one episode per silenced actuator, and the matrices
//! that compare them.
//!
//! What is compared, per network and per control update (the neurons' clock):
//! - **inputs**: what the network was fed (scaled or raw, as configured). For an open-loop
//!   controller, which reads no telemetry, they are what the configured SNN telemetry
//!   (`snn_input`, `scale_inputs`) would have fed a network at the same positions, so the
//!   disturbance the body carries can still be seen.
//! - **output**: the action the episode sent to the network's actuator (after the lesion's
//!   override).
//! - **spike train**: the output neuron's spike (SNN only). The silenced network keeps running,
//!   so its own row holds its internal, disconnected spikes. The hidden neurons are compared
//!   too, in `neuron_spike_difference`.
//!
//! Rows are the lesioned actuator, columns the affected network. The diagonal is the silenced
//! network itself (its own inputs and internal spikes; its output is the lesion); summaries
//! of "effect on the others" leave it out.

use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::Serialize;

use super::matrix::LabelledMatrix;
use super::measures::{mean_absolute_difference, spike_difference_fraction, van_rossum_distance};
use super::silence::{LesionMode, Lesioned};
use super::transfer_entropy::transfer_entropy;
use super::LesionError;
use crate::config::Config;
use crate::control::{Controller, SnnController};
use crate::episode::{EpisodeOutcome, EpisodeRecord, Termination};
use crate::evaluate::{EvaluateError, Evaluator, Job};

/// Default van Rossum time constant, in control updates: the length of a neuron's duty-cycle
/// window (its fire ring, docs/control.md §1), the time scale on which the networks keep
/// track of their own activity.
pub const DEFAULT_VAN_ROSSUM_TAU: f64 = 10.0;

/// Axis names of the lesion matrices.
pub const LESION_AXES: (&str, &str) = ("lesioned", "affected");
/// Axis names of the transfer-entropy matrix.
pub const TRANSFER_AXES: (&str, &str) = ("source", "target");

/// How a study is run.
#[derive(Debug, Clone, PartialEq)]
pub struct LesionSettings {
    /// What the silenced actuator's action is held at.
    pub mode: LesionMode,
    /// van Rossum time constant in control updates (> 0).
    pub van_rossum_tau: f64,
    /// Keep every episode's record in the result (for replays and recordings).
    pub keep_records: bool,
}

impl LesionSettings {
    /// `mode` with the default time constant, records dropped.
    pub fn new(mode: LesionMode) -> Self {
        Self {
            mode,
            van_rossum_tau: DEFAULT_VAN_ROSSUM_TAU,
            keep_records: false,
        }
    }
}

/// One episode of the study, in brief.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Label of the silenced actuator; `None` for the intact run.
    pub lesioned: Option<String>,
    /// The action imposed on the silenced actuator (`None` for the intact run).
    pub held_action: Option<f64>,
    /// Fitness (minimised; infinite, written as null, if the episode diverged).
    pub fitness: f64,
    /// This run's fitness minus the intact run's (0 for the intact run). Positive: the robot
    /// walked less far.
    pub fitness_change: f64,
    /// Displacement dx of the mean x (voxels).
    pub displacement: f64,
    /// Control updates made.
    pub control_updates: usize,
    /// True if a position became NaN or infinite and the episode stopped early.
    pub diverged: bool,
    /// True if the whole episode record and the fitness are bit-identical to the intact run's.
    pub identical_to_intact: bool,
    /// Output spikes of every network (SNN only).
    pub output_spike_counts: Option<Vec<usize>>,
}

/// The lesion × affected-network matrices. The spike measures exist for spiking controllers
/// only.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LesionMatrices {
    /// Mean absolute difference of the network's inputs (see the module docs).
    pub input_mad: LabelledMatrix,
    /// Mean absolute difference of the action sent to the network's actuator.
    pub output_mad: LabelledMatrix,
    /// Fraction of control updates whose output-neuron spike differs.
    pub spike_difference: Option<LabelledMatrix>,
    /// Fraction of (control update, neuron) pairs whose spike differs, over all the
    /// network's neurons (hidden and output).
    pub neuron_spike_difference: Option<LabelledMatrix>,
    /// van Rossum distance of the output-neuron spike trains.
    pub van_rossum: Option<LabelledMatrix>,
}

impl LesionMatrices {
    /// The matrices that exist, in a fixed order.
    pub fn all(&self) -> Vec<&LabelledMatrix> {
        let mut all = vec![&self.input_mad, &self.output_mad];
        all.extend(self.spike_difference.iter());
        all.extend(self.neuron_spike_difference.iter());
        all.extend(self.van_rossum.iter());
        all
    }
}

/// Every episode's full record, kept on request ([`LesionSettings::keep_records`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRecords {
    /// The intact episode.
    pub intact: EpisodeRecord,
    /// One episode per silenced actuator, in actuator order.
    pub lesioned: Vec<EpisodeRecord>,
}

/// The result of a lesion study.
#[derive(Debug, Clone, PartialEq)]
pub struct LesionStudy {
    /// The configuration the episodes ran under.
    pub config: Config,
    /// The lesion mode.
    pub mode: LesionMode,
    /// The van Rossum time constant used (control updates).
    pub van_rossum_tau: f64,
    /// Actuator labels `a0`, `a1`, … (action order); the labels of every matrix axis.
    pub labels: Vec<String>,
    /// Control updates of a full episode.
    pub control_updates: usize,
    /// The intact run.
    pub intact: RunSummary,
    /// One run per silenced actuator, in actuator order.
    pub lesions: Vec<RunSummary>,
    /// The lesion matrices.
    pub matrices: LesionMatrices,
    /// Transfer entropy between the intact run's output spike trains, source × target, bits
    /// (SNN only).
    pub transfer_entropy: Option<LabelledMatrix>,
    /// The episode records, if kept.
    pub records: Option<StudyRecords>,
}

impl LesionStudy {
    /// Fitness change per lesion (lesioned minus intact), in actuator order.
    pub fn fitness_changes(&self) -> Vec<f64> {
        self.lesions.iter().map(|run| run.fitness_change).collect()
    }
}

/// The label of actuator `index` on every axis.
pub fn actuator_label(index: usize) -> String {
    format!("a{index}")
}

/// Checks everything [`run_lesion_study`] would refuse, without running an episode: the
/// time constant, the episode length, the genome, and the memory of the episode records the
/// study keeps at once (the intact one and one per actuator).
pub fn check_study(
    evaluator: &Evaluator,
    genome: &[f64],
    settings: &LesionSettings,
) -> Result<(), LesionError> {
    let tau = settings.van_rossum_tau;
    if !(tau.is_finite() && tau > 0.0) {
        return Err(LesionError::VanRossumTau(tau));
    }
    let config = evaluator.config();
    let control_updates = config.episode_settings(false).control_updates();
    if control_updates < 2 {
        return Err(LesionError::TooFewUpdates {
            steps: config.steps,
            control_every: config.control_every,
            updates: control_updates,
        });
    }
    evaluator.check_genome(genome)?;
    evaluator.check_record_memory(1 + evaluator.actuator_count())?;
    Ok(())
}

/// Runs the intact episode and one episode per actuator with that actuator silenced, and
/// compares them. The episodes run in parallel on the current rayon pool; each is
/// deterministic and the results are gathered in actuator order, so nothing depends on
/// scheduling.
pub fn run_lesion_study(
    evaluator: &Evaluator,
    genome: &[f64],
    settings: &LesionSettings,
) -> Result<LesionStudy, LesionError> {
    let never = AtomicBool::new(false);
    Ok(run_lesion_study_until(evaluator, genome, settings, &never)?
        .expect("a study without a cancel flag runs to its end"))
}

/// As [`run_lesion_study`], giving up (`None`) within a physics step of each episode in
/// flight once `cancel` is set.
pub fn run_lesion_study_until(
    evaluator: &Evaluator,
    genome: &[f64],
    settings: &LesionSettings,
    cancel: &AtomicBool,
) -> Result<Option<LesionStudy>, LesionError> {
    check_study(evaluator, genome, settings)?;
    let tau = settings.van_rossum_tau;
    let config = evaluator.config();
    let control_updates = config.episode_settings(false).control_updates();

    let actuator_count = evaluator.actuator_count();
    let jobs: Vec<Option<usize>> = std::iter::once(None)
        .chain((0..actuator_count).map(Some))
        .collect();
    let runs = jobs
        .par_iter()
        .map(|&lesioned| run_episode(evaluator, genome, lesioned, settings.mode, cancel))
        .collect::<Result<Vec<_>, _>>()?;
    let Some(mut runs) = runs.into_iter().collect::<Option<Vec<_>>>() else {
        return Ok(None);
    };
    let lesion_runs = runs.split_off(1);
    let intact = runs.pop().expect("the intact run is the first job");

    let intact_trains = Trains::from_record(evaluator, &intact.record)?;
    let lesion_trains = lesion_runs
        .iter()
        .map(|run| Trains::from_record(evaluator, &run.record))
        .collect::<Result<Vec<_>, _>>()?;

    let labels: Vec<String> = (0..actuator_count).map(actuator_label).collect();
    let matrices = lesion_matrices(&labels, &intact_trains, &lesion_trains, tau);
    let transfer_entropy = intact_trains.has_spikes().then(|| {
        LabelledMatrix::square(
            "transfer_entropy",
            "transfer entropy from the source's to the target's output spike train in the \
             intact run (history 1, plug-in probabilities), bits",
            TRANSFER_AXES,
            &labels,
            |source, target| {
                transfer_entropy(
                    &intact_trains.output_spikes(source),
                    &intact_trains.output_spikes(target),
                )
            },
        )
    });

    let intact_summary = summarise(&intact, &intact, &intact_trains, None);
    let lesions = lesion_runs
        .iter()
        .zip(&lesion_trains)
        .enumerate()
        .map(|(actuator, (run, trains))| summarise(run, &intact, trains, Some(actuator)))
        .collect();
    let records = settings.keep_records.then(|| StudyRecords {
        intact: intact.record,
        lesioned: lesion_runs.into_iter().map(|run| run.record).collect(),
    });
    Ok(Some(LesionStudy {
        config: config.clone(),
        mode: settings.mode,
        van_rossum_tau: tau,
        labels,
        control_updates,
        intact: intact_summary,
        lesions,
        matrices,
        transfer_entropy,
        records,
    }))
}

/// One finished episode of the study.
struct StudyRun {
    outcome: EpisodeOutcome,
    record: EpisodeRecord,
    held_action: Option<f64>,
}

/// Runs the intact episode (`lesioned = None`) or the one with `lesioned` silenced; `None`
/// if `cancel` was set before it ended.
fn run_episode(
    evaluator: &Evaluator,
    genome: &[f64],
    lesioned: Option<usize>,
    mode: LesionMode,
    cancel: &AtomicBool,
) -> Result<Option<StudyRun>, LesionError> {
    let controller = evaluator.controller()?;
    let job = |controller: &mut dyn Controller| match evaluator.run(
        Job::one(genome)
            .record()
            .controller(controller)
            .cancel(cancel),
    ) {
        Ok(mut outcomes) => Ok(outcomes.pop()),
        Err(EvaluateError::Cancelled) => Ok(None),
        Err(error) => Err(error),
    };
    let (outcome, held_action) = match lesioned {
        None => {
            let mut controller = controller;
            (job(controller.as_mut())?, None)
        }
        Some(actuator) => {
            let mut lesioned = Lesioned::new(controller, actuator, mode)?;
            let outcome = job(&mut lesioned)?;
            (outcome, lesioned.held_action())
        }
    };
    let Some(mut outcome) = outcome else {
        return Ok(None);
    };
    let record = outcome
        .record
        .take()
        .expect("a recorded job keeps the record");
    Ok(Some(StudyRun {
        outcome,
        record,
        held_action,
    }))
}

/// A run's series per control update, the form the measures compare.
struct Trains {
    updates: usize,
    actuator_count: usize,
    inputs_per_actuator: usize,
    /// `updates × actuators × inputs`.
    inputs: Vec<f64>,
    /// `updates × actuators`.
    actions: Vec<f64>,
    neurons_per_actuator: usize,
    /// `updates × actuators × neurons` (empty for open-loop controllers).
    spikes: Vec<f64>,
}

impl Trains {
    fn from_record(evaluator: &Evaluator, record: &EpisodeRecord) -> Result<Self, LesionError> {
        let updates = record.control_steps.len();
        let (inputs, inputs_per_actuator) = if record.inputs_per_actuator > 0 {
            (record.fed_inputs.clone(), record.inputs_per_actuator)
        } else {
            observed_inputs(evaluator, record)?
        };
        let actions = record
            .control_steps
            .iter()
            .flat_map(|&step| record.action(step).iter().copied())
            .collect();
        Ok(Self {
            updates,
            actuator_count: record.actuator_count,
            inputs_per_actuator,
            inputs,
            actions,
            neurons_per_actuator: record.neurons_per_actuator,
            spikes: record.spikes.clone(),
        })
    }

    fn has_spikes(&self) -> bool {
        self.neurons_per_actuator > 0
    }

    /// Network `actuator`'s inputs, update by update.
    fn inputs_of(&self, actuator: usize) -> Vec<f64> {
        let width = self.inputs_per_actuator;
        self.inputs
            .chunks_exact(width * self.actuator_count)
            .flat_map(|row| {
                row[actuator * width..(actuator + 1) * width]
                    .iter()
                    .copied()
            })
            .collect()
    }

    /// The action sent to `actuator`, update by update.
    fn actions_of(&self, actuator: usize) -> Vec<f64> {
        self.actions
            .chunks_exact(self.actuator_count)
            .map(|row| row[actuator])
            .collect()
    }

    /// Spike train of neuron `neuron` (genome order) of network `actuator`.
    fn neuron_spikes(&self, actuator: usize, neuron: usize) -> Vec<bool> {
        let index = actuator * self.neurons_per_actuator + neuron;
        self.spikes
            .chunks_exact(self.neurons_per_actuator * self.actuator_count)
            .map(|row| row[index] == 1.0)
            .collect()
    }

    /// Spike train of network `actuator`'s output neuron (the last in genome order).
    fn output_spikes(&self, actuator: usize) -> Vec<bool> {
        self.neuron_spikes(actuator, self.neurons_per_actuator - 1)
    }
}

/// What the configured SNN telemetry would feed each network at the recorded positions of an
/// open-loop run: an observer network reset on the initial positions and queried at every
/// control update, exactly as the episode runner queries a controller.
fn observed_inputs(
    evaluator: &Evaluator,
    record: &EpisodeRecord,
) -> Result<(Vec<f64>, usize), LesionError> {
    let corners = evaluator.actuator_corners();
    let mut observer = SnnController::new(
        corners,
        evaluator.point_count(),
        evaluator.config().snn_settings(),
    )?;
    let silent_genome = vec![0.0; observer.genome_len()];
    let (xs, ys) = record.positions(0);
    observer.reset(&silent_genome, xs, ys)?;
    let mut actions = vec![0.0; corners.len()];
    let inputs_per_actuator = observer.probe().inputs_per_actuator;
    let mut inputs =
        Vec::with_capacity(record.control_steps.len() * observer.probe().fed_inputs.len());
    for &step in &record.control_steps {
        let (xs, ys) = record.positions(step);
        observer.act(step, xs, ys, &mut actions)?;
        inputs.extend_from_slice(observer.probe().fed_inputs);
    }
    Ok((inputs, inputs_per_actuator))
}

fn lesion_matrices(
    labels: &[String],
    intact: &Trains,
    lesions: &[Trains],
    tau: f64,
) -> LesionMatrices {
    let square = |name: &str, description: &str, value: &dyn Fn(&Trains, usize) -> f64| {
        LabelledMatrix::square(
            name,
            description,
            LESION_AXES,
            labels,
            |lesioned, affected| value(&lesions[lesioned], affected),
        )
    };
    let input_mad = square(
        "input_mad",
        "mean absolute difference of the affected network's inputs (as fed to it) against \
         the intact run, over control updates and inputs",
        &|run, affected| {
            mean_absolute_difference(&run.inputs_of(affected), &intact.inputs_of(affected))
        },
    );
    let output_mad = square(
        "output_mad",
        "mean absolute difference of the action sent to the affected actuator against the \
         intact run, over control updates",
        &|run, affected| {
            mean_absolute_difference(&run.actions_of(affected), &intact.actions_of(affected))
        },
    );
    if !intact.has_spikes() {
        return LesionMatrices {
            input_mad,
            output_mad,
            spike_difference: None,
            neuron_spike_difference: None,
            van_rossum: None,
        };
    }
    let spike_difference = square(
        "spike_difference",
        "fraction of control updates at which the affected network's output spike differs \
         from the intact run",
        &|run, affected| {
            spike_difference_fraction(
                &run.output_spikes(affected),
                &intact.output_spikes(affected),
            )
        },
    );
    let neuron_spike_difference = square(
        "neuron_spike_difference",
        "fraction of (control update, neuron) pairs, over all the affected network's neurons \
         (hidden and output), whose spike differs from the intact run",
        &|run, affected| {
            let neurons = intact.neurons_per_actuator;
            let total: f64 = (0..neurons)
                .map(|neuron| {
                    spike_difference_fraction(
                        &run.neuron_spikes(affected, neuron),
                        &intact.neuron_spikes(affected, neuron),
                    )
                })
                .sum();
            total / neurons as f64
        },
    );
    let van_rossum = square(
        "van_rossum",
        &format!(
            "van Rossum distance between the affected network's output spike trains in the \
             lesioned and the intact run, tau = {tau} control updates"
        ),
        &|run, affected| {
            van_rossum_distance(
                &run.output_spikes(affected),
                &intact.output_spikes(affected),
                tau,
            )
        },
    );
    LesionMatrices {
        input_mad,
        output_mad,
        spike_difference: Some(spike_difference),
        neuron_spike_difference: Some(neuron_spike_difference),
        van_rossum: Some(van_rossum),
    }
}

fn summarise(
    run: &StudyRun,
    intact: &StudyRun,
    trains: &Trains,
    lesioned: Option<usize>,
) -> RunSummary {
    let fitness = run.outcome.fitness;
    let identical_to_intact =
        run.record == intact.record && fitness.to_bits() == intact.outcome.fitness.to_bits();
    let output_spike_counts = trains.has_spikes().then(|| {
        (0..trains.actuator_count)
            .map(|actuator| {
                trains
                    .output_spikes(actuator)
                    .iter()
                    .filter(|&&s| s)
                    .count()
            })
            .collect()
    });
    RunSummary {
        lesioned: lesioned.map(actuator_label),
        held_action: run.held_action,
        fitness,
        fitness_change: if lesioned.is_some() {
            fitness - intact.outcome.fitness
        } else {
            0.0
        },
        displacement: run.outcome.displacement,
        control_updates: trains.updates,
        diverged: matches!(
            run.outcome.termination,
            Termination::NonFinitePosition { .. }
        ),
        identical_to_intact,
        output_spike_counts,
    }
}

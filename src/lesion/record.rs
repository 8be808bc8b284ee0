//! A lesion study in the recording: every matrix as a labelled tensor and table, and the
//! intact and lesioned episodes as replays side by side.
//!
//! The replays are built from the study's own [`EpisodeRecord`]s (kept with
//! [`super::LesionSettings::keep_records`]), not re-simulated: a lesioned episode's actions
//! come from the lesion wrapper, which a plain re-evaluation of the genome would not apply.
//! A record maps to frames as in [`crate::replay`]: one frame per position row, membrane =
//! level ÷ threshold held between control updates, spike bit `n = 3·actuator + neuron`,
//! inputs at control-update steps, fitness so far = 100 − (mean x(t) − mean x(0)).

use std::sync::atomic::{AtomicBool, Ordering};

use super::matrix::LabelledMatrix;
use super::{LesionError, LesionStudy, RunSummary};
use crate::episode::{EpisodeRecord, TARGET_DISTANCE};
use crate::evaluate::Evaluator;
use crate::numeric::numpy_mean;
use crate::viz::messages::{MAX_ACTUATORS, MAX_INPUTS, MAX_NEURONS, MAX_POINTS};
use crate::viz::{paths, Frame, MatrixPlot, ReplayRecorder, VizMsg, VizSender};

/// How far a recording of a study got.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Recorded {
    /// The matrices and every replay were sent.
    Complete {
        /// Replays sent (the intact run and one per actuator).
        replays: usize,
    },
    /// `cancel` was raised: the matrices and `replays` complete replays were sent, then the
    /// replay `prefix` stopped before `step`; [`VizMsg::Interrupted`] was sent.
    Interrupted {
        /// Complete replays sent.
        replays: usize,
        /// The replay left unfinished.
        prefix: String,
        /// Its first step not sent.
        step: u64,
    },
}

/// Replay prefixes of a study over `labels` (actuator labels), in sending order:
/// `replay/intact`, then `replay/lesion_a0`, `replay/lesion_a1`, …
pub fn replay_prefixes(labels: &[String]) -> Vec<String> {
    std::iter::once(paths::replay_of_file(paths::INTACT))
        .chain(labels.iter().map(|label| paths::replay_of_lesion(label)))
        .collect()
}

/// The message of one matrix.
pub fn matrix_message(matrix: &LabelledMatrix) -> VizMsg {
    VizMsg::Matrix(Box::new(MatrixPlot {
        name: matrix.name.clone(),
        description: matrix.description.clone(),
        row_axis: matrix.row_axis.clone(),
        column_axis: matrix.column_axis.clone(),
        row_labels: matrix.row_labels.clone(),
        column_labels: matrix.column_labels.clone(),
        values: matrix.values.clone(),
    }))
}

/// Sends every matrix of `study` (the lesion matrices, then the transfer entropy), then the
/// intact and every lesioned episode as replays under [`replay_prefixes`]. `every` thins the
/// per-step rows (spikes and inputs are always kept). `cancel` is checked before every frame.
///
/// The study must have been run with `keep_records`; without records only the matrices are
/// sent.
pub fn record_study(
    sender: &VizSender,
    evaluator: &Evaluator,
    study: &LesionStudy,
    every: u32,
    cancel: &AtomicBool,
) -> Result<Recorded, LesionError> {
    for matrix in study
        .matrices
        .all()
        .into_iter()
        .chain(study.transfer_entropy.iter())
    {
        sender.send(matrix_message(matrix))?;
    }
    let Some(records) = &study.records else {
        return Ok(Recorded::Complete { replays: 0 });
    };
    let runs = std::iter::once((&records.intact, &study.intact))
        .chain(records.lesioned.iter().zip(&study.lesions));
    let mut sent = 0;
    for (prefix, (record, summary)) in replay_prefixes(&study.labels).into_iter().zip(runs) {
        if let Some(step) = send_record(sender, evaluator, &prefix, record, summary, every, cancel)?
        {
            sender.send(VizMsg::Interrupted {
                generation: 0,
                step: Some(step),
            })?;
            return Ok(Recorded::Interrupted {
                replays: sent,
                prefix,
                step,
            });
        }
        sent += 1;
    }
    Ok(Recorded::Complete { replays: sent })
}

/// Sends one stored episode as a replay under `prefix`: its start, one frame per position
/// row and its end. Returns the first step not sent if `cancel` was raised (the replay is
/// left open), else `None`.
fn send_record(
    sender: &VizSender,
    evaluator: &Evaluator,
    prefix: &str,
    record: &EpisodeRecord,
    summary: &RunSummary,
    every: u32,
    cancel: &AtomicBool,
) -> Result<Option<u64>, LesionError> {
    let neurons = record.neurons_per_actuator * record.actuator_count;
    if record.point_count > MAX_POINTS
        || record.actuator_count > MAX_ACTUATORS
        || neurons > MAX_NEURONS
        || record.inputs_per_actuator > MAX_INPUTS
    {
        return Err(LesionError::TooLargeToRecord {
            points: record.point_count,
            actuators: record.actuator_count,
            neurons: record.neurons_per_actuator,
            inputs: record.inputs_per_actuator,
        });
    }
    let sim = evaluator.simulation();
    let replay = ReplayRecorder::start(sender, prefix, 0, every, &sim, record.inputs_per_actuator)?;
    let id = replay.id();
    let initial_mean = numpy_mean(record.positions(0).0);
    let action_rows = record.actions.len() / record.actuator_count.max(1);
    let mut update = 0;
    let mut membrane = [0.0f32; MAX_NEURONS];
    let rows = record.position_rows();
    for t in 0..rows {
        if cancel.load(Ordering::Relaxed) {
            return Ok(Some(t as u64));
        }
        let mut frame = Box::new(Frame::new(id, t as u64));
        let (xs, ys) = record.positions(t);
        for ((slot, &x), &y) in frame.pos.iter_mut().zip(xs).zip(ys) {
            *slot = [x as f32, y as f32];
        }
        // The last position row has no step after it: it shows the last action in force.
        if let Some(last) = action_rows.checked_sub(1) {
            for (slot, &a) in frame.target.iter_mut().zip(record.action(t.min(last))) {
                *slot = a as f32;
            }
        }
        for (slot, &l) in frame.length.iter_mut().zip(record.lengths(t)) {
            *slot = l as f32;
        }
        if record.control_steps.get(update) == Some(&t) {
            write_update(record, update, &mut frame, &mut membrane);
            update += 1;
        }
        frame.membrane = membrane;
        frame.fitness = TARGET_DISTANCE - (numpy_mean(xs) - initial_mean);
        sender.send(VizMsg::Frame(frame))?;
    }
    replay.end(
        summary.fitness,
        summary.displacement,
        rows.saturating_sub(1) as u64,
        None,
    )?;
    Ok(None)
}

/// Spikes, inputs and membrane levels (÷ threshold) of control update `update`.
fn write_update(
    record: &EpisodeRecord,
    update: usize,
    frame: &mut Frame,
    membrane: &mut [f32; MAX_NEURONS],
) {
    if record.neurons_per_actuator > 0 {
        let spikes = record.spikes_at(update);
        let levels = record.levels_at(update);
        let thresholds = record.thresholds_at(update);
        for n in 0..spikes.len() {
            if spikes[n] == 1.0 {
                frame.spikes |= 1 << n;
            }
            membrane[n] = if thresholds[n] > 0.0 {
                (levels[n] / thresholds[n]) as f32
            } else {
                f32::NAN
            };
        }
    }
    if record.inputs_per_actuator > 0 {
        let mut inputs = [[0.0f32; MAX_INPUTS]; MAX_ACTUATORS];
        for (row, values) in inputs.iter_mut().zip(
            record
                .fed_inputs_at(update)
                .chunks(record.inputs_per_actuator),
        ) {
            for (slot, &v) in row.iter_mut().zip(values) {
                *slot = v as f32;
            }
        }
        frame.inputs = Some(inputs);
    }
}

//! A lesion study in the recording: every matrix as a labelled tensor and table, and the
//! intact and lesioned episodes as replays side by side.
//!
//! The replays are built from the study's own
//! [`EpisodeRecord`](spikewalk_engine::episode::EpisodeRecord)s (kept with
//! [`spikewalk_engine::lesion::LesionSettings::keep_records`]), not re-simulated: a lesioned episode's actions
//! come from the lesion wrapper, which a plain re-evaluation of the genome would not apply.
//! Records become frames through [`crate::replay::send_record`], as every replay does.

use std::sync::atomic::AtomicBool;

use crate::replay::{send_record, RecordedEpisode, ReplayError};
use crate::{paths, MatrixPlot, VizMsg, VizSender};
use spikewalk_engine::evaluate::Evaluator;
use spikewalk_engine::lesion::{LabelledMatrix, LesionStudy};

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
) -> Result<Recorded, ReplayError> {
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
        let result = RecordedEpisode {
            fitness: summary.fitness,
            displacement: summary.displacement,
            evaluated_fitness: None,
        };
        let stopped = send_record(
            sender, evaluator, &prefix, 0, record, &result, every, cancel,
        )?;
        if let Some(step) = stopped {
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

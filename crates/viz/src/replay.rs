//! Replays: re-simulate a genome with a full per-step record and send it to the recorder as
//! plain frames (the logging thread turns them into Rerun rows; docs/recording.md §2.2).

use std::sync::atomic::{AtomicBool, Ordering};

use crate::{FrameMut, ReplayRecorder, VizError, VizSender};
use spikewalk_engine::episode::{EpisodeOutcome, EpisodeRecord};
use spikewalk_engine::evaluate::{EvaluateError, Evaluator, Job};

/// Why a replay failed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The genome could not be evaluated.
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    /// The recording failed.
    #[error(transparent)]
    Viz(#[from] VizError),
}

/// One replay to record: which genome, under which prefix.
#[derive(Debug, Clone)]
pub struct ReplayRequest {
    /// Entity prefix, e.g. from [`crate::paths::replay_of_generation`].
    pub prefix: String,
    /// The generation the genome comes from (0 when unknown).
    pub generation: u64,
    /// The genes.
    pub genome: Vec<f64>,
    /// The fitness recorded when the genome was evaluated, to check the replay against.
    pub evaluated_fitness: Option<f64>,
}

/// Re-simulates `request.genome`, sends its start, one frame per step (`every` thins the
/// logged per-step rows; spikes are always kept) and its end. The frames go out while the
/// episode runs, so the logger works alongside the simulation. Returns the episode outcome,
/// or `None` when `cancel` was raised (checked before every step and every frame: the
/// frames made so far are sent and the replay is left open).
pub fn record_replay(
    sender: &VizSender,
    evaluator: &Evaluator,
    request: &ReplayRequest,
    every: u32,
    cancel: &AtomicBool,
) -> Result<Option<EpisodeOutcome>, ReplayError> {
    let mut stream = FrameStream::new(
        sender,
        evaluator,
        &request.prefix,
        request.generation,
        every,
        cancel,
    );
    let mut send = |_: usize, record: &EpisodeRecord, rows: usize| stream.send(record, rows);
    let job = Job::one(&request.genome).observe(&mut send).cancel(cancel);
    let outcome = match evaluator.run(job) {
        Ok(mut outcomes) => outcomes.pop().expect("one outcome per genome"),
        Err(EvaluateError::Cancelled) => {
            stream.interrupt()?;
            return Ok(None);
        }
        Err(error) => return Err(error.into()),
    };
    let result = RecordedEpisode {
        fitness: outcome.fitness,
        displacement: outcome.displacement,
        evaluated_fitness: request.evaluated_fitness,
    };
    let record = outcome
        .record
        .as_ref()
        .expect("an observed job keeps the record");
    let stopped = stream.finish(record, &result)?;
    Ok(stopped.is_none().then_some(outcome))
}

/// The results a replay ends with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordedEpisode {
    /// Fitness of the episode.
    pub fitness: f64,
    /// Its displacement (voxels).
    pub displacement: f64,
    /// The fitness found when the genome was evaluated, if known: the logger warns when
    /// the episode does not reproduce it bit for bit.
    pub evaluated_fitness: Option<f64>,
}

/// Sends a stored episode record as a replay under `prefix`: its start (with the world of
/// `evaluator`), one frame per position row and its end (see `FrameStream` for how rows
/// become frames). Returns the first step not sent when `cancel` was raised (the replay is
/// left open).
#[allow(clippy::too_many_arguments)]
pub fn send_record(
    sender: &VizSender,
    evaluator: &Evaluator,
    prefix: &str,
    generation: u64,
    record: &EpisodeRecord,
    result: &RecordedEpisode,
    every: u32,
    cancel: &AtomicBool,
) -> Result<Option<u64>, ReplayError> {
    FrameStream::new(sender, evaluator, prefix, generation, every, cancel).finish(record, result)
}

/// Turns the rows of an episode record into replay frames, as they become complete. A row
/// maps to a frame as: the robot's points; the action in force; actuator lengths; at
/// control-update steps the spikes (bit `n = neurons·actuator + neuron`) and the fed
/// inputs; membrane = level ÷ threshold, held between updates; the fitness so far the
/// task scored for the row. The replay starts with the first row. Frames go to the
/// channel in blocks of [`crate::FRAME_BLOCK`], reused, so any robot records without
/// an allocation per frame. A failure or a raised `cancel` stops the sending;
/// [`FrameStream::finish`] sends the frames already made and reports it. Nothing is made
/// for a sender that records nothing.
struct FrameStream<'a> {
    sender: &'a VizSender,
    evaluator: &'a Evaluator,
    prefix: &'a str,
    generation: u64,
    every: u32,
    cancel: &'a AtomicBool,
    /// The replay, once its first row has been seen.
    replay: Option<ReplayRecorder>,
    /// Rows made into frames so far.
    sent: usize,
    /// Control updates met so far.
    update: usize,
    /// Membrane levels ÷ threshold of the last control update, held between updates.
    membrane: Vec<f32>,
    /// The first step not sent because `cancel` was raised.
    stopped: Option<u64>,
    error: Option<ReplayError>,
}

impl<'a> FrameStream<'a> {
    fn new(
        sender: &'a VizSender,
        evaluator: &'a Evaluator,
        prefix: &'a str,
        generation: u64,
        every: u32,
        cancel: &'a AtomicBool,
    ) -> Self {
        FrameStream {
            sender,
            evaluator,
            prefix,
            generation,
            every,
            cancel,
            replay: None,
            sent: 0,
            update: 0,
            membrane: Vec::new(),
            stopped: None,
            error: None,
        }
    }

    /// Sends the frames of rows `sent..rows` of `record`.
    fn send(&mut self, record: &EpisodeRecord, rows: usize) {
        if self.stopped.is_some() || self.error.is_some() {
            return;
        }
        if let Err(e) = self.try_send(record, rows) {
            self.error = Some(e);
        }
    }

    fn try_send(&mut self, record: &EpisodeRecord, rows: usize) -> Result<(), ReplayError> {
        if !self.sender.is_enabled() {
            return Ok(());
        }
        if self.replay.is_none() && rows > 0 {
            self.start(record)?;
        }
        let Some(replay) = &mut self.replay else {
            return Ok(());
        };
        let action_rows = record.actions.len() / record.actuator_count.max(1);
        for t in self.sent..rows {
            if self.cancel.load(Ordering::Relaxed) {
                self.stopped = Some(t as u64);
                return Ok(());
            }
            let mut frame = replay.next_frame(t as u64)?;
            let (xs, ys) = record.positions(t);
            frame.set_positions(xs, ys);
            // The last position row has no step after it: it shows the last action in force.
            if let Some(last) = action_rows.checked_sub(1) {
                for (slot, &a) in frame
                    .target_mut()
                    .iter_mut()
                    .zip(record.action(t.min(last)))
                {
                    *slot = a as f32;
                }
            }
            for (slot, &l) in frame.length_mut().iter_mut().zip(record.lengths(t)) {
                *slot = l as f32;
            }
            if record.control_steps.get(self.update) == Some(&t) {
                write_update(record, self.update, &mut frame, &mut self.membrane);
                self.update += 1;
            }
            frame.membrane_mut().copy_from_slice(&self.membrane);
            frame.set_fitness(record.fitness[t]);
            self.sent = t + 1;
        }
        Ok(())
    }

    /// Announces the replay, sized by the record's first row.
    fn start(&mut self, record: &EpisodeRecord) -> Result<(), ReplayError> {
        let replay = ReplayRecorder::start(
            self.sender,
            self.prefix,
            self.generation,
            self.every,
            self.evaluator.model(),
            record.inputs_per_actuator,
            record.neurons_per_actuator,
        )?;
        self.membrane = vec![0.0; replay.layout().neurons()];
        self.replay = Some(replay);
        Ok(())
    }

    /// Sends the frames already made, for an episode given up on before its end: the
    /// replay is left open. Returns the first step not sent.
    fn interrupt(mut self) -> Result<u64, ReplayError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        if let Some(replay) = &mut self.replay {
            replay.flush()?;
        }
        Ok(self.stopped.unwrap_or(self.sent as u64))
    }

    /// Sends what is left of `record` and the replay's end; returns the first step not sent
    /// when `cancel` was raised (the replay is left open), or the error that stopped it.
    fn finish(
        mut self,
        record: &EpisodeRecord,
        result: &RecordedEpisode,
    ) -> Result<Option<u64>, ReplayError> {
        self.send(record, record.position_rows());
        if let Some(e) = self.error {
            return Err(e);
        }
        // The frames made before a raised `cancel` belong to the replay too.
        if let Some(replay) = &mut self.replay {
            replay.flush()?;
        }
        if self.stopped.is_some() {
            return Ok(self.stopped);
        }
        let rows = record.position_rows();
        if let Some(replay) = self.replay {
            replay.end(
                result.fitness,
                result.displacement,
                rows.saturating_sub(1) as u64,
                result.evaluated_fitness,
            )?;
        }
        Ok(None)
    }
}

/// Spikes, inputs and membrane levels (÷ threshold) of control update `update`.
fn write_update(
    record: &EpisodeRecord,
    update: usize,
    frame: &mut FrameMut<'_>,
    membrane: &mut [f32],
) {
    if record.neurons_per_actuator > 0 {
        let spikes = record.spikes_at(update);
        let levels = record.levels_at(update);
        let thresholds = record.thresholds_at(update);
        for (n, slot) in membrane.iter_mut().enumerate().take(spikes.len()) {
            frame.set_spiked(n, spikes[n] == 1.0);
            *slot = if thresholds[n] > 0.0 {
                (levels[n] / thresholds[n]) as f32
            } else {
                f32::NAN
            };
        }
    }
    if record.inputs_per_actuator > 0 {
        let fed = record.fed_inputs_at(update);
        for (slot, &v) in frame.inputs_mut().iter_mut().zip(fed) {
            *slot = v as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{VizMsg, FRAME_BLOCK};
    use spikewalk_engine::config::Config;

    fn frame_steps(msgs: &[VizMsg]) -> Vec<u64> {
        msgs.iter()
            .flat_map(|msg| match msg {
                VizMsg::Frames(block) => block.frames().map(|f| f.step()).collect(),
                _ => Vec::new(),
            })
            .collect()
    }

    #[test]
    fn frames_go_out_in_bursts_and_a_cancel_still_sends_the_frames_made_before_it() {
        let mut config = Config::builtin("paper").expect("the paper preset exists");
        config.steps = 80;
        let evaluator = Evaluator::new(&config).expect("the paper preset builds");
        let genome = vec![0.5; evaluator.genome_len()];
        let outcome = evaluator
            .run(Job::one(&genome).record())
            .expect("the episode runs")
            .remove(0);
        let record = outcome.record.as_ref().expect("asked for the record");
        let (sender, take) = crate::capture();
        let cancel = AtomicBool::new(false);
        let mut stream = FrameStream::new(&sender, &evaluator, "replay/test", 0, 1, &cancel);

        stream.send(record, FRAME_BLOCK + 13);
        let first = take();
        assert!(matches!(first.first(), Some(VizMsg::ReplayStart { .. })));
        let burst: Vec<u64> = (0..FRAME_BLOCK as u64).collect();
        assert_eq!(frame_steps(&first), burst, "one full block, the rest held");

        cancel.store(true, Ordering::Relaxed);
        stream.send(record, FRAME_BLOCK + 20);
        let result = RecordedEpisode {
            fitness: outcome.fitness,
            displacement: outcome.displacement,
            evaluated_fitness: None,
        };
        let stopped = stream.finish(record, &result).expect("sending works");
        let stop = (FRAME_BLOCK + 13) as u64;
        assert_eq!(stopped, Some(stop), "stopped at the first frame not made");
        let rest = take();
        let held: Vec<u64> = (FRAME_BLOCK as u64..stop).collect();
        assert_eq!(
            frame_steps(&rest),
            held,
            "the held frames are sent, in order"
        );
        assert!(
            !rest
                .iter()
                .any(|msg| matches!(msg, VizMsg::ReplayEnd { .. })),
            "a cancelled replay is left open"
        );
    }
}

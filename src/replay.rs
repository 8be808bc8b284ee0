//! Replays: re-simulate a genome with a full per-step record and send it to the recorder as
//! plain frames (the logging thread turns them into Rerun rows; spec recording.md §2b).

use std::sync::atomic::{AtomicBool, Ordering};

use crate::episode::{EpisodeOutcome, EpisodeRecord, TARGET_DISTANCE};
use crate::evaluate::{EvaluateError, Evaluator};
use crate::numeric::numpy_mean;
use crate::viz::messages::{MAX_ACTUATORS, MAX_INPUTS, MAX_NEURONS, MAX_POINTS};
use crate::viz::{Frame, ReplayRecorder, VizError, VizMsg, VizSender};

/// Why a replay failed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The genome could not be evaluated.
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    /// The recording failed.
    #[error(transparent)]
    Viz(#[from] VizError),
    /// The robot is larger than a replay frame holds.
    #[error(
        "replay frames hold at most {MAX_POINTS} points, {MAX_ACTUATORS} actuators, \
         {MAX_NEURONS} neurons and {MAX_INPUTS} inputs per network; this robot has {points} \
         points, {actuators} actuators, {neurons} neurons per network and {inputs} inputs"
    )]
    TooLarge {
        /// Robot points.
        points: usize,
        /// Actuators.
        actuators: usize,
        /// Neurons per network.
        neurons: usize,
        /// Inputs per network.
        inputs: usize,
    },
}

/// One replay to record: which genome, under which prefix.
#[derive(Debug, Clone)]
pub struct ReplayRequest {
    /// Entity prefix, e.g. from [`crate::viz::paths::replay_of_generation`].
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
/// or `None` when `cancel` was raised (checked between frames; the replay is left open).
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
    let outcome = evaluator.evaluate_observed(&request.genome, &mut |record, rows| {
        stream.send(record, rows)
    })?;
    let result = RecordedEpisode {
        fitness: outcome.fitness,
        displacement: outcome.displacement,
        evaluated_fitness: request.evaluated_fitness,
    };
    let record = outcome
        .record
        .as_ref()
        .expect("evaluate_observed keeps the record");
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
/// `evaluator`), one frame per position row and its end (see [`FrameStream`] for how rows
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
/// inputs; membrane = level ÷ threshold, held between updates; fitness so far =
/// 100 − (mean x(t) − mean x(0)). The replay starts with the first row. A failure or a
/// raised `cancel` stops the sending; [`FrameStream::finish`] reports it.
struct FrameStream<'a> {
    sender: &'a VizSender,
    evaluator: &'a Evaluator,
    prefix: &'a str,
    generation: u64,
    every: u32,
    cancel: &'a AtomicBool,
    /// The replay, once its first row has been seen.
    replay: Option<ReplayRecorder>,
    /// Rows sent so far.
    sent: usize,
    /// Control updates met so far.
    update: usize,
    membrane: [f32; MAX_NEURONS],
    initial_mean: f64,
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
            membrane: [0.0; MAX_NEURONS],
            initial_mean: 0.0,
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
        if self.replay.is_none() && rows > 0 {
            self.start(record)?;
        }
        let Some(replay) = &self.replay else {
            return Ok(());
        };
        let id = replay.id();
        let action_rows = record.actions.len() / record.actuator_count.max(1);
        for t in self.sent..rows {
            if self.cancel.load(Ordering::Relaxed) {
                self.stopped = Some(t as u64);
                return Ok(());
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
            if record.control_steps.get(self.update) == Some(&t) {
                write_update(record, self.update, &mut frame, &mut self.membrane);
                self.update += 1;
            }
            frame.membrane = self.membrane;
            frame.fitness = TARGET_DISTANCE - (numpy_mean(xs) - self.initial_mean);
            self.sender.send(VizMsg::Frame(frame))?;
            self.sent = t + 1;
        }
        Ok(())
    }

    /// Announces the replay, sized by the record's first row.
    fn start(&mut self, record: &EpisodeRecord) -> Result<(), ReplayError> {
        let too_large = record.point_count > MAX_POINTS
            || record.actuator_count > MAX_ACTUATORS
            || record.neurons_per_actuator * record.actuator_count > MAX_NEURONS
            || record.inputs_per_actuator > MAX_INPUTS;
        if too_large {
            return Err(ReplayError::TooLarge {
                points: record.point_count,
                actuators: record.actuator_count,
                neurons: record.neurons_per_actuator,
                inputs: record.inputs_per_actuator,
            });
        }
        let sim = self.evaluator.simulation();
        self.replay = Some(ReplayRecorder::start(
            self.sender,
            self.prefix,
            self.generation,
            self.every,
            &sim,
            record.inputs_per_actuator,
        )?);
        self.initial_mean = numpy_mean(record.positions(0).0);
        Ok(())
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
        let fed = record.fed_inputs_at(update);
        let mut inputs = [[0.0f32; MAX_INPUTS]; MAX_ACTUATORS];
        for (a, row) in fed.chunks(record.inputs_per_actuator).enumerate() {
            for (slot, &v) in inputs[a].iter_mut().zip(row) {
                *slot = v as f32;
            }
        }
        frame.inputs = Some(inputs);
    }
}

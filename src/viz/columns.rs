//! A replay's rows, buffered per entity and sent as columns (`send_columns`,
//! docs/recording.md §5): one chunk per entity per batch instead of one `log` call per
//! entity per frame. A frame has about 50 entities, and a `log` call costs microseconds, so
//! logging replays row by row made recording take longer than the replay itself.
//!
//! The rows are the same as row-by-row logging would give: the same entities, steps,
//! values and styles (the voxels' and masses' constant radii and colours are one value
//! per row). Only the chunking differs.

use std::iter;

use rerun::{Color, LineStrips2D, Points2D, RecordingStream, Scalars, SerializationError};

use super::paths::{self, ReplayPaths};
use super::VizError;

/// The rows of one replay that have not been sent yet.
pub(crate) struct ReplayColumns {
    /// Frames buffered since the last send (drawn or not).
    frames: usize,
    /// Steps of the drawn frames (every `every`-th).
    steps: Vec<i64>,
    voxels_per_frame: usize,
    strips: Vec<[[f32; 2]; 5]>,
    strip_colors: Vec<Color>,
    points_per_frame: usize,
    masses: Vec<[f32; 2]>,
    mean_x: Vec<f64>,
    fitness: Vec<f64>,
    /// `[actuator]` → one value per drawn frame.
    target: Vec<Vec<f64>>,
    length: Vec<Vec<f64>>,
    /// `[global neuron]` → one value per drawn frame.
    membrane: Vec<Vec<f64>>,
    /// `[global neuron]` → the steps it spiked at.
    spike_steps: Vec<Vec<i64>>,
    /// Steps at which the networks' inputs were sampled.
    input_steps: Vec<i64>,
    /// `[actuator][input]` → one value per sampled step.
    inputs: Vec<Vec<Vec<f64>>>,
}

/// The styles every drawn row carries.
pub(crate) struct RowStyle {
    /// Line radius of the voxel outlines.
    pub voxel_radius: f32,
    /// Radius of the point masses.
    pub mass_radius: f32,
    /// Colour of the point masses.
    pub mass_color: Color,
}

impl ReplayColumns {
    /// Empty buffers for a robot of this shape.
    pub(crate) fn new(
        voxels: usize,
        points: usize,
        actuators: usize,
        neurons: usize,
        inputs: usize,
    ) -> Self {
        ReplayColumns {
            frames: 0,
            steps: Vec::new(),
            voxels_per_frame: voxels,
            strips: Vec::new(),
            strip_colors: Vec::new(),
            points_per_frame: points,
            masses: Vec::new(),
            mean_x: Vec::new(),
            fitness: Vec::new(),
            target: vec![Vec::new(); actuators],
            length: vec![Vec::new(); actuators],
            membrane: vec![Vec::new(); neurons],
            spike_steps: vec![Vec::new(); neurons],
            input_steps: Vec::new(),
            inputs: vec![vec![Vec::new(); inputs]; actuators],
        }
    }

    /// Frames buffered since the last [`send`](Self::send).
    pub(crate) fn frames(&self) -> usize {
        self.frames
    }

    /// Counts one more frame.
    pub(crate) fn count_frame(&mut self) {
        self.frames += 1;
    }

    /// A drawn frame at `step`: voxel outlines with their colours, point masses (already
    /// flipped for the viewer's y-down axes), mean x, fitness so far, and per actuator
    /// target and length, per neuron the membrane level.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn push_drawn(
        &mut self,
        step: i64,
        strips: &[[[f32; 2]; 5]],
        strip_colors: &[Color],
        masses: impl Iterator<Item = [f32; 2]>,
        (mean_x, fitness): (f64, f64),
        (target, length): (&[f32], &[f32]),
        membrane: &[f32],
    ) {
        self.steps.push(step);
        self.strips
            .extend_from_slice(&strips[..self.voxels_per_frame]);
        self.strip_colors
            .extend_from_slice(&strip_colors[..self.voxels_per_frame]);
        let before = self.masses.len();
        self.masses.extend(masses.take(self.points_per_frame));
        debug_assert_eq!(self.masses.len() - before, self.points_per_frame);
        self.mean_x.push(mean_x);
        self.fitness.push(fitness);
        for (column, &value) in self.target.iter_mut().zip(target) {
            column.push(f64::from(value));
        }
        for (column, &value) in self.length.iter_mut().zip(length) {
            column.push(f64::from(value));
        }
        for (column, &value) in self.membrane.iter_mut().zip(membrane) {
            column.push(f64::from(value));
        }
    }

    /// Global neuron `neuron` spiked at `step`.
    pub(crate) fn push_spike(&mut self, neuron: usize, step: i64) {
        self.spike_steps[neuron].push(step);
    }

    /// The networks' inputs sampled at `step`, `[actuator][input]`.
    pub(crate) fn push_inputs<'a>(&mut self, step: i64, values: impl Iterator<Item = &'a [f32]>) {
        self.input_steps.push(step);
        for (columns, values) in self.inputs.iter_mut().zip(values) {
            for (column, &value) in columns.iter_mut().zip(values) {
                column.push(f64::from(value));
            }
        }
    }

    /// Sends everything buffered, one chunk per entity, and empties the buffers.
    pub(crate) fn send(
        &mut self,
        rec: &RecordingStream,
        paths: &ReplayPaths,
        style: &RowStyle,
    ) -> Result<(), VizError> {
        let drawn = self.steps.len();
        if drawn > 0 {
            let time = || rerun::TimeColumn::new_sequence(paths::STEP, self.steps.iter().copied());
            let strips = LineStrips2D::new(self.strips.drain(..))
                .with_colors(self.strip_colors.drain(..))
                .columns(iter::repeat_n(self.voxels_per_frame, drawn))
                .map_err(serialization)?;
            let radii = LineStrips2D::update_fields()
                .with_radii(iter::repeat_n(style.voxel_radius, drawn))
                .columns_of_unit_batches()
                .map_err(serialization)?;
            rec.send_columns(paths.voxels.as_str(), [time()], strips.chain(radii))?;
            let positions = Points2D::new(self.masses.drain(..))
                .columns(iter::repeat_n(self.points_per_frame, drawn))
                .map_err(serialization)?;
            let looks = Points2D::update_fields()
                .with_radii(iter::repeat_n(style.mass_radius, drawn))
                .with_colors(iter::repeat_n(style.mass_color, drawn))
                .columns_of_unit_batches()
                .map_err(serialization)?;
            rec.send_columns(paths.masses.as_str(), [time()], positions.chain(looks))?;
            send_scalars(rec, &paths.mean_x, time(), &mut self.mean_x)?;
            send_scalars(rec, &paths.fitness, time(), &mut self.fitness)?;
            for (path, values) in paths.target.iter().zip(&mut self.target) {
                send_scalars(rec, path, time(), values)?;
            }
            for (path, values) in paths.length.iter().zip(&mut self.length) {
                send_scalars(rec, path, time(), values)?;
            }
            for (path, values) in paths.membrane.iter().zip(&mut self.membrane) {
                send_scalars(rec, path, time(), values)?;
            }
            self.steps.clear();
        }
        // A raster row's value is the neuron's global index.
        for (n, (path, steps)) in paths.spikes.iter().zip(&mut self.spike_steps).enumerate() {
            if !steps.is_empty() {
                let time = rerun::TimeColumn::new_sequence(paths::STEP, steps.drain(..));
                let mut values = vec![n as f64; time.num_rows()];
                send_scalars(rec, path, time, &mut values)?;
            }
        }
        if !self.input_steps.is_empty() {
            let time =
                || rerun::TimeColumn::new_sequence(paths::STEP, self.input_steps.iter().copied());
            for (paths, columns) in paths.inputs.iter().zip(&mut self.inputs) {
                for (path, values) in paths.iter().zip(columns) {
                    send_scalars(rec, path, time(), values)?;
                }
            }
            self.input_steps.clear();
        }
        self.frames = 0;
        Ok(())
    }
}

/// One scalar per time point of `time`, as one chunk of `path`; empties `values`.
fn send_scalars(
    rec: &RecordingStream,
    path: &str,
    time: rerun::TimeColumn,
    values: &mut Vec<f64>,
) -> Result<(), VizError> {
    let column = Scalars::new(values.drain(..))
        .columns_of_unit_batches()
        .map_err(serialization)?;
    rec.send_columns(path, [time], column)?;
    Ok(())
}

fn serialization(e: SerializationError) -> VizError {
    VizError::Log(e.into())
}

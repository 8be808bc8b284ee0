//! A replay's rows, buffered per entity and sent as columns (`send_columns`,
//! docs/recording.md §5): one chunk per entity per batch instead of one `log` call per entity per frame.
//! A frame has dozens of entities: logged row by row, recording a replay took longer than the
//! replay itself (docs/performance.md §6).
//!
//! The rows are the same as row-by-row logging would give: the same entities, steps,
//! values and styles. Only the chunking differs.

use std::iter;

use rerun::{Color, Mesh3D, Points3D, RecordingStream, Scalars, SerializationError, Transform3D};

use super::paths::{self, ReplayPaths};
use super::VizError;

/// The rows of one replay that have not been sent yet.
pub(crate) struct ReplayColumns {
    /// Frames buffered since the last send (drawn or not).
    frames: usize,
    /// Steps of the drawn frames (every `every`-th).
    steps: Vec<i64>,
    /// Vertices of the robot's body per drawn frame (4 per voxel).
    vertices_per_frame: usize,
    vertices: Vec<[f32; 3]>,
    vertex_colors: Vec<Color>,
    /// Where the camera is per drawn frame.
    camera: Vec<[f32; 3]>,
    /// Point masses per drawn frame, 0 when they are not drawn.
    points_per_frame: usize,
    masses: Vec<[f32; 3]>,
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
    /// Radius of the point masses.
    pub mass_radius: f32,
    /// Colour of the point masses.
    pub mass_color: Color,
}

/// One drawn frame's robot: its body's vertices and colours, the camera, the masses.
pub(crate) struct DrawnRobot<'a, M> {
    /// Four vertices per voxel.
    pub vertices: &'a [[f32; 3]],
    /// One colour per vertex.
    pub colors: &'a [Color],
    /// Where the camera is.
    pub camera: [f32; 3],
    /// The point masses (nothing when they are not drawn).
    pub masses: M,
}

impl ReplayColumns {
    /// Empty buffers for a robot of this shape; `points` is 0 when masses are not drawn.
    pub(crate) fn new(
        vertices: usize,
        points: usize,
        actuators: usize,
        neurons: usize,
        inputs: usize,
    ) -> Self {
        ReplayColumns {
            frames: 0,
            steps: Vec::new(),
            vertices_per_frame: vertices,
            vertices: Vec::new(),
            vertex_colors: Vec::new(),
            camera: Vec::new(),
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

    /// A drawn frame at `step`: the robot (body, camera, masses), mean x, fitness so far,
    /// and per actuator target and length, per neuron the membrane level.
    pub(crate) fn push_drawn<M: Iterator<Item = [f32; 3]>>(
        &mut self,
        step: i64,
        robot: DrawnRobot<'_, M>,
        (mean_x, fitness): (f64, f64),
        (target, length): (&[f32], &[f32]),
        membrane: &[f32],
    ) {
        self.steps.push(step);
        self.vertices
            .extend_from_slice(&robot.vertices[..self.vertices_per_frame]);
        self.vertex_colors
            .extend_from_slice(&robot.colors[..self.vertices_per_frame]);
        self.camera.push(robot.camera);
        let before = self.masses.len();
        self.masses.extend(robot.masses.take(self.points_per_frame));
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

    /// Sends everything buffered, one chunk per entity, and empties the buffers. With
    /// `generation`, the drawn robot (body, camera, masses) is also placed at that
    /// generation, so that an evolution's dashboard, on the `generation` timeline, shows
    /// the replayed robot where its episode ended.
    pub(crate) fn send(
        &mut self,
        rec: &RecordingStream,
        paths: &ReplayPaths,
        style: &RowStyle,
        generation: Option<i64>,
    ) -> Result<(), VizError> {
        let drawn = self.steps.len();
        if drawn > 0 {
            let time = || rerun::TimeColumn::new_sequence(paths::STEP, self.steps.iter().copied());
            let robot_time = || {
                let step = time();
                let generation = generation.map(|g| {
                    rerun::TimeColumn::new_sequence(paths::GENERATION, iter::repeat_n(g, drawn))
                });
                iter::once(step).chain(generation)
            };
            let body = Mesh3D::update_fields()
                .with_vertex_positions(self.vertices.drain(..))
                .with_vertex_colors(self.vertex_colors.drain(..))
                .columns(iter::repeat_n(self.vertices_per_frame, drawn))
                .map_err(serialization)?;
            rec.send_columns(paths.body.as_str(), robot_time(), body)?;
            let camera = Transform3D::update_fields()
                .with_many_translation(self.camera.drain(..))
                .columns_of_unit_batches()
                .map_err(serialization)?;
            rec.send_columns(paths.camera.as_str(), robot_time(), camera)?;
            if self.points_per_frame > 0 {
                let positions = Points3D::new(self.masses.drain(..))
                    .columns(iter::repeat_n(self.points_per_frame, drawn))
                    .map_err(serialization)?;
                let looks = Points3D::update_fields()
                    .with_radii(iter::repeat_n(style.mass_radius, drawn))
                    .with_colors(iter::repeat_n(style.mass_color, drawn))
                    .columns_of_unit_batches()
                    .map_err(serialization)?;
                rec.send_columns(paths.masses.as_str(), robot_time(), positions.chain(looks))?;
            }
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

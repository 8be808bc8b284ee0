//! The per-step record of an episode: positions, actions, actuator lengths and, at every
//! control update, the controller's inputs and neurons.

use crate::control::telemetry::{self, ActuatorAxis};
use crate::control::ControlProbe;

use super::EpisodeSettings;

/// Everything that happened in an episode, step by step. Per-step arrays are flat and
/// row-major; use the accessors to read one row.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeRecord {
    /// Robot points per position row.
    pub point_count: usize,
    /// Actuators per action and length row.
    pub actuator_count: usize,
    /// x after t steps, t = 0..=steps taken, `point_count` per row.
    pub xs: Vec<f64>,
    /// y after t steps, as `xs`.
    pub ys: Vec<f64>,
    /// Action in force during step t → t + 1, `actuator_count` per row.
    pub actions: Vec<f64>,
    /// Actuator length ÷ rest length after t steps (mean of the actuated edge pair).
    pub actuator_lengths: Vec<f64>,
    /// The task's fitness so far after t steps: the fitness the episode would have if it
    /// ended there (what a replay shows step by step).
    pub fitness: Vec<f64>,
    /// Whether the self-collision abort fired in step t → t + 1.
    pub self_collision: Vec<bool>,
    /// Physics step of each control update.
    pub control_steps: Vec<usize>,
    /// Inputs per actuator in the input rows (0 for open-loop controllers).
    pub inputs_per_actuator: usize,
    /// Neurons per actuator in the neuron rows (0 for open-loop controllers).
    pub neurons_per_actuator: usize,
    /// Raw telemetry at each control update (voxel units).
    pub raw_inputs: Vec<f64>,
    /// Inputs fed to the networks at each control update (scaled or raw).
    pub fed_inputs: Vec<f64>,
    /// Spikes (0/1) of every neuron at each control update, network-major, genome order.
    pub spikes: Vec<f64>,
    /// Pre-reset membrane levels, as `spikes`.
    pub levels: Vec<f64>,
    /// Thresholds in force, as `spikes`.
    pub thresholds: Vec<f64>,
}

impl EpisodeRecord {
    pub(super) fn with_capacity(
        settings: &EpisodeSettings,
        point_count: usize,
        actuator_count: usize,
    ) -> Self {
        let rows = settings.steps + 1;
        Self {
            point_count,
            actuator_count,
            xs: Vec::with_capacity(rows * point_count),
            ys: Vec::with_capacity(rows * point_count),
            actions: Vec::with_capacity(settings.steps * actuator_count),
            actuator_lengths: Vec::with_capacity(rows * actuator_count),
            fitness: Vec::with_capacity(rows),
            self_collision: Vec::with_capacity(settings.steps),
            control_steps: Vec::with_capacity(settings.control_updates()),
            inputs_per_actuator: 0,
            neurons_per_actuator: 0,
            raw_inputs: Vec::new(),
            fed_inputs: Vec::new(),
            spikes: Vec::new(),
            levels: Vec::new(),
            thresholds: Vec::new(),
        }
    }

    /// Sizes the control-update rows after the controller has been reset.
    pub(super) fn reserve_probe_rows(&mut self, probe: ControlProbe<'_>, updates: usize) {
        self.inputs_per_actuator = probe.inputs_per_actuator;
        self.neurons_per_actuator = probe.neurons_per_actuator;
        self.raw_inputs.reserve(updates * probe.raw_inputs.len());
        self.fed_inputs.reserve(updates * probe.fed_inputs.len());
        self.spikes.reserve(updates * probe.spikes.len());
        self.levels.reserve(updates * probe.levels.len());
        self.thresholds.reserve(updates * probe.thresholds.len());
    }

    pub(super) fn push_positions(
        &mut self,
        xs: &[f64],
        ys: &[f64],
        corners: &[[usize; 4]],
        axes: &[ActuatorAxis],
        fitness: f64,
    ) {
        self.xs.extend_from_slice(xs);
        self.ys.extend_from_slice(ys);
        self.fitness.push(fitness);
        for (corners, &axis) in corners.iter().zip(axes) {
            self.actuator_lengths
                .push(telemetry::actuator_length(xs, ys, corners, axis));
        }
    }

    pub(super) fn push_update(&mut self, step: usize, probe: ControlProbe<'_>) {
        self.control_steps.push(step);
        self.raw_inputs.extend_from_slice(probe.raw_inputs);
        self.fed_inputs.extend_from_slice(probe.fed_inputs);
        self.spikes.extend_from_slice(probe.spikes);
        self.levels.extend_from_slice(probe.levels);
        self.thresholds.extend_from_slice(probe.thresholds);
    }

    /// Number of position rows (steps taken + 1).
    pub fn position_rows(&self) -> usize {
        self.xs.len() / self.point_count.max(1)
    }

    /// Positions after `t` steps.
    pub fn positions(&self, t: usize) -> (&[f64], &[f64]) {
        (
            row(&self.xs, self.point_count, t),
            row(&self.ys, self.point_count, t),
        )
    }

    /// Action in force during step `t` → `t + 1`.
    pub fn action(&self, t: usize) -> &[f64] {
        row(&self.actions, self.actuator_count, t)
    }

    /// Actuator lengths (÷ rest length) after `t` steps.
    pub fn lengths(&self, t: usize) -> &[f64] {
        row(&self.actuator_lengths, self.actuator_count, t)
    }

    /// Raw telemetry at control update `update`, all actuators.
    pub fn raw_inputs_at(&self, update: usize) -> &[f64] {
        row(&self.raw_inputs, self.input_row_width(), update)
    }

    /// Inputs fed at control update `update`, all actuators.
    pub fn fed_inputs_at(&self, update: usize) -> &[f64] {
        row(&self.fed_inputs, self.input_row_width(), update)
    }

    /// Spikes of every neuron at control update `update`.
    pub fn spikes_at(&self, update: usize) -> &[f64] {
        row(&self.spikes, self.neuron_row_width(), update)
    }

    /// Pre-reset levels of every neuron at control update `update`.
    pub fn levels_at(&self, update: usize) -> &[f64] {
        row(&self.levels, self.neuron_row_width(), update)
    }

    /// Thresholds of every neuron at control update `update`.
    pub fn thresholds_at(&self, update: usize) -> &[f64] {
        row(&self.thresholds, self.neuron_row_width(), update)
    }

    fn input_row_width(&self) -> usize {
        self.inputs_per_actuator * self.actuator_count
    }

    fn neuron_row_width(&self) -> usize {
        self.neurons_per_actuator * self.actuator_count
    }
}

/// Row `index` of a flat row-major array with rows of `width` values.
fn row(values: &[f64], width: usize, index: usize) -> &[f64] {
    &values[index * width..(index + 1) * width]
}

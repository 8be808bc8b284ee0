//! The per-actuator SNN controller (docs/control.md §3): one independent network per
//! actuator, fed by that actuator's telemetry, its output spike choosing the target length.

use std::io;

use serde::{Deserialize, Serialize};

use super::homeostasis::Homeostasis;
use super::network::{NetworkShape, SpikyNet};
use crate::control::telemetry::{self, RobotCorners};
use crate::control::{
    check_genome, check_positions, clip_action, ControlError, ControlProbe, Controller,
    GenomeLengthMismatch, REST_ACTION, SPIKE_ACTION,
};

/// Bytes of log one neuron keeps per control update with [`SnnController::keep_logs`]:
/// its level (8), whether it fired (1) and its duty (8).
pub const LOG_BYTES_PER_NEURON_UPDATE: u64 = 17;

/// Bytes the logs of an episode of `updates` control updates take, for `actuators`
/// networks of `neurons` neurons each (saturating).
pub fn log_bytes(actuators: usize, neurons: usize, updates: usize) -> u64 {
    (actuators as u64)
        .saturating_mul(neurons as u64)
        .saturating_mul(updates as u64)
        .saturating_mul(LOG_BYTES_PER_NEURON_UPDATE)
}

/// Which telemetry each actuator's network reads (docs/control.md §5.2, §5.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SnnInput {
    /// Distances from the actuator centre to the robot's top-left and bottom-right corner points.
    Corners,
    /// Distances from the actuator centre to every other actuator centre.
    AllDist,
}

impl SnnInput {
    /// Inputs per network for a robot with `actuator_count` actuators.
    pub fn input_count(self, actuator_count: usize) -> usize {
        match self {
            SnnInput::Corners => 2,
            SnnInput::AllDist => actuator_count.saturating_sub(1),
        }
    }

    /// The configuration name (`corners`, `all_dist`).
    pub fn name(self) -> &'static str {
        match self {
            SnnInput::Corners => "corners",
            SnnInput::AllDist => "all_dist",
        }
    }
}

/// Everything that shapes an SNN controller besides the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct SnnSettings {
    /// Telemetry fed to the networks.
    pub input: SnnInput,
    /// Feed `(cur − init) / init · 10 + 1` instead of raw distances.
    pub scale_inputs: bool,
    /// Hidden layer sizes of every network.
    pub hidden_sizes: Vec<usize>,
    /// Spike decay of the hidden neurons.
    pub hidden_decay: f64,
    /// Spike decay of the output neuron.
    pub output_decay: f64,
    /// Optional duty-cycle rule.
    pub homeostasis: Homeostasis,
}

impl SnnSettings {
    /// The shape of every network for a robot with `actuator_count` actuators.
    pub fn network_shape(&self, actuator_count: usize) -> Result<NetworkShape, ControlError> {
        if self.input == SnnInput::AllDist && actuator_count < 2 {
            return Err(ControlError::AllDistNeedsTwoActuators { actuator_count });
        }
        Ok(NetworkShape::new(
            self.input.input_count(actuator_count),
            &self.hidden_sizes,
        )?)
    }
}

/// One SNN per actuator; the networks share nothing but the body they move.
#[derive(Debug, Clone)]
pub struct SnnController {
    settings: SnnSettings,
    shape: NetworkShape,
    actuator_corners: Vec<[usize; 4]>,
    point_count: usize,
    networks: Vec<SpikyNet>,
    /// Chosen at reset from the initial positions; `None` until the first reset.
    robot_corners: Option<RobotCorners>,
    centres: Vec<[f64; 2]>,
    init_inputs: Vec<f64>,
    raw_inputs: Vec<f64>,
    fed_inputs: Vec<f64>,
    spikes: Vec<f64>,
    levels: Vec<f64>,
    thresholds: Vec<f64>,
}

impl SnnController {
    /// A controller for a robot with `point_count` points and the given actuators (corner
    /// point indices `[TL, TR, BL, BR]`, action order).
    pub fn new(
        actuator_corners: &[[usize; 4]],
        point_count: usize,
        settings: SnnSettings,
    ) -> Result<Self, ControlError> {
        let actuator_count = actuator_corners.len();
        if actuator_count == 0 {
            return Err(ControlError::NoActuators);
        }
        for (actuator, corners) in actuator_corners.iter().enumerate() {
            if let Some(&point) = corners.iter().find(|&&point| point >= point_count) {
                return Err(ControlError::CornerOutOfRange {
                    actuator,
                    point,
                    point_count,
                });
            }
        }
        let shape = settings.network_shape(actuator_count)?;
        let networks = (0..actuator_count)
            .map(|_| {
                SpikyNet::new(
                    &shape,
                    settings.hidden_decay,
                    settings.output_decay,
                    settings.homeostasis.clone(),
                )
            })
            .collect();
        let input_len = actuator_count * shape.input_count();
        let neuron_len = actuator_count * shape.neurons_per_network();
        Ok(Self {
            settings,
            actuator_corners: actuator_corners.to_vec(),
            point_count,
            networks,
            robot_corners: None,
            centres: vec![[0.0; 2]; actuator_count],
            init_inputs: vec![0.0; input_len],
            raw_inputs: vec![0.0; input_len],
            fed_inputs: vec![0.0; input_len],
            spikes: vec![0.0; neuron_len],
            levels: vec![0.0; neuron_len],
            thresholds: vec![0.0; neuron_len],
            shape,
        })
    }

    /// The settings the controller was built with.
    pub fn settings(&self) -> &SnnSettings {
        &self.settings
    }

    /// The shape of every network.
    pub fn shape(&self) -> &NetworkShape {
        &self.shape
    }

    /// The networks, in actuator order.
    pub fn networks(&self) -> &[SpikyNet] {
        &self.networks
    }

    /// The robot corners chosen at the last reset.
    pub fn robot_corners(&self) -> Option<RobotCorners> {
        self.robot_corners
    }

    /// The raw inputs of the undeformed robot, the reference of input scaling.
    pub fn initial_inputs(&self) -> &[f64] {
        &self.init_inputs
    }

    /// Logs every neuron's updates from now on, for [`write_logs_csv`](Self::write_logs_csv).
    /// Off by default: an episode keeps only the networks' current state, so its memory
    /// does not grow with its length. With logs it grows by
    /// [`LOG_BYTES_PER_NEURON_UPDATE`] per neuron and control update.
    pub fn keep_logs(&mut self) {
        for network in &mut self.networks {
            network.set_logging(true);
        }
    }

    /// Writes every neuron's logs in the published CSV layout (docs/control.md §11):
    /// columns `SNN, layer, neuron, log, step0, …`, rows by network, layer, neuron, then
    /// `levellog`, `firelog`, `dutycyclelog`. `stepN` is the N-th control update. Without
    /// [`keep_logs`](Self::keep_logs) before the episode, the rows have no steps.
    pub fn write_logs_csv<W: io::Write>(&self, writer: W) -> Result<(), csv::Error> {
        let updates = self.networks.first().map_or(0, SpikyNet::updates);
        let mut out = csv::Writer::from_writer(writer);
        let mut header = vec![
            "SNN".to_string(),
            "layer".into(),
            "neuron".into(),
            "log".into(),
        ];
        header.extend((0..updates).map(|update| format!("step{update}")));
        out.write_record(&header)?;
        for (network_index, network) in self.networks.iter().enumerate() {
            for (layer, neuron_index, neuron) in network.neurons() {
                let lead = [
                    network_index.to_string(),
                    layer.to_string(),
                    neuron_index.to_string(),
                ];
                let rows: [(&str, Vec<String>); 3] = [
                    (
                        "levellog",
                        neuron
                            .level_log()
                            .iter()
                            .map(|v| format!("{v:?}"))
                            .collect(),
                    ),
                    (
                        "firelog",
                        neuron.fire_log().iter().map(u8::to_string).collect(),
                    ),
                    (
                        "dutycyclelog",
                        neuron.duty_log().iter().map(|v| format!("{v:?}")).collect(),
                    ),
                ];
                for (log, values) in rows {
                    let mut record = lead.to_vec();
                    record.push(log.to_string());
                    record.extend(values);
                    out.write_record(&record)?;
                }
            }
        }
        out.flush()?;
        Ok(())
    }

    fn refresh_probe(&mut self) {
        let per_network = self.shape.neurons_per_network();
        for (network_index, network) in self.networks.iter().enumerate() {
            for (slot, (_, _, neuron)) in network.neurons().enumerate() {
                let index = network_index * per_network + slot;
                self.spikes[index] = f64::from(neuron.last_fire());
                self.levels[index] = neuron.last_level();
                self.thresholds[index] = neuron.threshold();
            }
        }
    }
}

impl Controller for SnnController {
    fn actuator_count(&self) -> usize {
        self.actuator_corners.len()
    }

    fn genome_len(&self) -> usize {
        self.shape.genome_len(self.actuator_count())
    }

    fn reset(&mut self, genome: &[f64], xs: &[f64], ys: &[f64]) -> Result<(), ControlError> {
        check_genome(genome, self.genome_len(), || {
            GenomeLengthMismatch::snn_basis(self.actuator_count(), self.settings.input, &self.shape)
        })?;
        check_positions(xs, ys, self.point_count)?;
        // Until this reset succeeds the controller must refuse to act.
        self.robot_corners = None;
        let per_network = self.shape.genes_per_network();
        for (network, genes) in self
            .networks
            .iter_mut()
            .zip(genome.chunks_exact(per_network))
        {
            network.load(genes)?;
        }
        let robot_corners = telemetry::robot_corners(xs, ys).ok_or(ControlError::NoPoints)?;
        // The first control update (step 0) sees exactly these undeformed positions, so their
        // raw inputs are the scaling reference `init`.
        measure_inputs(
            self.settings.input,
            (xs, ys),
            &self.actuator_corners,
            robot_corners,
            &mut self.centres,
            &mut self.init_inputs,
        );
        if self.settings.scale_inputs {
            let inputs_per_network = self.shape.input_count();
            if let Some(index) = self.init_inputs.iter().position(|&value| value == 0.0) {
                return Err(ControlError::ZeroInitialInput {
                    actuator: index / inputs_per_network,
                    input: index % inputs_per_network,
                });
            }
        }
        self.robot_corners = Some(robot_corners);
        self.raw_inputs.fill(0.0);
        self.fed_inputs.fill(0.0);
        self.refresh_probe();
        Ok(())
    }

    fn act(
        &mut self,
        _step_index: usize,
        xs: &[f64],
        ys: &[f64],
        actions: &mut [f64],
    ) -> Result<(), ControlError> {
        let Some(robot_corners) = self.robot_corners else {
            return Err(ControlError::NotReset);
        };
        check_positions(xs, ys, self.point_count)?;
        if actions.len() != self.actuator_count() {
            return Err(ControlError::ActionCount {
                expected: self.actuator_count(),
                found: actions.len(),
            });
        }
        measure_inputs(
            self.settings.input,
            (xs, ys),
            &self.actuator_corners,
            robot_corners,
            &mut self.centres,
            &mut self.raw_inputs,
        );
        if self.settings.scale_inputs {
            telemetry::scale_inputs(&self.init_inputs, &self.raw_inputs, &mut self.fed_inputs);
        } else {
            self.fed_inputs.copy_from_slice(&self.raw_inputs);
        }
        let inputs_per_network = self.shape.input_count();
        let per_actuator = self.fed_inputs.chunks_exact(inputs_per_network);
        for ((network, inputs), action) in self.networks.iter_mut().zip(per_actuator).zip(actions) {
            let spike = network.update(inputs)?;
            let target = if spike == 1.0 {
                SPIKE_ACTION
            } else {
                REST_ACTION
            };
            *action = clip_action(target);
        }
        self.refresh_probe();
        Ok(())
    }

    fn reserve_updates(&mut self, updates: usize) {
        for network in &mut self.networks {
            network.reserve_logs(updates);
        }
    }

    fn probe(&self) -> ControlProbe<'_> {
        ControlProbe {
            raw_inputs: &self.raw_inputs,
            fed_inputs: &self.fed_inputs,
            inputs_per_actuator: self.shape.input_count(),
            spikes: &self.spikes,
            levels: &self.levels,
            thresholds: &self.thresholds,
            neurons_per_actuator: self.shape.neurons_per_network(),
        }
    }
}

/// Computes the raw `input` telemetry of every actuator from the positions into `inputs`,
/// using `centres` as scratch space.
fn measure_inputs(
    input: SnnInput,
    (xs, ys): (&[f64], &[f64]),
    actuator_corners: &[[usize; 4]],
    robot_corners: RobotCorners,
    centres: &mut [[f64; 2]],
    inputs: &mut [f64],
) {
    telemetry::actuator_centres(xs, ys, actuator_corners, centres);
    match input {
        SnnInput::Corners => telemetry::corner_inputs(xs, ys, centres, robot_corners, inputs),
        SnnInput::AllDist => telemetry::all_dist_inputs(centres, inputs),
    }
}

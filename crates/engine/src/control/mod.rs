//! Controllers: what turns the body's point positions into actuator targets
//! (docs/control.md §3, §4, §8). Both kinds implement [`Controller`], so the episode runner
//! drives either without knowing which.

pub mod sine;
pub mod snn;
pub mod telemetry;

use std::fmt;

pub use sine::SineController;
pub use snn::{SnnController, SnnInput, SnnSettings};

use snn::{NetworkShape, SnnError};

/// Lower end of the action range (multiples of the rest length).
pub const ACTION_MIN: f64 = 0.6;
/// Upper end of the action range.
pub const ACTION_MAX: f64 = 1.6;
/// Target length an SNN commands when its output neuron spikes.
pub const SPIKE_ACTION: f64 = ACTION_MAX;
/// Target length an SNN commands when its output neuron is silent.
pub const REST_ACTION: f64 = ACTION_MIN;

/// Clips an action to `[ACTION_MIN, ACTION_MAX]`, the step shared by every controller.
pub fn clip_action(action: f64) -> f64 {
    action.clamp(ACTION_MIN, ACTION_MAX)
}

/// The interface every controller offers (docs/control.md §4).
///
/// `act` is called at control updates only; it writes one target per actuator into
/// `actions` and must not allocate, since it runs inside the episode's step loop.
pub trait Controller {
    /// Number of actuators driven (the length of `actions`).
    fn actuator_count(&self) -> usize;

    /// Number of genes [`Controller::reset`] expects.
    fn genome_len(&self) -> usize;

    /// Loads `genome`, zeroes all state, clears logs and remembers the initial positions
    /// (robot point masses, voxel units) for telemetry references.
    fn reset(&mut self, genome: &[f64], xs: &[f64], ys: &[f64]) -> Result<(), ControlError>;

    /// One control update at physics step `step_index` with the current positions.
    fn act(
        &mut self,
        step_index: usize,
        xs: &[f64],
        ys: &[f64],
        actions: &mut [f64],
    ) -> Result<(), ControlError>;

    /// Announces how many control updates the coming episode has, so logs can be reserved
    /// up front and the step loop stays free of allocation.
    fn reserve_updates(&mut self, _updates: usize) {}

    /// What the last control update saw and did, for per-step records. Open-loop
    /// controllers have nothing to show and return empty slices.
    fn probe(&self) -> ControlProbe<'_> {
        ControlProbe::default()
    }
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn actuator_count(&self) -> usize {
        (**self).actuator_count()
    }
    fn genome_len(&self) -> usize {
        (**self).genome_len()
    }
    fn reset(&mut self, genome: &[f64], xs: &[f64], ys: &[f64]) -> Result<(), ControlError> {
        (**self).reset(genome, xs, ys)
    }
    fn act(
        &mut self,
        step_index: usize,
        xs: &[f64],
        ys: &[f64],
        actions: &mut [f64],
    ) -> Result<(), ControlError> {
        (**self).act(step_index, xs, ys, actions)
    }
    fn reserve_updates(&mut self, updates: usize) {
        (**self).reserve_updates(updates)
    }
    fn probe(&self) -> ControlProbe<'_> {
        (**self).probe()
    }
}

/// A view of a controller's last control update. Inputs are actuator-major
/// (`inputs_per_actuator` each); neuron values are network-major in genome order
/// (`neurons_per_actuator` each: hidden layers, then the output neuron).
#[derive(Debug, Clone, Copy, Default)]
pub struct ControlProbe<'a> {
    /// Raw telemetry (voxel units).
    pub raw_inputs: &'a [f64],
    /// What the networks were fed (scaled or raw).
    pub fed_inputs: &'a [f64],
    /// Inputs per actuator.
    pub inputs_per_actuator: usize,
    /// 1.0 where a neuron spiked.
    pub spikes: &'a [f64],
    /// Pre-reset membrane levels.
    pub levels: &'a [f64],
    /// Firing thresholds in force (they move only under homeostasis).
    pub thresholds: &'a [f64],
    /// Neurons per actuator network.
    pub neurons_per_actuator: usize,
}

/// A genome of the wrong length, with the settings that fix the right one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GenomeLengthMismatch {
    /// Length the configuration requires.
    pub expected: usize,
    /// Length found.
    pub found: usize,
    /// Which settings determine `expected`, in words.
    pub determined_by: String,
}

impl GenomeLengthMismatch {
    /// The explanation of an SNN genome length.
    pub fn snn_basis(actuator_count: usize, input: SnnInput, shape: &NetworkShape) -> String {
        format!(
            "{actuator_count} actuators x {} genes per network, from controller = snn, \
             snn_input = {} ({} inputs per network) and hidden_sizes = {:?}",
            shape.genes_per_network(),
            input.name(),
            shape.input_count(),
            shape.hidden_sizes(),
        )
    }

    /// The explanation of a sine genome length.
    pub fn sine_basis(actuator_count: usize) -> String {
        format!(
            "{actuator_count} actuators x 3 genes (frequency, amplitude, phase), \
             from controller = sine"
        )
    }
}

impl fmt::Display for GenomeLengthMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "genome has {} genes but {} are expected: {}",
            self.found, self.expected, self.determined_by
        )
    }
}

/// Everything that can go wrong building or driving a controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// The genome does not fit the controller.
    #[error("{0}")]
    GenomeLength(GenomeLengthMismatch),
    /// A gene is NaN or infinite.
    #[error("gene {index} is {value}; genes must be finite")]
    NonFiniteGene {
        /// Index of the gene.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Position slices do not have one entry per robot point.
    #[error(
        "positions have {found_x} x and {found_y} y values but the robot has {expected} points"
    )]
    PointCount {
        /// Robot points.
        expected: usize,
        /// Length of `xs`.
        found_x: usize,
        /// Length of `ys`.
        found_y: usize,
    },
    /// The action buffer does not have one entry per actuator.
    #[error("action buffer has {found} entries but there are {expected} actuators")]
    ActionCount {
        /// Actuators.
        expected: usize,
        /// Buffer length.
        found: usize,
    },
    /// A robot without actuators cannot be controlled.
    #[error("the robot has no actuators")]
    NoActuators,
    /// Telemetry needs at least one point.
    #[error("the robot has no point masses")]
    NoPoints,
    /// An actuator names a point the robot does not have.
    #[error(
        "actuator {actuator} names corner point {point} but the robot has {point_count} points"
    )]
    CornerOutOfRange {
        /// The actuator (action order).
        actuator: usize,
        /// The offending point index.
        point: usize,
        /// Robot points.
        point_count: usize,
    },
    /// `all_dist` measures between actuators, so one actuator gives no input.
    #[error("snn_input = all_dist needs at least 2 actuators, the robot has {actuator_count}")]
    AllDistNeedsTwoActuators {
        /// Actuators of the robot.
        actuator_count: usize,
    },
    /// Input scaling divides by the initial input, which is 0 here.
    #[error(
        "input {input} of actuator {actuator} is 0 on the undeformed robot, and scaled inputs \
         divide by it; use scale_inputs = false or another snn_input for this robot"
    )]
    ZeroInitialInput {
        /// The actuator (action order).
        actuator: usize,
        /// Index within its input vector.
        input: usize,
    },
    /// `act` before a successful `reset`.
    #[error("controller used before a successful reset")]
    NotReset,
    /// A network building block rejected its shape or data.
    #[error(transparent)]
    Snn(#[from] SnnError),
}

/// Rejects a genome of the wrong length (explained by `basis`) or with non-finite genes.
pub(crate) fn check_genome(
    genome: &[f64],
    expected: usize,
    basis: impl FnOnce() -> String,
) -> Result<(), ControlError> {
    if genome.len() != expected {
        return Err(ControlError::GenomeLength(GenomeLengthMismatch {
            expected,
            found: genome.len(),
            determined_by: basis(),
        }));
    }
    if let Some(index) = genome.iter().position(|gene| !gene.is_finite()) {
        return Err(ControlError::NonFiniteGene {
            index,
            value: genome[index],
        });
    }
    Ok(())
}

/// Rejects position slices that do not hold exactly `point_count` points.
pub(crate) fn check_positions(
    xs: &[f64],
    ys: &[f64],
    point_count: usize,
) -> Result<(), ControlError> {
    if xs.len() != point_count || ys.len() != point_count {
        return Err(ControlError::PointCount {
            expected: point_count,
            found_x: xs.len(),
            found_y: ys.len(),
        });
    }
    Ok(())
}

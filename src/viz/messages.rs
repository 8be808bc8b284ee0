//! What the simulation side sends to the logging thread (docs/recording.md §5).
//!
//! Plain Rust data only: nothing here knows about Rerun, so the physics, controllers and
//! optimizers can emit these without depending on the recording library. Frames use
//! fixed-size arrays so that filling one does not allocate.

use std::sync::Arc;

use crate::world::VoxelType;

/// Most robot point masses a [`Frame`] carries (any 5 × 5 robot has at most 36).
pub const MAX_POINTS: usize = 36;
/// Most actuators (networks) a [`Frame`] carries: the Ubot's 8.
pub const MAX_ACTUATORS: usize = 8;
/// Neurons per network: hidden `h0`, `h1` and the output `out` (docs/recording.md §2.2).
pub const NEURONS_PER_NETWORK: usize = 3;
/// Most neurons a [`Frame`] carries; global neuron index `n = 3·i + k`.
pub const MAX_NEURONS: usize = MAX_ACTUATORS * NEURONS_PER_NETWORK;
/// Most inputs per network a [`Frame`] carries (`all_dist` on the Ubot feeds 7).
pub const MAX_INPUTS: usize = 7;

/// Identifies one replay within a recording; frames name their replay by it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ReplayId(pub u16);

/// Severity of a text event in the `events` log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventLevel {
    /// Normal progress: run start and end, new best, restarts, replays recorded.
    Info,
    /// Something the user should notice: an interruption, a replay that disagrees.
    Warn,
}

/// The run's properties, stored once as the recording property `run`
/// (docs/recording.md §2.1).
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// Random seed of the run.
    pub seed: u64,
    /// Name of the configuration preset.
    pub preset: String,
    /// Git revision the binary was built from.
    pub git_rev: String,
    /// Genes per genome (72 for the Ubot).
    pub genome_len: u64,
    /// Number of independent populations.
    pub populations: u32,
    /// Evaluations per population and generation (12).
    pub popsize: u32,
    /// Generations planned.
    pub generations: u64,
    /// Robot file.
    pub robot: String,
    /// World file.
    pub world: String,
    /// Controller name.
    pub controller: String,
    /// Optimizer name.
    pub optimizer: String,
    /// `CARGO_PKG_VERSION` of the binary.
    pub spikewalk_version: String,
    /// `--every N`: per-step rows of replays are thinned to every N-th step.
    pub every: u32,
    /// `--log-quantiles`: also plot the 25 % and 75 % quantiles per population.
    pub log_quantiles: bool,
}

/// What a voxel is drawn as: its four corners and what it is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VoxelQuad {
    /// Robot-local point indices (into [`Frame::pos`]) in the physics order TL, TR, BL, BR.
    pub corners: [u16; 4],
    /// Material, which picks the colour of passive voxels.
    pub kind: VoxelType,
    /// Action index of the voxel when it is an actuator.
    pub actuator: Option<u8>,
}

/// The robot's static geometry, sent once per replay.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotTopology {
    /// Number of point masses (`≤ MAX_POINTS`): the used prefix of [`Frame::pos`].
    pub points: usize,
    /// Every voxel of the robot, in the physics' voxel order.
    pub voxels: Vec<VoxelQuad>,
    /// Number of actuators and networks (`≤ MAX_ACTUATORS`).
    pub actuators: usize,
    /// Inputs each network reads (`≤ MAX_INPUTS`; 2 for `corners`).
    pub inputs_per_network: usize,
}

/// A fixed, axis-aligned block of the world (the platform), in voxels, y up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x: f32,
    /// Bottom edge.
    pub y: f32,
    /// Width.
    pub w: f32,
    /// Height.
    pub h: f32,
}

/// One step of a replay. Positions are physics coordinates (voxels, y up); the logger flips y.
///
/// A frame with `step = s` shows the state after `s` steps (`s = 0` is the initial state), the
/// targets in force for step `s → s + 1`, and the spikes and inputs of the control update made
/// at step `s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The replay this frame belongs to (from its [`VizMsg::ReplayStart`]).
    pub replay: ReplayId,
    /// Step index within the replay, starting at 0.
    pub step: u64,
    /// Point-mass positions; only the first `topology.points` are used.
    pub pos: [[f32; 2]; MAX_POINTS],
    /// Commanded target length of each actuator (multiples of rest length, 0.6 or 1.6).
    pub target: [f32; MAX_ACTUATORS],
    /// Mean current length of each actuator's actuated edge pair ÷ rest length.
    pub length: [f32; MAX_ACTUATORS],
    /// Membrane level ÷ firing threshold of each neuron (a spike happens at 1).
    pub membrane: [f32; MAX_NEURONS],
    /// Bit `n` set: global neuron `n` spiked at this step.
    pub spikes: u32,
    /// The values each network read, `Some` only at steps where the controller sampled them.
    pub inputs: Option<[[f32; MAX_INPUTS]; MAX_ACTUATORS]>,
    /// Fitness of the episode so far (100 − displacement; lower is better).
    pub fitness: f64,
}

impl Frame {
    /// An all-zero frame of `replay` at `step`, to be filled in.
    pub fn new(replay: ReplayId, step: u64) -> Self {
        Frame {
            replay,
            step,
            pos: [[0.0; 2]; MAX_POINTS],
            target: [0.0; MAX_ACTUATORS],
            length: [0.0; MAX_ACTUATORS],
            membrane: [0.0; MAX_NEURONS],
            spikes: 0,
            inputs: None,
            fitness: 0.0,
        }
    }

    /// True when global neuron `n` spiked at this step.
    pub fn spiked(&self, n: usize) -> bool {
        n < 32 && self.spikes & (1 << n) != 0
    }
}

/// A matrix with named, labelled axes, shown as a colour-mapped tensor whose dimensions
/// carry the axis names, beside a table of its values (the lesion study's influence
/// matrices: lesioned actuator × affected network).
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixPlot {
    /// Short name, unique in the recording; the entity paths derive from it
    /// ([`super::paths::matrix`], [`super::paths::matrix_table`]).
    pub name: String,
    /// What the values are, with units (shown above the table).
    pub description: String,
    /// What a row is (`lesioned`, `source`): the first dimension's name.
    pub row_axis: String,
    /// What a column is (`affected`, `target`): the second dimension's name.
    pub column_axis: String,
    /// One label per row (`a0`, `a1`, …).
    pub row_labels: Vec<String>,
    /// One label per column.
    pub column_labels: Vec<String>,
    /// `rows × columns` values, row-major.
    pub values: Vec<f64>,
}

/// One message from the simulation side to the logging thread.
///
/// [`super::VizSender::send`] picks the channel policy from the variant: evolution summaries
/// (`PopGeneration`, `BestSoFar`, `Event`) never wait and are dropped (and counted) when the
/// channel is full; everything else waits for room, because a replay with holes would be wrong.
#[derive(Debug, Clone)]
pub enum VizMsg {
    /// Start of an evolution run: properties, series styles and the `run start` event.
    RunStart(Box<RunInfo>),
    /// Population `pop` finished generation `generation` (all of its evaluations).
    PopGeneration {
        /// Population index.
        pop: u32,
        /// CMA-ES generation, 0-based.
        generation: u64,
        /// Best (minimum) fitness of this generation.
        best: f64,
        /// Mean fitness of this generation.
        mean: f64,
        /// 25 % and 75 % quantiles, when `--log-quantiles` is on.
        quantiles: Option<[f64; 2]>,
    },
    /// Best fitness over all populations and generations so far, once per generation.
    /// The logger adds an INFO event when it improves, and flushes the recording.
    BestSoFar {
        /// Generation just finished.
        generation: u64,
        /// Population holding the best genome.
        pop: u32,
        /// Its fitness.
        fitness: f64,
    },
    /// The spread of the populations' best fitness in one generation: the 25 %, 50 % and
    /// 75 % quantiles across populations (the percentile band of the fitness plot).
    PopulationBand {
        /// Generation just finished.
        generation: u64,
        /// 25 % quantile of the populations' best fitness.
        q25: f64,
        /// Median.
        median: f64,
        /// 75 % quantile.
        q75: f64,
    },
    /// A line for the `events` log (for example a CMA-ES restart).
    Event {
        /// Generation the event belongs to.
        generation: u64,
        /// Severity.
        level: EventLevel,
        /// The text, shown as is.
        text: String,
    },
    /// Start of a replay: its prefix (`replay/gen049`, see [`super::paths`]) and geometry.
    ReplayStart {
        /// Id that this replay's frames carry.
        replay: ReplayId,
        /// Entity prefix, distinct per replay.
        prefix: String,
        /// Generation of the replayed genome (for its events).
        generation: u64,
        /// `--every N`: log the per-step rows at every N-th step only (spikes and input
        /// samples are always logged at their exact steps). 0 counts as 1.
        every: u32,
        /// The robot's voxels.
        topology: Arc<RobotTopology>,
        /// The world's fixed blocks.
        platform: Arc<Vec<Rect>>,
    },
    /// One step of a replay.
    Frame(Box<Frame>),
    /// End of a replay: its results, for the `events` log and the final ground line.
    ReplayEnd {
        /// The replay that ended.
        replay: ReplayId,
        /// Fitness of the replayed episode.
        fitness: f64,
        /// Displacement in voxels.
        displacement: f64,
        /// Steps simulated.
        steps: u64,
        /// Fitness found when the genome was evaluated; a WARN event is logged when the
        /// replay does not reproduce it bit for bit.
        evaluated_fitness: Option<f64>,
    },
    /// A labelled matrix, logged once (static) with its table.
    Matrix(Box<MatrixPlot>),
    /// The user interrupted the run (first Ctrl-C); the logger logs a WARN event and flushes.
    Interrupted {
        /// Generation in progress.
        generation: u64,
        /// Step of the replay in progress, if any.
        step: Option<u64>,
    },
    /// The run finished normally after `generations` generations: the `run end` event.
    RunEnd {
        /// Generations completed.
        generations: u64,
    },
}

impl RobotTopology {
    /// Checks that the robot fits a [`Frame`] and that every index is in range.
    pub fn validate(&self) -> Result<(), super::VizError> {
        let fail = |what: String| Err(super::VizError::Topology(what));
        if self.points > MAX_POINTS {
            return fail(format!(
                "{} point masses (at most {MAX_POINTS})",
                self.points
            ));
        }
        if self.actuators > MAX_ACTUATORS {
            return fail(format!(
                "{} actuators (at most {MAX_ACTUATORS})",
                self.actuators
            ));
        }
        if self.inputs_per_network > MAX_INPUTS {
            return fail(format!(
                "{} inputs per network (at most {MAX_INPUTS})",
                self.inputs_per_network
            ));
        }
        for (v, voxel) in self.voxels.iter().enumerate() {
            if voxel.corners.iter().any(|&c| usize::from(c) >= self.points) {
                return fail(format!(
                    "voxel {v} has a corner beyond point {}",
                    self.points
                ));
            }
            if voxel
                .actuator
                .is_some_and(|a| usize::from(a) >= self.actuators)
            {
                return fail(format!(
                    "voxel {v} names an actuator beyond {}",
                    self.actuators
                ));
            }
        }
        Ok(())
    }
}

//! What the simulation side sends to the logging thread (docs/recording.md §5).
//!
//! Plain Rust data only: nothing here knows about Rerun, so the physics, controllers and
//! optimizers can emit these without depending on the recording library. Replay frames
//! travel in [`FrameBlock`]s: flat buffers sized by the robot's [`FrameLayout`] once, then
//! reused (the logger hands every block back), so a robot of any size records without an
//! allocation per frame.

use std::sync::Arc;

use spikewalk_engine::world::VoxelType;

/// Identifies one replay within a recording; frames name their replay by it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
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
    /// Robot-local point indices (into a frame's positions) in the physics order TL, TR,
    /// BL, BR.
    pub corners: [u32; 4],
    /// Material, which picks the voxel's colour.
    pub kind: VoxelType,
    /// Action index of the voxel when it is an actuator.
    pub actuator: Option<u32>,
}

/// The robot's static geometry, sent once per replay.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotTopology {
    /// Number of point masses.
    pub points: usize,
    /// Every voxel of the robot, in the physics' voxel order.
    pub voxels: Vec<VoxelQuad>,
    /// Number of actuators and networks.
    pub actuators: usize,
    /// Inputs each network reads (2 for `corners`).
    pub inputs_per_network: usize,
    /// Neurons of each network: hidden neurons first, the output neuron last (3 for the
    /// paper's `hidden_sizes = [2]`; 0 for open-loop controllers).
    pub neurons_per_network: usize,
}

impl RobotTopology {
    /// The shape of this robot's frames.
    pub fn layout(&self) -> FrameLayout {
        FrameLayout {
            points: self.points,
            actuators: self.actuators,
            neurons_per_network: self.neurons_per_network,
            inputs_per_network: self.inputs_per_network,
        }
    }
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

/// One voxel of the world outside the robot (terrain, platform, other objects) as it
/// starts, in voxels, y up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldVoxel {
    /// Corners in the physics order TL, TR, BL, BR.
    pub corners: [[f32; 2]; 4],
    /// Material.
    pub kind: VoxelType,
}

/// How many values one replay frame holds: the robot's points, actuators, neurons and
/// inputs. Every frame of a replay has the same layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FrameLayout {
    /// Robot point masses.
    pub points: usize,
    /// Actuators (one network each).
    pub actuators: usize,
    /// Neurons per network (hidden first, output last).
    pub neurons_per_network: usize,
    /// Inputs per network.
    pub inputs_per_network: usize,
}

impl FrameLayout {
    /// Neurons of all networks; global neuron `n = neurons_per_network · a + k`.
    pub fn neurons(&self) -> usize {
        self.actuators * self.neurons_per_network
    }

    /// Inputs of all networks, network-major.
    pub fn inputs(&self) -> usize {
        self.actuators * self.inputs_per_network
    }

    /// `f32`s one frame takes in a [`FrameBlock`]: positions (x, y per point), targets,
    /// lengths, membranes, spikes (0 or 1 per neuron) and inputs.
    fn stride(&self) -> usize {
        2 * self.points + 2 * self.actuators + 2 * self.neurons() + self.inputs()
    }

    /// Offsets of the parts of a frame within its stride.
    fn offsets(&self) -> [usize; 6] {
        let target = 2 * self.points;
        let length = target + self.actuators;
        let membrane = length + self.actuators;
        let spikes = membrane + self.neurons();
        let inputs = spikes + self.neurons();
        [0, target, length, membrane, spikes, inputs]
    }
}

/// Consecutive frames of one replay in flat buffers.
///
/// A frame with `step = s` shows the state after `s` steps (`s = 0` is the initial state),
/// the targets in force for step `s → s + 1`, and the spikes and inputs of the control
/// update made at step `s`. Positions are physics coordinates (voxels, y up).
///
/// A block is sized once for its layout ([`Self::reset`]) and then filled with
/// [`Self::push`] without allocating, up to its capacity.
#[derive(Debug, Clone, Default)]
pub struct FrameBlock {
    replay: ReplayId,
    layout: FrameLayout,
    capacity: usize,
    steps: Vec<u64>,
    fitness: Vec<f64>,
    sampled: Vec<bool>,
    values: Vec<f32>,
}

impl FrameBlock {
    /// An empty block for `capacity` frames of `layout`.
    pub fn new(replay: ReplayId, layout: FrameLayout, capacity: usize) -> Self {
        let mut block = FrameBlock::default();
        block.reset(replay, layout, capacity);
        block
    }

    /// Empties the block and sizes it for `capacity` frames of `layout` of `replay`. It
    /// allocates only when the block is too small for them.
    pub fn reset(&mut self, replay: ReplayId, layout: FrameLayout, capacity: usize) {
        self.replay = replay;
        self.layout = layout;
        self.capacity = capacity;
        self.steps.clear();
        self.fitness.clear();
        self.sampled.clear();
        self.values.clear();
        self.steps.reserve(capacity);
        self.fitness.reserve(capacity);
        self.sampled.reserve(capacity);
        self.values.reserve(capacity * layout.stride());
    }

    /// The replay these frames belong to.
    pub fn replay(&self) -> ReplayId {
        self.replay
    }

    /// The frames' layout.
    pub fn layout(&self) -> FrameLayout {
        self.layout
    }

    /// Frames in the block.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// True when the block holds no frame.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// True when the block holds as many frames as it was sized for.
    pub fn is_full(&self) -> bool {
        self.steps.len() >= self.capacity
    }

    /// Appends an all-zero frame of `step` (targets 1, no spikes, no inputs, fitness 0)
    /// and returns it to be filled in.
    pub fn push(&mut self, step: u64) -> FrameMut<'_> {
        let stride = self.layout.stride();
        let start = self.values.len();
        self.values.resize(start + stride, 0.0);
        let [_, target, length, ..] = self.layout.offsets();
        self.values[start + target..start + length].fill(1.0);
        self.steps.push(step);
        self.fitness.push(0.0);
        self.sampled.push(false);
        let last = self.steps.len() - 1;
        FrameMut {
            layout: self.layout,
            values: &mut self.values[start..],
            fitness: &mut self.fitness[last],
            sampled: &mut self.sampled[last],
        }
    }

    /// Frame `i` of the block.
    pub fn frame(&self, i: usize) -> FrameRef<'_> {
        let stride = self.layout.stride();
        FrameRef {
            layout: self.layout,
            step: self.steps[i],
            fitness: self.fitness[i],
            sampled: self.sampled[i],
            values: &self.values[i * stride..(i + 1) * stride],
        }
    }

    /// The frames in order.
    pub fn frames(&self) -> impl Iterator<Item = FrameRef<'_>> {
        (0..self.len()).map(|i| self.frame(i))
    }
}

/// One frame of a [`FrameBlock`], to read.
#[derive(Debug, Clone, Copy)]
pub struct FrameRef<'a> {
    layout: FrameLayout,
    step: u64,
    fitness: f64,
    sampled: bool,
    values: &'a [f32],
}

impl<'a> FrameRef<'a> {
    fn part(&self, index: usize, len: usize) -> &'a [f32] {
        let start = self.layout.offsets()[index];
        &self.values[start..start + len]
    }

    /// Step index within the replay, starting at 0.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Fitness of the episode so far (100 − displacement; lower is better).
    pub fn fitness(&self) -> f64 {
        self.fitness
    }

    /// Position of point `p`, physics coordinates (voxels, y up).
    pub fn pos(&self, p: usize) -> [f32; 2] {
        [self.values[2 * p], self.values[2 * p + 1]]
    }

    /// Commanded target length of each actuator (multiples of rest length).
    pub fn target(&self) -> &'a [f32] {
        self.part(1, self.layout.actuators)
    }

    /// Mean current length of each actuator's actuated edge pair ÷ rest length.
    pub fn length(&self) -> &'a [f32] {
        self.part(2, self.layout.actuators)
    }

    /// Membrane level ÷ firing threshold of each neuron (a spike happens at 1).
    pub fn membrane(&self) -> &'a [f32] {
        self.part(3, self.layout.neurons())
    }

    /// True when global neuron `n` spiked at this step.
    pub fn spiked(&self, n: usize) -> bool {
        n < self.layout.neurons() && self.part(4, self.layout.neurons())[n] != 0.0
    }

    /// The values every network read (network-major), `Some` only at steps where the
    /// controller sampled them.
    pub fn inputs(&self) -> Option<&'a [f32]> {
        self.sampled.then(|| self.part(5, self.layout.inputs()))
    }
}

/// One frame of a [`FrameBlock`], to fill in.
#[derive(Debug)]
pub struct FrameMut<'a> {
    layout: FrameLayout,
    values: &'a mut [f32],
    fitness: &'a mut f64,
    sampled: &'a mut bool,
}

impl FrameMut<'_> {
    fn part(&mut self, index: usize, len: usize) -> &mut [f32] {
        let start = self.layout.offsets()[index];
        &mut self.values[start..start + len]
    }

    /// Sets point `p`'s position (physics coordinates).
    pub fn set_pos(&mut self, p: usize, [x, y]: [f32; 2]) {
        self.values[2 * p] = x;
        self.values[2 * p + 1] = y;
    }

    /// Sets the positions of every point from x and y slices.
    pub fn set_positions(&mut self, xs: &[f64], ys: &[f64]) {
        let points = self.layout.points;
        for (p, (&x, &y)) in xs.iter().zip(ys).take(points).enumerate() {
            self.set_pos(p, [x as f32, y as f32]);
        }
    }

    /// The actuators' targets.
    pub fn target_mut(&mut self) -> &mut [f32] {
        let n = self.layout.actuators;
        self.part(1, n)
    }

    /// The actuators' lengths ÷ rest length.
    pub fn length_mut(&mut self) -> &mut [f32] {
        let n = self.layout.actuators;
        self.part(2, n)
    }

    /// The neurons' membrane levels ÷ threshold.
    pub fn membrane_mut(&mut self) -> &mut [f32] {
        let n = self.layout.neurons();
        self.part(3, n)
    }

    /// Marks whether global neuron `n` spiked (out-of-range neurons are ignored).
    pub fn set_spiked(&mut self, n: usize, spiked: bool) {
        let neurons = self.layout.neurons();
        if let Some(slot) = self.part(4, neurons).get_mut(n) {
            *slot = if spiked { 1.0 } else { 0.0 };
        }
    }

    /// The networks' inputs (network-major); marks the frame as a sample step.
    pub fn inputs_mut(&mut self) -> &mut [f32] {
        *self.sampled = true;
        let n = self.layout.inputs();
        self.part(5, n)
    }

    /// Sets the fitness so far.
    pub fn set_fitness(&mut self, fitness: f64) {
        *self.fitness = fitness;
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
        /// The step size this generation was sampled with (`None` for the hill climber).
        sigma: Option<f64>,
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
    /// The spread of the populations' best fitness in one generation: the minimum, the
    /// 25 %, 50 % and 75 % quantiles and the maximum across populations (the band of the
    /// dashboard's fitness plot).
    PopulationBand {
        /// Generation just finished.
        generation: u64,
        /// Lowest (best) of the populations' best fitness.
        min: f64,
        /// 25 % quantile of the populations' best fitness.
        q25: f64,
        /// Median.
        median: f64,
        /// 75 % quantile.
        q75: f64,
        /// Highest (worst) of the populations' best fitness.
        max: f64,
        /// The smallest, median and largest step size across populations (`None` for the
        /// hill climber).
        sigma: Option<[f64; 3]>,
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
        /// Every voxel of the world outside the robot, as it starts.
        world: Arc<Vec<WorldVoxel>>,
    },
    /// Consecutive frames of one replay; the logger hands the block back for reuse.
    Frames(Box<FrameBlock>),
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
    /// Checks that every index is in range.
    pub fn validate(&self) -> Result<(), super::VizError> {
        let fail = |what: String| Err(super::VizError::Topology(what));
        for (v, voxel) in self.voxels.iter().enumerate() {
            if voxel.corners.iter().any(|&c| c as usize >= self.points) {
                return fail(format!(
                    "voxel {v} has a corner beyond point {}",
                    self.points
                ));
            }
            if voxel.actuator.is_some_and(|a| a as usize >= self.actuators) {
                return fail(format!(
                    "voxel {v} names an actuator beyond {}",
                    self.actuators
                ));
            }
        }
        Ok(())
    }
}

//! Tasks: what an episode is for (docs/control.md §6, §9). A task says what the robot
//! observes, what each step earns, when it ends an episode early, and the fitness an
//! episode is scored by. The one episode stepper ([`crate::episode::Stepper`]) runs any
//! task; the spiking controllers (`run_lanes`) and the Python environments drive it.
//!
//! - [`platform`]: the paper's task, a robot walking along its world (the Ubot on the
//!   100-voxel platform): fitness 100 − displacement of the mean x.
//! - [`walker`]: EvoGym's `Walker-v0`, `BridgeWalker-v0`, `CaveCrawler-v0` (whose cave of
//!   soft voxels is terrain that moves: [`Task::moving_terrain`]), `Climber-v0` and
//!   `Climber-v1`, to the bit.
//! - [`jumper`]: EvoGym's `Jumper-v0`, to the bit.
//! - [`flipper`]: EvoGym's `Flipper-v0`, to the bit (a task that carries state from step
//!   to step: [`Task::state_len`]).
//! - [`goals`]: EvoGym's `BidirectionalWalker-v0`, to the bit, for goals drawn per episode.
//! - [`traverse`]: EvoGym's traversals of fixed terrain (`UpStepper-v0`, `DownStepper-v0`,
//!   `ObstacleTraverser-v0/v1`, `Hurdler-v0`, `PlatformJumper-v0`, `GapJumper-v0`) and of
//!   free blocks (`Traverser-v0`), to the bit.
//! - [`pipe`]: EvoGym's `Climber-v2`, to the bit.
//! - [`package`]: EvoGym's `Carrier-v0/v1`, `Pusher-v0/v1`, `Thrower-v0` and `Lifter-v0`,
//!   to the bit.
//! - [`beam`]: EvoGym's `BeamToppler-v0`, `BeamSlider-v0` and `Catcher-v0`, to the bit.
//! - [`balancer`]: EvoGym's `Balancer-v0` and `Balancer-v1`, to the bit.
//! - [`shape`]: EvoGym's shape-change tasks (`AreaMaximizer-v0`, `AreaMinimizer-v0`,
//!   `WingspanMazimizer-v0`, `HeightMaximizer-v0`), to the bit.
//! - [`evogym`]: the observation and reward arithmetic EvoGym's environments share.
//! - [`python_random`]: CPython's `random`, to draw what EvoGym's environments draw.
//! - [`suite`]: EvoGym's environments by name, with their worlds, placements and lengths,
//!   each built for a world's model.
//!
//! A task is built for one robot (it may keep the robot's actuator corners or initial
//! shape) and shared by every lane and thread that runs it.

pub mod balancer;
pub mod beam;
pub mod evogym;
pub mod flipper;
pub mod goals;
pub mod jumper;
pub mod package;
pub mod pipe;
pub mod platform;
pub mod python_random;
pub mod shape;
pub mod suite;
pub mod traverse;
pub mod walker;

use std::fmt::Debug;

pub use balancer::BalancerTask;
pub use beam::BeamTask;
pub use flipper::FlipperTask;
pub use goals::WalkGoalsTask;
pub use jumper::JumperTask;
pub use package::PackageTask;
pub use pipe::PipeClimberTask;
pub use platform::PlatformTask;
pub use shape::ShapeTask;
pub use suite::{Added, Draws, EvoGymEnv, RandomOffset, SuiteError, UnknownTask, SUITE};
pub use traverse::TraverseTask;
pub use walker::WalkerTask;

use crate::episode::Score;

/// One lane of an episode as a task sees it: the robot's points (voxel units; velocities
/// in voxel units per second, empty unless the task [reads them](Task::reads_velocities))
/// now and at time 0, after `time` steps.
#[derive(Debug, Clone, Copy)]
pub struct LaneView<'a> {
    /// x of every robot point now.
    pub xs: &'a [f64],
    /// y of every robot point now.
    pub ys: &'a [f64],
    /// Velocities now (x), or empty.
    pub vxs: &'a [f64],
    /// Velocities now (y), or empty.
    pub vys: &'a [f64],
    /// x at time 0.
    pub initial_xs: &'a [f64],
    /// y at time 0.
    pub initial_ys: &'a [f64],
    /// x and y of every robot point now and at time 0 in internal units (a voxel is 0.1
    /// wide), for orientations; empty unless the task [reads them](Task::reads_orientation).
    pub internal: InternalPositions<'a>,
    /// The object the task watches ([`Task::watched_object`]) now: empty slices unless it
    /// watches one.
    pub object: ObjectView<'a>,
    /// The points of the terrain that moves ([`Task::moving_terrain`]) now, object after
    /// object: empty slices unless the task sees such terrain.
    pub terrain: TerrainView<'a>,
    /// The task's carried values ([`Task::state_len`]) after the last step; empty in the
    /// view a reward is given (the reward gets them to update instead).
    pub state: &'a [f64],
    /// Steps taken since the episode started (EvoGym's `get_time()`, except that steps a
    /// self-collision aborted count here too).
    pub time: usize,
}

/// The points of a task's moving terrain, voxel units, as EvoGym's `object_pos_at_time` of
/// each object reports them, concatenated in the task's order.
#[derive(Debug, Clone, Copy, Default)]
pub struct TerrainView<'a> {
    /// x of every point.
    pub xs: &'a [f64],
    /// y of every point.
    pub ys: &'a [f64],
}

/// The points of the object a task watches (the package, the beam), voxel units, as
/// EvoGym's `object_pos_at_time` and `object_vel_at_time` report them.
#[derive(Debug, Clone, Copy, Default)]
pub struct ObjectView<'a> {
    /// x of every point of the object.
    pub xs: &'a [f64],
    /// y of every point.
    pub ys: &'a [f64],
    /// Velocities (x).
    pub vxs: &'a [f64],
    /// Velocities (y).
    pub vys: &'a [f64],
    /// The object's points in internal units now and at time 0, for its orientation: empty
    /// unless the task also [reads orientations](Task::reads_orientation).
    pub internal: InternalPositions<'a>,
}

/// The robot's points in internal units, now and at time 0 (see [`LaneView::internal`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct InternalPositions<'a> {
    /// x now.
    pub xs: &'a [f64],
    /// y now.
    pub ys: &'a [f64],
    /// x at time 0.
    pub initial_xs: &'a [f64],
    /// y at time 0.
    pub initial_ys: &'a [f64],
}

impl InternalPositions<'_> {
    /// EvoGym's `object_orientation_at_time(get_time(), "robot")`: the robot's rotation since
    /// time 0, radians in [0, 2π) ([`crate::physics::orientation`]).
    pub fn orientation(&self) -> f64 {
        crate::physics::orientation::orientation(
            (self.xs, self.ys),
            (self.initial_xs, self.initial_ys),
        )
    }
}

/// One step just taken, as a task rewards it.
#[derive(Debug, Clone, Copy)]
pub struct StepView<'a> {
    /// The lane after the step.
    pub after: LaneView<'a>,
    /// x of every robot point before the step.
    pub xs_before: &'a [f64],
    /// y of every robot point before the step.
    pub ys_before: &'a [f64],
    /// x of every point of the watched object before the step (empty without one).
    pub object_xs_before: &'a [f64],
    /// y of every point of the watched object before the step.
    pub object_ys_before: &'a [f64],
    /// EvoGym's self-collision test ended the step early: the robot did not move.
    pub self_collision: bool,
}

/// What a step earned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reward {
    /// The step's reward (what EvoGym's environment returns from `step`).
    pub value: f64,
    /// The step ended the episode (EvoGym's `terminated`).
    pub terminated: bool,
}

/// What an episode is for. See the [module](self) documentation.
pub trait Task: Send + Sync + Debug {
    /// The task's name (`Walker-v0`, `UbotPlatform-v0`).
    fn name(&self) -> &str;

    /// Whether [`Task::observe`] or [`Task::reward`] read velocities: the stepper keeps
    /// them only then.
    fn reads_velocities(&self) -> bool {
        false
    }

    /// Whether [`Task::observe`] or [`Task::reward`] read the robot's orientation
    /// ([`LaneView::internal`]): the stepper keeps internal positions only then.
    fn reads_orientation(&self) -> bool {
        false
    }

    /// The object, besides the robot, whose points the task reads (its load-order index in
    /// the model): the stepper keeps its positions now and before each step, its velocities
    /// now and, for a task that reads orientations, its internal-unit positions now and at
    /// time 0 ([`LaneView::object`]).
    fn watched_object(&self) -> Option<usize> {
        None
    }

    /// The objects (load-order indices in the model) whose points the task sees as terrain
    /// that moves (CaveCrawler-v0's soft cave, Traverser-v0's ground and free blocks): the
    /// stepper reads their positions after every step into [`LaneView::terrain`], in this
    /// order. Terrain that never moves is better read once, when the task is built.
    fn moving_terrain(&self) -> &[usize] {
        &[]
    }

    /// Whether a position that becomes NaN or infinite terminates the episode (EvoGym's
    /// own environments do not look).
    fn ends_on_non_finite(&self) -> bool {
        true
    }

    /// Length of an observation.
    fn observation_len(&self) -> usize;

    /// Writes the observation of a lane (`out` has [`Task::observation_len`] values).
    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]);

    /// How many values the task carries from step to step of each lane's episode
    /// (`Flipper-v0`'s count of flips and last orientation): most tasks carry none. The
    /// stepper keeps them per lane, so one task still serves every lane and thread.
    fn state_len(&self) -> usize {
        0
    }

    /// Writes a lane's carried values at time 0 (`state` has [`Task::state_len`] values).
    fn start_state(&self, _lane: &LaneView<'_>, _state: &mut [f64]) {}

    /// The reward of the step just taken, and whether it ends the episode; `state` is the
    /// lane's carried values ([`Task::state_len`]), to update for the next step.
    fn reward(&self, step: &StepView<'_>, state: &mut [f64]) -> Reward;

    /// The fitness of the episode so far (minimised), with what it came from, given the
    /// lane's return so far (the sum of its rewards, in step order). EvoGym's tasks score
    /// minus the return ([`evogym::return_score`]); the paper's platform task scores its
    /// 100 − displacement and ignores it.
    fn score(&self, lane: &LaneView<'_>, episode_return: f64) -> Score;
}

/// A lane of a robot at `xs`, `ys` (now and at time 0) with nothing else kept, for the
/// tasks' unit tests.
#[cfg(test)]
pub(crate) fn still_lane<'a>(xs: &'a [f64], ys: &'a [f64]) -> LaneView<'a> {
    LaneView {
        xs,
        ys,
        vxs: &[],
        vys: &[],
        initial_xs: xs,
        initial_ys: ys,
        internal: InternalPositions::default(),
        object: ObjectView::default(),
        terrain: TerrainView::default(),
        state: &[],
        time: 0,
    }
}

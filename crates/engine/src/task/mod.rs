//! Tasks: what an episode is for (docs/control.md §6, §9). A task says what the robot
//! observes, what each step earns, when it ends an episode early, and the fitness an
//! episode is scored by. The one episode stepper ([`crate::episode::Stepper`]) runs any
//! task; the spiking controllers (`run_lanes`) and the Python environments drive it.
//!
//! - [`platform`]: the paper's task, a robot walking along its world (the Ubot on the
//!   100-voxel platform): fitness 100 − displacement of the mean x.
//! - [`walker`]: EvoGym's `Walker-v0`, to the bit.
//!
//! A task is built for one robot (it may keep the robot's actuator corners or initial
//! shape) and shared by every lane and thread that runs it.

pub mod platform;
pub mod walker;

use std::fmt::Debug;

pub use platform::PlatformTask;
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
    /// Steps taken since the episode started (EvoGym's `get_time()`, except that steps a
    /// self-collision aborted count here too).
    pub time: usize,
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

    /// Whether a position that becomes NaN or infinite terminates the episode (EvoGym's
    /// own environments do not look).
    fn ends_on_non_finite(&self) -> bool {
        true
    }

    /// Length of an observation.
    fn observation_len(&self) -> usize;

    /// Writes the observation of a lane (`out` has [`Task::observation_len`] values).
    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]);

    /// The reward of the step just taken, and whether it ends the episode.
    fn reward(&self, step: &StepView<'_>) -> Reward;

    /// The fitness of the episode so far (minimised), with what it came from.
    fn score(&self, lane: &LaneView<'_>) -> Score;
}

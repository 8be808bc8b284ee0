//! EvoGym 2.0's traversal tasks over fixed terrain (`evogym.envs.traverse`), to the bit:
//! `UpStepper-v0` (`StepsUp`), `DownStepper-v0` (`StepsDown`), `ObstacleTraverser-v0` and
//! `-v1` (`WalkingBumpy`, `WalkingBumpy2`), `Hurdler-v0` (`VerticalBarrier`),
//! `PlatformJumper-v0` (`FloatingPlatform`) and `GapJumper-v0` (`Gaps`). tests/reference/
//! README.md describes the measured episodes they are checked against. In EvoGym's
//! arithmetic ([`super::evogym`]):
//!
//! - observation: the mean velocity (x, y) times 0.1, the robot's orientation (radians),
//!   every point's position minus the mean (all x then all y) times 0.1, then the floor seen
//!   5 columns to each side of the centre of mass over the environment's terrain
//!   ([`TerrainSight`]): `3 + 2 n + 11` values;
//! - reward: the mean x after the step minus before (positions times 0.1); then, in this
//!   order, each ending the episode: minus 3 when the self-collision test fired; plus 2 once
//!   the mean x passes the goal; minus 3 once the mean y falls below the floor of the task
//!   (the jumps over gaps and platforms); minus 3 when the robot has turned over, its
//!   orientation strictly between the task's two angles.
//!
//! `Traverser-v0` (`BlockSoup`, the robot at (1, 9) above a soup of 27 free rigid blocks
//! that EvoGym places at fixed places, in code) sees its floor over the ground and the blocks
//! where they are after each step ([`TerrainSight::of_moving_terrain`]); its goal is 59.

use std::f64::consts::PI;

use crate::episode::Score;

use super::evogym::{
    body_observation, body_observation_len, mean_of_scaled, return_score, unless_unstable,
    TerrainSight, BENCHMARK_UNIT,
};
use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment ids of the traversal tasks.
pub const UP_STEPPER_TASK: &str = "UpStepper-v0";
/// See [`UP_STEPPER_TASK`].
pub const DOWN_STEPPER_TASK: &str = "DownStepper-v0";
/// See [`UP_STEPPER_TASK`].
pub const OBSTACLE_TRAVERSER_TASK: &str = "ObstacleTraverser-v0";
/// See [`UP_STEPPER_TASK`].
pub const OBSTACLE_TRAVERSER_V1_TASK: &str = "ObstacleTraverser-v1";
/// See [`UP_STEPPER_TASK`].
pub const HURDLER_TASK: &str = "Hurdler-v0";
/// See [`UP_STEPPER_TASK`].
pub const PLATFORM_JUMPER_TASK: &str = "PlatformJumper-v0";
/// See [`UP_STEPPER_TASK`].
pub const GAP_JUMPER_TASK: &str = "GapJumper-v0";
/// See [`UP_STEPPER_TASK`].
pub const TRAVERSER_TASK: &str = "Traverser-v0";

/// Columns of floor the robot sees on each side (EvoGym's `self.sight_dist`).
pub const TRAVERSE_SIGHT: usize = 5;
/// The reward for reaching the goal.
const GOAL_BONUS: f64 = 2.0;
/// The reward lost by falling or turning over.
const FAILURE_PENALTY: f64 = 3.0;

/// How one traversal task ends early besides the self-collision test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Traverse {
    /// The environment id.
    pub name: &'static str,
    /// The goal: the episode ends with a bonus once the mean x passes this many voxels.
    pub goal_voxels: Option<f64>,
    /// The floor: the episode ends with a penalty once the mean y, in benchmark units, is
    /// below this (EvoGym writes `0.4` for one task and `4 * VOXEL_SIZE` for the other).
    pub fall_below: Option<f64>,
    /// The robot has turned over when its orientation is strictly between these angles.
    pub turned_over: Option<(f64, f64)>,
}

/// Turned over: between a quarter and three quarters of a turn.
const UPSIDE_DOWN: (f64, f64) = (PI / 2.0, 3.0 * PI / 2.0);

impl Traverse {
    /// `UpStepper-v0`: goal 69; turned over within 15° more on each side than the others.
    pub const UP_STEPPER: Traverse = Traverse {
        name: UP_STEPPER_TASK,
        goal_voxels: Some(69.0),
        fall_below: None,
        turned_over: Some((PI / 2.0 - PI / 12.0, 3.0 * PI / 2.0 + PI / 12.0)),
    };
    /// `DownStepper-v0`: goal 74.
    pub const DOWN_STEPPER: Traverse = Traverse {
        name: DOWN_STEPPER_TASK,
        goal_voxels: Some(74.0),
        fall_below: None,
        turned_over: Some(UPSIDE_DOWN),
    };
    /// `ObstacleTraverser-v0`: goal 79.
    pub const OBSTACLE_TRAVERSER: Traverse = Traverse {
        name: OBSTACLE_TRAVERSER_TASK,
        goal_voxels: Some(79.0),
        fall_below: None,
        turned_over: Some(UPSIDE_DOWN),
    };
    /// `ObstacleTraverser-v1`: goal 59, turning over allowed.
    pub const OBSTACLE_TRAVERSER_V1: Traverse = Traverse {
        name: OBSTACLE_TRAVERSER_V1_TASK,
        goal_voxels: Some(59.0),
        fall_below: None,
        turned_over: None,
    };
    /// `Hurdler-v0`: no goal.
    pub const HURDLER: Traverse = Traverse {
        name: HURDLER_TASK,
        goal_voxels: None,
        fall_below: None,
        turned_over: Some(UPSIDE_DOWN),
    };
    /// `PlatformJumper-v0`: no goal; falls below 0.4.
    pub const PLATFORM_JUMPER: Traverse = Traverse {
        name: PLATFORM_JUMPER_TASK,
        goal_voxels: None,
        fall_below: Some(0.4),
        turned_over: Some(UPSIDE_DOWN),
    };
    /// `GapJumper-v0`: no goal; falls below 4 voxels; turning over allowed.
    pub const GAP_JUMPER: Traverse = Traverse {
        name: GAP_JUMPER_TASK,
        goal_voxels: None,
        fall_below: Some(4.0 * BENCHMARK_UNIT),
        turned_over: None,
    };
    /// `Traverser-v0`: goal 59; turning over allowed.
    pub const TRAVERSER: Traverse = Traverse {
        name: TRAVERSER_TASK,
        goal_voxels: Some(59.0),
        fall_below: None,
        turned_over: None,
    };
}

/// One traversal task for one robot (see the [module](self) documentation).
#[derive(Debug, Clone)]
pub struct TraverseTask {
    kind: Traverse,
    points: usize,
    floor: TerrainSight,
    /// The objects of the terrain that moves, where the floor is seen over them.
    moving: Vec<usize>,
}

impl TraverseTask {
    /// The task `kind` for a robot of `points` point masses over the terrain `floor` sees.
    pub fn new(kind: Traverse, points: usize, floor: TerrainSight) -> Self {
        TraverseTask {
            kind,
            points,
            floor,
            moving: Vec::new(),
        }
    }

    /// The task `kind` for a robot of `points` point masses, seeing the floor over the
    /// objects `terrain` of the world's model where they are at each step.
    pub fn over_moving_terrain(kind: Traverse, points: usize, terrain: Vec<usize>) -> Self {
        TraverseTask {
            kind,
            points,
            floor: TerrainSight::of_moving_terrain(TRAVERSE_SIGHT, false),
            moving: terrain,
        }
    }
}

impl Task for TraverseTask {
    fn name(&self) -> &str {
        self.kind.name
    }

    fn reads_velocities(&self) -> bool {
        true
    }

    fn reads_orientation(&self) -> bool {
        true
    }

    fn ends_on_non_finite(&self) -> bool {
        false
    }

    fn moving_terrain(&self) -> &[usize] {
        &self.moving
    }

    fn observation_len(&self) -> usize {
        body_observation_len(self.points, true, Some(&self.floor))
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        body_observation(lane, true, Some(&self.floor), out);
    }

    fn reward(&self, step: &StepView<'_>, _state: &mut [f64]) -> Reward {
        let x = mean_of_scaled(step.after.xs);
        let mut reward = unless_unstable(x - mean_of_scaled(step.xs_before), step.self_collision);
        if let Some(goal) = self.kind.goal_voxels {
            if x > goal * BENCHMARK_UNIT {
                reward.terminated = true;
                reward.value += GOAL_BONUS;
            }
        }
        if let Some(floor) = self.kind.fall_below {
            if mean_of_scaled(step.after.ys) < floor {
                reward.terminated = true;
                reward.value -= FAILURE_PENALTY;
            }
        }
        if let Some((low, high)) = self.kind.turned_over {
            let orientation = step.after.internal.orientation();
            if orientation > low && orientation < high {
                reward.terminated = true;
                reward.value -= FAILURE_PENALTY;
            }
        }
        reward
    }

    fn score(&self, lane: &LaneView<'_>, episode_return: f64) -> Score {
        return_score(lane, episode_return)
    }
}

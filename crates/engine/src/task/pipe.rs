//! EvoGym 2.0's `Climber-v2` (`evogym.envs.climb:Climb2`), to the bit: the robot at voxel
//! (1, 1) inside a winding pipe of fixed voxels, rewarded for rising and, a fifth as much, for
//! moving right. tests/reference/README.md describes the measured episodes it is checked
//! against. In EvoGym's arithmetic ([`super::evogym`]):
//!
//! - observation: the mean velocity (x, y) times 0.1, the robot's orientation (radians),
//!   every point's position minus the mean (all x then all y) times 0.1, then the ceiling seen
//!   3 columns to each side of the centre of mass over the object `pipe`
//!   ([`TerrainSight::ceiling`]): `3 + 2 n + 7` values;
//! - reward: the rise of the mean point plus 0.2 times its move in x (positions times 0.1),
//!   minus 3 when the self-collision test fired, which alone ends an episode early.

use crate::episode::Score;

use super::evogym::{
    body_observation, body_observation_len, mean_of_scaled, return_score, unless_unstable,
    TerrainSight,
};
use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment id of the climb through the pipe.
pub const CLIMBER_PIPE_TASK: &str = "Climber-v2";
/// Columns of ceiling the robot sees on each side (EvoGym's `self.sight_dist`).
pub const PIPE_SIGHT: usize = 3;
/// What a voxel to the right is worth against a voxel up.
const SIDEWAYS_WEIGHT: f64 = 0.2;

/// `Climber-v2` for one robot (see the [module](self) documentation).
#[derive(Debug, Clone)]
pub struct PipeClimberTask {
    points: usize,
    ceiling: TerrainSight,
}

impl PipeClimberTask {
    /// `Climber-v2` for a robot of `points` point masses under the terrain `ceiling` sees.
    pub fn new(points: usize, ceiling: TerrainSight) -> Self {
        PipeClimberTask { points, ceiling }
    }
}

impl Task for PipeClimberTask {
    fn name(&self) -> &str {
        CLIMBER_PIPE_TASK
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

    fn observation_len(&self) -> usize {
        body_observation_len(self.points, true, Some(&self.ceiling))
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        body_observation(lane, true, Some(&self.ceiling), out);
    }

    fn reward(&self, step: &StepView<'_>, _state: &mut [f64]) -> Reward {
        let (x1, y1) = (
            mean_of_scaled(step.xs_before),
            mean_of_scaled(step.ys_before),
        );
        let (x2, y2) = (mean_of_scaled(step.after.xs), mean_of_scaled(step.after.ys));
        unless_unstable((y2 - y1) + (x2 - x1) * SIDEWAYS_WEIGHT, step.self_collision)
    }

    fn score(&self, lane: &LaneView<'_>, episode_return: f64) -> Score {
        return_score(lane, episode_return)
    }
}

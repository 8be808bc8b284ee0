//! EvoGym 2.0's `Jumper-v0` (`evogym.envs.jump:StationaryJump`), to the bit: the robot at
//! voxel (32, 1) on a flat ground, rewarded for rising and penalised for drifting sideways.
//! tests/reference/README.md describes the measured episodes it is checked against. In
//! EvoGym's arithmetic ([`super::evogym`]):
//!
//! - observation: the mean velocity (x, y) times 0.1, every point's position minus the mean
//!   position (all x then all y) times 0.1, then the floor seen 2 columns to each side of the
//!   centre of mass ([`TerrainSight`] over the object `ground`): `2 + 2 n + 5` values;
//! - reward: 10 times the rise of the mean point minus 5 times the absolute change of its x
//!   (both from positions times 0.1), minus 3 when the self-collision test fired, which
//!   alone ends an episode early.

use crate::episode::Score;

use super::evogym::{
    body_observation, body_observation_len, mean_of_scaled, return_score, unless_unstable,
    TerrainSight,
};
use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment id of the jump.
pub const JUMPER_TASK: &str = "Jumper-v0";
/// Columns of floor the robot sees on each side (EvoGym's `self.sight_dist`).
pub const JUMPER_SIGHT: usize = 2;

/// `Jumper-v0` for one robot (see the [module](self) documentation).
#[derive(Debug, Clone)]
pub struct JumperTask {
    points: usize,
    floor: TerrainSight,
}

impl JumperTask {
    /// `Jumper-v0` for a robot of `points` point masses over the terrain `floor` sees.
    pub fn new(points: usize, floor: TerrainSight) -> Self {
        JumperTask { points, floor }
    }
}

impl Task for JumperTask {
    fn name(&self) -> &str {
        JUMPER_TASK
    }

    fn reads_velocities(&self) -> bool {
        true
    }

    fn ends_on_non_finite(&self) -> bool {
        false
    }

    fn observation_len(&self) -> usize {
        body_observation_len(self.points, false, Some(&self.floor))
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        body_observation(lane, false, Some(&self.floor), out);
    }

    fn reward(&self, step: &StepView<'_>, _state: &mut [f64]) -> Reward {
        let (x1, y1) = (
            mean_of_scaled(step.xs_before),
            mean_of_scaled(step.ys_before),
        );
        let (x2, y2) = (mean_of_scaled(step.after.xs), mean_of_scaled(step.after.ys));
        unless_unstable(
            (y2 - y1) * 10.0 - (x2 - x1).abs() * 5.0,
            step.self_collision,
        )
    }

    fn score(&self, lane: &LaneView<'_>, episode_return: f64) -> Score {
        return_score(lane, episode_return)
    }
}

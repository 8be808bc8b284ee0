//! EvoGym 2.0's walking tasks, to the bit: `Walker-v0` (`evogym.envs.walk:WalkingFlat`, a
//! robot at voxel (1, 1) of a flat 100-voxel ground) and `BridgeWalker-v0`
//! (`evogym.envs.walk:SoftBridge`, a robot at (2, 5) on a soft bridge whose ends are fixed);
//! and the two climbs that are walks upwards, `Climber-v0` (`evogym.envs.climb:Climb0`, a
//! robot at (1, 1) in a vertical shaft) and `Climber-v1` (`Climb1`, a shaft with soft
//! walls); and `CaveCrawler-v0` (`evogym.envs.walk:Duck`, a robot at (1, 2) crawling
//! through a cave of soft and fixed voxels that gives as it passes). tests/reference/README.md
//! describes the measured episodes they are checked against.
//!
//! The arithmetic is EvoGym's, written out in its order ([`super::evogym`]):
//!
//! - observation: the mean velocity (x, y) times 0.1, for `BridgeWalker-v0` then the robot's
//!   orientation (EvoGym's `object_orientation_at_time`, radians, not scaled), then every
//!   point's position minus the mean position, all x then all y, times 0.1 (`2 + 2 n`
//!   values, `3 + 2 n` with the orientation); `CaveCrawler-v0` adds the cave's floor and
//!   ceiling seen 5 columns to each side of the centre of mass, where the cave's points are
//!   after the step ([`TerrainSight::of_moving_terrain`]; `2 + 2 n + 22` values);
//! - reward: the mean x (the climbs: y) after the step minus before (both from positions
//!   times 0.1), minus 3 when the self-collision test fired (which also terminates), plus 1
//!   once the mean passes the goal (99 voxels on `Walker-v0`, 60 on `BridgeWalker-v0`, 69
//!   on `CaveCrawler-v0`, a
//!   height of 86 on `Climber-v0` and 65 on `Climber-v1`; which terminates too);
//! - no fitness of its own beyond the episode's return; [`Task::score`] gives the paper's
//!   displacement form so that a walker run ranks like the platform.

use crate::episode::Score;

use super::evogym::{
    body_observation, body_observation_len, mean_of_scaled, return_score, unless_unstable,
    TerrainSight, BENCHMARK_UNIT,
};
use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment id of the flat walk.
pub const WALKER_TASK: &str = "Walker-v0";
/// EvoGym's environment id of the walk over the soft bridge.
pub const BRIDGE_WALKER_TASK: &str = "BridgeWalker-v0";
/// EvoGym's environment id of the crawl through the soft cave.
pub const CAVE_CRAWLER_TASK: &str = "CaveCrawler-v0";
/// Columns of the cave's floor and ceiling the crawler sees on each side (EvoGym's
/// `self.sight_dist`).
pub const CAVE_SIGHT: usize = 5;
/// EvoGym's environment id of the climb up the rigid shaft.
pub const CLIMBER_TASK: &str = "Climber-v0";
/// EvoGym's environment id of the climb up the shaft with soft walls.
pub const CLIMBER_SOFT_TASK: &str = "Climber-v1";

/// The bonus for reaching the goal.
const GOAL_BONUS: f64 = 1.0;

/// One of EvoGym's walking tasks for a robot of `points` point masses.
#[derive(Debug, Clone)]
pub struct WalkerTask {
    name: &'static str,
    points: usize,
    /// The reward gained, and the episode's end, once the mean passes this many voxels.
    goal_voxels: f64,
    /// The walk goes up (the climbs: rewards and the goal count y) rather than right.
    upwards: bool,
    /// The observation holds the robot's orientation after its velocity.
    orientation: bool,
    /// The terrain object whose floor and ceiling the observation ends with, where it is
    /// now (`CaveCrawler-v0`'s cave): its index in the model and the two sights.
    cave: Option<([usize; 1], [TerrainSight; 2])>,
}

impl WalkerTask {
    /// `Walker-v0` for a robot of `points` point masses.
    pub fn new(points: usize) -> Self {
        WalkerTask {
            name: WALKER_TASK,
            points,
            goal_voxels: 99.0,
            upwards: false,
            orientation: false,
            cave: None,
        }
    }

    /// `BridgeWalker-v0` for a robot of `points` point masses.
    pub fn bridge_walker(points: usize) -> Self {
        WalkerTask {
            name: BRIDGE_WALKER_TASK,
            points,
            goal_voxels: 60.0,
            upwards: false,
            orientation: true,
            cave: None,
        }
    }

    /// `CaveCrawler-v0` for a robot of `points` point masses, in the cave that is object
    /// `cave` of the world's model.
    pub fn cave_crawler(points: usize, cave: usize) -> Self {
        WalkerTask {
            name: CAVE_CRAWLER_TASK,
            points,
            goal_voxels: 69.0,
            upwards: false,
            orientation: false,
            cave: Some((
                [cave],
                [
                    TerrainSight::of_moving_terrain(CAVE_SIGHT, false),
                    TerrainSight::of_moving_terrain(CAVE_SIGHT, true),
                ],
            )),
        }
    }

    /// `Climber-v0` for a robot of `points` point masses.
    pub fn climber(points: usize) -> Self {
        WalkerTask {
            name: CLIMBER_TASK,
            points,
            goal_voxels: 86.0,
            upwards: true,
            orientation: false,
            cave: None,
        }
    }

    /// `Climber-v1` for a robot of `points` point masses.
    pub fn soft_climber(points: usize) -> Self {
        WalkerTask {
            name: CLIMBER_SOFT_TASK,
            points,
            goal_voxels: 65.0,
            upwards: true,
            orientation: false,
            cave: None,
        }
    }
}

impl Task for WalkerTask {
    fn name(&self) -> &str {
        self.name
    }

    fn reads_velocities(&self) -> bool {
        true
    }

    fn reads_orientation(&self) -> bool {
        self.orientation
    }

    fn ends_on_non_finite(&self) -> bool {
        false
    }

    fn moving_terrain(&self) -> &[usize] {
        self.cave.as_ref().map_or(&[], |(cave, _)| cave)
    }

    fn observation_len(&self) -> usize {
        let sights = self
            .cave
            .as_ref()
            .map_or(0, |(_, [floor, ceiling])| floor.len() + ceiling.len());
        body_observation_len(self.points, self.orientation, None) + sights
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        let body = body_observation_len(self.points, self.orientation, None);
        body_observation(lane, self.orientation, None, &mut out[..body]);
        if let Some((_, [floor, ceiling])) = &self.cave {
            let (below, above) = out[body..].split_at_mut(floor.len());
            floor.observe(lane, below);
            ceiling.observe(lane, above);
        }
    }

    fn reward(&self, step: &StepView<'_>, _state: &mut [f64]) -> Reward {
        let (before, after) = if self.upwards {
            (step.ys_before, step.after.ys)
        } else {
            (step.xs_before, step.after.xs)
        };
        let (before, after) = (mean_of_scaled(before), mean_of_scaled(after));
        let mut reward = unless_unstable(after - before, step.self_collision);
        if after > self.goal_voxels * BENCHMARK_UNIT {
            reward.terminated = true;
            reward.value += GOAL_BONUS;
        }
        reward
    }

    fn score(&self, lane: &LaneView<'_>, episode_return: f64) -> Score {
        return_score(lane, episode_return)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::still_lane;

    /// The step's reward for a robot of two points moved from `before` to `after` (voxels,
    /// both points at the same place).
    fn reward(task: &WalkerTask, before: (f64, f64), after: (f64, f64)) -> Reward {
        let (xs, ys) = ([after.0; 2], [after.1; 2]);
        task.reward(
            &StepView {
                after: still_lane(&xs, &ys),
                xs_before: &[before.0; 2],
                ys_before: &[before.1; 2],
                object_xs_before: &[],
                object_ys_before: &[],
                self_collision: false,
            },
            &mut [],
        )
    }

    #[test]
    fn passing_the_goal_along_the_tasks_axis_ends_the_episode_with_the_bonus() {
        // EvoGym compares the mean in benchmark units with `goal * 0.1`.
        let walk = WalkerTask::new(2);
        assert!(!reward(&walk, (98.0, 50.0), (99.0, 50.0)).terminated);
        let done = reward(&walk, (98.5, 50.0), (99.5, 50.0));
        assert!(done.terminated);
        assert_eq!(done.value, 99.5 * 0.1 - 98.5 * 0.1 + 1.0);
        let climb = WalkerTask::climber(2);
        // Far to the right but not high enough: a climb counts y only.
        assert!(!reward(&climb, (1.0, 80.0), (200.0, 85.0)).terminated);
        let done = reward(&climb, (1.0, 85.5), (1.0, 86.5));
        assert!(done.terminated);
        assert_eq!(done.value, 86.5 * 0.1 - 85.5 * 0.1 + 1.0);
        assert!(reward(&WalkerTask::soft_climber(2), (1.0, 64.0), (1.0, 65.5)).terminated);
        assert!(!reward(&WalkerTask::bridge_walker(2), (59.0, 1.0), (59.9, 1.0)).terminated);
    }
}

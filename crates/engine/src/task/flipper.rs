//! EvoGym 2.0's `Flipper-v0` (`evogym.envs.flip:Flipping`), to the bit: the robot at voxel
//! (60, 1) on a flat ground, rewarded for turning counter-clockwise, over and over.
//! tests/reference/README.md describes the measured episodes it is checked against. In
//! EvoGym's arithmetic ([`super::evogym`]):
//!
//! - observation: the robot's orientation (radians, in [0, 2π)), then every point's
//!   position minus the mean position, all x then all y, times 0.1 (`1 + 2 n` values);
//! - reward: the change of the orientation unwrapped by the flips counted so far,
//!   `(2 f₂ · π + θ₂) − (2 f₁ · π + θ₁)`, where the count `f` goes down by one when the
//!   orientation jumps from below π/3 to above 5π/3 (a turn back across 0) and up by one the
//!   other way; minus 3 when the self-collision test fired;
//! - termination: the self-collision test, or the centre of mass left of x = 0.1 (one voxel,
//!   in benchmark units);
//! - the count and the last orientation are the task's carried state ([`Task::state_len`]):
//!   every lane keeps its own, started at 0 flips and the orientation at time 0.
//!
//! The episode's fitness is the paper's displacement form, as for the walks.

use std::f64::consts::PI;

use crate::episode::Score;

use super::evogym::{
    mean_of_scaled, relative_positions, return_score, unless_unstable, BENCHMARK_UNIT,
};
use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment id of the flips.
pub const FLIPPER_TASK: &str = "Flipper-v0";

/// Where the state keeps the flips counted so far (a whole number).
const FLIPS: usize = 0;
/// Where the state keeps the orientation after the last step.
const LAST_ORIENTATION: usize = 1;

/// `Flipper-v0` for one robot (see the [module](self) documentation).
#[derive(Debug, Clone)]
pub struct FlipperTask {
    points: usize,
}

impl FlipperTask {
    /// `Flipper-v0` for a robot of `points` point masses.
    pub fn new(points: usize) -> Self {
        FlipperTask { points }
    }
}

/// One step of EvoGym's flip count: from `flips` flips and the orientation `before` to the
/// orientation `after`, the reward (before any penalty) and the new count. EvoGym writes
/// `self.num_flips * 2 * math.pi + ort` with an integer count: the product `2 f` is exact,
/// then times π, then plus the orientation, in that order.
pub fn flip_step(flips: i64, before: f64, after: f64) -> (f64, i64) {
    let unwrapped_before = (flips * 2) as f64 * PI + before;
    let mut flips = flips;
    if before < PI / 3.0 && after > 5.0 * PI / 3.0 {
        flips -= 1;
    }
    if before > 5.0 * PI / 3.0 && after < PI / 3.0 {
        flips += 1;
    }
    ((flips * 2) as f64 * PI + after - unwrapped_before, flips)
}

impl Task for FlipperTask {
    fn name(&self) -> &str {
        FLIPPER_TASK
    }

    fn reads_orientation(&self) -> bool {
        true
    }

    fn ends_on_non_finite(&self) -> bool {
        false
    }

    fn observation_len(&self) -> usize {
        1 + 2 * self.points
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        out[0] = lane.internal.orientation();
        relative_positions(lane, &mut out[1..1 + 2 * lane.xs.len()]);
    }

    fn state_len(&self) -> usize {
        2
    }

    fn start_state(&self, lane: &LaneView<'_>, state: &mut [f64]) {
        state[FLIPS] = 0.0;
        state[LAST_ORIENTATION] = lane.internal.orientation();
    }

    fn reward(&self, step: &StepView<'_>, state: &mut [f64]) -> Reward {
        let after = step.after.internal.orientation();
        // The count is a small whole number kept in an f64: exact.
        let (value, flips) = flip_step(state[FLIPS] as i64, state[LAST_ORIENTATION], after);
        state[FLIPS] = flips as f64;
        state[LAST_ORIENTATION] = after;
        let mut reward = unless_unstable(value, step.self_collision);
        if mean_of_scaled(step.after.xs) < BENCHMARK_UNIT {
            reward.terminated = true;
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

    #[test]
    fn a_turn_across_zero_counterclockwise_counts_a_flip_and_earns_the_small_turn() {
        let (reward, flips) = flip_step(0, 2.0 * PI - 0.1, 0.05);
        assert_eq!(flips, 1);
        assert!((reward - 0.15).abs() < 1e-12, "{reward}");
    }

    #[test]
    fn a_turn_back_across_zero_takes_a_flip_away_and_costs_the_small_turn() {
        let (reward, flips) = flip_step(3, 0.05, 2.0 * PI - 0.1);
        assert_eq!(flips, 2);
        assert!((reward + 0.15).abs() < 1e-12, "{reward}");
    }

    #[test]
    fn a_turn_that_does_not_cross_zero_keeps_the_count() {
        let (reward, flips) = flip_step(-2, 1.0, 2.5);
        assert_eq!(flips, -2);
        assert_eq!(reward, (-4.0 * PI + 2.5) - (-4.0 * PI + 1.0));
    }
}

//! EvoGym 2.0's `Walker-v0` (`evogym.envs.walk:WalkingFlat`), to the bit: a robot at voxel
//! (1, 1) of a flat 100-voxel ground (tests/reference/README.md describes the measured
//! episodes this is checked against).
//!
//! EvoGym's environment reads positions and velocities in its benchmark units (EvoSim's
//! voxel units times 0.1) and reduces them with numpy, whose means over a point array's
//! second axis add the values one after the other (the array is Fortran-ordered, so that
//! axis is not the contiguous one and numpy does not use its pairwise sum). The arithmetic
//! here is written out in that order:
//!
//! - observation: the mean velocity (x, y) times 0.1, then every point's position minus
//!   the mean position, all x then all y, times 0.1 (`2 + 2 n` values);
//! - reward: the mean x after the step minus before (both from positions times 0.1), minus
//!   3 when the self-collision test fired (which also terminates), plus 1 once the mean x
//!   passes 99 voxels (which terminates too);
//! - no fitness of its own beyond the episode's return; [`Task::score`] gives the paper's
//!   displacement form so that a walker run ranks like the platform.

use crate::episode::{FallPenalty, Score};

use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment id.
pub const WALKER_TASK: &str = "Walker-v0";

/// EvoGym's benchmark unit: positions and velocities of EvoSim (voxel units) times this.
const BENCHMARK_UNIT: f64 = 0.1;
/// The reward lost when the self-collision test fires ("SIMULATION UNSTABLE").
const UNSTABLE_PENALTY: f64 = 3.0;
/// The reward gained, and the episode's end, once the mean x passes this many voxels.
const GOAL_VOXELS: f64 = 99.0;
/// The bonus for reaching it.
const GOAL_BONUS: f64 = 1.0;

/// `Walker-v0` for a robot of `points` point masses.
#[derive(Debug, Clone)]
pub struct WalkerTask {
    points: usize,
}

impl WalkerTask {
    /// The task for a robot of `points` point masses.
    pub fn new(points: usize) -> Self {
        WalkerTask { points }
    }
}

/// numpy's `add.reduce` along a strided axis: the first value, then each next one added.
fn sum_in_order(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut values = values.into_iter();
    let first = values.next().unwrap_or(0.0);
    values.fold(first, |total, value| total + value)
}

/// `np.mean(a * 0.1, axis=1)[0]`-style: the mean of `values` each scaled first.
fn mean_of_scaled(values: &[f64]) -> f64 {
    sum_in_order(values.iter().map(|v| v * BENCHMARK_UNIT)) / values.len() as f64
}

/// The mean of `values`, summed in order.
fn mean(values: &[f64]) -> f64 {
    sum_in_order(values.iter().copied()) / values.len() as f64
}

impl Task for WalkerTask {
    fn name(&self) -> &str {
        WALKER_TASK
    }

    fn reads_velocities(&self) -> bool {
        true
    }

    fn ends_on_non_finite(&self) -> bool {
        false
    }

    fn observation_len(&self) -> usize {
        2 + 2 * self.points
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        let n = lane.xs.len();
        out[0] = mean(lane.vxs) * BENCHMARK_UNIT;
        out[1] = mean(lane.vys) * BENCHMARK_UNIT;
        let (cx, cy) = (mean(lane.xs), mean(lane.ys));
        for i in 0..n {
            out[2 + i] = (lane.xs[i] - cx) * BENCHMARK_UNIT;
            out[2 + n + i] = (lane.ys[i] - cy) * BENCHMARK_UNIT;
        }
    }

    fn reward(&self, step: &StepView<'_>) -> Reward {
        let before = mean_of_scaled(step.xs_before);
        let after = mean_of_scaled(step.after.xs);
        let mut value = after - before;
        let mut terminated = step.self_collision;
        if step.self_collision {
            value -= UNSTABLE_PENALTY;
        }
        if after > GOAL_VOXELS * BENCHMARK_UNIT {
            terminated = true;
            value += GOAL_BONUS;
        }
        Reward { value, terminated }
    }

    fn score(&self, lane: &LaneView<'_>) -> Score {
        crate::episode::score(
            (lane.initial_xs, lane.initial_ys),
            (lane.xs, lane.ys),
            &[],
            FallPenalty::None,
        )
    }
}

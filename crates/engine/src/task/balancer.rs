//! EvoGym 2.0's balancing tasks, to the bit: `Balancer-v0` (`evogym.envs.balance:Balance`,
//! the robot at (15, 3) on top of a pole) and `Balancer-v1` (`BalanceJump`, the robot at
//! (10, 1) beside it, to jump onto it). tests/reference/README.md describes the measured
//! episodes they are checked against. In EvoGym's arithmetic ([`super::evogym`]):
//!
//! - observation: the robot's orientation (radians), then every point's position minus the
//!   mean position, all x then all y, times 0.1 (`1 + 2 n` values);
//! - reward: how much closer the centre of mass came to a target, in x and in y:
//!   `|tx − cx before| − |tx − cx after|`, plus `|ty − cy before| − |ty − cy after|` (all
//!   times 0.1; the target (17, 5) voxels for `Balancer-v0`, (17.5, 6) for `Balancer-v1`),
//!   minus 3 when the self-collision test fired, which alone terminates;
//! - the episode's fitness is the paper's displacement form, as for the walks.

use crate::episode::Score;

use super::evogym::{
    mean_of_scaled, relative_positions, return_score, unless_unstable, BENCHMARK_UNIT,
};
use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment id of the balance on the pole.
pub const BALANCER_TASK: &str = "Balancer-v0";
/// EvoGym's environment id of the jump onto the pole.
pub const BALANCER_JUMP_TASK: &str = "Balancer-v1";

/// One of EvoGym's balancing tasks for a robot of `points` point masses.
#[derive(Debug, Clone)]
pub struct BalancerTask {
    name: &'static str,
    points: usize,
    /// The centre of mass's target, voxels (EvoGym writes `17*self.VOXEL_SIZE` and so on).
    target: (f64, f64),
}

impl BalancerTask {
    /// `Balancer-v0` for a robot of `points` point masses.
    pub fn new(points: usize) -> Self {
        BalancerTask {
            name: BALANCER_TASK,
            points,
            target: (17.0, 5.0),
        }
    }

    /// `Balancer-v1` for a robot of `points` point masses.
    pub fn jump(points: usize) -> Self {
        BalancerTask {
            name: BALANCER_JUMP_TASK,
            points,
            target: (17.5, 6.0),
        }
    }
}

impl Task for BalancerTask {
    fn name(&self) -> &str {
        self.name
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

    fn reward(&self, step: &StepView<'_>, _state: &mut [f64]) -> Reward {
        let (tx, ty) = (
            self.target.0 * BENCHMARK_UNIT,
            self.target.1 * BENCHMARK_UNIT,
        );
        let (x1, y1) = (
            mean_of_scaled(step.xs_before),
            mean_of_scaled(step.ys_before),
        );
        let (x2, y2) = (mean_of_scaled(step.after.xs), mean_of_scaled(step.after.ys));
        let mut value = (tx - x1).abs() - (tx - x2).abs();
        value += (ty - y1).abs() - (ty - y2).abs();
        unless_unstable(value, step.self_collision)
    }

    fn score(&self, lane: &LaneView<'_>, episode_return: f64) -> Score {
        return_score(lane, episode_return)
    }
}

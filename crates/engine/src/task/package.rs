//! EvoGym 2.0's tasks of moving a package (`evogym.envs.manipulate`), to the bit:
//! `Carrier-v0` (`CarrySmallRect`: carry it along the ground), `Carrier-v1`
//! (`CarrySmallRectToTable`: onto a table), `Pusher-v0` (`PushSmallRect`: push it along) and
//! `Pusher-v1` (`PushSmallRectOnOppositeSide`: push it from the other side), `Thrower-v0`
//! (`ThrowSmallRect`: throw it) and `Lifter-v0` (`LiftSmallRect`: lift it out of a hole).
//! tests/reference/README.md describes the measured episodes they are checked against. In
//! EvoGym's arithmetic ([`super::evogym`]; every mean from positions or velocities times
//! 0.1, summed in order):
//!
//! - observation: the robot's mean velocity (x, y), the package's mean position minus the
//!   robot's (x, y), the package's mean velocity (x, y), then every robot point's position
//!   minus the robot's mean (all x then all y) times 0.1: `6 + 2 n` values (`Lifter-v0`:
//!   the package's orientation after the first six, `7 + 2 n`);
//! - reward, with the means before (1) and after (2) the step of the package (p) and the
//!   robot (r):
//!   - `Carrier-v0`: `0.5 (px2 − px1) + 0.5 (rx2 − rx1)`;
//!   - `Carrier-v1`: `|4 − rx1| − |4 − rx2|` (EvoGym's code computes a term for the package
//!     too, then overwrites it with this one; so does this);
//!   - `Pusher-v0/v1`: `0.75 (px2 − px1) + 0.5 (rx2 − rx1) + |rx1 − px1| − |rx2 − px2|`;
//!   - `Thrower-v0`: `(px2 − px1) + m`, where `m = 0.25 (rx1 − rx2)`, negated when `rx2 < 0`
//!     (the robot is penalised for following the package), and no height term;
//!   - `Lifter-v0`: `10 (py2 − py1) + 10 (|0.55 − px1| − |0.55 − px2|)`, plus
//!     `20 (ry2 − ry1)` while the robot is below 0.3, and no package height term;
//!
//!   plus `10 (py2 − py1)` while the package is below a height (`Carrier-v0` 0.3, `Carrier-v1`
//!   0.6, or 0.4 once the package is past x = 2, `Pusher` 0), minus 3 when the self-collision
//!   test fired (which ends the episode), plus 1 once the robot's mean x passes the goal (99
//!   voxels; `Pusher-v1` 69; `Carrier-v1` has none), which ends it too.

use crate::episode::Score;

use super::evogym::{
    mean_of_scaled, relative_positions, return_score, unless_unstable, BENCHMARK_UNIT,
};
use super::{LaneView, Reward, StepView, Task};

/// The bonus for reaching the goal.
const GOAL_BONUS: f64 = 1.0;

/// Which of the package tasks (see the [module](self) documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PackageKind {
    /// `Carrier-v0`.
    Carry,
    /// `Carrier-v1`.
    CarryToTable,
    /// `Pusher-v0`.
    Push,
    /// `Pusher-v1`.
    PushFromTheOtherSide,
    /// `Thrower-v0`.
    Throw,
    /// `Lifter-v0`.
    Lift,
}

impl PackageKind {
    /// EvoGym's environment id.
    pub fn name(self) -> &'static str {
        match self {
            PackageKind::Carry => "Carrier-v0",
            PackageKind::CarryToTable => "Carrier-v1",
            PackageKind::Push => "Pusher-v0",
            PackageKind::PushFromTheOtherSide => "Pusher-v1",
            PackageKind::Throw => "Thrower-v0",
            PackageKind::Lift => "Lifter-v0",
        }
    }

    /// The robot's goal, voxels, if the task has one.
    fn goal_voxels(self) -> Option<f64> {
        match self {
            PackageKind::Carry | PackageKind::Push => Some(99.0),
            PackageKind::PushFromTheOtherSide => Some(69.0),
            PackageKind::CarryToTable | PackageKind::Throw | PackageKind::Lift => None,
        }
    }
}

/// One package task for one robot (see the [module](self) documentation).
#[derive(Debug, Clone)]
pub struct PackageTask {
    kind: PackageKind,
    points: usize,
    /// The package's load-order index in the world's model.
    package: usize,
}

impl PackageTask {
    /// The task `kind` for a robot of `points` point masses and the package, object
    /// `package` of the world's model.
    pub fn new(kind: PackageKind, points: usize, package: usize) -> Self {
        PackageTask {
            kind,
            points,
            package,
        }
    }
}

impl Task for PackageTask {
    fn name(&self) -> &str {
        self.kind.name()
    }

    fn reads_velocities(&self) -> bool {
        true
    }

    fn watched_object(&self) -> Option<usize> {
        Some(self.package)
    }

    fn reads_orientation(&self) -> bool {
        self.kind == PackageKind::Lift
    }

    fn ends_on_non_finite(&self) -> bool {
        false
    }

    fn observation_len(&self) -> usize {
        6 + usize::from(self.reads_orientation()) + 2 * self.points
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        let package = &lane.object;
        let (rx, ry) = (mean_of_scaled(lane.xs), mean_of_scaled(lane.ys));
        out[0] = mean_of_scaled(lane.vxs);
        out[1] = mean_of_scaled(lane.vys);
        out[2] = mean_of_scaled(package.xs) - rx;
        out[3] = mean_of_scaled(package.ys) - ry;
        out[4] = mean_of_scaled(package.vxs);
        out[5] = mean_of_scaled(package.vys);
        let mut at = 6;
        if self.reads_orientation() {
            out[6] = package.internal.orientation();
            at = 7;
        }
        relative_positions(lane, &mut out[at..at + 2 * lane.xs.len()]);
    }

    fn reward(&self, step: &StepView<'_>, _state: &mut [f64]) -> Reward {
        let package = &step.after.object;
        let (px1, py1) = (
            mean_of_scaled(step.object_xs_before),
            mean_of_scaled(step.object_ys_before),
        );
        let (px2, py2) = (mean_of_scaled(package.xs), mean_of_scaled(package.ys));
        let rx1 = mean_of_scaled(step.xs_before);
        let rx2 = mean_of_scaled(step.after.xs);
        let (mut value, low) = match self.kind {
            PackageKind::Carry => {
                let mut value = (px2 - px1) * 0.5;
                value += (rx2 - rx1) * 0.5;
                (value, Some(3.0 * BENCHMARK_UNIT))
            }
            PackageKind::CarryToTable => {
                let target = 40.0 * BENCHMARK_UNIT;
                let value = (target - rx1).abs() - (target - rx2).abs();
                let low = if px2 > 20.0 * BENCHMARK_UNIT {
                    4.0
                } else {
                    6.0
                };
                (value, Some(low * BENCHMARK_UNIT))
            }
            PackageKind::Push | PackageKind::PushFromTheOtherSide => {
                let mut value = (px2 - px1) * 0.75;
                value += (rx2 - rx1) * 0.5;
                value += (rx1 - px1).abs() - (rx2 - px2).abs();
                (value, Some(0.0 * BENCHMARK_UNIT))
            }
            PackageKind::Throw => {
                let mut motion = (rx1 - rx2) * 0.25;
                if rx2 < 0.0 {
                    motion *= -1.0;
                }
                (px2 - px1 + motion, None)
            }
            PackageKind::Lift => {
                let mut value = (py2 - py1) * 10.0;
                let goal = 5.5 * BENCHMARK_UNIT;
                value += ((goal - px1).abs() - (goal - px2).abs()) * 10.0;
                let ry1 = mean_of_scaled(step.ys_before);
                let ry2 = mean_of_scaled(step.after.ys);
                if ry2 < 3.0 * BENCHMARK_UNIT {
                    value += 20.0 * (ry2 - ry1);
                }
                (value, None)
            }
        };
        if low.is_some_and(|low| py2 < low) {
            value += 10.0 * (py2 - py1);
        }
        let mut reward = unless_unstable(value, step.self_collision);
        if let Some(goal) = self.kind.goal_voxels() {
            if rx2 > goal * BENCHMARK_UNIT {
                reward.terminated = true;
                reward.value += GOAL_BONUS;
            }
        }
        reward
    }

    fn score(&self, lane: &LaneView<'_>, episode_return: f64) -> Score {
        return_score(lane, episode_return)
    }
}

//! EvoGym 2.0's `BidirectionalWalker-v0` (`evogym.envs.multi_goal:BiWalk`), to the bit: the
//! robot at voxel (33, 1) on a flat ground, walking to one goal after another, left and
//! right. EvoGym draws the goals at every reset ([`GoalDraw`]); a task is built for one
//! episode's goals. tests/reference/README.md describes the measured episodes it is checked
//! against. In EvoGym's arithmetic ([`super::evogym`]):
//!
//! - observation: the mean velocity (x, y) times 0.1, every point's position minus the mean
//!   position (all x then all y) times 0.1, the index of the goal being walked to, that
//!   goal's x times 0.1 and its x times 0.1 minus the mean x (positions times 0.1): `5 + 2 n`
//!   values. The index and the goal are those before the step's reward moved on (EvoGym
//!   computes the observation first);
//! - reward: for the goal being walked to, how much closer the mean x came to it; a goal
//!   within 0.2 (2 voxels) of the mean x after the step is reached, and the next one is
//!   rewarded for the same step instead (so a reached goal's own reward is dropped, as
//!   EvoGym drops it); minus 3 when the self-collision test fired; plus 1 once the last goal
//!   is reached, which ends the episode, as the self-collision test does.
//!
//! The goal index is the task's carried state ([`Task::state_len`]), per lane. The
//! episode's fitness is the paper's displacement form, as for the walks.

use crate::episode::Score;

use super::evogym::{
    body_observation, body_observation_len, mean_of_scaled, return_score, unless_unstable,
    BENCHMARK_UNIT,
};
use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment id of the walk to goals.
pub const BIDIRECTIONAL_WALKER_TASK: &str = "BidirectionalWalker-v0";

/// The bonus for reaching the last goal.
const LAST_GOAL_BONUS: f64 = 1.0;
/// A goal is reached within this distance (EvoGym's `2*0.1`, benchmark units).
const REACHED: f64 = 2.0 * 0.1;

/// Where the carried state keeps the goal the observation shows (the one walked to before
/// the last step's reward moved on).
const SHOWN: usize = 0;
/// Where it keeps the goal walked to now.
const CURRENT: usize = 1;

/// How EvoGym draws an episode's goals (`BiWalk.set_random_goals(20, 50, 100)`): from
/// `start`, each goal `random.randrange(low, high)` (`high` excluded) from Python's `random`,
/// until the walk from goal to goal covers `distance` voxels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GoalDraw {
    /// Where the walk starts (voxels).
    pub start: i64,
    /// The lowest goal.
    pub low: i64,
    /// One past the highest goal.
    pub high: i64,
    /// The distance the goals cover, at least.
    pub distance: i64,
}

impl GoalDraw {
    /// The goals drawn by `randrange(low, high)`, called once per goal, as EvoGym's loop
    /// calls it.
    pub fn goals(&self, mut randrange: impl FnMut(i64, i64) -> i64) -> Vec<i64> {
        let (mut at, mut covered, mut goals) = (self.start, 0, Vec::new());
        while covered < self.distance {
            let next = randrange(self.low, self.high);
            covered += (at - next).abs();
            at = next;
            goals.push(next);
        }
        goals
    }
}

/// `BidirectionalWalker-v0` for one robot and one episode's goals (see the
/// [module](self) documentation).
#[derive(Debug, Clone)]
pub struct WalkGoalsTask {
    points: usize,
    /// The goals' x, voxels, in order (at least one).
    goals: Vec<i64>,
}

/// Why goals cannot make a [`WalkGoalsTask`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GoalsError {
    /// No goal.
    #[error("{BIDIRECTIONAL_WALKER_TASK} needs at least one goal (EvoGym: \"Cannot create env with no goals\")")]
    None,
}

impl WalkGoalsTask {
    /// The walk of a robot of `points` point masses to `goals` (voxels), in order.
    pub fn new(points: usize, goals: Vec<i64>) -> Result<Self, GoalsError> {
        if goals.is_empty() {
            return Err(GoalsError::None);
        }
        Ok(WalkGoalsTask { points, goals })
    }

    /// The goals, in order.
    pub fn goals(&self) -> &[i64] {
        &self.goals
    }

    /// Goal `index`'s x in benchmark units (EvoGym's `self.x_goal*0.1`).
    fn goal_x(&self, index: usize) -> f64 {
        self.goals[index] as f64 * BENCHMARK_UNIT
    }
}

impl Task for WalkGoalsTask {
    fn name(&self) -> &str {
        BIDIRECTIONAL_WALKER_TASK
    }

    fn reads_velocities(&self) -> bool {
        true
    }

    fn ends_on_non_finite(&self) -> bool {
        false
    }

    fn observation_len(&self) -> usize {
        body_observation_len(self.points, false, None) + 3
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        let body = body_observation_len(self.points, false, None);
        body_observation(lane, false, None, &mut out[..body]);
        // Past the last goal (a step after the episode ended) EvoGym raises IndexError;
        // this shows the last goal.
        let shown = lane.state.get(SHOWN).map_or(0, |&index| index as usize);
        let index = shown.min(self.goals.len() - 1);
        let goal = self.goal_x(index);
        out[body] = shown as f64;
        out[body + 1] = goal;
        out[body + 2] = goal - mean_of_scaled(lane.xs);
    }

    fn state_len(&self) -> usize {
        2
    }

    fn start_state(&self, _lane: &LaneView<'_>, state: &mut [f64]) {
        state[SHOWN] = 0.0;
        state[CURRENT] = 0.0;
    }

    fn reward(&self, step: &StepView<'_>, state: &mut [f64]) -> Reward {
        // The goal index is a small whole number kept in an f64: exact.
        let mut current = state[CURRENT] as usize;
        state[SHOWN] = state[CURRENT];
        let (x1, x2) = (
            mean_of_scaled(step.xs_before),
            mean_of_scaled(step.after.xs),
        );
        let mut value = 0.0;
        while current < self.goals.len() {
            let goal = self.goal_x(current);
            let (before, after) = ((goal - x1).abs(), (goal - x2).abs());
            value = before - after;
            if after < REACHED {
                current += 1;
            } else {
                break;
            }
        }
        state[CURRENT] = current as f64;
        let mut reward = unless_unstable(value, step.self_collision);
        if current == self.goals.len() {
            reward.terminated = true;
            reward.value += LAST_GOAL_BONUS;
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

    const BIWALK: GoalDraw = GoalDraw {
        start: 35,
        low: 20,
        high: 50,
        distance: 100,
    };

    #[test]
    fn goals_are_drawn_until_the_walk_between_them_covers_the_distance() {
        let mut draws = [49, 20, 49, 21, 30].into_iter();
        // 35 → 49 (14) → 20 (29) → 49 (29) → 21 (28): 100 covered after four goals.
        let goals = BIWALK.goals(|low, high| {
            assert_eq!((low, high), (20, 50));
            draws.next().unwrap()
        });
        assert_eq!(goals, [49, 20, 49, 21]);
    }

    #[test]
    fn no_goal_is_refused() {
        assert_eq!(WalkGoalsTask::new(2, vec![]).unwrap_err(), GoalsError::None);
    }

    /// A step of two points at the same place from `x1` to `x2` (voxels).
    fn step(task: &WalkGoalsTask, state: &mut [f64], x1: f64, x2: f64) -> Reward {
        let (xs, ys) = ([x2; 2], [0.0; 2]);
        task.reward(
            &StepView {
                after: still_lane(&xs, &ys),
                xs_before: &[x1; 2],
                ys_before: &[0.0; 2],
                object_xs_before: &[],
                object_ys_before: &[],
                self_collision: false,
            },
            state,
        )
    }

    /// The mean x, in benchmark units, of two points at `x` voxels, as the task takes it.
    fn mean_x(x: f64) -> f64 {
        mean_of_scaled(&[x, x])
    }

    #[test]
    fn reaching_a_goal_rewards_the_next_one_for_the_same_step_and_the_last_ends_the_episode() {
        let task = WalkGoalsTask::new(2, vec![40, 30]).unwrap();
        let (forty, thirty) = (40.0 * BENCHMARK_UNIT, 30.0 * BENCHMARK_UNIT);
        let mut state = [0.0, 0.0];
        // Toward 40 from 36 voxels: rewarded for coming closer.
        let reward = step(&task, &mut state, 36.0, 37.0);
        assert_eq!(
            reward.value,
            (forty - mean_x(36.0)).abs() - (forty - mean_x(37.0)).abs()
        );
        assert_eq!(state, [0.0, 0.0]);
        // Within 2 voxels of 40: reached; the step is rewarded for goal 30 instead.
        let reward = step(&task, &mut state, 37.0, 39.0);
        assert_eq!(
            reward.value,
            (thirty - mean_x(37.0)).abs() - (thirty - mean_x(39.0)).abs()
        );
        assert!(!reward.terminated);
        assert_eq!(state, [0.0, 1.0]);
        // Reaching 30, the last: the bonus, and the end; the observation still shows goal 1.
        let reward = step(&task, &mut state, 32.5, 31.0);
        assert!(reward.terminated);
        assert_eq!(
            reward.value,
            (thirty - mean_x(32.5)).abs() - (thirty - mean_x(31.0)).abs() + 1.0
        );
        assert_eq!(state, [1.0, 2.0]);
    }
}

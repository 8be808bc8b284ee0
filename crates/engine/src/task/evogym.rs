//! What EvoGym's environments compute from the robot's points, in their arithmetic: they
//! read positions and velocities in benchmark units (EvoSim's voxel units times 0.1) and
//! reduce them with numpy, whose means over a point array's second axis add the values one
//! after the other (the array is Fortran-ordered, so that axis is not the contiguous one and
//! numpy does not use its pairwise sum).

use crate::episode::{FallPenalty, Score};

use super::{LaneView, Reward};

/// EvoGym's benchmark unit: positions and velocities of EvoSim (voxel units) times this.
pub const BENCHMARK_UNIT: f64 = 0.1;
/// The reward lost when the self-collision test fires ("SIMULATION UNSTABLE").
pub const UNSTABLE_PENALTY: f64 = 3.0;

/// numpy's `add.reduce` along a strided axis: the first value, then each next one added.
pub fn sum_in_order(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut values = values.into_iter();
    let first = values.next().unwrap_or(0.0);
    values.fold(first, |total, value| total + value)
}

/// `np.mean(a * 0.1, axis=1)[0]`-style: the mean of `values` each scaled first.
pub fn mean_of_scaled(values: &[f64]) -> f64 {
    sum_in_order(values.iter().map(|v| v * BENCHMARK_UNIT)) / values.len() as f64
}

/// The mean of `values`, summed in order.
pub fn mean(values: &[f64]) -> f64 {
    sum_in_order(values.iter().copied()) / values.len() as f64
}

/// `get_relative_pos_obs("robot")` of a benchmark environment: every point's position minus
/// the mean position, all x then all y, times 0.1, into `out` (`2 n` values).
pub fn relative_positions(lane: &LaneView<'_>, out: &mut [f64]) {
    let n = lane.xs.len();
    let (cx, cy) = (mean(lane.xs), mean(lane.ys));
    for i in 0..n {
        out[i] = (lane.xs[i] - cx) * BENCHMARK_UNIT;
        out[n + i] = (lane.ys[i] - cy) * BENCHMARK_UNIT;
    }
}

/// `get_vel_com_obs(name)` of a benchmark environment: the mean velocity (x, y), then times
/// 0.1 (the mean first, unlike the package tasks' means of scaled values).
pub fn mean_velocity(vxs: &[f64], vys: &[f64]) -> [f64; 2] {
    [mean(vxs) * BENCHMARK_UNIT, mean(vys) * BENCHMARK_UNIT]
}

/// Length of a [`body_observation`] of a robot of `points` point masses.
pub fn body_observation_len(
    points: usize,
    orientation: bool,
    sight: Option<&TerrainSight>,
) -> usize {
    2 + usize::from(orientation) + 2 * points + sight.map_or(0, TerrainSight::len)
}

/// The observation the walking, traversing, jumping and climbing tasks share, in EvoGym's
/// order: the robot's mean velocity ([`mean_velocity`]), with `orientation` the robot's
/// orientation (radians), its relative positions ([`relative_positions`]), then what
/// `sight` sees, if given ([`body_observation_len`] values into `out`).
pub fn body_observation(
    lane: &LaneView<'_>,
    orientation: bool,
    sight: Option<&TerrainSight>,
    out: &mut [f64],
) {
    let n = lane.xs.len();
    out[..2].copy_from_slice(&mean_velocity(lane.vxs, lane.vys));
    let mut at = 2;
    if orientation {
        out[2] = lane.internal.orientation();
        at = 3;
    }
    relative_positions(lane, &mut out[at..at + 2 * n]);
    if let Some(sight) = sight {
        sight.observe(lane, &mut out[at + 2 * n..]);
    }
}

/// A step's reward `value` as every EvoGym environment ends it: minus 3 when the
/// self-collision test fired, which ends the episode. Tasks with goals or failures of their
/// own add them to the result, after this, as EvoGym does.
pub fn unless_unstable(value: f64, self_collision: bool) -> Reward {
    Reward {
        value: if self_collision {
            value - UNSTABLE_PENALTY
        } else {
            value
        },
        terminated: self_collision,
    }
}

/// The fitness of an EvoGym task's episode: minus its return (the sum of its rewards so far,
/// in step order), so that the minimised fitness ranks episodes as EvoGym's return does, the
/// highest return best. The displacement beside it is the robot's mean x displacement
/// (voxels), for reports; no fall penalty applies.
pub fn return_score(lane: &LaneView<'_>, episode_return: f64) -> Score {
    let moved = crate::episode::score(
        (lane.initial_xs, lane.initial_ys),
        (lane.xs, lane.ys),
        &[],
        FallPenalty::None,
    );
    Score {
        fitness: -episode_return,
        displacement: moved.displacement,
        fall_penalty_applied: false,
    }
}

/// EvoGym's `sight_range`: the farthest a floor observation sees, in voxels.
const SIGHT_RANGE: f64 = 5.0;

/// EvoGym's `get_floor_obs(robot, terrain, sight_dist)` or `get_ceil_obs` of a benchmark
/// environment. Over terrain that never moves (every point fixed) the points are read once,
/// when the task is built; over terrain that moves (CaveCrawler-v0's soft cave, Traverser-v0's
/// free blocks) they are the task's moving terrain ([`super::Task::moving_terrain`]), read
/// after every step. EvoGym computes it in EvoSim's voxel units and scales the result by 0.1; the
/// arithmetic below is its, in its order (the extrema and the masks do not depend on it).
#[derive(Debug, Clone)]
pub struct TerrainSight {
    /// The terrain's points.
    terrain: Terrain,
    /// Columns seen on each side of the centre of mass.
    sight_dist: usize,
    /// The ceiling above (`get_ceil_obs`) rather than the floor below.
    up: bool,
}

/// Where a [`TerrainSight`] finds the terrain's points.
#[derive(Debug, Clone)]
enum Terrain {
    /// Fixed points, voxel units, in EvoGym's concatenation order.
    Fixed { xs: Vec<f64>, ys: Vec<f64> },
    /// The lane's moving terrain, as it is now ([`LaneView::terrain`]).
    Moving,
}

impl TerrainSight {
    /// The floor below, over `xs`, `ys` (voxel units), `sight_dist` columns to each side.
    pub fn floor(xs: Vec<f64>, ys: Vec<f64>, sight_dist: usize) -> Self {
        TerrainSight {
            terrain: Terrain::Fixed { xs, ys },
            sight_dist,
            up: false,
        }
    }

    /// The ceiling above, over `xs`, `ys` (voxel units), `sight_dist` columns to each side.
    pub fn ceiling(xs: Vec<f64>, ys: Vec<f64>, sight_dist: usize) -> Self {
        TerrainSight {
            up: true,
            ..Self::floor(xs, ys, sight_dist)
        }
    }

    /// The floor below, or with `up` the ceiling above, over the task's moving terrain,
    /// where it is at each step; `sight_dist` columns to each side.
    pub fn of_moving_terrain(sight_dist: usize, up: bool) -> Self {
        TerrainSight {
            terrain: Terrain::Moving,
            sight_dist,
            up,
        }
    }

    /// Number of values an observation has (`2 sight_dist + 1`).
    pub fn len(&self) -> usize {
        2 * self.sight_dist + 1
    }

    /// Whether an observation is empty (never: it has the centre's column at least).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The observation for a robot whose points are `lane`'s, into `out` ([`Self::len`]
    /// values): per column, the robot's mean height above the highest terrain point below
    /// it in that column (the ceiling: the lowest point above it, less the mean height),
    /// clipped to [0, 5], times 0.1; a column with no point reads 5.
    pub fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        let (cx, cy) = (mean(lane.xs), mean(lane.ys));
        let d = self.sight_dist as f64;
        let out = &mut out[..self.len()];
        // Each column's extreme so far, NaN while it has none (a point that passes the tests
        // below is not NaN).
        // EvoGym first keeps the points within the whole window and on the right side of
        // the centre, then takes each column's extreme over them; an extreme does not
        // depend on the order, so one pass over the points, with the same tests, gives the
        // same values without a list of them on every step.
        out.fill(f64::NAN);
        let (xs, ys) = match &self.terrain {
            Terrain::Fixed { xs, ys } => (xs.as_slice(), ys.as_slice()),
            Terrain::Moving => (lane.terrain.xs, lane.terrain.ys),
        };
        for (&x, &y) in xs.iter().zip(ys) {
            let inside = x > cx - (d + 0.5) && x < cx + (d + 0.5);
            let beyond = if self.up { y > cy } else { y < cy };
            if !(inside && beyond) {
                continue;
            }
            for (k, level) in out.iter_mut().enumerate() {
                let i = k as f64 - d;
                if x > cx + (i - 0.5) && x < cx + (i + 0.5) {
                    *level = if level.is_nan() {
                        y
                    } else if self.up {
                        level.min(y)
                    } else {
                        level.max(y)
                    };
                }
            }
        }
        let unseen = if self.up {
            (0.0 + SIGHT_RANGE) + cy
        } else {
            (0.0 - SIGHT_RANGE) + cy
        };
        for slot in out.iter_mut() {
            let level = if slot.is_nan() { unseen } else { *slot };
            let elevation = if self.up { level - cy } else { cy - level };
            *slot = elevation.clamp(0.0, SIGHT_RANGE) * BENCHMARK_UNIT;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::still_lane;

    #[test]
    fn the_floor_is_seen_per_column_below_the_centre_of_mass_and_clipped_at_the_range() {
        // The robot's centre at (10.5, 5); columns (9, 10), (10, 11), (11, 12).
        let (xs, ys) = ([10.0, 11.0], [5.0, 5.0]);
        let lane = still_lane(&xs, &ys);
        // Left: a point 2 below. Middle: the highest of two below, and one above (not
        // seen). Right: nothing within the window (12.5 is beyond it): the sight range.
        let floor = TerrainSight::floor(
            vec![9.5, 10.5, 10.2, 10.7, 12.5],
            vec![3.0, 4.5, 1.0, 6.0, 4.0],
            1,
        );
        let mut out = [0.0; 3];
        floor.observe(&lane, &mut out);
        assert_eq!(out, [2.0 * 0.1, 0.5 * 0.1, 5.0 * 0.1]);
        // Looking up instead: only the point at (10.7, 6) is above, 1 voxel up.
        let ceiling = TerrainSight::ceiling(
            vec![9.5, 10.5, 10.2, 10.7, 12.5],
            vec![3.0, 4.5, 1.0, 6.0, 4.0],
            1,
        );
        ceiling.observe(&lane, &mut out);
        assert_eq!(out, [5.0 * 0.1, 1.0 * 0.1, 5.0 * 0.1]);
    }
}

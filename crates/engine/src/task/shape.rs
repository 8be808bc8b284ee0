//! EvoGym 2.0's shape-change tasks, to the bit (`evogym.envs.change_shape`), all with the
//! robot at voxel (7, 1) on the flat ground of `ShapeChange.json`:
//!
//! - `AreaMaximizer-v0` (`MaximizeShape`): grow the area of the convex hull of the robot's
//!   points;
//! - `AreaMinimizer-v0` (`MinimizeShape`): shrink it;
//! - `WingspanMazimizer-v0` (`MaximizeXShape`, EvoGym's spelling): grow the robot's width,
//!   the largest x of its points minus the smallest;
//! - `HeightMaximizer-v0` (`MaximizeYShape`): grow its height.
//!
//! The observation is every point's position minus the mean position, all x then all y,
//! times 0.1 (`2 n` values). The reward is the change of the measure over the step, in
//! benchmark units (positions times 0.1; areas times 10 on top), minus 3 when the
//! self-collision test fired, which alone ends an episode early. tests/reference/README.md
//! describes the measured episodes they are checked against.
//!
//! EvoGym finds the hull by a gift-wrapping march (`jarvis_march`, which it credits to
//! Rodolfo Ferro's ConvexHull) and sums the shoelace formula over it (`convex_poly_area`);
//! [`hull_area`] follows both comparison for comparison and sum for sum, since the area's
//! bits depend on which points the march picks and in what order it adds them.

use crate::episode::Score;

use super::evogym::{relative_positions, return_score, unless_unstable, BENCHMARK_UNIT};
use super::{LaneView, Reward, StepView, Task};

/// EvoGym's environment id of the hull's growth.
pub const AREA_MAXIMIZER_TASK: &str = "AreaMaximizer-v0";
/// EvoGym's environment id of the hull's shrinking.
pub const AREA_MINIMIZER_TASK: &str = "AreaMinimizer-v0";
/// EvoGym's environment id of the width's growth (EvoGym's spelling).
pub const WINGSPAN_MAXIMIZER_TASK: &str = "WingspanMazimizer-v0";
/// EvoGym's environment id of the height's growth.
pub const HEIGHT_MAXIMIZER_TASK: &str = "HeightMaximizer-v0";

/// EvoGym scales the hull's area change by this (`(area_final - area_init) * 10`).
const AREA_SCALE: f64 = 10.0;

/// What a shape task measures of the robot's points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Measure {
    /// The convex hull's area; rewarded for growing.
    AreaUp,
    /// The convex hull's area; rewarded for shrinking.
    AreaDown,
    /// The width (largest x minus smallest).
    Width,
    /// The height (largest y minus smallest).
    Height,
}

/// One of EvoGym's shape-change tasks for a robot of `points` point masses.
#[derive(Debug, Clone)]
pub struct ShapeTask {
    name: &'static str,
    points: usize,
    measure: Measure,
}

impl ShapeTask {
    /// `AreaMaximizer-v0` for a robot of `points` point masses.
    pub fn area_maximizer(points: usize) -> Self {
        Self::of(AREA_MAXIMIZER_TASK, points, Measure::AreaUp)
    }

    /// `AreaMinimizer-v0` for a robot of `points` point masses.
    pub fn area_minimizer(points: usize) -> Self {
        Self::of(AREA_MINIMIZER_TASK, points, Measure::AreaDown)
    }

    /// `WingspanMazimizer-v0` for a robot of `points` point masses.
    pub fn wingspan_maximizer(points: usize) -> Self {
        Self::of(WINGSPAN_MAXIMIZER_TASK, points, Measure::Width)
    }

    /// `HeightMaximizer-v0` for a robot of `points` point masses.
    pub fn height_maximizer(points: usize) -> Self {
        Self::of(HEIGHT_MAXIMIZER_TASK, points, Measure::Height)
    }

    fn of(name: &'static str, points: usize, measure: Measure) -> Self {
        ShapeTask {
            name,
            points,
            measure,
        }
    }
}

/// `np.max(a) - np.min(a)` of positions scaled to benchmark units.
fn span(values: &[f64]) -> f64 {
    let mut scaled = values.iter().map(|v| v * BENCHMARK_UNIT);
    let first = scaled.next().unwrap_or(0.0);
    let (low, high) = scaled.fold((first, first), |(low, high), v| (low.min(v), high.max(v)));
    high - low
}

/// EvoGym's `CCW(p1, p2, p3)`: whether the turn p1 → p2 → p3 is counter-clockwise or
/// straight, compared as EvoGym writes it.
fn ccw(p1: (f64, f64), p2: (f64, f64), p3: (f64, f64)) -> bool {
    (p3.1 - p1.1) * (p2.0 - p1.0) >= (p2.1 - p1.1) * (p3.0 - p1.0)
}

/// The area of the convex hull of the points (`xs`, `ys` in voxel units, measured in
/// benchmark units) as EvoGym's `convex_poly_area(jarvis_march(points))` computes it.
///
/// The march starts at the first point of least x and, from each hull point, keeps the
/// candidate that every later point does not turn clockwise from. EvoGym's march holds at
/// most one slot per point and would fail with an `IndexError` on a march longer than
/// that (it cannot close, which only non-finite positions cause); this one stops there
/// and sums the hull it has.
pub fn hull_area(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len();
    if n == 0 {
        return 0.0;
    }
    let point = |i: usize| (xs[i] * BENCHMARK_UNIT, ys[i] * BENCHMARK_UNIT);
    let least_x = (0..n).map(|i| point(i).0).fold(f64::INFINITY, f64::min);
    let start = (0..n).find(|&i| point(i).0 == least_x).unwrap_or(0);
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(n);
    let mut on_hull = point(start);
    loop {
        hull.push(on_hull);
        let current = on_hull;
        let mut endpoint = point(0);
        for j in 1..n {
            let candidate = point(j);
            if (endpoint.0 == current.0 && endpoint.1 == current.1)
                || !ccw(candidate, current, endpoint)
            {
                endpoint = candidate;
            }
        }
        on_hull = endpoint;
        if (endpoint.0 == hull[0].0 && endpoint.1 == hull[0].1) || hull.len() == n {
            break;
        }
    }
    let mut area = 0.0;
    for i in 0..hull.len() {
        let next = if i + 1 >= hull.len() { 0 } else { i + 1 };
        area += hull[i].0 * hull[next].1 - hull[next].0 * hull[i].1;
    }
    0.5 * area
}

impl Task for ShapeTask {
    fn name(&self) -> &str {
        self.name
    }

    fn ends_on_non_finite(&self) -> bool {
        false
    }

    fn observation_len(&self) -> usize {
        2 * self.points
    }

    fn observe(&self, lane: &LaneView<'_>, out: &mut [f64]) {
        relative_positions(lane, &mut out[..2 * lane.xs.len()]);
    }

    fn reward(&self, step: &StepView<'_>, _state: &mut [f64]) -> Reward {
        let (before, after) = (
            (step.xs_before, step.ys_before),
            (step.after.xs, step.after.ys),
        );
        let value = match self.measure {
            Measure::AreaUp => {
                (hull_area(after.0, after.1) - hull_area(before.0, before.1)) * AREA_SCALE
            }
            Measure::AreaDown => {
                (hull_area(before.0, before.1) - hull_area(after.0, after.1)) * AREA_SCALE
            }
            Measure::Width => span(after.0) - span(before.0),
            Measure::Height => span(after.1) - span(before.1),
        };
        unless_unstable(value, step.self_collision)
    }

    fn score(&self, lane: &LaneView<'_>, episode_return: f64) -> Score {
        return_score(lane, episode_return)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hull_of_a_square_with_inner_and_edge_points_has_the_squares_area() {
        // A 2 x 2 voxel square (0.2 x 0.2 in benchmark units) with its centre and the middle
        // of an edge: the march keeps the corners only.
        let xs = [0.0, 2.0, 2.0, 0.0, 1.0, 1.0];
        let ys = [0.0, 0.0, 2.0, 2.0, 1.0, 0.0];
        let area = hull_area(&xs, &ys);
        assert!((area.abs() - 0.04).abs() < 1e-15, "{area}");
    }

    #[test]
    fn spans_are_the_extent_in_benchmark_units() {
        assert_eq!(span(&[3.0, -1.0, 2.0]), 3.0 * 0.1 + 0.1);
    }
}

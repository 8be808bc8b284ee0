//! Telemetry: what the controllers and the fitness read from the body (docs/control.md §5).
//!
//! Everything here is a pure function over the robot's point positions, given as two slices
//! `xs`, `ys` in voxel units and indexed by robot-local point index. Actuators are described by
//! their four corner point indices in the order `[TL, TR, BL, BR]` (the simulator's voxel
//! corner order), in action order.

use serde::{Deserialize, Serialize};

/// Position of the top-left corner in a `[TL, TR, BL, BR]` corner array.
pub const TOP_LEFT: usize = 0;
/// Position of the top-right corner in a `[TL, TR, BL, BR]` corner array.
pub const TOP_RIGHT: usize = 1;
/// Position of the bottom-left corner in a `[TL, TR, BL, BR]` corner array.
pub const BOTTOM_LEFT: usize = 2;
/// Position of the bottom-right corner in a `[TL, TR, BL, BR]` corner array.
pub const BOTTOM_RIGHT: usize = 3;

/// Rest length of a voxel's side edge in voxel units. Every EvoGym voxel has the same cell
/// size, so this holds for every actuator.
pub const REST_EDGE_LENGTH: f64 = 1.0;

/// Which pair of a voxel's side edges an actuator drives (docs/physics.md §4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorAxis {
    /// Voxel type 3: drives the top and bottom edges.
    Horizontal,
    /// Voxel type 4: drives the left and right edges.
    Vertical,
}

/// The two robot corner point masses the `corners` input measures against
/// (docs/control.md §5.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RobotCorners {
    /// Point nearest to (min x, max y) of the positions it was chosen from.
    pub top_left: usize,
    /// Point nearest to (max x, min y) of the positions it was chosen from.
    pub bottom_right: usize,
}

/// Euclidean distance between two points, as `sqrt(dx² + dy²)`.
///
/// Written out rather than with `hypot`, whose rounding differs from the reference's
/// `sqrt` of the sum of squares.
pub fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    let dx = a[0] - b[0];
    let dy = a[1] - b[1];
    (dx * dx + dy * dy).sqrt()
}

/// Centre of one actuator: the mean x and mean y of its four corner points.
pub fn actuator_centre(xs: &[f64], ys: &[f64], corners: &[usize; 4]) -> [f64; 2] {
    let mut sum_x = 0.0;
    let mut sum_y = 0.0;
    for &point in corners {
        sum_x += xs[point];
        sum_y += ys[point];
    }
    [sum_x / 4.0, sum_y / 4.0]
}

/// Centres of all actuators, written into `centres` (one entry per actuator, action order).
pub fn actuator_centres(
    xs: &[f64],
    ys: &[f64],
    actuator_corners: &[[usize; 4]],
    centres: &mut [[f64; 2]],
) {
    for (centre, corners) in centres.iter_mut().zip(actuator_corners) {
        *centre = actuator_centre(xs, ys, corners);
    }
}

/// Picks the robot's top-left and bottom-right corner points from (initial) positions.
///
/// The point nearest to the bounding-box corner wins, lowest index on ties; for the Ubot a
/// point sits exactly on each corner (0 and 31). `None` if there are no points.
pub fn robot_corners(xs: &[f64], ys: &[f64]) -> Option<RobotCorners> {
    if xs.is_empty() || xs.len() != ys.len() {
        return None;
    }
    let min_x = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let max_x = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min_y = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let max_y = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(RobotCorners {
        top_left: nearest_point(xs, ys, [min_x, max_y]),
        bottom_right: nearest_point(xs, ys, [max_x, min_y]),
    })
}

/// Index of the point nearest to `target`, lowest index on ties.
fn nearest_point(xs: &[f64], ys: &[f64], target: [f64; 2]) -> usize {
    let mut best = 0;
    let mut best_distance = f64::INFINITY;
    for (point, (&x, &y)) in xs.iter().zip(ys).enumerate() {
        let d = distance([x, y], target);
        // Strictly smaller: an equally near later point never replaces an earlier one.
        if d < best_distance {
            best = point;
            best_distance = d;
        }
    }
    best
}

/// The points with minimal y (the robot's feet when given initial positions;
/// docs/control.md §5.1, §9.1).
pub fn bottom_row_points(ys: &[f64]) -> Vec<usize> {
    let min_y = ys.iter().copied().fold(f64::INFINITY, f64::min);
    (0..ys.len()).filter(|&point| ys[point] == min_y).collect()
}

/// The `corners` input (docs/control.md §5.2) of every actuator:
/// `[|c_a − p_TL|, |c_a − p_BR|]`, two values per actuator, actuator-major, written into
/// `inputs` (length `2 · centres.len()`).
pub fn corner_inputs(
    xs: &[f64],
    ys: &[f64],
    centres: &[[f64; 2]],
    robot_corners: RobotCorners,
    inputs: &mut [f64],
) {
    let top_left = [xs[robot_corners.top_left], ys[robot_corners.top_left]];
    let bottom_right = [
        xs[robot_corners.bottom_right],
        ys[robot_corners.bottom_right],
    ];
    for (pair, &centre) in inputs.chunks_exact_mut(2).zip(centres) {
        pair[0] = distance(centre, top_left);
        pair[1] = distance(centre, bottom_right);
    }
}

/// The `all_dist` input (docs/control.md §5.3) of every actuator: the distances from its
/// centre to every other actuator's centre, other actuators ascending; `N − 1` values per
/// actuator, actuator-major, written into `inputs` (length `N · (N − 1)`).
pub fn all_dist_inputs(centres: &[[f64; 2]], inputs: &mut [f64]) {
    let per_actuator = centres.len().saturating_sub(1);
    if per_actuator == 0 {
        return;
    }
    for (actuator, row) in inputs.chunks_exact_mut(per_actuator).enumerate() {
        let others = (0..centres.len()).filter(|&other| other != actuator);
        for (slot, other) in row.iter_mut().zip(others) {
            *slot = distance(centres[actuator], centres[other]);
        }
    }
}

/// Input scaling (docs/control.md §5.4), element-wise: `(cur − init) / init · 10 + 1`, so
/// an unchanged input gives exactly 1.0 and a 10 % stretch 2.0.
pub fn scale_inputs(init: &[f64], raw: &[f64], scaled: &mut [f64]) {
    for ((out, &initial), &current) in scaled.iter_mut().zip(init).zip(raw) {
        *out = (current - initial) / initial * 10.0 + 1.0;
    }
}

/// Current length of an actuator relative to its rest length: the mean length of its actuated
/// edge pair (top and bottom for horizontal, left and right for vertical) ÷ [`REST_EDGE_LENGTH`].
pub fn actuator_length(xs: &[f64], ys: &[f64], corners: &[usize; 4], axis: ActuatorAxis) -> f64 {
    let point = |corner: usize| [xs[corners[corner]], ys[corners[corner]]];
    let (first, second) = match axis {
        ActuatorAxis::Horizontal => (
            distance(point(TOP_LEFT), point(TOP_RIGHT)),
            distance(point(BOTTOM_LEFT), point(BOTTOM_RIGHT)),
        ),
        ActuatorAxis::Vertical => (
            distance(point(TOP_LEFT), point(BOTTOM_LEFT)),
            distance(point(TOP_RIGHT), point(BOTTOM_RIGHT)),
        ),
    };
    (first + second) / 2.0 / REST_EDGE_LENGTH
}

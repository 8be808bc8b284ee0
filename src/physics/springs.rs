//! Springs: the per-substep rest-length update (spec §4.2) and the spring forces (§5.1).

use std::ops::Range;

use super::Lanes;
use crate::world::Model;

/// Fraction of the way from the current length to the goal that the rest length moves.
const CONVERGENCE: f64 = 0.006;

/// `update_actuators`: every edge's rest length becomes its current length moved 0.6 %
/// toward its goal (for unactuated edges the goal is the initial length). The current
/// lengths are kept in `length`: the first RK4 stage measures the same positions.
#[inline(always)]
pub fn update_rest_lengths<const L: usize>(
    model: &Model,
    edges: &[Range<usize>],
    (x, y): (&[Lanes<L>], &[Lanes<L>]),
    goal: &[Lanes<L>],
    rest: &mut [Lanes<L>],
    length: &mut [Lanes<L>],
) {
    for e in edges.iter().flat_map(Clone::clone) {
        let (a, b) = (model.edge_a[e], model.edge_b[e]);
        for l in 0..L {
            let (qx, qy) = (x[a][l] - x[b][l], y[a][l] - y[b][l]);
            let dist = (qx * qx + qy * qy).sqrt();
            length[e][l] = dist;
            rest[e][l] = dist + (goal[e][l] - dist) * CONVERGENCE;
        }
    }
}

/// Adds every spring's force to `fx, fy` (which start at zero): first `F_a -= f` for all
/// edges in order, then `F_b += f`, as EvoGym's indexed Eigen updates do. `lengths`, when
/// given, are the edge lengths of these positions, already measured.
#[inline(always)]
pub fn add_spring_forces<const L: usize>(
    model: &Model,
    edges: &[Range<usize>],
    (x, y): (&[Lanes<L>], &[Lanes<L>]),
    lengths: Option<&[Lanes<L>]>,
    rest: &[Lanes<L>],
    (edge_fx, edge_fy): (&mut [Lanes<L>], &mut [Lanes<L>]),
    (fx, fy): (&mut [Lanes<L>], &mut [Lanes<L>]),
) {
    for e in edges.iter().flat_map(Clone::clone) {
        let (a, b) = (model.edge_a[e], model.edge_b[e]);
        let k = model.stiffness[e];
        for l in 0..L {
            let (qx, qy) = (x[a][l] - x[b][l], y[a][l] - y[b][l]);
            let dist = match lengths {
                Some(lengths) => lengths[e][l],
                None => (qx * qx + qy * qy).sqrt(),
            };
            let magnitude = (dist - rest[e][l]) * k / dist;
            edge_fx[e][l] = qx * magnitude;
            edge_fy[e][l] = qy * magnitude;
        }
    }
    for e in edges.iter().flat_map(Clone::clone) {
        let a = model.edge_a[e];
        for l in 0..L {
            fx[a][l] -= edge_fx[e][l];
            fy[a][l] -= edge_fy[e][l];
        }
    }
    for e in edges.iter().flat_map(Clone::clone) {
        let b = model.edge_b[e];
        for l in 0..L {
            fx[b][l] += edge_fx[e][l];
            fy[b][l] += edge_fy[e][l];
        }
    }
}

//! Springs: the per-substep rest-length update (spec §4.2) and the spring forces (§5.1).

use std::ops::Range;

use crate::world::Model;

/// Fraction of the way from the current length to the goal that the rest length moves.
const CONVERGENCE: f64 = 0.006;

/// `update_actuators`: every edge's rest length becomes its current length moved 0.6 %
/// toward its goal (for unactuated edges the goal is the initial length).
pub fn update_rest_lengths(
    model: &Model,
    edges: &[Range<usize>],
    x: &[f64],
    y: &[f64],
    goal: &[f64],
    rest: &mut [f64],
) {
    for e in edges.iter().flat_map(Clone::clone) {
        let (a, b) = (model.edge_a[e], model.edge_b[e]);
        let (qx, qy) = (x[a] - x[b], y[a] - y[b]);
        let dist = (qx * qx + qy * qy).sqrt();
        rest[e] = dist + (goal[e] - dist) * CONVERGENCE;
    }
}

/// Adds every spring's force to `fx, fy` (which start at zero): first `F_a -= f` for all
/// edges in order, then `F_b += f`, as EvoGym's indexed Eigen updates do.
#[allow(clippy::too_many_arguments)]
pub fn add_spring_forces(
    model: &Model,
    edges: &[Range<usize>],
    x: &[f64],
    y: &[f64],
    rest: &[f64],
    edge_fx: &mut [f64],
    edge_fy: &mut [f64],
    fx: &mut [f64],
    fy: &mut [f64],
) {
    for range in edges {
        let ends = model.edge_a[range.clone()]
            .iter()
            .zip(&model.edge_b[range.clone()]);
        let params = model.stiffness[range.clone()]
            .iter()
            .zip(&rest[range.clone()]);
        let out = edge_fx[range.clone()]
            .iter_mut()
            .zip(&mut edge_fy[range.clone()]);
        for (((&a, &b), (&k, &rest)), (out_x, out_y)) in ends.zip(params).zip(out) {
            let (qx, qy) = (x[a] - x[b], y[a] - y[b]);
            let dist = (qx * qx + qy * qy).sqrt();
            let magnitude = (dist - rest) * k / dist;
            *out_x = qx * magnitude;
            *out_y = qy * magnitude;
        }
    }
    for range in edges {
        let forces = edge_fx[range.clone()].iter().zip(&edge_fy[range.clone()]);
        for (&a, (&f_x, &f_y)) in model.edge_a[range.clone()].iter().zip(forces) {
            fx[a] -= f_x;
            fy[a] -= f_y;
        }
    }
    for range in edges {
        let forces = edge_fx[range.clone()].iter().zip(&edge_fy[range.clone()]);
        for (&b, (&f_x, &f_y)) in model.edge_b[range.clone()].iter().zip(forces) {
            fx[b] += f_x;
            fy[b] += f_y;
        }
    }
}

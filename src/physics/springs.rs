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
        let (xa, xb, ya, yb, g) = (x[a], x[b], y[a], y[b], goal[e]);
        let dist: Lanes<L> = std::array::from_fn(|l| {
            let (qx, qy) = (xa[l] - xb[l], ya[l] - yb[l]);
            (qx * qx + qy * qy).sqrt()
        });
        length[e] = dist;
        rest[e] = std::array::from_fn(|l| dist[l] + (g[l] - dist[l]) * CONVERGENCE);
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
        let (xa, xb, ya, yb, r) = (x[a], x[b], y[a], y[b], rest[e]);
        let qx: Lanes<L> = std::array::from_fn(|l| xa[l] - xb[l]);
        let qy: Lanes<L> = std::array::from_fn(|l| ya[l] - yb[l]);
        let dist: Lanes<L> = match lengths {
            Some(lengths) => lengths[e],
            None => std::array::from_fn(|l| (qx[l] * qx[l] + qy[l] * qy[l]).sqrt()),
        };
        let magnitude: Lanes<L> = std::array::from_fn(|l| (dist[l] - r[l]) * k / dist[l]);
        edge_fx[e] = std::array::from_fn(|l| qx[l] * magnitude[l]);
        edge_fy[e] = std::array::from_fn(|l| qy[l] * magnitude[l]);
    }
    for e in edges.iter().flat_map(Clone::clone) {
        let a = model.edge_a[e];
        let (f_x, f_y) = (edge_fx[e], edge_fy[e]);
        let (px, py) = (fx[a], fy[a]);
        fx[a] = std::array::from_fn(|l| px[l] - f_x[l]);
        fy[a] = std::array::from_fn(|l| py[l] - f_y[l]);
    }
    for e in edges.iter().flat_map(Clone::clone) {
        let b = model.edge_b[e];
        let (f_x, f_y) = (edge_fx[e], edge_fy[e]);
        let (px, py) = (fx[b], fy[b]);
        fx[b] = std::array::from_fn(|l| px[l] + f_x[l]);
        fy[b] = std::array::from_fn(|l| py[l] + f_y[l]);
    }
}

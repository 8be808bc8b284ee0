//! Springs: the per-substep rest-length update (spec §4.2) and the spring forces (§5.1).

use std::ops::Range;

use super::{lanes, Lanes};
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
    for range in edges {
        // `rest` holds the differences until the flat pass turns them into rest lengths.
        gather_differences(model, range.clone(), (x, y), (rest, length));
        let qx = rest[range.clone()].as_flattened_mut();
        let qy = length[range.clone()].as_flattened_mut();
        let goal = goal[range.clone()].as_flattened();
        for ((qx, qy), &goal) in qx.iter_mut().zip(qy).zip(goal) {
            let dist = (*qx * *qx + *qy * *qy).sqrt();
            *qy = dist;
            *qx = dist + (goal - dist) * CONVERGENCE;
        }
    }
}

/// Adds every spring's force to `fx, fy` (which start at zero): first `F_a -= f` for all
/// edges in order, then `F_b += f`, as EvoGym's indexed Eigen updates do. `lengths`, when
/// given, are the edge lengths of these positions, already measured. The work is split
/// into a gather per edge and one flat pass over edges × lanes, which vectorizes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn add_spring_forces<const L: usize>(
    model: &Model,
    edges: &[Range<usize>],
    (x, y): (&[Lanes<L>], &[Lanes<L>]),
    lengths: Option<&[Lanes<L>]>,
    rest: &[Lanes<L>],
    stiffness: &[Lanes<L>],
    (edge_fx, edge_fy): (&mut [Lanes<L>], &mut [Lanes<L>]),
    (fx, fy): (&mut [Lanes<L>], &mut [Lanes<L>]),
) {
    for range in edges {
        gather_differences(model, range.clone(), (x, y), (edge_fx, edge_fy));
        let qx = edge_fx[range.clone()].as_flattened_mut();
        let qy = edge_fy[range.clone()].as_flattened_mut();
        let rest = rest[range.clone()].as_flattened();
        let k = stiffness[range.clone()].as_flattened();
        let params = rest.iter().zip(k);
        match lengths {
            Some(lengths) => {
                let dist = lengths[range.clone()].as_flattened();
                for (((qx, qy), (&r, &k)), &dist) in qx.iter_mut().zip(qy).zip(params).zip(dist) {
                    let magnitude = (dist - r) * k / dist;
                    *qx *= magnitude;
                    *qy *= magnitude;
                }
            }
            None => {
                for ((qx, qy), (&r, &k)) in qx.iter_mut().zip(qy).zip(params) {
                    let dist = (*qx * *qx + *qy * *qy).sqrt();
                    let magnitude = (dist - r) * k / dist;
                    *qx *= magnitude;
                    *qy *= magnitude;
                }
            }
        }
    }
    for range in edges {
        for e in range.clone() {
            let a = model.edge_a[e];
            let (f_x, f_y) = (edge_fx[e], edge_fy[e]);
            let (px, py) = (fx[a], fy[a]);
            fx[a] = lanes(|l| px[l] - f_x[l]);
            fy[a] = lanes(|l| py[l] - f_y[l]);
        }
    }
    for range in edges {
        for e in range.clone() {
            let b = model.edge_b[e];
            let (f_x, f_y) = (edge_fx[e], edge_fy[e]);
            let (px, py) = (fx[b], fy[b]);
            fx[b] = lanes(|l| px[l] + f_x[l]);
            fy[b] = lanes(|l| py[l] + f_y[l]);
        }
    }
}

/// `q = p_a − p_b` of every edge in `edges`, all lanes.
#[inline(always)]
pub fn gather_differences<const L: usize>(
    model: &Model,
    edges: Range<usize>,
    (x, y): (&[Lanes<L>], &[Lanes<L>]),
    (qx, qy): (&mut [Lanes<L>], &mut [Lanes<L>]),
) {
    for e in edges {
        let (a, b) = (model.edge_a[e], model.edge_b[e]);
        let (xa, xb, ya, yb) = (x[a], x[b], y[a], y[b]);
        qx[e] = lanes(|l| xa[l] - xb[l]);
        qy[e] = lanes(|l| ya[l] - yb[l]);
    }
}

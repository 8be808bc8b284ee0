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

/// For every movable point, the movable edges that end at it in edge order: first those it
/// is the `a` end of, then those it is the `b` end of. EvoGym sums spring forces with two
/// indexed passes over the edges (`F_a -= f` for all edges, then `F_b += f`), so a point's
/// force is exactly `0 − f(a-edges in order) + f(b-edges in order)`: summing down this
/// list, in a register, gives the same bits without the passes' stores and reloads.
#[derive(Debug, Clone)]
pub struct Incidence {
    /// The movable points.
    points: Vec<usize>,
    /// `edges[starts[i]..starts[i + 1]]` end at `points[i]`, the first `a_ends[i]` at `a`.
    starts: Vec<usize>,
    a_ends: Vec<usize>,
    edges: Vec<usize>,
}

impl Incidence {
    /// The incidence of `edges` on `points` (both movable, as ranges).
    pub fn new(model: &Model, points: &[Range<usize>], edges: &[Range<usize>]) -> Self {
        let points: Vec<usize> = points.iter().cloned().flatten().collect();
        let mut slot = vec![usize::MAX; model.point_count()];
        for (i, &p) in points.iter().enumerate() {
            slot[p] = i;
        }
        // Edge order is kept within each list: edges are visited in order.
        let (mut a_side, mut b_side) = (
            vec![Vec::new(); points.len()],
            vec![Vec::new(); points.len()],
        );
        for e in edges.iter().cloned().flatten() {
            a_side[slot[model.edge_a[e]]].push(e);
            b_side[slot[model.edge_b[e]]].push(e);
        }
        let mut incidence = Incidence {
            points,
            starts: vec![0],
            a_ends: Vec::new(),
            edges: Vec::new(),
        };
        for (a, b) in a_side.into_iter().zip(b_side) {
            incidence.a_ends.push(a.len());
            incidence.edges.extend(a);
            incidence.edges.extend(b);
            incidence.starts.push(incidence.edges.len());
        }
        incidence
    }

    /// For every listed point `p` (except where `skip[p]`): `out[p] = start − values of
    /// its a-edges in order + values of its b-edges in order`, where `start` is 0 when
    /// `from_zero`, else `out[p]`: EvoGym's two indexed passes over the edges (`out_a -=
    /// v` for all edges, then `out_b += v`), summed in a register.
    #[inline(always)]
    pub fn sum_onto<const L: usize>(
        &self,
        (values_x, values_y): (&[Lanes<L>], &[Lanes<L>]),
        (out_x, out_y): (&mut [Lanes<L>], &mut [Lanes<L>]),
        from_zero: bool,
        skip: Option<&[bool]>,
    ) {
        for (i, &p) in self.points.iter().enumerate() {
            if skip.is_some_and(|skip| skip[p]) {
                continue;
            }
            let list = &self.edges[self.starts[i]..self.starts[i + 1]];
            let (minus, plus) = list.split_at(self.a_ends[i]);
            let (mut sum_x, mut sum_y) = if from_zero {
                ([0.0; L], [0.0; L])
            } else {
                (out_x[p], out_y[p])
            };
            for &e in minus {
                let (v_x, v_y) = (values_x[e], values_y[e]);
                sum_x = lanes(|l| sum_x[l] - v_x[l]);
                sum_y = lanes(|l| sum_y[l] - v_y[l]);
            }
            for &e in plus {
                let (v_x, v_y) = (values_x[e], values_y[e]);
                sum_x = lanes(|l| sum_x[l] + v_x[l]);
                sum_y = lanes(|l| sum_y[l] + v_y[l]);
            }
            out_x[p] = sum_x;
            out_y[p] = sum_y;
        }
    }
}

/// Sets `fx, fy` of every movable point to the sum of its springs' forces, as EvoGym's
/// indexed Eigen updates sum them (see [`Incidence`]). `lengths`, when given, are the edge
/// lengths of these positions, already measured. The work is split into a gather per edge,
/// one flat pass over edges × lanes, which vectorizes, and a sum per point.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn spring_forces<const L: usize>(
    model: &Model,
    (edges, incidence): (&[Range<usize>], &Incidence),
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
    incidence.sum_onto((edge_fx, edge_fy), (fx, fy), true, None);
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

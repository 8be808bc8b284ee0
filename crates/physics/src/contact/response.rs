//! The force response to one contact (docs/physics.md §6.3, `resolve_point_boxel_collisions`):
//! penalty, normal damping and friction on the point and the two ends of the edge it is
//! pushed out through; and the buffer the forces are summed into.

use super::super::aligned::LaneVec;
use super::super::constants::{
    DEGENERATE_LENGTH, DYNAMIC_FRICTION, FRICTION_GAIN, NORMAL_DAMPING, PARALLEL_DET, PENALTY_K,
    PENALTY_OFFSET,
};
use super::super::Lanes;
use super::plan::ContactPlan;
use super::search::Hit;
use super::{leaf_voxel, Contacts, Lane};
use crate::world::build::{corner, side, Voxel};

/// The contact forces on every point, all lanes, kept from one contact pass to the next.
///
/// Most points of a world usually belong to terrain that cannot move, and only a few of
/// them ever get a force, so a pass resets the moving objects' entries and the terrain
/// entries it gave forces to last time, not every entry.
#[derive(Debug, Clone)]
pub struct ContactForces<const L: usize> {
    x: LaneVec<L>,
    y: LaneVec<L>,
    /// Points of objects that cannot move which the last pass gave forces to.
    touched_static: Vec<usize>,
}

impl<const L: usize> ContactForces<L> {
    /// No force on any of `points` points.
    pub fn new(points: usize) -> Self {
        ContactForces {
            x: LaneVec::zeros(points),
            y: LaneVec::zeros(points),
            touched_static: Vec::with_capacity(256),
        }
    }

    /// Zero force everywhere again: at the moving objects' points and at the terrain points
    /// the last pass reached (the others are zero still).
    #[inline(always)]
    pub(super) fn reset(&mut self, plan: &ContactPlan) {
        for range in &plan.moving_points {
            self.x[range.clone()].fill([0.0; L]);
            self.y[range.clone()].fill([0.0; L]);
        }
        for &p in &self.touched_static {
            self.x[p] = [0.0; L];
            self.y[p] = [0.0; L];
        }
        self.touched_static.clear();
    }

    /// The forces as the pass leaves them, handed on with the search's self-collision
    /// verdicts.
    #[inline(always)]
    pub(super) fn contacts(&self, self_colliding: u64) -> Contacts<'_, L> {
        Contacts {
            x: &self.x,
            y: &self.y,
            self_colliding,
        }
    }
}

/// Applies one lane's contacts, in the order given, to `forces`.
#[inline(always)]
pub(super) fn apply<const L: usize>(
    view: &Lane<'_, L>,
    plan: &ContactPlan,
    hits: &[Hit],
    forces: &mut ContactForces<L>,
) {
    let objects = &view.input.model.objects;
    for hit in hits {
        let pair = &plan.pairs[hit.pair as usize];
        let (a, b) = (&objects[pair.a], &objects[pair.b]);
        let (voxel_a, voxel_b) = (
            leaf_voxel(a, hit.leaf_a as usize),
            leaf_voxel(b, hit.leaf_b as usize),
        );
        let (main, reference) = if hit.call == 0 {
            (voxel_a, voxel_b)
        } else {
            (voxel_b, voxel_a)
        };
        let slot = hit.slot as usize;
        let (cx, cy) = (&mut forces.x, &mut forces.y);
        point_response(view, main.points[slot], slot, main, reference, cx, cy);
        // The response reaches the point and two corners of the reference voxel.
        let reached = main.points.iter().chain(&reference.points);
        let touched = reached.filter(|&&q| plan.static_point[q]);
        forces.touched_static.extend(touched);
    }
}

/// `get_intersecting(edge1, edge2)`: closed segment intersection, parallel edges excluded.
fn edges_intersect<const L: usize>(view: &Lane<'_, L>, edge1: usize, edge2: usize) -> bool {
    let m = view.input.model;
    let (a1, b1) = (m.edge_a[edge1], m.edge_b[edge1]);
    let (a2, b2) = (m.edge_a[edge2], m.edge_b[edge2]);
    let (d1x, d1y) = (view.x(b1) - view.x(a1), view.y(b1) - view.y(a1));
    let (d2x, d2y) = (view.x(b2) - view.x(a2), view.y(b2) - view.y(a2));
    let det = -d1x * d2y + d2x * d1y;
    if det.abs() < PARALLEL_DET {
        return false;
    }
    let dx = view.x(a2) - view.x(a1);
    let dy = view.y(a2) - view.y(a1);
    let t = (-d2y * dx + d2x * dy) / det;
    let s = (-d1y * dx + d1x * dy) / det;
    (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s)
}

/// `dist_point_edge`: distance from point `p` to the line through edge `e`.
fn point_edge_distance<const L: usize>(view: &Lane<'_, L>, p: usize, e: usize) -> f64 {
    let m = view.input.model;
    let (a, b) = (m.edge_a[e], m.edge_b[e]);
    let (base_x, base_y) = (view.x(b) - view.x(a), view.y(b) - view.y(a));
    let length = (base_x * base_x + base_y * base_y).sqrt();
    if length < DEGENERATE_LENGTH {
        return 1000.0;
    }
    let (slant_x, slant_y) = (view.x(p) - view.x(a), view.y(p) - view.y(a));
    (base_x * slant_y - slant_x * base_y).abs() / length
}

/// Eigen's `normalized()`: divide by the norm unless it is zero.
#[inline]
fn normalized(vx: f64, vy: f64) -> (f64, f64) {
    let squared = vx * vx + vy * vy;
    if squared > 0.0 {
        let norm = squared.sqrt();
        (vx / norm, vy / norm)
    } else {
        (vx, vy)
    }
}

/// `resolve_point_boxel_collisions`: picks the nearest viable surface edge of `reference`
/// and applies penalty, normal damping and friction to `p` and that edge's endpoints.
#[inline(never)]
pub(super) fn point_response<const L: usize>(
    view: &Lane<'_, L>,
    p: usize,
    slot: usize,
    main: &Voxel,
    reference: &Voxel,
    cx: &mut [Lanes<L>],
    cy: &mut [Lanes<L>],
) {
    let model = view.input.model;
    let l = view.lane;
    let candidates = match slot {
        corner::TL => [main.edges[side::TOP], main.edges[side::LEFT]],
        corner::TR => [main.edges[side::TOP], main.edges[side::RIGHT]],
        corner::BL => [main.edges[side::BOTTOM], main.edges[side::LEFT]],
        _ => [main.edges[side::BOTTOM], main.edges[side::RIGHT]],
    };
    let mut chosen: Option<(usize, f64)> = None;
    for &e in &reference.edges {
        if !model.on_surface[e] {
            continue;
        }
        if !candidates.iter().any(|&c| edges_intersect(view, c, e)) {
            continue;
        }
        let score = point_edge_distance(view, p, e);
        chosen = match chosen {
            Some((_, best)) if score < best => Some((e, score)),
            None => Some((e, score)),
            kept => kept,
        };
    }
    let Some((edge, depth)) = chosen else {
        return;
    };
    let (a, b) = (model.edge_a[edge], model.edge_b[edge]);
    let (nx, ny) = normalized(-(view.y(b) - view.y(a)), view.x(b) - view.x(a));
    let push = PENALTY_OFFSET + depth;
    let (fnx, fny) = (nx * PENALTY_K * push, ny * PENALTY_K * push);
    let (ux, uy) = normalized(nx, ny);
    let along = |q: usize| ux * view.vx(q) + uy * view.vy(q);
    let (dp, da, db) = (along(p), along(a), along(b));
    let (d1x, d1y) = (-ux * dp * NORMAL_DAMPING, -uy * dp * NORMAL_DAMPING);
    let (d2x, d2y) = (ux * da * NORMAL_DAMPING, uy * da * NORMAL_DAMPING);
    let (d3x, d3y) = (ux * db * NORMAL_DAMPING, uy * db * NORMAL_DAMPING);
    cx[p][l] += fnx + d1x;
    cy[p][l] += fny + d1y;
    cx[a][l] -= fnx / 2.0 + d2x / 2.0;
    cy[a][l] -= fny / 2.0 + d2y / 2.0;
    cx[b][l] -= fnx / 2.0 + d3x / 2.0;
    cy[b][l] -= fny / 2.0 + d3y / 2.0;

    let (mut tx, mut ty) = (-uy, ux);
    let mut tangential = tx * view.vx(p) + ty * view.vy(p);
    let normal_magnitude = (fnx * fnx + fny * fny).sqrt();
    if tangential < 0.0 {
        tangential *= -1.0;
        tx *= -1.0;
        ty *= -1.0;
    }
    let saturation = (tangential / (DYNAMIC_FRICTION * normal_magnitude)).tanh();
    let friction = |t: f64| -(FRICTION_GAIN * t) * DYNAMIC_FRICTION * normal_magnitude * saturation;
    let (ffx, ffy) = (friction(tx), friction(ty));
    cx[p][l] += ffx;
    cy[p][l] += ffy;
    cx[a][l] -= ffx / 2.0;
    cy[a][l] -= ffy / 2.0;
    cx[b][l] -= ffx / 2.0;
    cy[b][l] -= ffy / 2.0;
}

//! Object–object contact (spec §6): bounding-box trees, the point-in-voxel test, and the
//! penalty, damping and friction forces, visited in EvoGym's order so sums round alike.

use crate::world::bbtree::{BoundingBox, TreeNode};
use crate::world::build::{corner, side, Model, ObjectModel, Voxel};

/// Penalty stiffness between objects.
const PENALTY_K: f64 = 300000.0 * 7.0;
/// Constant added to the penetration depth.
const PENALTY_OFFSET: f64 = 0.005;
/// Normal velocity damping.
const NORMAL_DAMPING: f64 = 140.0;
/// `dynamic_friction_const`.
const DYNAMIC_FRICTION: f64 = 0.2;
/// `friction_const`.
const FRICTION_GAIN: f64 = 150.0 * 8.0;
/// Segments whose cross product is below this count as parallel.
const PARALLEL_DET: f64 = 0.0001;
/// Edges shorter than this are degenerate for the distance test.
const DEGENERATE_LENGTH: f64 = 0.000001;

/// Read-only inputs of one contact pass.
pub struct ContactInput<'a> {
    /// The world.
    pub model: &'a Model,
    /// Current x (internal units).
    pub x: &'a [f64],
    /// Current y.
    pub y: &'a [f64],
    /// Finite-difference velocity x (`vel_true`).
    pub vx: &'a [f64],
    /// Finite-difference velocity y.
    pub vy: &'a [f64],
}

/// Recomputes the tree nodes' boxes from the positions (`recompute_bbs`). Objects that
/// cannot move keep their boxes unless `include_static` asks for them too (the first time).
pub fn recompute_boxes(
    model: &Model,
    x: &[f64],
    y: &[f64],
    boxes: &mut [Vec<BoundingBox>],
    include_static: bool,
) {
    for (object, boxes) in model.objects.iter().zip(boxes.iter_mut()) {
        if include_static || !object.is_static {
            recompute_object_boxes(object, x, y, boxes);
        }
    }
}

fn recompute_object_boxes(object: &ObjectModel, x: &[f64], y: &[f64], boxes: &mut [BoundingBox]) {
    for (i, node) in object.tree.nodes.iter().enumerate() {
        boxes[i] = match *node {
            TreeNode::Leaf(v) => BoundingBox::of_points(&object.voxels[v].points, x, y),
            TreeNode::Branch(a, b) => boxes[a].union(&boxes[b]),
        };
    }
}

/// `resolve_collisions`: fills `cx, cy` with this substep's contact forces. Pairs of objects
/// that can never move (all points fixed) are skipped: their forces land only on fixed points.
pub fn collide(
    input: &ContactInput<'_>,
    boxes: &[Vec<BoundingBox>],
    cx: &mut [f64],
    cy: &mut [f64],
) {
    cx.fill(0.0);
    cy.fill(0.0);
    let objects = &input.model.objects;
    let mut forces = Forces { cx, cy };
    for i in 0..objects.len() {
        for j in i..objects.len() {
            if objects[i].is_static && objects[j].is_static {
                continue;
            }
            let pair = ObjectPair {
                input,
                a: &objects[i],
                b: &objects[j],
                a_boxes: &boxes[i],
                b_boxes: &boxes[j],
            };
            pair.traverse(objects[i].tree.root(), objects[j].tree.root(), &mut forces);
        }
    }
}

struct Forces<'a> {
    cx: &'a mut [f64],
    cy: &'a mut [f64],
}

struct ObjectPair<'a> {
    input: &'a ContactInput<'a>,
    a: &'a ObjectModel,
    b: &'a ObjectModel,
    a_boxes: &'a [BoundingBox],
    b_boxes: &'a [BoundingBox],
}

impl ObjectPair<'_> {
    /// `resolve_object_collisions`: descends both trees in EvoGym's order.
    fn traverse(&self, na: usize, nb: usize, forces: &mut Forces<'_>) {
        let (box_a, box_b) = (&self.a_boxes[na], &self.b_boxes[nb]);
        if !box_a.overlaps(box_b) {
            return;
        }
        match (self.a.tree.nodes[na], self.b.tree.nodes[nb]) {
            (TreeNode::Leaf(va), TreeNode::Leaf(vb)) => {
                // Only voxels of one object can share corners; a voxel against itself
                // shares all four, so it has nothing to test.
                let same_object = std::ptr::eq(self.a, self.b);
                if same_object && va == vb {
                    return;
                }
                let (main, reference) = (&self.a.voxels[va], &self.b.voxels[vb]);
                voxel_collision(self.input, main, reference, same_object, forces);
                voxel_collision(self.input, reference, main, same_object, forces);
            }
            (TreeNode::Leaf(_), TreeNode::Branch(b1, b2)) => {
                self.traverse(na, b1, forces);
                self.traverse(na, b2, forces);
            }
            (TreeNode::Branch(a1, a2), TreeNode::Leaf(_)) => {
                self.traverse(a1, nb, forces);
                self.traverse(a2, nb, forces);
            }
            (TreeNode::Branch(a1, a2), TreeNode::Branch(b1, b2)) => {
                if box_a.area() < box_b.area() {
                    self.traverse(na, b1, forces);
                    self.traverse(na, b2, forces);
                } else {
                    self.traverse(a1, nb, forces);
                    self.traverse(a2, nb, forces);
                }
            }
        }
    }
}

/// Counts the robot's non-adjacent overlapping leaf pairs (spec §7), with the boxes of the
/// substep's contact pass. EvoGym descends the tree, which reaches every ordered pair of
/// overlapping leaves exactly once; the count does not depend on the order, so a flat scan
/// of the precomputed candidate pairs gives the same number with less work.
pub fn count_self_collisions(object: &ObjectModel, boxes: &[BoundingBox]) -> usize {
    object
        .distant_leaf_pairs
        .iter()
        .filter(|&&(a, b)| boxes[a].overlaps(&boxes[b]))
        .count()
}

/// EvoGym's own `count_object_self_collisions`: the tree descent. Kept as the reference
/// that [`count_self_collisions`] is tested against.
pub fn count_self_collisions_by_tree(object: &ObjectModel, boxes: &[BoundingBox]) -> usize {
    fn count(object: &ObjectModel, boxes: &[BoundingBox], na: usize, nb: usize) -> usize {
        if !boxes[na].overlaps(&boxes[nb]) {
            return 0;
        }
        match (object.tree.nodes[na], object.tree.nodes[nb]) {
            (TreeNode::Leaf(va), TreeNode::Leaf(vb)) => {
                let (ga, gb) = (object.voxels[va].grid_index, object.voxels[vb].grid_index);
                if ga == gb {
                    return 0;
                }
                let w = object.width;
                let dx = (ga % w) as i64 - (gb % w) as i64;
                let dy = (ga / w) as i64 - (gb / w) as i64;
                usize::from(dx.abs() > 1 || dy.abs() > 1)
            }
            (TreeNode::Leaf(_), TreeNode::Branch(b1, b2)) => {
                count(object, boxes, na, b1) + count(object, boxes, na, b2)
            }
            (TreeNode::Branch(a1, a2), TreeNode::Leaf(_)) => {
                count(object, boxes, a1, nb) + count(object, boxes, a2, nb)
            }
            (TreeNode::Branch(a1, a2), TreeNode::Branch(b1, b2)) => {
                if boxes[na].area() < boxes[nb].area() {
                    count(object, boxes, na, b1) + count(object, boxes, na, b2)
                } else {
                    count(object, boxes, a1, nb) + count(object, boxes, a2, nb)
                }
            }
        }
    }
    let root = object.tree.root();
    count(object, boxes, root, root)
}

/// `resolve_boxel_collisions(main, ref)`: each corner of `main` inside `reference`, except
/// corners the two share (possible only when `may_share`: both in one object).
fn voxel_collision(
    input: &ContactInput<'_>,
    main: &Voxel,
    reference: &Voxel,
    may_share: bool,
    forces: &mut Forces<'_>,
) {
    for slot in 0..4 {
        let p = main.points[slot];
        if may_share && reference.points.contains(&p) {
            continue;
        }
        if point_in_voxel(input, p, reference) {
            point_response(input, p, slot, main, reference, forces);
        }
    }
}

#[inline]
fn cross(ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    ax * by - ay * bx
}

/// `Boxel::point_in_boxel`: two triangle tests with the boundary counted inside.
fn point_in_voxel(input: &ContactInput<'_>, p: usize, voxel: &Voxel) -> bool {
    let (px, py) = (input.x[p], input.y[p]);
    let rel = |q: usize| (input.x[q] - px, input.y[q] - py);
    let tl = rel(voxel.points[corner::TL]);
    let tr = rel(voxel.points[corner::TR]);
    let bl = rel(voxel.points[corner::BL]);
    let br = rel(voxel.points[corner::BR]);
    let a = cross(tl.0, tl.1, tr.0, tr.1);
    let b = cross(tr.0, tr.1, br.0, br.1);
    let c = cross(br.0, br.1, tl.0, tl.1);
    if c * a >= 0.0 && c * b >= 0.0 {
        return true;
    }
    let d = cross(tl.0, tl.1, bl.0, bl.1);
    let e = cross(bl.0, bl.1, br.0, br.1);
    c * d >= 0.0 && c * e >= 0.0
}

/// `get_intersecting(edge1, edge2)`: closed segment intersection, parallel edges excluded.
fn edges_intersect(input: &ContactInput<'_>, edge1: usize, edge2: usize) -> bool {
    let m = input.model;
    let (a1, b1) = (m.edge_a[edge1], m.edge_b[edge1]);
    let (a2, b2) = (m.edge_a[edge2], m.edge_b[edge2]);
    let (x, y) = (input.x, input.y);
    let (d1x, d1y) = (x[b1] - x[a1], y[b1] - y[a1]);
    let (d2x, d2y) = (x[b2] - x[a2], y[b2] - y[a2]);
    let det = -d1x * d2y + d2x * d1y;
    if det.abs() < PARALLEL_DET {
        return false;
    }
    let dx = x[a2] - x[a1];
    let dy = y[a2] - y[a1];
    let t = (-d2y * dx + d2x * dy) / det;
    let s = (-d1y * dx + d1x * dy) / det;
    (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s)
}

/// `dist_point_edge`: distance from point `p` to the line through edge `e`.
fn point_edge_distance(input: &ContactInput<'_>, p: usize, e: usize) -> f64 {
    let m = input.model;
    let (a, b) = (m.edge_a[e], m.edge_b[e]);
    let (x, y) = (input.x, input.y);
    let (base_x, base_y) = (x[b] - x[a], y[b] - y[a]);
    let length = (base_x * base_x + base_y * base_y).sqrt();
    if length < DEGENERATE_LENGTH {
        return 1000.0;
    }
    let (slant_x, slant_y) = (x[p] - x[a], y[p] - y[a]);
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
fn point_response(
    input: &ContactInput<'_>,
    p: usize,
    slot: usize,
    main: &Voxel,
    reference: &Voxel,
    forces: &mut Forces<'_>,
) {
    let model = input.model;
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
        if !candidates.iter().any(|&c| edges_intersect(input, c, e)) {
            continue;
        }
        let score = point_edge_distance(input, p, e);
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
    let (x, y, vx, vy) = (input.x, input.y, input.vx, input.vy);
    let (nx, ny) = normalized(-(y[b] - y[a]), x[b] - x[a]);
    let push = PENALTY_OFFSET + depth;
    let (fnx, fny) = (nx * PENALTY_K * push, ny * PENALTY_K * push);
    let (ux, uy) = normalized(nx, ny);
    let along = |q: usize| ux * vx[q] + uy * vy[q];
    let (dp, da, db) = (along(p), along(a), along(b));
    let (d1x, d1y) = (-ux * dp * NORMAL_DAMPING, -uy * dp * NORMAL_DAMPING);
    let (d2x, d2y) = (ux * da * NORMAL_DAMPING, uy * da * NORMAL_DAMPING);
    let (d3x, d3y) = (ux * db * NORMAL_DAMPING, uy * db * NORMAL_DAMPING);
    let (cx, cy) = (&mut *forces.cx, &mut *forces.cy);
    cx[p] += fnx + d1x;
    cy[p] += fny + d1y;
    cx[a] -= fnx / 2.0 + d2x / 2.0;
    cy[a] -= fny / 2.0 + d2y / 2.0;
    cx[b] -= fnx / 2.0 + d3x / 2.0;
    cy[b] -= fny / 2.0 + d3y / 2.0;

    let (mut tx, mut ty) = (-uy, ux);
    let mut tangential = tx * vx[p] + ty * vy[p];
    let normal_magnitude = (fnx * fnx + fny * fny).sqrt();
    if tangential < 0.0 {
        tangential *= -1.0;
        tx *= -1.0;
        ty *= -1.0;
    }
    let saturation = (tangential / (DYNAMIC_FRICTION * normal_magnitude)).tanh();
    let friction = |t: f64| -(FRICTION_GAIN * t) * DYNAMIC_FRICTION * normal_magnitude * saturation;
    let (ffx, ffy) = (friction(tx), friction(ty));
    cx[p] += ffx;
    cy[p] += ffy;
    cx[a] -= ffx / 2.0;
    cy[a] -= ffy / 2.0;
    cx[b] -= ffx / 2.0;
    cy[b] -= ffy / 2.0;
}

//! Bounding boxes of the tree nodes in every lane (docs/physics.md §6.1, `recompute_bbs`),
//! and the lane masks their overlap tests give.

use super::super::{lanes, Lanes};
use crate::world::bbtree::{BoundingBox, TreeNode};
use crate::world::build::{Model, ObjectModel};

/// Bounding boxes of one tree node in every lane. Aligned to a cache line, as the lane
/// arrays are (see [`super::aligned`]): with 8 lanes each bound is one AVX-512 register.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct LaneBox<const L: usize> {
    /// Lower x.
    pub min_x: Lanes<L>,
    /// Lower y.
    pub min_y: Lanes<L>,
    /// Upper x.
    pub max_x: Lanes<L>,
    /// Upper y.
    pub max_y: Lanes<L>,
}

impl<const L: usize> LaneBox<L> {
    /// The box of lane `lane`.
    pub fn lane(&self, lane: usize) -> BoundingBox {
        BoundingBox {
            min_x: self.min_x[lane],
            min_y: self.min_y[lane],
            max_x: self.max_x[lane],
            max_y: self.max_y[lane],
        }
    }

    /// Whether lane `l` of the two boxes is apart (touching is not).
    #[inline(always)]
    pub(super) fn apart(&self, other: &Self, l: usize) -> bool {
        // `|`, not `||`: all four comparisons in every lane, which vectorizes.
        (self.min_x[l] > other.max_x[l])
            | (self.max_x[l] < other.min_x[l])
            | (self.min_y[l] > other.max_y[l])
            | (self.max_y[l] < other.min_y[l])
    }

    /// Whether some lane overlaps `other` (touching counts): the common question, answered
    /// with one reduction before any lane mask is made.
    #[inline(always)]
    pub(super) fn overlaps_some(&self, other: &Self) -> bool {
        let mut some = false;
        for l in 0..L {
            some |= !self.apart(other, l);
        }
        some
    }

    /// Bit `l` set where lane `l` overlaps `other` (touching counts).
    #[inline(always)]
    pub(super) fn overlap_mask(&self, other: &Self) -> u64 {
        let apart: [bool; L] = lanes(|l| self.apart(other, l));
        mask(&apart) ^ lane_bits::<L>()
    }
}

/// The lanes where `flags` is set, as bits.
#[inline(always)]
pub(super) fn mask<const L: usize>(flags: &[bool; L]) -> u64 {
    let mut bits = 0u64;
    for (l, &flag) in flags.iter().enumerate() {
        bits |= u64::from(flag) << l;
    }
    bits
}

/// All `L` lane bits.
#[inline(always)]
pub(super) fn lane_bits<const L: usize>() -> u64 {
    if L >= 64 {
        u64::MAX
    } else {
        (1u64 << L) - 1
    }
}

/// `std::min` / `std::max` as Eigen's coefficient-wise min and max evaluate them.
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a < b {
        b
    } else {
        a
    }
}

/// Boxes for every node of `object`'s tree in every lane.
#[inline(always)]
fn compute_object_boxes<const L: usize>(
    object: &ObjectModel,
    x: &[Lanes<L>],
    y: &[Lanes<L>],
    boxes: &mut [LaneBox<L>],
) {
    for (i, node) in object.tree.nodes.iter().enumerate() {
        boxes[i] = match *node {
            TreeNode::Leaf(v) => {
                let [p0, p1, p2, p3] = object.voxels[v].points;
                let mut b = LaneBox {
                    min_x: x[p0],
                    min_y: y[p0],
                    max_x: x[p0],
                    max_y: y[p0],
                };
                for p in [p1, p2, p3] {
                    for l in 0..L {
                        b.min_x[l] = min(b.min_x[l], x[p][l]);
                        b.min_y[l] = min(b.min_y[l], y[p][l]);
                        b.max_x[l] = max(b.max_x[l], x[p][l]);
                        b.max_y[l] = max(b.max_y[l], y[p][l]);
                    }
                }
                b
            }
            TreeNode::Branch(a, c) => {
                let (a, c) = (&boxes[a], &boxes[c]);
                LaneBox {
                    min_x: lanes(|l| min(a.min_x[l], c.min_x[l])),
                    min_y: lanes(|l| min(a.min_y[l], c.min_y[l])),
                    max_x: lanes(|l| max(a.max_x[l], c.max_x[l])),
                    max_y: lanes(|l| max(a.max_y[l], c.max_y[l])),
                }
            }
        };
    }
}

/// Recomputes the tree nodes' boxes from the positions (`recompute_bbs`), and hands them
/// on to the contact pass and the self-collision test. Objects that cannot move keep their
/// boxes unless `include_static` asks for them too (the first time).
#[inline(always)]
pub fn recompute_boxes<'b, const L: usize>(
    model: &Model,
    x: &[Lanes<L>],
    y: &[Lanes<L>],
    boxes: &'b mut [Vec<LaneBox<L>>],
    include_static: bool,
) -> &'b [Vec<LaneBox<L>>] {
    for (object, boxes) in model.objects.iter().zip(boxes.iter_mut()) {
        if include_static || !object.is_static {
            compute_object_boxes(object, x, y, boxes);
        }
    }
    boxes
}

/// Fresh boxes for every object's tree, computed from positions.
pub fn initial_boxes<const L: usize>(
    model: &Model,
    x: &[Lanes<L>],
    y: &[Lanes<L>],
) -> Vec<Vec<LaneBox<L>>> {
    let empty = LaneBox {
        min_x: [0.0; L],
        min_y: [0.0; L],
        max_x: [0.0; L],
        max_y: [0.0; L],
    };
    let mut boxes: Vec<Vec<LaneBox<L>>> = model
        .objects
        .iter()
        .map(|o| vec![empty; o.tree.nodes.len()])
        .collect();
    recompute_boxes(model, x, y, &mut boxes, true);
    boxes
}

//! EvoGym's own tree descents (`resolve_collisions`, `count_object_self_collisions`), kept
//! as the definition the fast passes are tested against (test builds only).

use super::super::Lanes;
use super::response::point_response;
use super::search::point_in_voxel;
use super::{ContactInput, Lane};
use crate::world::bbtree::{BoundingBox, TreeNode};
use crate::world::build::ObjectModel;

/// `resolve_collisions` exactly as EvoGym runs it: both trees descended from the roots,
/// each contact's forces added as it is met. One world; `boxes` from its positions.
pub(super) fn collide(
    input: &ContactInput<'_, 1>,
    boxes: &[Vec<BoundingBox>],
    cx: &mut [Lanes<1>],
    cy: &mut [Lanes<1>],
) {
    cx.fill([0.0]);
    cy.fill([0.0]);
    let objects = &input.model.objects;
    let view = Lane { input, lane: 0 };
    for i in 0..objects.len() {
        for j in i..objects.len() {
            if objects[i].is_static && objects[j].is_static {
                continue;
            }
            let pair = Pair {
                view: &view,
                a: &objects[i],
                b: &objects[j],
                a_boxes: &boxes[i],
                b_boxes: &boxes[j],
            };
            pair.traverse(objects[i].tree.root(), objects[j].tree.root(), cx, cy);
        }
    }
}

struct Pair<'a> {
    view: &'a Lane<'a, 1>,
    a: &'a ObjectModel,
    b: &'a ObjectModel,
    a_boxes: &'a [BoundingBox],
    b_boxes: &'a [BoundingBox],
}

impl Pair<'_> {
    /// `resolve_object_collisions`.
    fn traverse(&self, na: usize, nb: usize, cx: &mut [Lanes<1>], cy: &mut [Lanes<1>]) {
        let (box_a, box_b) = (&self.a_boxes[na], &self.b_boxes[nb]);
        if !box_a.overlaps(box_b) {
            return;
        }
        match (self.a.tree.nodes[na], self.b.tree.nodes[nb]) {
            (TreeNode::Leaf(va), TreeNode::Leaf(vb)) => {
                let same_object = std::ptr::eq(self.a, self.b);
                if same_object && va == vb {
                    return;
                }
                let (main, other) = (&self.a.voxels[va], &self.b.voxels[vb]);
                for (main, other) in [(main, other), (other, main)] {
                    for slot in 0..4 {
                        let p = main.points[slot];
                        if same_object && other.points.contains(&p) {
                            continue;
                        }
                        if point_in_voxel(self.view, p, other) {
                            point_response(self.view, p, slot, main, other, cx, cy);
                        }
                    }
                }
            }
            (TreeNode::Leaf(_), TreeNode::Branch(b1, b2)) => {
                self.traverse(na, b1, cx, cy);
                self.traverse(na, b2, cx, cy);
            }
            (TreeNode::Branch(a1, a2), TreeNode::Leaf(_)) => {
                self.traverse(a1, nb, cx, cy);
                self.traverse(a2, nb, cx, cy);
            }
            (TreeNode::Branch(a1, a2), TreeNode::Branch(b1, b2)) => {
                if box_a.area() < box_b.area() {
                    self.traverse(na, b1, cx, cy);
                    self.traverse(na, b2, cx, cy);
                } else {
                    self.traverse(a1, nb, cx, cy);
                    self.traverse(a2, nb, cx, cy);
                }
            }
        }
    }
}

/// EvoGym's own `count_object_self_collisions`: the tree descent.
pub(super) fn count_self_collisions_by_tree(object: &ObjectModel, boxes: &[BoundingBox]) -> usize {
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

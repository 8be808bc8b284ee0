//! EvoGym's visit order (docs/physics.md §6.1): the order in which its descent of two trees
//! meets the contacts of one lane. The order changes only the rounding of the force sums,
//! but bit-identical trajectories need it.

use std::cmp::Ordering;

use super::boxes::LaneBox;
use super::plan::ContactPlan;
use super::search::Hit;
use crate::world::bbtree::TreeNode;
use crate::world::build::Model;

/// Sorts one lane's contacts into the order EvoGym's descent meets them.
#[inline(always)]
pub(super) fn sort<const L: usize>(
    model: &Model,
    plan: &ContactPlan,
    boxes: &[Vec<LaneBox<L>>],
    lane: usize,
    hits: &mut [Hit],
) {
    if hits.len() > 1 {
        hits.sort_unstable_by(|h, k| visit_order(model, plan, boxes, lane, h, k));
    }
}

/// The order in which EvoGym's descent (`resolve_object_collisions` from the two roots)
/// meets two contacts of one lane: by object pair, then by the descent, which at each node
/// pair splits the node with the larger box (the first on ties) and visits its first
/// child's subtree before its second's, then by call and corner.
fn visit_order<const L: usize>(
    model: &Model,
    plan: &ContactPlan,
    boxes: &[Vec<LaneBox<L>>],
    lane: usize,
    h: &Hit,
    k: &Hit,
) -> Ordering {
    if h.pair != k.pair {
        return h.pair.cmp(&k.pair);
    }
    if (h.leaf_a, h.leaf_b) != (k.leaf_a, k.leaf_b) {
        let pair = &plan.pairs[h.pair as usize];
        let (tree_a, tree_b) = (&plan.trees[pair.a], &plan.trees[pair.b]);
        let (nodes_a, nodes_b) = (
            &model.objects[pair.a].tree.nodes,
            &model.objects[pair.b].tree.nodes,
        );
        let (ha, hb) = (
            &tree_a.paths[h.leaf_a as usize],
            &tree_b.paths[h.leaf_b as usize],
        );
        let (ka, kb) = (
            &tree_a.paths[k.leaf_a as usize],
            &tree_b.paths[k.leaf_b as usize],
        );
        let (mut da, mut db) = (0, 0);
        loop {
            // Both contacts sit under the same node pair (ha[da], hb[db]) here.
            let (na, nb) = (ha[da], hb[db]);
            let split_b = match (nodes_a[na], nodes_b[nb]) {
                (TreeNode::Leaf(_), TreeNode::Leaf(_)) => {
                    unreachable!("distinct leaf pairs part before both paths end")
                }
                (TreeNode::Leaf(_), TreeNode::Branch(..)) => true,
                (TreeNode::Branch(..), TreeNode::Leaf(_)) => false,
                (TreeNode::Branch(..), TreeNode::Branch(..)) => {
                    let area = |b: &LaneBox<L>| b.lane(lane).area();
                    area(&boxes[pair.a][na]) < area(&boxes[pair.b][nb])
                }
            };
            let (node, next_h, next_k, nodes) = if split_b {
                db += 1;
                (nb, hb[db], kb[db], nodes_b)
            } else {
                da += 1;
                (na, ha[da], ka[da], nodes_a)
            };
            if next_h != next_k {
                let TreeNode::Branch(first, _) = nodes[node] else {
                    unreachable!("only branches are split")
                };
                return if next_h == first {
                    Ordering::Less
                } else {
                    Ordering::Greater
                };
            }
        }
    }
    (h.call, h.slot).cmp(&(k.call, k.slot))
}

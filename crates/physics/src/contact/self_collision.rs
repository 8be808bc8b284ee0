//! EvoGym's self-collision test (docs/physics.md §7): a robot whose tree has more
//! overlapping pairs of distant leaves than it has surface voxels ends the step. The
//! contact search counts moving robots as it goes; robots that cannot move are counted here.

use super::super::lanes;
use super::boxes::LaneBox;
use super::plan::ContactPlan;
use super::Contacts;
use crate::world::bbtree::BoundingBox;
use crate::world::build::{Model, ObjectModel};

/// The self-collision test (docs/physics.md §7) in every lane: the lanes where some robot
/// has more overlapping non-adjacent leaf pairs than surface voxels (each unordered pair
/// counting twice). [`collide`](super::collide) counts them for the moving robots while it
/// searches, so this takes its [`Contacts`] and the same boxes; robots that cannot move are
/// counted here.
#[inline(always)]
pub fn self_colliding<const L: usize>(
    model: &Model,
    plan: &ContactPlan,
    boxes: &[Vec<LaneBox<L>>],
    contacts: &Contacts<'_, L>,
) -> [bool; L] {
    let mut colliding: [bool; L] = lanes(|l| contacts.self_colliding >> l & 1 == 1);
    for (r, pairs) in &plan.uncounted_robots {
        let boxes = &boxes[*r];
        let mut count = [0u64; L];
        for &(a, b) in pairs {
            count_pair(
                &mut count,
                boxes[a as usize].overlap_mask(&boxes[b as usize]),
            );
        }
        let limit = model.objects[*r].surface_voxels.len() as u64;
        for l in 0..L {
            colliding[l] |= count[l] > limit;
        }
    }
    colliding
}

/// Counts the robot's non-adjacent overlapping leaf pairs (docs/physics.md §7). EvoGym
/// descends the tree, which reaches every ordered pair of overlapping leaves exactly once;
/// the count does not depend on the order, so a flat scan of the candidate pairs gives the
/// same number with less work.
pub fn count_self_collisions(object: &ObjectModel, boxes: &[BoundingBox]) -> usize {
    object
        .distant_leaf_pairs
        .iter()
        .filter(|&&(a, b)| boxes[a].overlaps(&boxes[b]))
        .count()
}

/// Counts an unordered leaf pair, twice, in the lanes of `overlap` (docs/physics.md §7).
#[inline(always)]
pub(super) fn count_pair<const L: usize>(count: &mut [u64; L], overlap: u64) {
    if overlap != 0 {
        for (l, count) in count.iter_mut().enumerate() {
            *count += 2 * ((overlap >> l) & 1);
        }
    }
}

//! Contact (docs/physics.md §6) and the self-collision test (docs/physics.md §7): the first
//! and the last stage of a substep.
//!
//! EvoGym finds contacts between objects by descending two bounding-box trees and applies
//! each contact's forces as it meets it. A contact's forces depend only on the positions
//! and velocities of the substep, never on the forces summed so far, so the order matters
//! only for the rounding of the sums. This stage therefore *finds* contacts the cheap way —
//! every leaf pair of moving objects checked in lockstep across lanes, static terrain
//! queried through its tree — and then applies them in the order EvoGym's descent would
//! have met them. In the order a substep runs them:
//!
//! 1. [`recompute_boxes`] (`boxes`): the tree nodes' boxes from the positions.
//! 2. [`collide`]: the lockstep search (`search`), guided by what the world alone
//!    decides ([`ContactPlan`], `plan`), finds each lane's contacts; they are sorted into
//!    EvoGym's visit order (`order`) and each gets its forces (`response`), summed into
//!    [`ContactForces`]. It returns [`Contacts`]: the forces, and the lanes where the search
//!    found a moving robot colliding with itself.
//! 3. [`self_colliding`] (`self_collision`), after the rest of the substep: the test that
//!    can end a step, from the same boxes and what the search counted.
//!
//! The ground (`ground`, docs/physics.md §6.4) is a contact too, but it acts inside the
//! derivative, in every RK4 stage, so the integrator calls it.
//!
//! EvoGym's own tree descent is kept in `descent`, in test builds only: the oracle the
//! tests in `tests` check the fast passes against, bit for bit.

mod boxes;
#[cfg(test)]
mod descent;
pub(crate) mod ground;
mod order;
mod plan;
mod response;
mod search;
mod self_collision;
#[cfg(test)]
mod tests;

pub use boxes::{initial_boxes, recompute_boxes, LaneBox};
pub use plan::ContactPlan;
pub use response::ContactForces;
pub use search::ContactScratch;
pub use self_collision::{count_self_collisions, self_colliding};

use super::constants::DT;
use super::Lanes;
use crate::world::build::{Model, ObjectModel, Voxel};

/// Read-only inputs of one contact pass.
pub struct ContactInput<'a, const L: usize> {
    /// The world.
    pub model: &'a Model,
    /// Current x (internal units).
    pub x: &'a [Lanes<L>],
    /// Current y.
    pub y: &'a [Lanes<L>],
    /// x at the start of the previous substep. EvoGym's finite-difference velocity
    /// `vel_true` is `(x − last_x) / dt`; it is worked out only where a contact needs it.
    pub last_x: &'a [Lanes<L>],
    /// y at the start of the previous substep.
    pub last_y: &'a [Lanes<L>],
}

/// What the contact pass hands on to the rest of the substep: this substep's contact
/// forces, borrowed from the [`ContactForces`] they were summed into, and what the search
/// found for the self-collision test.
#[derive(Debug, Clone, Copy)]
pub struct Contacts<'a, const L: usize> {
    /// Contact force on every point, x.
    pub x: &'a [Lanes<L>],
    /// Contact force on every point, y.
    pub y: &'a [Lanes<L>],
    /// Bit `l` set where the search found a moving robot colliding with itself in lane `l`
    /// (docs/physics.md §7); [`self_colliding`] adds the robots that cannot move.
    pub self_colliding: u64,
}

/// `resolve_collisions`: this substep's contact forces in every lane, summed into `forces`
/// (which keeps them until the next pass), and the search's self-collision count.
#[inline(always)]
pub fn collide<'f, const L: usize>(
    input: &ContactInput<'_, L>,
    plan: &ContactPlan,
    boxes: &[Vec<LaneBox<L>>],
    scratch: &mut ContactScratch,
    forces: &'f mut ContactForces<L>,
) -> Contacts<'f, L> {
    forces.reset(plan);
    let found = search::find(input, plan, boxes, scratch);
    for (lane, hits) in found.hits.iter_mut().enumerate() {
        order::sort(input.model, plan, boxes, lane, hits);
        response::apply(&Lane { input, lane }, plan, hits, forces);
    }
    forces.contacts(found.self_colliding)
}

/// One lane's view of the positions and velocities.
struct Lane<'a, const L: usize> {
    input: &'a ContactInput<'a, L>,
    lane: usize,
}

impl<const L: usize> Lane<'_, L> {
    #[inline(always)]
    fn x(&self, p: usize) -> f64 {
        self.input.x[p][self.lane]
    }
    #[inline(always)]
    fn y(&self, p: usize) -> f64 {
        self.input.y[p][self.lane]
    }
    /// `vel_true` x, as `update_true_vel` computes it.
    #[inline(always)]
    fn vx(&self, p: usize) -> f64 {
        (self.x(p) - self.input.last_x[p][self.lane]) / DT
    }
    #[inline(always)]
    fn vy(&self, p: usize) -> f64 {
        (self.y(p) - self.input.last_y[p][self.lane]) / DT
    }
}

/// The voxel of leaf `leaf` of `object`.
#[inline(always)]
fn leaf_voxel(object: &ObjectModel, leaf: usize) -> &Voxel {
    &object.voxels[object.surface_voxels[leaf]]
}

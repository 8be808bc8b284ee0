//! The substep (docs/physics.md §5) as a pipeline of stages, each handing the next what it
//! needs as a view into buffers the batch holds: the tree boxes, then the contacts (forces
//! and the search's self-collision count), then the integration and the edge-length
//! constraints, which move the state, and last the self-collision test's verdict.

use std::ops::Range;

use super::super::integrate::{self, Frozen};
use super::super::{constraints, contact, Lanes};
use super::Batch;

impl<const L: usize> Batch<L> {
    /// The substep itself, inlined into each instruction-set variant.
    #[inline(always)]
    pub(super) fn substep_inline(&mut self) -> [bool; L] {
        let model = &*self.model;
        let plan = &*self.plan;
        let state = &mut self.state;
        let boxes = contact::recompute_boxes(model, &state.x, &state.y, &mut self.boxes, false);
        let input = contact::ContactInput {
            model,
            x: &state.x,
            y: &state.y,
            last_x: &self.last_x,
            last_y: &self.last_y,
        };
        let contacts = contact::collide(
            &input,
            &plan.contact,
            boxes,
            &mut self.contact_scratch,
            &mut self.contact_forces,
        );
        // The next substep's contacts take their velocities from these positions.
        copy_points(
            &plan.dynamic_points,
            (&state.x, &state.y),
            (&mut self.last_x, &mut self.last_y),
        );
        let frozen = Frozen {
            model,
            points: &plan.dynamic_points,
            incidence: &plan.incidence,
            goal: &self.goal,
            stiffness: &self.stiffness,
            unfixed: &plan.unfixed_points,
            cx: contacts.x,
            cy: contacts.y,
        };
        integrate::rk4(&frozen, &mut self.rest, state, &mut self.rk4_scratch);
        constraints::constrain_edges(
            model,
            &plan.constraints,
            (&plan.dynamic_edges, &plan.incidence),
            (&mut state.x, &mut state.y),
            (&mut self.correction_x, &mut self.correction_y),
        );
        contact::self_colliding(model, &plan.contact, boxes, &contacts)
    }
}

/// Copies the positions of the points in `points` (all lanes) from `from` to `to`.
#[inline(always)]
pub(super) fn copy_points<const L: usize>(
    points: &[Range<usize>],
    (from_x, from_y): (&[Lanes<L>], &[Lanes<L>]),
    (to_x, to_y): (&mut [Lanes<L>], &mut [Lanes<L>]),
) {
    for range in points {
        to_x[range.clone()].copy_from_slice(&from_x[range.clone()]);
        to_y[range.clone()].copy_from_slice(&from_y[range.clone()]);
    }
}

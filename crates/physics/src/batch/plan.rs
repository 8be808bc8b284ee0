//! What a world implies for stepping, worked out once per world and shared by every batch
//! over it.

use std::ops::Range;

use super::super::contact::ContactPlan;
use super::super::{actuator_table, constraints, springs, Actuator};
use crate::world::Model;

/// What the model implies for stepping, worked out once per world.
#[derive(Debug)]
pub(super) struct StepPlan {
    pub(super) dynamic_points: Vec<Range<usize>>,
    pub(super) dynamic_edges: Vec<Range<usize>>,
    pub(super) incidence: springs::Incidence,
    pub(super) constraints: constraints::ConstraintPlan,
    /// Movable points that are not fixed, as ranges.
    pub(super) unfixed_points: Vec<Range<usize>>,
    pub(super) contact: ContactPlan,
    pub(super) robot: Option<usize>,
    pub(super) actuators: Vec<Actuator>,
    /// Each actuated edge once, with the number of actuators that share it (1 or 2).
    pub(super) actuated_edges: Vec<(usize, f64)>,
}

impl StepPlan {
    pub(super) fn new(model: &Model, lanes: usize) -> Self {
        let robot = model.object_index(crate::world::ROBOT_NAME);
        let actuators = robot.map(|r| actuator_table(model, r)).unwrap_or_default();
        let (dynamic_points, dynamic_edges) = model.dynamic_ranges();
        let mut actuated_edges: Vec<(usize, f64)> = Vec::new();
        for &e in actuators.iter().flat_map(|a| &a.edges) {
            match actuated_edges.iter_mut().find(|(edge, _)| *edge == e) {
                Some((_, sharing)) => *sharing += 1.0,
                None => actuated_edges.push((e, 1.0)),
            }
        }
        let mut unfixed_points: Vec<Range<usize>> = Vec::new();
        for p in dynamic_points.iter().cloned().flatten() {
            if model.fixed[p] {
                continue;
            }
            match unfixed_points.last_mut() {
                Some(last) if last.end == p => last.end = p + 1,
                _ => unfixed_points.push(p..p + 1),
            }
        }
        StepPlan {
            incidence: springs::Incidence::new(model, &dynamic_points, &dynamic_edges, lanes),
            unfixed_points,
            dynamic_points,
            dynamic_edges,
            constraints: constraints::ConstraintPlan::new(model),
            contact: ContactPlan::new(model),
            robot,
            actuators,
            actuated_edges,
        }
    }
}

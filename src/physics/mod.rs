//! EvoGym's mass-spring physics, reproduced to the bit (spec `physics.md`).
//!
//! [`Simulation::step`] reads like the spec's §5 list: `collide`, `update_rest_lengths`,
//! `rk4`, `constrain_edges`, `update_true_velocity`, then the self-collision test, thirty
//! times. State is structure-of-arrays, allocated once; a step allocates nothing.

pub mod constraints;
pub mod contact;
pub mod integrate;
pub mod springs;

use std::sync::Arc;

use crate::world::bbtree::BoundingBox;
pub use crate::world::build::POINT_MASS;
use crate::world::build::{corner, side, VOXEL_SIZE};
use crate::world::{Model, Scene, VoxelType};
use integrate::{Frozen, Phase, Rk4Scratch, DT};

/// Substeps per [`Simulation::step`].
pub const SUBSTEPS_PER_STEP: usize = 30;

/// Errors of the simulation API.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PhysicsError {
    /// The action vector does not have one value per actuator.
    #[error("the action has {found} values but the robot has {expected} actuators")]
    ActionLength {
        /// Number of actuators.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// The world has no object with actuators to drive.
    #[error("the world has no robot named {0:?}")]
    NoRobot(String),
}

/// One actuator of the robot, in action order.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// Local flat grid index of its voxel, row 0 at the top (EvoGym's actuator index).
    pub grid_index: usize,
    /// Horizontal or vertical.
    pub kind: VoxelType,
    /// Corner points as indices into the robot's own points: TL, TR, BL, BR.
    pub corners: [usize; 4],
    /// The two edges (global indices) whose goal length the action sets.
    pub edges: [usize; 2],
}

/// What happened in one [`Simulation::step`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepOutcome {
    /// EvoGym's self-collision abort fired: the step stopped early, the clock did not
    /// advance and the positions EvoGym reports stay those of the previous step (§8).
    pub self_collision: bool,
}

/// A running world: the static [`Model`] plus all state that changes.
#[derive(Debug, Clone)]
pub struct Simulation {
    model: Arc<Model>,
    dynamic_points: Vec<std::ops::Range<usize>>,
    dynamic_edges: Vec<std::ops::Range<usize>>,
    robot: Option<usize>,
    actuators: Vec<Actuator>,
    /// Each actuated edge once, with the number of actuators that share it (1 or 2).
    actuated_edges: Vec<(usize, f64)>,
    state: Phase,
    last_x: Vec<f64>,
    last_y: Vec<f64>,
    true_vx: Vec<f64>,
    true_vy: Vec<f64>,
    rest: Vec<f64>,
    goal: Vec<f64>,
    contact_x: Vec<f64>,
    contact_y: Vec<f64>,
    correction_x: Vec<f64>,
    correction_y: Vec<f64>,
    boxes: Vec<Vec<BoundingBox>>,
    scratch: Rk4Scratch,
    time: u64,
    snapshot_x: Vec<f64>,
    snapshot_y: Vec<f64>,
}

impl Simulation {
    /// Builds a world from a validated scene.
    pub fn from_scene(scene: &Scene) -> Self {
        Self::new(Arc::new(Model::build(scene)))
    }

    /// A simulation at time 0 over a built model (share the `Arc` across many episodes).
    pub fn new(model: Arc<Model>) -> Self {
        let n = model.point_count();
        let m = model.edge_count();
        let robot = model.object_index(crate::world::ROBOT_NAME);
        let actuators = robot.map(|r| actuator_table(&model, r)).unwrap_or_default();
        let state = Phase {
            x: model.initial_x.clone(),
            y: model.initial_y.clone(),
            vx: vec![0.0; n],
            vy: vec![0.0; n],
        };
        let mut boxes: Vec<Vec<BoundingBox>> = model
            .objects
            .iter()
            .map(|o| vec![BoundingBox::of_points(&[0; 4], &state.x, &state.y); o.tree.nodes.len()])
            .collect();
        contact::recompute_boxes(&model, &state.x, &state.y, &mut boxes, true);
        let (dynamic_points, dynamic_edges) = model.dynamic_ranges();
        let mut actuated_edges: Vec<(usize, f64)> = Vec::new();
        for &e in actuators.iter().flat_map(|a| &a.edges) {
            match actuated_edges.iter_mut().find(|(edge, _)| *edge == e) {
                Some((_, sharing)) => *sharing += 1.0,
                None => actuated_edges.push((e, 1.0)),
            }
        }
        Simulation {
            dynamic_points,
            dynamic_edges,
            robot,
            actuators,
            actuated_edges,
            last_x: state.x.clone(),
            last_y: state.y.clone(),
            true_vx: vec![0.0; n],
            true_vy: vec![0.0; n],
            rest: model.init_length.clone(),
            goal: model.init_length.clone(),
            contact_x: vec![0.0; n],
            contact_y: vec![0.0; n],
            correction_x: vec![0.0; m],
            correction_y: vec![0.0; m],
            boxes,
            scratch: Rk4Scratch::new(n, m),
            time: 0,
            snapshot_x: state.x.clone(),
            snapshot_y: state.y.clone(),
            state,
            model,
        }
    }

    /// The static world description.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The shared model, to build further simulations of the same world cheaply.
    pub fn shared_model(&self) -> Arc<Model> {
        Arc::clone(&self.model)
    }

    /// Completed steps (EvoGym's `get_time()`).
    pub fn time(&self) -> u64 {
        self.time
    }

    /// Index of the robot object in load order, if the world has one.
    pub fn robot_index(&self) -> Option<usize> {
        self.robot
    }

    /// The robot's actuators in action order (empty without a robot).
    pub fn actuators(&self) -> &[Actuator] {
        &self.actuators
    }

    /// Number of points of the robot (0 without a robot).
    pub fn robot_point_count(&self) -> usize {
        self.robot
            .map(|r| self.model.objects[r].points.len())
            .unwrap_or(0)
    }

    /// `set_action("robot", action)`: sets the goal length of every actuated edge to the
    /// mean of its actuators' values times its initial length (§4.1). No clipping.
    pub fn set_action(&mut self, action: &[f64]) -> Result<(), PhysicsError> {
        if action.len() != self.actuators.len() {
            return Err(PhysicsError::ActionLength {
                expected: self.actuators.len(),
                found: action.len(),
            });
        }
        if self.robot.is_none() {
            return Err(PhysicsError::NoRobot(crate::world::ROBOT_NAME.into()));
        }
        for &(e, _) in &self.actuated_edges {
            self.goal[e] = 0.0;
        }
        for (actuator, &value) in self.actuators.iter().zip(action) {
            for &e in &actuator.edges {
                self.goal[e] += value;
            }
        }
        for &(e, sharing) in &self.actuated_edges {
            self.goal[e] *= self.model.init_length[e] / sharing;
        }
        Ok(())
    }

    /// `sim.step()`: thirty substeps, then the clock advances and the reported positions
    /// update — unless the self-collision test fires, which ends the step at once (§8).
    pub fn step(&mut self) -> StepOutcome {
        for _ in 0..SUBSTEPS_PER_STEP {
            if self.substep() {
                return StepOutcome {
                    self_collision: true,
                };
            }
        }
        self.time += 1;
        self.snapshot_x.copy_from_slice(&self.state.x);
        self.snapshot_y.copy_from_slice(&self.state.y);
        StepOutcome {
            self_collision: false,
        }
    }

    /// One substep (§5); returns the self-collision test's verdict.
    pub fn substep(&mut self) -> bool {
        let model = &*self.model;
        contact::recompute_boxes(model, &self.state.x, &self.state.y, &mut self.boxes, false);
        let input = contact::ContactInput {
            model,
            x: &self.state.x,
            y: &self.state.y,
            vx: &self.true_vx,
            vy: &self.true_vy,
        };
        contact::collide(
            &input,
            &self.boxes,
            &mut self.contact_x,
            &mut self.contact_y,
        );
        springs::update_rest_lengths(
            model,
            &self.dynamic_edges,
            &self.state.x,
            &self.state.y,
            &self.goal,
            &mut self.rest,
        );
        let frozen = Frozen {
            model,
            points: &self.dynamic_points,
            edges: &self.dynamic_edges,
            rest: &self.rest,
            cx: &self.contact_x,
            cy: &self.contact_y,
        };
        integrate::rk4(&frozen, &mut self.state, &model.fixed, &mut self.scratch);
        constraints::constrain_edges(
            model,
            &self.dynamic_edges,
            &mut self.state.x,
            &mut self.state.y,
            &mut self.correction_x,
            &mut self.correction_y,
        );
        self.update_true_velocity();
        self.any_robot_self_colliding()
    }

    /// `update_true_vel`: finite-difference velocity including the constraint corrections.
    fn update_true_velocity(&mut self) {
        for i in self.dynamic_points.iter().cloned().flatten() {
            self.true_vx[i] = (self.state.x[i] - self.last_x[i]) / DT;
            self.true_vy[i] = (self.state.y[i] - self.last_y[i]) / DT;
        }
        self.last_x.copy_from_slice(&self.state.x);
        self.last_y.copy_from_slice(&self.state.y);
    }

    /// §7: a robot whose non-adjacent overlapping voxel pairs outnumber its surface voxels.
    fn any_robot_self_colliding(&self) -> bool {
        self.model
            .objects
            .iter()
            .zip(&self.boxes)
            .filter(|(object, _)| object.is_robot)
            .any(|(object, boxes)| {
                contact::count_self_collisions(object, boxes) > object.surface_voxels.len()
            })
    }

    /// Positions of object `object` as EvoGym's `object_pos_at_time(get_time())` reports
    /// them: voxel units, from the last completed step.
    pub fn object_positions(&self, object: usize, xs: &mut [f64], ys: &mut [f64]) {
        let range = self.model.objects[object].points.clone();
        for ((p, x), y) in range.zip(xs.iter_mut()).zip(ys.iter_mut()) {
            *x = self.snapshot_x[p] / VOXEL_SIZE;
            *y = self.snapshot_y[p] / VOXEL_SIZE;
        }
    }

    /// The robot's positions as [`Self::object_positions`] reports them.
    pub fn robot_positions(&self, xs: &mut [f64], ys: &mut [f64]) {
        if let Some(r) = self.robot {
            self.object_positions(r, xs, ys);
        }
    }

    /// Current internal state (internal units), which differs from the reported positions
    /// only after a self-collision abort.
    pub fn current_positions(&self) -> (&[f64], &[f64]) {
        (&self.state.x, &self.state.y)
    }

    /// Current RK4 velocities (internal units per second).
    pub fn current_velocities(&self) -> (&[f64], &[f64]) {
        (&self.state.vx, &self.state.vy)
    }

    /// Goal length of every edge (internal units): the last action for actuated edges,
    /// the initial length for the others.
    pub fn goal_lengths(&self) -> &[f64] {
        &self.goal
    }

    /// Bounding boxes of every object's tree nodes from the last substep's contact pass.
    pub fn tree_boxes(&self) -> &[Vec<BoundingBox>] {
        &self.boxes
    }

    /// Current rest length of every edge.
    pub fn rest_lengths(&self) -> &[f64] {
        &self.rest
    }
}

/// The robot's actuators in its voxel order, with robot-local corner indices.
fn actuator_table(model: &Model, robot: usize) -> Vec<Actuator> {
    let object = &model.objects[robot];
    let first = object.points.start;
    object
        .actuators
        .iter()
        .map(|&v| {
            let voxel = &object.voxels[v];
            let p = |slot: usize| voxel.points[slot] - first;
            let edges = match voxel.kind {
                VoxelType::HorizontalActuator => {
                    [voxel.edges[side::TOP], voxel.edges[side::BOTTOM]]
                }
                _ => [voxel.edges[side::LEFT], voxel.edges[side::RIGHT]],
            };
            Actuator {
                grid_index: voxel.grid_index,
                kind: voxel.kind,
                corners: [p(corner::TL), p(corner::TR), p(corner::BL), p(corner::BR)],
                edges,
            }
        })
        .collect()
}

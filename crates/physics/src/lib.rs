//! EvoGym's voxel world and mass-spring physics, reproduced to the bit (`docs/physics.md`),
//! and nothing above it: no controllers, episodes or files of runs.
//!
//! - [`world`]: EvoGym's world and robot JSON, and the [`world::Model`] built from them
//!   (points, springs, surfaces, bounding-box trees), which the physics steps.
//! - [`constants`]: EvoGym's physical constants.
//! - The substep reads like the list of docs/physics.md §5: `collide` ([`contact`]), `rk4`
//!   ([`integrate`], whose first pass over the [`springs`] also moves the rest lengths,
//!   `update_actuators`, as it measures the same lengths), `constrain_edges`
//!   ([`constraints`]), then the self-collision test; `update_true_vel` is folded into the
//!   next substep's contacts, which take the velocity where they need it. A step is thirty
//!   of them.
//! - [`Batch`] steps `L` copies of a world in lockstep so that SIMD can work across them;
//!   [`Lockstep`] is a batch whose width is chosen at run time, and where every caller
//!   that steps many copies gets its widths ([`Lockstep::plan`]); [`Simulation`] is one
//!   world (a batch of one). State is structure-of-arrays, allocated
//!   once; a step allocates nothing.
//! - [`trace`]: a robot driven by a table of actions, its trajectory written in the layout
//!   of EvoGym's reference files (`spikewalk trace`).
//! - [`numeric`]: numpy's sums and means, to the bit.
//! - [`limits`]: what the physics refuses before any work.

// Lane loops (`for l in 0..L`) index several arrays by the same lane: that is their point.
#![allow(clippy::needless_range_loop)]

pub mod aligned;
pub mod batch;
pub mod constants;
pub mod constraints;
pub mod contact;
pub mod integrate;
pub mod limits;
pub mod numeric;
pub mod orientation;
pub mod springs;
pub mod step_ranges;
pub mod trace;
pub mod world;

use std::sync::Arc;

use crate::world::build::{corner, side};
use crate::world::{Model, Scene, VoxelType};
pub use batch::{Batch, Lockstep, Simd};

/// One value per lane of a [`Batch`].
pub type Lanes<const L: usize> = [f64; L];

/// `[f(0), f(1), …]` for one value per lane, as a plain loop that inlines and vectorizes
/// (`std::array::from_fn` is not always inlined into the SIMD variants).
#[inline(always)]
pub(crate) fn lanes<T: Copy + Default, const L: usize>(f: impl Fn(usize) -> T) -> [T; L] {
    let mut out = [T::default(); L];
    for (l, value) in out.iter_mut().enumerate() {
        *value = f(l);
    }
    out
}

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
    /// A restored state does not have one value per point.
    #[error("the state has {found} values per coordinate but the world has {expected} points")]
    StateLength {
        /// Points of the world.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// A restored state moves a fixed point, which no step can do.
    #[error("the state moves point {0}, which is fixed")]
    FixedPointMoved(usize),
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
    /// advance and the positions EvoGym reports stay those of the previous step
    /// (docs/physics.md §8).
    pub self_collision: bool,
}

/// A running world: the static [`Model`] plus all state that changes.
#[derive(Debug, Clone)]
pub struct Simulation {
    batch: Batch<1>,
}

impl Simulation {
    /// Builds a world from a validated scene.
    pub fn from_scene(scene: &Scene) -> Self {
        Self::new(Arc::new(Model::build(scene)))
    }

    /// A simulation at time 0 over a built model (share the `Arc` across many episodes).
    pub fn new(model: Arc<Model>) -> Self {
        Simulation {
            batch: Batch::new(model),
        }
    }

    /// Uses `simd` for the substeps (it must be available: see [`Simd::is_available`]).
    pub fn set_simd(&mut self, simd: Simd) {
        self.batch.set_simd(simd);
    }

    /// The static world description.
    pub fn model(&self) -> &Model {
        self.batch.model()
    }

    /// The shared model, to build further simulations of the same world cheaply.
    pub fn shared_model(&self) -> Arc<Model> {
        self.batch.shared_model()
    }

    /// Completed steps (EvoGym's `get_time()`).
    pub fn time(&self) -> u64 {
        self.batch.time(0)
    }

    /// Index of the robot object in load order, if the world has one.
    pub fn robot_index(&self) -> Option<usize> {
        self.batch.robot_index()
    }

    /// The robot's actuators in action order (empty without a robot).
    pub fn actuators(&self) -> &[Actuator] {
        self.batch.actuators()
    }

    /// Number of points of the robot (0 without a robot).
    pub fn robot_point_count(&self) -> usize {
        self.batch.robot_point_count()
    }

    /// `set_action("robot", action)`: sets the goal length of every actuated edge to the
    /// mean of its actuators' values times its initial length (docs/physics.md §4.1). No
    /// clipping.
    pub fn set_action(&mut self, action: &[f64]) -> Result<(), PhysicsError> {
        check_action(self.robot_index(), self.actuators().len(), action)?;
        self.batch.set_lane_action(0, action);
        Ok(())
    }

    /// `sim.step()`: thirty substeps, then the clock advances and the reported positions
    /// update — unless the self-collision test fires, which ends the step at once
    /// (docs/physics.md §8).
    pub fn step(&mut self) -> StepOutcome {
        let [self_collision] = self.batch.step();
        StepOutcome { self_collision }
    }

    /// One substep (docs/physics.md §5); returns the self-collision test's verdict.
    pub fn substep(&mut self) -> bool {
        let [colliding] = self.batch.substep();
        colliding
    }

    /// Positions of object `object` as EvoGym's `object_pos_at_time(get_time())` reports
    /// them: voxel units, from the last completed step.
    pub fn object_positions(&self, object: usize, xs: &mut [f64], ys: &mut [f64]) {
        self.batch.object_positions(0, object, xs, ys);
    }

    /// The robot's positions as [`Self::object_positions`] reports them.
    pub fn robot_positions(&self, xs: &mut [f64], ys: &mut [f64]) {
        self.batch.robot_positions(0, xs, ys);
    }

    /// Current internal state (internal units), which differs from the reported positions
    /// only after a self-collision abort.
    pub fn current_positions(&self) -> (&[f64], &[f64]) {
        let (x, y) = self.batch.positions();
        (x.as_flattened(), y.as_flattened())
    }

    /// Current RK4 velocities (internal units per second).
    pub fn current_velocities(&self) -> (&[f64], &[f64]) {
        let (x, y) = self.batch.velocities();
        (x.as_flattened(), y.as_flattened())
    }

    /// Goal length of every edge (internal units): the last action for actuated edges,
    /// the initial length for the others.
    pub fn goal_lengths(&self) -> &[f64] {
        self.batch.goals().as_flattened()
    }

    /// Bounding boxes of every object's tree nodes from the last substep's contact pass.
    pub fn tree_boxes(&self) -> Vec<Vec<crate::world::bbtree::BoundingBox>> {
        self.batch.lane_tree_boxes(0)
    }

    /// EvoGym's `revert(t)` from a snapshot the caller kept: sets the clock to `time` and
    /// every point's position and velocity (internal units, load order, as
    /// [`Self::current_positions`] and [`Self::current_velocities`] give them after a
    /// completed step), which become the reported positions. Goals are kept
    /// ([`Batch::restore_lane`]). Fixed points must be where the model put them, as in any
    /// state a step produced.
    pub fn restore(
        &mut self,
        time: u64,
        positions: (&[f64], &[f64]),
        velocities: (&[f64], &[f64]),
    ) -> Result<(), PhysicsError> {
        let expected = self.model().point_count();
        for found in [positions.0, positions.1, velocities.0, velocities.1].map(<[f64]>::len) {
            if found != expected {
                return Err(PhysicsError::StateLength { expected, found });
            }
        }
        // Fixed points never move: the contact plan judged the tests between them once.
        let model = self.model();
        let moved = (0..expected).find(|&p| {
            model.fixed[p]
                && (positions.0[p].to_bits() != model.initial_x[p].to_bits()
                    || positions.1[p].to_bits() != model.initial_y[p].to_bits())
        });
        if let Some(p) = moved {
            return Err(PhysicsError::FixedPointMoved(p));
        }
        self.batch.restore_lane(0, time, positions, velocities);
        Ok(())
    }

    /// Current rest length of every edge.
    pub fn rest_lengths(&self) -> &[f64] {
        self.batch.rests().as_flattened()
    }
}

/// The checks `set_action` makes before it changes anything.
fn check_action(
    robot: Option<usize>,
    actuators: usize,
    action: &[f64],
) -> Result<(), PhysicsError> {
    if action.len() != actuators {
        return Err(PhysicsError::ActionLength {
            expected: actuators,
            found: action.len(),
        });
    }
    if robot.is_none() {
        return Err(PhysicsError::NoRobot(crate::world::ROBOT_NAME.into()));
    }
    Ok(())
}

/// The actuators of object `robot` of `model` in its voxel order (the action order), with
/// robot-local corner indices.
pub fn actuator_table(model: &Model, robot: usize) -> Vec<Actuator> {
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

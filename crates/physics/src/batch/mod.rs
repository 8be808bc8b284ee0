//! `L` copies of one world stepped in lockstep ("lanes"): the same model, each lane with
//! its own actions and state. Every lane sees exactly the arithmetic a lone world would, in
//! the same order, so its trajectory is bit-identical to [`super::Simulation`]'s; running
//! lanes together lets the compiler use SIMD across them.
//!
//! The parts: `plan` (what the world implies for stepping, once), `substep` (the stages of
//! one substep, in order), `simd` (the instruction sets it is compiled for) and `abort`
//! (lanes whose step the self-collision test ends early).

mod abort;
mod lockstep;
mod plan;
mod simd;
mod substep;

use std::sync::Arc;

pub use lockstep::Lockstep;
pub use simd::Simd;

use super::aligned::LaneVec;
use super::constants::{SUBSTEPS_PER_STEP, VOXEL_SIZE};
use super::contact::{self, ContactForces, ContactScratch, LaneBox};
use super::integrate::{Phase, Rk4Scratch};
use super::{Actuator, Lanes};
use crate::world::Model;
use plan::StepPlan;
use substep::copy_points;

/// All state of `L` lanes that a substep changes or a caller reads.
#[derive(Debug, Clone)]
pub struct Batch<const L: usize> {
    model: Arc<Model>,
    plan: Arc<StepPlan>,
    simd: Simd,
    state: Phase<L>,
    /// Positions at the start of the previous substep. EvoGym's `update_true_vel` computes
    /// every point's `(x − x_before) / dt` at the end of each substep, read only by the
    /// next substep's contacts; they compute it from these positions themselves, for the
    /// few points they touch (same bits, without a division per point and substep).
    last_x: LaneVec<L>,
    last_y: LaneVec<L>,
    rest: LaneVec<L>,
    goal: LaneVec<L>,
    stiffness: LaneVec<L>,
    /// The tree nodes' boxes of every object, from the last substep's positions.
    boxes: Vec<Vec<LaneBox<L>>>,
    /// The last substep's contact forces.
    contact_forces: ContactForces<L>,
    contact_scratch: ContactScratch,
    rk4_scratch: Rk4Scratch<L>,
    /// The edge-length constraints' corrections (their own scratch).
    correction_x: LaneVec<L>,
    correction_y: LaneVec<L>,
    time: [u64; L],
    /// Positions and velocities of the last completed step: what EvoGym reports
    /// (`object_pos_at_time(get_time())`, `object_vel_at_time(get_time())`), which a
    /// self-collision abort leaves unchanged (docs/physics.md §8).
    snapshot_x: LaneVec<L>,
    snapshot_y: LaneVec<L>,
    snapshot_vx: LaneVec<L>,
    snapshot_vy: LaneVec<L>,
    /// State of lanes whose step a self-collision cut short, held until the others finish
    /// (buffers kept between steps, so holding allocates nothing).
    held: Vec<Vec<f64>>,
}

impl<const L: usize> Batch<L> {
    /// `L` worlds at time 0 over a built model, with the widest SIMD this processor has.
    pub fn new(model: Arc<Model>) -> Self {
        let plan = Arc::new(StepPlan::new(&model, L));
        let n = model.point_count();
        let m = model.edge_count();
        let lanes = LaneVec::<L>::splat;
        let state = Phase {
            x: lanes(&model.initial_x),
            y: lanes(&model.initial_y),
            vx: LaneVec::zeros(n),
            vy: LaneVec::zeros(n),
        };
        let boxes = contact::initial_boxes(&model, &state.x, &state.y);
        Batch {
            simd: Simd::detect(),
            last_x: state.x.clone(),
            last_y: state.y.clone(),
            rest: lanes(&model.init_length),
            goal: lanes(&model.init_length),
            stiffness: lanes(&model.stiffness),
            boxes,
            contact_forces: ContactForces::new(n),
            contact_scratch: ContactScratch::new(L),
            rk4_scratch: Rk4Scratch::new(n, m),
            correction_x: LaneVec::zeros(m),
            correction_y: LaneVec::zeros(m),
            time: [0; L],
            snapshot_x: state.x.clone(),
            snapshot_y: state.y.clone(),
            snapshot_vx: LaneVec::zeros(n),
            snapshot_vy: LaneVec::zeros(n),
            held: vec![Vec::with_capacity(6 * n + m); L],
            state,
            plan,
            model,
        }
    }

    /// Uses `simd` for the substeps (it must be available: see [`Simd::is_available`]).
    pub fn set_simd(&mut self, simd: Simd) {
        assert!(simd.is_available(), "{simd:?} is not available here");
        self.simd = simd;
    }

    /// The instruction set the substeps run with.
    pub fn simd(&self) -> Simd {
        self.simd
    }

    /// The static world description.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The shared model.
    pub fn shared_model(&self) -> Arc<Model> {
        Arc::clone(&self.model)
    }

    /// Lanes stepped together (`L`).
    pub fn width(&self) -> usize {
        L
    }

    /// Completed steps of lane `lane`.
    pub fn time(&self, lane: usize) -> u64 {
        self.time[lane]
    }

    /// The robot's actuators in action order (empty without a robot).
    pub fn actuators(&self) -> &[Actuator] {
        &self.plan.actuators
    }

    /// Index of the robot object in load order, if the world has one.
    pub fn robot_index(&self) -> Option<usize> {
        self.plan.robot
    }

    /// Number of points of the robot (0 without a robot).
    pub fn robot_point_count(&self) -> usize {
        self.plan
            .robot
            .map_or(0, |r| self.model().objects[r].points.len())
    }

    /// Sets lane `lane`'s goal lengths from `action` (one value per actuator, checked by
    /// the caller): each actuated edge gets the mean of its actuators' values times its
    /// initial length (docs/physics.md §4.1). No clipping.
    pub fn set_lane_action(&mut self, lane: usize, action: &[f64]) {
        for &(e, _) in &self.plan.actuated_edges {
            self.goal[e][lane] = 0.0;
        }
        for (actuator, &value) in self.plan.actuators.iter().zip(action) {
            for &e in &actuator.edges {
                self.goal[e][lane] += value;
            }
        }
        for &(e, sharing) in &self.plan.actuated_edges {
            self.goal[e][lane] *= self.model.init_length[e] / sharing;
        }
    }

    /// `sim.step()` in every lane: thirty substeps, then each lane's clock advances and its
    /// reported positions update — except in lanes where the self-collision test fired,
    /// whose step ends at that substep (docs/physics.md §8). Returns which lanes that
    /// happened in.
    pub fn step(&mut self) -> [bool; L] {
        let mut aborted = [false; L];
        for _ in 0..SUBSTEPS_PER_STEP {
            let colliding = self.substep();
            for lane in 0..L {
                if colliding[lane] && !aborted[lane] {
                    aborted[lane] = true;
                    self.hold(lane);
                }
            }
            if aborted.iter().all(|&a| a) {
                break;
            }
        }
        // Only movable points change; the others keep the positions the snapshot has.
        let plan = Arc::clone(&self.plan);
        let moving = &plan.dynamic_points;
        if !aborted.contains(&true) {
            self.time.iter_mut().for_each(|t| *t += 1);
            copy_points(
                moving,
                (&self.state.x, &self.state.y),
                (&mut self.snapshot_x, &mut self.snapshot_y),
            );
            copy_points(
                moving,
                (&self.state.vx, &self.state.vy),
                (&mut self.snapshot_vx, &mut self.snapshot_vy),
            );
            return aborted;
        }
        for lane in 0..L {
            if aborted[lane] {
                self.release(lane);
            } else {
                self.time[lane] += 1;
                for p in moving.iter().cloned().flatten() {
                    self.snapshot_x[p][lane] = self.state.x[p][lane];
                    self.snapshot_y[p][lane] = self.state.y[p][lane];
                    self.snapshot_vx[p][lane] = self.state.vx[p][lane];
                    self.snapshot_vy[p][lane] = self.state.vy[p][lane];
                }
            }
        }
        aborted
    }

    /// Lane `lane`'s positions of object `object` as EvoGym's
    /// `object_pos_at_time(get_time())` reports them: voxel units, last completed step.
    pub fn object_positions(&self, lane: usize, object: usize, xs: &mut [f64], ys: &mut [f64]) {
        let range = self.model.objects[object].points.clone();
        for ((p, x), y) in range.zip(xs.iter_mut()).zip(ys.iter_mut()) {
            *x = self.snapshot_x[p][lane] / VOXEL_SIZE;
            *y = self.snapshot_y[p][lane] / VOXEL_SIZE;
        }
    }

    /// Lane `lane`'s positions of object `object` in internal units, last completed step:
    /// what EvoGym's own C++ reads (`object_orientation_at_time`), without the division
    /// into voxel units.
    pub fn object_internal_positions(
        &self,
        lane: usize,
        object: usize,
        xs: &mut [f64],
        ys: &mut [f64],
    ) {
        let range = self.model.objects[object].points.clone();
        for ((p, x), y) in range.zip(xs.iter_mut()).zip(ys.iter_mut()) {
            *x = self.snapshot_x[p][lane];
            *y = self.snapshot_y[p][lane];
        }
    }

    /// Lane `lane`'s velocities of object `object` as EvoGym's
    /// `object_vel_at_time(get_time())` reports them: voxel units per second, last
    /// completed step.
    pub fn object_velocities(&self, lane: usize, object: usize, vxs: &mut [f64], vys: &mut [f64]) {
        let range = self.model.objects[object].points.clone();
        for ((p, vx), vy) in range.zip(vxs.iter_mut()).zip(vys.iter_mut()) {
            *vx = self.snapshot_vx[p][lane] / VOXEL_SIZE;
            *vy = self.snapshot_vy[p][lane] / VOXEL_SIZE;
        }
    }

    /// Lane `lane`'s robot positions as [`Self::object_positions`] reports them.
    pub fn robot_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]) {
        if let Some(r) = self.plan.robot {
            self.object_positions(lane, r, xs, ys);
        }
    }

    /// Lane `lane`'s current state of every point (internal units, load order): positions
    /// into `x`, `y` and RK4 velocities into `vx`, `vy`. After a completed step it is the
    /// reported state; after a self-collision abort, where the step stopped.
    pub fn lane_state(
        &self,
        lane: usize,
        (x, y): (&mut [f64], &mut [f64]),
        (vx, vy): (&mut [f64], &mut [f64]),
    ) {
        for p in 0..self.model.point_count() {
            x[p] = self.state.x[p][lane];
            y[p] = self.state.y[p][lane];
            vx[p] = self.state.vx[p][lane];
            vy[p] = self.state.vy[p][lane];
        }
    }

    /// Current internal positions, all lanes.
    pub fn positions(&self) -> (&[Lanes<L>], &[Lanes<L>]) {
        (&self.state.x, &self.state.y)
    }

    /// Current RK4 velocities, all lanes.
    pub fn velocities(&self) -> (&[Lanes<L>], &[Lanes<L>]) {
        (&self.state.vx, &self.state.vy)
    }

    /// Goal length of every edge, all lanes.
    pub fn goals(&self) -> &[Lanes<L>] {
        &self.goal
    }

    /// Rest length of every edge, all lanes.
    pub fn rests(&self) -> &[Lanes<L>] {
        &self.rest
    }

    /// Puts lane `lane` back into a saved state, as EvoGym's `revert(t)` does from its
    /// snapshot of time `time`: positions `x`, `y` and velocities `vx`, `vy` of every point
    /// (internal units, load order), which become the reported positions and the contact
    /// pass's previous positions too. Goals stay what the last action made them; rest
    /// lengths, boxes and contact forces are recomputed from the positions every substep, so
    /// nothing else carries over (docs/physics.md §8). The caller checks the lengths, and
    /// that fixed points are where the model put them (the boxes of static objects and
    /// the contact plan's tests between frozen voxels are worked out once).
    pub fn restore_lane(
        &mut self,
        lane: usize,
        time: u64,
        (x, y): (&[f64], &[f64]),
        (vx, vy): (&[f64], &[f64]),
    ) {
        let n = self.model.point_count();
        debug_assert!(x.len() == n && y.len() == n && vx.len() == n && vy.len() == n);
        for p in 0..n {
            self.state.x[p][lane] = x[p];
            self.state.y[p][lane] = y[p];
            self.state.vx[p][lane] = vx[p];
            self.state.vy[p][lane] = vy[p];
            self.last_x[p][lane] = x[p];
            self.last_y[p][lane] = y[p];
            self.snapshot_x[p][lane] = x[p];
            self.snapshot_y[p][lane] = y[p];
            self.snapshot_vx[p][lane] = vx[p];
            self.snapshot_vy[p][lane] = vy[p];
        }
        self.time[lane] = time;
    }

    /// Lane `lane` back at time 0, as EvoGym's `reset`: the model's initial positions, at
    /// rest. Goals stay what the last action made them.
    pub fn reset_lane(&mut self, lane: usize) {
        let model = Arc::clone(&self.model);
        let zeros = vec![0.0; model.point_count()];
        self.restore_lane(
            lane,
            0,
            (&model.initial_x, &model.initial_y),
            (&zeros, &zeros),
        );
    }

    /// Lane `lane`'s tree-node boxes from the last substep's contact pass, per object.
    pub fn lane_tree_boxes(&self, lane: usize) -> Vec<Vec<crate::world::bbtree::BoundingBox>> {
        self.boxes
            .iter()
            .map(|nodes| nodes.iter().map(|b| b.lane(lane)).collect())
            .collect()
    }
}

//! `L` copies of one world stepped in lockstep ("lanes"): the same model, each lane with
//! its own actions and state. Every lane sees exactly the arithmetic a lone world would, in
//! the same order, so its trajectory is bit-identical to [`super::Simulation`]'s; running
//! lanes together lets the compiler use SIMD across them.

use std::ops::Range;
use std::sync::Arc;

use super::aligned::LaneVec;
use super::contact::{self, ContactPlan, ContactScratch, LaneBox};
use super::integrate::{self, Frozen, Phase, Rk4Scratch};
use super::{actuator_table, constraints, springs, Actuator, Lanes, SUBSTEPS_PER_STEP};
use crate::world::build::VOXEL_SIZE;
use crate::world::Model;

/// Which instruction set the substeps are compiled for. Every choice gives the same bits:
/// the arithmetic is IEEE double precision with no fused multiply-add in all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simd {
    /// Whatever the build targets (SSE2 on x86-64): runs everywhere.
    Portable,
    /// AVX2, chosen at run time when the processor has it.
    Avx2,
    /// AVX-512F, chosen at run time when the processor has it.
    Avx512,
}

impl Simd {
    /// The widest instruction set this processor offers.
    pub fn detect() -> Simd {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Simd::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Simd::Avx2;
            }
        }
        Simd::Portable
    }

    /// Whether this processor can run `self`.
    pub fn is_available(self) -> bool {
        match self {
            Simd::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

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
    contact_x: LaneVec<L>,
    contact_y: LaneVec<L>,
    correction_x: LaneVec<L>,
    correction_y: LaneVec<L>,
    boxes: Vec<Vec<LaneBox<L>>>,
    scratch: Rk4Scratch<L>,
    contact_scratch: ContactScratch,
    time: [u64; L],
    snapshot_x: LaneVec<L>,
    snapshot_y: LaneVec<L>,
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
            contact_x: LaneVec::zeros(n),
            contact_y: LaneVec::zeros(n),
            correction_x: LaneVec::zeros(m),
            correction_y: LaneVec::zeros(m),
            boxes,
            scratch: Rk4Scratch::new(n, m),
            contact_scratch: ContactScratch::new(L),
            time: [0; L],
            snapshot_x: state.x.clone(),
            snapshot_y: state.y.clone(),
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
                }
            }
        }
        aborted
    }

    /// The per-lane arrays a step changes, in a fixed order.
    fn lane_arrays(&mut self) -> [&mut LaneVec<L>; 7] {
        [
            &mut self.state.x,
            &mut self.state.y,
            &mut self.state.vx,
            &mut self.state.vy,
            &mut self.last_x,
            &mut self.last_y,
            &mut self.rest,
        ]
    }

    /// Copies lane `lane`'s state aside: the rest of this step must not change it.
    fn hold(&mut self, lane: usize) {
        let mut held = std::mem::take(&mut self.held[lane]);
        held.clear();
        for array in self.lane_arrays() {
            held.extend(array.iter().map(|v| v[lane]));
        }
        self.held[lane] = held;
    }

    /// Puts back what [`Self::hold`] kept.
    fn release(&mut self, lane: usize) {
        let held = std::mem::take(&mut self.held[lane]);
        let mut values = held.iter();
        for array in self.lane_arrays() {
            for v in array.iter_mut() {
                v[lane] = *values
                    .next()
                    .expect("held as many values as the arrays have");
            }
        }
        self.held[lane] = held;
    }

    /// One substep (docs/physics.md §5) in every lane; returns each lane's self-collision
    /// verdict.
    pub fn substep(&mut self) -> [bool; L] {
        match self.simd {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `set_simd` and `Simd::detect` only choose sets the processor has.
            Simd::Avx512 => unsafe { self.substep_avx512() },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            Simd::Avx2 => unsafe { self.substep_avx2() },
            _ => self.substep_portable(),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn substep_avx512(&mut self) -> [bool; L] {
        self.substep_inline()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn substep_avx2(&mut self) -> [bool; L] {
        self.substep_inline()
    }

    fn substep_portable(&mut self) -> [bool; L] {
        self.substep_inline()
    }

    /// The substep itself, inlined into each instruction-set variant.
    #[inline(always)]
    fn substep_inline(&mut self) -> [bool; L] {
        let model = &*self.model;
        let plan = &*self.plan;
        contact::recompute_boxes(model, &self.state.x, &self.state.y, &mut self.boxes, false);
        let input = contact::ContactInput {
            model,
            x: &self.state.x,
            y: &self.state.y,
            last_x: &self.last_x,
            last_y: &self.last_y,
        };
        contact::collide(
            &input,
            &plan.contact,
            &self.boxes,
            &mut self.contact_scratch,
            (&mut self.contact_x, &mut self.contact_y),
        );
        // The next substep's contacts take their velocities from these positions.
        copy_points(
            &plan.dynamic_points,
            (&self.state.x, &self.state.y),
            (&mut self.last_x, &mut self.last_y),
        );
        let frozen = Frozen {
            model,
            points: &plan.dynamic_points,
            incidence: &plan.incidence,
            goal: &self.goal,
            stiffness: &self.stiffness,
            unfixed: &plan.unfixed_points,
            cx: &self.contact_x,
            cy: &self.contact_y,
        };
        integrate::rk4(&frozen, &mut self.rest, &mut self.state, &mut self.scratch);
        constraints::constrain_edges(
            model,
            &plan.constraints,
            (&plan.dynamic_edges, &plan.incidence),
            (&mut self.state.x, &mut self.state.y),
            (&mut self.correction_x, &mut self.correction_y),
        );
        contact::self_colliding(model, &plan.contact, &self.boxes, &self.contact_scratch)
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

    /// Lane `lane`'s robot positions as [`Self::object_positions`] reports them.
    pub fn robot_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]) {
        if let Some(r) = self.plan.robot {
            self.object_positions(lane, r, xs, ys);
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

    /// Lane `lane`'s tree-node boxes from the last substep's contact pass, per object.
    pub fn lane_tree_boxes(&self, lane: usize) -> Vec<Vec<crate::world::bbtree::BoundingBox>> {
        self.boxes
            .iter()
            .map(|nodes| nodes.iter().map(|b| b.lane(lane)).collect())
            .collect()
    }
}

/// Copies the positions of the points in `points` (all lanes) from `from` to `to`.
#[inline(always)]
fn copy_points<const L: usize>(
    points: &[Range<usize>],
    (from_x, from_y): (&[Lanes<L>], &[Lanes<L>]),
    (to_x, to_y): (&mut [Lanes<L>], &mut [Lanes<L>]),
) {
    for range in points {
        to_x[range.clone()].copy_from_slice(&from_x[range.clone()]);
        to_y[range.clone()].copy_from_slice(&from_y[range.clone()]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Scene;

    fn ubot_batch() -> Batch<4> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let scene = Scene::load(
            &root.join("robots/platform.json"),
            &root.join("robots/ubot.json"),
            (3, 1),
        )
        .expect("the shipped Ubot world loads");
        Batch::new(Arc::new(Model::build(&scene)))
    }

    fn lane_state(batch: &mut Batch<4>, lane: usize) -> Vec<u64> {
        batch
            .lane_arrays()
            .iter()
            .flat_map(|array| array.iter().map(|v| v[lane].to_bits()))
            .collect()
    }

    /// The self-collision abort is rare in real runs (no reference run triggers it), so the
    /// mechanism that freezes an aborted lane for the rest of the step is checked directly:
    /// a held lane comes back exactly as it was, the others keep moving.
    #[test]
    fn a_held_lane_is_restored_exactly_while_the_others_move_on() {
        let mut batch = ubot_batch();
        for lane in 0..4 {
            batch.set_lane_action(lane, &[1.6 - 0.2 * lane as f64; 8]);
        }
        for _ in 0..40 {
            batch.substep();
        }
        let held = lane_state(&mut batch, 2);
        let other = lane_state(&mut batch, 1);
        batch.hold(2);
        for _ in 0..7 {
            batch.substep();
        }
        assert_ne!(
            lane_state(&mut batch, 2),
            held,
            "the held lane computed on meanwhile"
        );
        batch.release(2);
        assert_eq!(lane_state(&mut batch, 2), held, "and came back exactly");
        assert_ne!(lane_state(&mut batch, 1), other, "the other lanes moved on");
    }
}

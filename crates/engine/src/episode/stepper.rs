//! [`Stepper`]: the one way an episode advances. It keeps what a task needs of every lane
//! of some [`Bodies`] (the robot's points now, before the last step and at time 0,
//! velocities where the task reads them, and the points of the one other object a task may
//! watch, now and before the last step, and of the terrain that moves where a task sees
//! some) and steps them: set an action, take a step, and
//! hear per lane the reward, EvoGym's `terminated` and `truncated` (kept apart), the
//! self-collision flag and whether a position became non-finite. Observations are computed
//! on request. The stepper holds no borrow of the bodies between calls, so a caller may keep
//! the bodies elsewhere (the Python simulator keeps them in its `EvoSim`).

use std::sync::Arc;

use crate::control::clip_action;
use crate::task::{InternalPositions, LaneView, ObjectView, StepView, Task, TerrainView};

use super::{first_non_finite, Bodies, EpisodeError, Score};

/// What one step did in one lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneStep {
    /// The task's reward for the step.
    pub reward: f64,
    /// The step ended the episode: the task says so, or a position became non-finite and
    /// the task ends on that ([`Task::ends_on_non_finite`]).
    pub terminated: bool,
    /// The episode has reached its step limit.
    pub truncated: bool,
    /// EvoGym's self-collision test ended the step early: the robot did not move.
    pub self_collision: bool,
    /// The first robot point whose position is NaN or infinite, if any.
    pub non_finite: Option<usize>,
}

/// An episode in progress over the lanes of some [`Bodies`], for one [`Task`]. See the
/// [module](self) documentation.
#[derive(Debug)]
pub struct Stepper {
    task: Arc<dyn Task>,
    lanes: usize,
    points: usize,
    actuators: usize,
    max_steps: Option<usize>,
    /// Steps taken in each lane's episode.
    times: Vec<usize>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    xs_before: Vec<f64>,
    ys_before: Vec<f64>,
    initial_xs: Vec<f64>,
    initial_ys: Vec<f64>,
    vxs: Vec<f64>,
    vys: Vec<f64>,
    /// Internal-unit positions now and at time 0 (x, y), where the task reads orientations.
    internal: [Vec<f64>; 4],
    /// The watched object's index and point count, where the task watches one.
    object: Option<(usize, usize)>,
    /// The watched object's x, y, vx, vy now and x, y before the last step, lane by lane.
    object_points: [Vec<f64>; 6],
    /// The watched object's internal-unit positions now and at time 0, where the task reads
    /// orientations.
    object_internal: [Vec<f64>; 4],
    /// The moving terrain's objects with their point counts, where the task sees some.
    terrain: Vec<(usize, usize)>,
    /// Its points' x and y now, lane by lane.
    terrain_points: [Vec<f64>; 2],
    /// The clipped action in force in each lane.
    actions: Vec<f64>,
    collided: Vec<bool>,
    steps: Vec<LaneStep>,
    returns: Vec<f64>,
    /// What the task carries from step to step ([`Task::state_len`] values a lane).
    state: Vec<f64>,
}

impl Stepper {
    /// Starts an episode of `task` on `bodies` as they are now (time 0, for the step
    /// count), truncated after `max_steps` steps if given.
    pub fn new<B: Bodies + ?Sized>(
        bodies: &B,
        task: Arc<dyn Task>,
        max_steps: Option<usize>,
    ) -> Result<Self, EpisodeError> {
        let lanes = bodies.lanes();
        let points = bodies.point_count();
        if points == 0 {
            return Err(EpisodeError::NoPoints);
        }
        let actuators = bodies.actuator_count();
        let all = points * lanes;
        let velocities = if task.reads_velocities() { all } else { 0 };
        let internal = if task.reads_orientation() { all } else { 0 };
        let object = task
            .watched_object()
            .map(|index| (index, bodies.object_point_count(index)));
        let object_all = object.map_or(0, |(_, m)| m * lanes);
        let state = vec![0.0; task.state_len() * lanes];
        let terrain: Vec<(usize, usize)> = task
            .moving_terrain()
            .iter()
            .map(|&index| (index, bodies.object_point_count(index)))
            .collect();
        let terrain_all = terrain.iter().map(|&(_, m)| m).sum::<usize>() * lanes;
        let object_internal = if task.reads_orientation() {
            object_all
        } else {
            0
        };
        let mut stepper = Stepper {
            task,
            lanes,
            points,
            actuators,
            max_steps,
            times: vec![0; lanes],
            xs: vec![0.0; all],
            ys: vec![0.0; all],
            xs_before: vec![0.0; all],
            ys_before: vec![0.0; all],
            initial_xs: vec![0.0; all],
            initial_ys: vec![0.0; all],
            vxs: vec![0.0; velocities],
            vys: vec![0.0; velocities],
            internal: std::array::from_fn(|_| vec![0.0; internal]),
            object,
            object_points: std::array::from_fn(|_| vec![0.0; object_all]),
            object_internal: std::array::from_fn(|_| vec![0.0; object_internal]),
            terrain,
            terrain_points: std::array::from_fn(|_| vec![0.0; terrain_all]),
            actions: vec![0.0; actuators * lanes],
            collided: vec![false; lanes],
            steps: vec![
                LaneStep {
                    reward: 0.0,
                    terminated: false,
                    truncated: false,
                    self_collision: false,
                    non_finite: None,
                };
                lanes
            ],
            returns: vec![0.0; lanes],
            state,
        };
        stepper.restart(bodies);
        Ok(stepper)
    }

    /// Starts a new episode from the bodies as they are now (the caller has put them back
    /// at time 0 itself): reads every lane's state as its time 0.
    pub fn restart<B: Bodies + ?Sized>(&mut self, bodies: &B) {
        for lane in 0..self.lanes {
            self.restart_lane(bodies, lane);
        }
    }

    /// Starts a new episode in lane `lane` alone, from the bodies as they are now (the
    /// caller has put that lane back at time 0 itself); the other lanes go on. Each lane
    /// counts its own steps, so a vector of environments can reset the copies whose
    /// episodes ended while the others run on.
    pub fn restart_lane<B: Bodies + ?Sized>(&mut self, bodies: &B, lane: usize) {
        self.read_lane(bodies, lane);
        let range = self.range(lane);
        let objects = self.object_range(lane);
        let copy = |from: &[f64], to: &mut [f64], range: &std::ops::Range<usize>| {
            to[range.clone()].copy_from_slice(&from[range.clone()]);
        };
        copy(&self.xs, &mut self.initial_xs, &range);
        copy(&self.ys, &mut self.initial_ys, &range);
        copy(&self.xs, &mut self.xs_before, &range);
        copy(&self.ys, &mut self.ys_before, &range);
        if !self.internal[0].is_empty() {
            let [xs, ys, initial_xs, initial_ys] = &mut self.internal;
            copy(xs, initial_xs, &range);
            copy(ys, initial_ys, &range);
        }
        let [xs, ys, _, _, xs_before, ys_before] = &mut self.object_points;
        copy(xs, xs_before, &objects);
        copy(ys, ys_before, &objects);
        if !self.object_internal[0].is_empty() {
            let [xs, ys, initial_xs, initial_ys] = &mut self.object_internal;
            copy(xs, initial_xs, &objects);
            copy(ys, initial_ys, &objects);
        }
        self.times[lane] = 0;
        self.returns[lane] = 0.0;
        let mut state = std::mem::take(&mut self.state);
        let carried = self.task.state_len();
        self.task.start_state(
            &self.view(lane),
            &mut state[lane * carried..(lane + 1) * carried],
        );
        self.state = state;
        self.steps[lane] = LaneStep {
            reward: 0.0,
            terminated: false,
            truncated: false,
            self_collision: false,
            non_finite: first_non_finite(&self.xs[range.clone()], &self.ys[range]),
        };
    }

    fn range(&self, lane: usize) -> std::ops::Range<usize> {
        lane * self.points..(lane + 1) * self.points
    }

    /// Lane `lane`'s slots of the watched object's points (empty without one).
    fn object_range(&self, lane: usize) -> std::ops::Range<usize> {
        let m = self.object.map_or(0, |(_, m)| m);
        lane * m..(lane + 1) * m
    }

    /// Lane `lane`'s slots of the moving terrain's points (empty without any).
    fn terrain_range(&self, lane: usize) -> std::ops::Range<usize> {
        let m = self.terrain_points[0].len() / self.lanes;
        lane * m..(lane + 1) * m
    }

    fn read_lane<B: Bodies + ?Sized>(&mut self, bodies: &B, lane: usize) {
        let range = self.range(lane);
        bodies.read_positions(
            lane,
            &mut self.xs[range.clone()],
            &mut self.ys[range.clone()],
        );
        if !self.vxs.is_empty() {
            bodies.read_velocities(
                lane,
                &mut self.vxs[range.clone()],
                &mut self.vys[range.clone()],
            );
        }
        if !self.internal[0].is_empty() {
            let [xs, ys, ..] = &mut self.internal;
            bodies.read_internal_positions(lane, &mut xs[range.clone()], &mut ys[range]);
        }
        if let Some((object, _)) = self.object {
            let slots = self.object_range(lane);
            let [xs, ys, vxs, vys, ..] = &mut self.object_points;
            bodies.read_object(
                lane,
                object,
                [
                    &mut xs[slots.clone()],
                    &mut ys[slots.clone()],
                    &mut vxs[slots.clone()],
                    &mut vys[slots.clone()],
                ],
            );
            if !self.object_internal[0].is_empty() {
                let [xs, ys, ..] = &mut self.object_internal;
                bodies.read_object_internal(lane, object, &mut xs[slots.clone()], &mut ys[slots]);
            }
        }
        let mut at = self.terrain_range(lane).start;
        let [xs, ys] = &mut self.terrain_points;
        for &(object, m) in &self.terrain {
            bodies.read_object_positions(lane, object, &mut xs[at..at + m], &mut ys[at..at + m]);
            at += m;
        }
    }

    /// Every lane back at time 0 ([`Bodies::reset`]), a new episode.
    pub fn reset<B: Bodies + ?Sized>(&mut self, bodies: &mut B) {
        for lane in 0..self.lanes {
            bodies.reset(lane);
        }
        self.restart(bodies);
    }

    /// The task.
    pub fn task(&self) -> &Arc<dyn Task> {
        &self.task
    }

    /// Lanes stepped.
    pub fn lanes(&self) -> usize {
        self.lanes
    }

    /// Robot points per lane.
    pub fn point_count(&self) -> usize {
        self.points
    }

    /// Actuators (the action length).
    pub fn actuator_count(&self) -> usize {
        self.actuators
    }

    /// The step limit, if any: `truncated` from that step on.
    pub fn max_steps(&self) -> Option<usize> {
        self.max_steps
    }

    /// Steps taken since lane `lane`'s episode started.
    pub fn time(&self, lane: usize) -> usize {
        self.times[lane]
    }

    /// Sets lane `lane`'s action until the next call: each value clipped to the action
    /// range (docs/control.md §6), as the paper's loop and EvoGym's environments do.
    pub fn set_action<B: Bodies + ?Sized>(&mut self, bodies: &mut B, lane: usize, action: &[f64]) {
        let held = &mut self.actions[lane * self.actuators..(lane + 1) * self.actuators];
        for (slot, &value) in held.iter_mut().zip(action) {
            *slot = clip_action(value);
        }
        bodies.set_action(lane, held);
    }

    /// Lane `lane`'s action in force (clipped).
    pub fn action(&self, lane: usize) -> &[f64] {
        &self.actions[lane * self.actuators..(lane + 1) * self.actuators]
    }

    /// One physics step of every lane, then what it did in each ([`Stepper::finish_step`]).
    pub fn step<B: Bodies + ?Sized>(&mut self, bodies: &mut B) -> &[LaneStep] {
        let mut collided = std::mem::take(&mut self.collided);
        bodies.step(&mut collided);
        self.finish_step(bodies, &collided);
        self.collided = collided;
        &self.steps
    }

    /// Reads the lanes after a physics step the caller took itself (`self_collided` per
    /// lane, as [`Bodies::step`] reported it) and rewards it.
    pub fn finish_step<B: Bodies + ?Sized>(
        &mut self,
        bodies: &B,
        self_collided: &[bool],
    ) -> &[LaneStep] {
        std::mem::swap(&mut self.xs, &mut self.xs_before);
        std::mem::swap(&mut self.ys, &mut self.ys_before);
        let [xs, ys, _, _, xs_before, ys_before] = &mut self.object_points;
        std::mem::swap(xs, xs_before);
        std::mem::swap(ys, ys_before);
        for time in &mut self.times {
            *time += 1;
        }
        let mut state = std::mem::take(&mut self.state);
        let carried = self.task.state_len();
        for (lane, &self_collision) in self_collided.iter().enumerate().take(self.lanes) {
            self.read_lane(bodies, lane);
            let range = self.range(lane);
            let non_finite = first_non_finite(&self.xs[range.clone()], &self.ys[range.clone()]);
            let objects = self.object_range(lane);
            let view = StepView {
                after: self.view(lane),
                xs_before: &self.xs_before[range.clone()],
                ys_before: &self.ys_before[range],
                object_xs_before: &self.object_points[4][objects.clone()],
                object_ys_before: &self.object_points[5][objects],
                self_collision,
            };
            let reward = self
                .task
                .reward(&view, &mut state[lane * carried..(lane + 1) * carried]);
            self.returns[lane] += reward.value;
            self.steps[lane] = LaneStep {
                reward: reward.value,
                terminated: reward.terminated
                    || (non_finite.is_some() && self.task.ends_on_non_finite()),
                truncated: self.max_steps.is_some_and(|max| self.times[lane] >= max),
                self_collision,
                non_finite,
            };
        }
        self.state = state;
        &self.steps
    }

    /// What the last step did in each lane (at time 0: nothing, and whether a starting
    /// position is already non-finite).
    pub fn last_steps(&self) -> &[LaneStep] {
        &self.steps
    }

    /// Lane `lane` as the task sees it.
    pub fn view(&self, lane: usize) -> LaneView<'_> {
        let range = self.range(lane);
        let velocities = if self.vxs.is_empty() {
            0..0
        } else {
            range.clone()
        };
        let internal = if self.internal[0].is_empty() {
            0..0
        } else {
            range.clone()
        };
        let [xs, ys, initial_xs, initial_ys] = &self.internal;
        let objects = self.object_range(lane);
        let [oxs, oys, ovxs, ovys, ..] = &self.object_points;
        let object_internal = if self.object_internal[0].is_empty() {
            0..0
        } else {
            objects.clone()
        };
        let [ixs, iys, initial_ixs, initial_iys] = &self.object_internal;
        let terrain = self.terrain_range(lane);
        let carried = self.task.state_len();
        let state = if self.state.is_empty() {
            &[][..]
        } else {
            &self.state[lane * carried..(lane + 1) * carried]
        };
        LaneView {
            xs: &self.xs[range.clone()],
            ys: &self.ys[range.clone()],
            vxs: &self.vxs[velocities.clone()],
            vys: &self.vys[velocities],
            initial_xs: &self.initial_xs[range.clone()],
            initial_ys: &self.initial_ys[range],
            internal: InternalPositions {
                xs: &xs[internal.clone()],
                ys: &ys[internal.clone()],
                initial_xs: &initial_xs[internal.clone()],
                initial_ys: &initial_ys[internal],
            },
            object: ObjectView {
                xs: &oxs[objects.clone()],
                ys: &oys[objects.clone()],
                vxs: &ovxs[objects.clone()],
                vys: &ovys[objects],
                internal: InternalPositions {
                    xs: &ixs[object_internal.clone()],
                    ys: &iys[object_internal.clone()],
                    initial_xs: &initial_ixs[object_internal.clone()],
                    initial_ys: &initial_iys[object_internal],
                },
            },
            terrain: TerrainView {
                xs: &self.terrain_points[0][terrain.clone()],
                ys: &self.terrain_points[1][terrain],
            },
            state,
            time: self.times[lane],
        }
    }

    /// Lane `lane`'s robot positions now (voxel units).
    pub fn positions(&self, lane: usize) -> (&[f64], &[f64]) {
        let range = self.range(lane);
        (&self.xs[range.clone()], &self.ys[range])
    }

    /// Lane `lane`'s robot positions at time 0.
    pub fn initial_positions(&self, lane: usize) -> (&[f64], &[f64]) {
        let range = self.range(lane);
        (&self.initial_xs[range.clone()], &self.initial_ys[range])
    }

    /// Length of an observation.
    pub fn observation_len(&self) -> usize {
        self.task.observation_len()
    }

    /// Writes lane `lane`'s observation now into `out`.
    pub fn observe(&self, lane: usize, out: &mut [f64]) {
        self.task.observe(&self.view(lane), out);
    }

    /// Lane `lane`'s return: the sum of its rewards so far, in step order.
    pub fn episode_return(&self, lane: usize) -> f64 {
        self.returns[lane]
    }

    /// Lane `lane`'s fitness so far, as the task scores it (from where the lane is and its
    /// return so far).
    pub fn score(&self, lane: usize) -> Score {
        self.task.score(&self.view(lane), self.returns[lane])
    }
}

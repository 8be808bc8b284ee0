//! `EvoSim`'s native half: one world stepped by the engine, with EvoGym's history of
//! snapshots (positions and velocities after every completed step) so that every reader
//! takes any past time and `revert` can go back to it.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyMemoryError, PyValueError};
use pyo3::prelude::*;

use spikewalk_engine::physics::constants::VOXEL_SIZE;
use spikewalk_engine::physics::orientation::orientation;
use spikewalk_engine::physics::Lockstep;

use crate::interrupt::{reserve, STEPS_BETWEEN_SIGNAL_CHECKS};
use crate::scene::{BuiltWorld, ObjectSpec};

/// Positions and velocities of every point after a completed step, internal units.
#[derive(Debug, Clone)]
struct Snapshot {
    x: Vec<f64>,
    y: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
}

impl Snapshot {
    /// The state of a one-lane batch after a completed step.
    fn of(world: &Lockstep) -> Self {
        let mut s = Self::room_for(world).expect("a snapshot of a world just built fits");
        s.fill(world);
        s
    }

    /// Room for a snapshot of `world`, or `None` when memory has run out: taken before a
    /// step, so that a history that cannot grow stops the steps instead of aborting.
    fn room_for(world: &Lockstep) -> Option<Self> {
        let n = world.model().point_count();
        let zeros = || {
            let mut values = Vec::new();
            values.try_reserve_exact(n).ok()?;
            values.resize(n, 0.0);
            Some(values)
        };
        Some(Snapshot {
            x: zeros()?,
            y: zeros()?,
            vx: zeros()?,
            vy: zeros()?,
        })
    }

    fn fill(&mut self, world: &Lockstep) {
        world.lane_state(0, (&mut self.x, &mut self.y), (&mut self.vx, &mut self.vy));
    }
}

/// The `MemoryError` of a history that cannot grow, after `taken` steps of a call.
fn history_full(taken: usize) -> PyErr {
    PyMemoryError::new_err(format!(
        "not enough memory for the history of another step ({taken} steps of this call \
         were taken and are kept); revert() or reset() frees it"
    ))
}

/// A (2, n) Fortran-ordered array of `xs / 0.1` and `ys / 0.1`: EvoGym's readers return
/// that layout, and numpy's reductions over it (the environments' means) sum in its order.
pub fn voxel_array<'py>(py: Python<'py>, xs: &[f64], ys: &[f64]) -> Bound<'py, PyArray2<f64>> {
    let n = xs.len();
    let mut out = Array2::<f64>::zeros((2, n).f());
    for (i, (&x, &y)) in xs.iter().zip(ys).enumerate() {
        out[(0, i)] = x / VOXEL_SIZE;
        out[(1, i)] = y / VOXEL_SIZE;
    }
    out.into_pyarray(py)
}

use numpy::ndarray::ShapeBuilder;

/// Checks an action: one finite value per actuator.
pub fn check_action(action: &[f64], expected: usize, robot: &str) -> PyResult<()> {
    if action.len() != expected {
        return Err(PyValueError::new_err(format!(
            "expected action with {expected} values but got action with {} values for {robot}",
            action.len()
        )));
    }
    if let Some(i) = action.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "action value {i} for {robot} is {}; actions must be finite",
            action[i]
        )));
    }
    Ok(())
}

/// The native simulator behind `spikewalk.EvoSim`: one world, a lockstep batch of one
/// lane, which the environments (`Env`) also step.
#[pyclass(module = "spikewalk._native")]
pub struct Sim {
    world: BuiltWorld,
    sim: Lockstep,
    history: Vec<Snapshot>,
}

impl Sim {
    fn snapshot(&self, time: i64) -> PyResult<&Snapshot> {
        let last = self.history.len() as i64 - 1;
        if time < 0 || time > last {
            return Err(PyValueError::new_err(format!(
                "time {time} is outside valid range [0, {last}]"
            )));
        }
        Ok(&self.history[time as usize])
    }

    fn range(&self, name: &str) -> PyResult<std::ops::Range<usize>> {
        let object = self.world.object(name)?;
        Ok(self.sim.model().objects[object].points.clone())
    }

    /// A simulator of `world` at time 0.
    pub fn of_world(world: BuiltWorld) -> Self {
        let sim = Lockstep::new(world.model.clone(), 1);
        let history = vec![Snapshot::of(&sim)];
        Sim {
            world,
            sim,
            history,
        }
    }

    /// The world's names and robot.
    pub fn world(&self) -> &BuiltWorld {
        &self.world
    }

    /// The batch an environment steps; [`Sim::record_step`] must follow each step.
    pub fn bodies(&mut self) -> &mut Lockstep {
        &mut self.sim
    }

    /// Keeps the snapshot of a step taken on [`Sim::bodies`] (none for one that the
    /// self-collision test aborted: the time did not advance).
    pub fn record_step(&mut self, self_collision: bool) -> PyResult<()> {
        if !self_collision {
            let mut snapshot = Snapshot::room_for(&self.sim).ok_or_else(|| history_full(1))?;
            snapshot.fill(&self.sim);
            reserve(&mut self.history, 1, "the history")?;
            self.history.push(snapshot);
        }
        Ok(())
    }

    /// Back to time 0 (actions stay, as EvoGym's `reset`).
    pub fn reset_to_start(&mut self) {
        self.history.truncate(1);
        let s = &self.history[0];
        self.sim.restore_lane(0, 0, (&s.x, &s.y), (&s.vx, &s.vy));
    }
}

#[pymethods]
impl Sim {
    /// Builds the world from `(name, x, y, structure, connections)` tuples.
    #[new]
    fn new(objects: Vec<ObjectSpec<'_>>) -> PyResult<Self> {
        Ok(Sim::of_world(BuiltWorld::from_specs(objects)?))
    }

    /// Object names in load order (robot first, then the others by name).
    fn object_names(&self) -> Vec<String> {
        self.world.names.clone()
    }

    /// Every voxel of the world, for drawing it (`spikewalk.EvoViewer`): per voxel its
    /// object's load-order index, its EvoGym material code and its corner points (global
    /// indices into `pos_at_time`'s columns) TL, TR, BR, BL.
    #[allow(clippy::type_complexity)]
    fn voxels<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray2<i64>>,
    ) {
        let model = self.sim.model();
        let voxels: Vec<(usize, &spikewalk_engine::world::build::Voxel)> = model
            .objects
            .iter()
            .enumerate()
            .flat_map(|(index, object)| object.voxels.iter().map(move |v| (index, v)))
            .collect();
        let objects: Vec<i64> = voxels.iter().map(|&(o, _)| o as i64).collect();
        let kinds: Vec<i64> = voxels
            .iter()
            .map(|(_, v)| i64::from(v.kind.code()))
            .collect();
        let mut corners = Array2::<i64>::zeros((voxels.len(), 4));
        for (row, (_, voxel)) in voxels.iter().enumerate() {
            for (column, &point) in voxel.points.iter().enumerate() {
                corners[(row, column)] = point as i64;
            }
        }
        (
            objects.into_pyarray(py),
            kinds.into_pyarray(py),
            corners.into_pyarray(py),
        )
    }

    /// Number of points of the whole world.
    fn point_count(&self) -> usize {
        self.sim.model().point_count()
    }

    /// Completed steps.
    fn get_time(&self) -> i64 {
        self.history.len() as i64 - 1
    }

    /// The robot's actuator voxels as flat indices of its structure (row 0 at the top).
    fn get_actuator_indices<'py>(
        &self,
        py: Python<'py>,
        robot_name: &str,
    ) -> PyResult<Bound<'py, PyArray1<i32>>> {
        self.world.robot_named(robot_name)?;
        let indices: Vec<i32> = self
            .sim
            .actuators()
            .iter()
            .map(|a| a.grid_index as i32)
            .collect();
        Ok(indices.into_pyarray(py))
    }

    /// Number of actuators of the robot.
    fn get_dim_action_space(&self, robot_name: &str) -> PyResult<usize> {
        self.world.robot_named(robot_name)?;
        Ok(self.sim.actuators().len())
    }

    /// Sets the robot's actuator targets until the next call (no clipping).
    fn set_action(&mut self, robot_name: &str, action: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        self.world.robot_named(robot_name)?;
        let action = action.as_slice()?;
        check_action(action, self.sim.actuators().len(), robot_name)?;
        self.sim.set_lane_action(0, action);
        Ok(())
    }

    /// One step (30 substeps); true if the self-collision abort fired, in which case the
    /// time does not advance and no snapshot is taken.
    fn step(&mut self, py: Python<'_>) -> PyResult<bool> {
        // Room for the step's snapshot first: a full memory leaves the simulator unstepped.
        let mut snapshot = Snapshot::room_for(&self.sim).ok_or_else(|| history_full(0))?;
        reserve(&mut self.history, 1, "the history")?;
        let sim = &mut self.sim;
        let mut collided = [false];
        py.allow_threads(|| sim.step(&mut collided));
        if !collided[0] {
            snapshot.fill(&self.sim);
            self.history.push(snapshot);
        }
        Ok(collided[0])
    }

    /// `set_action(robot_name, actions[t])` then `step()` for every row t of a (T, k)
    /// array, in one call without the GIL; returns the T self-collision flags. The history
    /// grows as with single steps.
    fn step_many<'py>(
        &mut self,
        py: Python<'py>,
        robot_name: &str,
        actions: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        self.world.robot_named(robot_name)?;
        let k = self.sim.actuators().len();
        let actions = actions.as_array();
        let (rows, cols) = actions.dim();
        if cols != k {
            return Err(PyValueError::new_err(format!(
                "expected actions of shape (T, {k}) for {robot_name} but got ({rows}, {cols})"
            )));
        }
        for (t, row) in actions.outer_iter().enumerate() {
            check_action(&row.to_vec(), k, &format!("{robot_name} (row {t})"))?;
        }
        let mut flags = Vec::new();
        reserve(&mut flags, rows, "the step flags")?;
        // Pieces of steps without the GIL; between them, a Ctrl-C raises KeyboardInterrupt.
        // Each step's snapshot is allocated before the step: when memory runs out the call
        // stops with MemoryError. Either way the steps taken so far stay taken, with their
        // history, as after single steps.
        let mut row_values = vec![0.0; k];
        let mut taken = 0;
        while taken < rows {
            let piece = STEPS_BETWEEN_SIGNAL_CHECKS.min(rows - taken);
            let (sim, history, flags) = (&mut self.sim, &mut self.history, &mut flags);
            let row_values = &mut row_values;
            let actions = &actions;
            let done = py.allow_threads(|| {
                let mut collided = [false];
                for t in taken..taken + piece {
                    let Some(mut snapshot) = Snapshot::room_for(sim) else {
                        return Err(t - taken);
                    };
                    if history.try_reserve(1).is_err() {
                        return Err(t - taken);
                    }
                    for (value, &action) in row_values.iter_mut().zip(actions.row(t)) {
                        *value = action;
                    }
                    sim.set_lane_action(0, row_values);
                    sim.step(&mut collided);
                    if !collided[0] {
                        snapshot.fill(sim);
                        history.push(snapshot);
                    }
                    flags.push(collided[0]);
                }
                Ok(piece)
            });
            match done {
                Ok(piece) => taken += piece,
                Err(more) => return Err(history_full(taken + more)),
            }
            py.check_signals()?;
        }
        Ok(flags.into_pyarray(py))
    }

    /// Goes back to the snapshot of time `time`; false (and nothing changes) without one.
    fn revert(&mut self, time: i64) -> PyResult<bool> {
        if time < 0 || time as usize >= self.history.len() {
            return Ok(false);
        }
        let t = time as usize;
        self.history.truncate(t + 1);
        let s = &self.history[t];
        self.sim
            .restore_lane(0, t as u64, (&s.x, &s.y), (&s.vx, &s.vy));
        Ok(true)
    }

    /// Positions of every point at time `time`, (2, N), voxel units.
    fn pos_at_time<'py>(&self, py: Python<'py>, time: i64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.snapshot(time)?;
        Ok(voxel_array(py, &s.x, &s.y))
    }

    /// Velocities of every point at time `time`, (2, N), voxel units per second.
    fn vel_at_time<'py>(&self, py: Python<'py>, time: i64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.snapshot(time)?;
        Ok(voxel_array(py, &s.vx, &s.vy))
    }

    /// Positions of one object's points at time `time`, (2, n), voxel units.
    fn object_pos_at_time<'py>(
        &self,
        py: Python<'py>,
        time: i64,
        object_name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.snapshot(time)?;
        let r = self.range(object_name)?;
        Ok(voxel_array(py, &s.x[r.clone()], &s.y[r]))
    }

    /// Velocities of one object's points at time `time`, (2, n), voxel units per second.
    fn object_vel_at_time<'py>(
        &self,
        py: Python<'py>,
        time: i64,
        object_name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.snapshot(time)?;
        let r = self.range(object_name)?;
        Ok(voxel_array(py, &s.vx[r.clone()], &s.vy[r]))
    }

    /// The object's rotation since time 0 at time `time`, radians in [0, 2π).
    fn object_orientation_at_time(&self, time: i64, object_name: &str) -> PyResult<f64> {
        let s = self.snapshot(time)?;
        let r = self.range(object_name)?;
        let first = &self.history[0];
        Ok(orientation(
            (&s.x[r.clone()], &s.y[r.clone()]),
            (&first.x[r.clone()], &first.y[r]),
        ))
    }
}

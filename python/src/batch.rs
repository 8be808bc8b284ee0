//! `SimBatch`: N copies of one world stepped together, each with its own actions. The
//! copies run in the engine's lockstep batches, cut as `Lockstep::plan` cuts them (16, 8,
//! 4, 2 or 1 lanes: every lane is bit for bit a lone world), the batches on a thread pool
//! of the size asked for, the GIL released while they step.

use numpy::ndarray::{Array1, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray3, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

use spikewalk_engine::physics::Lockstep;

use crate::copies::{check_memory, state_bytes, thread_pool};
use crate::scene::{BuiltWorld, ObjectSpec};
use crate::sim::check_action;

/// One lockstep batch and the copies it holds.
struct Group {
    lanes: Lockstep,
    /// Index of its first copy.
    first: usize,
    collided: Vec<bool>,
}

impl Group {
    fn step(&mut self) {
        self.lanes.step(&mut self.collided);
    }
}

/// N copies of one world (`spikewalk.SimBatch`).
#[pyclass(module = "spikewalk._native")]
pub struct SimBatch {
    world: BuiltWorld,
    groups: Vec<Group>,
    copies: usize,
    pool: Option<rayon::ThreadPool>,
    threads: usize,
}

impl SimBatch {
    fn robot_points(&self, name: &str) -> PyResult<(usize, usize)> {
        let object = self.world.object(name)?;
        Ok((object, self.world.model.objects[object].points.len()))
    }

    fn lane(&self, copy: usize) -> (&Group, usize) {
        let g = self
            .groups
            .iter()
            .rposition(|g| g.first <= copy)
            .expect("copy 0 is in the first group");
        (&self.groups[g], copy - self.groups[g].first)
    }
}

#[pymethods]
impl SimBatch {
    /// `copies` copies of the world of `objects` (as `Sim`), stepped on `threads` threads.
    #[new]
    #[pyo3(signature = (objects, copies, threads=1))]
    fn new(objects: Vec<ObjectSpec<'_>>, copies: usize, threads: usize) -> PyResult<Self> {
        if copies == 0 {
            return Err(PyValueError::new_err("a batch needs at least one copy"));
        }
        let (threads, pool) = thread_pool(copies, threads)?;
        let world = BuiltWorld::from_specs(objects)?;
        // Every copy holds its own state: refuse, before allocating, what cannot fit.
        check_memory(
            state_bytes(&world.model).saturating_mul(copies as u64),
            copies,
        )?;
        let groups = Lockstep::plan(copies, threads)
            .into_iter()
            .map(|batch| Group {
                lanes: Lockstep::new(world.model.clone(), batch.len()),
                first: batch.start,
                collided: vec![false; batch.len()],
            })
            .collect();
        Ok(SimBatch {
            world,
            groups,
            copies,
            pool,
            threads,
        })
    }

    /// Number of copies.
    #[getter]
    fn copies(&self) -> usize {
        self.copies
    }

    /// Threads stepping them.
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }

    /// Object names in load order.
    fn object_names(&self) -> Vec<String> {
        self.world.names.clone()
    }

    /// Number of actuators of the robot.
    fn get_dim_action_space(&self, robot_name: &str) -> PyResult<usize> {
        self.world.robot_named(robot_name)?;
        Ok(self.world.actuator_count())
    }

    /// Sets every copy's actions: an (N, k) array, one row per copy (no clipping).
    fn set_action(&mut self, robot_name: &str, actions: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        self.world.robot_named(robot_name)?;
        let k = self.world.actuator_count();
        let actions = actions.as_array();
        if actions.dim() != (self.copies, k) {
            let (r, c) = actions.dim();
            return Err(PyValueError::new_err(format!(
                "expected actions of shape ({}, {k}) for {robot_name} but got ({r}, {c})",
                self.copies
            )));
        }
        let mut row = vec![0.0; k];
        for copy in 0..self.copies {
            for (j, value) in row.iter_mut().enumerate() {
                *value = actions[(copy, j)];
            }
            check_action(&row, k, &format!("{robot_name} (copy {copy})"))?;
        }
        for group in &mut self.groups {
            for lane in 0..group.lanes.width() {
                let copy = group.first + lane;
                for (j, value) in row.iter_mut().enumerate() {
                    *value = actions[(copy, j)];
                }
                group.lanes.set_lane_action(lane, &row);
            }
        }
        Ok(())
    }

    /// One step of every copy; returns the self-collision flag of each, shape (N,).
    fn step<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let groups = &mut self.groups;
        let pool = &self.pool;
        py.allow_threads(|| match pool {
            Some(pool) => pool.install(|| groups.par_iter_mut().for_each(Group::step)),
            None => groups.iter_mut().for_each(Group::step),
        });
        let mut flags = Array1::from_elem(self.copies, false);
        for group in &self.groups {
            for (lane, &c) in group.collided.iter().enumerate() {
                flags[group.first + lane] = c;
            }
        }
        flags.into_pyarray(py)
    }

    /// Completed steps of every copy, shape (N,) (copies whose step aborted lag behind).
    fn get_time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let times: Vec<i64> = (0..self.copies)
            .map(|copy| {
                let (group, lane) = self.lane(copy);
                group.lanes.time(lane) as i64
            })
            .collect();
        times.into_pyarray(py)
    }

    /// Positions of one object in every copy at its current time: (N, 2, n), voxel units.
    fn object_pos<'py>(
        &self,
        py: Python<'py>,
        object_name: &str,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (object, n) = self.robot_points(object_name)?;
        let mut out = Array3::<f64>::zeros((self.copies, 2, n));
        let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
        for copy in 0..self.copies {
            let (group, lane) = self.lane(copy);
            group.lanes.object_positions(lane, object, &mut xs, &mut ys);
            for i in 0..n {
                out[(copy, 0, i)] = xs[i];
                out[(copy, 1, i)] = ys[i];
            }
        }
        Ok(out.into_pyarray(py))
    }

    /// Velocities of one object in every copy at its current time: (N, 2, n), voxel units.
    fn object_vel<'py>(
        &self,
        py: Python<'py>,
        object_name: &str,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (object, n) = self.robot_points(object_name)?;
        let mut out = Array3::<f64>::zeros((self.copies, 2, n));
        let (mut vxs, mut vys) = (vec![0.0; n], vec![0.0; n]);
        for copy in 0..self.copies {
            let (group, lane) = self.lane(copy);
            group
                .lanes
                .object_velocities(lane, object, &mut vxs, &mut vys);
            for i in 0..n {
                out[(copy, 0, i)] = vxs[i];
                out[(copy, 1, i)] = vys[i];
            }
        }
        Ok(out.into_pyarray(py))
    }

    /// Every copy back to time 0 (actions stay, as EvoGym's `reset`).
    fn reset(&mut self) {
        for group in &mut self.groups {
            for lane in 0..group.lanes.width() {
                group.lanes.reset_lane(lane);
                group.collided[lane] = false;
            }
        }
    }
}

//! `SimBatch`: N copies of one world stepped together, each with its own actions. The
//! copies run in the engine's lockstep batches (16, 8, 4, 2 or 1 lanes: every lane is bit
//! for bit a lone world), the batches on a thread pool of the size asked for, the GIL
//! released while they step.

use numpy::ndarray::{Array1, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray3, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

use spikewalk_engine::evaluate::lockstep_width;
use spikewalk_engine::physics::constants::VOXEL_SIZE;
use spikewalk_engine::physics::Batch;

use crate::scene::{BuiltWorld, ObjectSpec};
use crate::sim::check_action;

/// What the class needs of a `Batch<L>`, whatever `L`.
trait Lanes: Send + Sync {
    fn width(&self) -> usize;
    fn set_lane_action(&mut self, lane: usize, action: &[f64]);
    /// One step of every lane; writes each lane's self-collision verdict.
    fn step_into(&mut self, collided: &mut [bool]);
    fn time(&self, lane: usize) -> u64;
    /// Reported (last completed step) positions of object `object`, voxel units.
    fn reported(&self, lane: usize, object: usize, xs: &mut [f64], ys: &mut [f64]);
    /// Current velocities of every point of `lane`, internal units.
    fn velocities_into(&self, lane: usize, vx: &mut [f64], vy: &mut [f64]);
    fn restore(&mut self, lane: usize, state: (&[f64], &[f64]), velocities: (&[f64], &[f64]));
}

impl<const L: usize> Lanes for Batch<L> {
    fn width(&self) -> usize {
        L
    }
    fn set_lane_action(&mut self, lane: usize, action: &[f64]) {
        Batch::set_lane_action(self, lane, action);
    }
    fn step_into(&mut self, collided: &mut [bool]) {
        collided.copy_from_slice(&self.step());
    }
    fn time(&self, lane: usize) -> u64 {
        Batch::time(self, lane)
    }
    fn reported(&self, lane: usize, object: usize, xs: &mut [f64], ys: &mut [f64]) {
        self.object_positions(lane, object, xs, ys);
    }
    fn velocities_into(&self, lane: usize, vx: &mut [f64], vy: &mut [f64]) {
        let (x, y) = self.velocities();
        for (p, (vx, vy)) in vx.iter_mut().zip(vy.iter_mut()).enumerate() {
            *vx = x[p][lane];
            *vy = y[p][lane];
        }
    }
    fn restore(&mut self, lane: usize, state: (&[f64], &[f64]), velocities: (&[f64], &[f64])) {
        self.restore_lane(lane, 0, state, velocities);
    }
}

/// A lockstep batch of the given width.
fn lanes(width: usize, world: &BuiltWorld) -> Box<dyn Lanes> {
    let model = world.model.clone();
    match width {
        16 => Box::new(Batch::<16>::new(model)),
        8 => Box::new(Batch::<8>::new(model)),
        4 => Box::new(Batch::<4>::new(model)),
        2 => Box::new(Batch::<2>::new(model)),
        _ => Box::new(Batch::<1>::new(model)),
    }
}

/// One lockstep batch and the per-lane data the class keeps beside it.
struct Group {
    lanes: Box<dyn Lanes>,
    /// Index of its first copy.
    first: usize,
    collided: Vec<bool>,
    /// Velocities of the last completed step of each lane (all points, internal units):
    /// the state's own only differ after a self-collision abort, which keeps the old ones.
    vx: Vec<Vec<f64>>,
    vy: Vec<Vec<f64>>,
}

impl Group {
    fn step(&mut self) {
        self.lanes.step_into(&mut self.collided);
        for lane in 0..self.collided.len() {
            if !self.collided[lane] {
                self.lanes
                    .velocities_into(lane, &mut self.vx[lane], &mut self.vy[lane]);
            }
        }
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
        if threads == 0 {
            return Err(PyValueError::new_err("threads must be at least 1"));
        }
        let world = BuiltWorld::from_specs(objects)?;
        let points = world.model.point_count();
        let threads = threads.min(copies);
        // One nearly equal share per thread, each cut into the widest batches that fit.
        let mut groups = Vec::new();
        let mut start = 0;
        for share in 0..threads {
            let end = copies * (share + 1) / threads;
            let mut first = start;
            while first < end {
                let width = lockstep_width(end - first);
                groups.push(Group {
                    lanes: lanes(width, &world),
                    first,
                    collided: vec![false; width],
                    vx: vec![vec![0.0; points]; width],
                    vy: vec![vec![0.0; points]; width],
                });
                first += width;
            }
            start = end;
        }
        let pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| PyValueError::new_err(format!("cannot start threads: {e}")))?,
            )
        } else {
            None
        };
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
            group.lanes.reported(lane, object, &mut xs, &mut ys);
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
        let range = self.world.model.objects[object].points.clone();
        let mut out = Array3::<f64>::zeros((self.copies, 2, n));
        for copy in 0..self.copies {
            let (group, lane) = self.lane(copy);
            for (i, p) in range.clone().enumerate() {
                out[(copy, 0, i)] = group.vx[lane][p] / VOXEL_SIZE;
                out[(copy, 1, i)] = group.vy[lane][p] / VOXEL_SIZE;
            }
        }
        Ok(out.into_pyarray(py))
    }

    /// Every copy back to time 0 (actions stay, as EvoGym's `reset`).
    fn reset(&mut self) {
        let model = &self.world.model;
        let zeros = vec![0.0; model.point_count()];
        for group in &mut self.groups {
            for lane in 0..group.lanes.width() {
                group
                    .lanes
                    .restore(lane, (&model.initial_x, &model.initial_y), (&zeros, &zeros));
                group.vx[lane].fill(0.0);
                group.vy[lane].fill(0.0);
                group.collided[lane] = false;
            }
        }
    }
}

//! `VecEnv`: N copies of one of EvoGym's tasks stepped together, each bit for bit a lone
//! `Env` under the same actions, the GIL released while they step. Copies on one world (the
//! tasks that draw nothing at random) run in the engine's lockstep batches, cut as
//! `Lockstep::plan` cuts them, one episode stepper per batch; copies whose worlds or goals
//! differ (Catcher-v0, BidirectionalWalker-v0) each run alone, the copies in parallel. Each
//! lane keeps its own step count, so a copy whose episode ended is reset while the others go
//! on.

use std::sync::Arc;

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

use spikewalk_engine::episode::Stepper;
use spikewalk_engine::physics::Lockstep;
use spikewalk_engine::task::{suite, EvoGymEnv, Task};
use spikewalk_engine::world::Model;

use crate::copies::{check_memory, state_bytes, thread_pool};
use crate::sim::{check_action, Sim};
use crate::value_error;

/// One lockstep batch of copies and its episode stepper.
struct Group {
    bodies: Lockstep,
    stepper: Stepper,
    /// Index of its first copy.
    first: usize,
}

impl Group {
    fn new(
        model: Arc<Model>,
        task: Arc<dyn Task>,
        width: usize,
        first: usize,
        max_steps: usize,
    ) -> PyResult<Self> {
        let bodies = Lockstep::new(model, width);
        let stepper = Stepper::new(&bodies, task, Some(max_steps)).map_err(value_error)?;
        Ok(Group {
            bodies,
            stepper,
            first,
        })
    }

    fn width(&self) -> usize {
        self.stepper.lanes()
    }

    /// Steps the batch unless every copy in it is to be reset, then resets those that are.
    fn step(&mut self, reset: &[bool]) {
        let lanes = &reset[self.first..self.first + self.width()];
        if !lanes.iter().all(|&r| r) {
            self.stepper.step(&mut self.bodies);
        }
        for (lane, _) in lanes.iter().enumerate().filter(|(_, &r)| r) {
            self.bodies.reset_lane(lane);
            self.stepper.restart_lane(&self.bodies, lane);
        }
    }
}

/// N copies of one of EvoGym's tasks (`spikewalk._native.VecEnv`).
#[pyclass(module = "spikewalk._native")]
pub struct VecEnv {
    env: &'static EvoGymEnv,
    groups: Vec<Group>,
    copies: usize,
    /// Each copy runs alone (its world or goals are its own).
    alone: bool,
    pool: Option<rayon::ThreadPool>,
    threads: usize,
}

impl VecEnv {
    /// The group and lane of copy `copy`.
    fn lane(&self, copy: usize) -> (usize, usize) {
        let g = self
            .groups
            .iter()
            .rposition(|g| g.first <= copy)
            .expect("copy 0 is in the first group");
        (g, copy - self.groups[g].first)
    }

    fn task_for(
        env: &EvoGymEnv,
        model: &Model,
        goals: Option<Vec<i64>>,
    ) -> PyResult<Arc<dyn Task>> {
        match goals {
            Some(goals) => env.task_with_goals(model, goals),
            None => env.task(model),
        }
        .map_err(value_error)
    }

    fn check_copy(&self, copy: usize) -> PyResult<()> {
        if copy >= self.copies {
            return Err(PyValueError::new_err(format!(
                "copy {copy} does not exist: the vector has {} copies",
                self.copies
            )));
        }
        Ok(())
    }
}

#[pymethods]
impl VecEnv {
    /// EvoGym's environment `name` in one copy per entry of `sims` (native simulators of
    /// worlds built as that environment builds its own) with, for an environment that walks
    /// to goals, each copy's `goals`; stepped on `threads` threads. Entries that are one and
    /// the same simulator share its world and run in lockstep batches (the simulator itself
    /// is not stepped); otherwise each copy runs alone.
    #[new]
    #[pyo3(signature = (name, sims, goals=None, threads=1))]
    fn new(
        py: Python<'_>,
        name: &str,
        sims: Vec<Py<Sim>>,
        goals: Option<Vec<Vec<i64>>>,
        threads: usize,
    ) -> PyResult<Self> {
        let env = suite::find(name).map_err(value_error)?;
        let copies = sims.len();
        if copies == 0 {
            return Err(PyValueError::new_err("a vector needs at least one copy"));
        }
        let (threads, pool) = thread_pool(copies, threads)?;
        if let Some(goals) = &goals {
            if goals.len() != copies {
                return Err(PyValueError::new_err(format!(
                    "{} goal lists for {copies} copies: give one per copy",
                    goals.len()
                )));
            }
        }
        let models: Vec<Arc<Model>> = sims
            .iter()
            .map(|sim| Arc::clone(&sim.borrow(py).world().model))
            .collect();
        let needed = models.iter().map(|model| state_bytes(model)).sum();
        check_memory(needed, copies)?;
        let shared = goals.is_none() && sims.iter().all(|sim| sim.is(&sims[0]));
        let steps = env.max_episode_steps;
        let groups = if shared {
            let task = Self::task_for(env, &models[0], None)?;
            Lockstep::plan(copies, threads)
                .into_iter()
                .map(|batch| {
                    Group::new(
                        Arc::clone(&models[0]),
                        Arc::clone(&task),
                        batch.len(),
                        batch.start,
                        steps,
                    )
                })
                .collect::<PyResult<Vec<_>>>()?
        } else {
            let mut goals = goals.map(|g| g.into_iter().map(Some).collect::<Vec<_>>());
            models
                .iter()
                .enumerate()
                .map(|(copy, model)| {
                    let own = goals.as_mut().and_then(|g| g[copy].take());
                    let task = Self::task_for(env, model, own)?;
                    Group::new(Arc::clone(model), task, 1, copy, steps)
                })
                .collect::<PyResult<Vec<_>>>()?
        };
        Ok(VecEnv {
            env,
            groups,
            copies,
            alone: !shared,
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

    /// Number of lockstep batches the copies run in.
    #[getter]
    fn batches(&self) -> usize {
        self.groups.len()
    }

    /// Number of actuators (the action length of a copy).
    #[getter]
    fn action_size(&self) -> usize {
        self.groups[0].stepper.actuator_count()
    }

    /// Length of a copy's observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.groups[0].stepper.observation_len()
    }

    /// Every copy's observation now, (N, observation_size).
    fn observe<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let m = self.observation_size();
        let mut out = Array2::<f64>::zeros((self.copies, m));
        let mut row = vec![0.0; m];
        for group in &self.groups {
            for lane in 0..group.width() {
                group.stepper.observe(lane, &mut row);
                for (j, &v) in row.iter().enumerate() {
                    out[(group.first + lane, j)] = v;
                }
            }
        }
        out.into_pyarray(py)
    }

    /// Steps taken in each copy's episode, (N,).
    fn get_time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let times: Vec<i64> = (0..self.copies)
            .map(|copy| {
                let (g, lane) = self.lane(copy);
                self.groups[g].stepper.time(lane) as i64
            })
            .collect();
        times.into_pyarray(py)
    }

    /// One physics step of every copy under `actions` (N, action_size), each row clipped to
    /// the action range, except the copies `reset` marks, which start a new episode
    /// instead (their rows are not used). Returns each copy's reward, `terminated`,
    /// `truncated` and self-collision flag (a reset copy's: 0 and false).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'_, f64>,
        reset: PyReadonlyArray1<'_, bool>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let actions = actions.as_array();
        let reset = reset.as_slice()?;
        let k = self.action_size();
        if actions.shape() != [self.copies, k] || reset.len() != self.copies {
            return Err(PyValueError::new_err(format!(
                "expected actions of shape ({}, {k}) and a reset flag per copy but got \
                 actions of shape {:?} and {} flags",
                self.copies,
                actions.shape(),
                reset.len()
            )));
        }
        let mut row = vec![0.0; k];
        // Every row checked before any is set: a refused step changes nothing.
        for copy in (0..self.copies).filter(|&copy| !reset[copy]) {
            for (j, value) in row.iter_mut().enumerate() {
                *value = actions[(copy, j)];
            }
            check_action(&row, k, &format!("copy {copy}"))?;
        }
        for copy in 0..self.copies {
            if reset[copy] {
                continue;
            }
            for (j, value) in row.iter_mut().enumerate() {
                *value = actions[(copy, j)];
            }
            let (g, lane) = self.lane(copy);
            let group = &mut self.groups[g];
            group.stepper.set_action(&mut group.bodies, lane, &row);
        }
        let groups = &mut self.groups;
        let pool = &self.pool;
        py.allow_threads(|| match pool {
            Some(pool) => pool.install(|| groups.par_iter_mut().for_each(|g| g.step(reset))),
            None => groups.iter_mut().for_each(|g| g.step(reset)),
        });
        let mut rewards = Array1::<f64>::zeros(self.copies);
        let mut terminated = Array1::from_elem(self.copies, false);
        let mut truncated = Array1::from_elem(self.copies, false);
        let mut unstable = Array1::from_elem(self.copies, false);
        for group in &self.groups {
            for (lane, done) in group.stepper.last_steps().iter().enumerate() {
                let copy = group.first + lane;
                rewards[copy] = done.reward;
                terminated[copy] = done.terminated;
                truncated[copy] = done.truncated;
                unstable[copy] = done.self_collision;
            }
        }
        Ok((
            rewards.into_pyarray(py),
            terminated.into_pyarray(py),
            truncated.into_pyarray(py),
            unstable.into_pyarray(py),
        ))
    }

    /// Every copy back at time 0, a new episode in each (actions stay, as EvoGym's reset).
    fn reset(&mut self) {
        for group in &mut self.groups {
            for lane in 0..group.width() {
                group.bodies.reset_lane(lane);
                group.stepper.restart_lane(&group.bodies, lane);
            }
        }
    }

    /// Copy `copy` on a new world (`sim`, built as the environment builds its own) and, for
    /// an environment that walks to goals, new `goals`, at time 0: for the copies that run
    /// alone, whose every episode draws its own world or goals.
    #[pyo3(signature = (copy, sim, goals=None))]
    fn replace(
        &mut self,
        py: Python<'_>,
        copy: usize,
        sim: Py<Sim>,
        goals: Option<Vec<i64>>,
    ) -> PyResult<()> {
        self.check_copy(copy)?;
        if !self.alone {
            return Err(PyValueError::new_err(
                "the copies share one world: replace is for copies that run alone",
            ));
        }
        let model = Arc::clone(&sim.borrow(py).world().model);
        let task = Self::task_for(self.env, &model, goals)?;
        let group = Group::new(model, task, 1, copy, self.env.max_episode_steps)?;
        if group.stepper.actuator_count() != self.action_size()
            || group.stepper.observation_len() != self.observation_size()
        {
            return Err(PyValueError::new_err(
                "the new world's robot does not match the vector's: same body needed",
            ));
        }
        self.groups[copy] = group;
        Ok(())
    }
}

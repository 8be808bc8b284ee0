//! `Env`: a task of the engine stepped from Python, one physics step per `step`, through the
//! engine's episode stepper (the same one the spiking controllers' episodes run on). The
//! world is a native `Sim`, the one behind an `EvoSim`, so that an environment's simulator
//! can be read, reverted and drawn as EvoGym's can.

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use spikewalk_engine::config::Config;
use spikewalk_engine::episode::Stepper;
use spikewalk_engine::evaluate::Evaluator;
use spikewalk_engine::task::{suite, Draws, Task};

use crate::scene::BuiltWorld;
use crate::sim::{check_action, Sim};
use crate::value_error;

/// An episode of a task on a native simulator (`spikewalk._native.Env`).
#[pyclass(module = "spikewalk._native")]
pub struct Env {
    sim: Py<Sim>,
    stepper: Stepper,
    observation: Vec<f64>,
}

impl Env {
    fn start(
        py: Python<'_>,
        sim: Py<Sim>,
        task: Arc<dyn Task>,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        let stepper = {
            let mut native = sim.borrow_mut(py);
            if native.world().robot.is_none() {
                return Err(PyValueError::new_err("the world has no robot to step"));
            }
            Stepper::new(native.bodies(), task, max_steps).map_err(value_error)?
        };
        let observation = vec![0.0; stepper.observation_len()];
        Ok(Env {
            sim,
            stepper,
            observation,
        })
    }

    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.stepper.observe(0, &mut self.observation);
        self.observation.clone().into_pyarray(py)
    }
}

#[pymethods]
impl Env {
    /// EvoGym's environment `name` (`Walker-v0`, `Balancer-v1`, ...) on `sim`, a world built
    /// as that environment builds its own (its world file, the robot at its placement, the
    /// objects it adds); `goals` (voxels) for an environment that walks to goals drawn for
    /// each episode (BidirectionalWalker-v0), and only for it.
    #[staticmethod]
    #[pyo3(signature = (name, sim, goals=None))]
    fn evogym(py: Python<'_>, name: &str, sim: Py<Sim>, goals: Option<Vec<i64>>) -> PyResult<Self> {
        let env = suite::find(name).map_err(value_error)?;
        let task = {
            let sim = sim.borrow(py);
            let model = &sim.world().model;
            match goals {
                Some(goals) => env.task_with_goals(model, goals),
                None => env.task(model),
            }
        }
        .map_err(value_error)?;
        Self::start(py, sim, task, None)
    }

    /// The paper's task under `preset` (a built-in name or a config file): its robot on its
    /// world, its telemetry as observations, truncated after its episode length.
    #[staticmethod]
    fn platform(py: Python<'_>, preset: &str) -> PyResult<Self> {
        let config = Config::from_preset_arg(preset).map_err(value_error)?;
        let evaluator = Evaluator::new(&config).map_err(value_error)?;
        let world = BuiltWorld::from_model(Arc::clone(evaluator.model()));
        let sim = Py::new(py, Sim::of_world(world))?;
        Self::start(py, sim, Arc::clone(evaluator.task()), Some(config.steps))
    }

    /// The simulator the environment steps.
    #[getter]
    fn sim(&self, py: Python<'_>) -> Py<Sim> {
        self.sim.clone_ref(py)
    }

    /// The task's name.
    #[getter]
    fn name(&self) -> String {
        self.stepper.task().name().to_owned()
    }

    /// Number of actuators (the action length).
    #[getter]
    fn action_size(&self) -> usize {
        self.stepper.actuator_count()
    }

    /// Length of an observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.stepper.observation_len()
    }

    /// The step limit (`truncated` from there on), or `None`.
    #[getter]
    fn max_steps(&self) -> Option<usize> {
        self.stepper.max_steps()
    }

    /// Steps taken since the episode started.
    fn get_time(&self) -> usize {
        self.stepper.time(0)
    }

    /// A fresh episode (the simulator back at time 0); returns the first observation.
    fn reset<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        {
            let mut native = self.sim.borrow_mut(py);
            native.reset_to_start();
            self.stepper.restart(native.bodies());
        }
        self.observe(py)
    }

    /// One physics step under `action` (clipped to the action range): returns the
    /// observation, the reward, `terminated`, `truncated` and whether the self-collision
    /// test fired.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool, bool)> {
        let action = action.as_slice()?;
        check_action(action, self.stepper.actuator_count(), "robot")?;
        let done = {
            let mut native = self.sim.borrow_mut(py);
            let stepper = &mut self.stepper;
            let bodies = native.bodies();
            stepper.set_action(bodies, 0, action);
            let done = py.allow_threads(|| stepper.step(bodies)[0]);
            native.record_step(done.self_collision)?;
            done
        };
        Ok((
            self.observe(py),
            done.reward,
            done.terminated,
            done.truncated,
            done.self_collision,
        ))
    }

    /// The displacement of the robot's mean x since time 0 (voxels), as the paper's fitness
    /// (100 minus it) counts it.
    fn displacement(&self) -> f64 {
        self.stepper.score(0).displacement
    }

    /// The task's fitness of the episode so far (minimised): minus the return on EvoGym's
    /// tasks, 100 − displacement on the paper's platform.
    fn fitness(&self) -> f64 {
        self.stepper.score(0).fitness
    }

    /// The robot's positions now, (2, n) voxel units.
    fn robot_positions<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let (xs, ys) = self.stepper.positions(0);
        let mut out = numpy::ndarray::Array2::<f64>::zeros((2, xs.len()));
        for i in 0..xs.len() {
            out[(0, i)] = xs[i];
            out[(1, i)] = ys[i];
        }
        out.into_pyarray(py)
    }
}

/// EvoGym's environments the engine runs, in EvoGym's order: `(name, world file, (x, y) of
/// the robot's placement, gymnasium's max_episode_steps, the objects it adds in code as
/// (file, (x, y), name), and what it draws from Python's `random` at every reset: None,
/// `("offset", [x low, x high, y low, y high])` (an offset of the added objects, both ends
/// included) or `("goals", [start, low, high, distance])` (goals `randrange(low, high)`
/// until the walk from `start` covers `distance`))` each.
#[pyfunction]
pub fn evogym_envs() -> Vec<SuiteEntry> {
    suite::SUITE
        .iter()
        .map(|env| {
            let added = env
                .added
                .iter()
                .map(|added| (added.file, added.at, added.name))
                .collect();
            let draws = env.draws.map(|draws| match draws {
                Draws::AddedOffset(o) => ("offset", [o.x.0, o.x.1, o.y.0, o.y.1]),
                Draws::Goals(g) => ("goals", [g.start, g.low, g.high, g.distance]),
            });
            (
                env.name,
                env.world,
                env.at,
                env.max_episode_steps,
                added,
                draws,
            )
        })
        .collect()
}

/// An object an environment adds to its world in code: its file, where it goes, its name.
type AddedObject = (&'static str, (i64, i64), &'static str);

/// One of [`evogym_envs`]'s entries.
type SuiteEntry = (
    &'static str,
    &'static str,
    (i64, i64),
    usize,
    Vec<AddedObject>,
    Option<(&'static str, [i64; 4])>,
);

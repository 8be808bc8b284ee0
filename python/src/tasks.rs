//! spikewalk's own task from Python: a genome file scored as `spikewalk run` scores it, and
//! the paper's episode (the Ubot on the platform) one physics step at a time for a
//! gymnasium environment.

use std::path::{Path, PathBuf};

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use spikewalk_engine::config::Config;
use spikewalk_engine::control::clip_action;
use spikewalk_engine::control::snn::SnnInput;
use spikewalk_engine::control::telemetry::{self, RobotCorners};
use spikewalk_engine::episode::score;
use spikewalk_engine::evaluate::Evaluator;
use spikewalk_engine::genome::{read_published_csv, CsvRow, GenomeFile};
use spikewalk_engine::numeric::numpy_mean;
use spikewalk_engine::physics::Simulation;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A genome and the evaluator of the configuration it runs under, resolved as `spikewalk
/// run` resolves them: `preset` wins over the genome file's own config (`paper` for a
/// published CSV); the world and robot stored in a genome file are used when the config
/// names them.
fn load(
    path: &Path,
    preset: Option<&str>,
    generation: Option<usize>,
    steps: Option<usize>,
) -> PyResult<(Evaluator, Vec<f64>)> {
    let preset_config = preset
        .map(Config::from_preset_arg)
        .transpose()
        .map_err(value_error)?;
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let (mut config, genome, stored) = if is_csv {
        let row = generation.map_or(CsvRow::Best, CsvRow::Generation);
        let csv = read_published_csv(path, row).map_err(value_error)?;
        let config = match preset_config {
            Some(config) => config,
            None => Config::builtin("paper").map_err(value_error)?,
        };
        (config, csv.genome, None)
    } else {
        if generation.is_some() {
            return Err(PyValueError::new_err(format!(
                "generation selects a row of a CSV genome; {} is a genome file",
                path.display()
            )));
        }
        let file = GenomeFile::read(path).map_err(value_error)?;
        (
            preset_config.unwrap_or(file.config),
            file.genome,
            file.scene,
        )
    };
    if let Some(steps) = steps {
        config.steps = steps;
    }
    let evaluator = match stored.filter(|s| s.names(&config.world, &config.robot)) {
        Some(scene) => Evaluator::from_files(&config, scene),
        None => Evaluator::new(&config),
    }
    .map_err(value_error)?;
    evaluator.check_genome(&genome).map_err(value_error)?;
    Ok((evaluator, genome))
}

/// `evaluate_genome(path, preset=None, generation=None, steps=None)`: the fitness of a
/// genome file (or a published CSV's row), as `spikewalk run` prints it.
#[pyfunction]
#[pyo3(signature = (path, preset=None, generation=None, steps=None))]
pub fn evaluate_genome(
    py: Python<'_>,
    path: PathBuf,
    preset: Option<String>,
    generation: Option<usize>,
    steps: Option<usize>,
) -> PyResult<f64> {
    let (evaluator, genome) = load(&path, preset.as_deref(), generation, steps)?;
    py.allow_threads(|| evaluator.evaluate(&genome, false))
        .map(|outcome| outcome.fitness)
        .map_err(value_error)
}

/// The paper's episode stepped from Python: the preset's world and robot, the controller's
/// raw telemetry as observation, actuator targets (clipped to [0.6, 1.6]) as action, the
/// displacement of the robot's mean x as reward.
#[pyclass(module = "spikewalk._native")]
pub struct PaperTask {
    evaluator: Evaluator,
    sim: Simulation,
    input: SnnInput,
    corners: Vec<[usize; 4]>,
    robot_corners: RobotCorners,
    xs: Vec<f64>,
    ys: Vec<f64>,
    initial_xs: Vec<f64>,
    initial_ys: Vec<f64>,
    centres: Vec<[f64; 2]>,
    mean_x: f64,
    steps: usize,
}

impl PaperTask {
    fn observation<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let per = self.input.input_count(self.corners.len());
        let mut inputs = vec![0.0; per * self.corners.len()];
        telemetry::actuator_centres(&self.xs, &self.ys, &self.corners, &mut self.centres);
        match self.input {
            SnnInput::Corners => telemetry::corner_inputs(
                &self.xs,
                &self.ys,
                &self.centres,
                self.robot_corners,
                &mut inputs,
            ),
            SnnInput::AllDist => telemetry::all_dist_inputs(&self.centres, &mut inputs),
        }
        inputs.into_pyarray(py)
    }
}

#[pymethods]
impl PaperTask {
    /// The task of `preset` (a built-in name or a config file).
    #[new]
    #[pyo3(signature = (preset="paper"))]
    fn new(preset: &str) -> PyResult<Self> {
        let config = Config::from_preset_arg(preset).map_err(value_error)?;
        let evaluator = Evaluator::new(&config).map_err(value_error)?;
        let sim = evaluator.simulation();
        let corners: Vec<[usize; 4]> = sim.actuators().iter().map(|a| a.corners).collect();
        let n = sim.robot_point_count();
        let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
        sim.robot_positions(&mut xs, &mut ys);
        let robot_corners = telemetry::robot_corners(&xs, &ys)
            .ok_or_else(|| PyValueError::new_err("the robot has no point masses"))?;
        let mean_x = numpy_mean(&xs);
        Ok(PaperTask {
            input: config.snn_input,
            steps: config.steps,
            centres: vec![[0.0; 2]; corners.len()],
            corners,
            robot_corners,
            initial_xs: xs.clone(),
            initial_ys: ys.clone(),
            xs,
            ys,
            mean_x,
            sim,
            evaluator,
        })
    }

    /// Episode length of the preset (physics steps).
    #[getter]
    fn max_steps(&self) -> usize {
        self.steps
    }

    /// Number of actuators (the action length).
    #[getter]
    fn action_size(&self) -> usize {
        self.corners.len()
    }

    /// Length of an observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.input.input_count(self.corners.len()) * self.corners.len()
    }

    /// Completed steps.
    fn get_time(&self) -> u64 {
        self.sim.time()
    }

    /// A fresh episode; returns the first observation.
    fn reset<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.sim = self.evaluator.simulation();
        self.xs.copy_from_slice(&self.initial_xs);
        self.ys.copy_from_slice(&self.initial_ys);
        self.mean_x = numpy_mean(&self.xs);
        self.observation(py)
    }

    /// One physics step under `action`: (observation, reward, finite, self-collision).
    /// `finite` is false once a position became NaN or infinite (the episode cannot go on).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool)> {
        let action = action.as_slice()?;
        crate::sim::check_action(action, self.corners.len(), "robot")?;
        let clipped: Vec<f64> = action.iter().map(|&a| clip_action(a)).collect();
        self.sim
            .set_action(&clipped)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let sim = &mut self.sim;
        let collided = py.allow_threads(|| sim.step().self_collision);
        self.sim.robot_positions(&mut self.xs, &mut self.ys);
        let finite = self.xs.iter().chain(&self.ys).all(|v| v.is_finite());
        let mean_x = numpy_mean(&self.xs);
        let reward = mean_x - self.mean_x;
        self.mean_x = mean_x;
        Ok((self.observation(py), reward, finite, collided))
    }

    /// The paper's displacement so far: mean x now minus at time 0 (voxels), as the fitness
    /// `100 − displacement` counts it.
    fn displacement(&self) -> f64 {
        score(
            (&self.initial_xs, &self.initial_ys),
            (&self.xs, &self.ys),
            &[],
            spikewalk_engine::episode::FallPenalty::None,
        )
        .displacement
    }

    /// The robot's positions now, (2, n) voxel units.
    fn robot_positions<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let mut out = numpy::ndarray::Array2::<f64>::zeros((2, self.xs.len()));
        for i in 0..self.xs.len() {
            out[(0, i)] = self.xs[i];
            out[(1, i)] = self.ys[i];
        }
        out.into_pyarray(py)
    }
}

//! Evaluating genomes: a configuration's world, robot and controller put together once and
//! run as many episodes as asked, from any number of threads.

use std::path::PathBuf;
use std::sync::Arc;

use crate::config::{Config, ConfigError, ControllerKind};
use crate::control::telemetry::ActuatorAxis;
use crate::control::{ControlError, Controller, SnnController};
use crate::episode::{run_episode, Body, EpisodeError, EpisodeOutcome};
use crate::genome::{check_genome_length, GenomeError};
use crate::physics::Simulation;
use crate::world::{Model, Scene, VoxelType, WorldError};

/// Why a genome could not be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum EvaluateError {
    /// The world or robot file is unusable.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The configuration is inconsistent.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The controller rejected its settings or genome.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The genome does not fit the configuration.
    #[error(transparent)]
    Genome(#[from] GenomeError),
    /// The episode could not be run.
    #[error(transparent)]
    Episode(#[from] EpisodeError),
    /// A thread pool could not be started.
    #[error("cannot start the thread pool: {0}")]
    Pool(String),
    /// The robot file describes nothing to control.
    #[error("{}: the robot has no actuators, so there is nothing to control", path.display())]
    NoActuators {
        /// The robot file.
        path: PathBuf,
    },
}

/// A configuration ready to evaluate genomes: the world is built once and shared.
#[derive(Debug, Clone)]
pub struct Evaluator {
    config: Config,
    model: Arc<Model>,
    corners: Vec<[usize; 4]>,
    point_count: usize,
    genome_len: usize,
}

impl Evaluator {
    /// Loads the configuration's world and robot and checks that a controller can be built.
    pub fn new(config: &Config) -> Result<Self, EvaluateError> {
        let at = (config.at[0] as i64, config.at[1] as i64);
        let scene = Scene::load(&config.world, &config.robot, at)?;
        Self::from_scene(config, &scene)
    }

    /// As [`Evaluator::new`], with the scene already loaded.
    pub fn from_scene(config: &Config, scene: &Scene) -> Result<Self, EvaluateError> {
        let sim = Simulation::from_scene(scene);
        if sim.actuators().is_empty() {
            return Err(EvaluateError::NoActuators {
                path: config.robot.clone(),
            });
        }
        let corners = sim.actuators().iter().map(|a| a.corners).collect();
        let evaluator = Evaluator {
            config: config.clone(),
            model: sim.shared_model(),
            corners,
            point_count: sim.robot_point_count(),
            genome_len: config.genome_len(sim.actuators().len())?,
        };
        evaluator.controller()?;
        Ok(evaluator)
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The built world.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// Number of actuators of the robot.
    pub fn actuator_count(&self) -> usize {
        self.corners.len()
    }

    /// Number of point masses of the robot.
    pub fn point_count(&self) -> usize {
        self.point_count
    }

    /// Genome length the configuration requires for this robot.
    pub fn genome_len(&self) -> usize {
        self.genome_len
    }

    /// A fresh simulation of the world at time 0.
    pub fn simulation(&self) -> Simulation {
        Simulation::new(Arc::clone(&self.model))
    }

    /// A fresh controller of the configured kind.
    pub fn controller(&self) -> Result<Box<dyn Controller + Send>, EvaluateError> {
        Ok(self
            .config
            .build_controller(&self.corners, self.point_count)?)
    }

    /// Checks a genome's length against the configuration (the error says which settings
    /// determine the expected length).
    pub fn check_genome(&self, genome: &[f64]) -> Result<(), EvaluateError> {
        Ok(check_genome_length(
            &self.config,
            self.actuator_count(),
            genome,
        )?)
    }

    /// The configured SNN controller as its concrete type (for its neuron logs), or `None`
    /// when the configuration uses another controller.
    pub fn snn_controller(&self) -> Result<Option<SnnController>, EvaluateError> {
        match self.config.controller {
            ControllerKind::Snn => Ok(Some(SnnController::new(
                &self.corners,
                self.point_count,
                self.config.snn_settings(),
            )?)),
            ControllerKind::Sine => Ok(None),
        }
    }

    /// Runs one episode of `genome`; with `record`, keeps the per-step record.
    pub fn evaluate(&self, genome: &[f64], record: bool) -> Result<EpisodeOutcome, EvaluateError> {
        let mut controller = self.controller()?;
        self.evaluate_with(controller.as_mut(), genome, record)
    }

    /// Runs one episode of `genome` with a controller the caller keeps (to read its logs).
    pub fn evaluate_with(
        &self,
        controller: &mut dyn Controller,
        genome: &[f64],
        record: bool,
    ) -> Result<EpisodeOutcome, EvaluateError> {
        self.check_genome(genome)?;
        let mut sim = self.simulation();
        let settings = self.config.episode_settings(record);
        Ok(run_episode(&mut sim, controller, genome, &settings)?)
    }

    /// The fitness of `genome` (minimised; the worst value for a diverging episode).
    pub fn fitness(&self, genome: &[f64]) -> Result<f64, EvaluateError> {
        Ok(self.evaluate(genome, false)?.fitness)
    }
}

/// The simulation as the episode runner sees it: the robot's points in voxel units, as
/// EvoGym's `object_pos_at_time(get_time())` reports them.
impl Body for Simulation {
    fn point_count(&self) -> usize {
        self.robot_point_count()
    }

    fn actuator_count(&self) -> usize {
        self.actuators().len()
    }

    fn actuator_corners(&self) -> Vec<[usize; 4]> {
        self.actuators().iter().map(|a| a.corners).collect()
    }

    fn actuator_axes(&self) -> Vec<ActuatorAxis> {
        self.actuators()
            .iter()
            .map(|a| match a.kind {
                VoxelType::HorizontalActuator => ActuatorAxis::Horizontal,
                _ => ActuatorAxis::Vertical,
            })
            .collect()
    }

    fn read_positions(&self, xs: &mut [f64], ys: &mut [f64]) {
        self.robot_positions(xs, ys);
    }

    fn set_action(&mut self, action: &[f64]) {
        // The runner always passes one value per actuator (it sizes the buffer from
        // `actuator_count`), so the length check cannot fail here.
        let result = Simulation::set_action(self, action);
        debug_assert!(result.is_ok(), "{result:?}");
    }

    fn step(&mut self) -> bool {
        Simulation::step(self).self_collision
    }
}

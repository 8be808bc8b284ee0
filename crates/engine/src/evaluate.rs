//! Evaluating genomes: a configuration's world, robot and controller put together once and
//! run as many episodes as asked, from any number of threads.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::config::{Config, ConfigError, ControllerKind};
use crate::control::telemetry::ActuatorAxis;
use crate::control::{ControlError, Controller, SnnController};
use crate::episode::{run_lanes, Bodies, EpisodeError, EpisodeOutcome, EpisodeRecord};
use crate::genome::{check_genome_length, GenomeError};
use crate::limits::MAX_GENOME_LEN;
use crate::physics::{Actuator, Batch, Simulation};
use crate::stored_scene::StoredScene;
use crate::world::{Model, VoxelType, WorldError};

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
    /// The configuration asks for a genome longer than [`MAX_GENOME_LEN`].
    #[error(
        "the genome would have {genes} genes ({determined_by}), more than the limit of \
         {MAX_GENOME_LEN} (limits::MAX_GENOME_LEN)"
    )]
    GenomeTooLong {
        /// Genes the configuration needs for this robot.
        genes: usize,
        /// Which settings determine that length.
        determined_by: String,
    },
}

/// A configuration ready to evaluate genomes: the world is built once and shared.
#[derive(Debug, Clone)]
pub struct Evaluator {
    config: Config,
    files: Arc<StoredScene>,
    model: Arc<Model>,
    corners: Vec<[usize; 4]>,
    point_count: usize,
    genome_len: usize,
}

impl Evaluator {
    /// Loads the configuration's world and robot and checks that a controller can be built.
    pub fn new(config: &Config) -> Result<Self, EvaluateError> {
        let files = StoredScene::read(&config.world, &config.robot)?;
        Self::from_files(config, files)
    }

    /// As [`Evaluator::new`], over world and robot files already read (a run's or a genome
    /// file's stored copies).
    pub fn from_files(config: &Config, files: StoredScene) -> Result<Self, EvaluateError> {
        config.validate("config")?;
        let at = (config.at[0] as i64, config.at[1] as i64);
        let scene = files.scene(at)?;
        let sim = Simulation::from_scene(&scene);
        if sim.actuators().is_empty() {
            return Err(EvaluateError::NoActuators {
                path: config.robot.clone(),
            });
        }
        let actuators = sim.actuators().len();
        let genome_len = config.genome_len(actuators)?;
        // Before a controller of that size is built.
        if genome_len > MAX_GENOME_LEN {
            return Err(EvaluateError::GenomeTooLong {
                genes: genome_len,
                determined_by: config.genome_length_basis(actuators)?,
            });
        }
        let corners = sim.actuators().iter().map(|a| a.corners).collect();
        let evaluator = Evaluator {
            config: config.clone(),
            files: Arc::new(files),
            model: sim.shared_model(),
            corners,
            point_count: sim.robot_point_count(),
            genome_len,
        };
        evaluator.controller()?;
        Ok(evaluator)
    }

    /// The world and robot files, as read when the evaluator was built.
    pub fn files(&self) -> &StoredScene {
        &self.files
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The built world.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// Per actuator, in action order, its corner point indices `[TL, TR, BL, BR]`.
    pub fn actuator_corners(&self) -> &[[usize; 4]] {
        &self.corners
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

    /// Refuses, before any episode runs, to keep `episodes` per-step records of this
    /// configuration's episodes at once when they would not fit in
    /// [`crate::limits::MAX_RECORD_MEMORY`].
    pub fn check_record_memory(&self, episodes: usize) -> Result<(), EvaluateError> {
        let controller = self.controller()?;
        let probe = controller.probe();
        Ok(self.config.episode_settings(true).check_record_memory(
            episodes,
            self.point_count,
            self.actuator_count(),
            probe.inputs_per_actuator,
            probe.neurons_per_actuator,
        )?)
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
        let outcome = self.run_lone(controller, genome, record, &mut |_, _| {}, None)?;
        Ok(outcome.expect("an episode without a cancel flag runs to its end"))
    }

    /// As [`Evaluator::evaluate_with`], giving up (`None`) within a step once `cancel` is
    /// set.
    pub fn evaluate_with_until(
        &self,
        controller: &mut dyn Controller,
        genome: &[f64],
        record: bool,
        cancel: &AtomicBool,
    ) -> Result<Option<EpisodeOutcome>, EvaluateError> {
        self.run_lone(controller, genome, record, &mut |_, _| {}, Some(cancel))
    }

    /// Runs one episode of `genome` with its record, shown to `observer` row by row as it
    /// grows ([`run_lanes`]).
    pub fn evaluate_observed(
        &self,
        genome: &[f64],
        observer: &mut dyn FnMut(&EpisodeRecord, usize),
    ) -> Result<EpisodeOutcome, EvaluateError> {
        let mut controller = self.controller()?;
        let outcome = self.run_lone(controller.as_mut(), genome, true, observer, None)?;
        Ok(outcome.expect("an episode without a cancel flag runs to its end"))
    }

    /// As [`Evaluator::evaluate_observed`], giving up (`None`) within a step once `cancel`
    /// is set.
    pub fn evaluate_observed_until(
        &self,
        genome: &[f64],
        observer: &mut dyn FnMut(&EpisodeRecord, usize),
        cancel: &AtomicBool,
    ) -> Result<Option<EpisodeOutcome>, EvaluateError> {
        let mut controller = self.controller()?;
        self.run_lone(controller.as_mut(), genome, true, observer, Some(cancel))
    }

    /// One episode of `genome` on a fresh world of this evaluator: a lockstep batch of one,
    /// which is what a [`Simulation`] steps.
    fn run_lone(
        &self,
        controller: &mut dyn Controller,
        genome: &[f64],
        record: bool,
        observer: &mut dyn FnMut(&EpisodeRecord, usize),
        cancel: Option<&AtomicBool>,
    ) -> Result<Option<EpisodeOutcome>, EvaluateError> {
        self.check_genome(genome)?;
        let mut world: Batch<1> = Batch::new(Arc::clone(&self.model));
        let settings = self.config.episode_settings(record);
        let outcomes = run_lanes(
            &mut world,
            &mut [controller],
            &[genome],
            &settings,
            &mut |_, record, rows| observer(record, rows),
            cancel,
        )?;
        Ok(outcomes.and_then(|mut outcomes| outcomes.pop()))
    }

    /// The fitness of `genome` (minimised; the worst value for a diverging episode).
    pub fn fitness(&self, genome: &[f64]) -> Result<f64, EvaluateError> {
        Ok(self.evaluate(genome, false)?.fitness)
    }

    /// Runs one episode of each genome, several worlds in lockstep ([`Batch`]) so the
    /// physics can use SIMD across them. Each outcome is bit for bit the one
    /// [`Evaluator::evaluate`] gives (without a record); outcomes come in `genomes` order.
    pub fn evaluate_lockstep(
        &self,
        genomes: &[&[f64]],
    ) -> Result<Vec<EpisodeOutcome>, EvaluateError> {
        let never = AtomicBool::new(false);
        Ok(self
            .evaluate_lockstep_until(genomes, &never)?
            .expect("never cancelled"))
    }

    /// As [`Evaluator::evaluate_lockstep`], giving up (`None`) soon after `cancel` is set.
    pub fn evaluate_lockstep_until(
        &self,
        genomes: &[&[f64]],
        cancel: &AtomicBool,
    ) -> Result<Option<Vec<EpisodeOutcome>>, EvaluateError> {
        let mut outcomes = Vec::with_capacity(genomes.len());
        let mut rest = genomes;
        while !rest.is_empty() {
            let (chunk, tail) = rest.split_at(lockstep_width(rest.len()));
            let done = match chunk.len() {
                MAX_LOCKSTEP_WIDTH => self.run_lockstep::<MAX_LOCKSTEP_WIDTH>(chunk, cancel)?,
                8 => self.run_lockstep::<8>(chunk, cancel)?,
                4 => self.run_lockstep::<4>(chunk, cancel)?,
                2 => self.run_lockstep::<2>(chunk, cancel)?,
                _ => self.run_lockstep::<1>(chunk, cancel)?,
            };
            let Some(done) = done else {
                return Ok(None);
            };
            outcomes.extend(done);
            rest = tail;
        }
        Ok(Some(outcomes))
    }

    /// The fitness of each genome as [`Evaluator::evaluate_lockstep`] scores them, or `None`
    /// if `cancel` was set before they were all done.
    pub fn fitness_lockstep(
        &self,
        genomes: &[&[f64]],
        cancel: &AtomicBool,
    ) -> Result<Option<Vec<f64>>, EvaluateError> {
        Ok(self
            .evaluate_lockstep_until(genomes, cancel)?
            .map(|outcomes| outcomes.into_iter().map(|o| o.fitness).collect()))
    }

    /// [`run_lanes`] for exactly `L` genomes at once, one per lane of a [`Batch`].
    fn run_lockstep<const L: usize>(
        &self,
        genomes: &[&[f64]],
        cancel: &AtomicBool,
    ) -> Result<Option<Vec<EpisodeOutcome>>, EvaluateError> {
        debug_assert_eq!(genomes.len(), L);
        for genome in genomes {
            self.check_genome(genome)?;
        }
        let mut batch: Batch<L> = Batch::new(Arc::clone(&self.model));
        let mut controllers = (0..L)
            .map(|_| self.controller())
            .collect::<Result<Vec<_>, _>>()?;
        let mut lanes: Vec<&mut (dyn Controller + Send)> =
            controllers.iter_mut().map(|c| c.as_mut()).collect();
        let settings = self.config.episode_settings(false);
        Ok(run_lanes(
            &mut batch,
            &mut lanes,
            genomes,
            &settings,
            &mut |_, _, _| {},
            Some(cancel),
        )?)
    }
}

/// The widest lockstep batch. Sixteen lanes are two AVX-512 registers per value: while one
/// half waits on the divider the other has work, and an episode costs ~8 % less than in
/// eight lanes.
pub const MAX_LOCKSTEP_WIDTH: usize = 16;

/// How many genomes to run in the next lockstep batch: the widest of 16, 8, 4, 2, 1 that
/// fits.
pub fn lockstep_width(remaining: usize) -> usize {
    match remaining {
        MAX_LOCKSTEP_WIDTH.. => MAX_LOCKSTEP_WIDTH,
        8..MAX_LOCKSTEP_WIDTH => 8,
        4..=7 => 4,
        2..=3 => 2,
        _ => 1,
    }
}

/// The lockstep batch as the episode loop sees it: lane by lane, the robot's points in
/// voxel units, as EvoGym's `object_pos_at_time(get_time())` reports them.
impl<const L: usize> Bodies for Batch<L> {
    fn lanes(&self) -> usize {
        L
    }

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
        self.actuators().iter().map(actuator_axis).collect()
    }

    fn read_positions(&self, lane: usize, xs: &mut [f64], ys: &mut [f64]) {
        self.robot_positions(lane, xs, ys);
    }

    fn set_action(&mut self, lane: usize, action: &[f64]) {
        self.set_lane_action(lane, action);
    }

    fn step(&mut self, self_collided: &mut [bool]) {
        self_collided.copy_from_slice(&Batch::step(self));
    }
}

/// Which edge pair an actuator drives.
fn actuator_axis(actuator: &Actuator) -> ActuatorAxis {
    match actuator.kind {
        VoxelType::HorizontalActuator => ActuatorAxis::Horizontal,
        _ => ActuatorAxis::Vertical,
    }
}

/// Splits `genomes` into lockstep batches for `threads` threads: one nearly equal share per
/// thread, each share cut into batches of 16, 8, 4, 2 and 1, so that the threads finish
/// together. The grouping changes no fitness (every lane is bit for bit a lone episode).
pub fn lockstep_chunks<'a>(genomes: &[&'a [f64]], threads: usize) -> Vec<Vec<&'a [f64]>> {
    let threads = threads.max(1);
    let mut chunks = Vec::new();
    let mut start = 0;
    for share in 0..threads {
        let end = genomes.len() * (share + 1) / threads;
        let mut rest = &genomes[start..end];
        while !rest.is_empty() {
            let (chunk, tail) = rest.split_at(lockstep_width(rest.len()));
            chunks.push(chunk.to_vec());
            rest = tail;
        }
        start = end;
    }
    chunks
}

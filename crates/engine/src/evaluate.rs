//! Evaluating genomes: a configuration's world, robot, controller and task put together
//! once, and run as many episodes as asked, from any number of threads, through one entry
//! ([`Evaluator::run`]: a [`Job`] in, one outcome per genome out).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::config::{Config, ConfigError, ControllerKind};
use crate::control::{ControlError, Controller, SnnController};
use crate::episode::{run_lanes, Bodies, EpisodeError, EpisodeOutcome, EpisodeRecord};
use crate::limits::MAX_GENOME_LEN;
use crate::physics::Lockstep;
use crate::stored_scene::StoredScene;
use crate::task::{PlatformTask, SuiteError, Task};
use crate::world::{Model, WorldError};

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
    /// The episode could not be run.
    #[error(transparent)]
    Episode(#[from] EpisodeError),
    /// The configuration's task cannot be built on its world for this robot.
    #[error(transparent)]
    Task(#[from] SuiteError),
    /// A thread pool could not be started.
    #[error("cannot start the thread pool: {0}")]
    Pool(String),
    /// The job's cancel flag was set: its episodes were given up.
    #[error("the evaluation was cancelled")]
    Cancelled,
    /// A job gave its own controller for more than one genome.
    #[error("a job with its own controller runs one genome, not {genomes}")]
    OneControllerManyGenomes {
        /// Genomes of the job.
        genomes: usize,
    },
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
    task: Arc<dyn Task>,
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
        let env = config.evogym_task();
        let scene = match env {
            Some(env) => files.task_scene(env)?,
            None => files.scene(at)?,
        };
        let world = Lockstep::new(Arc::new(Model::build(&scene)), 1);
        if world.actuators().is_empty() {
            return Err(EvaluateError::NoActuators {
                path: config.robot.clone(),
            });
        }
        let actuators = world.actuators().len();
        let genome_len = config.genome_len(actuators)?;
        // Before a controller of that size is built.
        if genome_len > MAX_GENOME_LEN {
            return Err(EvaluateError::GenomeTooLong {
                genes: genome_len,
                determined_by: config.genome_length_basis(actuators)?,
            });
        }
        let corners = world.actuator_corners();
        let point_count = world.point_count();
        let (mut xs, mut ys) = (vec![0.0; point_count], vec![0.0; point_count]);
        world.read_positions(0, &mut xs, &mut ys);
        let model = world.shared_model();
        let task: Arc<dyn Task> = match env {
            Some(env) => env.task(&model)?,
            None => Arc::new(PlatformTask::new(
                config.snn_input,
                config.fall_penalty,
                corners.clone(),
                (&xs, &ys),
            )),
        };
        let evaluator = Evaluator {
            config: config.clone(),
            files: Arc::new(files),
            model,
            corners,
            point_count,
            genome_len,
            task,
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
        Ok(self
            .config
            .check_genome_length(self.actuator_count(), genome)?)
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

    /// The task every episode of this configuration runs.
    pub fn task(&self) -> &Arc<dyn Task> {
        &self.task
    }

    /// Runs `job`: one episode per genome on a fresh world, several worlds in lockstep
    /// ([`Lockstep::plan`]) so that the physics can use SIMD across them, each outcome bit
    /// for bit the one the genome gets alone. Outcomes come in genome order. Once
    /// `job`'s cancel flag is set, the episodes in flight are given up within a step and
    /// the job ends with [`EvaluateError::Cancelled`].
    pub fn run(&self, job: Job<'_>) -> Result<Vec<EpisodeOutcome>, EvaluateError> {
        let Job {
            genomes,
            record,
            mut observer,
            controller,
            cancel,
        } = job;
        let genomes = genomes.as_slice();
        // A caller's own controller checks its genome itself when it is reset.
        if controller.is_none() {
            for genome in genomes.iter() {
                self.check_genome(genome)?;
            }
        }
        let settings = self.config.episode_settings(record);
        let mut no_observer = |_: usize, _: &EpisodeRecord, _: usize| {};
        let observer: &mut dyn FnMut(usize, &EpisodeRecord, usize) = match &mut observer {
            Some(observer) => *observer,
            None => &mut no_observer,
        };
        if let Some(controller) = controller {
            let [genome] = genomes else {
                return Err(EvaluateError::OneControllerManyGenomes {
                    genomes: genomes.len(),
                });
            };
            let mut world = Lockstep::new(Arc::clone(&self.model), 1);
            let outcomes = run_lanes(
                &mut world,
                &self.task,
                &mut [controller],
                &[genome],
                &settings,
                observer,
                cancel,
            )?;
            return outcomes.ok_or(EvaluateError::Cancelled);
        }
        let mut outcomes = Vec::with_capacity(genomes.len());
        for batch in Lockstep::plan(genomes.len(), 1) {
            let first = batch.start;
            let mut world = Lockstep::new(Arc::clone(&self.model), batch.len());
            let mut controllers = batch
                .clone()
                .map(|_| self.controller())
                .collect::<Result<Vec<_>, _>>()?;
            let mut lanes: Vec<&mut (dyn Controller + Send)> =
                controllers.iter_mut().map(|c| c.as_mut()).collect();
            let done = run_lanes(
                &mut world,
                &self.task,
                &mut lanes,
                &genomes[batch],
                &settings,
                &mut |lane, record, rows| observer(first + lane, record, rows),
                cancel,
            )?;
            outcomes.extend(done.ok_or(EvaluateError::Cancelled)?);
        }
        Ok(outcomes)
    }
}

/// The genomes of a [`Job`]: one, kept inline, or a caller's slice.
#[derive(Debug, Clone, Copy)]
enum Genomes<'a> {
    One([&'a [f64]; 1]),
    Many(&'a [&'a [f64]]),
}

impl<'a> Genomes<'a> {
    fn as_slice(&self) -> &[&'a [f64]] {
        match self {
            Genomes::One(one) => one,
            Genomes::Many(many) => many,
        }
    }
}

/// What hears a job's records grow: `(genome, record, rows complete)`.
pub type RecordObserver<'a> = dyn FnMut(usize, &EpisodeRecord, usize) + 'a;

/// What to evaluate and how: the genomes (one episode each), whether to keep each
/// episode's per-step record and show it to an observer while it grows, a controller the
/// caller keeps (to read its logs, or a lesioned one), and a flag that cancels the job.
/// Build it with [`Job::one`] or [`Job::many`] and the methods below, then give it to
/// [`Evaluator::run`].
pub struct Job<'a> {
    genomes: Genomes<'a>,
    record: bool,
    observer: Option<&'a mut RecordObserver<'a>>,
    controller: Option<&'a mut dyn Controller>,
    cancel: Option<&'a AtomicBool>,
}

impl std::fmt::Debug for Job<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Job")
            .field("genomes", &self.genomes.as_slice().len())
            .field("record", &self.record)
            .field("observed", &self.observer.is_some())
            .field("own_controller", &self.controller.is_some())
            .field("cancellable", &self.cancel.is_some())
            .finish()
    }
}

impl<'a> Job<'a> {
    /// One episode of `genome`.
    pub fn one(genome: &'a [f64]) -> Self {
        Self::with_genomes(Genomes::One([genome]))
    }

    /// One episode of each of `genomes`.
    pub fn many(genomes: &'a [&'a [f64]]) -> Self {
        Self::with_genomes(Genomes::Many(genomes))
    }

    fn with_genomes(genomes: Genomes<'a>) -> Self {
        Job {
            genomes,
            record: false,
            observer: None,
            controller: None,
            cancel: None,
        }
    }

    /// Keeps every episode's per-step record in its outcome.
    pub fn record(mut self) -> Self {
        self.record = true;
        self
    }

    /// Keeps the records and shows them to `observer` as they grow: `observer(genome,
    /// record, rows)` hears that the first `rows` rows of genome `genome`'s record are
    /// complete ([`run_lanes`]).
    pub fn observe(mut self, observer: &'a mut RecordObserver<'a>) -> Self {
        self.record = true;
        self.observer = Some(observer);
        self
    }

    /// Runs the (one) episode with `controller` instead of a fresh controller of the
    /// configured kind; it must drive this robot.
    pub fn controller(mut self, controller: &'a mut dyn Controller) -> Self {
        self.controller = Some(controller);
        self
    }

    /// Gives the job up within a step once `flag` is set.
    pub fn cancel(mut self, flag: &'a AtomicBool) -> Self {
        self.cancel = Some(flag);
        self
    }
}

/// Splits `genomes` into lockstep batches for `threads` threads ([`Lockstep::plan`]): one
/// nearly equal share per thread, each share cut into the widest batches, so that the
/// threads finish together. The grouping changes no fitness (every lane is bit for bit a
/// lone episode).
pub fn lockstep_chunks<'a>(genomes: &[&'a [f64]], threads: usize) -> Vec<Vec<&'a [f64]>> {
    Lockstep::plan(genomes.len(), threads)
        .into_iter()
        .map(|batch| genomes[batch].to_vec())
        .collect()
}

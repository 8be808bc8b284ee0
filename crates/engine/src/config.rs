//! The resolved configuration of a run, and the named presets (docs/control.md §12).
//!
//! Presets are data: `assets/presets/paper.json` and `assets/presets/exp-framework.json`,
//! embedded in the binary so `paper` and `exp-framework` resolve from any directory.
//!
//! A user file is a partial config laid over a preset: it may name its base with
//! `"preset": "exp-framework"` (default: `paper`), and every key it leaves out takes the
//! base's value. Nested sections (`homeostasis`, `optimizer`) merge key by key; every other
//! value, arrays included, replaces the base's. A key the presets do not have is an error.
//! Robot and world paths are kept as written (the presets' are relative to the project root).

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::control::snn::{Homeostasis, NetworkShape};
use crate::control::{
    ControlError, Controller, GenomeLengthMismatch, SineController, SnnController, SnnInput,
    SnnSettings,
};
use crate::episode::{EpisodeSettings, FallPenalty};
use crate::limits::{
    MAX_GENERATIONS, MAX_GENE_SCALE, MAX_HIDDEN_NEURONS, MAX_OPTIMIZER_MEMORY, MAX_POPULATIONS,
    MAX_STEPS, MIN_POPSIZE,
};
use crate::numeric::{bytes, Readable};
use crate::task::platform::PLATFORM_TASK;
use crate::task::suite::{self, Draws, EvoGymEnv, EVOGYM_WORLDS};

/// The `paper` preset, as shipped in `assets/presets/paper.json`.
pub const PAPER_PRESET_JSON: &str = include_str!("../../../assets/presets/paper.json");
/// The `exp-framework` preset (the published code's HEAD), `assets/presets/exp-framework.json`.
pub const EXP_FRAMEWORK_PRESET_JSON: &str =
    include_str!("../../../assets/presets/exp-framework.json");
/// Built-in presets by name.
pub const BUILTIN_PRESETS: [(&str, &str); 2] = [
    ("paper", PAPER_PRESET_JSON),
    ("exp-framework", EXP_FRAMEWORK_PRESET_JSON),
];
/// The base of a user file that names none.
pub const DEFAULT_BASE_PRESET: &str = "paper";

/// The published bound of every gene under `published_mod3` / `aligned`.
pub const PUBLISHED_GENE_BOUND: [f64; 2] = [-1e5, 1e5];
/// The published bound of the (intended) threshold genes.
pub const PUBLISHED_THRESHOLD_BOUND: [f64; 2] = [0.0, 2e5];

/// Which controller drives the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// One spiking network per actuator.
    Snn,
    /// Open-loop sine waves.
    Sine,
}

/// Spike decay of the output neuron (docs/control.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged, expecting = "expected \"same\" or a number")]
pub enum OutputSpikeDecay {
    /// Same as the hidden layers' `spike_decay` (the paper).
    Same(SameKeyword),
    /// A fixed value (HEAD: always 0.01).
    Fixed(f64),
}

/// The literal `"same"` of [`OutputSpikeDecay::Same`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SameKeyword {
    /// `"same"`.
    #[serde(rename = "same")]
    Same,
}

/// Which optimizer evolves the genomes (docs/optimizer.md): the optimizers' own kind.
pub use crate::optim::OptimizerKind;

/// Box constraints on the genes (docs/control.md §12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundsRule {
    /// Unbounded (the paper).
    None,
    /// HEAD's rule: every gene in [−1e5, 1e5], genes with `(i + 1) % 3 == 0` in [0, 2e5].
    /// Hits exactly the thresholds only for the 9-gene corners/`[2]` layout.
    PublishedMod3,
    /// The corrected rule: [0, 2e5] on exactly the threshold genes of the actual layout.
    Aligned,
}

/// The optimizer's initial mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "expected a number (every gene) or an array with one number per gene"
)]
pub enum InitialMean {
    /// The same value for every gene.
    Uniform(f64),
    /// One value per gene.
    PerGene(Vec<f64>),
}

/// The optimizer section of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizerConfig {
    /// Which optimizer.
    pub kind: OptimizerKind,
    /// Candidates per generation (λ).
    pub popsize: usize,
    /// Initial step size σ₀.
    pub sigma: f64,
    /// Initial mean.
    pub initial_mean: InitialMean,
    /// Gene bounds.
    pub bounds: BoundsRule,
    /// Independent populations, each seeded from (seed, population index).
    pub populations: usize,
    /// Generations per population.
    pub generations: usize,
    /// Base seed of the run.
    pub seed: u64,
    /// Pruning of unfit populations (docs/optimizer.md §8.3); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pruning: Option<PruningConfig>,
}

/// The pruning the paper proposes (docs/optimizer.md §8.3): once `after` generations are
/// complete, after every generation, each population whose best so far is not below
/// `threshold` continues from a copy of a fit population's optimizer state under a fresh
/// random stream.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PruningConfig {
    /// Generations complete before the first pruning (at least 1).
    pub after: usize,
    /// A population is fit when its best so far is below this fitness.
    pub threshold: f64,
}

impl PruningConfig {
    /// The defaults: from generation 30 on, threshold 50 (the paper's numbers).
    pub const DEFAULT: PruningConfig = PruningConfig {
        after: 30,
        threshold: 50.0,
    };
}

/// Every parameter of a run, fully resolved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The built-in preset this configuration starts from.
    pub preset: String,
    /// The EvoGym environment of the engine's suite the run's episodes are (`Walker-v0`:
    /// its world, placement, reward and episode length; fitness minus the episode's return),
    /// or none for the paper's platform task (`UbotPlatform-v0`) over `world`. A task sets
    /// `world` and `at` ([`Config::set_task`]); a config that names a task and another world
    /// or placement is refused. Left out of the JSON when none, so that a platform run's
    /// configuration reads and writes as before tasks existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<String>,
    /// Robot file (EvoGym JSON).
    pub robot: PathBuf,
    /// World file (EvoGym JSON).
    pub world: PathBuf,
    /// Placement of the robot's bounding box lower-left cell, voxels `[x, y]`.
    pub at: [usize; 2],
    /// Physics steps per episode.
    pub steps: usize,
    /// Which controller.
    pub controller: ControllerKind,
    /// SNN telemetry.
    pub snn_input: SnnInput,
    /// Feed scaled rather than raw inputs.
    pub scale_inputs: bool,
    /// Hidden layer sizes of every SNN.
    pub hidden_sizes: Vec<usize>,
    /// Control cadence k: one control update every k steps.
    pub control_every: usize,
    /// Spike decay of the hidden neurons (and of the output neuron with `same`).
    pub spike_decay: f64,
    /// Spike decay of the output neuron.
    pub output_spike_decay: OutputSpikeDecay,
    /// Centre of the sine controller's waves.
    pub sine_offset: f64,
    /// Fall penalty variant of the fitness.
    pub fall_penalty: FallPenalty,
    /// Optional duty-cycle homeostasis.
    pub homeostasis: Homeostasis,
    /// How the genomes are evolved.
    pub optimizer: OptimizerConfig,
}

/// Errors reading, merging or checking a configuration. `origin` names the source: a path,
/// or `preset <name>` for a built-in.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The text is not valid JSON (or not a valid config, when no single key is to blame).
    #[error("{origin}: {source}")]
    Parse {
        /// Where the text came from.
        origin: String,
        /// The parser's message.
        source: serde_json::Error,
    },
    /// A number is written `NaN` or `Infinity`, which JSON does not have.
    #[error("{origin}: {found}; every setting must be a finite number)")]
    NonFinite {
        /// Where the text came from.
        origin: String,
        /// The literal and where it stands.
        found: NonFiniteLiteral,
    },
    /// The top level (or a section) is not a JSON object.
    #[error("{origin}: `{key}` must be a JSON object")]
    NotAnObject {
        /// Where the text came from.
        origin: String,
        /// The key path (`<top level>` for the file itself).
        key: String,
    },
    /// A key that no configuration has.
    #[error("{origin}: unknown key `{key}` (known here: {known})")]
    UnknownKey {
        /// Where the text came from.
        origin: String,
        /// The key path, e.g. `optimizer.popsiz`.
        key: String,
        /// The keys allowed at that level.
        known: String,
    },
    /// A key whose value has the wrong type or spelling.
    #[error("{origin}: key `{key}`: {source}")]
    Value {
        /// Where the text came from.
        origin: String,
        /// The key path.
        key: String,
        /// The parser's message.
        source: serde_json::Error,
    },
    /// `preset` names no built-in preset.
    #[error("{origin}: unknown preset `{name}` (built-in: paper, exp-framework)")]
    UnknownPreset {
        /// Where the name came from.
        origin: String,
        /// The name.
        name: String,
    },
    /// A value that parses but cannot be used.
    #[error("{origin}: `{field}` {reason}")]
    Invalid {
        /// Where the config came from.
        origin: String,
        /// The key path.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// An initial mean array of the wrong length.
    #[error(
        "optimizer.initial_mean has {found} values but the genome has {expected} genes \
         ({determined_by})"
    )]
    InitialMeanLength {
        /// Genome length.
        expected: usize,
        /// Values given.
        found: usize,
        /// Which settings determine the genome length.
        determined_by: String,
    },
    /// The config does not fit the robot.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// A genome does not have the length the configuration requires.
    #[error("{0}")]
    GenomeLength(GenomeLengthMismatch),
}

impl Config {
    /// A built-in preset by name (`paper`, `exp-framework`).
    pub fn builtin(name: &str) -> Result<Self, ConfigError> {
        let origin = format!("preset {name}");
        let text = builtin_text(name).ok_or_else(|| ConfigError::UnknownPreset {
            origin: "preset name".into(),
            name: name.into(),
        })?;
        // Presets must be complete: parse them without any merging.
        let config: Config = serde_json::from_str(text).map_err(|source| ConfigError::Parse {
            origin: origin.clone(),
            source,
        })?;
        config.validate(&origin)?;
        Ok(config)
    }

    /// Resolves a `--preset` argument: a built-in name, or else a path to a config file.
    /// Built-in names win over files of the same name.
    pub fn from_preset_arg(preset: &str) -> Result<Self, ConfigError> {
        if builtin_text(preset).is_some() {
            Self::builtin(preset)
        } else if Path::new(preset).exists() {
            Self::load(Path::new(preset))
        } else {
            Err(ConfigError::UnknownPreset {
                origin: "--preset".to_owned(),
                name: format!("{preset}` and no such config file `{preset}"),
            })
        }
    }

    /// Reads a (partial) config file and lays it over its base preset.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json_str(&text, &path.display().to_string())
    }

    /// Parses a (partial) config text and lays it over its base preset; `origin` names the
    /// text in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let value = parse_json_strict(text).map_err(|source| match find_non_finite(text) {
            Some(found) => ConfigError::NonFinite {
                origin: origin.into(),
                found,
            },
            None => ConfigError::Parse {
                origin: origin.into(),
                source,
            },
        })?;
        Self::from_value(value, origin)
    }

    /// Lays a (partial) config given as JSON value over its base preset and checks it.
    pub fn from_value(value: Value, origin: &str) -> Result<Self, ConfigError> {
        let Value::Object(overrides) = value else {
            return Err(ConfigError::NotAnObject {
                origin: origin.into(),
                key: "<top level>".into(),
            });
        };
        let base_name = match overrides.get("preset") {
            None => DEFAULT_BASE_PRESET.to_string(),
            Some(Value::String(name)) => name.clone(),
            Some(other) => {
                return Err(ConfigError::Invalid {
                    origin: origin.into(),
                    field: "preset",
                    reason: format!("must be a preset name, found {other}"),
                })
            }
        };
        let base_text = builtin_text(&base_name).ok_or_else(|| ConfigError::UnknownPreset {
            origin: origin.into(),
            name: base_name.clone(),
        })?;
        let base: Value = serde_json::from_str(base_text).map_err(|source| ConfigError::Parse {
            origin: format!("preset {base_name}"),
            source,
        })?;
        // The keys a config may have come from the type itself (every optional section
        // filled in), not from the base preset's file, which leaves optional ones out.
        let schema = schema_of(&base, &base_name)?;
        let mut leaves = Vec::new();
        collect_leaves(&schema, &base, &overrides, "", origin, &mut leaves)?;
        let mut merged = base.clone();
        for (path, value) in &leaves {
            // An optional section the base lacks starts from its defaults, so that a file
            // may give only some of its keys.
            open_sections(&mut merged, &schema, path);
            set_path(&mut merged, path, value.clone());
        }
        // The path of the value that fails names the user's key (a base preset parses).
        let config: Config = serde_path_to_error::deserialize(merged).map_err(|error| {
            let key = error.path().to_string();
            let source = error.into_inner();
            if key == "." {
                ConfigError::Parse {
                    origin: origin.into(),
                    source,
                }
            } else {
                ConfigError::Value {
                    origin: origin.into(),
                    key,
                    source,
                }
            }
        })?;
        let mut config = config;
        if let Some(Value::String(task)) = overrides.get("task") {
            // The task's world, placement and length, but for what the file gives itself:
            // a shorter episode is kept, and a world or placement must be the task's own
            // (a stored configuration repeats them; `validate` refuses any other).
            let given = config.clone();
            config.set_task(task, origin)?;
            if overrides.contains_key("steps") {
                config.steps = given.steps;
            }
            if overrides.contains_key("world") {
                config.world = given.world;
            }
            if overrides.contains_key("at") {
                config.at = given.at;
            }
            let threshold_given = overrides
                .get("optimizer")
                .and_then(|optimizer| optimizer.get("pruning"))
                .and_then(|pruning| pruning.get("threshold"))
                .is_some();
            if config.optimizer.pruning.is_some() && !threshold_given {
                return Err(ConfigError::Invalid {
                    origin: origin.into(),
                    field: "optimizer.pruning.threshold",
                    reason: format!("{}", PruningOnTask(task)),
                });
            }
        }
        config.validate(origin)?;
        Ok(config)
    }

    /// Makes the run's episodes those of the task `name` (one of EvoGym's environments in the
    /// engine's suite, or `UbotPlatform-v0`, the paper's platform): the task's world (shipped
    /// in the binary, `worlds/evogym/`), the robot's placement and, for EvoGym's tasks, its
    /// episode length (gymnasium's `max_episode_steps`) and no fall penalty. Refuses, naming
    /// why, an unknown name and the environments that draw their world or goals for every
    /// episode (`Catcher-v0`, `BidirectionalWalker-v0`), which an evolution cannot run yet.
    pub fn set_task(&mut self, name: &str, origin: &str) -> Result<(), ConfigError> {
        if name == PLATFORM_TASK {
            self.task = None;
            self.world = PathBuf::from(PLATFORM_WORLD);
            self.at = PLATFORM_AT;
            return Ok(());
        }
        let env = evolvable_task(name, origin)?;
        self.task = Some(env.name.to_owned());
        self.world = task_world(env);
        self.at = [env.at.0 as usize, env.at.1 as usize];
        self.steps = env.max_episode_steps;
        self.fall_penalty = FallPenalty::None;
        Ok(())
    }

    /// The EvoGym environment the run's episodes are, if any ([`Config::task`]).
    pub fn evogym_task(&self) -> Option<&'static EvoGymEnv> {
        self.task.as_deref().and_then(|name| suite::find(name).ok())
    }

    /// The config as pretty JSON (every key present, so it reads back to the same config).
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("a Config always serialises")
    }

    /// Checks the values that parse but cannot be used; `origin` names the config in errors.
    pub fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let invalid = |field: &'static str, reason: String| ConfigError::Invalid {
            origin: origin.into(),
            field,
            reason,
        };
        if builtin_text(&self.preset).is_none() {
            return Err(ConfigError::UnknownPreset {
                origin: origin.into(),
                name: self.preset.clone(),
            });
        }
        if let Some(name) = &self.task {
            let env = evolvable_task(name, origin)?;
            let world = task_world(env);
            if self.world != world {
                return Err(invalid(
                    "world",
                    format!(
                        "is {}, but the task {name} runs on its own world ({}): with a task, \
                         leave the world out",
                        self.world.display(),
                        world.display()
                    ),
                ));
            }
            if self.at != [env.at.0 as usize, env.at.1 as usize] {
                return Err(invalid(
                    "at",
                    format!(
                        "is {:?}, but the task {name} places the robot at [{}, {}]: with a \
                         task, leave the placement out",
                        self.at, env.at.0, env.at.1
                    ),
                ));
            }
            if self.steps > env.max_episode_steps {
                return Err(invalid(
                    "steps",
                    format!(
                        "is {}, more than the {} steps of an episode of {name} (EvoGym's \
                         max_episode_steps)",
                        self.steps, env.max_episode_steps
                    ),
                ));
            }
            if self.fall_penalty != FallPenalty::None {
                return Err(invalid(
                    "fall_penalty",
                    format!(
                        "must be \"none\" with the task {name}, whose fitness is minus the \
                         episode's return"
                    ),
                ));
            }
        }
        if self.steps == 0 || self.steps > MAX_STEPS {
            return Err(invalid(
                "steps",
                format!(
                    "must be at least 1 (an episode of 0 steps makes no control update) and at \
                     most {MAX_STEPS} (limits::MAX_STEPS), found {}",
                    self.steps
                ),
            ));
        }
        if self.control_every == 0 {
            return Err(invalid("control_every", "must be at least 1".into()));
        }
        if let Some(layer) = self.hidden_sizes.iter().position(|&size| size == 0) {
            return Err(invalid(
                "hidden_sizes",
                format!("has an empty layer at index {layer}; sizes must be at least 1"),
            ));
        }
        let hidden_neurons = self
            .hidden_sizes
            .iter()
            .try_fold(0usize, |sum, &size| sum.checked_add(size))
            .filter(|&sum| sum <= MAX_HIDDEN_NEURONS);
        if hidden_neurons.is_none() {
            return Err(invalid(
                "hidden_sizes",
                format!(
                    "{:?} has more than {MAX_HIDDEN_NEURONS} hidden neurons per network \
                     (limits::MAX_HIDDEN_NEURONS)",
                    self.hidden_sizes
                ),
            ));
        }
        let unit = |value: f64| (0.0..=1.0).contains(&value);
        if !unit(self.spike_decay) {
            return Err(invalid(
                "spike_decay",
                format!("must lie in [0, 1], found {}", Readable(self.spike_decay)),
            ));
        }
        if !unit(self.output_decay()) {
            return Err(invalid(
                "output_spike_decay",
                format!(
                    "must be \"same\" or lie in [0, 1], found {}",
                    Readable(self.output_decay())
                ),
            ));
        }
        if !self.sine_offset.is_finite() {
            return Err(invalid("sine_offset", "must be finite".into()));
        }
        let homeostasis = &self.homeostasis;
        if homeostasis.window == 0 {
            return Err(invalid("homeostasis.window", "must be at least 1".into()));
        }
        let [low, high] = homeostasis.band;
        if !(unit(low) && unit(high) && low <= high) {
            return Err(invalid(
                "homeostasis.band",
                format!(
                    "must be [low, high] with 0 <= low <= high <= 1, found [{}, {}]",
                    Readable(low),
                    Readable(high)
                ),
            ));
        }
        if !(homeostasis.rate.is_finite() && homeostasis.rate >= 0.0) {
            return Err(invalid(
                "homeostasis.rate",
                format!(
                    "must be finite and non-negative, found {}",
                    Readable(homeostasis.rate)
                ),
            ));
        }
        let optimizer = &self.optimizer;
        if optimizer.popsize < MIN_POPSIZE {
            return Err(invalid(
                "optimizer.popsize",
                format!(
                    "must be at least {MIN_POPSIZE} (CMA-ES ranks two candidates or more), found {}",
                    optimizer.popsize
                ),
            ));
        }
        if !(optimizer.sigma > 0.0 && optimizer.sigma <= MAX_GENE_SCALE) {
            return Err(invalid(
                "optimizer.sigma",
                format!(
                    "must be positive and at most {} (limits::MAX_GENE_SCALE), found {}",
                    Readable(MAX_GENE_SCALE),
                    Readable(optimizer.sigma)
                ),
            ));
        }
        if optimizer.generations > MAX_GENERATIONS {
            return Err(invalid(
                "optimizer.generations",
                format!(
                    "must be at most {MAX_GENERATIONS} (limits::MAX_GENERATIONS), found {}",
                    optimizer.generations
                ),
            ));
        }
        if optimizer.populations == 0 || optimizer.populations > MAX_POPULATIONS {
            return Err(invalid(
                "optimizer.populations",
                format!(
                    "must be at least 1 and at most {MAX_POPULATIONS} \
                     (limits::MAX_POPULATIONS), found {}",
                    optimizer.populations
                ),
            ));
        }
        if let Some(pruning) = &optimizer.pruning {
            if pruning.after == 0 {
                return Err(invalid(
                    "optimizer.pruning.after",
                    "must be at least 1: pruning compares the populations' best so far, \
                     which exists only after a generation"
                        .into(),
                ));
            }
            if !pruning.threshold.is_finite() {
                return Err(invalid(
                    "optimizer.pruning.threshold",
                    format!("must be finite, found {}", Readable(pruning.threshold)),
                ));
            }
            if optimizer.populations < 2 {
                return Err(invalid(
                    "optimizer.pruning",
                    format!(
                        "needs at least 2 populations (one to prune, one to copy from), \
                         found {}",
                        optimizer.populations
                    ),
                ));
            }
        }
        let in_range = |value: &f64| value.abs() <= MAX_GENE_SCALE;
        let mean_in_range = match &optimizer.initial_mean {
            InitialMean::Uniform(value) => in_range(value),
            InitialMean::PerGene(values) => values.iter().all(in_range),
        };
        if !mean_in_range {
            return Err(invalid(
                "optimizer.initial_mean",
                format!(
                    "must be finite and at most {} in magnitude (limits::MAX_GENE_SCALE)",
                    Readable(MAX_GENE_SCALE)
                ),
            ));
        }
        Ok(())
    }

    /// Refuses, before any optimizer is built, a run whose `populations` optimizers on genomes
    /// of `genome_len` genes would need more than [`MAX_OPTIMIZER_MEMORY`] by estimate.
    pub fn check_optimizer_memory(
        &self,
        genome_len: usize,
        populations: usize,
    ) -> Result<(), ConfigError> {
        let optimizer = &self.optimizer;
        let one = |kind: OptimizerKind| match kind {
            OptimizerKind::Cma => crate::optim::cma::memory_estimate(genome_len, optimizer.popsize),
            OptimizerKind::SepCma => {
                crate::optim::sep_cma::memory_estimate(genome_len, optimizer.popsize)
            }
            // The parent, its mutant and their copies.
            OptimizerKind::Rmhc => (genome_len as u64).saturating_mul(4 * 8),
        };
        let total = |kind| one(kind).saturating_mul(populations as u64);
        let needed = total(optimizer.kind);
        if needed <= MAX_OPTIMIZER_MEMORY {
            return Ok(());
        }
        let separable = total(OptimizerKind::SepCma);
        let hint = if optimizer.kind == OptimizerKind::Cma && separable <= MAX_OPTIMIZER_MEMORY {
            format!(
                "; separable CMA-ES keeps no n x n matrix and would need about {} \
                 (--optimizer sep-cma)",
                bytes(separable)
            )
        } else {
            let fit = MAX_OPTIMIZER_MEMORY / one(optimizer.kind).max(1);
            if fit == 0 {
                "; even one optimizer of this size does not fit: use fewer genes or a \
                 smaller popsize"
                    .to_owned()
            } else {
                format!("; at most {fit} such optimizer(s) fit: use fewer populations")
            }
        };
        Err(ConfigError::Invalid {
            origin: "config".into(),
            field: "optimizer.kind",
            reason: format!(
                "= {}: {populations} optimizer(s) on {genome_len} genes with popsize {} would \
                 need about {}, more than the limit of {} (limits::MAX_OPTIMIZER_MEMORY){hint}",
                optimizer.kind.name(),
                optimizer.popsize,
                bytes(needed),
                bytes(MAX_OPTIMIZER_MEMORY)
            ),
        })
    }

    /// The output neuron's spike decay, `same` resolved.
    pub fn output_decay(&self) -> f64 {
        match self.output_spike_decay {
            OutputSpikeDecay::Same(_) => self.spike_decay,
            OutputSpikeDecay::Fixed(decay) => decay,
        }
    }

    /// The SNN settings of this config.
    pub fn snn_settings(&self) -> SnnSettings {
        SnnSettings {
            input: self.snn_input,
            scale_inputs: self.scale_inputs,
            hidden_sizes: self.hidden_sizes.clone(),
            hidden_decay: self.spike_decay,
            output_decay: self.output_decay(),
            homeostasis: self.homeostasis.clone(),
        }
    }

    /// The shape of every SNN for a robot with `actuator_count` actuators.
    pub fn network_shape(&self, actuator_count: usize) -> Result<NetworkShape, ControlError> {
        self.snn_settings().network_shape(actuator_count)
    }

    /// Genome length for a robot with `actuator_count` actuators, from the actual settings
    /// (HEAD computed it with hidden sizes `[2]` whatever they were; docs/control.md §14).
    pub fn genome_len(&self, actuator_count: usize) -> Result<usize, ControlError> {
        match self.controller {
            ControllerKind::Snn => Ok(self
                .network_shape(actuator_count)?
                .genome_len(actuator_count)),
            ControllerKind::Sine => Ok(crate::control::sine::GENES_PER_ACTUATOR * actuator_count),
        }
    }

    /// Which settings determine the genome length, in words (for error messages).
    pub fn genome_length_basis(&self, actuator_count: usize) -> Result<String, ControlError> {
        match self.controller {
            ControllerKind::Snn => Ok(GenomeLengthMismatch::snn_basis(
                actuator_count,
                self.snn_input,
                &self.network_shape(actuator_count)?,
            )),
            ControllerKind::Sine => Ok(GenomeLengthMismatch::sine_basis(actuator_count)),
        }
    }

    /// Checks that `genome` has the length this configuration requires for
    /// `actuator_count` actuators; the error names both lengths and the settings that
    /// determine the expected one.
    pub fn check_genome_length(
        &self,
        actuator_count: usize,
        genome: &[f64],
    ) -> Result<(), ConfigError> {
        let expected = self.genome_len(actuator_count)?;
        if genome.len() == expected {
            return Ok(());
        }
        Err(ConfigError::GenomeLength(GenomeLengthMismatch {
            expected,
            found: genome.len(),
            determined_by: self.genome_length_basis(actuator_count)?,
        }))
    }

    /// Builds the configured controller for a robot with `point_count` points and the given
    /// actuators (corner point indices `[TL, TR, BL, BR]`, action order).
    pub fn build_controller(
        &self,
        actuator_corners: &[[usize; 4]],
        point_count: usize,
    ) -> Result<Box<dyn Controller + Send>, ControlError> {
        Ok(match self.controller {
            ControllerKind::Snn => Box::new(SnnController::new(
                actuator_corners,
                point_count,
                self.snn_settings(),
            )?),
            ControllerKind::Sine => Box::new(SineController::new(
                actuator_corners.len(),
                self.sine_offset,
            )?),
        })
    }

    /// The episode settings of this config (its fall penalty belongs to its task).
    pub fn episode_settings(&self, record: bool) -> EpisodeSettings {
        EpisodeSettings {
            steps: self.steps,
            control_every: self.control_every,
            record,
        }
    }

    /// Per-gene `[lower, upper]` bounds for a robot with `actuator_count` actuators, or `None`
    /// when unbounded. Computed over the actual genome length (docs/control.md §14).
    pub fn gene_bounds(&self, actuator_count: usize) -> Result<Option<Vec<[f64; 2]>>, ConfigError> {
        let genome_len = self.genome_len(actuator_count)?;
        match self.optimizer.bounds {
            BoundsRule::None => Ok(None),
            BoundsRule::PublishedMod3 => Ok(Some(
                (0..genome_len)
                    .map(|gene| {
                        if (gene + 1).is_multiple_of(3) {
                            PUBLISHED_THRESHOLD_BOUND
                        } else {
                            PUBLISHED_GENE_BOUND
                        }
                    })
                    .collect(),
            )),
            BoundsRule::Aligned => {
                if self.controller != ControllerKind::Snn {
                    return Err(ConfigError::Invalid {
                        origin: "config".into(),
                        field: "optimizer.bounds",
                        reason: "= aligned bounds the SNN thresholds; the sine controller has none"
                            .into(),
                    });
                }
                let mut bounds = vec![PUBLISHED_GENE_BOUND; genome_len];
                for gene in self
                    .network_shape(actuator_count)?
                    .threshold_gene_indices(actuator_count)
                {
                    bounds[gene] = PUBLISHED_THRESHOLD_BOUND;
                }
                Ok(Some(bounds))
            }
        }
    }

    /// The optimizer's initial mean, one value per gene.
    pub fn initial_mean(&self, actuator_count: usize) -> Result<Vec<f64>, ConfigError> {
        let genome_len = self.genome_len(actuator_count)?;
        match &self.optimizer.initial_mean {
            InitialMean::Uniform(value) => Ok(vec![*value; genome_len]),
            InitialMean::PerGene(values) if values.len() == genome_len => Ok(values.clone()),
            InitialMean::PerGene(values) => Err(ConfigError::InitialMeanLength {
                expected: genome_len,
                found: values.len(),
                determined_by: self.genome_length_basis(actuator_count)?,
            }),
        }
    }
}

impl OptimizerKind {
    /// The name `--optimizer` takes.
    pub fn name(self) -> &'static str {
        match self {
            OptimizerKind::Cma => "cma",
            OptimizerKind::SepCma => "sep-cma",
            OptimizerKind::Rmhc => "rmhc",
        }
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ControllerKind::Snn => "snn",
            ControllerKind::Sine => "sine",
        })
    }
}

/// Why pruning on a task needs its threshold given: the default is the platform's.
pub struct PruningOnTask<'a>(pub &'a str);

impl fmt::Display for PruningOnTask<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "must be given to prune on {}: the default {} is a fitness of the platform \
             (100 − displacement), not of minus a return",
            self.0,
            Readable(PruningConfig::DEFAULT.threshold)
        )
    }
}

/// The paper's platform world and placement (`UbotPlatform-v0`, the presets' own).
const PLATFORM_WORLD: &str = "robots/platform.json";
const PLATFORM_AT: [usize; 2] = [3, 1];

/// Where a task's world is shipped (`worlds/evogym/<file>`, built into the binary).
fn task_world(env: &EvoGymEnv) -> PathBuf {
    Path::new(EVOGYM_WORLDS).join(env.world)
}

/// The environment `name` of the suite, if an evolution can run it.
fn evolvable_task(name: &str, origin: &str) -> Result<&'static EvoGymEnv, ConfigError> {
    let invalid = |reason: String| ConfigError::Invalid {
        origin: origin.into(),
        field: "task",
        reason,
    };
    let env = suite::find(name).map_err(|unknown| {
        invalid(format!(
            "{unknown} (and {PLATFORM_TASK}, the paper's platform)"
        ))
    })?;
    match env.draws {
        None => Ok(env),
        Some(Draws::AddedOffset(_)) => Err(invalid(format!(
            "{name} draws where its objects go for every episode from Python's random; \
             evolving on it is not supported yet (its Python environment runs it)"
        ))),
        Some(Draws::Goals(_)) => Err(invalid(format!(
            "{name} draws its goals for every episode from Python's random; evolving on it \
             is not supported yet (its Python environment runs it)"
        ))),
    }
}

fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN_PRESETS
        .iter()
        .find(|(preset, _)| *preset == name)
        .map(|(_, text)| *text)
}

/// Python's spellings of the non-finite floats, as its `json` module writes them.
const NON_FINITE_LITERALS: [&str; 3] = ["NaN", "-Infinity", "Infinity"];

/// A `NaN` or `Infinity` written where JSON needs a number: the literal, where it stands
/// and the key it is the value of (`genome[3]`, `optimizer.sigma`; empty when unknown).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NonFiniteLiteral {
    /// The literal as written.
    pub literal: String,
    /// Its line, from 1.
    pub line: usize,
    /// Its column (byte), from 1.
    pub column: usize,
    /// The key path it is the value of.
    pub key: String,
}

impl std::fmt::Display for NonFiniteLiteral {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} at line {} column {}",
            self.literal, self.line, self.column
        )?;
        if !self.key.is_empty() {
            write!(f, " (`{}`)", self.key)?;
        }
        f.write_str(" is not a JSON number (JSON has no NaN or infinity")
    }
}

/// The first `NaN`, `Infinity` or `-Infinity` written outside a string of `text`, with
/// the key it stands for, if any.
pub fn find_non_finite(text: &str) -> Option<NonFiniteLiteral> {
    // Outside strings, replace each non-finite literal by a marker string, so the text
    // parses and the marker's place names the key.
    let mut patched = String::with_capacity(text.len());
    let mut rest = text;
    let mut in_string = false;
    let mut first: Option<(usize, &str)> = None;
    while let Some(c) = rest.chars().next() {
        if in_string {
            if c == '\\' {
                let escaped = rest.chars().nth(1).map_or(0, char::len_utf8);
                patched.push_str(&rest[..1 + escaped]);
                rest = &rest[1 + escaped..];
                continue;
            }
            in_string = c != '"';
        } else if c == '"' {
            in_string = true;
        } else if let Some(literal) = NON_FINITE_LITERALS.iter().find(|l| rest.starts_with(**l)) {
            patched.push_str(&format!("\"\\u0000{literal}\""));
            first.get_or_insert((text.len() - rest.len(), literal));
            rest = &rest[literal.len()..];
            continue;
        }
        patched.push(c);
        rest = &rest[c.len_utf8()..];
    }
    let (offset, literal) = first?;
    let before = &text[..offset];
    let key = serde_json::from_str::<Value>(&patched)
        .ok()
        .and_then(|value| marker_path(&value, ""))
        .unwrap_or_default();
    Some(NonFiniteLiteral {
        literal: literal.to_owned(),
        line: before.matches('\n').count() + 1,
        column: before.len() - before.rfind('\n').map_or(0, |newline| newline + 1) + 1,
        key,
    })
}

/// The key path of the first marker string [`find_non_finite`] put into `value`.
fn marker_path(value: &Value, prefix: &str) -> Option<String> {
    match value {
        Value::String(text) if text.starts_with('\u{0}') => Some(prefix.to_owned()),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, item)| marker_path(item, &format!("{prefix}[{i}]"))),
        Value::Object(map) => map.iter().find_map(|(key, item)| {
            let path = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            marker_path(item, &path)
        }),
        _ => None,
    }
}

/// JSON text as a value, refusing an object that holds a key twice (which `serde_json` would
/// quietly resolve to the last one): a preset or genome file with a repeated key is a
/// mistake worth naming.
pub fn parse_json_strict(text: &str) -> Result<Value, serde_json::Error> {
    Ok(serde_json::from_str::<StrictValue>(text)?.0)
}

/// A JSON value read with duplicate keys refused.
struct StrictValue(Value);

impl<'de> serde::Deserialize<'de> for StrictValue {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = StrictValue;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON value")
            }
            fn visit_bool<E>(self, v: bool) -> Result<StrictValue, E> {
                Ok(StrictValue(Value::Bool(v)))
            }
            fn visit_i64<E>(self, v: i64) -> Result<StrictValue, E> {
                Ok(StrictValue(Value::from(v)))
            }
            fn visit_u64<E>(self, v: u64) -> Result<StrictValue, E> {
                Ok(StrictValue(Value::from(v)))
            }
            fn visit_f64<E>(self, v: f64) -> Result<StrictValue, E> {
                Ok(StrictValue(Value::from(v)))
            }
            fn visit_str<E>(self, v: &str) -> Result<StrictValue, E> {
                Ok(StrictValue(Value::String(v.to_owned())))
            }
            fn visit_string<E>(self, v: String) -> Result<StrictValue, E> {
                Ok(StrictValue(Value::String(v)))
            }
            fn visit_unit<E>(self) -> Result<StrictValue, E> {
                Ok(StrictValue(Value::Null))
            }
            fn visit_none<E>(self) -> Result<StrictValue, E> {
                Ok(StrictValue(Value::Null))
            }
            fn visit_some<D: serde::Deserializer<'de>>(
                self,
                d: D,
            ) -> Result<StrictValue, D::Error> {
                serde::Deserialize::deserialize(d)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<StrictValue, A::Error> {
                let mut items = Vec::new();
                while let Some(StrictValue(item)) = seq.next_element()? {
                    items.push(item);
                }
                Ok(StrictValue(Value::Array(items)))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<StrictValue, A::Error> {
                let mut object = Map::new();
                while let Some(key) = map.next_key::<String>()? {
                    if object.contains_key(&key) {
                        return Err(serde::de::Error::custom(format!(
                            "the key `{key}` appears twice in one object"
                        )));
                    }
                    let StrictValue(value) = map.next_value()?;
                    object.insert(key, value);
                }
                Ok(StrictValue(Value::Object(object)))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// Every key a configuration of base preset `name` (parsed as `base`) may hold, with its
/// base value: the base with each optional section present at its defaults. This is the
/// schema user keys are checked against; a new optional section is filled in here.
fn schema_of(base: &Value, name: &str) -> Result<Value, ConfigError> {
    let mut full: Config =
        serde_json::from_value(base.clone()).map_err(|source| ConfigError::Parse {
            origin: format!("preset {name}"),
            source,
        })?;
    full.optimizer.pruning.get_or_insert(PruningConfig::DEFAULT);
    full.task.get_or_insert_with(String::new);
    Ok(serde_json::to_value(&full).expect("a Config always serialises"))
}

/// Walks the user's keys against the `schema`, rejecting unknown keys and collecting the
/// values to set as (key path, value). Sections that are objects in the schema merge key by
/// key; an optional one (absent from the `base`) may also be `null`, which leaves it out.
fn collect_leaves(
    schema: &Value,
    base: &Value,
    overrides: &Map<String, Value>,
    prefix: &str,
    origin: &str,
    leaves: &mut Vec<(Vec<String>, Value)>,
) -> Result<(), ConfigError> {
    let Value::Object(schema_map) = schema else {
        return Err(ConfigError::NotAnObject {
            origin: origin.into(),
            key: prefix.into(),
        });
    };
    for (key, value) in overrides {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        let Some(schema_value) = schema_map.get(key) else {
            return Err(ConfigError::UnknownKey {
                origin: origin.into(),
                key: path,
                known: schema_map.keys().cloned().collect::<Vec<_>>().join(", "),
            });
        };
        let base_value = base.get(key).unwrap_or(&Value::Null);
        let optional = base.get(key).is_none_or(Value::is_null);
        match (schema_value, value) {
            // `{}` for an optional section: present, at its defaults.
            (Value::Object(_), Value::Object(section)) if optional && section.is_empty() => leaves
                .push((
                    path.split('.').map(str::to_string).collect(),
                    schema_value.clone(),
                )),
            (Value::Object(_), Value::Object(section)) => {
                collect_leaves(schema_value, base_value, section, &path, origin, leaves)?
            }
            (Value::Object(_), Value::Null) if optional => {
                leaves.push((path.split('.').map(str::to_string).collect(), Value::Null))
            }
            (Value::Object(_), _) => {
                return Err(ConfigError::NotAnObject {
                    origin: origin.into(),
                    key: path,
                })
            }
            _ => leaves.push((path.split('.').map(str::to_string).collect(), value.clone())),
        }
    }
    Ok(())
}

/// Puts into `target` every section on the way to `path` that it lacks (or holds as `null`)
/// and `schema` has, at the schema's (default) value.
fn open_sections(target: &mut Value, schema: &Value, path: &[String]) {
    let (mut slot, mut known) = (target, schema);
    for key in &path[..path.len().saturating_sub(1)] {
        let Some(section) = known.get(key.as_str()) else {
            return;
        };
        if slot.get(key.as_str()).is_none_or(Value::is_null) {
            slot[key.as_str()] = section.clone();
        }
        slot = &mut slot[key.as_str()];
        known = section;
    }
}

fn set_path(target: &mut Value, path: &[String], value: Value) {
    let mut slot = target;
    for key in path {
        slot = &mut slot[key.as_str()];
    }
    *slot = value;
}

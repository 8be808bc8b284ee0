//! What `evolve` and `study` share: the flags that shape a run's configuration over its
//! preset, the thread count, and quoting a command for the user to run again.

use std::path::PathBuf;

use anyhow::bail;
use clap::{Args, ValueEnum};

use spikewalk_engine::config::{Config, OptimizerKind, PruningConfig, PruningOnTask};

/// The flags laid over a preset's configuration (all but the seed, which `evolve` takes
/// as `--seed` and `study` as `--seeds`).
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Robot file (EvoGym JSON) [default: the preset's, robots/ubot.json].
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// World file (EvoGym JSON) [default: the preset's, robots/platform.json].
    #[arg(long, value_name = "FILE", conflicts_with = "task")]
    pub world: Option<PathBuf>,
    /// The task the episodes are: one of EvoGym's environments (Walker-v0, Jumper-v0,
    /// Carrier-v0, ...; an unknown name lists them) with its world, placement, reward and
    /// episode length, the fitness minus the episode's return; or UbotPlatform-v0, the
    /// paper's platform (the presets' default). Replaces the config's world and placement.
    #[arg(long, value_name = "NAME")]
    pub task: Option<String>,
    /// Independent populations N, each seeded from (seed, population index).
    #[arg(long, value_name = "N")]
    pub populations: Option<usize>,
    /// Generations per population, at most 1000000. When a run or study is continued it may
    /// be more than the stored one, to extend it.
    #[arg(long, value_name = "G")]
    pub generations: Option<usize>,
    /// Candidates per generation (CMA-ES popsize, at least 2; the hill climber evaluates
    /// one per generation).
    #[arg(long, value_name = "L")]
    pub popsize: Option<usize>,
    /// Initial step size sigma (> 0, at most 1e30); for the hill climber, the spread of
    /// initial and resampled genes.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub sigma: Option<f64>,
    /// Optimizer [default: the preset's; paper: cma]. Full CMA-ES keeps n x n matrices for
    /// n genes: a run whose optimizers would need more than 4 GiB is refused before it
    /// starts (sep-cma keeps vectors only).
    #[arg(long, value_enum, value_name = "NAME")]
    pub optimizer: Option<OptimizerArg>,
    /// Episode length in physics steps, 1 to 1000000000 [default: the preset's, 1000].
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Prune as the paper proposes: once --prune-after generations are complete, after
    /// every generation, each population whose best so far is not below --prune-threshold
    /// continues from a copy of the fittest population's optimizer (round-robin over the
    /// fit ones when several are pruned) under a fresh random stream. Needs 2 or more
    /// populations; refused with --population-index (it couples the populations).
    #[arg(long)]
    pub prune: bool,
    /// Generations complete before pruning starts (implies --prune) [default: 30].
    #[arg(long, value_name = "G")]
    pub prune_after: Option<usize>,
    /// A population is fit when its best so far is below this (implies --prune)
    /// [default: 50].
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub prune_threshold: Option<f64>,
}

/// `--optimizer` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OptimizerArg {
    /// Full CMA-ES (the paper).
    Cma,
    /// Separable CMA-ES (the published code's HEAD).
    SepCma,
    /// Random-mutation hill climber.
    Rmhc,
}

impl From<OptimizerArg> for OptimizerKind {
    fn from(arg: OptimizerArg) -> Self {
        match arg {
            OptimizerArg::Cma => OptimizerKind::Cma,
            OptimizerArg::SepCma => OptimizerKind::SepCma,
            OptimizerArg::Rmhc => OptimizerKind::Rmhc,
        }
    }
}

impl ConfigArgs {
    /// Lays the flags over `config` (not checked but for the task's name: the caller
    /// validates once it has set everything). A task comes first, so that `--steps` may
    /// shorten its episodes.
    pub fn apply(&self, config: &mut Config) -> anyhow::Result<()> {
        if let Some(task) = &self.task {
            config.set_task(task, "--task")?;
        }
        if let Some(robot) = &self.robot {
            config.robot = robot.clone();
        }
        if let Some(world) = &self.world {
            config.world = world.clone();
        }
        if let Some(steps) = self.steps {
            config.steps = steps;
        }
        let optimizer = &mut config.optimizer;
        if let Some(populations) = self.populations {
            optimizer.populations = populations;
        }
        if let Some(generations) = self.generations {
            optimizer.generations = generations;
        }
        if let Some(popsize) = self.popsize {
            optimizer.popsize = popsize;
        }
        if let Some(sigma) = self.sigma {
            optimizer.sigma = sigma;
        }
        if let Some(kind) = self.optimizer {
            optimizer.kind = kind.into();
        }
        if self.prune || self.prune_after.is_some() || self.prune_threshold.is_some() {
            if let (Some(task), None, None) = (
                &config.task,
                self.prune_threshold,
                &config.optimizer.pruning,
            ) {
                bail!("--prune-threshold {}", PruningOnTask(task));
            }
            let optimizer = &mut config.optimizer;
            let pruning = optimizer.pruning.get_or_insert(PruningConfig::DEFAULT);
            if let Some(after) = self.prune_after {
                pruning.after = after;
            }
            if let Some(threshold) = self.prune_threshold {
                pruning.threshold = threshold;
            }
        }
        Ok(())
    }
}

/// The threads of `--threads`: at least 1, by default all cores, and never more than the
/// cores (a note says so), since more could not run at once.
pub fn thread_count(requested: Option<usize>) -> anyhow::Result<usize> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match requested {
        Some(0) => bail!("--threads must be at least 1"),
        Some(threads) if threads > cores => {
            eprintln!("note: --threads {threads} is more than the {cores} cores; using {cores}");
            Ok(cores)
        }
        Some(threads) => Ok(threads),
        None => Ok(cores),
    }
}

/// The program's path as the user ran it (for commands printed to run again), as one
/// shell word.
pub fn program_name() -> String {
    std::env::args_os()
        .next()
        .map_or_else(|| "spikewalk".into(), |name| shell_quote_os(&name))
}

/// `word` as one shell word, whatever its bytes: a path that is not UTF-8 is written in
/// ANSI-C quoting (`$'\xNN'`, which bash and zsh read back to the same bytes), so that a
/// printed command runs as it stands.
pub fn shell_quote_os(word: &std::ffi::OsStr) -> String {
    if let Some(text) = word.to_str() {
        return shell_quote(text);
    }
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let mut quoted = String::from("$'");
        for &byte in word.as_bytes() {
            match byte {
                b'\'' => quoted.push_str("\\'"),
                b'\\' => quoted.push_str("\\\\"),
                0x20..=0x7e => quoted.push(byte as char),
                _ => quoted.push_str(&format!("\\x{byte:02x}")),
            }
        }
        quoted.push('\'');
        quoted
    }
    #[cfg(not(unix))]
    shell_quote(&word.to_string_lossy())
}

/// `text` as one shell word.
pub fn shell_quote(text: &str) -> String {
    let plain = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+=:,@".contains(c));
    if plain {
        text.to_owned()
    } else {
        format!("'{}'", text.replace('\'', r"'\''"))
    }
}

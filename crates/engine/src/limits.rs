//! Every limit spikewalk puts on its input, in one place (docs/cli.md §12 lists them).
//!
//! Each is far above what the paper's experiment needs and below what would overflow a
//! counter or exhaust a machine; a value beyond one is refused before any work, with a
//! message that names the limit. Evaluation threads have no constant: `evolve` uses at most
//! the cores and the evaluations of one generation, since more cannot run at once.
//!
//! The physics' own limits (world size, steps) live in `spikewalk_physics::limits` and are
//! re-exported here, so that this module lists every limit.

pub use spikewalk_physics::limits::{
    MAX_LISTED_STEP_RANGES, MAX_MOVING_OBJECT_VOXELS, MAX_STEPS, MAX_WORLD_SIDE,
};

/// Most generations of one evolution run (1e6: days of computing for one population of the
/// paper's size, docs/performance.md §6).
pub const MAX_GENERATIONS: usize = 1_000_000;

/// Most populations of one run (1e5: thousands of times the paper's 30; every population
/// is a row of every generation's summary, a file, and its own optimizer).
pub const MAX_POPULATIONS: usize = 100_000;

/// Most base seeds of one study or optimizer benchmark (1e4: each seed is a whole run).
pub const MAX_SEEDS: usize = 10_000;

/// Fewest candidates per generation (`--popsize`): CMA-ES ranks at least two.
pub const MIN_POPSIZE: usize = 2;

/// Largest initial step size sigma and largest |initial mean|: samples stay far below the
/// optimizers' bound of 1e32 on every gene.
pub const MAX_GENE_SCALE: f64 = 1e30;

/// Most hidden neurons of one network, all hidden layers together (the paper uses 2).
pub const MAX_HIDDEN_NEURONS: usize = 1_000;

/// Most genes of one genome (8 MB of genes; the paper's genome has 72).
pub const MAX_GENOME_LEN: usize = 1_000_000;

/// Most memory the optimizers of one process may need, by estimate (full CMA-ES keeps
/// several n x n matrices per population, n the genome length): 4 GiB.
pub const MAX_OPTIMIZER_MEMORY: u64 = 4 << 30;

/// Most memory the per-step episode records one command keeps at once may need (a replay's
/// one, a lesion study's intact and lesioned ones): 4 GiB.
pub const MAX_RECORD_MEMORY: u64 = 4 << 30;

/// Most cells (populations x generations) of the best-so-far table a figure or a study
/// table is drawn from: 2e7, 320 MB (a run of 1,000 populations over 20,000 generations).
pub const MAX_HISTORY_CELLS: usize = 20_000_000;

/// Most memory the spiking networks' logs of one `run --log-csv` episode may take (they are
/// written in the published layout, a column per control update, so they are kept until
/// the episode ends): 1 GiB, e.g. the paper's Ubot over 10^8 steps. Evolution, replays and
/// lesion studies keep no logs.
pub const MAX_LOG_MEMORY: u64 = 1 << 30;

//! Evolution runs (docs/optimizer.md §8): many independent populations of CMA-ES,
//! Sep-CMA-ES or a hill climber over the controller genome, evaluated in parallel,
//! reproducible from one seed and resumable from a checkpoint.
//!
//! - [`driver`]: [`Evolution`], the generation loop over all populations.
//! - [`observer`]: what a run reports while it runs ([`EvolutionObserver`]); the library
//!   never prints.
//! - [`outputs`]: the run directory's files and how they are written.
//! - [`checkpoint`]: the state a resumed run continues from.
//! - [`identity`]: the digest that tells one run's files from another's.
//! - [`lock`]: the file locks that keep two processes from writing one run.
//! - [`merge`](mod@merge): the run-level files rebuilt from one-population tasks.
//!
//! ```no_run
//! use std::sync::atomic::AtomicBool;
//! use spikewalk_engine::config::Config;
//! use spikewalk_engine::evolve::{Evolution, EvolutionSettings, NoObserver};
//!
//! let mut config = Config::builtin("paper").unwrap();
//! config.optimizer.populations = 2;
//! config.optimizer.generations = 5;
//! let settings = EvolutionSettings { config, out_dir: "runs/demo".into(), population_index: None, threads: 2, program: Default::default() };
//! let outcome = Evolution::create(settings).unwrap().run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
//! println!("best fitness {:?}", outcome.best.map(|b| b.fitness));
//! ```

pub mod checkpoint;
pub mod driver;
mod error;
pub mod identity;
pub mod lock;
pub mod merge;
pub mod observer;
pub mod outputs;

pub use driver::{population_seed, pruning_seed, Evolution, EvolutionSettings};
pub use error::EvolveError;
pub use merge::{merge, MergeReport};
pub use observer::{
    BestRecord, EvaluationProgress, EventLevel, EvolutionObserver, FitnessStats, GenerationReport,
    NoObserver, PopulationReport, PruneRecord, RunEvent, RunOutcome, RunStart, RunStatus,
};
pub use outputs::{Manifest, OutputLayout, Program};

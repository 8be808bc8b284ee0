//! Evolution runs (docs/optimizer.md §8): many independent populations of CMA-ES,
//! Sep-CMA-ES or a hill climber over the controller genome, evaluated in parallel,
//! reproducible from one seed and resumable from a checkpoint.
//!
//! - [`driver`]: [`Evolution`], the generation loop over all populations.
//! - [`settings`]: what a run is asked to do ([`EvolutionSettings`]).
//! - [`population`](mod@population): one population and its optimizer.
//! - [`pruning`]: the paper's pruning of unfit populations.
//! - [`observer`]: what a run reports while it runs ([`EvolutionObserver`]); the library
//!   never prints.
//!
//! The run directory's files (manifest, CSVs, checkpoint, locks, merge) are
//! [`crate::runs`]'s; the types a run reports that its files also keep are re-exported
//! here.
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

pub mod driver;
mod error;
pub mod observer;
mod population;
pub mod pruning;
pub mod settings;

pub use crate::runs::{population_seed, Manifest, Program};
pub use driver::Evolution;
pub use error::EvolveError;
pub use observer::{
    BestRecord, EvaluationProgress, EventLevel, EvolutionObserver, FitnessStats, GenerationReport,
    NoObserver, PopulationReport, PruneRecord, RunEvent, RunOutcome, RunStart, RunStatus,
};
pub use pruning::pruning_seed;
pub use settings::EvolutionSettings;

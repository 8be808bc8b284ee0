//! The run directory and every file spikewalk keeps (docs/runs.md): one module that lays the
//! files out, writes them atomically, reads them back checked, locks the directory, and
//! merges one-population tasks. The evolution driver ([`crate::evolve`]), studies, lesion
//! studies, figures, the command line and the Python package all go through it.
//!
//! ```text
//! DIR/manifest.json      resolved config, seeds, version, git revision, status, sessions
//! DIR/run_<i>.csv        per population, the published layout: generation,best_fitness,best_so_far,weight0..
//! DIR/summary.csv        generation,population,best,mean,median,worst,best_so_far,sigma
//! DIR/best.json          the best genome so far, as a genome file
//! DIR/checkpoint         optimizer states and generators (JSON), the commit point of a generation
//! ```
//!
//! A run of one population out of N (`--population-index I`) writes `DIR/run_<I>.csv` and
//! keeps its own manifest, summary, best genome and checkpoint in `DIR/population_<I>/`, so
//! that many tasks can share one directory; [`merge`](merge::merge) then builds the
//! top-level files.
//!
//! - [`layout`]: the file names and where a task's files go.
//! - [`atomic`]: whole files replaced atomically (temporary file, sync, rename).
//! - [`rows`]: the CSVs, written and read through the `csv` crate as typed rows.
//! - [`manifest`], [`checkpoint`], [`records`]: the JSON files and what they hold.
//! - [`writer`]: a run directory opened by one process to create or continue a run.
//! - [`lock`]: the file locks that keep two processes from writing one run.
//! - [`identity`]: the digest that tells one run's files from another's, and the seeds.
//! - [`merge`](mod@merge): the run-level files rebuilt from one-population tasks.
//! - [`history`]: a run's fitness over generations, read back from `summary.csv`.
//! - [`genome_source`]: a genome and the configuration it runs under, from a genome file,
//!   a run's CSV or a preset, as `run`, `replay`, `lesion` and Python resolve them.
//! - [`time`]: dates as the files write them.

pub mod atomic;
pub mod checkpoint;
mod error;
pub mod genome_file;
pub mod genome_source;
pub mod history;
pub mod identity;
pub mod layout;
pub mod lock;
pub mod manifest;
pub mod merge;
pub mod records;
pub mod rows;
pub mod time;
pub mod writer;

pub use atomic::{write_atomic, write_atomic_with, PartialFile};
pub use error::RunError;
pub use identity::population_seed;
pub use layout::RunLayout;
pub use manifest::{Manifest, Program};
pub use merge::{merge, MergeReport};
pub use records::{BestRecord, PruneRecord, RunStatus};

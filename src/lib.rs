//! spikewalk: evolutionary soft robotics on an EvoGym-identical voxel physics engine.
//!
//! The library is the engine: worlds, physics, controllers, episodes, optimizers,
//! evolution runs, studies over seeds and the lesion study; it never prints, reads the
//! environment or exits.
//! The `spikewalk` binary (`src/main.rs`, `src/cli/`) parses arguments and calls it.
//!
//! Cargo features: `viz` adds the Rerun recordings ([`viz`], [`replay`] and the recording
//! observers), `plot` the figures of run and lesion directories, `cli` the command line
//! (which needs both).
//! All are on by default; `--no-default-features` builds the engine alone.

pub mod bench;
pub mod config;
pub mod control;
pub mod episode;
pub mod evaluate;
pub mod evolve;
pub mod genome;
pub mod history;
pub mod lesion;
pub mod limits;
pub mod numeric;
pub mod optim;
pub mod physics;
#[cfg(feature = "plot")]
pub mod plot;
#[cfg(feature = "viz")]
pub mod replay;
pub mod step_ranges;
pub mod study;
pub mod trace;
#[cfg(feature = "viz")]
pub mod viz;
pub mod world;

/// The crate's version, as recorded in run manifests.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit this build was made from, if git could tell (see `build.rs`).
pub fn git_revision() -> Option<&'static str> {
    let revision = env!("SPIKEWALK_GIT_REVISION");
    (!revision.is_empty()).then_some(revision)
}

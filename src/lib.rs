//! spikewalk: evolutionary soft robotics on an EvoGym-identical voxel physics engine.
//!
//! The library does the work; the binary (`main.rs`) only parses arguments and calls
//! [`cli::run()`]. The core modules never print, read the environment or exit.

pub mod bench;
pub mod cli;
pub mod config;
pub mod control;
pub mod episode;
pub mod evaluate;
pub mod evolve;
pub mod genome;
pub mod lesion;
pub mod numeric;
pub mod optim;
pub mod physics;
pub mod replay;
pub mod trace;
pub mod viz;
pub mod world;

/// The crate's version, as recorded in run manifests.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit this build was made from, if git could tell (see `build.rs`).
pub fn git_revision() -> Option<&'static str> {
    let revision = env!("SPIKEWALK_GIT_REVISION");
    (!revision.is_empty()).then_some(revision)
}

//! spikewalk's engine: spiking controllers on EvoGym's physics, episodes, evaluation,
//! optimizers, evolution runs, studies over seeds and the lesion study. It never prints,
//! reads the environment or exits; the `spikewalk` command line and the Python package call
//! it. Rerun recordings (`spikewalk-viz`) and figures (`spikewalk-plot`) are crates above it.
//!
//! The physics below it is the `spikewalk-physics` crate, re-exported as [`physics`] (with
//! [`world`], [`step_ranges`] and [`trace`] at the top level as well), so a user of the
//! engine needs no second dependency.

pub mod bench;
pub mod config;
pub mod control;
pub mod episode;
pub mod evaluate;
pub mod evolve;
pub mod lesion;
pub mod limits;
pub mod numeric;
pub mod optim;
pub mod runs;
pub mod stored_scene;
pub mod study;
pub mod task;

pub use spikewalk_physics as physics;
pub use spikewalk_physics::{step_ranges, trace, world};

/// The engine's version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

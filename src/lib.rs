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
pub mod genome;
pub mod lesion;
pub mod numeric;
pub mod optim;
pub mod physics;
pub mod replay;
pub mod trace;
pub mod viz;
pub mod world;

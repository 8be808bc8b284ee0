//! Command-line interface: one file per subcommand, each turning arguments into a config
//! and calling the library.

use clap::{Parser, Subcommand};

pub mod trace;

/// spikewalk: simulate, evolve and record voxel soft robots, bit-identical to EvoGym.
#[derive(Debug, Parser)]
#[command(name = "spikewalk", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Drive a robot with a table of actions and write its trajectory (EvoGym's layout).
    Trace(trace::TraceArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Trace(args) => trace::run(args),
    }
}

//! Command-line interface: one file per subcommand, each turning arguments into a config
//! and calling the library.

use clap::{Parser, Subcommand};

pub mod optbench;

/// spikewalk: simulate, evolve and record voxel soft robots, bit-identical to EvoGym.
#[derive(Debug, Parser)]
#[command(name = "spikewalk", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the optimizer acceptance protocol (CMA-ES on a test function over several seeds).
    Optbench(optbench::Args),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Optbench(args) => optbench::run(args),
    }
}

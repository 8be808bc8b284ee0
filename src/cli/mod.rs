//! Command-line interface: one file per subcommand, each turning arguments into a config
//! and calling the library.

use clap::{Parser, Subcommand};

/// spikewalk: simulate, evolve and record voxel soft robots, bit-identical to EvoGym.
#[derive(Debug, Parser)]
#[command(name = "spikewalk", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {}
}

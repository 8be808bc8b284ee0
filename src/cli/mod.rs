//! Command-line interface: one file per subcommand, each turning arguments into a config
//! and calling the library.

use clap::{Parser, Subcommand};

pub mod bench;
pub mod evolve;
pub mod lesion;
pub mod merge;
pub mod optbench;
mod progress;
pub mod replay;
pub mod run;
pub mod trace;
pub mod viz_args;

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
    /// Evaluate one genome under a preset and print its fitness.
    Run(run::RunArgs),
    /// Evolve controllers: many CMA-ES populations in parallel, reproducible and resumable.
    Evolve(evolve::EvolveArgs),
    /// Rebuild summary.csv, best.json and manifest.json from --population-index tasks.
    Merge(merge::MergeArgs),
    /// Replay a genome, or chosen generations of a run, into a Rerun recording.
    Replay(replay::ReplayArgs),
    /// Measure the simulator's and the evaluation pipeline's speed on this machine.
    Bench(bench::BenchArgs),
    /// Run the optimizer acceptance protocol (CMA-ES on a test function over several seeds).
    Optbench(optbench::Args),
    /// Silence each actuator's network in turn and measure how the others change
    /// (morphological communication), plus transfer entropy between the intact networks.
    Lesion(lesion::LesionArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Trace(args) => trace::run(args),
        Command::Run(args) => run::run(args),
        Command::Optbench(args) => optbench::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Replay(args) => replay::run(args),
        Command::Lesion(args) => lesion::run(args),
        Command::Evolve(args) => evolve::run(args),
        Command::Merge(args) => merge::run(args),
    }
}

/// A run stopped by Ctrl-C; the message says how to resume it.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Interrupted {
    /// What is complete and the command that continues it.
    pub message: String,
}

/// The exit status for a failed command: 130 (as for SIGINT) after an interrupt, else 1.
pub fn exit_code(error: &anyhow::Error) -> u8 {
    if error.is::<Interrupted>() {
        130
    } else {
        1
    }
}

/// The one line printed for a failed command: the error and those of its causes that its
/// message does not already include (library errors often quote their source).
pub fn error_line(error: &anyhow::Error) -> String {
    let mut line = error.to_string();
    for cause in error.chain().skip(1) {
        let cause = cause.to_string();
        if !line.contains(&cause) {
            line.push_str(": ");
            line.push_str(&cause);
        }
    }
    line
}

/// Installs the two-stage Ctrl-C handler of the long-running commands: the first Ctrl-C
/// raises the returned flag (the command stops at its next safe point, saying `first`),
/// a second one quits at once with status 130.
pub fn install_interrupt_handler(
    first: &'static str,
) -> anyhow::Result<std::sync::Arc<std::sync::atomic::AtomicBool>> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let cancel = std::sync::Arc::new(AtomicBool::new(false));
    let flag = std::sync::Arc::clone(&cancel);
    ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            eprintln!("\nsecond Ctrl-C: quitting at once");
            std::process::exit(130);
        }
        eprintln!("\nCtrl-C: {first} (Ctrl-C again to quit at once)");
    })
    .map_err(|e| anyhow::anyhow!("cannot install the Ctrl-C handler: {e}"))?;
    Ok(cancel)
}

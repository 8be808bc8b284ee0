//! Command-line interface: one file per subcommand, each turning arguments into a config
//! and calling the library.

use clap::{Parser, Subcommand};

use spikewalk_engine::step_ranges::StepRanges;

pub mod bench;
mod config_args;
pub mod evolve;
pub mod lesion;
pub mod merge;
pub mod optbench;
pub mod plot;
mod progress;
pub mod replay;
pub mod run;
pub mod signals;
pub mod study;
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
    /// Draw the figures of a run, study or lesion study directory as SVG and PNG.
    Plot(plot::PlotArgs),
    /// Evolve one preset over several seeds (each an ordinary run directory), resumably,
    /// and write the per-seed table and the figure of all seeds.
    Study(study::StudyArgs),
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
        Command::Plot(args) => plot::run(args),
        Command::Study(args) => study::run(args),
    }
}

/// This program as run manifests name it: the command line's version and the git commit
/// it was built from (`build.rs`; unknown without git).
pub fn program() -> spikewalk_engine::evolve::Program {
    let revision = env!("SPIKEWALK_GIT_REVISION");
    spikewalk_engine::evolve::Program {
        version: env!("CARGO_PKG_VERSION").to_owned(),
        git_revision: (!revision.is_empty()).then(|| revision.to_owned()),
    }
}

/// A command stopped by SIGINT (Ctrl-C) or SIGTERM; the message says what is complete and
/// how to continue.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Interrupted {
    /// What is complete and the command that continues it.
    pub message: String,
    /// The exit status: 128 + the signal's number (130 for SIGINT, 143 for SIGTERM).
    pub status: u8,
}

/// The exit status for a failed command: 128 + the signal after an interrupt, else 1.
pub fn exit_code(error: &anyhow::Error) -> u8 {
    error
        .downcast_ref::<Interrupted>()
        .map_or(1, |interrupted| interrupted.status)
}

/// The one line printed for a failed command: the error and those of its causes that its
/// message does not already include (library errors often quote their source). Control
/// characters a file put into a message (a NUL, a line break) are shown escaped, so the
/// line stays one printable line.
pub fn error_line(error: &anyhow::Error) -> String {
    let mut line = error.to_string();
    for cause in error.chain().skip(1) {
        let cause = cause.to_string();
        if !line.contains(&cause) {
            line.push_str(": ");
            line.push_str(&cause);
        }
    }
    printable(&line)
}

/// `text` with its control characters escaped (`\0`, `\n`, `\u{1b}`).
pub fn printable(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// The note for stderr when EvoGym's self-collision test aborted some of an episode's
/// `steps` steps, naming them; `None` when it never did.
pub fn self_collision_note(aborted: &StepRanges, steps: usize) -> Option<String> {
    (!aborted.is_empty()).then(|| {
        format!(
            "note: EvoGym's self-collision test aborted {} of {steps} steps (t -> t + 1 for \
             t = {aborted}); the robot does not move in such a step, as in EvoGym",
            aborted.count()
        )
    })
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use super::Cli;

    #[test]
    fn error_lines_escape_control_characters() {
        let error = anyhow::anyhow!("bad header `t,a\0b`\nsecond line");
        assert_eq!(
            super::error_line(&error),
            "bad header `t,a\\0b`\\nsecond line"
        );
    }

    #[test]
    fn the_command_line_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn every_subcommand_and_flag_has_help_text() {
        let cli = Cli::command();
        for command in cli.get_subcommands() {
            let name = command.get_name();
            assert!(command.get_about().is_some(), "{name} has no about text");
            for arg in command.get_arguments() {
                assert!(
                    arg.get_help()
                        .is_some_and(|h| !h.to_string().trim().is_empty()),
                    "{name} --{} has no help text",
                    arg.get_id()
                );
            }
        }
    }
}

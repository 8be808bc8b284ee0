//! `spikewalk study`: one preset evolved over several seeds, each seed an ordinary run
//! directory in the study directory, then one table of the per-seed numbers and the figure
//! of all seeds together. Re-running the same command continues the study.

use std::path::PathBuf;

use clap::Args;

use super::config_args::{program_name, shell_quote_os, thread_count, ConfigArgs};
use super::progress::stderr_observer;
use super::signals::StopRequests;
use spikewalk_engine::config::Config;
use spikewalk_engine::evolve::{RunOutcome, RunStatus};
use spikewalk_engine::study::{
    SeedStart, SeedState, Study, StudyObserver, StudyOutcome, StudySettings, TABLE_FILE,
};
use spikewalk_plot::{default_out_dir, plot_study};

/// Arguments of `spikewalk study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// Preset name (paper, exp-framework) or a config file; the other flags override it.
    /// The paper preset is the paper's whole experiment, 30 populations x 100 generations.
    #[arg(long, value_name = "NAME|FILE", default_value = "paper")]
    pub preset: String,
    /// The base seeds, comma-separated, one run each, run in this order (42,43,44).
    #[arg(long, value_name = "S,S,...", value_delimiter = ',', required = true)]
    pub seeds: Vec<u64>,
    /// Study directory: study.json, a run directory seed-<S>/ per seed, study.csv and
    /// figures/. Running the same command again continues the study in it.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The flags laid over the preset (the same as evolve's).
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Threads evaluating candidates [default: all cores]. Results do not depend on it.
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
}

/// Runs the command.
pub fn run(args: StudyArgs) -> anyhow::Result<()> {
    let threads = thread_count(args.threads)?;
    let mut config = Config::from_preset_arg(&args.preset)?;
    args.config.apply(&mut config)?;
    config.validate("command line")?;
    let stop = StopRequests::install("dropping the generation in flight")?;
    let study = Study::open(StudySettings {
        config,
        seeds: args.seeds.clone(),
        dir: args.out.clone(),
        threads,
        program: super::program(),
    })?;
    let mut progress = stderr_observer();
    let outcome = study.run(&mut SeedLines, progress.as_mut(), &stop.flag())?;
    let dir = args.out.display();
    let table = match outcome {
        StudyOutcome::Interrupted {
            seed,
            seeds_complete,
            run,
        } => {
            let detail = run.map_or_else(String::new, |run| {
                format!(
                    ", seed {seed} has {} of {} generations",
                    run.completed_generations, run.generations
                )
            });
            return Err(stop.interrupted(format!(
                "interrupted: {seeds_complete} of {} seeds are complete in {dir}{detail}; \
                 continue with the same command: {}",
                args.seeds.len(),
                same_command()
            )));
        }
        StudyOutcome::Complete { table } => table,
    };
    print!("{}", table.to_text());
    println!("table: {}", args.out.join(TABLE_FILE).display());
    let figures = plot_study(&args.out, &default_out_dir(&args.out))?;
    for file in figures {
        println!("figure: {}", file.display());
    }
    Ok(())
}

/// This process's command line, each word quoted for the shell.
fn same_command() -> String {
    std::iter::once(program_name())
        .chain(
            std::env::args_os()
                .skip(1)
                .map(|word| shell_quote_os(&word)),
        )
        .collect::<Vec<_>>()
        .join(" ")
}

/// One line on stderr before each seed and after each seed's run.
struct SeedLines;

impl StudyObserver for SeedLines {
    fn on_seed(&mut self, start: &SeedStart) {
        let plan = &start.plan;
        let what = match plan.state {
            SeedState::New => "evolving".to_owned(),
            SeedState::Unfinished {
                completed_generations,
            } => format!("continuing after generation {completed_generations} of"),
            SeedState::Finished => "complete, skipping".to_owned(),
        };
        eprintln!(
            "seed {} ({} of {}): {what} {}",
            plan.seed,
            start.index + 1,
            start.count,
            plan.dir.display()
        );
    }

    fn on_seed_finished(&mut self, start: &SeedStart, outcome: &RunOutcome) {
        if outcome.status != RunStatus::Complete {
            return;
        }
        if let Some(best) = &outcome.best {
            eprintln!(
                "seed {}: best fitness {} (population {}, generation {})",
                start.plan.seed, best.fitness, best.population, best.generation
            );
        }
    }
}

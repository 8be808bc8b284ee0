//! `spikewalk merge`: the run-level files rebuilt from `--population-index` tasks.

use std::path::PathBuf;

use anyhow::bail;
use clap::Args;

use spikewalk_engine::runs::merge;

/// Arguments of `spikewalk merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Run directory that the tasks (`evolve --population-index I --out DIR`) wrote into.
    /// Exits with status 1, listing what is missing, unless every population is complete.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

/// Runs the command.
pub fn run(args: MergeArgs) -> anyhow::Result<()> {
    let report = merge(&args.dir)?;
    let manifest = &report.manifest;
    let dir = args.dir.display();
    println!(
        "merged {} of {} populations into {dir}: summary.csv ({} rows), manifest.json ({}, \
         {} of {} generations complete in every population)",
        manifest.populations.len(),
        manifest.population_count,
        report.summary_rows,
        manifest.status,
        manifest.completed_generations,
        manifest.generations
    );
    match &report.best {
        Some(best) => {
            // On an EvoGym task the fitness is minus a return, not 100 − a displacement.
            let meaning = match &manifest.config.task {
                None => format!("displacement {} voxels", 100.0 - best.fitness),
                Some(task) => format!("return {} on {task}", -best.fitness),
            };
            println!(
                "best.json: fitness {} ({meaning}), population {}, generation {}",
                best.fitness, best.population, best.generation
            )
        }
        None => println!("best.json not written: no task has completed a generation yet"),
    }
    if report.is_complete() {
        return Ok(());
    }
    let mut problems = Vec::new();
    if !report.missing.is_empty() {
        let missing: Vec<String> = report.missing.iter().map(usize::to_string).collect();
        problems.push(format!(
            "population(s) {} have no task files (not started, or failed before their first \
             generation)",
            missing.join(", ")
        ));
    }
    for task in &report.unfinished {
        let error = task
            .error
            .as_ref()
            .map(|e| format!(": {e}"))
            .unwrap_or_default();
        problems.push(format!(
            "population {} is {} at {} of {} generations{error}",
            task.population, task.status, task.completed_generations, task.generations
        ));
    }
    bail!(
        "the run in {dir} is incomplete: {}; run those tasks (with --resume where they \
         started) and merge again",
        problems.join("; ")
    )
}

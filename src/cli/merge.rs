//! `spikewalk merge`: the run-level files rebuilt from `--population-index` tasks.

use std::path::PathBuf;

use clap::Args;

use spikewalk::evolve::merge;

/// Arguments of `spikewalk merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Run directory that the tasks (`evolve --population-index I --out DIR`) wrote into.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

/// Runs the command.
pub fn run(args: MergeArgs) -> anyhow::Result<()> {
    let report = merge(&args.dir)?;
    let manifest = &report.manifest;
    let dir = args.dir.display();
    println!(
        "merged {} of {} populations into {dir}: summary.csv ({} rows), manifest.json ({}, {} of {} generations)",
        manifest.populations.len(),
        manifest.population_count,
        report.summary_rows,
        manifest.status,
        manifest.completed_generations,
        manifest.generations
    );
    match &report.best {
        Some(best) => println!(
            "best.json: fitness {} (displacement {} voxels), population {}, generation {}",
            best.fitness,
            100.0 - best.fitness,
            best.population,
            best.generation
        ),
        None => println!("best.json not written: no task has completed a generation yet"),
    }
    if !report.missing.is_empty() {
        let missing: Vec<String> = report.missing.iter().map(usize::to_string).collect();
        println!(
            "missing populations (no population_<i>/ directory): {}",
            missing.join(", ")
        );
    }
    Ok(())
}

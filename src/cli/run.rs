//! `spikewalk run`: evaluate one genome and print its fitness.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;

use spikewalk_engine::config::Config;
use spikewalk_engine::control::snn::log_bytes;
use spikewalk_engine::episode::Termination;
use spikewalk_engine::evaluate::{Evaluator, Job};
use spikewalk_engine::limits::MAX_LOG_MEMORY;
use spikewalk_engine::numeric::{bytes as bytes_text, Readable};
use spikewalk_engine::runs::genome_source::{self, GenomeSource, ResolvedEvaluator};
use spikewalk_engine::runs::write_atomic_with;
use spikewalk_engine::stored_scene::StoredScene;

/// Arguments of `spikewalk run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Genome: a genome file (.json, as `evolve` writes) or a CSV in the published study's
    /// layout (generation,best_fitness,best_so_far,weight0..).
    #[arg(long, value_name = "FILE")]
    pub genome: PathBuf,
    /// Preset name (paper, exp-framework) or a config file. Default: the config stored in
    /// the genome file, or `paper` for a CSV.
    #[arg(long, value_name = "NAME|FILE")]
    pub preset: Option<String>,
    /// With a CSV genome: the row of this generation [default: the row with the lowest
    /// best_fitness].
    #[arg(long, value_name = "G")]
    pub generation: Option<usize>,
    /// Episode length in steps, 1 to 1000000000 [default: the config's, 1000].
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Write every neuron's level, spike and duty-cycle log in the published layout
    /// (SNN,layer,neuron,log,step0..), whose column stepN is the N-th control update, not
    /// the N-th physics step.
    #[arg(long, value_name = "FILE.csv")]
    pub log_csv: Option<PathBuf>,
}

/// Prints the notes of a resolved evaluator (stored robot or world files changed on disk
/// since) and hands the evaluator back.
fn with_notes(resolved: ResolvedEvaluator) -> Evaluator {
    for note in resolved.notes {
        eprintln!("note: {note}");
    }
    resolved.evaluator
}

/// The evaluator of `config` over `stored` when the config names those files, else over the
/// files on disk (the library's [`genome_source::evaluator_for`]), its notes printed.
pub fn evaluator_for(
    config: &Config,
    stored: Option<&StoredScene>,
    origin: &Path,
) -> anyhow::Result<Evaluator> {
    Ok(with_notes(genome_source::evaluator_for(
        config, stored, origin,
    )?))
}

/// The evaluator of a loaded genome, its length checked, its notes printed.
pub fn evaluator_of(loaded: &GenomeSource) -> anyhow::Result<Evaluator> {
    Ok(with_notes(loaded.evaluator()?))
}

/// Reads a genome (JSON genome file or published CSV) and resolves its configuration:
/// `preset` wins, then the file's own, then `paper` ([`GenomeSource::load`]).
pub fn load_genome(
    path: &Path,
    preset: Option<&str>,
    generation: Option<usize>,
) -> anyhow::Result<GenomeSource> {
    Ok(GenomeSource::load(path, preset, generation)?)
}

/// Refuses, before any work, an output file that cannot be written: a directory, or a
/// file in a directory that does not exist.
pub fn check_output_file(path: &Path, flag: &str) -> anyhow::Result<()> {
    if path.is_dir() {
        anyhow::bail!("{flag} {} is a directory, not a file", path.display());
    }
    let parent = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    if !parent.is_dir() {
        anyhow::bail!(
            "{flag} {}: the directory {} does not exist",
            path.display(),
            parent.display()
        );
    }
    Ok(())
}

/// Lays `--steps` over `config` and checks it against the limits.
pub fn set_steps(config: &mut Config, steps: Option<usize>) -> anyhow::Result<()> {
    if let Some(steps) = steps {
        config.steps = steps;
        config.validate("--steps")?;
    }
    Ok(())
}

/// Runs the command.
pub fn run(args: RunArgs) -> anyhow::Result<()> {
    let mut loaded = load_genome(&args.genome, args.preset.as_deref(), args.generation)?;
    set_steps(&mut loaded.config, args.steps)?;
    let evaluator = evaluator_of(&loaded)?;
    let genome = loaded.genome;
    let outcome = match &args.log_csv {
        Some(path) => {
            let mut controller = evaluator.snn_controller()?.with_context(|| {
                "--log-csv writes spiking-network logs, but this config uses the sine controller"
            })?;
            check_output_file(path, "--log-csv")?;
            // The published layout has a column per control update: the logs are kept to
            // the episode's end, so their size is refused up front beyond the limit.
            let episode = evaluator.config().episode_settings(false);
            let neurons = controller.shape().neurons_per_network();
            let bytes = log_bytes(
                evaluator.actuator_count(),
                neurons,
                episode.control_updates(),
            );
            if bytes > MAX_LOG_MEMORY {
                anyhow::bail!(
                    "--log-csv: the logs of {} control updates of {} networks of {neurons} \
                     neurons would take about {}, more than the limit of {} \
                     (limits::MAX_LOG_MEMORY); use fewer --steps",
                    episode.control_updates(),
                    evaluator.actuator_count(),
                    bytes_text(bytes),
                    bytes_text(MAX_LOG_MEMORY)
                );
            }
            controller.keep_logs();
            let outcome = evaluator
                .run(Job::one(&genome).controller(&mut controller))?
                .remove(0);
            write_atomic_with(path, |file| {
                controller
                    .write_logs_csv(file)
                    .map_err(std::io::Error::other)
            })?;
            outcome
        }
        None => evaluator.run(Job::one(&genome))?.remove(0),
    };
    println!("fitness {}", Readable(outcome.fitness));
    println!(
        "displacement {} voxels over {} steps ({} control updates{})",
        Readable(outcome.displacement),
        outcome.steps_taken,
        outcome.control_updates,
        if outcome.fall_penalty_applied {
            ", fall penalty applied"
        } else {
            ""
        }
    );
    if let Some(note) = super::self_collision_note(&outcome.self_collisions, outcome.steps_taken) {
        eprintln!("{note}");
    }
    if let Termination::NonFinitePosition { after_steps, point } = outcome.termination {
        println!(
            "diverged: point {point} became NaN or infinite after {after_steps} steps; \
             the episode scores the worst fitness"
        );
    }
    Ok(())
}

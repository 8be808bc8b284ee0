//! `spikewalk run`: evaluate one genome and print its fitness.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;

use spikewalk_engine::config::Config;
use spikewalk_engine::episode::Termination;
use spikewalk_engine::evaluate::{Evaluator, Job};
use spikewalk_engine::genome::{read_published_csv, CsvRow, GenomeFile};
use spikewalk_engine::numeric::Readable;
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

/// A genome and the configuration to run it under.
pub struct LoadedGenome {
    /// The configuration.
    pub config: Config,
    /// The genes.
    pub genome: Vec<f64>,
    /// The world and robot files stored with the genome (genome files of format 2).
    pub scene: Option<StoredScene>,
    /// Where the genome (and its config) came from, for messages.
    pub origin: PathBuf,
}

impl LoadedGenome {
    /// The evaluator of the genome: over the robot and world stored with it when its config
    /// names them (with a note for each file that has changed on disk since), else over
    /// the files the config names.
    pub fn evaluator(&self) -> anyhow::Result<Evaluator> {
        evaluator_for(&self.config, self.scene.as_ref(), &self.origin)
    }
}

/// The evaluator of `config`: over `stored` (the robot and world files a genome file or
/// run directory keeps) when the config names those files, else over the files on disk.
/// `origin` is where the config came from, named in notes and errors.
pub fn evaluator_for(
    config: &Config,
    stored: Option<&StoredScene>,
    origin: &Path,
) -> anyhow::Result<Evaluator> {
    if let Some(scene) = stored.filter(|s| s.names(&config.world, &config.robot)) {
        for change in scene.changes_on_disk() {
            eprintln!(
                "note: {change} since {} was written; using the copy stored in it",
                origin.display()
            );
        }
        return Ok(Evaluator::from_files(config, scene.clone())?);
    }
    Evaluator::new(config).with_context(|| {
        format!(
            "the world {} and robot {} named by the config of {} (paths relative to the \
             working directory)",
            config.world.display(),
            config.robot.display(),
            origin.display()
        )
    })
}

/// Reads a genome (JSON genome file or published CSV) and resolves its configuration:
/// `preset` wins, then the file's own, then `paper`.
pub fn load_genome(
    path: &Path,
    preset: Option<&str>,
    generation: Option<usize>,
) -> anyhow::Result<LoadedGenome> {
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let preset_config = preset.map(Config::from_preset_arg).transpose()?;
    if is_csv {
        let row = generation.map_or(CsvRow::Best, CsvRow::Generation);
        let csv = read_published_csv(path, row)?;
        let config = match preset_config {
            Some(config) => config,
            None => Config::builtin("paper")?,
        };
        return Ok(LoadedGenome {
            config,
            genome: csv.genome,
            scene: None,
            origin: match preset {
                Some(preset) => PathBuf::from(preset),
                None => PathBuf::from("preset paper"),
            },
        });
    }
    if generation.is_some() {
        anyhow::bail!(
            "--generation selects a row of a CSV genome; {} is a genome file",
            path.display()
        );
    }
    let file = GenomeFile::read(path)?;
    Ok(LoadedGenome {
        origin: match preset {
            Some(preset) => PathBuf::from(preset),
            None => path.to_path_buf(),
        },
        config: preset_config.unwrap_or(file.config),
        genome: file.genome,
        scene: file.scene,
    })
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
    let evaluator = loaded.evaluator()?;
    let genome = loaded.genome;
    evaluator.check_genome(&genome)?;
    let outcome = match &args.log_csv {
        Some(path) => {
            let mut controller = evaluator.snn_controller()?.with_context(|| {
                "--log-csv writes spiking-network logs, but this config uses the sine controller"
            })?;
            let outcome = evaluator
                .run(Job::one(&genome).controller(&mut controller))?
                .remove(0);
            let file = std::fs::File::create(path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            controller
                .write_logs_csv(std::io::BufWriter::new(file))
                .with_context(|| format!("cannot write {}", path.display()))?;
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

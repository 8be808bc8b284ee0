//! `spikewalk replay`: re-simulate a genome, or the best genomes of chosen generations of a
//! run, into a Rerun recording (one view per replay, in sync on the `step` timeline).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;

use super::run::{evaluator_for, load_genome, set_steps};
use super::signals::StopRequests;
use super::viz_args::{describe_sink, VizArgs};
use spikewalk_engine::config::Config;
use spikewalk_engine::numeric::Readable;
use spikewalk_engine::runs::genome_file::GenomeFile;
use spikewalk_engine::runs::genome_source;
use spikewalk_engine::runs::layout::{BEST_FILE, MANIFEST_FILE};
use spikewalk_engine::runs::Manifest;
use spikewalk_engine::stored_scene::StoredScene;
use spikewalk_viz::replay::{record_replay, ReplayRequest};
use spikewalk_viz::{paths, Recorder, RecorderOptions, VizMsg};

/// Arguments of `spikewalk replay`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["genome", "run"])))]
pub struct ReplayArgs {
    /// A genome file (.json, as `evolve` writes best.json) or a published-layout CSV.
    #[arg(long, value_name = "FILE")]
    pub genome: Option<PathBuf>,
    /// A run directory of `spikewalk evolve`: replay the best genome of each generation
    /// listed in --generations.
    #[arg(long, value_name = "DIR")]
    pub run: Option<PathBuf>,
    /// With --run: comma-separated generations (0-based, as in run_<i>.csv) and/or `best`
    /// (the run's best.json), e.g. `0,10,50,best`.
    // The text is `--help`'s, where `run_<i>.csv` names files, not HTML.
    #[allow(rustdoc::invalid_html_tags)]
    #[arg(
        long,
        value_name = "LIST|best",
        default_value = "best",
        requires = "run"
    )]
    pub generations: String,
    /// Preset name or config file [default: the genome file's or the run's config].
    #[arg(long, value_name = "NAME|FILE")]
    pub preset: Option<String>,
    /// Episode length in steps, 1 to 1000000000 [default: the config's]. A replay keeps the
    /// episode's per-step record, which may take at most 4 GiB (about 6 million steps of
    /// the Ubot); longer ones are refused before anything is recorded.
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Log the per-step rows every K-th step only (spikes are always logged).
    #[arg(long, default_value_t = 1, value_name = "K")]
    pub every: u32,
    /// Where the recording goes [default: --save replay.rrd].
    #[command(flatten)]
    pub viz: VizArgs,
}

/// What to replay: the genome and the fitness it had when it was evaluated.
struct Selected {
    generation: u64,
    prefix: String,
    genome: Vec<f64>,
    evaluated_fitness: Option<f64>,
}

/// Runs the command.
pub fn run(args: ReplayArgs) -> anyhow::Result<()> {
    if args.every == 0 {
        bail!("--every must be at least 1");
    }
    // A bad drawing option is refused before any genome is read.
    args.viz.look.look()?;
    let (mut source, selected) = match (&args.genome, &args.run) {
        (Some(genome), None) => select_genome(genome, args.preset.as_deref())?,
        (None, Some(run)) => select_from_run(run, &args.generations, args.preset.as_deref())?,
        _ => bail!("give either --genome FILE or --run DIR"),
    };
    set_steps(&mut source.config, args.steps)?;
    let evaluator = evaluator_for(&source.config, source.scene.as_ref(), &source.origin)?;
    for replay in &selected {
        evaluator.check_genome(&replay.genome)?;
    }
    // The replays run one after the other, each with its record.
    evaluator.check_record_memory(1)?;
    // A changed episode length cannot reproduce the evaluated fitness: do not check it.
    let check_fitness = args.steps.is_none();

    let sink = args.viz.sink(Path::new("replay.rrd"));
    let mut options = RecorderOptions::new(format!("spikewalk replay {}", selected.len()), false);
    options.replays = selected.iter().map(|s| s.prefix.clone()).collect();
    options.look = args.viz.look.look()?;
    let recorder = Recorder::start(sink.clone(), options)?;
    let stop = StopRequests::install("closing the recording")?;
    let cancel = stop.flag();

    let sender = recorder.sender();
    let mut interrupted = None;
    let mut result = Ok(());
    for replay in &selected {
        let request = ReplayRequest {
            prefix: replay.prefix.clone(),
            generation: replay.generation,
            genome: replay.genome.clone(),
            evaluated_fitness: replay.evaluated_fitness.filter(|_| check_fitness),
        };
        // Progress, and the sign that the episode is under way.
        eprintln!(
            "{}: simulating {} steps",
            replay.prefix,
            evaluator.config().steps
        );
        match record_replay(&sender, &evaluator, &request, args.every, &cancel) {
            Ok(Some(outcome)) => {
                let check = match request.evaluated_fitness {
                    Some(f) if f.to_bits() == outcome.fitness.to_bits() => {
                        " (reproduces the evaluated fitness)"
                    }
                    Some(_) => " (WARNING: differs from the evaluated fitness)",
                    None => "",
                };
                println!(
                    "{}: fitness {} (displacement {} voxels){check}",
                    replay.prefix,
                    Readable(outcome.fitness),
                    Readable(outcome.displacement)
                );
                let note =
                    super::self_collision_note(&outcome.self_collisions, outcome.steps_taken);
                if let Some(note) = note {
                    eprintln!("{}: {note}", replay.prefix);
                }
            }
            Ok(None) => {
                interrupted = Some(replay.generation);
                break;
            }
            Err(error) => {
                result = Err(error);
                break;
            }
        }
    }
    if let Some(generation) = interrupted {
        let _ = sender.send(VizMsg::Interrupted {
            generation,
            step: None,
        });
    }
    drop(sender);
    let finished = recorder.finish();
    result?;
    finished?;
    if interrupted.is_some() {
        return Err(stop.interrupted(format!("interrupted; {}", describe_sink(&sink))));
    }
    println!("{}", describe_sink(&sink));
    Ok(())
}

/// The configuration of the replays and the robot and world stored with it.
struct Source {
    config: Config,
    scene: Option<StoredScene>,
    origin: PathBuf,
}

/// One genome file: its label is its generation if known, else `genome`.
fn select_genome(path: &Path, preset: Option<&str>) -> anyhow::Result<(Source, Vec<Selected>)> {
    let loaded = load_genome(path, preset, None)?;
    let (generation, fitness) = if path.extension().is_some_and(|e| e == "json") {
        let file = GenomeFile::read(path)?;
        (file.generation, file.fitness)
    } else {
        (None, None)
    };
    let label = generation.map_or("genome".to_owned(), |g| format!("gen{g:03}"));
    Ok((
        Source {
            config: loaded.config,
            scene: loaded.scene,
            origin: loaded.origin,
        },
        vec![Selected {
            generation: generation.unwrap_or(0) as u64,
            prefix: paths::replay_of_file(&label),
            genome: loaded.genome,
            evaluated_fitness: fitness,
        }],
    ))
}

/// The best genome of each listed generation of a run (over all populations), and/or the
/// run's best.json.
fn select_from_run(
    dir: &Path,
    list: &str,
    preset: Option<&str>,
) -> anyhow::Result<(Source, Vec<Selected>)> {
    let manifest_path = dir.join(MANIFEST_FILE);
    let manifest = Manifest::read(&manifest_path)
        .with_context(|| format!("{} is not a spikewalk evolve run", dir.display()))?;
    let source = Source {
        config: match preset {
            Some(preset) => Config::from_preset_arg(preset)?,
            None => manifest.config.clone(),
        },
        scene: Some(manifest.scene.clone()),
        origin: manifest_path,
    };
    let mut selected: Vec<Selected> = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let pick = if item == "best" {
            let file = GenomeFile::read(&dir.join(BEST_FILE))?;
            let generation = file.generation.unwrap_or(0) as u64;
            Selected {
                generation,
                prefix: paths::replay_of_file("best"),
                genome: file.genome,
                evaluated_fitness: file.fitness,
            }
        } else {
            let generation: usize = item.parse().with_context(|| {
                format!("--generations: {item:?} is neither a generation number nor `best`")
            })?;
            best_of_generation(dir, &manifest, generation)?
        };
        if !selected.iter().any(|s| s.prefix == pick.prefix) {
            selected.push(pick);
        }
    }
    if selected.is_empty() {
        bail!("--generations lists nothing to replay");
    }
    Ok((source, selected))
}

/// The best genome of `generation` over the run's populations
/// ([`genome_source::best_of_generation`]).
fn best_of_generation(
    dir: &Path,
    manifest: &Manifest,
    generation: usize,
) -> anyhow::Result<Selected> {
    let best = genome_source::best_of_generation(dir, manifest, generation)?;
    let best = best.with_context(|| {
        format!(
            "no population of {} has a row for generation {generation}",
            dir.display()
        )
    })?;
    Ok(Selected {
        generation: generation as u64,
        prefix: paths::replay_of_generation(generation as u64),
        genome: best.genome,
        evaluated_fitness: Some(best.fitness),
    })
}

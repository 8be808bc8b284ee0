//! `spikewalk evolve`: evolve controllers for a robot, many populations in parallel,
//! reproducibly and resumably.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::SystemTime;

use anyhow::{bail, Context};
use clap::Args;

use super::config_args::{program_name, shell_quote, shell_quote_os, thread_count, ConfigArgs};
use super::progress::stderr_observer;
use super::signals::StopRequests;
use super::viz_args::{describe_sink, VizArgs};
use spikewalk_engine::config::Config;
use spikewalk_engine::evolve::{Evolution, EvolutionSettings, RunOutcome, RunStatus};
use spikewalk_engine::numeric::Readable;
use spikewalk_engine::runs::layout::{BEST_FILE, MANIFEST_FILE, RECORDING_FILE};
use spikewalk_engine::runs::time::utc_dir_name;
use spikewalk_viz::evolution::RecordingObserver;
use spikewalk_viz::{Look, Recorder, RecorderOptions, Sink};

/// Populations of the bare `spikewalk evolve` (the paper: 30).
pub const QUICK_POPULATIONS: usize = 2;
/// Generations of the bare `spikewalk evolve` (the paper: 100).
pub const QUICK_GENERATIONS: usize = 20;
/// Where runs go without `--out`.
pub const RUNS_DIR: &str = "runs";
/// The link to the newest run in [`RUNS_DIR`].
pub const LATEST_LINK: &str = "latest";

/// Arguments of `spikewalk evolve`.
#[derive(Debug, Args)]
pub struct EvolveArgs {
    /// Preset name (paper, exp-framework) or a config file. Without it: the paper preset
    /// scaled down to 2 populations x 20 generations (unless --populations and
    /// --generations say otherwise), about 15-25 seconds on 2 cores.
    #[arg(long, value_name = "NAME|FILE")]
    pub preset: Option<String>,
    /// The flags laid over the preset.
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Base seed of the run [default: the preset's, 42].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Threads evaluating candidates [default: all cores]; more than the cores or than the
    /// candidates of a generation are not started, since they could not run at once.
    /// Results do not depend on it.
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
    /// Run directory [default: runs/<UTC date-time>, with runs/latest pointing at it; with
    /// --resume: runs/latest].
    // The text is `--help`'s, where `<UTC date-time>` is a placeholder, not HTML.
    #[allow(rustdoc::invalid_html_tags)]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run only population I of the N (same seed as in the full run), for one task of a job
    /// array; needs --out, shared by all tasks. Combine with `spikewalk merge DIR`.
    #[arg(long, value_name = "I")]
    pub population_index: Option<usize>,
    /// Continue the run in --out (or runs/latest) from its checkpoint; ends bit-identical
    /// to an uninterrupted run. Other flags must match the run's config.
    #[arg(long)]
    pub resume: bool,
    /// Also replay the best genome so far into the recording every M generations (the
    /// final best is always replayed).
    #[arg(long, value_name = "M")]
    pub replay_every: Option<usize>,
    /// Where the Rerun recording goes [default: DIR/recording.rrd].
    #[command(flatten)]
    pub viz: VizArgs,
}

impl EvolveArgs {
    /// Lays the flags over `config` and checks the result.
    fn apply(&self, config: &mut Config) -> anyhow::Result<()> {
        self.config.apply(config)?;
        if let Some(seed) = self.seed {
            config.optimizer.seed = seed;
        }
        config.validate("command line")?;
        Ok(())
    }
}

/// Runs the command.
pub fn run(args: EvolveArgs) -> anyhow::Result<()> {
    let threads = thread_count(args.threads)?;
    if args.replay_every == Some(0) {
        bail!("--replay-every must be at least 1");
    }
    let look = args.viz.look.look()?;
    let stop = StopRequests::install("dropping the generation in flight")?;
    // A viewer that cannot be reached is an error before any work; a file needs the run
    // directory, so it is opened once the run exists.
    let wants_viewer = args.viz.connect.is_some() || args.viz.spawn;
    let recorder = if wants_viewer {
        Some(start_recorder(
            args.viz.sink(Path::new("unused.rrd")),
            &look,
        )?)
    } else {
        None
    };
    let evolution = if args.resume {
        resume(&args, threads)?
    } else {
        create(&args, threads)?
    };
    for change in evolution.scene_changes() {
        eprintln!(
            "note: {change} since the run started; it continues with the copy kept in its \
             checkpoint"
        );
    }
    let task = evolution.config().task.clone();
    let sink = args
        .viz
        .sink(&recording_path(&evolution.state_dir(), args.resume));
    let cancel = stop.flag();
    let mut progress = stderr_observer();
    if matches!(sink, Sink::None) {
        // Nothing is recorded: no replays to compute, nothing to warn about.
        let outcome = evolution.run(progress.as_mut(), &cancel)?;
        return report(&outcome, &stop, task.as_deref());
    }
    let recorder = match recorder {
        Some(recorder) => recorder,
        None => start_recorder(sink.clone(), &look)?,
    };
    let mut observer = RecordingObserver::new(
        progress.as_mut(),
        recorder.sender(),
        evolution.evaluator().clone(),
        args.replay_every,
        Arc::clone(&cancel),
    );
    let outcome = evolution.run(&mut observer, &cancel);
    let recording_error = observer.into_error();
    let finished = recorder.finish();
    let outcome = outcome?;
    if let Some(error) = recording_error {
        eprintln!("warning: the recording is incomplete: {error}");
    }
    match finished {
        Ok(finished) if finished.dropped > 0 => eprintln!(
            "note: {} evolution summaries were dropped while the viewer was busy",
            finished.dropped
        ),
        Ok(_) => {}
        Err(error) => eprintln!("warning: the recording could not be finished: {error}"),
    }
    println!("{}", describe_sink(&sink));
    report(&outcome, &stop, task.as_deref())
}

/// Starts the recorder of an evolution run, its replays drawn with `look`.
fn start_recorder(sink: Sink, look: &Look) -> anyhow::Result<Recorder> {
    let mut options = RecorderOptions::new("spikewalk evolve", true);
    options.look = look.clone();
    Ok(Recorder::start(sink, options)?)
}

/// `DIR/recording.rrd` (a task's in its `population_<i>/`), or for a resumed run a new
/// `DIR/recording-resumed-N.rrd` so the earlier session's recording is kept.
fn recording_path(dir: &Path, resumed: bool) -> PathBuf {
    let first = dir.join(RECORDING_FILE);
    if !resumed || !first.exists() {
        return first;
    }
    (1..)
        .map(|n| dir.join(format!("recording-resumed-{n}.rrd")))
        .find(|path| !path.exists())
        .unwrap_or(first)
}

/// A new run, from the preset (or the quick default) and the flags.
fn create(args: &EvolveArgs, threads: usize) -> anyhow::Result<Evolution> {
    let mut config = match &args.preset {
        Some(preset) => Config::from_preset_arg(preset)?,
        None => Config::builtin("paper")?,
    };
    let quick = args.preset.is_none();
    if quick {
        config.optimizer.populations = QUICK_POPULATIONS;
        config.optimizer.generations = QUICK_GENERATIONS;
    }
    args.apply(&mut config)?;
    if quick && (args.config.populations.is_none() || args.config.generations.is_none()) {
        let optimizer = &config.optimizer;
        let duration = if (optimizer.populations, optimizer.generations)
            == (QUICK_POPULATIONS, QUICK_GENERATIONS)
        {
            ", about 15-25 seconds on 2 cores"
        } else {
            ""
        };
        let task = args
            .config
            .task
            .as_ref()
            .map(|task| format!(" --task {}", shell_quote(task)))
            .unwrap_or_default();
        println!(
            "quick run: the paper preset scaled down to {} populations x {} generations{duration} \
             (the paper evolves 30 x 100). The full study: spikewalk evolve{task} --populations \
             30 --generations 100",
            optimizer.populations, optimizer.generations
        );
    }
    let default_out = args.out.is_none();
    let out_dir = match &args.out {
        Some(out) => out.clone(),
        None if args.population_index.is_some() => bail!(
            "--population-index needs --out DIR: the directory every task of the run writes into"
        ),
        None => new_run_dir(Path::new(RUNS_DIR)),
    };
    let settings = EvolutionSettings {
        config,
        out_dir: out_dir.clone(),
        population_index: args.population_index,
        threads,
        program: super::program(),
    };
    refuse_to_overwrite_a_recording(args, &settings)?;
    let evolution = Evolution::create(settings)?;
    if default_out {
        link_latest(Path::new(RUNS_DIR), &out_dir);
    }
    Ok(evolution)
}

/// A new run must not overwrite a recording that a directory without a run holds (a
/// directory with a run is refused by `Evolution::create`, naming the run).
fn refuse_to_overwrite_a_recording(
    args: &EvolveArgs,
    settings: &EvolutionSettings,
) -> anyhow::Result<()> {
    let state_dir = settings.layout().state_dir();
    let recording = recording_path(&state_dir, false);
    let writes_file = matches!(
        args.viz.sink(&recording),
        Sink::File(_) | Sink::LiveAndFile(..)
    );
    if writes_file && recording.exists() && !state_dir.join(MANIFEST_FILE).exists() {
        bail!(
            "{} already exists and {} holds no run that it records; a new run would overwrite \
             it: move it away or choose another --out",
            recording.display(),
            state_dir.display()
        );
    }
    Ok(())
}

/// A resumed run: the checkpoint's config (or `--preset`'s) with the flags laid over it.
fn resume(args: &EvolveArgs, threads: usize) -> anyhow::Result<Evolution> {
    let out_dir = match &args.out {
        Some(out) => out.clone(),
        None => {
            let latest = Path::new(RUNS_DIR).join(LATEST_LINK);
            std::fs::canonicalize(&latest).with_context(|| {
                format!(
                    "--resume without --out continues {}, which does not exist",
                    latest.display()
                )
            })?
        }
    };
    let mut config = match &args.preset {
        Some(preset) => Config::from_preset_arg(preset)?,
        None => Evolution::stored_config(&out_dir, args.population_index)?,
    };
    args.apply(&mut config)?;
    Ok(Evolution::resume(EvolutionSettings {
        config,
        out_dir,
        population_index: args.population_index,
        threads,
        program: super::program(),
    })?)
}

/// `runs/<UTC date-time>`, with a numeric suffix if that name is taken.
fn new_run_dir(runs: &Path) -> PathBuf {
    let name = utc_dir_name(SystemTime::now());
    let mut dir = runs.join(&name);
    let mut suffix = 2;
    while dir.exists() {
        dir = runs.join(format!("{name}-{suffix}"));
        suffix += 1;
    }
    dir
}

/// Points `runs/latest` at `dir` (a relative symlink, replaced atomically). Best effort:
/// the run does not depend on it.
fn link_latest(runs: &Path, dir: &Path) {
    #[cfg(unix)]
    {
        let Some(name) = dir.file_name() else {
            return;
        };
        let temporary = runs.join(".latest.tmp");
        let _ = std::fs::remove_file(&temporary);
        let linked = std::os::unix::fs::symlink(name, &temporary)
            .and_then(|()| std::fs::rename(&temporary, runs.join(LATEST_LINK)));
        if let Err(error) = linked {
            eprintln!(
                "warning: cannot point {} at {}: {error}",
                runs.join(LATEST_LINK).display(),
                dir.display()
            );
        }
    }
    #[cfg(not(unix))]
    let _ = (runs, dir);
}

/// Prints the result, or turns an interrupt into an error that names the resume command.
/// On an EvoGym task (`evogym_task`) the best fitness is minus a return, not 100 − a displacement.
fn report(
    outcome: &RunOutcome,
    stop: &StopRequests,
    evogym_task: Option<&str>,
) -> anyhow::Result<()> {
    let dir = outcome.out_dir.display().to_string();
    let task = outcome
        .population_index
        .map(|index| format!(" --population-index {index}"))
        .unwrap_or_default();
    if outcome.status == RunStatus::Interrupted {
        return Err(stop.interrupted(format!(
            "interrupted: {} of {} generations are complete in {dir}; resume with: {} \
             evolve --resume --out {}{task}",
            outcome.completed_generations,
            outcome.generations,
            program_name(),
            shell_quote_os(outcome.out_dir.as_os_str())
        )));
    }
    let seconds = outcome.session_elapsed.as_secs_f64();
    println!(
        "done: {} generations complete in {dir} ({} evaluations in {:.1} s, {:.1}/s)",
        outcome.completed_generations,
        outcome.session_evaluations,
        seconds,
        outcome.session_evaluations as f64 / seconds.max(1e-9)
    );
    if let Some(best) = &outcome.best {
        let meaning = match evogym_task {
            None => format!("displacement {} voxels", Readable(100.0 - best.fitness)),
            Some(task) => format!("return {} on {task}", Readable(-best.fitness)),
        };
        println!(
            "best fitness {} ({meaning}), population {}, generation {}",
            Readable(best.fitness),
            best.population,
            best.generation
        );
    }
    let best_file = match outcome.population_index {
        Some(index) => outcome
            .out_dir
            .join(spikewalk_engine::runs::layout::task_dir_name(index))
            .join(BEST_FILE),
        None => outcome.out_dir.join(BEST_FILE),
    };
    println!(
        "replay it: spikewalk replay --genome {}",
        shell_quote_os(best_file.as_os_str())
    );
    if outcome.population_index.is_some() {
        println!(
            "when every task is done: spikewalk merge {}",
            shell_quote_os(outcome.out_dir.as_os_str())
        );
    }
    Ok(())
}

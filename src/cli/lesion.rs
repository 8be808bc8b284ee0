//! `spikewalk lesion`: silence each actuator's network in turn and write the influence
//! matrices, the transfer entropy between the intact networks and a summary.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::{Args, ValueEnum};

use super::run::{evaluator_of, load_genome, set_steps};
use super::signals::StopRequests;
use super::viz_args::LookArgs;
use spikewalk_engine::lesion::output::write_outputs;
use spikewalk_engine::lesion::study::actuator_label;
use spikewalk_engine::lesion::{
    check_study, run_lesion_study_until, LabelledMatrix, LesionMode, LesionSettings, LesionStudy,
    DEFAULT_VAN_ROSSUM_TAU,
};
use spikewalk_engine::numeric::Readable;
use spikewalk_viz::lesion::{record_study, replay_prefixes, Recorded};
use spikewalk_viz::{Recorder, RecorderOptions, Sink};

/// Arguments of `spikewalk lesion`.
#[derive(Debug, Args)]
pub struct LesionArgs {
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
    /// What the silenced actuator is held at: hold = the action its network commanded at the
    /// first control update (step 0), neutral = 1.0, no-spike = 0.6 (never spiking).
    #[arg(long, value_enum, default_value_t = ModeArg::Hold)]
    pub mode: ModeArg,
    /// Episode length in steps, 1 to 1000000000 [default: the config's, 1000]. The study keeps
    /// the per-step record of every episode (the intact one and one per actuator), which may
    /// take at most 4 GiB together (about 670000 steps of the Ubot); longer ones are
    /// refused before any episode runs.
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Time constant of the van Rossum spike distance, in control updates (any positive
    /// number; a huge one gives the long-time limit).
    #[arg(long, value_name = "UPDATES", default_value_t = DEFAULT_VAN_ROSSUM_TAU)]
    pub tau: f64,
    /// Output directory [default: runs/lesion-STEM-MODE, STEM the genome file name without
    /// its extension]; files of an earlier study there are replaced.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also record the study for the Rerun viewer into this .rrd file (open it with
    /// `rerun FILE.rrd`, from `pip install rerun-sdk==0.36.3`): every matrix as a labelled
    /// tensor and table, and the intact and lesioned episodes side by side.
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,
    /// Stream the recording to a running Rerun viewer [default URL:
    /// rerun+http://127.0.0.1:9876/proxy].
    #[arg(long, value_name = "URL", num_args = 0..=1, conflicts_with = "spawn")]
    pub connect: Option<Option<String>>,
    /// Start a Rerun viewer (`rerun` on PATH) and stream the recording to it.
    #[arg(long)]
    pub spawn: bool,
    /// How the replays are drawn (with --save, --connect or --spawn).
    #[command(flatten)]
    pub look: LookArgs,
}

/// `--mode` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// Hold the action of the first control update.
    Hold,
    /// Hold 1.0 (the rest length).
    Neutral,
    /// Hold 0.6 (a network that never spikes).
    NoSpike,
}

impl From<ModeArg> for LesionMode {
    fn from(mode: ModeArg) -> Self {
        match mode {
            ModeArg::Hold => LesionMode::Hold,
            ModeArg::Neutral => LesionMode::Neutral,
            ModeArg::NoSpike => LesionMode::NoSpike,
        }
    }
}

/// The default output directory for a genome and mode.
pub fn default_out_dir(genome: &Path, mode: LesionMode) -> PathBuf {
    let stem = genome
        .file_stem()
        .map_or_else(|| "genome".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("runs").join(format!("lesion-{stem}-{}", mode.name()))
}

/// Runs the command.
pub fn run(args: LesionArgs) -> anyhow::Result<()> {
    let mut loaded = load_genome(&args.genome, args.preset.as_deref(), args.generation)?;
    set_steps(&mut loaded.config, args.steps)?;
    let mode = LesionMode::from(args.mode);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&args.genome, mode));
    let evaluator = evaluator_of(&loaded)?;
    let genome = loaded.genome;
    let settings = LesionSettings {
        mode,
        van_rossum_tau: args.tau,
        keep_records: false,
    };
    // Everything the study would refuse is refused before anything is created.
    check_study(&evaluator, &genome, &settings)?;
    if out.exists() && !out.is_dir() {
        bail!("--out {} is a file, not a directory", out.display());
    }
    // Fail before the episodes run if the directory cannot be made.
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    // Recording is opt-in. The recorder starts before the episodes run, so that an
    // unreachable viewer or an unwritable file is reported before any work.
    let sink = Sink::from_options(args.save.clone(), args.connect.clone(), args.spawn);
    let recording = sink != Sink::None;
    let recorder = if recording {
        let labels: Vec<String> = (0..evaluator.actuator_count())
            .map(actuator_label)
            .collect();
        let mut options = RecorderOptions::new(
            format!("lesion {} mode={}", args.genome.display(), mode.name()),
            false,
        );
        options.replays = replay_prefixes(&labels);
        options.look = args.look.look()?;
        Recorder::start(sink.clone(), options)?
    } else {
        Recorder::disabled()
    };
    let stop = StopRequests::install(if recording {
        "closing the recording"
    } else {
        "stopping the study"
    })?;
    let cancel = stop.flag();

    let settings = LesionSettings {
        keep_records: recording,
        ..settings
    };
    // Progress, and the sign that the episodes are under way.
    eprintln!(
        "lesion study: {} episodes of {} steps (intact, then each of {} actuators silenced)",
        evaluator.actuator_count() + 1,
        evaluator.config().steps,
        evaluator.actuator_count()
    );
    let study = run_lesion_study_until(&evaluator, &genome, &settings, &cancel)?;
    let Some(study) = study.filter(|_| !cancel.load(std::sync::atomic::Ordering::SeqCst)) else {
        return Err(stop.interrupted(format!(
            "interrupted before the study's files were written to {}",
            out.display()
        )));
    };
    let written = write_outputs(&study, &out, &args.genome.display().to_string())?;
    print_summary(&study);
    println!("wrote {} files to {}", written.len(), out.display());
    if !recording {
        return Ok(());
    }
    let recorded = record_study(&recorder.sender(), &evaluator, &study, 1, &cancel)?;
    let finished = recorder.finish()?;
    if finished.dropped > 0 {
        eprintln!(
            "warning: {} visualization messages dropped",
            finished.dropped
        );
    }
    if finished.viewer_disconnected {
        eprintln!("warning: the Rerun viewer went away during the recording");
    }
    let target = match &sink {
        Sink::File(path) | Sink::LiveAndFile(_, path) => format!(
            "recording saved to {} (open: rerun {})",
            path.display(),
            path.display()
        ),
        _ => "recording streamed to the viewer".to_owned(),
    };
    match recorded {
        Recorded::Complete { replays } => {
            println!(
                "{target}: {} matrices and {replays} replays",
                matrix_count(&study)
            );
            Ok(())
        }
        Recorded::Interrupted {
            replays,
            prefix,
            step,
        } => Err(stop.interrupted(format!(
            "interrupted: the study's files are complete in {}; {target} with the \
             matrices, {replays} complete replays and {prefix} up to step {step}",
            out.display()
        ))),
    }
}

fn matrix_count(study: &LesionStudy) -> usize {
    study.matrices.all().len() + usize::from(study.transfer_entropy.is_some())
}

fn print_summary(study: &LesionStudy) {
    let intact = &study.intact;
    println!(
        "intact: fitness {:.4} (displacement {:.4} voxels, {} control updates)",
        Readable(intact.fitness),
        Readable(intact.displacement),
        intact.control_updates
    );
    if let Some(counts) = &intact.output_spike_counts {
        let silent: Vec<&str> = study
            .labels
            .iter()
            .zip(counts)
            .filter(|(_, &count)| count == 0)
            .map(|(label, _)| label.as_str())
            .collect();
        if !silent.is_empty() {
            println!(
                "never spike in the intact run: {} (a no-spike lesion of these changes nothing)",
                silent.join(", ")
            );
        }
    }
    println!(
        "lesion mode {}: {}",
        study.mode.name(),
        study.mode.description()
    );

    let matrices = &study.matrices;
    let input_effect = matrices.input_mad.off_diagonal_row_means();
    let spike_effect = matrices
        .spike_difference
        .as_ref()
        .map(LabelledMatrix::off_diagonal_row_means);
    let output_effect = matrices.output_mad.off_diagonal_row_means();
    println!(
        "{:<8} {:>6} {:>12} {:>10} {:>16} {:>16}",
        "lesioned",
        "held",
        "fitness",
        "change",
        "others' inputs",
        if spike_effect.is_some() {
            "others' spikes"
        } else {
            "others' actions"
        },
    );
    for (index, run) in study.lesions.iter().enumerate() {
        let others = spike_effect
            .as_ref()
            .map_or(output_effect[index], |effect| effect[index]);
        println!(
            "{:<8} {:>6} {:>12.4} {:>+10.4} {:>16.6} {:>16.4}{}{}",
            study.labels[index],
            run.held_action
                .map_or_else(String::new, |a| format!("{:.3}", Readable(a))),
            Readable(run.fitness),
            Readable(run.fitness_change),
            Readable(input_effect[index]),
            Readable(others),
            if run.identical_to_intact {
                "  (bit-identical to intact)"
            } else {
                ""
            },
            if run.diverged { "  (diverged)" } else { "" },
        );
    }
    println!(
        "(others' inputs: mean absolute difference of the other networks' inputs; {})",
        if spike_effect.is_some() {
            "others' spikes: mean fraction of control updates at which another network's \
             output spike differs"
        } else {
            "others' actions: mean absolute difference of the other actuators' actions"
        }
    );
    // "Influence" is the spike change where there are spikes, else the input change.
    let (matrix, effect, describe): (_, _, fn(f64) -> String) = match &matrices.spike_difference {
        Some(matrix) => (matrix, spike_effect.clone().unwrap_or_default(), |value| {
            format!("output spike at {:.1}% of control updates", value * 100.0)
        }),
        None => (&matrices.input_mad, input_effect.clone(), |value| {
            format!(
                "inputs by {:.4} (mean absolute difference)",
                Readable(value)
            )
        }),
    };
    let most_influential = effect
        .iter()
        .enumerate()
        .filter(|(_, value)| !value.is_nan())
        .max_by(|a, b| a.1.total_cmp(b.1));
    match (most_influential, matrix.largest_off_diagonal().first()) {
        (Some((lesioned, &mean)), Some(&(single, affected, value))) if value > 0.0 => {
            println!(
                "most influential lesion: silencing {} changes the other networks' {} on average",
                study.labels[lesioned],
                describe(mean)
            );
            println!(
                "largest single effect: silencing {} changes {}'s {}",
                study.labels[single],
                study.labels[affected],
                describe(value)
            );
        }
        _ => println!(
            "no lesion changed another network's {}",
            if matrices.spike_difference.is_some() {
                "output spikes"
            } else {
                "inputs"
            }
        ),
    }
    let (worst, change) = study
        .lesions
        .iter()
        .enumerate()
        .filter(|(_, run)| !run.fitness_change.is_nan())
        .map(|(index, run)| (index, run.fitness_change))
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .unwrap_or((0, f64::NAN));
    println!(
        "largest fitness change: silencing {} ({:+.4})",
        study.labels[worst],
        Readable(change)
    );
    if let Some(entropy) = &study.transfer_entropy {
        let pairs: Vec<String> = entropy
            .largest_off_diagonal()
            .iter()
            .filter(|cell| cell.2 > 0.0)
            .take(3)
            .map(|&(source, target, bits)| {
                format!(
                    "{} -> {} {:.4}",
                    study.labels[source],
                    study.labels[target],
                    Readable(bits)
                )
            })
            .collect();
        if pairs.is_empty() {
            println!("transfer entropy (intact): 0 bits between every pair");
        } else {
            println!("most transfer entropy (intact, bits): {}", pairs.join(", "));
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn the_default_output_directory_names_the_genome_and_the_mode() {
        assert_eq!(
            default_out_dir(Path::new("runs/best/walker.json"), LesionMode::NoSpike),
            Path::new("runs/lesion-walker-no-spike")
        );
        assert_eq!(
            default_out_dir(Path::new("published.csv"), LesionMode::Hold),
            Path::new("runs/lesion-published-hold")
        );
    }
}

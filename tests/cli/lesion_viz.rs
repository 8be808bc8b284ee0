//! A lesion study in the Rerun recording: every matrix as a tensor with named dimensions and
//! a labelled table, the intact and every lesioned episode as a replay with one frame per
//! step, a clean stop on cancel, and the `.rrd` the binary writes with `--save`.

use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;

use crate::support::lesion::{evaluator, snn_genome, UBOT_ACTUATORS};
use crate::support::viz::{events, path_of, recording_chunks, temp_dir, temporal_rows};
use rerun::log::Chunk;
use spikewalk_engine::config::Config;
use spikewalk_engine::lesion::{run_lesion_study, LesionMode, LesionSettings, LesionStudy};
use spikewalk_engine::runs::genome_file::GenomeFile;
use spikewalk_viz::lesion::{record_study, replay_prefixes, Recorded};
use spikewalk_viz::{paths, Recorder, RecorderOptions, Sink};

/// Short episodes: 60 steps, 5 control updates.
const STEPS: usize = 60;

fn short_config() -> Config {
    let mut config = Config::builtin("paper").expect("built-in preset");
    config.steps = STEPS;
    config
}

fn study(config: &Config) -> LesionStudy {
    let settings = LesionSettings {
        keep_records: true,
        ..LesionSettings::new(LesionMode::Hold)
    };
    run_lesion_study(&evaluator(config), &snn_genome(2), &settings).expect("the study runs")
}

/// Records `study` into memory, cancelled from the start when `cancel` is set.
fn record(config: &Config, study: &LesionStudy, cancel: bool) -> (Recorded, Vec<Chunk>) {
    let mut options = RecorderOptions::new("lesion test", false);
    options.replays = replay_prefixes(&study.labels);
    let recorder = Recorder::start(Sink::Memory, options).unwrap();
    let recorded = record_study(
        &recorder.sender(),
        &evaluator(config),
        study,
        1,
        &AtomicBool::new(cancel),
    )
    .unwrap();
    let finished = recorder.finish().unwrap();
    assert_eq!(finished.dropped, 0);
    (recorded, recording_chunks(&finished.memory.unwrap().take()))
}

/// Shape and dimension names of the tensor logged at `path`.
fn tensor_of(chunks: &[Chunk], path: &str) -> Option<(Vec<u64>, Vec<String>)> {
    let component = rerun::Tensor::descriptor_data().component;
    chunks.iter().filter(|c| path_of(c) == path).find_map(|c| {
        let mut rows = c.iter_component::<rerun::components::TensorData>(component);
        rows.find_map(|row| {
            row.first().map(|tensor| {
                let data = &tensor.0;
                let names = (0..data.shape().len())
                    .map(|d| data.dim_name(d).map_or_else(String::new, |n| n.to_string()))
                    .collect();
                (data.shape().to_vec(), names)
            })
        })
    })
}

/// The markdown text logged at `path`.
fn text_of(chunks: &[Chunk], path: &str) -> Option<String> {
    let component = rerun::TextDocument::descriptor_text().component;
    chunks.iter().filter(|c| path_of(c) == path).find_map(|c| {
        c.iter_component::<rerun::components::Text>(component)
            .find_map(|row| row.first().map(|t| t.0.to_string()))
    })
}

/// Checks every matrix of `study` against the recording.
fn assert_matrices(chunks: &[Chunk], study: &LesionStudy) {
    let matrices: Vec<_> = study
        .matrices
        .all()
        .into_iter()
        .chain(study.transfer_entropy.iter())
        .collect();
    assert_eq!(
        matrices.len(),
        6,
        "an SNN study has 5 lesion matrices and TE"
    );
    for matrix in matrices {
        let path = paths::matrix(&matrix.name);
        let (shape, names) =
            tensor_of(chunks, &path).unwrap_or_else(|| panic!("no tensor at {path}"));
        assert_eq!(
            shape,
            [matrix.rows() as u64, matrix.columns() as u64],
            "{path}"
        );
        assert_eq!(names, [matrix.row_axis.clone(), matrix.column_axis.clone()]);
        let table = text_of(chunks, &paths::matrix_table(&matrix.name))
            .unwrap_or_else(|| panic!("no table for {path}"));
        for label in matrix.row_labels.iter().chain(&matrix.column_labels) {
            assert!(table.contains(label.as_str()), "{path}: {label} missing");
        }
        assert!(table.contains(&matrix.row_axis) && table.contains(&matrix.column_axis));
        assert_eq!(
            table.lines().filter(|l| l.starts_with("| **")).count(),
            matrix.rows(),
            "{path}: one table row per matrix row:\n{table}"
        );
    }
    let entropy = tensor_of(chunks, &paths::matrix("transfer_entropy")).unwrap();
    assert_eq!(entropy.1, ["source", "target"]);
    let spikes = tensor_of(chunks, &paths::matrix("spike_difference")).unwrap();
    assert_eq!(spikes.1, ["lesioned", "affected"]);
}

#[test]
fn every_matrix_and_one_replay_per_episode_are_recorded() {
    let config = short_config();
    let study = study(&config);
    let (recorded, chunks) = record(&config, &study, false);
    assert_eq!(
        recorded,
        Recorded::Complete {
            replays: UBOT_ACTUATORS + 1
        }
    );
    assert_matrices(&chunks, &study);

    let prefixes = replay_prefixes(&study.labels);
    assert_eq!(prefixes[0], "replay/intact");
    assert_eq!(prefixes[4], "replay/lesion_a3");
    assert_eq!(prefixes.len(), UBOT_ACTUATORS + 1);
    let rows = temporal_rows(&chunks);
    for prefix in &prefixes {
        // One frame per step, the initial state included.
        for entity in [
            "robot/body",
            "camera",
            "robot/mean_x",
            "fitness",
            "actuators/a0/target",
        ] {
            let path = format!("{prefix}/{entity}");
            assert_eq!(rows.get(&path), Some(&(STEPS + 1)), "{path}");
        }
    }
    // The lesion changes the actions: a silenced actuator's target is held constant.
    let held = |prefix: &str, actuator: usize| -> Vec<f64> {
        crate::support::viz::scalars_of(
            &chunks,
            &format!("{prefix}/actuators/a{actuator}/target"),
            "step",
        )
        .into_iter()
        .map(|(_, v)| v)
        .collect()
    };
    for actuator in 0..UBOT_ACTUATORS {
        let targets = held(&paths::replay_of_lesion(&study.labels[actuator]), actuator);
        assert!(
            targets.windows(2).all(|w| w[0] == w[1]),
            "a{actuator} silenced: {targets:?}"
        );
    }
    let ends = events(&chunks)
        .into_iter()
        .filter(|(_, text)| text.starts_with("replay "))
        .count();
    assert_eq!(ends, UBOT_ACTUATORS + 1);
}

#[test]
fn a_cancelled_recording_keeps_the_matrices_and_says_where_it_stopped() {
    let config = short_config();
    let study = study(&config);
    let (recorded, chunks) = record(&config, &study, true);
    assert_eq!(
        recorded,
        Recorded::Interrupted {
            replays: 0,
            prefix: "replay/intact".into(),
            step: 0
        }
    );
    assert_matrices(&chunks, &study);
    assert!(!temporal_rows(&chunks)
        .keys()
        .any(|p| p.ends_with("/fitness")));
    let warnings: Vec<_> = events(&chunks)
        .into_iter()
        .filter(|(level, _)| level == "WARN")
        .collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].1.contains("interrupted"), "{warnings:?}");
}

#[test]
fn lesion_save_writes_an_rrd_with_the_matrices_and_the_replays() {
    let dir = temp_dir("lesion-viz-cli");
    let genome = dir.join("walker.json");
    GenomeFile::new(short_config(), snn_genome(2))
        .write(&genome)
        .unwrap();
    let rrd = dir.join("lesion.rrd");
    let out = Command::new(env!("CARGO_BIN_EXE_spikewalk"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("lesion")
        .arg("--genome")
        .arg(&genome)
        .args(["--steps", &STEPS.to_string(), "--save"])
        .arg(&rrd)
        .arg("--out")
        .arg(dir.join("study"))
        .output()
        .expect("the binary runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("6 matrices and 9 replays"),
        "the final line says what was recorded: {stdout}"
    );
    assert!(dir.join("study/input_mad.csv").exists());

    let chunks = recording_chunks(&crate::support::viz::decode_rrd(&rrd));
    let study = study(&short_config());
    assert_matrices(&chunks, &study);
    let rows = temporal_rows(&chunks);
    for prefix in replay_prefixes(&study.labels) {
        let path = format!("{prefix}/robot/body");
        assert_eq!(rows.get(&path), Some(&(STEPS + 1)), "{path}");
    }
    crate::support::viz::verify_with_rerun_cli(&[&rrd]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn lesion_records_nothing_unless_asked() {
    let dir = temp_dir("lesion-viz-none");
    let genome = dir.join("walker.json");
    GenomeFile::new(short_config(), snn_genome(2))
        .write(&genome)
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_spikewalk"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("lesion")
        .arg("--genome")
        .arg(&genome)
        .args(["--steps", &STEPS.to_string(), "--out"])
        .arg(dir.join("study"))
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rrds: Vec<_> = walk(&dir)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "rrd"))
        .collect();
    assert!(rrds.is_empty(), "{rrds:?}");
    assert!(!String::from_utf8_lossy(&out.stdout).contains("recording"));
    let _ = std::fs::remove_dir_all(&dir);
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            out.extend(walk(&path));
        } else {
            out.push(path);
        }
    }
    out
}

#[test]
fn an_unreachable_viewer_fails_before_the_study_runs() {
    let dir = temp_dir("lesion-viz-noviewer");
    let genome = dir.join("walker.json");
    GenomeFile::new(short_config(), snn_genome(2))
        .write(&genome)
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_spikewalk"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("lesion")
        .arg("--genome")
        .arg(&genome)
        .args(["--steps", &STEPS.to_string(), "--connect"])
        .arg("rerun+http://127.0.0.1:9/proxy")
        .arg("--out")
        .arg(dir.join("study"))
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("no Rerun viewer"), "{stderr}");
    assert!(
        !dir.join("study/input_mad.csv").exists(),
        "the study must not run when the viewer is unreachable"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

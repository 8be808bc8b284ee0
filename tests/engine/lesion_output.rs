//! Writing a lesion study: matrices round-trip exactly through their CSV files, and a study
//! replaces every file of an earlier one in the same directory.

use std::path::PathBuf;

use crate::support::lesion::{config, evaluator, sine_config, sine_genome, snn_genome};
use spikewalk_engine::lesion::output::{write_outputs, FITNESS_FILE, MATRIX_FILES, SUMMARY_FILE};
use spikewalk_engine::lesion::{run_lesion_study, LesionMode, LesionSettings};

/// A fresh directory of its own for one test's study (`write_outputs` creates it).
fn scratch(name: &str) -> (crate::support::TestDir, PathBuf) {
    let parent = crate::support::fresh_dir(&format!("lesion-output-{name}"));
    let dir = parent.join("study");
    (parent, dir)
}

#[test]
fn matrix_files_hold_the_exact_values_under_their_labels() {
    let study = run_lesion_study(
        &evaluator(&config("paper")),
        &snn_genome(2),
        &LesionSettings::new(LesionMode::Hold),
    )
    .unwrap();
    let (_scratch, dir) = scratch("exact");
    let written = write_outputs(&study, &dir, "walker.json").unwrap();
    assert_eq!(written.len(), MATRIX_FILES.len() + 2);
    let matrices = study
        .matrices
        .all()
        .into_iter()
        .chain(study.transfer_entropy.iter());
    for matrix in matrices {
        let path = dir.join(format!("{}.csv", matrix.name));
        let mut reader = csv::Reader::from_path(&path).unwrap();
        let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header[0], matrix.corner_label());
        assert_eq!(header[1..], matrix.column_labels[..]);
        for (row, record) in reader.records().enumerate() {
            let record = record.unwrap();
            assert_eq!(record[0], matrix.row_labels[row]);
            let values: Vec<f64> = record.iter().skip(1).map(|v| v.parse().unwrap()).collect();
            assert_eq!(values, matrix.row(row), "{} row {row}", matrix.name);
        }
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(SUMMARY_FILE)).unwrap()).unwrap();
    assert_eq!(summary["genome"], "walker.json");
    assert_eq!(summary["intact"]["fitness"], study.intact.fitness);
    assert_eq!(
        summary["matrices"]["van_rossum"]["values"][3][5],
        study.matrices.van_rossum.as_ref().unwrap().get(3, 5)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_open_loop_study_removes_an_earlier_studys_spike_files() {
    let (_scratch, dir) = scratch("stale");
    let spiking = run_lesion_study(
        &evaluator(&config("paper")),
        &snn_genome(2),
        &LesionSettings::new(LesionMode::Neutral),
    )
    .unwrap();
    write_outputs(&spiking, &dir, "snn.json").unwrap();
    assert!(dir.join("transfer_entropy.csv").exists());

    let open_loop = run_lesion_study(
        &evaluator(&sine_config()),
        &sine_genome(5),
        &LesionSettings::new(LesionMode::Neutral),
    )
    .unwrap();
    let written = write_outputs(&open_loop, &dir, "sine.json").unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            FITNESS_FILE,
            "input_mad.csv",
            "output_mad.csv",
            SUMMARY_FILE
        ]
    );
    assert_eq!(written.len(), 4);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(SUMMARY_FILE)).unwrap()).unwrap();
    assert!(summary["transfer_entropy"].is_null());
    assert!(summary["matrices"]["spike_difference"].is_null());
    let _ = std::fs::remove_dir_all(&dir);
}

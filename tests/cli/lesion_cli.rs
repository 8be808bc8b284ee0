//! `spikewalk lesion`: the files it writes (labelled CSV matrices, fitness table, JSON
//! summary), its printed summary, help texts, and clear errors on bad input.

use std::path::Path;
use std::process::{Command, Output};

use crate::support::cli::genome_file;
use crate::support::lesion::STEPS;

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> crate::support::TestDir {
    crate::support::fresh_dir(&format!("lesion-{name}"))
}

fn lesion(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spikewalk"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("lesion")
        .args(args)
        .output()
        .expect("the binary runs")
}

fn assert_clear_error(args: &[&str], needle: &str) {
    let out = lesion(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(
        stderr.contains(needle),
        "{args:?}: stderr lacks {needle:?}: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "{args:?}: not one line: {stderr}"
    );
}

fn read_csv(path: &Path) -> Vec<Vec<String>> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    reader
        .records()
        .map(|r| r.unwrap().iter().map(str::to_owned).collect())
        .collect()
}

#[test]
fn lesion_writes_labelled_matrices_a_fitness_table_and_a_summary() {
    let dir = scratch("outputs");
    let genome = genome_file(&dir, STEPS);
    let out = dir.join("study");
    let result = lesion(&[
        "--genome",
        genome.to_str().unwrap(),
        "--mode",
        "no-spike",
        "--steps",
        "120",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        result.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(stdout.contains("intact: fitness"), "{stdout}");
    assert!(stdout.contains("lesion mode no-spike"), "{stdout}");
    assert!(stdout.contains("wrote 8 files"), "{stdout}");

    let labels: Vec<String> = (0..8).map(|a| format!("a{a}")).collect();
    for (file, corner) in [
        ("input_mad.csv", "lesioned\\affected"),
        ("output_mad.csv", "lesioned\\affected"),
        ("spike_difference.csv", "lesioned\\affected"),
        ("neuron_spike_difference.csv", "lesioned\\affected"),
        ("van_rossum.csv", "lesioned\\affected"),
        ("transfer_entropy.csv", "source\\target"),
    ] {
        let rows = read_csv(&out.join(file));
        assert_eq!(rows.len(), 9, "{file}: header and 8 rows");
        assert_eq!(rows[0][0], corner, "{file}");
        assert_eq!(rows[0][1..], labels[..], "{file}");
        for (row, label) in rows[1..].iter().zip(&labels) {
            assert_eq!(&row[0], label, "{file}");
            assert_eq!(row.len(), 9, "{file}");
            assert!(
                row[1..].iter().all(|cell| cell.parse::<f64>().is_ok()),
                "{file}: {row:?}"
            );
        }
    }
    let fitness = read_csv(&out.join("fitness.csv"));
    assert_eq!(
        fitness[0],
        [
            "lesioned",
            "held_action",
            "fitness_intact",
            "fitness_lesioned",
            "fitness_change",
            "identical_to_intact"
        ]
    );
    assert_eq!(fitness.len(), 9);
    assert!(fitness[1..].iter().all(|row| row[1] == "0.6"));

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["mode"], "no-spike");
    assert_eq!(summary["steps"], 120);
    assert_eq!(summary["control_updates"], 10);
    assert_eq!(summary["genome"], genome.to_str().unwrap());
    assert_eq!(summary["lesions"].as_array().unwrap().len(), 8);
    assert_eq!(
        summary["definitions"]["van_rossum"]["tau_control_updates"],
        10.0
    );
    assert_eq!(
        summary["definitions"]["transfer_entropy"]["history_length"],
        1
    );
    let spikes = &summary["matrices"]["spike_difference"];
    assert_eq!(spikes["row_labels"].as_array().unwrap().len(), 8);
    assert_eq!(spikes["values"].as_array().unwrap().len(), 8);
    assert_eq!(summary["transfer_entropy"]["row_axis"], "source");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_lesion_input_is_a_clear_error_not_a_panic() {
    let dir = scratch("errors");
    let genome = genome_file(&dir, STEPS);
    let genome = genome.to_str().unwrap();
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    assert_clear_error(
        &["--genome", "no/such/genome.json", "--out", out],
        "no/such/genome.json",
    );
    assert_clear_error(
        &["--genome", genome, "--tau", "0", "--out", out],
        "van Rossum time constant",
    );
    assert_clear_error(
        &["--genome", genome, "--steps", "12", "--out", out],
        "at least 2",
    );
    assert_clear_error(
        &["--genome", genome, "--generation", "3", "--out", out],
        "--generation selects a row of a CSV genome",
    );
    assert_clear_error(
        &["--genome", genome, "--preset", "exp-frame", "--out", out],
        "exp-frame",
    );
    let out = lesion(&["--genome", genome, "--mode", "cut"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("possible values"));
    let _ = std::fs::remove_dir_all(&dir);
}

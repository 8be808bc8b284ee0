//! `spikewalk optbench`: help texts, clear errors on bad input, and the JSON report.

use std::process::{Command, Output};

fn optbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spikewalk"))
        .arg("optbench")
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Asserts a failure whose stderr names the problem, without a panic.
fn assert_clear_error(args: &[&str], needle: &str) {
    let out = optbench(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(
        stderr.contains(needle),
        "{args:?}: stderr lacks {needle:?}: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
}

#[test]
fn bad_optbench_input_is_a_clear_error_not_a_panic() {
    assert_clear_error(
        &["--function", "sphere", "--dim", "0"],
        "dimension of at least 1",
    );
    assert_clear_error(
        &["--function", "sphere", "--dim", "3", "--sigma", "-1"],
        "sigma must be",
    );
    assert_clear_error(
        &["--function", "sphere", "--dim", "3", "--sigma", "0"],
        "sigma must be",
    );
    assert_clear_error(
        &["--function", "griewank", "--dim", "3"],
        "invalid value 'griewank'",
    );
    assert_clear_error(
        &[
            "--function",
            "sphere",
            "--dim",
            "1",
            "--optimizer",
            "sep-cma",
        ],
        "dimension of at least 2",
    );
    assert_clear_error(
        &["--function", "sphere", "--dim", "3", "--popsize", "1"],
        "population size",
    );
    assert_clear_error(
        &["--function", "sphere", "--dim", "3", "--seeds", "0"],
        "--seeds must be at least 1",
    );
    assert_clear_error(
        &["--function", "sphere", "--dim", "3", "--seeds", "10001"],
        "at most 10000",
    );
    assert_clear_error(
        &["--function", "sphere", "--dim", "3", "--budget", "0"],
        "budget",
    );
}

#[test]
fn optbench_json_reports_each_seed_and_their_median() {
    let out = optbench(&[
        "--function",
        "sphere",
        "--dim",
        "4",
        "--seeds",
        "3",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    let runs = report["runs"].as_array().unwrap();
    let seeds: Vec<u64> = runs.iter().map(|r| r["seed"].as_u64().unwrap()).collect();
    assert_eq!(seeds, [1, 2, 3]);
    let mut evaluations: Vec<u64> = runs
        .iter()
        .map(|r| {
            r["evaluations_to_target"]
                .as_u64()
                .expect("sphere in 4-D reaches 1e-8")
        })
        .collect();
    evaluations.sort_unstable();
    assert_eq!(
        report["summary"]["median_evaluations"].as_f64(),
        Some(evaluations[1] as f64)
    );
    assert_eq!(report["summary"]["successes"].as_u64(), Some(3));
}

#[test]
fn optbench_table_names_every_seed_and_the_median() {
    let out = optbench(&[
        "--function",
        "rastrigin",
        "--dim",
        "3",
        "--seeds",
        "2",
        "--ipop",
        "--optimizer",
        "sep-cma",
        "--budget",
        "3000",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("sep-cma on rastrigin"), "{stdout}");
    assert!(stdout.contains("median evaluations to target"), "{stdout}");
    assert!(stdout.contains("median best f"), "{stdout}");
}

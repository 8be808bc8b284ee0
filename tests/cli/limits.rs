//! Absurd sizes and counts on the command line: each is refused before any work with one line
//! that names the limit (`spikewalk_engine::limits`), or capped to what can work, never a panic, an
//! abort or a hang.

use std::path::{Path, PathBuf};

use crate::support::cli::{arg, assert_refused, genome_file, run_ok, set, tiny_run};
use crate::support::{fresh_dir, read_json, robot_file};

fn passive_robot(dir: &Path) -> PathBuf {
    let robot = dir.join("passive.json");
    std::fs::write(
        &robot,
        r#"{"grid_width": 1, "grid_height": 1, "objects": {"box": {
            "indices": [0], "types": [1], "neighbors": {"0": []}}}}"#,
    )
    .unwrap();
    robot
}

#[test]
fn trace_steps_beyond_the_limit_are_refused_instead_of_overflowing() {
    let dir = fresh_dir("limits-trace");
    let robot = arg(&passive_robot(&dir));
    let out = dir.join("out.csv");
    assert_refused(
        &[
            "trace",
            "--world",
            &arg(&robot_file("platform.json")),
            "--robot",
            &robot,
            "--at",
            "10,2",
            "--steps",
            "18446744073709551615",
            "--out",
            &arg(&out),
        ],
        &["--steps", "1000000000", "MAX_STEPS"],
    );
    assert!(!out.exists(), "nothing was written");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn recorded_episodes_too_long_for_memory_are_refused_before_any_file_is_made() {
    let dir = fresh_dir("limits-record");
    let genome = arg(&genome_file(&dir, 1000));
    let save = dir.join("replay.rrd");
    assert_refused(
        &[
            "replay",
            "--genome",
            &genome,
            "--steps",
            "100000000",
            "--save",
            &arg(&save),
        ],
        &["per-step episode record", "GiB", "4.00 GiB", "steps fit"],
    );
    assert!(!save.exists());
    let out = dir.join("lesion");
    let line = assert_refused(
        &[
            "lesion",
            "--genome",
            &genome,
            "--steps",
            "100000000",
            "--out",
            &arg(&out),
        ],
        &[
            "9 per-step episode records",
            "4.00 GiB",
            "MAX_RECORD_MEMORY",
        ],
    );
    assert!(!out.exists(), "{line}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn evolve_generations_beyond_the_limit_are_refused() {
    let dir = fresh_dir("limits-generations");
    let out = arg(&dir.join("run"));
    let mut args = tiny_run(&out);
    set(&mut args, "--generations", "18446744073709551615");
    assert_refused(&args, &["generations", "1000000", "MAX_GENERATIONS"]);
    assert!(!dir.join("run").exists());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn networks_and_optimizers_too_large_for_memory_are_refused_before_the_run() {
    let dir = fresh_dir("limits-network");
    let out = arg(&dir.join("run"));
    let huge = dir.join("huge.json");
    std::fs::write(&huge, r#"{"hidden_sizes": [100000]}"#).unwrap();
    let mut args = tiny_run(&out);
    let huge = arg(&huge);
    set(&mut args, "--preset", &huge);
    assert_refused(&args, &["hidden_sizes", "1000", "MAX_HIDDEN_NEURONS"]);
    // 300 hidden neurons fit one network, but full CMA-ES on the 9608 genes of 30
    // populations needs tens of GiB; sep-cma is named as the way out.
    let wide = dir.join("wide.json");
    std::fs::write(&wide, r#"{"hidden_sizes": [300]}"#).unwrap();
    let mut args = tiny_run(&out);
    let wide = arg(&wide);
    set(&mut args, "--preset", &wide);
    set(&mut args, "--populations", "30");
    assert_refused(
        &args,
        &["cma", "9608 genes", "4.00 GiB", "--optimizer sep-cma"],
    );
    assert!(!dir.join("run").exists());
    assert_refused(
        &[
            "optbench",
            "--function",
            "sphere",
            "--dim",
            "100000",
            "--seeds",
            "1",
        ],
        &["100000 coordinates", "MAX_OPTIMIZER_MEMORY", "sep-cma"],
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn evolve_threads_beyond_the_cores_and_candidates_are_not_started() {
    let dir = fresh_dir("limits-threads");
    let run = dir.join("run");
    let out = arg(&run);
    let mut args = tiny_run(&out);
    set(&mut args, "--threads", "100000");
    let output = run_ok(&args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert!(
        stderr.contains(&format!("--threads 100000 is more than the {cores} cores")),
        "{stderr}"
    );
    let manifest = read_json(&run.join("manifest.json"));
    assert_eq!(
        manifest["sessions"][0]["threads"],
        cores.min(4),
        "at most the cores and the 4 candidates of a generation"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn huge_sigma_is_refused_before_the_run_directory_in_scientific_notation() {
    let dir = fresh_dir("limits-sigma");
    let out = arg(&dir.join("run"));
    for sigma in ["1e300", "1e308"] {
        let mut args = tiny_run(&out);
        set(&mut args, "--sigma", sigma);
        let line = assert_refused(&args, &["optimizer.sigma", sigma, "1e30"]);
        assert!(!line.contains("000000000000"), "{line}");
    }
    assert!(!dir.join("run").exists(), "no directory blocks --out");
    let line = assert_refused(
        &[
            "optbench",
            "--function",
            "sphere",
            "--dim",
            "2",
            "--sigma",
            "1e300",
            "--seeds",
            "1",
        ],
        &["sigma", "1e300", "MAX_GENE_SCALE"],
    );
    assert!(!line.contains("000000000000"), "{line}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn popsize_zero_and_one_get_the_same_rule() {
    let dir = fresh_dir("limits-popsize");
    let out = arg(&dir.join("run"));
    let messages: Vec<String> = ["0", "1"]
        .iter()
        .map(|popsize| {
            let mut args = tiny_run(&out);
            set(&mut args, "--popsize", popsize);
            assert_refused(&args, &["optimizer.popsize", "must be at least 2"])
        })
        .collect();
    assert_eq!(
        messages[0].replace("found 0", "found 1"),
        messages[1],
        "one rule, one message"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn episodes_without_a_control_update_are_refused() {
    let dir = fresh_dir("limits-steps");
    let out = arg(&dir.join("run"));
    let mut args = tiny_run(&out);
    set(&mut args, "--steps", "0");
    assert_refused(&args, &["steps", "at least 1", "no control update"]);
    assert!(!dir.join("run").exists());
    let genome = arg(&genome_file(&dir, 1000));
    assert_refused(
        &["run", "--genome", &genome, "--steps", "0"],
        &["--steps", "at least 1"],
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn population_and_seed_counts_beyond_the_limit_are_refused_before_anything_is_written() {
    let dir = fresh_dir("limits-populations");
    let out = arg(&dir.join("run"));
    for count in ["18446744073709551615", "1000000000000"] {
        let mut args = tiny_run(&out);
        set(&mut args, "--populations", count);
        assert_refused(&args, &["populations", "100000", "MAX_POPULATIONS"]);
        assert!(!dir.join("run").exists());

        // A study stores its settings first: refused, it stores nothing, so it can be rerun.
        let study = arg(&dir.join("study"));
        assert_refused(
            &[
                "study",
                "--seeds",
                "1,2",
                "--populations",
                count,
                "--steps",
                "24",
                "--out",
                &study,
            ],
            &["populations", "MAX_POPULATIONS"],
        );
        assert!(!dir.join("study").exists());
        for seeds in ["0", "10001"] {
            assert_refused(
                &[
                    "optbench",
                    "--function",
                    "sphere",
                    "--dim",
                    "3",
                    "--seeds",
                    seeds,
                ],
                &["--seeds", "MAX_SEEDS"],
            );
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_view_width_of_1e300_is_refused_as_too_wide_not_as_infinite() {
    let dir = fresh_dir("limits-view-width");
    let genome = arg(&genome_file(&dir, 24));
    let stderr = assert_refused(
        &["replay", "--genome", &genome, "--view-width", "1e300"],
        &["--view-width", "1e300"],
    );
    assert!(!stderr.contains("not inf"), "{stderr}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_log_csv_that_is_a_directory_is_refused_before_the_episode() {
    let dir = fresh_dir("limits-log-csv");
    let genome = arg(&genome_file(&dir, 24));
    // 10^9 steps: refused at once, or the test would run for hours.
    assert_refused(
        &[
            "run",
            "--genome",
            &genome,
            "--steps",
            "1000000000",
            "--log-csv",
            &arg(&dir),
        ],
        &["--log-csv", "is a directory"],
    );
    // Logs beyond their limit are refused up front too, and nothing is written.
    let csv = dir.join("logs.csv");
    assert_refused(
        &[
            "run",
            "--genome",
            &genome,
            "--steps",
            "1000000000",
            "--log-csv",
            &arg(&csv),
        ],
        &["--log-csv", "MAX_LOG_MEMORY", "use fewer --steps"],
    );
    assert!(!csv.exists());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn three_hundred_populations_run_under_a_limit_of_64_open_files() {
    // The run CSVs are appended to and closed, not held open one per population.
    let dir = fresh_dir("limits-open-files");
    let run = dir.join("run");
    let command = format!(
        "ulimit -n 64 && exec {} evolve --populations 300 --generations 2 --popsize 4 \
         --steps 24 --no-viz --out {}",
        env!("CARGO_BIN_EXE_spikewalk"),
        arg(&run)
    );
    let out = std::process::Command::new("bash")
        .args(["-c", &command])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let manifest = read_json(&run.join("manifest.json"));
    assert_eq!(manifest["status"], "complete");
    assert_eq!(manifest["population_count"], 300);
    std::fs::remove_dir_all(dir).unwrap();
}

//! `spikewalk evolve --task`: the paper's spiking controllers evolved on EvoGym's tasks, run
//! from a directory without the repository's files (the task worlds are built in), and
//! replayed by `run` to the fitness the run recorded.

use std::path::Path;
use std::process::Output;

use crate::support::cli::{assert_refused, command, stderr_of};
use crate::support::{fresh_dir, read_json};

/// `spikewalk ARGS` run in `dir`.
fn spikewalk_in(dir: &Path, args: &[&str]) -> Output {
    command().args(args).current_dir(dir).output().unwrap()
}

#[test]
fn evolve_on_a_task_records_minus_the_return_and_run_replays_it() {
    let dir = fresh_dir("evolve-task");
    let evolve = [
        "evolve",
        "--task",
        "Traverser-v0",
        "--steps",
        "40",
        "--populations",
        "1",
        "--popsize",
        "4",
        "--generations",
        "2",
        "--threads",
        "1",
        "--out",
        "run",
    ];
    let out = spikewalk_in(&dir, &evolve);
    assert!(out.status.success(), "{}", stderr_of(&out));
    let best = read_json(&dir.join("run/best.json"));
    assert_eq!(best["config"]["task"], "Traverser-v0");
    assert_eq!(best["config"]["world"], "worlds/evogym/Traverser-v0.json");
    assert_eq!(best["config"]["steps"], 40);
    let recorded = best["fitness"].as_f64().expect("a finite fitness");
    assert!(
        dir.join("run/recording.rrd").is_file(),
        "the best robot's replay is recorded"
    );

    let out = spikewalk_in(&dir, &["run", "--genome", "run/best.json"]);
    assert!(out.status.success(), "{}", stderr_of(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let printed: f64 = stdout
        .lines()
        .find_map(|line| line.strip_prefix("fitness "))
        .expect("a fitness line")
        .parse()
        .unwrap();
    assert_eq!(printed.to_bits(), recorded.to_bits(), "{stdout}");
}

#[test]
fn evolve_refuses_tasks_it_cannot_run_in_one_line() {
    assert_refused(
        &["evolve", "--task", "Walker-v9", "--no-viz"],
        &["unknown task \"Walker-v9\"", "Walker-v0, BridgeWalker-v0"],
    );
    assert_refused(
        &["evolve", "--task", "Catcher-v0", "--no-viz"],
        &["Catcher-v0", "not supported yet"],
    );
    assert_refused(
        &[
            "evolve",
            "--task",
            "Walker-v0",
            "--steps",
            "501",
            "--no-viz",
        ],
        &["more than the 500 steps"],
    );
    assert_refused(
        &["evolve", "--task", "Walker-v0", "--prune", "--no-viz"],
        &["--prune-threshold must be given to prune on Walker-v0"],
    );
    let out = crate::support::cli::spikewalk(&[
        "evolve",
        "--task",
        "Walker-v0",
        "--world",
        "robots/platform.json",
    ]);
    let stderr = stderr_of(&out);
    assert!(!out.status.success());
    assert!(
        stderr.contains("'--task <NAME>' cannot be used with '--world <FILE>'"),
        "{stderr}"
    );
}

//! `spikewalk evolve` and `spikewalk merge` as a user runs them: help texts, clear errors,
//! identical files whatever the thread count, and resuming after Ctrl-C or a kill.

use crate::support::cli::arg as path_arg;
use crate::support::cli::spikewalk;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

use crate::support::{assert_same_run_files, fresh_dir, read_json, robot_file};

/// A small run: the shipped Ubot world, 150-step episodes, 2 populations of 4.
fn small_run_args(generations: usize, out: &Path) -> Vec<String> {
    [
        "evolve",
        "--robot",
        &path_arg(&robot_file("ubot.json")),
        "--world",
        &path_arg(&robot_file("platform.json")),
        "--steps",
        "150",
        "--popsize",
        "4",
        "--populations",
        "2",
        "--generations",
        &generations.to_string(),
        "--out",
        &path_arg(out),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run_ok(args: &[String]) -> Output {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = spikewalk(&args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Asserts a failure whose stderr names the problem in its first line, without a panic.
fn assert_clear_error(args: &[&str], needle: &str) {
    let out = spikewalk(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    let first_line = stderr.lines().next().unwrap_or_default();
    assert!(
        first_line.starts_with("error: ") && first_line.contains(needle),
        "{args:?}: first stderr line lacks {needle:?}: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
}

#[test]
fn evolve_with_one_and_two_threads_writes_identical_files() {
    let one = fresh_dir("cli-threads-1");
    let two = fresh_dir("cli-threads-2");
    let mut args = small_run_args(2, &one);
    args.extend(["--threads".into(), "1".into()]);
    run_ok(&args);
    let mut args = small_run_args(2, &two);
    args.extend(["--threads".into(), "2".into()]);
    let out = run_ok(&args);
    assert_same_run_files(&one, &two, &[]);
    let manifest = read_json(&two.join("manifest.json"));
    assert_eq!(manifest["sessions"][0]["threads"], 2);
    assert_eq!(manifest["status"], "complete");
    assert_eq!(manifest["config"]["optimizer"]["popsize"], 4);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("best fitness") && stdout.contains("best.json"),
        "{stdout}"
    );
    for dir in [one, two] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn bad_evolve_input_is_a_clear_error_not_a_panic() {
    let dir = fresh_dir("cli-errors");
    let out = path_arg(&dir.join("run"));
    assert_clear_error(
        &["evolve", "--populations", "0", "--out", &out],
        "optimizer.populations",
    );
    assert_clear_error(&["evolve", "--optimizer", "adam"], "invalid value 'adam'");
    assert_clear_error(
        &[
            "evolve",
            "--populations",
            "3",
            "--population-index",
            "3",
            "--out",
            &out,
        ],
        "population index 3 is out of range",
    );
    assert_clear_error(
        &["evolve", "--population-index", "0"],
        "--population-index needs --out",
    );
    assert_clear_error(
        &[
            "evolve",
            "--prune",
            "--populations",
            "3",
            "--population-index",
            "0",
            "--out",
            &out,
        ],
        "--population-index cannot run a pruned run",
    );
    assert_clear_error(
        &["evolve", "--prune-after", "0", "--out", &out],
        "optimizer.pruning.after",
    );
    assert_clear_error(
        &["evolve", "--prune", "--populations", "1", "--out", &out],
        "at least 2 populations",
    );
    assert_clear_error(&["evolve", "--threads", "0", "--out", &out], "--threads");
    assert_clear_error(
        &["evolve", "--generations", "0", "--out", &out],
        "generations",
    );
    assert_clear_error(&["evolve", "--sigma", "-1", "--out", &out], "sigma");
    assert_clear_error(&["evolve", "--resume", "--out", &out], "no checkpoint");
    assert_clear_error(&["merge", &path_arg(&dir)], "no population_<i>/");
    // Nothing above created a run directory.
    assert!(!dir.join("run").exists());

    // A finished run: resuming it with another config, or starting over it, is refused.
    let run = dir.join("finished");
    let mut args = small_run_args(1, &run);
    args.truncate(args.len() - 4); // without --generations and --out
    let base: Vec<String> = args.clone();
    let mut first = base.clone();
    first.extend([
        "--generations".into(),
        "1".into(),
        "--out".into(),
        path_arg(&run),
    ]);
    run_ok(&first);
    let mut resume: Vec<&str> = base.iter().map(String::as_str).collect();
    let run_arg = path_arg(&run);
    resume.extend(["--resume", "--out", &run_arg, "--sigma", "0.5"]);
    assert_clear_error(&resume, "differs from the checkpoint's in optimizer.sigma");
    let again: Vec<&str> = first.iter().map(String::as_str).collect();
    assert_clear_error(&again, "already holds");
    std::fs::remove_dir_all(dir).unwrap();
}

/// An uninterrupted 8-generation small run into a fresh directory named `name`.
fn reference_run(name: &str) -> crate::support::TestDir {
    let dir = fresh_dir(name);
    run_ok(&small_run_args(8, &dir));
    dir
}

/// Starts a small 8-generation run and waits until its manifest shows a complete
/// generation.
fn start_and_wait_for_a_generation(out: &Path) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_spikewalk"))
        .args(small_run_args(8, out))
        .args(["--threads", "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let manifest = out.join("manifest.json");
    loop {
        if let Some(status) = child.try_wait().expect("child status") {
            panic!("the run ended ({status}) before it could be interrupted");
        }
        let done = std::fs::read_to_string(&manifest)
            .ok()
            .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
            .and_then(|m| m["completed_generations"].as_u64())
            .unwrap_or(0);
        if done >= 1 {
            return child;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[cfg(unix)]
#[test]
fn ctrl_c_names_a_resume_command_that_completes_the_run_identically() {
    let dir = fresh_dir("cli-ctrl-c");
    let child = start_and_wait_for_a_generation(&dir);
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    let line = stderr
        .lines()
        .find(|line| line.starts_with("error: interrupted: "))
        .unwrap_or_else(|| panic!("no interrupt line in {stderr}"));
    let command = line
        .split("resume with: ")
        .nth(1)
        .unwrap_or_else(|| panic!("no resume command in {line}"));
    let words: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(words[0], env!("CARGO_BIN_EXE_spikewalk"));
    assert_eq!(words[1..4], ["evolve", "--resume", "--out"]);
    assert_eq!(words[4], path_arg(&dir));
    let resumed = Command::new(words[0]).args(&words[1..]).output().unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let reference = reference_run("cli-ctrl-c-reference");
    assert_same_run_files(&reference, &dir, &[]);
    for dir in [reference, dir] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn killed_run_resumes_to_the_uninterrupted_result() {
    let dir = fresh_dir("cli-kill");
    let mut child = start_and_wait_for_a_generation(&dir);
    child.kill().expect("SIGKILL");
    child.wait().unwrap();
    let checkpoint = read_json(&dir.join("checkpoint"));
    assert!(checkpoint["completed_generations"].as_u64().unwrap() >= 1);
    run_ok(&[
        "evolve".into(),
        "--resume".into(),
        "--out".into(),
        path_arg(&dir),
    ]);
    let reference = reference_run("cli-kill-reference");
    assert_same_run_files(&reference, &dir, &[]);
    for dir in [reference, dir] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn merge_reports_what_it_combined() {
    let dir = fresh_dir("cli-merge");
    for index in ["0", "1"] {
        let mut args = small_run_args(1, &dir);
        args.extend(["--population-index".into(), index.into()]);
        let out = run_ok(&args);
        assert!(String::from_utf8_lossy(&out.stdout).contains("spikewalk merge"));
    }
    let out = spikewalk(&["merge", &path_arg(&dir)]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("merged 2 of 2 populations"), "{stdout}");
    assert!(stdout.contains("best.json: fitness"), "{stdout}");
    for file in ["summary.csv", "best.json", "manifest.json"] {
        assert!(dir.join(file).exists(), "merge did not write {file}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// A preset file whose world lists no objects (the robot alone on EvoGym's ground): `evolve`
/// runs on it (and records its replay), keeps that world in its genome file, and `run`
/// scores the genome again to the same bits.
#[test]
fn evolve_and_run_accept_a_world_without_objects() {
    let dir = fresh_dir("bare-ground");
    let world = crate::support::reference("bare_ground_world.json");
    let preset = dir.join("bare.json");
    let config = serde_json::json!({
        "preset": "paper",
        "robot": robot_file("ubot.json"),
        "world": world,
        "at": [3, 2],
        "steps": 48,
    });
    std::fs::write(&preset, config.to_string()).unwrap();
    let out = dir.join("run");
    let evolve = [
        "evolve",
        "--preset",
        &path_arg(&preset),
        "--populations",
        "1",
        "--generations",
        "2",
        "--popsize",
        "4",
        "--threads",
        "1",
        "--out",
        &path_arg(&out),
    ];
    run_ok(&evolve.map(String::from));
    assert!(
        out.join("recording.rrd").is_file(),
        "the replay of the best robot is recorded"
    );
    let best = read_json(&out.join("best.json"));
    assert_eq!(best["config"]["world"].as_str(), world.to_str());
    assert_eq!(best["config"]["at"], serde_json::json!([3, 2]));
    let recorded = best["fitness"].as_f64().expect("a finite fitness");

    let output = run_ok(&["run", "--genome", &path_arg(&out.join("best.json"))].map(String::from));
    let stdout = String::from_utf8_lossy(&output.stdout);
    let printed: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("fitness "))
        .expect("a fitness line")
        .parse()
        .unwrap();
    assert_eq!(printed.to_bits(), recorded.to_bits(), "{stdout}");
    assert!(stdout.contains("over 48 steps"), "{stdout}");
    std::fs::remove_dir_all(dir).unwrap();
}

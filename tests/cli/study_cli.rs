//! `spikewalk study` as a user runs it: the printed table, the files it writes, re-running
//! a finished study, Ctrl-C and the command that continues, and clear errors.

use crate::support::cli::arg as path_arg;
use crate::support::cli::spikewalk;
use spikewalk_engine::runs::lock::{LockScope, RunLock};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use crate::support::plot::{decode_png, read_svg_texts};
use crate::support::{assert_same_run_files, fresh_dir, read_json, robot_file};

/// A tiny study of seeds 42 and 43: 3 populations of 4, 3 generations of 48 steps.
fn study_args(out: &Path) -> Vec<String> {
    [
        "study",
        "--seeds",
        "42,43",
        "--robot",
        &path_arg(&robot_file("ubot.json")),
        "--world",
        &path_arg(&robot_file("platform.json")),
        "--steps",
        "48",
        "--popsize",
        "4",
        "--populations",
        "3",
        "--generations",
        "3",
        "--out",
        &path_arg(out),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run_ok(args: &[String]) -> Output {
    let out = spikewalk(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn with(mut args: Vec<String>, extra: &[&str]) -> Vec<String> {
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

/// `args` with `flag`'s value replaced by `value`.
fn set(mut args: Vec<String>, flag: &str, value: &str) -> Vec<String> {
    let at = args
        .iter()
        .position(|a| a == flag)
        .expect("the flag is given");
    args[at + 1] = value.into();
    args
}

#[test]
fn study_prints_its_table_writes_it_and_draws_all_seeds() {
    let dir = fresh_dir("study-cli").join("study");
    let out = run_ok(&study_args(&dir));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("seed 42 (1 of 2): evolving"), "{stderr}");
    assert!(stderr.contains("seed 43 (2 of 2): evolving"), "{stderr}");
    let header = stdout.lines().next().unwrap_or_default();
    assert!(
        header
            .split_whitespace()
            .take(4)
            .eq(["seed", "gens", "pops", "best"]),
        "{stdout}"
    );
    // One printed row per seed, with the best fitness study.csv holds (to 2 decimals).
    let csv = std::fs::read_to_string(dir.join("study.csv")).unwrap();
    for (line, seed) in csv.lines().skip(1).zip(["42", "43"]) {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields[0], seed);
        let best: f64 = fields[3].parse().unwrap();
        let printed = stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(seed))
            .unwrap_or_else(|| panic!("no row for seed {seed}: {stdout}"));
        assert_eq!(
            printed.split_whitespace().nth(3),
            Some(format!("{best:.2}").as_str())
        );
        let manifest = read_json(&dir.join(format!("seed-{seed}/manifest.json")));
        assert_eq!(manifest["config"]["optimizer"]["seed"].to_string(), seed);
    }
    assert_eq!(csv.lines().count(), 3);
    let texts = read_svg_texts(&dir.join("figures/fitness.svg"));
    for label in [
        "seed 42: run's best so far",
        "seed 43: run's best so far",
        "min-max of 6 populations of 2 seeds",
    ] {
        // A label too long for the legend's column wraps onto its next row.
        assert!(texts.join(" ").contains(label), "no {label:?} in {texts:?}");
    }
    let image = decode_png(&dir.join("figures/fitness.png"));
    assert_eq!((image.width, image.height), (1000, 620));
    assert!(image.count([214, 39, 40]) > 200 && image.count([255, 127, 14]) > 200);

    // The same command again skips both seeds and leaves every file as it was.
    let copy = dir.with_file_name("copy");
    copy_tree(&dir, &copy);
    let again = run_ok(&study_args(&dir));
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(
        stderr.contains("seed 42 (1 of 2): complete, skipping"),
        "{stderr}"
    );
    assert!(!stderr.contains("evolving"), "{stderr}");
    assert_same_run_files(&copy, &dir, &[]);
    std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.path().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_study_and_its_same_command_finishes_it_identically() {
    let root = fresh_dir("study-cli-ctrl-c");
    let dir = root.join("interrupted");
    let child = Command::new(env!("CARGO_BIN_EXE_spikewalk"))
        .args(with(study_args(&dir), &["--threads", "1"]))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    // Wait until the second seed has a complete generation.
    let manifest = dir.join("seed-43/manifest.json");
    let mut child = child;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the study ended ({status}) before it could be interrupted");
        }
        let done = std::fs::read_to_string(&manifest)
            .ok()
            .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
            .and_then(|m| m["completed_generations"].as_u64())
            .unwrap_or(0);
        if done >= 1 {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    let line = stderr
        .lines()
        .find(|line| line.starts_with("error: interrupted: 1 of 2 seeds are complete"))
        .unwrap_or_else(|| panic!("no interrupt line in {stderr}"));
    let command = line
        .split("continue with the same command: ")
        .nth(1)
        .unwrap_or_else(|| panic!("no command in {line}"));
    let words: Vec<String> = command.split_whitespace().map(str::to_owned).collect();
    assert_eq!(words[0], env!("CARGO_BIN_EXE_spikewalk"));
    assert_eq!(words[1..], with(study_args(&dir), &["--threads", "1"])[..]);
    assert!(!dir.join("study.csv").exists());
    let resumed = Command::new(&words[0]).args(&words[1..]).output().unwrap();
    let resumed_err = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{resumed_err}");
    assert!(
        resumed_err.contains("seed 42 (1 of 2): complete, skipping"),
        "{resumed_err}"
    );
    assert!(resumed_err.contains("seed 43 (2 of 2): continuing after generation"));

    let reference = root.join("reference");
    run_ok(&study_args(&reference));
    assert_same_run_files(&reference, &dir, &[]);
    std::fs::remove_dir_all(root).unwrap();
}

/// Asserts a failure whose stderr's first line names the problem, without a panic.
fn assert_clear_error(args: &[String], needle: &str) {
    let out = spikewalk(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    let first = stderr.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("error: ") && first.contains(needle),
        "{args:?}: first line lacks {needle:?}: {stderr}"
    );
}

#[test]
fn bad_study_input_is_a_clear_error() {
    let root = fresh_dir("study-cli-errors");
    let dir = root.join("study");
    assert_clear_error(
        &set(study_args(&dir), "--seeds", "42,42"),
        "seed 42 is listed twice",
    );
    assert_clear_error(
        &set(study_args(&dir), "--seeds", "42,x"),
        "invalid value 'x' for '--seeds",
    );
    assert_clear_error(&with(study_args(&dir), &["--threads", "0"]), "--threads");
    assert_clear_error(&with(study_args(&dir), &["--sigma", "-1"]), "sigma");
    // clap names the missing flag on the line after its first.
    let missing = spikewalk(&["study".into(), "--out".into(), path_arg(&dir)]);
    let stderr = String::from_utf8_lossy(&missing.stderr);
    assert!(
        !missing.status.success() && !stderr.contains("panicked"),
        "{stderr}"
    );
    assert!(
        stderr.starts_with("error: the following required arguments were not provided")
            && stderr.contains("--seeds <S,S,...>"),
        "{stderr}"
    );
    assert!(!dir.exists(), "a refused study left {}", dir.display());

    // A study made with one generation refuses another sigma, naming both values.
    let one = set(study_args(&dir), "--generations", "1");
    run_ok(&one);
    assert_clear_error(
        &with(one.clone(), &["--sigma", "0.5"]),
        "optimizer.sigma: 1.0 in the study, 0.5 requested",
    );
    assert_clear_error(
        &set(one.clone(), "--seeds", "42"),
        "its seeds are 42,43, not 42",
    );
    // While another process writes the study, a second study command is refused.
    let held = RunLock::acquire(&dir, LockScope::Study).unwrap();
    assert_clear_error(&one, "is writing it; wait for it to end");
    drop(held);
    let occupied: PathBuf = root.join("occupied");
    std::fs::create_dir_all(&occupied).unwrap();
    std::fs::write(occupied.join("notes.txt"), "mine").unwrap();
    assert_clear_error(&study_args(&occupied), "holds no study.json");
    assert!(
        !occupied.join(".lock").exists(),
        "a refused study wrote into a directory not its own"
    );
    std::fs::remove_dir_all(root).unwrap();
}

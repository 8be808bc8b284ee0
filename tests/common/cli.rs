//! Shared helpers of the command-line tests that check refusals and messages: run the
//! binary from the project root, assert a one-line refusal, build a short genome file.

// Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use spikewalk_engine::config::Config;
use spikewalk_engine::runs::genome_file::GenomeFile;

/// The `spikewalk` binary as a command run in the project root.
pub fn command() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_spikewalk"));
    command.current_dir(super::files::root());
    command
}

/// Runs the `spikewalk` binary with `args` in the project root.
pub fn spikewalk<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    command().args(args).output().expect("the binary runs")
}

/// `path` as a command-line argument.
pub fn arg(path: &Path) -> String {
    path.display().to_string()
}

/// The process's stderr as text.
pub fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts a failure whose last stderr line is `error: ...` holding every needle.
pub fn assert_refused(args: &[&str], needles: &[&str]) -> String {
    let out = spikewalk(args);
    let stderr = stderr_of(&out);
    assert!(!out.status.success(), "{args:?} succeeded: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    let line = stderr.lines().last().unwrap_or_default();
    assert!(line.starts_with("error: "), "{args:?}: {stderr}");
    for needle in needles {
        assert!(
            line.contains(needle),
            "{args:?}: {needle:?} missing in {line}"
        );
    }
    line.to_owned()
}

/// Asserts that the command succeeds, and returns its output.
pub fn run_ok(args: &[&str]) -> Output {
    let out = spikewalk(args);
    assert!(out.status.success(), "{args:?} failed: {}", stderr_of(&out));
    out
}

/// Sets `flag` to `value` in `args`, replacing the value it has.
pub fn set<'a>(args: &mut Vec<&'a str>, flag: &'a str, value: &'a str) {
    match args.iter().position(|a| *a == flag) {
        Some(at) => args[at + 1] = value,
        None => args.extend([flag, value]),
    }
}

/// A genome file of the paper's Ubot controller (`walker.json` in `dir`), with `steps`-step
/// episodes.
pub fn genome_file(dir: &Path, steps: usize) -> PathBuf {
    let mut config = Config::builtin("paper").unwrap();
    config.steps = steps;
    let path = dir.join("walker.json");
    GenomeFile::new(config, super::lesion::snn_genome(2))
        .write(&path)
        .unwrap();
    path
}

/// Flags of a tiny evolution run of the shipped Ubot.
pub fn tiny_run(out: &str) -> Vec<&str> {
    vec![
        "evolve",
        "--steps",
        "24",
        "--popsize",
        "4",
        "--populations",
        "1",
        "--generations",
        "1",
        "--no-viz",
        "--out",
        out,
    ]
}

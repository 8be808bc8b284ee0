//! SIGTERM (what Slurm, `timeout` and `kill` send) stops `evolve`, `replay` and `lesion` as
//! Ctrl-C does: what is complete is kept, the manifest says interrupted, the recording is
//! closed with its footer, the resume command is printed, and the exit status is 143. A
//! command stops promptly: the episode in flight is given up within a physics step, not run
//! to its end (a 200000-step replay would take about 17 s).

#![cfg(unix)]

use std::io::{BufReader, Read};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::support::cli::genome_file;
use crate::support::{fresh_dir, read_json, robot_file};
use rerun::external::re_log_encoding::DecoderApp;

/// How long a stopped command may take to exit: far above the fraction of a second it
/// takes, far below the seconds the episode in flight would need to end.
const STOP_LATENCY: Duration = Duration::from_secs(5);

/// Sends the signal and waits for the command, checking it ended within [`STOP_LATENCY`].
fn stop(mut child: Child, name: &str) -> std::process::Output {
    signal(&child, name);
    let sent = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if sent.elapsed() > STOP_LATENCY {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "still running {STOP_LATENCY:?} after SIG{name}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn spikewalk() -> Command {
    crate::support::cli::command()
}

fn signal(child: &Child, name: &str) {
    let sent = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
}

/// Whether the file ends with an RRD footer (what `rerun rrd verify` insists on).
fn has_footer(path: &Path) -> bool {
    let file = std::fs::File::open(path).unwrap();
    let mut messages = DecoderApp::decode_lazy(BufReader::new(file));
    for msg in messages.by_ref() {
        let _ = msg.expect("decodes");
    }
    !messages.rrd_manifests().expect("manifests").is_empty()
}

/// Waits until the command has written a stderr line holding `marker` (its sign that the
/// work to be stopped is under way), and returns what it wrote so far; the rest of its
/// stderr is read on and handed back with its output by [`stop_read`].
fn wait_for_line(child: &mut Child, marker: &str) -> std::sync::mpsc::Receiver<String> {
    let stderr = child.stderr.take().expect("stderr is piped");
    let (lines, received) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if lines.send(line).is_err() {
                break;
            }
        }
    });
    let start = Instant::now();
    let mut seen = String::new();
    loop {
        match received.recv_timeout(Duration::from_millis(20)) {
            Ok(line) => {
                let found = line.contains(marker);
                seen.push_str(&line);
                seen.push('\n');
                if found {
                    let (rest, forwarded) = std::sync::mpsc::channel();
                    let _ = rest.send(seen);
                    std::thread::spawn(move || {
                        for line in received {
                            if rest.send(format!("{line}\n")).is_err() {
                                break;
                            }
                        }
                    });
                    return forwarded;
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                panic!("the command ended before writing {marker:?}: {seen}")
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "timed out: {seen}"
        );
    }
}

/// [`stop`] for a command whose stderr [`wait_for_line`] reads: its output, stderr included.
fn stop_read(
    child: Child,
    name: &str,
    stderr: std::sync::mpsc::Receiver<String>,
) -> std::process::Output {
    let mut out = stop(child, name);
    out.stderr = stderr.iter().collect::<String>().into_bytes();
    out
}

/// Waits until `path` exists and `ready` holds for its bytes.
fn wait_for(child: &mut Child, path: &Path, ready: impl Fn(&[u8]) -> bool) {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stderr = String::new();
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut stderr)
                .unwrap();
            panic!("the command ended ({status}) before it could be stopped: {stderr}");
        }
        if std::fs::read(path).is_ok_and(|bytes| ready(&bytes)) {
            return;
        }
        assert!(start.elapsed() < Duration::from_secs(300), "timed out");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn sigterm_stops_evolve_like_ctrl_c_with_status_143_and_a_closed_recording() {
    let dir = fresh_dir("sigterm-evolve");
    let mut child = spikewalk()
        .args(["evolve", "--preset", "paper", "--populations", "2"])
        .args(["--popsize", "4", "--steps", "150", "--generations", "50"])
        .args(["--threads", "1", "--out"])
        .arg(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&mut child, &dir.join("manifest.json"), |bytes| {
        serde_json::from_slice::<serde_json::Value>(bytes)
            .is_ok_and(|m| m["completed_generations"].as_u64().unwrap_or(0) >= 2)
    });
    signal(&child, "TERM");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert!(stderr.contains("SIGTERM"), "{stderr}");
    assert!(
        stderr.contains("resume with:") && stderr.contains("evolve --resume --out"),
        "{stderr}"
    );
    let manifest = read_json(&dir.join("manifest.json"));
    assert_eq!(manifest["status"], "interrupted");
    assert!(has_footer(&dir.join("recording.rrd")));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn sigterm_stops_a_long_replay_before_its_end_with_a_readable_recording() {
    let dir = fresh_dir("sigterm-replay");
    let genome = genome_file(&dir, 100);
    let rrd = dir.join("replay.rrd");
    let mut child = spikewalk()
        .args(["replay", "--steps", "200000", "--genome"])
        .arg(&genome)
        .arg("--save")
        .arg(&rrd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The replay says when its episode is under way.
    let stderr = wait_for_line(&mut child, "simulating 200000 steps");
    let out = stop_read(child, "TERM", stderr);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert!(has_footer(&rrd), "{stderr}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// `lesion --save DIR/lesion.rrd --out DIR/study` of `genome` with `steps`-step episodes.
fn recorded_lesion(dir: &Path, genome: &Path, steps: usize) -> Child {
    spikewalk()
        .args(["lesion", "--steps", &steps.to_string(), "--genome"])
        .arg(genome)
        .arg("--out")
        .arg(dir.join("study"))
        .arg("--save")
        .arg(dir.join("lesion.rrd"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn ctrl_c_stops_a_recorded_lesion_study_in_its_episodes_promptly_with_a_readable_recording() {
    let dir = fresh_dir("sigint-lesion-episodes");
    let genome = genome_file(&dir, 100);
    let rrd = dir.join("lesion.rrd");
    let mut child = recorded_lesion(&dir, &genome, 30000);
    // The study says when its episodes, which take many seconds here, are under way.
    let stderr = wait_for_line(&mut child, "lesion study: 9 episodes of 30000 steps");
    let out = stop_read(child, "INT", stderr);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("interrupted before the study's files were written"),
        "{stderr}"
    );
    assert!(!dir.join("study/summary.json").exists());
    assert!(has_footer(&rrd), "{stderr}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn sigterm_stops_a_recorded_lesion_study_with_a_readable_recording() {
    let dir = fresh_dir("sigterm-lesion");
    let genome = genome_file(&dir, 100);
    let rrd = dir.join("lesion.rrd");
    let mut child = recorded_lesion(&dir, &genome, 1000);
    // The study's files are written before the replays are sent.
    wait_for(&mut child, &dir.join("study/summary.json"), |_| true);
    signal(&child, "TERM");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.success() {
        // The recording finished before the signal arrived: nothing left to test.
        eprintln!("the study ended before SIGTERM reached it");
    } else {
        assert_eq!(out.status.code(), Some(143), "{stderr}");
        assert!(stderr.contains("interrupted"), "{stderr}");
    }
    assert!(has_footer(&rrd), "{stderr}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_genome_replays_the_stored_robot_after_the_robot_file_is_edited() {
    let dir = fresh_dir("stored-robot");
    let robot = dir.join("bot.json");
    std::fs::copy(robot_file("ubot.json"), &robot).unwrap();
    let run = dir.join("run");
    let out = spikewalk()
        .args(["evolve", "--preset", "paper", "--populations", "1"])
        .args(["--popsize", "4", "--steps", "100", "--generations", "1"])
        .arg("--robot")
        .arg(&robot)
        .args(["--no-viz", "--out"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(out.status.success());
    let fitness = |stdout: &[u8]| {
        String::from_utf8_lossy(stdout)
            .lines()
            .find_map(|line| line.strip_prefix("fitness ").map(str::to_owned))
            .expect("a fitness line")
    };
    let best = run.join("best.json");
    let before = spikewalk()
        .arg("run")
        .arg("--genome")
        .arg(&best)
        .output()
        .unwrap();
    assert!(before.status.success());
    // Edit the robot: one soft voxel becomes rigid.
    let text = std::fs::read_to_string(&robot).unwrap();
    let edited = text.replacen("2,", "1,", 1);
    assert_ne!(edited, text, "the robot file has a soft voxel to change");
    std::fs::write(&robot, edited).unwrap();
    let after = spikewalk()
        .arg("run")
        .arg("--genome")
        .arg(&best)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&after.stderr);
    assert!(after.status.success(), "{stderr}");
    assert_eq!(fitness(&after.stdout), fitness(&before.stdout));
    assert!(stderr.contains("has changed"), "{stderr}");
    assert!(stderr.contains("using the copy stored"), "{stderr}");
    // From another working directory, and with the file gone, the stored copy still serves.
    std::fs::remove_file(&robot).unwrap();
    let elsewhere = spikewalk()
        .current_dir(std::env::temp_dir())
        .arg("run")
        .arg("--genome")
        .arg(&best)
        .output()
        .unwrap();
    assert!(
        elsewhere.status.success(),
        "{}",
        String::from_utf8_lossy(&elsewhere.stderr)
    );
    assert_eq!(fitness(&elsewhere.stdout), fitness(&before.stdout));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn evolve_refuses_to_overwrite_a_recording_in_a_directory_without_a_run() {
    let dir = fresh_dir("keep-recording");
    std::fs::write(dir.join("recording.rrd"), b"a user's recording").unwrap();
    let out = spikewalk()
        .args(["evolve", "--preset", "paper", "--populations", "1"])
        .args([
            "--popsize",
            "4",
            "--steps",
            "100",
            "--generations",
            "1",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.starts_with("error: ") && stderr.contains("would overwrite"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(dir.join("recording.rrd")).unwrap(),
        b"a user's recording"
    );
    assert!(!dir.join("manifest.json").exists());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn merge_of_an_incomplete_array_lists_what_is_missing_and_fails() {
    let dir = fresh_dir("merge-incomplete");
    let task = |index: &str| {
        spikewalk()
            .args(["evolve", "--preset", "paper", "--populations", "3"])
            .args(["--popsize", "4", "--steps", "100", "--generations", "2"])
            .args(["--no-viz", "--population-index", index, "--out"])
            .arg(&dir)
            .output()
            .unwrap()
    };
    assert!(task("0").status.success());
    assert!(task("2").status.success());
    let out = spikewalk().arg("merge").arg(&dir).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("population(s) 1 have no task files"),
        "{stderr}"
    );
    assert!(task("1").status.success());
    let out = spikewalk().arg("merge").arg(&dir).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(read_json(&dir.join("manifest.json"))["status"], "complete");
    std::fs::remove_dir_all(dir).unwrap();
}

/// A directory name that is not UTF-8 (byte 0xff), under `dir`.
fn non_utf8_dir(dir: &Path, stem: &str) -> std::path::PathBuf {
    use std::os::unix::ffi::OsStrExt;
    let mut name = stem.as_bytes().to_vec();
    name.push(0xff);
    dir.join(std::ffi::OsStr::from_bytes(&name))
}

/// Runs `command`, as printed, in bash, and returns its output.
fn run_in_bash(command: &str) -> std::process::Output {
    Command::new("bash")
        .args(["-c", command])
        .output()
        .expect("bash runs")
}

#[test]
fn a_non_utf8_out_directory_is_printed_so_the_resume_command_runs_as_it_stands() {
    let root = fresh_dir("sigterm-non-utf8");
    let study = non_utf8_dir(&root, "study");
    let mut child = spikewalk()
        .args([
            "study",
            "--seeds",
            "1,2",
            "--populations",
            "1",
            "--popsize",
            "4",
        ])
        .args(["--steps", "150", "--generations", "20", "--threads", "1"])
        .arg("--out")
        .arg(&study)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&mut child, &study.join("seed-1/manifest.json"), |bytes| {
        serde_json::from_slice::<serde_json::Value>(bytes)
            .is_ok_and(|m| m["completed_generations"].as_u64().unwrap_or(0) >= 1)
    });
    let out = stop(child, "TERM");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let command = stderr
        .lines()
        .find_map(|line| line.split("continue with the same command: ").nth(1))
        .unwrap_or_else(|| panic!("no command in {stderr}"));
    assert!(command.contains(r"study\xff'"), "{command}");
    let resumed = run_in_bash(command);
    let resumed_err = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{command}: {resumed_err}");

    // evolve's resume hint names the same directory.
    let run = non_utf8_dir(&root, "run");
    let mut child = spikewalk()
        .args([
            "evolve",
            "--populations",
            "1",
            "--popsize",
            "4",
            "--steps",
            "150",
        ])
        .args(["--generations", "20", "--threads", "1", "--no-viz", "--out"])
        .arg(&run)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&mut child, &run.join("manifest.json"), |bytes| {
        serde_json::from_slice::<serde_json::Value>(bytes)
            .is_ok_and(|m| m["completed_generations"].as_u64().unwrap_or(0) >= 1)
    });
    let out = stop(child, "TERM");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    let resume = stderr
        .lines()
        .find_map(|line| line.split("resume with: ").nth(1))
        .unwrap_or_else(|| panic!("no resume command in {stderr}"));
    let resume = resume.split(" (").next().unwrap();
    assert!(resume.contains(r"run\xff'"), "{resume}");
    let resumed = run_in_bash(resume);
    let resumed_err = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{resume}: {resumed_err}");
    std::fs::remove_dir_all(root).unwrap();
}

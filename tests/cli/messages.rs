//! What the commands say about odd input and odd episodes: a clear line naming the file, the
//! row or the step, never a panic, a raw control character or a silent wrong result.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::support::cli::{arg, assert_refused, genome_file, run_ok, spikewalk, stderr_of};
use crate::support::{fresh_dir, read_csv, robot_file};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `trace` of the shipped Ubot on the platform with `actions`, into `out`.
fn trace_ubot(actions: &Path, out: &Path) -> Output {
    spikewalk(&[
        "trace",
        "--world",
        &arg(&robot_file("platform.json")),
        "--robot",
        &arg(&robot_file("ubot.json")),
        "--at",
        "3,1",
        "--actions",
        &arg(actions),
        "--out",
        &arg(out),
    ])
}

/// An actions table for the Ubot's 8 actuators: `value(t)` for every actuator at row t.
fn ubot_actions(dir: &Path, name: &str, rows: usize, value: impl Fn(usize) -> f64) -> PathBuf {
    let mut text = String::from("t,a0,a1,a2,a3,a4,a5,a6,a7\n");
    for t in 0..rows {
        text.push_str(&t.to_string());
        for _ in 0..8 {
            text.push_str(&format!(",{:?}", value(t)));
        }
        text.push('\n');
    }
    write(dir, name, &text)
}

const EMPTY_OBJECT: &str = r#"{"grid_width": 5, "grid_height": 5, "objects": {"ghost": {
    "indices": [0, 1], "types": [0, 0], "neighbors": {"0": [], "1": []}}}}"#;

#[test]
fn an_object_of_empty_voxels_is_refused_by_trace_and_evolve() {
    let dir = fresh_dir("messages-empty-object");
    let ghost = arg(&write(&dir, "ghost.json", EMPTY_OBJECT));
    let passive = write(
        &dir,
        "box.json",
        r#"{"grid_width": 1, "grid_height": 1, "objects": {"box": {
            "indices": [0], "types": [1], "neighbors": {"0": []}}}}"#,
    );
    let out = arg(&dir.join("out.csv"));
    let platform = arg(&robot_file("platform.json"));
    for (world, robot) in [
        (platform.as_str(), ghost.as_str()),
        (&ghost, &arg(&passive)),
    ] {
        assert_refused(
            &[
                "trace", "--world", world, "--robot", robot, "--at", "3,1", "--steps", "5",
                "--out", &out,
            ],
            &["ghost.json", "\"ghost\"", "has no voxels"],
        );
    }
    let run = arg(&dir.join("run"));
    assert_refused(
        &[
            "evolve",
            "--robot",
            &ghost,
            "--steps",
            "24",
            "--popsize",
            "4",
            "--generations",
            "1",
            "--no-viz",
            "--out",
            &run,
        ],
        &["ghost.json", "has no voxels"],
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn trace_names_the_steps_evogyms_self_collision_test_aborted() {
    let dir = fresh_dir("messages-self-collision");
    // Huge targets for three rows make the robot fold into itself; EvoGym then aborts every
    // later step and the positions stay frozen.
    let actions = ubot_actions(&dir, "huge.csv", 30, |t| {
        if (5..8).contains(&t) {
            1e6
        } else {
            1.0
        }
    });
    let out = dir.join("huge_out.csv");
    let output = trace_ubot(&actions, &out);
    assert!(output.status.success(), "{}", stderr_of(&output));
    let (_, rows) = read_csv(&out);
    let frozen: Vec<usize> = (0..30)
        .filter(|&t| rows[t][1..] == rows[t + 1][1..])
        .collect();
    assert!(!frozen.is_empty(), "the huge actions freeze the robot");
    let (first, last) = (frozen[0], *frozen.last().unwrap());
    assert_eq!(frozen, (first..=last).collect::<Vec<_>>(), "one run");
    let stderr = stderr_of(&output);
    assert!(
        stderr.contains(&format!(
            "self-collision test aborted {} of 30 steps (t -> t + 1 for t = {first}-{last})",
            frozen.len()
        )),
        "{stderr}"
    );
    // An ordinary run says nothing.
    let calm = ubot_actions(&dir, "calm.csv", 30, |_| 1.0);
    let output = trace_ubot(&calm, &dir.join("calm_out.csv"));
    assert!(output.status.success());
    assert!(!stderr_of(&output).contains("self-collision"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_huge_van_rossum_tau_gives_finite_distances_and_zero_for_identical_trains() {
    let dir = fresh_dir("messages-tau");
    let genome = arg(&genome_file(&dir, 240));
    let out = dir.join("lesion");
    run_ok(&[
        "lesion",
        "--genome",
        &genome,
        "--tau",
        "1e300",
        "--out",
        &arg(&out),
    ]);
    // Labelled matrices: a header row, then the lesioned actuator's label and its values.
    let matrix = |name: &str| -> Vec<Vec<f64>> {
        std::fs::read_to_string(out.join(name))
            .unwrap()
            .lines()
            .skip(1)
            .map(|line| {
                line.split(',')
                    .skip(1)
                    .map(|v| v.parse().unwrap())
                    .collect()
            })
            .collect()
    };
    let distances = matrix("van_rossum.csv");
    let differences = matrix("spike_difference.csv");
    assert_eq!(distances.len(), 8);
    let mut identical = 0;
    for (distance_row, difference_row) in distances.iter().zip(&differences) {
        for (&distance, &difference) in distance_row.iter().zip(difference_row) {
            assert!(distance.is_finite(), "{distance}");
            if difference == 0.0 {
                assert_eq!(distance, 0.0, "identical trains are at distance 0");
                identical += 1;
            }
        }
    }
    assert!(identical > 0, "some trains are identical");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_nan_gene_is_named_with_its_file_and_place() {
    let dir = fresh_dir("messages-nan");
    let genome = genome_file(&dir, 60);
    // Python's json module writes float('nan') as a bare NaN.
    let text = std::fs::read_to_string(&genome).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["genome"][3] = serde_json::Value::String("@".into());
    let text = serde_json::to_string(&value)
        .unwrap()
        .replace("\"@\"", "NaN");
    let nan_json = write(&dir, "nan.json", &text);
    assert_refused(
        &["run", "--genome", &arg(&nan_json)],
        &["nan.json", "gene 3", "NaN is not a valid gene"],
    );
    let fitness_nan = text
        .replace("NaN", "0.5")
        .replace("\"fitness\":null", "\"fitness\":NaN");
    let fitness_json = write(&dir, "fitness_nan.json", &fitness_nan);
    assert_refused(
        &["run", "--genome", &arg(&fitness_json)],
        &["fitness_nan.json", "NaN at line 1", "JSON has no NaN"],
    );
    let mut csv = String::from("generation,best_fitness,best_so_far");
    for i in 0..72 {
        csv.push_str(&format!(",weight{i}"));
    }
    csv.push('\n');
    for (generation, bad) in [(0, false), (1, true)] {
        csv.push_str(&format!("{generation},90,90"));
        for i in 0..72 {
            csv.push_str(if bad && i == 5 { ",nan" } else { ",0.5" });
        }
        csv.push('\n');
    }
    let nan_csv = arg(&write(&dir, "nan.csv", &csv));
    assert_refused(
        &["run", "--genome", &nan_csv, "--generation", "1"],
        &[
            "nan.csv",
            "data row 2 (generation 1), weight5",
            "NaN is not a valid gene",
        ],
    );
    // The row without NaN still runs.
    run_ok(&[
        "run",
        "--genome",
        &nan_csv,
        "--generation",
        "0",
        "--steps",
        "24",
    ]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn trace_messages_count_actuators_and_escape_control_characters() {
    let dir = fresh_dir("messages-trace");
    let one = arg(&crate::support::data("single_h_actuator.json"));
    let platform = arg(&robot_file("platform.json"));
    let out = arg(&dir.join("out.csv"));
    assert_refused(
        &[
            "trace", "--world", &platform, "--robot", &one, "--at", "3,1", "--out", &out,
        ],
        &["the robot has 1 actuator:", "(header t,a0)"],
    );
    let nul = arg(&write(&dir, "nul.csv", "t,a\u{0}b\n0,1\n"));
    let output = spikewalk(&[
        "trace",
        "--world",
        &platform,
        "--robot",
        &one,
        "--at",
        "3,1",
        "--actions",
        &nul,
        "--out",
        &out,
    ]);
    assert!(!output.status.success());
    assert!(!output.stderr.contains(&0), "no raw NUL in the message");
    let stderr = stderr_of(&output);
    assert!(
        stderr.contains("`t,a\\0b` but the robot has 1 actuator, so it must be `t,a0`"),
        "{stderr}"
    );
    // A table with a header and no rows is not a run of 0 steps.
    let header_only = arg(&write(&dir, "header.csv", "t,a0\n"));
    assert_refused(
        &[
            "trace",
            "--world",
            &platform,
            "--robot",
            &one,
            "--at",
            "3,1",
            "--actions",
            &header_only,
            "--out",
            &out,
        ],
        &["header.csv", "no rows"],
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn an_out_path_that_is_a_file_is_named_as_such() {
    let dir = fresh_dir("messages-out-file");
    let file = arg(&write(&dir, "taken", "a user's file"));
    assert_refused(
        &[
            "evolve",
            "--steps",
            "24",
            "--popsize",
            "4",
            "--generations",
            "1",
            "--no-viz",
            "--out",
            &file,
        ],
        &["taken", "is a file, not a directory"],
    );
    let genome = arg(&genome_file(&dir, 60));
    assert_refused(
        &["lesion", "--genome", &genome, "--out", &file],
        &["taken", "is a file, not a directory"],
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("taken")).unwrap(),
        "a user's file"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn resume_refuses_to_shorten_a_run() {
    let dir = fresh_dir("messages-shorten");
    let run = arg(&dir.join("run"));
    let flags = [
        "--steps",
        "24",
        "--popsize",
        "4",
        "--populations",
        "1",
        "--no-viz",
        "--out",
        &run,
    ];
    let mut first = vec!["evolve", "--generations", "3"];
    first.extend(flags);
    run_ok(&first);
    let mut resume = vec!["evolve", "--resume", "--generations", "2"];
    resume.extend(flags);
    assert_refused(
        &resume,
        &["--generations 2 is fewer than the 3 generations already complete"],
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn log_csv_columns_are_control_updates_as_help_says() {
    let dir = fresh_dir("messages-log-csv");
    let help = String::from_utf8_lossy(&run_ok(&["run", "--help"]).stdout).into_owned();
    let help = help.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        help.contains("stepN is the N-th control update, not the N-th physics step"),
        "{help}"
    );
    // 30 steps with a control update every 12 (steps 0, 12, 24): three columns.
    let genome = arg(&genome_file(&dir, 30));
    let log = dir.join("log.csv");
    run_ok(&["run", "--genome", &genome, "--log-csv", &arg(&log)]);
    let text = std::fs::read_to_string(&log).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(header, "SNN,layer,neuron,log,step0,step1,step2");
    std::fs::remove_dir_all(dir).unwrap();
}

//! `spikewalk trace`: the command-line contract other tools depend on.

use crate::support::cli::spikewalk;
use std::process::Output;

use crate::support::{read_csv, reference, robot_file};

fn out_path(name: &str) -> crate::support::TestFile {
    crate::support::test_path(name)
}

fn path_str(p: &std::path::Path) -> String {
    p.to_str().unwrap().to_owned()
}

fn assert_fails_with(output: &Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "must fail: {stderr}");
    assert!(stderr.contains(needle), "stderr lacks {needle:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "no panic: {stderr}");
}

#[test]
fn trace_reproduces_the_square_reference_run_and_edge_table() {
    let out = out_path("square.csv");
    let edges = out_path("edges.csv");
    let output = spikewalk(&[
        "trace",
        "--world",
        &path_str(&robot_file("platform.json")),
        "--robot",
        &path_str(&robot_file("ubot.json")),
        "--at",
        "3,1",
        "--actions",
        &path_str(&reference("ubot_square_actions.csv")),
        "--out",
        &path_str(&out),
        "--edges",
        &path_str(&edges),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(&edges).unwrap(),
        std::fs::read_to_string(reference("ubot_world_edges.csv")).unwrap()
    );
    let (header, rows) = read_csv(&out);
    let (ref_header, ref_rows) = read_csv(&reference("ubot_square_pos.csv"));
    assert_eq!(header, ref_header);
    assert_eq!(rows.len(), 1001, "t = 0..=1000");
    for expected in &ref_rows {
        let t = expected[0] as usize;
        let found = &rows[t];
        assert_eq!(found[0] as usize, t);
        for (c, (f, e)) in found.iter().zip(expected).enumerate() {
            assert_eq!(f.to_bits(), e.to_bits(), "t {t}, column {}", header[c]);
        }
    }
}

#[test]
fn trace_steps_limits_the_run() {
    let out = out_path("short.csv");
    let output = spikewalk(&[
        "trace",
        "--world",
        &path_str(&robot_file("platform.json")),
        "--robot",
        &path_str(&robot_file("ubot.json")),
        "--at",
        "3,1",
        "--actions",
        &path_str(&reference("ubot_random_actions.csv")),
        "--steps",
        "5",
        "--out",
        &path_str(&out),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let (_, rows) = read_csv(&out);
    assert_eq!(rows.len(), 6);
}

#[test]
fn trace_of_a_passive_robot_needs_no_actions() {
    let robot = out_path("passive.json");
    std::fs::write(
        &robot,
        r#"{"grid_width": 2, "grid_height": 1, "objects": {"block": {
            "indices": [0, 1], "types": [1, 2], "neighbors": {"0": [1], "1": [0]}}}}"#,
    )
    .unwrap();
    let out = out_path("passive.csv");
    let args = |steps: Option<&str>| {
        let mut args = vec![
            "trace".to_owned(),
            "--world".into(),
            path_str(&robot_file("platform.json")),
            "--robot".into(),
            path_str(&robot),
            "--at".into(),
            "10,2".into(),
            "--out".into(),
            path_str(&out),
        ];
        if let Some(steps) = steps {
            args.extend(["--steps".into(), steps.into()]);
        }
        args
    };
    let run = |args: Vec<String>| {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        spikewalk(&refs)
    };
    let output = run(args(Some("20")));
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let (header, rows) = read_csv(&out);
    assert_eq!(
        header.len(),
        1 + 2 * 6,
        "two voxels side by side have 6 points"
    );
    assert_eq!(rows.len(), 21);
    assert!(
        rows[20][7] < rows[0][7],
        "the block falls toward the platform"
    );
    assert_fails_with(&run(args(None)), "say how long with --steps N");
}

#[test]
fn trace_rejects_bad_input_with_a_clear_message() {
    let world = path_str(&robot_file("platform.json"));
    let robot = path_str(&robot_file("ubot.json"));
    let actions = path_str(&reference("ubot_square_actions.csv"));
    let out = path_str(&out_path("never.csv"));
    let run = |at: &str, actions: &str, extra: &[&str]| {
        let mut args = vec![
            "trace",
            "--world",
            &world,
            "--robot",
            &robot,
            "--at",
            at,
            "--actions",
            actions,
            "--out",
            &out,
        ];
        args.extend_from_slice(extra);
        spikewalk(&args)
    };
    assert_fails_with(&run("3", &actions, &[]), "expected X,Y (two integers)");
    assert_fails_with(
        &run("3,0", &actions, &[]),
        "overlaps object \"new_object_1\"",
    );
    assert_fails_with(&run("-2,1", &actions, &[]), "is outside the world");
    assert_fails_with(
        &run("3,1", &actions, &["--steps", "1001"]),
        "--steps 1001 asks for more steps than the 1000 rows",
    );
    let wrong_header = out_path("wrong_header.csv");
    std::fs::write(&wrong_header, "t,a0,a1\n0,1.0,1.0\n").unwrap();
    assert_fails_with(
        &run("3,1", &path_str(&wrong_header), &[]),
        "the robot has 8 actuators, so it must be `t,a0,a1,a2,a3,a4,a5,a6,a7`",
    );
    let not_a_number = out_path("nan.csv");
    std::fs::write(
        &not_a_number,
        "t,a0,a1,a2,a3,a4,a5,a6,a7\n0,1,1,1,1,x,1,1,1\n",
    )
    .unwrap();
    assert_fails_with(
        &run("3,1", &path_str(&not_a_number), &[]),
        "line 2: a4 = \"x\" is not a number",
    );
    assert_fails_with(
        &run("3,1", "no/such/actions.csv", &[]),
        "no/such/actions.csv",
    );
}

#[test]
fn trace_on_a_world_without_objects_reproduces_evogyms_bare_ground_run() {
    let out = out_path("bare_square.csv");
    let world = path_str(&reference("bare_ground_world.json"));
    let robot = path_str(&robot_file("ubot.json"));
    let actions = path_str(&reference("ubot_square_actions.csv"));
    let args = |at: &'static str, robot: &str| -> Vec<String> {
        [
            "trace",
            "--world",
            &world,
            "--robot",
            robot,
            "--at",
            at,
            "--actions",
            &actions,
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([path_str(&out)])
        .collect()
    };
    let run = |args: Vec<String>| {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        spikewalk(&refs)
    };
    let output = run(args("3,2", &robot));
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let (header, rows) = read_csv(&out);
    let (ref_header, ref_rows) = read_csv(&reference("ubot_bare_square_pos.csv"));
    assert_eq!(header, ref_header);
    assert_eq!(rows.len(), 1001, "t = 0..=1000");
    for expected in &ref_rows {
        let t = expected[0] as usize;
        for (c, (f, e)) in rows[t].iter().zip(expected).enumerate() {
            assert_eq!(f.to_bits(), e.to_bits(), "t {t}, column {}", header[c]);
        }
    }

    // Bad input on the bare ground still ends with one line naming the problem.
    let one_line = |output: &Output, needle: &str| {
        assert_fails_with(output, needle);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    };
    one_line(&run(args("3,-1", &robot)), "is outside the world");
    let empty = out_path("no_robot.json");
    std::fs::write(
        &empty,
        r#"{"grid_width": 5, "grid_height": 5, "objects": {}}"#,
    )
    .unwrap();
    one_line(
        &run(args("3,2", &path_str(&empty))),
        "a robot file must hold exactly one object, this one holds 0",
    );
}

//! Telemetry on the Ubot's initial geometry (docs/control.md §5).

use crate::support::control::{f64s, reference, seeded_genome, snn_settings, ubot, usizes};
use spikewalk_engine::control::telemetry::{
    actuator_centre, actuator_centres, actuator_length, all_dist_inputs, bottom_row_points,
    corner_inputs, robot_corners, scale_inputs, ActuatorAxis, RobotCorners,
};
use spikewalk_engine::control::{ControlError, Controller, SnnController, SnnInput};

fn tolerance() -> f64 {
    reference("control_ubot_geometry.json")["values_rounded_to"]
        .as_f64()
        .unwrap()
}

#[test]
fn ubot_robot_corners_are_points_0_and_31() {
    let robot = ubot();
    let expected = &robot.geometry["robot_corners"];
    let corners = robot_corners(&robot.xs, &robot.ys).unwrap();
    assert_eq!(
        corners,
        RobotCorners {
            top_left: expected["top_left"].as_u64().unwrap() as usize,
            bottom_right: expected["bottom_right"].as_u64().unwrap() as usize,
        }
    );
}

#[test]
fn ubot_bottom_row_is_points_28_to_31() {
    let robot = ubot();
    assert_eq!(
        bottom_row_points(&robot.ys),
        usizes(&robot.geometry["bottom_row_points"])
    );
}

#[test]
fn ubot_actuator_centres_match_the_spec_table() {
    let robot = ubot();
    let mut centres = vec![[0.0; 2]; robot.actuator_corners.len()];
    actuator_centres(&robot.xs, &robot.ys, &robot.actuator_corners, &mut centres);
    for (actuator, entry) in robot.geometry["actuators"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let expected = f64s(&entry["centre"]);
        assert_eq!(centres[actuator].to_vec(), expected, "actuator {actuator}");
    }
}

#[test]
fn ubot_corner_inputs_match_the_initial_distances() {
    let robot = ubot();
    let mut centres = vec![[0.0; 2]; robot.actuator_corners.len()];
    actuator_centres(&robot.xs, &robot.ys, &robot.actuator_corners, &mut centres);
    let corners = robot_corners(&robot.xs, &robot.ys).unwrap();
    let mut inputs = vec![0.0; 2 * centres.len()];
    corner_inputs(&robot.xs, &robot.ys, &centres, corners, &mut inputs);
    for (actuator, entry) in robot.geometry["actuators"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let expected = [
            entry["d_tl"].as_f64().unwrap(),
            entry["d_br"].as_f64().unwrap(),
        ];
        for (k, e) in expected.iter().enumerate() {
            let found = inputs[2 * actuator + k];
            assert!(
                (found - e).abs() <= tolerance(),
                "actuator {actuator} input {k}: {found}"
            );
        }
    }
    // Exact values for actuator 0: sqrt(2.5) and sqrt(32.5).
    assert_eq!(inputs[0], 2.5f64.sqrt());
    assert_eq!(inputs[1], 32.5f64.sqrt());
}

#[test]
fn ubot_all_dist_inputs_of_actuator_0_match_the_spec() {
    let robot = ubot();
    let n = robot.actuator_corners.len();
    let mut centres = vec![[0.0; 2]; n];
    actuator_centres(&robot.xs, &robot.ys, &robot.actuator_corners, &mut centres);
    let mut inputs = vec![0.0; n * (n - 1)];
    all_dist_inputs(&centres, &mut inputs);
    let expected = f64s(&robot.geometry["all_dist_actuator_0"]);
    for (k, e) in expected.iter().enumerate() {
        assert!(
            (inputs[k] - e).abs() <= tolerance(),
            "input {k}: {}",
            inputs[k]
        );
    }
    // Actuator 3 skips itself: its first input is the distance to actuator 0.
    assert_eq!(inputs[3 * (n - 1)], 2.0);
}

#[test]
fn input_scaling_reproduces_the_spec_example() {
    // The example's init is actuator 0's exact initial corner distances (listed rounded).
    let robot = ubot();
    let example = &robot.geometry["scaling_example"];
    let mut centres = vec![[0.0; 2]; robot.actuator_corners.len()];
    actuator_centres(&robot.xs, &robot.ys, &robot.actuator_corners, &mut centres);
    let corners = robot_corners(&robot.xs, &robot.ys).unwrap();
    let mut initial = vec![0.0; 2 * centres.len()];
    corner_inputs(&robot.xs, &robot.ys, &centres, corners, &mut initial);
    let init = &initial[..2];
    for (found, listed) in init.iter().zip(f64s(&example["init"])) {
        assert!(
            (found - listed).abs() <= tolerance(),
            "init {found} vs {listed}"
        );
    }
    let current = f64s(&example["current"]);
    let mut scaled = vec![0.0; 2];
    scale_inputs(init, &current, &mut scaled);
    for (found, expected) in scaled.iter().zip(f64s(&example["scaled"])) {
        assert!(
            (found - expected).abs() <= tolerance(),
            "{found} vs {expected}"
        );
    }
    // A 10 % stretch gives 2, a 10 % shrink 0.
    scale_inputs(&[2.0, 2.0], &[2.2, 1.8], &mut scaled);
    assert!((scaled[0] - 2.0).abs() < 1e-12 && scaled[1].abs() < 1e-12);
}

#[test]
fn scaled_inputs_are_exactly_one_at_the_first_control_update() {
    let robot = ubot();
    for input in [SnnInput::Corners, SnnInput::AllDist] {
        let mut controller = SnnController::new(
            &robot.actuator_corners,
            robot.xs.len(),
            snn_settings(input, true),
        )
        .unwrap();
        let genome = seeded_genome(controller.genome_len(), 5);
        controller.reset(&genome, &robot.xs, &robot.ys).unwrap();
        let mut actions = vec![0.0; robot.actuator_corners.len()];
        controller
            .act(0, &robot.xs, &robot.ys, &mut actions)
            .unwrap();
        let probe = controller.probe();
        assert!(!probe.fed_inputs.is_empty());
        assert!(
            probe.fed_inputs.iter().all(|&v| v == 1.0),
            "{input:?}: {:?}",
            probe.fed_inputs
        );
        assert_eq!(probe.raw_inputs, controller.initial_inputs());
    }
}

#[test]
fn unscaled_inputs_are_the_raw_distances() {
    let robot = ubot();
    let mut controller = SnnController::new(
        &robot.actuator_corners,
        robot.xs.len(),
        snn_settings(SnnInput::Corners, false),
    )
    .unwrap();
    controller
        .reset(&seeded_genome(72, 1), &robot.xs, &robot.ys)
        .unwrap();
    let mut actions = vec![0.0; 8];
    controller
        .act(0, &robot.xs, &robot.ys, &mut actions)
        .unwrap();
    let probe = controller.probe();
    assert_eq!(probe.fed_inputs, probe.raw_inputs);
    assert_eq!(probe.fed_inputs[0], 2.5f64.sqrt());
    assert!(actions.iter().all(|&a| a == 0.6 || a == 1.6));
}

#[test]
fn zero_initial_input_is_rejected_when_scaling() {
    // Two actuators whose centres coincide: all_dist starts at 0.
    let corners = [[0, 1, 2, 3], [0, 1, 2, 3]];
    let xs = [0.0, 1.0, 0.0, 1.0];
    let ys = [1.0, 1.0, 0.0, 0.0];
    let mut scaled =
        SnnController::new(&corners, 4, snn_settings(SnnInput::AllDist, true)).unwrap();
    let genome = seeded_genome(scaled.genome_len(), 2);
    let err = scaled.reset(&genome, &xs, &ys).unwrap_err();
    assert_eq!(
        err,
        ControlError::ZeroInitialInput {
            actuator: 0,
            input: 0
        }
    );
    assert!(err.to_string().contains("scale_inputs"));
    let mut actions = [0.0; 2];
    assert_eq!(
        scaled.act(0, &xs, &ys, &mut actions),
        Err(ControlError::NotReset),
        "a failed reset leaves the controller unusable"
    );
    let mut raw = SnnController::new(&corners, 4, snn_settings(SnnInput::AllDist, false)).unwrap();
    assert!(raw.reset(&genome, &xs, &ys).is_ok(), "raw inputs may be 0");
}

#[test]
fn robot_corner_falls_back_to_the_nearest_point_lowest_index_first() {
    // A diamond: no point on the bounding-box corners (0, 2) and (2, 0).
    // Points 0 (1, 2) and 1 (0, 1) are equally near (0, 2); 2 (2, 1) and 3 (1, 0) near (2, 0).
    let xs = [1.0, 0.0, 2.0, 1.0];
    let ys = [2.0, 1.0, 1.0, 0.0];
    let corners = robot_corners(&xs, &ys).unwrap();
    assert_eq!(corners.top_left, 0);
    assert_eq!(corners.bottom_right, 2);
    assert!(robot_corners(&[], &[]).is_none());
}

#[test]
fn actuator_length_averages_the_actuated_edge_pair() {
    // A voxel stretched to width 1.2 at the top and 1.0 at the bottom, height 0.8.
    let xs = [0.0, 1.2, 0.0, 1.0];
    let ys = [0.8, 0.8, 0.0, 0.0];
    let corners = [0, 1, 2, 3];
    assert!((actuator_length(&xs, &ys, &corners, ActuatorAxis::Horizontal) - 1.1).abs() < 1e-12);
    let vertical = actuator_length(&xs, &ys, &corners, ActuatorAxis::Vertical);
    let right_edge = (0.2f64 * 0.2 + 0.8 * 0.8).sqrt();
    assert!((vertical - (0.8 + right_edge) / 2.0).abs() < 1e-12);
    assert_eq!(actuator_centre(&xs, &ys, &corners), [2.2 / 4.0, 0.4]);
}

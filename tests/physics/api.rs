//! The simulation API a controller drives: actions, steps, time and positions.

use std::path::Path;

use spikewalk_physics::world::json::parse_str;
use spikewalk_physics::world::{Scene, VoxelType};
use spikewalk_physics::{PhysicsError, Simulation};

fn stacked_actuators() -> Simulation {
    let floor = parse_str(
        r#"{"grid_width": 3, "grid_height": 1, "objects": {"floor": {
            "indices": [0, 1, 2], "types": [5, 5, 5],
            "neighbors": {"0": [1], "1": [0, 2], "2": [1]}}}}"#,
        Path::new("floor.json"),
    )
    .unwrap();
    // Two horizontal actuators, one above the other, joined: they share one edge.
    let robot = parse_str(
        r#"{"grid_width": 1, "grid_height": 2, "objects": {"tower": {
            "indices": [0, 1], "types": [3, 3], "neighbors": {"0": [1], "1": [0]}}}}"#,
        Path::new("tower.json"),
    )
    .unwrap();
    let scene = Scene::assemble(
        Path::new("floor.json"),
        floor,
        Path::new("tower.json"),
        robot,
        (1, 1),
    )
    .unwrap();
    Simulation::from_scene(&scene)
}

#[test]
fn a_shared_actuated_edge_gets_the_mean_of_its_actuators() {
    let mut sim = stacked_actuators();
    let actuators = sim.actuators().to_vec();
    assert_eq!(actuators.len(), 2);
    assert!(actuators
        .iter()
        .all(|a| a.kind == VoxelType::HorizontalActuator));
    // Top row first: actuator 0 is the upper voxel; its bottom edge is the lower one's top.
    let shared = actuators[0].edges[1];
    assert_eq!(shared, actuators[1].edges[0]);
    sim.set_action(&[1.2, 0.8]).unwrap();
    let length = sim.model().init_length[shared];
    assert_eq!(sim.goal_lengths()[shared], (1.2 + 0.8) * (length / 2.0));
    assert_eq!(sim.goal_lengths()[actuators[0].edges[0]], 1.2 * length);
    assert_eq!(sim.goal_lengths()[actuators[1].edges[1]], 0.8 * length);
}

#[test]
fn an_action_of_the_wrong_length_is_an_error() {
    let mut sim = crate::support::ubot_sim();
    let error = sim.set_action(&[1.0; 7]).unwrap_err();
    assert_eq!(
        error,
        PhysicsError::ActionLength {
            expected: 8,
            found: 7
        }
    );
    assert_eq!(
        error.to_string(),
        "the action has 7 values but the robot has 8 actuators"
    );
}

#[test]
fn each_step_advances_the_clock_and_the_reported_positions() {
    let mut sim = crate::support::ubot_sim();
    let (mut before_x, mut before_y) = (vec![0.0; 32], vec![0.0; 32]);
    sim.robot_positions(&mut before_x, &mut before_y);
    let (x, y) = sim.current_positions();
    for p in 0..32 {
        assert_eq!(before_x[p], x[p] / 0.1, "voxel units are internal / 0.1");
        assert_eq!(before_y[p], y[p] / 0.1);
    }
    sim.set_action(&[1.6; 8]).unwrap();
    assert!(!sim.step().self_collision);
    assert_eq!(sim.time(), 1);
    let (mut after_x, mut after_y) = (vec![0.0; 32], vec![0.0; 32]);
    sim.robot_positions(&mut after_x, &mut after_y);
    assert_ne!(before_x, after_x);
    let (x, _) = sim.current_positions();
    assert_eq!(after_x[0], x[0] / 0.1);
}

#[test]
fn the_platform_never_moves() {
    let mut sim = crate::support::ubot_sim();
    let platform = sim.model().object_index("new_object_1").unwrap();
    assert!(sim.model().objects[platform].is_static);
    let n = sim.model().objects[platform].points.len();
    let (mut x0, mut y0) = (vec![0.0; n], vec![0.0; n]);
    sim.object_positions(platform, &mut x0, &mut y0);
    for t in 0..50 {
        sim.set_action(&[if (t / 12) % 2 == 0 { 1.6 } else { 0.6 }; 8])
            .unwrap();
        sim.step();
    }
    let (mut x1, mut y1) = (vec![0.0; n], vec![0.0; n]);
    sim.object_positions(platform, &mut x1, &mut y1);
    assert_eq!((x0, y0), (x1, y1));
}

//! Bad worlds and robots get a clear error naming the file and the voxel or field.

use std::path::Path;

use spikewalk_physics::world::json::parse_str;
use spikewalk_physics::world::Scene;

/// Writes `text` to a fresh temporary file (unique per call) and returns its path.
fn temp_file(name: &str, text: &str) -> crate::support::TestFile {
    crate::support::test_file(name, text)
}

fn parse_error(text: &str) -> String {
    parse_str(text, Path::new("bad.json"))
        .expect_err("the file must be rejected")
        .to_string()
}

fn load_error(world: &str, robot: &str, at: (i64, i64)) -> String {
    let world = temp_file("world.json", world);
    let robot = temp_file("robot.json", robot);
    Scene::load(&world, &robot, at)
        .expect_err("the scene must be rejected")
        .to_string()
}

const FLOOR: &str = r#"{"grid_width": 3, "grid_height": 1, "objects": {"floor": {
    "indices": [0, 1, 2], "types": [5, 5, 5],
    "neighbors": {"0": [1], "1": [0, 2], "2": [1]}}}}"#;

const ONE_VOXEL: &str = r#"{"grid_width": 1, "grid_height": 1, "objects": {"bot": {
    "indices": [0], "types": [3], "neighbors": {"0": []}}}}"#;

#[test]
fn malformed_json_names_the_file_and_the_position() {
    let message = parse_error(r#"{"grid_width": 5, "grid_height": 5, "objects": {"#);
    assert!(
        message.starts_with("bad.json: not a valid EvoGym JSON file"),
        "{message}"
    );
    assert!(message.contains("line 1"), "{message}");
}

#[test]
fn a_missing_field_is_named() {
    let message = parse_error(
        r#"{"grid_width": 1, "grid_height": 1, "objects": {"a": {
        "indices": [0], "neighbors": {"0": []}}}}"#,
    );
    assert!(message.contains("missing field `types`"), "{message}");
}

#[test]
fn indices_and_types_of_different_lengths_are_rejected() {
    let message = parse_error(
        r#"{"grid_width": 2, "grid_height": 1, "objects": {"a": {
        "indices": [0, 1], "types": [1], "neighbors": {"0": [1], "1": [0]}}}}"#,
    );
    assert!(message.contains("bad.json: object \"a\""), "{message}");
    assert!(
        message.contains("`indices` has 2 entries but `types` has 1"),
        "{message}"
    );
}

#[test]
fn unknown_voxel_type_names_the_voxel() {
    let message = parse_error(
        r#"{"grid_width": 2, "grid_height": 1, "objects": {"a": {
        "indices": [0, 1], "types": [1, 7], "neighbors": {"0": [1], "1": [0]}}}}"#,
    );
    assert!(
        message.contains("voxel 1 (x 1, y 0) has unknown type 7"),
        "{message}"
    );
}

#[test]
fn a_neighbor_that_does_not_exist_is_rejected() {
    let message = parse_error(
        r#"{"grid_width": 3, "grid_height": 1, "objects": {"a": {
        "indices": [0, 1], "types": [1, 1], "neighbors": {"0": [1, 2], "1": [0]}}}}"#,
    );
    assert!(
        message.contains("`neighbors` of voxel 0 (x 0, y 0) names voxel 2, which does not exist"),
        "{message}"
    );
}

#[test]
fn a_neighbor_that_is_not_adjacent_is_rejected() {
    // Voxels 2 and 3 of a 3-wide grid are consecutive indices but sit in different rows.
    let message = parse_error(
        r#"{"grid_width": 3, "grid_height": 2, "objects": {"a": {
        "indices": [2, 3], "types": [1, 1], "neighbors": {"2": [3], "3": [2]}}}}"#,
    );
    assert!(
        message.contains("names voxel 3 (x 0, y 1), which is not adjacent to it"),
        "{message}"
    );
}

#[test]
fn a_voxel_without_a_neighbors_entry_is_rejected() {
    let message = parse_error(
        r#"{"grid_width": 2, "grid_height": 1, "objects": {"a": {
        "indices": [0, 1], "types": [1, 1], "neighbors": {"0": []}}}}"#,
    );
    assert!(
        message.contains("voxel 1 (x 1, y 0) has no entry in `neighbors`"),
        "{message}"
    );
}

#[test]
fn a_robot_that_is_not_connected_is_rejected() {
    let robot = r#"{"grid_width": 3, "grid_height": 1, "objects": {"bot": {
        "indices": [0, 1, 2], "types": [3, 1, 3],
        "neighbors": {"0": [1], "1": [0], "2": []}}}}"#;
    let message = load_error(FLOOR, robot, (0, 1));
    assert!(message.contains("the robot (from "), "{message}");
    assert!(
        message.contains("is not connected: its voxel at local (x 2, y 0)"),
        "{message}"
    );
}

#[test]
fn overlapping_world_objects_are_rejected() {
    let world = r#"{"grid_width": 3, "grid_height": 1, "objects": {
        "a": {"indices": [0, 1], "types": [5, 5], "neighbors": {"0": [1], "1": [0]}},
        "b": {"indices": [1, 2], "types": [5, 5], "neighbors": {"1": [2], "2": [1]}}}}"#;
    let message = load_error(world, ONE_VOXEL, (0, 3));
    assert!(
        message.contains("object \"b\" (from ") && message.contains("overlaps object \"a\""),
        "{message}"
    );
    assert!(message.contains("at world voxel (1, 0)"), "{message}");
}

#[test]
fn a_robot_placed_outside_the_world_is_rejected() {
    let message = load_error(FLOOR, ONE_VOXEL, (-1, 1));
    assert!(
        message.contains("the robot placed at (-1, 1) is outside the world"),
        "{message}"
    );
}

#[test]
fn a_robot_placed_inside_another_object_is_rejected() {
    let message = load_error(FLOOR, ONE_VOXEL, (2, 0));
    assert!(message.contains("the robot (from "), "{message}");
    assert!(
        message.contains("overlaps object \"floor\"") && message.contains("at world voxel (2, 0)"),
        "{message}"
    );
}

#[test]
fn a_robot_file_with_two_objects_is_rejected() {
    let robot = r#"{"grid_width": 2, "grid_height": 1, "objects": {
        "a": {"indices": [0], "types": [3], "neighbors": {"0": []}},
        "b": {"indices": [1], "types": [3], "neighbors": {"1": []}}}}"#;
    let message = load_error(FLOOR, robot, (0, 1));
    assert!(
        message.contains("a robot file must hold exactly one object, this one holds 2"),
        "{message}"
    );
}

#[test]
fn a_missing_file_is_named() {
    let missing = Path::new("no/such/world.json");
    let message = Scene::load(missing, &crate::support::robot_file("ubot.json"), (3, 1))
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("cannot read no/such/world.json"),
        "{message}"
    );
}

#[test]
fn an_object_whose_voxels_are_all_empty_is_rejected_as_having_none() {
    let message = parse_error(
        r#"{"grid_width": 5, "grid_height": 5, "objects": {"ghost": {
        "indices": [0, 1], "types": [0, 0], "neighbors": {"0": [], "1": []}}}}"#,
    );
    assert!(
        message.contains("object \"ghost\"") && message.contains("has no voxels"),
        "{message}"
    );
}

#[test]
fn a_world_larger_than_the_limit_is_rejected() {
    let message = parse_error(
        r#"{"grid_width": 10000000000, "grid_height": 10000000000, "objects": {"a": {
        "indices": [0], "types": [5], "neighbors": {"0": []}}}}"#,
    );
    assert!(
        message.contains("at most 10000") && message.contains("MAX_WORLD_SIDE"),
        "{message}"
    );
}

#[test]
fn a_robot_placed_beyond_the_world_limit_is_rejected() {
    let message = load_error(FLOOR, ONE_VOXEL, (i64::MAX, 0));
    assert!(message.contains("MAX_WORLD_SIDE"), "{message}");
}

#[test]
fn a_world_without_objects_is_accepted_but_a_robot_file_needs_its_object() {
    let bare = r#"{"grid_width": 4, "grid_height": 4, "objects": {}}"#;
    assert!(parse_str(bare, Path::new("bare.json")).unwrap().is_empty());
    let world = temp_file("bare.json", bare);
    let robot = temp_file("robot.json", ONE_VOXEL);
    let scene = Scene::load(&world, &robot, (1, 0)).expect("the robot alone on the ground");
    assert_eq!(scene.objects.len(), 1);
    let message = load_error(bare, bare, (0, 0));
    assert!(
        message.contains("robot.json: a robot file must hold exactly one object, this one holds 0"),
        "{message}"
    );
    assert_eq!(message.lines().count(), 1, "{message}");
}

/// An EvoGym JSON object: a row of `n` voxels of type `kind`.
fn row(n: usize, kind: u8) -> String {
    let neighbors: Vec<String> = (0..n)
        .map(|i| {
            let near: Vec<String> = [i.checked_sub(1), (i + 1 < n).then_some(i + 1)]
                .into_iter()
                .flatten()
                .map(|j| j.to_string())
                .collect();
            format!("\"{i}\": [{}]", near.join(", "))
        })
        .collect();
    let indices: Vec<String> = (0..n).map(|i| i.to_string()).collect();
    format!(
        r#"{{"grid_width": {n}, "grid_height": 1, "objects": {{"bot": {{
            "indices": [{}], "types": [{}], "neighbors": {{{}}}}}}}}}"#,
        indices.join(", "),
        vec![kind.to_string(); n].join(", "),
        neighbors.join(", ")
    )
}

#[test]
fn a_moving_object_beyond_the_voxel_limit_is_refused_naming_the_limit() {
    let message = load_error(&row(5002, 5), &row(5001, 3), (0, 1));
    assert!(
        message.contains("has 5001 voxels") && message.contains("MAX_MOVING_OBJECT_VOXELS"),
        "{message}"
    );
}

#[test]
fn a_row_of_2000_actuators_sets_up_and_steps() {
    // Its contact plan searched a list per leaf pair: still setting up after 9 minutes.
    let world = temp_file("ground.json", &row(2002, 5));
    let robot = temp_file("row.json", &row(2000, 3));
    let scene = Scene::load(&world, &robot, (1, 1)).unwrap();
    let model = std::sync::Arc::new(spikewalk_physics::world::Model::build(&scene));
    let mut sim = spikewalk_physics::Simulation::new(model);
    sim.set_action(&vec![1.2; 2000]).unwrap();
    sim.step();
    let n = sim.robot_point_count();
    let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
    sim.robot_positions(&mut xs, &mut ys);
    assert!(xs.iter().chain(&ys).all(|v| v.is_finite()));
}

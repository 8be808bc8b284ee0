//! The physics against data measured with the real EvoGym (`tests/reference/`).

use crate::support::{read_csv, read_json, reference, ubot_scene, ubot_sim};
use spikewalk_physics::numeric::numpy_mean;
use spikewalk_physics::world::bbtree::TreeNode;
use spikewalk_physics::world::{Model, Scene};
use spikewalk_physics::Simulation;

fn assert_bits(found: f64, expected: f64, what: &str) {
    assert_eq!(
        found.to_bits(),
        expected.to_bits(),
        "{what}: found {found:?}, EvoGym has {expected:?}"
    );
}

#[test]
fn edge_table_matches_evogym_byte_for_byte() {
    let model = Model::build(&ubot_scene());
    let mut written = Vec::new();
    spikewalk_physics::trace::write_edges(&mut written, &model).unwrap();
    let expected = std::fs::read_to_string(reference("ubot_world_edges.csv")).unwrap();
    assert_eq!(model.edge_count(), 585);
    assert_eq!(String::from_utf8(written).unwrap(), expected);
}

#[test]
fn initial_positions_match_evogym_bit_for_bit() {
    let sim = ubot_sim();
    let (_, rows) = read_csv(&reference("ubot_initial_positions.csv"));
    assert_eq!(sim.robot_point_count(), rows.len());
    let (mut xs, mut ys) = (vec![0.0; 32], vec![0.0; 32]);
    sim.robot_positions(&mut xs, &mut ys);
    for row in rows {
        let p = row[0] as usize;
        assert_bits(xs[p], row[1], &format!("x of point {p}"));
        assert_bits(ys[p], row[2], &format!("y of point {p}"));
    }
}

fn as_usizes(value: &serde_json::Value) -> Vec<usize> {
    value
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v.as_u64().expect("integer") as usize)
        .collect()
}

#[test]
fn surface_orders_and_bounding_box_trees_match_evogym() {
    let model = Model::build(&ubot_scene());
    let reference = read_json(&reference("ubot_world_bbtrees.json"));
    let objects = reference["objects"].as_array().unwrap();
    assert_eq!(objects.len(), model.objects.len());
    for expected in objects {
        let i = expected["object"].as_u64().unwrap() as usize;
        let object = &model.objects[i];
        let name = expected["name"].as_str().unwrap();
        assert_eq!(object.name, name);
        let grid: Vec<usize> = object.voxels.iter().map(|v| v.grid_index).collect();
        assert_eq!(
            grid,
            as_usizes(&expected["voxel_grid_index"]),
            "{name}: voxels"
        );
        assert_eq!(
            object.surface_voxels,
            as_usizes(&expected["surface_voxels"]),
            "{name}: surface voxel order"
        );
        assert_eq!(
            object.surface_points,
            as_usizes(&expected["surface_points"]),
            "{name}: surface point order"
        );
        assert_eq!(
            object.surface_edges,
            as_usizes(&expected["surface_edges"]),
            "{name}: surface edge order"
        );
        let nodes = expected["nodes"].as_array().unwrap();
        assert_eq!(object.tree.nodes.len(), nodes.len(), "{name}: node count");
        assert_eq!(
            object.tree.root(),
            expected["tree_root"].as_u64().unwrap() as usize
        );
        for (k, node) in nodes.iter().enumerate() {
            let expected_node = match node.get("leaf_voxel") {
                Some(v) => TreeNode::Leaf(v.as_u64().unwrap() as usize),
                None => TreeNode::Branch(
                    node["a"].as_u64().unwrap() as usize,
                    node["b"].as_u64().unwrap() as usize,
                ),
            };
            assert_eq!(object.tree.nodes[k], expected_node, "{name}: node {k}");
            assert_eq!(
                object.tree.final_neighbors[k],
                as_usizes(&node["neighbors_at_end"]),
                "{name}: final neighbour set of node {k}"
            );
        }
    }
}

#[test]
fn corner_and_edge_tables_match_evogym() {
    let model = Model::build(&ubot_scene());
    let tables = read_json(&reference("ubot_world_tables.json"));
    let robot = &model.objects[0];
    let expected = tables["robot_boxels"].as_array().unwrap();
    assert_eq!(robot.voxels.len(), expected.len());
    for (voxel, row) in robot.voxels.iter().zip(expected) {
        assert_eq!(
            voxel.grid_index,
            row["grid_index"].as_u64().unwrap() as usize
        );
        assert_eq!(u64::from(voxel.kind.code()), row["type"].as_u64().unwrap());
        assert_eq!(voxel.points.to_vec(), as_usizes(&row["points_TL_TR_BR_BL"]));
        assert_eq!(voxel.edges.to_vec(), as_usizes(&row["edges_T_R_B_L"]));
    }
    let fitness = read_json(&reference("ubot_fitness.json"));
    let sim = ubot_sim();
    let grids: Vec<usize> = sim.actuators().iter().map(|a| a.grid_index).collect();
    assert_eq!(
        grids,
        as_usizes(&fitness["actuator_voxel_indices_top_first"])
    );
    let corners = &fitness["corners_tl_tr_bl_br_by_voxel"];
    for actuator in sim.actuators() {
        let key = format!("r{}c{}", actuator.grid_index / 5, actuator.grid_index % 5);
        assert_eq!(
            actuator.corners.to_vec(),
            as_usizes(&corners[&key]),
            "{key}"
        );
    }
}

#[test]
fn first_sixty_substeps_match_evogym_bit_for_bit() {
    let mut sim = ubot_sim();
    let (header, rows) = read_csv(&reference("ubot_square_substeps_m.csv"));
    assert_eq!(header.len(), 1 + 64);
    assert_eq!(rows.len(), 61);
    sim.set_action(&[1.6; 8]).unwrap();
    for (substep, row) in rows.iter().enumerate() {
        if substep > 0 {
            assert!(!sim.substep(), "no self-collision in the reference");
        }
        let (x, y) = sim.current_positions();
        for p in 0..32 {
            assert_bits(x[p], row[1 + p], &format!("substep {substep}, x{p}"));
            assert_bits(y[p], row[33 + p], &format!("substep {substep}, y{p}"));
        }
    }
}

/// Runs a reference schedule, checking every recorded step bit for bit, and returns the
/// paper's displacement (mean x at t = 1000 minus at t = 0).
fn check_schedule(name: &str) -> f64 {
    let (_, actions) = read_csv(&reference(&format!("ubot_{name}_actions.csv")));
    let (_, positions) = read_csv(&reference(&format!("ubot_{name}_pos.csv")));
    let mut sim = ubot_sim();
    let (mut xs, mut ys) = (vec![0.0; 32], vec![0.0; 32]);
    let mut recorded = positions.iter().peekable();
    sim.robot_positions(&mut xs, &mut ys);
    let first_x = xs.clone();
    assert_eq!(actions.len(), 1000);
    for t in 0..=actions.len() {
        if t > 0 {
            let action = &actions[t - 1];
            assert_eq!(action[0] as usize, t - 1);
            sim.set_action(&action[1..]).unwrap();
            assert!(!sim.step().self_collision);
            sim.robot_positions(&mut xs, &mut ys);
        }
        if let Some(row) = recorded.next_if(|row| row[0] as usize == t) {
            for p in 0..32 {
                assert_bits(xs[p], row[1 + p], &format!("{name}: t {t}, x{p}"));
                assert_bits(ys[p], row[33 + p], &format!("{name}: t {t}, y{p}"));
            }
        }
    }
    assert!(recorded.next().is_none(), "every recorded step was checked");
    assert_eq!(sim.time(), 1000);
    numpy_mean(&xs) - numpy_mean(&first_x)
}

fn check_fitness(name: &str, displacement: f64) {
    let fitness = read_json(&reference("ubot_fitness.json"));
    let scenario = &fitness["scenarios"][name];
    assert_bits(
        displacement,
        scenario["fitness_mean_dx_voxels"].as_f64().unwrap(),
        &format!("{name}: displacement"),
    );
    assert_bits(
        100.0 - displacement,
        scenario["paper_return_value_100_minus_fitness"]
            .as_f64()
            .unwrap(),
        &format!("{name}: paper fitness"),
    );
}

#[test]
fn constant_schedule_matches_evogym_bit_for_bit_through_step_1000() {
    let displacement = check_schedule("constant");
    check_fitness("constant", displacement);
}

#[test]
fn square_schedule_matches_evogym_bit_for_bit_through_step_1000() {
    let displacement = check_schedule("square");
    check_fitness("square", displacement);
}

#[test]
fn random_schedule_matches_evogym_bit_for_bit_through_step_1000() {
    let displacement = check_schedule("random");
    check_fitness("random", displacement);
}

/// Replays a settle file's action column and compares each actuator's mean actuated-edge
/// length (voxel units) with EvoGym's to 1e-12.
fn check_settle(sim: &mut Simulation, file: &str) {
    let (header, rows) = read_csv(&reference(file));
    let actuators = sim.actuators().to_vec();
    assert_eq!(
        header.len(),
        2 + actuators.len(),
        "{file}: one column per actuator"
    );
    let model = sim.shared_model();
    let first = model.objects[sim.robot_index().unwrap()].points.start;
    let n = sim.robot_point_count();
    let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
    for (t, row) in rows.iter().enumerate() {
        assert_eq!(row[0] as usize, t);
        sim.robot_positions(&mut xs, &mut ys);
        for (a, actuator) in actuators.iter().enumerate() {
            let length = |e: usize| {
                let (p, q) = (model.edge_a[e] - first, model.edge_b[e] - first);
                let (dx, dy) = (xs[p] - xs[q], ys[p] - ys[q]);
                (dx * dx + dy * dy).sqrt()
            };
            let mean = (length(actuator.edges[0]) + length(actuator.edges[1])) / 2.0;
            let expected = row[2 + a];
            assert!(
                (mean - expected).abs() <= 1e-12,
                "{file}: t {t}, actuator {a}: length {mean:?}, EvoGym {expected:?}"
            );
        }
        if t + 1 == rows.len() {
            assert!(row[1].is_nan(), "{file}: the last row has no next action");
            break;
        }
        sim.set_action(&vec![row[1]; actuators.len()]).unwrap();
        assert!(!sim.step().self_collision);
    }
}

fn single_voxel_sim() -> Simulation {
    let scene = Scene::load(
        &crate::support::data("floor5.json"),
        &crate::support::data("single_h_actuator.json"),
        (2, 1),
    )
    .unwrap();
    Simulation::from_scene(&scene)
}

#[test]
fn single_actuator_settle_curves_match_evogym() {
    check_settle(&mut single_voxel_sim(), "settle_single_full.csv");
    check_settle(&mut single_voxel_sim(), "settle_single_mid.csv");
}

#[test]
fn ubot_settle_curves_match_evogym() {
    check_settle(&mut ubot_sim(), "settle_ubot_full.csv");
    check_settle(&mut ubot_sim(), "settle_ubot_mid.csv");
}

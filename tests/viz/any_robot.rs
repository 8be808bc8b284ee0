//! Any robot the physics accepts records, whatever its number of points, actuators,
//! network inputs and hidden neurons: the shipped 30-voxel benchmark robot, a 10 × 10 robot
//! with all-distance inputs and two hidden layers, and a robot of 20 actuators. Each is
//! replayed into an `.rrd` file that is read back.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use crate::support::viz::{decode_rrd, recording_chunks, temp_dir, temporal_rows};
use serde_json::{json, Map, Value};
use spikewalk_engine::config::Config;
use spikewalk_engine::control::SnnInput;
use spikewalk_engine::evaluate::Evaluator;
use spikewalk_viz::replay::{record_replay, ReplayRequest};
use spikewalk_viz::{Recorder, RecorderOptions, Sink};

const STEPS: usize = 40;

/// One EvoGym object covering a `width × height` grid, voxel types by `(x, y)` (y = 0 the
/// bottom row; 0 leaves the cell empty), neighbours between adjacent filled cells.
fn object(width: usize, height: usize, kind: impl Fn(usize, usize) -> u8) -> Value {
    let filled = |x: usize, y: usize| kind(x, y) != 0;
    let index = |x: usize, y: usize| y * width + x;
    let (mut indices, mut types, mut neighbors) = (Vec::new(), Vec::new(), Map::new());
    for y in 0..height {
        for x in 0..width {
            if !filled(x, y) {
                continue;
            }
            indices.push(index(x, y));
            types.push(kind(x, y));
            let mut adjacent = Vec::new();
            if x > 0 && filled(x - 1, y) {
                adjacent.push(index(x - 1, y));
            }
            if x + 1 < width && filled(x + 1, y) {
                adjacent.push(index(x + 1, y));
            }
            if y > 0 && filled(x, y - 1) {
                adjacent.push(index(x, y - 1));
            }
            if y + 1 < height && filled(x, y + 1) {
                adjacent.push(index(x, y + 1));
            }
            neighbors.insert(index(x, y).to_string(), json!(adjacent));
        }
    }
    json!({"indices": indices, "types": types, "neighbors": neighbors})
}

/// Writes a file of one object named `name` on a `width × height` grid.
fn write_grid(path: &Path, name: &str, (width, height): (usize, usize), object: Value) {
    let file = json!({"grid_width": width, "grid_height": height, "objects": {name: object}});
    std::fs::write(path, serde_json::to_string(&file).unwrap()).unwrap();
}

/// What a recorded robot should have.
struct Expected {
    voxels: usize,
    actuators: usize,
    neurons_per_network: usize,
    inputs_per_network: usize,
}

/// Replays a genome of `config` into `DIR/NAME.rrd`, reads the file back and checks that
/// every voxel, actuator, neuron and input is in it, on every step.
fn record_and_read_back(name: &str, config: &Config, expected: &Expected) {
    let dir = temp_dir(&format!("viz-any-{name}"));
    let rrd = dir.join(format!("{name}.rrd"));
    let evaluator = Evaluator::new(config).expect("the robot builds");
    assert_eq!(evaluator.actuator_count(), expected.actuators, "{name}");
    let genome: Vec<f64> = (0..evaluator.genome_len())
        .map(|i| ((i * 7919 % 23) as f64 - 11.0) * 0.25)
        .collect();
    let recorder = Recorder::start(Sink::File(rrd.clone()), RecorderOptions::new(name, false))
        .expect("the file opens");
    let request = ReplayRequest {
        prefix: format!("replay/{name}"),
        generation: 0,
        genome,
        evaluated_fitness: None,
    };
    let outcome = record_replay(
        &recorder.sender(),
        &evaluator,
        &request,
        1,
        &AtomicBool::new(false),
    )
    .expect("any robot records");
    assert!(outcome.is_some(), "not cancelled");
    recorder.finish().expect("the recording closes");

    let chunks = recording_chunks(&decode_rrd(&rrd));
    let rows = temporal_rows(&chunks);
    let r = format!("replay/{name}");
    let frames = STEPS + 1;
    assert_eq!(rows[&format!("{r}/robot/body")], frames, "{name}");
    assert_eq!(rows[&format!("{r}/camera")], frames, "{name}");
    let vertices = rerun::Mesh3D::descriptor_vertex_positions().component;
    for c in chunks
        .iter()
        .filter(|c| crate::support::viz::path_of(c) == format!("{r}/robot/body") && !c.is_static())
    {
        for row in c.iter_component::<rerun::components::Position3D>(vertices) {
            assert_eq!(row.len(), 4 * expected.voxels, "{name}: every voxel drawn");
        }
    }
    let last = expected.actuators - 1;
    for entity in [
        format!("actuators/a{last}/length"),
        format!("actuators/a{last}/target"),
        format!("membrane/a{last}/out"),
    ] {
        assert_eq!(rows[&format!("{r}/{entity}")], frames, "{name}: {entity}");
    }
    let under = |root: &str| -> BTreeSet<String> {
        rows.keys()
            .filter(|p| p.starts_with(&format!("{r}/{root}/")))
            .cloned()
            .collect()
    };
    assert_eq!(
        under("membrane").len(),
        expected.actuators * expected.neurons_per_network,
        "{name}: every neuron's membrane"
    );
    assert_eq!(
        under("inputs").len(),
        expected.actuators * expected.inputs_per_network,
        "{name}: every network's inputs"
    );
    assert!(
        under("snn").len() <= expected.actuators * expected.neurons_per_network,
        "{name}: spikes only of existing neurons"
    );
    crate::support::viz::verify_with_rerun_cli(&[&rrd]);
    let _ = std::fs::remove_dir_all(&dir);
}

fn paper(steps: usize) -> Config {
    let mut config = Config::builtin("paper").expect("the paper preset");
    config.steps = steps;
    config
}

fn shipped(path: &str) -> PathBuf {
    crate::support::root().join(path)
}

#[test]
fn the_shipped_30_voxel_benchmark_robot_records_every_voxel_and_network() {
    let mut config = paper(STEPS);
    config.robot = shipped("assets/bench/large_robot.json");
    record_and_read_back(
        "large",
        &config,
        &Expected {
            voxels: 30,
            actuators: 18,
            neurons_per_network: 3,
            inputs_per_network: 2,
        },
    );
}

#[test]
fn a_10_by_10_robot_with_all_distance_inputs_and_two_hidden_layers_records() {
    let dir = temp_dir("viz-any-ten-files");
    let robot = dir.join("ten.json");
    // Rigid frame, soft inside, a ring of 12 actuators (horizontal on rows, vertical on
    // columns).
    write_grid(
        &robot,
        "ten",
        (10, 10),
        object(10, 10, |x, y| match (x, y) {
            (0 | 9, _) | (_, 0 | 9) => 1,
            (2..=7, 2) | (2..=7, 7) => 3,
            (2, 3..=6) | (7, 3..=6) if y % 2 == 0 => 4,
            _ => 2,
        }),
    );
    let world = dir.join("tall_platform.json");
    write_grid(&world, "ground", (100, 20), object(100, 1, |_, _| 5));
    let mut config = paper(STEPS);
    config.robot = robot;
    config.world = world;
    config.snn_input = SnnInput::AllDist;
    config.hidden_sizes = vec![3, 2];
    record_and_read_back(
        "ten",
        &config,
        &Expected {
            voxels: 100,
            actuators: 16,
            neurons_per_network: 6,
            inputs_per_network: 15,
        },
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_robot_of_20_actuators_records_all_20_networks() {
    let dir = temp_dir("viz-any-twenty-files");
    let robot = dir.join("twenty.json");
    write_grid(
        &robot,
        "twenty",
        (5, 4),
        object(5, 4, |x, y| if (x + y) % 2 == 0 { 3 } else { 4 }),
    );
    let mut config = paper(STEPS);
    config.robot = robot;
    record_and_read_back(
        "twenty",
        &config,
        &Expected {
            voxels: 20,
            actuators: 20,
            neurons_per_network: 3,
            inputs_per_network: 2,
        },
    );
    let _ = std::fs::remove_dir_all(&dir);
}

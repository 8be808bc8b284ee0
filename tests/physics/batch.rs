//! The lockstep engine: every lane of a batch, under every instruction set, is bit for bit
//! a lone simulation. (That the contact pass applies its contacts in EvoGym's order is
//! tested against EvoGym's own descent in `src/physics/contact/tests.rs`, where that
//! oracle lives.)

use std::path::Path;
use std::sync::Arc;

use crate::support::{bits, read_csv, reference, ubot_scene, Lcg};
use spikewalk_physics::world::json::parse_str;
use spikewalk_physics::world::{Model, ObjectShape, Scene};
use spikewalk_physics::{Batch, Simd, Simulation};

/// Sixteen action schedules for the Ubot: EvoGym's three reference schedules and thirteen
/// random ones, some of them violent enough to squash the robot into the platform.
fn schedules(steps: usize) -> Vec<Vec<Vec<f64>>> {
    let mut all: Vec<Vec<Vec<f64>>> = ["constant", "square", "random"]
        .iter()
        .map(|name| {
            let (_, rows) = read_csv(&reference(&format!("ubot_{name}_actions.csv")));
            rows.iter().take(steps).map(|r| r[1..].to_vec()).collect()
        })
        .collect();
    let mut rng = Lcg(0x9e37_79b9_7f4a_7c15);
    for hold in [1, 3, 7, 12, 25, 2, 4, 5, 9, 15, 20, 30, 40] {
        let mut schedule = Vec::with_capacity(steps);
        let mut action = vec![1.0; 8];
        for t in 0..steps {
            if t % hold == 0 {
                action = (0..8).map(|_| 0.6 + rng.uniform()).collect();
            }
            schedule.push(action.clone());
        }
        all.push(schedule);
    }
    all
}

/// The robot's positions, step by step, in `L` lanes running the first `L` schedules.
fn run_batch<const L: usize>(
    model: &Arc<Model>,
    schedules: &[Vec<Vec<f64>>],
    simd: Simd,
) -> Vec<Vec<u64>> {
    let mut batch: Batch<L> = Batch::new(Arc::clone(model));
    batch.set_simd(simd);
    let schedules = &schedules[..L];
    let steps = schedules[0].len();
    let mut trace = vec![Vec::new(); L];
    let (mut xs, mut ys) = (vec![0.0; 32], vec![0.0; 32]);
    for t in 0..steps {
        for (lane, schedule) in schedules.iter().enumerate() {
            batch.set_lane_action(lane, &schedule[t]);
        }
        batch.step();
        for (lane, trace) in trace.iter_mut().enumerate() {
            batch.robot_positions(lane, &mut xs, &mut ys);
            trace.extend(bits(&xs));
            trace.extend(bits(&ys));
        }
    }
    trace
}

#[test]
fn every_lane_of_a_batch_matches_a_lone_simulation_bit_for_bit() {
    let steps = 600;
    let model = Arc::new(Model::build(&ubot_scene()));
    let schedules = schedules(steps);
    let lone: Vec<Vec<u64>> = schedules
        .iter()
        .map(|schedule| {
            let mut sim = Simulation::new(Arc::clone(&model));
            let (mut xs, mut ys) = (vec![0.0; 32], vec![0.0; 32]);
            let mut trace = Vec::new();
            for action in schedule {
                sim.set_action(action).unwrap();
                sim.step();
                sim.robot_positions(&mut xs, &mut ys);
                trace.extend(bits(&xs));
                trace.extend(bits(&ys));
            }
            trace
        })
        .collect();
    let mut tried = 0;
    for simd in [Simd::Portable, Simd::Avx2, Simd::Avx512] {
        if !simd.is_available() {
            continue;
        }
        tried += 1;
        let widths = [
            run_batch::<8>(&model, &schedules, simd),
            run_batch::<16>(&model, &schedules, simd),
        ];
        for batched in widths {
            let width = batched.len();
            for (lane, batched) in batched.iter().enumerate() {
                let first = lone[lane].iter().zip(batched).position(|(a, b)| a != b);
                assert_eq!(
                    first, None,
                    "{simd:?}, lane {lane} of {width}: first differing value"
                );
            }
        }
    }
    assert!(tried >= 1);
}

#[test]
fn a_lone_simulation_gives_the_same_bits_under_every_instruction_set() {
    let model = Arc::new(Model::build(&ubot_scene()));
    let schedule = &schedules(300)[7];
    let run = |simd: Simd| {
        let mut sim = Simulation::new(Arc::clone(&model));
        sim.set_simd(simd);
        for action in schedule {
            sim.set_action(action).unwrap();
            sim.step();
        }
        let (x, y) = sim.current_positions();
        (bits(x), bits(y))
    };
    let portable = run(Simd::Portable);
    for simd in [Simd::Avx2, Simd::Avx512] {
        if simd.is_available() {
            assert_eq!(run(simd), portable, "{simd:?}");
        }
    }
}

/// A long, thin, floppy L of actuators, which random full-range actions throw about.
/// An L: a column of 6 vertical actuators with an arm of 6 horizontal ones on top.
fn floppy_robot() -> Vec<ObjectShape> {
    parse_str(
        r#"{"grid_width": 7, "grid_height": 6, "objects": {"floppy": {
            "indices": [0, 7, 14, 21, 28, 35, 36, 37, 38, 39, 40, 41],
            "types": [4, 4, 4, 4, 4, 3, 3, 3, 3, 3, 3, 3],
            "neighbors": {"0":[7],"7":[0,14],"14":[7,21],"21":[14,28],"28":[21,35],
              "35":[28,36],"36":[35,37],"37":[36,38],"38":[37,39],"39":[38,40],"40":[39,41],
              "41":[40]}}}}"#,
        Path::new("floppy.json"),
    )
    .unwrap()
}

fn floppy_scene() -> Scene {
    let floor = r#"{"grid_width": 30, "grid_height": 1, "objects": {"floor": {
            "indices": [0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23,24,25,26,27,28,29],
            "types": [5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5,5],
            "neighbors": {"0":[1],"1":[0,2],"2":[1,3],"3":[2,4],"4":[3,5],"5":[4,6],"6":[5,7],
              "7":[6,8],"8":[7,9],"9":[8,10],"10":[9,11],"11":[10,12],"12":[11,13],"13":[12,14],
              "14":[13,15],"15":[14,16],"16":[15,17],"17":[16,18],"18":[17,19],"19":[18,20],
              "20":[19,21],"21":[20,22],"22":[21,23],"23":[22,24],"24":[23,25],"25":[24,26],
              "26":[25,27],"27":[26,28],"28":[27,29],"29":[28]}}}}"#;
    floppy_robot_in(floor, "floor.json", (10, 1))
}

#[test]
fn lanes_of_a_floppy_robot_under_violent_actions_match_a_lone_simulation() {
    let model = Arc::new(Model::build(&floppy_scene()));
    let actions = violent_actions::<8>(&model, 1500, 0x5eed);
    let lanes = run_lanes::<8>(&model, Simd::detect(), &actions);
    assert_eq!(first_difference(&lanes, &run_lone(&model, &actions)), None);
}

/// The floppy robot dropped on the bare ground (the floor is one block far behind it).
fn grounded_scene() -> Scene {
    let post = r#"{"grid_width": 30, "grid_height": 1, "objects": {"post": {
            "indices": [0], "types": [5], "neighbors": {"0": []}}}}"#;
    floppy_robot_in(post, "post.json", (12, 0))
}

/// The world `json` (named `file`) with the floppy robot's bounding box's bottom-left
/// cell at `at`.
fn floppy_robot_in(json: &str, file: &str, at: (i64, i64)) -> Scene {
    let world = parse_str(json, Path::new(file)).unwrap();
    let robot = floppy_robot();
    Scene::assemble(Path::new(file), world, Path::new("floppy.json"), robot, at).unwrap()
}

/// Sixteen lanes take each point's increments inside the springs' pass (the widest
/// batches), fewer after it; the ground's normal force and friction (`tanh`) act only
/// below the ground, which the robot on the platform never reaches.
#[test]
fn sixteen_lanes_sliding_on_the_ground_match_lone_simulations_under_every_instruction_set() {
    let model = Arc::new(Model::build(&grounded_scene()));
    let actions = violent_actions::<16>(&model, 800, 0x9a0d);
    let lone = run_lone(&model, &actions);
    let lowest = lone
        .iter()
        .flatten()
        .flat_map(|(_, ys, _, _)| ys.iter().map(|&y| f64::from_bits(y)))
        .fold(f64::INFINITY, f64::min);
    assert!(lowest < 0.0, "the robot sinks into the ground ({lowest})");
    let mut tried = 0;
    for simd in [Simd::Portable, Simd::Avx2, Simd::Avx512] {
        if simd.is_available() {
            tried += 1;
            let lanes = run_lanes::<16>(&model, simd, &actions);
            assert_eq!(first_difference(&lanes, &lone), None, "{simd:?}");
        }
    }
    assert!(tried >= 1);
}

/// Per step, per lane: the new action, if the lane changes it (lane `l` every `3 + l`
/// steps, random, some violent).
type Actions = Vec<Vec<Option<Vec<f64>>>>;

/// `steps` steps of [`Actions`] for `L` lanes of the robot in `model`.
fn violent_actions<const L: usize>(model: &Arc<Model>, steps: usize, seed: u64) -> Actions {
    let actuators = Batch::<L>::new(Arc::clone(model)).actuators().len();
    let mut rng = Lcg(seed);
    (0..steps)
        .map(|t| {
            (0..L)
                .map(|lane| {
                    (t % (3 + lane) == 0)
                        .then(|| (0..actuators).map(|_| 0.6 + rng.uniform()).collect())
                })
                .collect()
        })
        .collect()
}

/// Per lane, per step: the robot's positions (x and y bits), the self-collision verdict
/// and the time.
type Runs = Vec<Vec<(Vec<u64>, Vec<u64>, bool, u64)>>;

/// `actions` run by `L` lanes of one batch under `simd`.
fn run_lanes<const L: usize>(model: &Arc<Model>, simd: Simd, actions: &Actions) -> Runs {
    let mut batch: Batch<L> = Batch::new(Arc::clone(model));
    batch.set_simd(simd);
    let points = model.objects[batch.robot_index().unwrap()].points.len();
    let (mut xs, mut ys) = (vec![0.0; points], vec![0.0; points]);
    let mut runs = vec![Vec::new(); L];
    for step in actions {
        for (lane, action) in step.iter().enumerate() {
            if let Some(action) = action {
                batch.set_lane_action(lane, action);
            }
        }
        let cut = batch.step();
        for (lane, run) in runs.iter_mut().enumerate() {
            batch.robot_positions(lane, &mut xs, &mut ys);
            run.push((bits(&xs), bits(&ys), cut[lane], batch.time(lane)));
        }
    }
    runs
}

/// The first (lane, step) where two [`Runs`] differ.
fn first_difference(a: &Runs, b: &Runs) -> Option<(usize, usize)> {
    assert_eq!(a.len(), b.len(), "lanes");
    a.iter().zip(b).enumerate().find_map(|(lane, (a, b))| {
        assert_eq!(a.len(), b.len(), "steps");
        let step = a.iter().zip(b).position(|(a, b)| a != b)?;
        Some((lane, step))
    })
}

/// `actions` run lane by lane, each by a lone simulation.
fn run_lone(model: &Arc<Model>, actions: &Actions) -> Runs {
    let lanes = actions[0].len();
    (0..lanes)
        .map(|lane| {
            let mut sim = Simulation::new(Arc::clone(model));
            let points = sim.robot_point_count();
            let (mut xs, mut ys) = (vec![0.0; points], vec![0.0; points]);
            actions
                .iter()
                .map(|step| {
                    if let Some(action) = &step[lane] {
                        sim.set_action(action).unwrap();
                    }
                    let cut = sim.step().self_collision;
                    sim.robot_positions(&mut xs, &mut ys);
                    (bits(&xs), bits(&ys), cut, sim.time())
                })
                .collect()
        })
        .collect()
}

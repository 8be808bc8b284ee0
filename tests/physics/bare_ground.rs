//! Robots on the bare ground: a world file that lists no objects, as EvoGym accepts it, against
//! the runs measured with EvoGym (`tests/reference/`, made by `measure/bare_ground.py`).

use std::path::PathBuf;
use std::sync::Arc;

use crate::support::{read_csv, read_json, reference};
use spikewalk_physics::world::{Model, Scene, ROBOT_NAME};
use spikewalk_physics::{Batch, Simd, Simulation};

/// One measured scene: robot file, placement, actions file and positions file.
struct Run {
    name: &'static str,
    robot: PathBuf,
    at: (i64, i64),
    actions: Vec<Vec<f64>>,
    positions: Vec<Vec<f64>>,
}

fn run(name: &'static str) -> Run {
    let summary = read_json(&reference("bare_ground_runs.json"));
    let scene = &summary["scenes"][name];
    let file = |key: &str| reference(scene[key].as_str().expect(key));
    let at = scene["at"].as_array().expect("at");
    let (_, actions) = read_csv(&file("actions_file"));
    let (_, positions) = read_csv(&file("positions_file"));
    Run {
        name,
        robot: crate::support::root().join(scene["robot_file"].as_str().unwrap()),
        at: (at[0].as_i64().unwrap(), at[1].as_i64().unwrap()),
        actions,
        positions,
    }
}

fn bare_scene(run: &Run) -> Scene {
    Scene::load(&reference("bare_ground_world.json"), &run.robot, run.at)
        .expect("a world without objects loads")
}

fn assert_bits(found: f64, expected: f64, what: &str) {
    assert_eq!(
        found.to_bits(),
        expected.to_bits(),
        "{what}: found {found:?}, EvoGym has {expected:?}"
    );
}

/// Checks positions after `t` steps against the reference row for `t`, if there is one.
fn check_row(run: &Run, t: usize, xs: &[f64], ys: &[f64], row: &[f64], what: &str) {
    assert_eq!(row[0] as usize, t);
    let n = xs.len();
    assert_eq!(
        row.len(),
        1 + 2 * n,
        "{}: one x and one y per point",
        run.name
    );
    for p in 0..n {
        assert_bits(xs[p], row[1 + p], &format!("{what}: t {t}, x{p}"));
        assert_bits(ys[p], row[1 + n + p], &format!("{what}: t {t}, y{p}"));
    }
}

/// Runs `run` in a lone simulation, checking every recorded step bit for bit.
fn check_lone(run: &Run) {
    let mut sim = Simulation::from_scene(&bare_scene(run));
    let n = sim.robot_point_count();
    let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
    let mut recorded = run.positions.iter().peekable();
    assert_eq!(run.actions.len(), 1000);
    for t in 0..=run.actions.len() {
        if t > 0 {
            let action = &run.actions[t - 1];
            assert_eq!(action[0] as usize, t - 1);
            sim.set_action(&action[1..]).unwrap();
            assert!(
                !sim.step().self_collision,
                "{}: no abort in EvoGym",
                run.name
            );
        }
        sim.robot_positions(&mut xs, &mut ys);
        if let Some(row) = recorded.next_if(|row| row[0] as usize == t) {
            check_row(run, t, &xs, &ys, row, run.name);
        }
    }
    assert!(recorded.next().is_none(), "every recorded step was checked");
    assert_eq!(sim.time(), 1000);
}

#[test]
fn a_world_without_objects_holds_only_the_robot_with_evogyms_points_and_actuators() {
    let summary = read_json(&reference("bare_ground_runs.json"));
    for name in [
        "ubot_bare_constant",
        "ubot_bare_square",
        "small_bot_bare_constant",
    ] {
        let run = run(name);
        let scene = bare_scene(&run);
        assert_eq!(scene.objects.len(), 1, "{name}: the robot alone");
        assert_eq!(scene.objects[0].shape.name, ROBOT_NAME);
        let model = Model::build(&scene);
        let expected = &summary["scenes"][name];
        assert_eq!(
            model.point_count() as u64,
            expected["sim_point_count"].as_u64().unwrap(),
            "{name}: EvoGym's simulation has only the robot's points"
        );
        assert!(model.fixed.iter().all(|&f| !f), "{name}: nothing is fixed");
        let sim = Simulation::new(Arc::new(model));
        let grids: Vec<u64> = sim
            .actuators()
            .iter()
            .map(|a| a.grid_index as u64)
            .collect();
        let evogym: Vec<u64> = expected["actuator_indices"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
        assert_eq!(grids, evogym, "{name}: actuator order");
    }
}

#[test]
fn ubot_dropped_on_the_bare_ground_under_constant_actions_matches_evogym_bit_for_bit() {
    check_lone(&run("ubot_bare_constant"));
}

#[test]
fn ubot_hopping_on_the_bare_ground_under_the_square_schedule_matches_evogym_bit_for_bit() {
    check_lone(&run("ubot_bare_square"));
}

#[test]
fn small_bot_dropped_on_the_bare_ground_matches_evogym_bit_for_bit() {
    check_lone(&run("small_bot_bare_constant"));
}

/// The lockstep engine with no static object at all: two lanes of the Ubot (constant and
/// square actions) under every instruction set, each against EvoGym's run.
#[test]
fn lanes_of_a_batch_on_the_bare_ground_match_evogym_bit_for_bit_under_every_instruction_set() {
    let runs = [run("ubot_bare_constant"), run("ubot_bare_square")];
    let model = Arc::new(Model::build(&bare_scene(&runs[0])));
    assert_eq!(
        Model::build(&bare_scene(&runs[1])),
        *model,
        "one world for both"
    );
    let mut tried = 0;
    for simd in [Simd::Portable, Simd::Avx2, Simd::Avx512] {
        if !simd.is_available() {
            continue;
        }
        tried += 1;
        let mut batch: Batch<2> = Batch::new(Arc::clone(&model));
        batch.set_simd(simd);
        let (mut xs, mut ys) = (vec![0.0; 32], vec![0.0; 32]);
        let mut recorded: Vec<_> = runs.iter().map(|r| r.positions.iter().peekable()).collect();
        for t in 0..=1000 {
            if t > 0 {
                for (lane, run) in runs.iter().enumerate() {
                    batch.set_lane_action(lane, &run.actions[t - 1][1..]);
                }
                assert_eq!(batch.step(), [false, false]);
            }
            for (lane, run) in runs.iter().enumerate() {
                assert_eq!(batch.time(lane), t as u64);
                if let Some(row) = recorded[lane].next_if(|row| row[0] as usize == t) {
                    batch.robot_positions(lane, &mut xs, &mut ys);
                    let what = format!("{simd:?}, lane {lane} ({})", run.name);
                    check_row(run, t, &xs, &ys, row, &what);
                }
            }
        }
        assert!(recorded.iter_mut().all(|r| r.next().is_none()));
    }
    assert!(tried >= 1);
}

//! The Ubot on EvoGym's task worlds against EvoGym itself (`tests/reference/task_worlds.json`,
//! measured by `tests/reference/measure/task_worlds.py` on the worlds of
//! `worlds/evogym/`): soft terrain whose fixed voxels belong to an object that
//! moves, many free objects, free objects beside static ones. Every step's self-collision
//! verdict and robot mean x, and every point of the world at the recorded steps, bit for bit.

use std::path::Path;

use spikewalk_physics::world::{read_objects, Scene};
use spikewalk_physics::Simulation;

use crate::support::{evogym_worlds, read_json, reference, robot_file};

/// Knuth's MMIX LCG, the state advanced before each draw: the script's generator.
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn floats(value: &serde_json::Value) -> Vec<f64> {
    value
        .as_array()
        .expect("an array")
        .iter()
        .map(|v| v.as_str().expect("a repr").parse().expect("a float"))
        .collect()
}

/// The world an environment builds: its file, the objects it adds in code, the Ubot.
fn scene_of(scene: &serde_json::Value) -> Scene {
    let worlds = evogym_worlds();
    let world_path = worlds.join(scene["world"].as_str().unwrap());
    let mut objects = read_objects(&world_path).expect("EvoGym's world file loads");
    for added in scene["added"].as_array().unwrap() {
        let path = worlds.join(added["file"].as_str().unwrap());
        let mut shapes = read_objects(&path).expect("EvoGym's object file loads");
        assert_eq!(shapes.len(), 1, "{}", path.display());
        let mut shape = shapes.remove(0);
        shape.name = added["name"].as_str().unwrap().to_owned();
        let at = added["at"].as_array().unwrap();
        shape.pos = (at[0].as_i64().unwrap(), at[1].as_i64().unwrap());
        objects.push(shape);
    }
    let at = scene["at"].as_array().unwrap();
    let robot = robot_file("ubot.json");
    Scene::assemble(
        Path::new(&world_path),
        objects,
        &robot,
        read_objects(&robot).unwrap(),
        (at[0].as_i64().unwrap(), at[1].as_i64().unwrap()),
    )
    .expect("the scene assembles")
}

/// Every point of the world as EvoGym's `pos_at_time` reports it: each object's reported
/// positions, in load order.
fn all_positions(sim: &Simulation) -> (Vec<f64>, Vec<f64>) {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for (o, object) in sim.model().objects.iter().enumerate() {
        let n = object.points.len();
        let (mut x, mut y) = (vec![0.0; n], vec![0.0; n]);
        sim.object_positions(o, &mut x, &mut y);
        xs.extend(x);
        ys.extend(y);
    }
    (xs, ys)
}

#[test]
fn the_ubot_on_evogyms_task_worlds_moves_as_in_evogym_bit_for_bit() {
    let data = read_json(&reference("task_worlds.json"));
    let scenes = data["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 7);
    let steps = data["steps"].as_u64().unwrap() as usize;
    for scene in scenes {
        let env = scene["environment"].as_str().unwrap();
        let mut sim = Simulation::from_scene(&scene_of(scene));
        assert_eq!(
            sim.model().point_count() as u64,
            scene["points"].as_u64().unwrap(),
            "{env}: points"
        );
        let mut rng = Lcg(scene["seed"].as_u64().unwrap());
        let n = sim.actuators().len();
        let unstable = scene["unstable"].as_array().unwrap();
        let mean_x = floats(&scene["robot_mean_x"]);
        let robot = sim.robot_index().unwrap();
        let points = sim.model().objects[robot].points.len();
        for t in 1..=steps {
            let action: Vec<f64> = (0..n).map(|_| 0.6 + rng.uniform()).collect();
            sim.set_action(&action).unwrap();
            let outcome = sim.step();
            assert_eq!(
                outcome.self_collision,
                unstable[t - 1].as_bool().unwrap(),
                "{env}: self-collision verdict of step {t}"
            );
            let (mut xs, mut ys) = (vec![0.0; points], vec![0.0; points]);
            sim.object_positions(robot, &mut xs, &mut ys);
            let total = xs.iter().fold(0.0, |total, x| total + x);
            let found = total / points as f64;
            assert_eq!(
                found.to_bits(),
                mean_x[t - 1].to_bits(),
                "{env}: robot mean x after step {t}: {found:?}, EvoGym has {:?}",
                mean_x[t - 1]
            );
            if let Some(recorded) = scene["positions"].get(t.to_string()) {
                let (xs, ys) = all_positions(&sim);
                for (found, expected, axis) in
                    [(xs, &recorded["x"], "x"), (ys, &recorded["y"], "y")]
                {
                    let expected = floats(expected);
                    assert_eq!(found.len(), expected.len(), "{env}: points");
                    for (p, (f, e)) in found.iter().zip(&expected).enumerate() {
                        assert_eq!(
                            f.to_bits(),
                            e.to_bits(),
                            "{env}: {axis} of point {p} after step {t}: {f:?}, EvoGym has {e:?}"
                        );
                    }
                }
            }
        }
    }
}

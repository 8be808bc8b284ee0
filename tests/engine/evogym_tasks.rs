//! EvoGym's tasks of the engine's suite on its episode stepper against EvoGym's own episodes
//! (`tests/reference/<prefix>_ubot.csv`, measured by `tests/reference/measure/evogym_tasks.py`):
//! the Ubot on each environment's world (EvoGym's file, `worlds/evogym/`) at the
//! suite's placement, the recorded actions, and every observation, reward, `terminated` and
//! `truncated` to the bit, in two lockstep lanes, to the suite's step limit.

use std::sync::Arc;

use spikewalk_engine::episode::Stepper;
use spikewalk_engine::physics::Lockstep;
use spikewalk_engine::task::{suite, Draws};
use spikewalk_engine::world::{Model, Scene};

use crate::support::{evogym_worlds, read_csv, read_json, reference, robot_file};

fn replay(name: &str, episode: &str) {
    let env = suite::find(name).unwrap();
    // An environment that moves its added objects by a random offset recorded the one in
    // effect beside the episode.
    let bodies = read_json(&reference(&episode.replace("_ubot.csv", "_bodies.json")));
    let offset = match &bodies["bodies"]["ubot"]["package_offset"] {
        serde_json::Value::Array(xy) => (xy[0].as_i64().unwrap(), xy[1].as_i64().unwrap()),
        _ => (0, 0),
    };
    assert!(
        matches!(env.draws, Some(Draws::AddedOffset(_))) || offset == (0, 0),
        "{name}: an offset for an environment that draws none"
    );
    let scene = env
        .scene_at_offset(&evogym_worlds(), &robot_file("ubot.json"), offset)
        .expect("EvoGym's world loads with the Ubot");
    let model = Model::build(&scene);
    // An environment that draws its goals recorded those of the episode.
    let task = match &bodies["bodies"]["ubot"]["goals"] {
        serde_json::Value::Array(goals) => {
            let goals = goals.iter().map(|g| g.as_i64().unwrap()).collect();
            env.task_with_goals(&model, goals).unwrap()
        }
        _ => env.task(&model).unwrap(),
    };
    let mut bodies = Lockstep::new(Arc::new(model), 2);
    let mut stepper = Stepper::new(&bodies, task, Some(env.max_episode_steps)).unwrap();
    let (header, rows) = read_csv(&reference(episode));
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let actions: Vec<usize> = (0..8).map(|i| column(&format!("a{i}"))).collect();
    let observed: Vec<usize> = (0..stepper.observation_len())
        .map(|i| column(&format!("o{i}")))
        .collect();
    assert_eq!(
        header.iter().filter(|h| h.starts_with('o')).count(),
        observed.len(),
        "{name}: observation length"
    );
    let (reward, terminated, truncated) =
        (column("reward"), column("terminated"), column("truncated"));
    let mut observation = vec![0.0; observed.len()];
    let check = |stepper: &Stepper, observation: &mut [f64], row: &[f64], t: usize| {
        for lane in 0..2 {
            stepper.observe(lane, observation);
            for (i, (&found, &c)) in observation.iter().zip(&observed).enumerate() {
                assert_eq!(
                    found.to_bits(),
                    row[c].to_bits(),
                    "{name}: lane {lane}, o{i} at step {t}: {found:?}, EvoGym has {:?}",
                    row[c]
                );
            }
        }
    };
    check(&stepper, &mut observation, &rows[0], 0);
    for (t, row) in rows.iter().enumerate().skip(1) {
        let action: Vec<f64> = actions.iter().map(|&c| row[c]).collect();
        for lane in 0..2 {
            stepper.set_action(&mut bodies, lane, &action);
        }
        let steps = stepper.step(&mut bodies).to_vec();
        for step in &steps {
            assert_eq!(
                step.reward.to_bits(),
                row[reward].to_bits(),
                "{name}: reward {t}"
            );
            assert_eq!(
                step.terminated,
                row[terminated] == 1.0,
                "{name}: terminated {t}"
            );
            assert_eq!(
                step.truncated,
                row[truncated] == 1.0,
                "{name}: truncated {t}"
            );
        }
        check(&stepper, &mut observation, row, t);
    }
    // The recorded episode ran until EvoGym ended it: by its time limit or a termination,
    // which the checks above saw the stepper report at the same step.
    let last = rows.last().unwrap();
    assert!(
        last[terminated] == 1.0 || last[truncated] == 1.0,
        "{name}: the recorded episode ends"
    );
    assert_eq!(
        last[truncated] == 1.0,
        rows.len() == env.max_episode_steps + 1,
        "{name}: truncated exactly at the time limit"
    );
}

/// The Ubot on the world of suite entry `env`, at its placement, with the objects it adds.
fn ubot_on(env: &suite::EvoGymEnv) -> Model {
    let scene = env
        .scene(&evogym_worlds(), &robot_file("ubot.json"))
        .expect("EvoGym's world loads with the Ubot");
    Model::build(&scene)
}

#[test]
fn every_suite_entry_builds_a_task_of_its_own_name_on_its_world() {
    for env in suite::SUITE {
        let model = ubot_on(env);
        let task = match env.draws {
            Some(Draws::Goals(_)) => {
                let error = env.task(&model).unwrap_err().to_string();
                assert_eq!(
                    error,
                    format!(
                        "{} walks to goals drawn for each episode: give them (task_with_goals)",
                        env.name
                    )
                );
                env.task_with_goals(&model, vec![40]).unwrap()
            }
            _ => {
                let error = env.task_with_goals(&model, vec![40]).unwrap_err();
                assert_eq!(
                    error.to_string(),
                    format!("{} does not walk to goals", env.name)
                );
                env.task(&model).unwrap()
            }
        };
        assert_eq!(task.name(), env.name);
        assert_eq!(suite::find(env.name).unwrap().world, env.world);
    }
}

#[test]
fn a_task_refuses_a_world_without_the_terrain_it_looks_at_or_without_an_actuator() {
    let jumper = suite::find("Jumper-v0").unwrap();
    // Climber-v0's world holds a "pipe" and no "ground": the jumper has nothing to look at.
    let shaft = ubot_on(suite::find("Climber-v0").unwrap());
    let error = jumper.task(&shaft).unwrap_err().to_string();
    assert_eq!(
        error,
        "Jumper-v0 looks at the object \"ground\", which the world does not have"
    );
    let scene = Scene::load(
        &evogym_worlds().join(jumper.world),
        &evogym_worlds().join("rigid_2x2.json"),
        jumper.at,
    )
    .unwrap();
    let error = jumper.task(&Model::build(&scene)).unwrap_err().to_string();
    assert_eq!(
        error,
        "Jumper-v0 needs a body with at least one actuator (voxel type 3 or 4); this one has none"
    );
}

#[test]
fn walker_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Walker-v0", "walker_v0_ubot.csv");
}

#[test]
fn bridge_walker_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("BridgeWalker-v0", "bridge_walker_v0_ubot.csv");
}

#[test]
fn jumper_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Jumper-v0", "jumper_v0_ubot.csv");
}

#[test]
fn balancer_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Balancer-v0", "balancer_v0_ubot.csv");
}

#[test]
fn balancer_v1_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Balancer-v1", "balancer_v1_ubot.csv");
}

#[test]
fn up_stepper_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("UpStepper-v0", "up_stepper_v0_ubot.csv");
}

#[test]
fn down_stepper_v0_turns_over_on_the_stepper_as_in_evogyms_episode_bit_for_bit() {
    replay("DownStepper-v0", "down_stepper_v0_ubot.csv");
}

#[test]
fn obstacle_traverser_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("ObstacleTraverser-v0", "obstacle_traverser_v0_ubot.csv");
}

#[test]
fn obstacle_traverser_v1_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("ObstacleTraverser-v1", "obstacle_traverser_v1_ubot.csv");
}

#[test]
fn hurdler_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Hurdler-v0", "hurdler_v0_ubot.csv");
}

#[test]
fn gap_jumper_v0_falls_on_the_stepper_as_in_evogyms_episode_bit_for_bit() {
    replay("GapJumper-v0", "gap_jumper_v0_ubot.csv");
}

#[test]
fn platform_jumper_v0_falls_and_turns_over_on_the_stepper_as_in_evogyms_episode_bit_for_bit() {
    replay("PlatformJumper-v0", "platform_jumper_v0_ubot.csv");
}

#[test]
fn carrier_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Carrier-v0", "carrier_v0_ubot.csv");
}

#[test]
fn carrier_v1_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Carrier-v1", "carrier_v1_ubot.csv");
}

#[test]
fn pusher_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Pusher-v0", "pusher_v0_ubot.csv");
}

#[test]
fn pusher_v1_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Pusher-v1", "pusher_v1_ubot.csv");
}

#[test]
fn lifter_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Lifter-v0", "lifter_v0_ubot.csv");
}

#[test]
fn beam_toppler_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("BeamToppler-v0", "beam_toppler_v0_ubot.csv");
}

#[test]
fn beam_slider_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("BeamSlider-v0", "beam_slider_v0_ubot.csv");
}

#[test]
fn thrower_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Thrower-v0", "thrower_v0_ubot.csv");
}

#[test]
fn area_maximizer_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("AreaMaximizer-v0", "area_maximizer_v0_ubot.csv");
}

#[test]
fn area_minimizer_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("AreaMinimizer-v0", "area_minimizer_v0_ubot.csv");
}

#[test]
fn wingspan_mazimizer_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("WingspanMazimizer-v0", "wingspan_mazimizer_v0_ubot.csv");
}

#[test]
fn height_maximizer_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("HeightMaximizer-v0", "height_maximizer_v0_ubot.csv");
}

#[test]
fn climber_v0_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Climber-v0", "climber_v0_ubot.csv");
}

#[test]
fn climber_v1_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Climber-v1", "climber_v1_ubot.csv");
}

#[test]
fn climber_v2_on_the_stepper_equals_evogyms_episode_bit_for_bit() {
    replay("Climber-v2", "climber_v2_ubot.csv");
}

#[test]
fn flipper_v0_counts_its_flips_on_the_stepper_as_in_evogyms_episode_bit_for_bit() {
    replay("Flipper-v0", "flipper_v0_ubot.csv");
}

#[test]
fn cave_crawler_v0_sees_its_soft_cave_move_on_the_stepper_as_in_evogyms_episode_bit_for_bit() {
    replay("CaveCrawler-v0", "cave_crawler_v0_ubot.csv");
}

#[test]
fn traverser_v0_sees_its_free_blocks_move_on_the_stepper_as_in_evogyms_episode_bit_for_bit() {
    replay("Traverser-v0", "traverser_v0_ubot.csv");
}

#[test]
fn catcher_v0_with_its_package_where_evogym_drew_it_equals_evogyms_episode_bit_for_bit() {
    replay("Catcher-v0", "catcher_v0_ubot.csv");
}

#[test]
fn bidirectional_walker_v0_walks_to_the_goals_evogym_drew_bit_for_bit() {
    replay("BidirectionalWalker-v0", "bidirectional_walker_v0_ubot.csv");
}

#[test]
fn a_lane_restarted_alone_starts_over_while_the_other_lanes_go_on() {
    let env = suite::find("Flipper-v0").unwrap();
    let model = Arc::new(ubot_on(env));
    let task = env.task(&model).unwrap();
    let action = |t: usize| [if (t / 12).is_multiple_of(2) { 1.6 } else { 0.6 }; 8];
    // Lane 0 runs 30 steps; lane 1 runs 10, is put back at time 0 alone, then runs 20.
    let mut pair = Lockstep::new(Arc::clone(&model), 2);
    let mut stepper = Stepper::new(&pair, Arc::clone(&task), Some(env.max_episode_steps)).unwrap();
    for t in 0..30 {
        if t == 10 {
            pair.reset_lane(1);
            stepper.restart_lane(&pair, 1);
            assert_eq!((stepper.time(0), stepper.time(1)), (10, 0));
        }
        let lane_one_time = if t < 10 { t } else { t - 10 };
        stepper.set_action(&mut pair, 0, &action(t));
        stepper.set_action(&mut pair, 1, &action(lane_one_time));
        stepper.step(&mut pair);
    }
    // Each lane against a lone episode of its own length.
    let lone = |steps: usize| {
        let mut one = Lockstep::new(Arc::clone(&model), 1);
        let mut lone = Stepper::new(&one, Arc::clone(&task), None).unwrap();
        for t in 0..steps {
            lone.set_action(&mut one, 0, &action(t));
            lone.step(&mut one);
        }
        let mut observation = vec![0.0; lone.observation_len()];
        lone.observe(0, &mut observation);
        (observation, lone.episode_return(0), lone.time(0))
    };
    let mut observation = vec![0.0; stepper.observation_len()];
    for (lane, steps) in [(0, 30), (1, 20)] {
        stepper.observe(lane, &mut observation);
        let (expected, episode_return, time) = lone(steps);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&observation), bits(&expected), "lane {lane}");
        assert_eq!(
            stepper.episode_return(lane).to_bits(),
            episode_return.to_bits()
        );
        assert_eq!(stepper.time(lane), time);
    }
}

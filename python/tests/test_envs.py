"""The gymnasium environments: EvoGym's tasks (spikewalk/Walker-v0, BridgeWalker-v0,
Jumper-v0, Balancer-v0, Balancer-v1, the seven traversals of fixed terrain, Lifter-v0, Carrier-v0/v1, Pusher-v0/v1, the beam tasks, Thrower-v0, the four shape-change tasks, Climber-v0, Climber-v1, Climber-v2, Flipper-v0, CaveCrawler-v0, Traverser-v0, Catcher-v0, BidirectionalWalker-v0) equal to EvoGym's to the bit over the recorded episodes
(tests/reference/<prefix>_*.csv, measure/evogym_tasks.py), the paper's task against the
reference Ubot runs, and gymnasium's checker on them."""

import random

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import spikewalk  # noqa: F401 - registers the environments

from conftest import assert_bits_equal, read_json, read_rows, read_table

BODIES = read_json("walker_v0_bodies.json")["bodies"]
TASKS = {
    "Walker-v0": BODIES,
    "BridgeWalker-v0": read_json("bridge_walker_v0_bodies.json")["bodies"],
    "Jumper-v0": read_json("jumper_v0_bodies.json")["bodies"],
    "Balancer-v0": read_json("balancer_v0_bodies.json")["bodies"],
    "UpStepper-v0": read_json("up_stepper_v0_bodies.json")["bodies"],
    "DownStepper-v0": read_json("down_stepper_v0_bodies.json")["bodies"],
    "ObstacleTraverser-v0": read_json("obstacle_traverser_v0_bodies.json")["bodies"],
    "ObstacleTraverser-v1": read_json("obstacle_traverser_v1_bodies.json")["bodies"],
    "Hurdler-v0": read_json("hurdler_v0_bodies.json")["bodies"],
    "GapJumper-v0": read_json("gap_jumper_v0_bodies.json")["bodies"],
    "PlatformJumper-v0": read_json("platform_jumper_v0_bodies.json")["bodies"],
    "Balancer-v1": read_json("balancer_v1_bodies.json")["bodies"],
    "Lifter-v0": read_json("lifter_v0_bodies.json")["bodies"],
    "Carrier-v0": read_json("carrier_v0_bodies.json")["bodies"],
    "Carrier-v1": read_json("carrier_v1_bodies.json")["bodies"],
    "Pusher-v0": read_json("pusher_v0_bodies.json")["bodies"],
    "Pusher-v1": read_json("pusher_v1_bodies.json")["bodies"],
    "BeamToppler-v0": read_json("beam_toppler_v0_bodies.json")["bodies"],
    "BeamSlider-v0": read_json("beam_slider_v0_bodies.json")["bodies"],
    "Thrower-v0": read_json("thrower_v0_bodies.json")["bodies"],
    "AreaMaximizer-v0": read_json("area_maximizer_v0_bodies.json")["bodies"],
    "AreaMinimizer-v0": read_json("area_minimizer_v0_bodies.json")["bodies"],
    "WingspanMazimizer-v0": read_json("wingspan_mazimizer_v0_bodies.json")["bodies"],
    "HeightMaximizer-v0": read_json("height_maximizer_v0_bodies.json")["bodies"],
    "Climber-v0": read_json("climber_v0_bodies.json")["bodies"],
    "Climber-v1": read_json("climber_v1_bodies.json")["bodies"],
    "Climber-v2": read_json("climber_v2_bodies.json")["bodies"],
    "Flipper-v0": read_json("flipper_v0_bodies.json")["bodies"],
    "CaveCrawler-v0": read_json("cave_crawler_v0_bodies.json")["bodies"],
    "Traverser-v0": read_json("traverser_v0_bodies.json")["bodies"],
    "Catcher-v0": read_json("catcher_v0_bodies.json")["bodies"],
    "BidirectionalWalker-v0": read_json("bidirectional_walker_v0_bodies.json")["bodies"],
}


@pytest.mark.parametrize("env_id", list(TASKS))
@pytest.mark.parametrize("body", ["ubot", "sampled"])
def test_evogym_task_env_equals_evogyms_episode(env_id, body):
    spec = TASKS[env_id][body]
    structure = np.array(spec["structure_row0_top"])
    connections = np.array(spec["connections"])
    if "python_random_seed" in spec:
        # Catcher-v0 draws its package's place, BidirectionalWalker-v0 its goals, from
        # Python's random, as EvoGym's do.
        random.seed(spec["python_random_seed"])
    env = gym.make(f"spikewalk/{env_id}", body=structure, connections=connections)
    header, rows = read_rows(spec["actions_file"])
    k = sum(1 for h in header if h.startswith("a"))
    obs_cols = [i for i, h in enumerate(header) if h.startswith("o")]
    reward_col = header.index("reward")
    assert env.action_space.shape == (k,) and env.action_space.dtype == np.float64
    assert env.observation_space.shape == (spec["observation_size"],)
    observation, info = env.reset(seed=42)
    assert info == {}
    expected = lambda row: np.array([float(row[i]) for i in obs_cols])  # noqa: E731
    assert_bits_equal(observation, expected(rows[0]), "reset observation")
    total = 0.0
    for row in rows[1:]:
        t = int(row[0])
        action = np.array([float(v) for v in row[1 : 1 + k]])
        observation, reward, terminated, truncated, info = env.step(action)
        assert_bits_equal(observation, expected(row), f"observation {t}")
        assert_bits_equal(reward, float(row[reward_col]), f"reward {t}")
        assert int(terminated) == int(row[reward_col + 1]), t
        assert int(truncated) == int(row[reward_col + 2]), t
        assert isinstance(terminated, bool)
        total += reward
    assert t == spec["steps"] and truncated == spec["truncated"]
    assert terminated == spec["terminated"]
    assert env.spec.max_episode_steps == spec["max_episode_steps"]
    assert repr(float(total)) == spec["total_reward"]


def test_walker_v0_second_episode_repeats_the_first():
    spec = BODIES["ubot"]
    env = gym.make(
        "spikewalk/Walker-v0",
        body=np.array(spec["structure_row0_top"]),
        connections=np.array(spec["connections"]),
    )
    rng = np.random.default_rng(1)
    actions = rng.uniform(0.6, 1.6, size=(40, 8))
    runs = []
    for _ in range(2):
        first, _ = env.reset()
        runs.append([first] + [env.step(a)[0] for a in actions])
    for t, (a, b) in enumerate(zip(*runs)):
        assert_bits_equal(a, b, f"observation {t}")


def test_ubot_platform_follows_the_reference_run():
    env = gym.make("spikewalk/UbotPlatform-v0")
    observation, info = env.reset(seed=0)
    assert observation.shape == (16,) and info == {"displacement": 0.0}
    actions = read_table("ubot_square_actions.csv")
    positions = read_table("ubot_square_pos.csv")
    rewards = 0.0
    for t in range(1000):
        observation, reward, terminated, truncated, info = env.step(actions[t])
        rewards += reward
        assert not terminated
        assert truncated == (t == 999)
        if t + 1 in positions:
            assert_bits_equal(
                env.unwrapped.robot_positions().ravel(), positions[t + 1], f"positions {t + 1}"
            )
    fitness = read_json("ubot_fitness.json")["scenarios"]["square"]
    assert info["displacement"] == fitness["fitness_mean_dx_voxels"]
    assert abs(rewards - info["displacement"]) < 1e-12


def test_ubot_platform_observation_is_the_controllers_telemetry():
    # The paper's `corners` input at time 0 (docs/control.md §5): per actuator, the distances
    # of its centre to the robot's top-left and bottom-right points, voxel units.
    env = gym.make("spikewalk/UbotPlatform-v0")
    observation, _ = env.reset()
    actuators = read_json("control_ubot_geometry.json")["actuators"]
    expected = np.array([[a["d_tl"], a["d_br"]] for a in actuators]).ravel()
    assert observation.shape == expected.shape
    assert np.allclose(observation, expected, atol=1e-6)  # the reference rounds to 6 places


def test_ubot_platform_clips_and_checks_actions():
    env = gym.make("spikewalk/UbotPlatform-v0").unwrapped
    env.reset()
    a, *_ = env.step(np.full(8, 5.0))
    env.reset()
    b, *_ = env.step(np.full(8, 1.6))
    assert_bits_equal(a, b, "clipped to 1.6")
    with pytest.raises(ValueError, match="expected action with 8 values"):
        env.step(np.ones(3))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full(8, np.nan))


@pytest.mark.parametrize(
    "env_id",
    [f"spikewalk/{name}" for name in TASKS] + ["spikewalk/UbotPlatform-v0"],
)
def test_gymnasium_check_env(env_id):
    kwargs = {}
    if env_id != "spikewalk/UbotPlatform-v0":
        kwargs = {"body": np.array(BODIES["ubot"]["structure_row0_top"])}
    env = gym.make(env_id, **kwargs)
    check_env(env.unwrapped, skip_render_check=True)


def test_an_unknown_task_is_refused_with_the_known_ones_listed():
    body = np.array(BODIES["ubot"]["structure_row0_top"])
    known = r"unknown task 'Balancer-v9'; the known ones are .*Balancer-v1"
    with pytest.raises(ValueError, match=known):
        spikewalk.envs.EvoGymTaskEnv(body, task="Balancer-v9")


def test_a_body_without_an_actuator_is_refused_by_name():
    with pytest.raises(ValueError, match="Balancer-v0 needs a body with at least one actuator"):
        gym.make("spikewalk/Balancer-v0", body=np.ones((3, 3)))


def test_catcher_draws_its_package_place_from_pythons_random_at_make_and_at_every_reset():
    spec = TASKS["Catcher-v0"]["ubot"]
    body = np.array(spec["structure_row0_top"])

    def package_at_reset(seed, resets):
        random.seed(seed)
        env = gym.make("spikewalk/Catcher-v0", body=body)
        for _ in range(resets):
            observation, _ = env.reset()
        # The package's mean position, from the observation's offset to the robot's.
        return tuple(observation[:2])

    # EvoGym's episode: the draw at make, then the one at the first reset.
    assert package_at_reset(spec["python_random_seed"], 1) == package_at_reset(
        spec["python_random_seed"], 1
    )
    # Another reset draws again: over a few seeds and resets, the places differ.
    places = {package_at_reset(seed, resets) for seed in (1, 2, 3) for resets in (1, 2)}
    assert len(places) > 1
    # Python's generator, not gymnasium's: reset(seed=...) does not fix the place.
    random.seed(5)
    env = gym.make("spikewalk/Catcher-v0", body=body)
    draws = {tuple(env.reset(seed=0)[0][:2]) for _ in range(4)}
    assert len(draws) > 1


def test_bidirectional_walker_draws_its_goals_from_pythons_random_at_make_and_at_every_reset():
    spec = TASKS["BidirectionalWalker-v0"]["ubot"]
    body = np.array(spec["structure_row0_top"])
    random.seed(spec["python_random_seed"])
    env = gym.make("spikewalk/BidirectionalWalker-v0", body=body)
    env.reset(seed=42)
    # EvoGym's goals for the recorded episode: drawn at make, then again at reset.
    assert env.unwrapped.goals == spec["goals"]
    goals = [tuple(env.unwrapped.goals)]
    for _ in range(3):
        env.reset()
        goals.append(tuple(env.unwrapped.goals))
    assert len(set(goals)) == 4
    for drawn in goals:
        # From 35, goals in [20, 50) until the walk between them covers 100 voxels.
        assert all(20 <= g < 50 for g in drawn)
        steps = [abs(a - b) for a, b in zip((35,) + drawn, drawn)]
        assert sum(steps) >= 100 and sum(steps[:-1]) < 100


def test_the_package_ships_every_file_the_suites_worlds_are_built_from():
    for name, world, _, _, added, _ in spikewalk._native.evogym_envs():
        files = [world] + [file for file, _, _ in added]
        for file in files:
            assert spikewalk.data_path(file), (name, file)

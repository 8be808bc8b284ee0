"""spikewalk.envs.EvoGymBase and BenchmarkBase: custom environments written as EvoGym's
custom-environment tutorial writes them (a subclass calling the base's helpers), with the
import changed to spikewalk's, replay EvoGym's recorded episodes bit for bit (Walker-v0's
velocity and relative positions, Jumper-v0's floor, Climber-v2's ceiling and orientation)."""

import numpy as np
import pytest
from gymnasium import spaces

import spikewalk
from spikewalk import EvoWorld
from spikewalk.envs import BenchmarkBase, EvoGymBase

from conftest import assert_bits_equal, read_json, read_rows


class CustomWalk(BenchmarkBase):
    """A user's environment: the robot at `at` on `world`, observing what `observe` picks,
    rewarded for the mean point's move along `axis` (benchmark units)."""

    def __init__(self, body, connections, world, at, observe, axis=0):
        self.world = EvoWorld.from_json(spikewalk.data_path(world))
        self.world.add_from_array("robot", body, *at, connections=connections)
        BenchmarkBase.__init__(self, world=self.world)
        self._observe, self._axis = observe, axis
        n = self.get_actuator_indices("robot").size
        self.action_space = spaces.Box(low=0.6, high=1.6, shape=(n,), dtype=float)

    def observation(self):
        return np.concatenate([part(self) for part in self._observe])

    def step(self, action):
        before = np.mean(self.object_pos_at_time(self.get_time(), "robot"), 1)
        unstable = super().step({"robot": action})
        after = np.mean(self.object_pos_at_time(self.get_time(), "robot"), 1)
        return self.observation(), after[self._axis] - before[self._axis], unstable, False, {}

    def reset(self, seed=None, options=None):
        super().reset(seed=seed, options=options)
        return self.observation(), {}


VELOCITY = lambda env: env.get_vel_com_obs("robot")  # noqa: E731
RELATIVE = lambda env: env.get_relative_pos_obs("robot")  # noqa: E731
ORIENTATION = lambda env: env.get_ort_obs("robot")  # noqa: E731

CASES = {
    "Walker-v0": ("walker_v0", "Walker-v0.json", (1, 1), [VELOCITY, RELATIVE], 0),
    "Jumper-v0": (
        "jumper_v0", "Jumper-v0.json", (32, 1),
        [VELOCITY, RELATIVE, lambda env: env.get_floor_obs("robot", ["ground"], 2)], None,
    ),
    "Climber-v2": (
        "climber_v2", "Climber-v2.json", (1, 1),
        [VELOCITY, ORIENTATION, RELATIVE, lambda env: env.get_ceil_obs("robot", ["pipe"], 3)],
        None,
    ),
}


@pytest.mark.parametrize("name", list(CASES))
def test_a_custom_environment_on_the_base_classes_replays_evogyms_episode(name):
    prefix, world, at, observe, axis = CASES[name]
    spec = read_json(f"{prefix}_bodies.json")["bodies"]["ubot"]
    env = CustomWalk(
        np.array(spec["structure_row0_top"]), np.array(spec["connections"]), world, at, observe,
        axis or 0,
    )
    header, rows = read_rows(spec["actions_file"])
    k = sum(1 for h in header if h.startswith("a"))
    obs_cols = [i for i, h in enumerate(header) if h.startswith("o")]
    expected = lambda row: np.array([float(row[i]) for i in obs_cols])  # noqa: E731
    observation, _ = env.reset(seed=42)
    assert_bits_equal(observation, expected(rows[0]), "reset observation")
    reward_col = header.index("reward")
    for row in rows[1:]:
        action = np.array([float(v) for v in row[1 : 1 + k]])
        observation, reward, _, _, _ = env.step(action)
        assert_bits_equal(observation, expected(row), f"observation {row[0]}")
        if axis is not None:
            # Walker-v0's reward is the move right, the goal's bonus never reached.
            assert_bits_equal(reward, float(row[reward_col]), f"reward {row[0]}")


def test_the_base_helpers_are_evogyms_in_voxel_units_and_the_benchmark_scales_them():
    spec = read_json("walker_v0_bodies.json")["bodies"]["ubot"]
    world = EvoWorld.from_json(spikewalk.data_path("Walker-v0.json"))
    world.add_from_array("robot", np.array(spec["structure_row0_top"]), 1, 1)
    plain, bench = EvoGymBase(world), BenchmarkBase(world)
    assert plain.get_time() == 0 and plain.get_dim_action_space("robot") == 8
    assert (plain.get_pos_com_obs("robot") * 0.1 == bench.get_pos_com_obs("robot")).all()
    assert (plain.object_pos_at_time(0, "robot") * 0.1 == bench.object_pos_at_time(0, "robot")).all()
    floor = plain.get_floor_obs("robot", ["ground"], 2)
    assert floor.shape == (5,) and (floor >= 0).all() and (floor <= 5).all()
    assert plain.get_floor_obs("robot", [], 2) is None
    assert plain.render() is None  # no render mode: nothing drawn
    plain.step({"robot": np.full(8, 9.0)})  # clipped to 1.6, as EvoGym's base clips
    assert plain.get_time() == 1
    plain.reset()
    assert plain.get_time() == 0

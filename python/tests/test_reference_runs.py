"""The Ubot runs of tests/reference/, measured with EvoGym 2.0.0, reproduced bit for bit
through the EvoGym-style API: the same calls an EvoGym script makes, only the import
changed."""

import numpy as np
import pytest

from spikewalk import EvoSim, EvoWorld, WorldObject

from conftest import assert_bits_equal, read_json, read_table, reference


def run(world_file, robot_file, at, actions, steps):
    """The measurement scripts' loop: set the action of step t, step, read positions."""
    world = EvoWorld.from_json(world_file)
    robot = WorldObject.from_json(robot_file)
    world.add_from_array(
        "robot", robot.get_structure(), at[0], at[1], connections=robot.get_connections()
    )
    sim = EvoSim(world)
    positions = {0: sim.object_pos_at_time(0, "robot")}
    for t in range(steps):
        sim.set_action("robot", np.clip(actions[t], 0.6, 1.6))
        assert sim.step() is False
        positions[t + 1] = sim.object_pos_at_time(sim.get_time(), "robot")
    return sim, positions


def check(positions, expected_file):
    expected = read_table(expected_file)
    assert len(expected) == 281  # every step to 200, then every 10th to 1000
    for t, row in expected.items():
        assert_bits_equal(positions[t].ravel(), row, f"{expected_file} at t = {t}")


@pytest.mark.parametrize("schedule", ["square", "constant", "random"])
def test_ubot_on_the_platform(schedule):
    actions = read_table(f"ubot_{schedule}_actions.csv")
    sim, positions = run(
        reference("bigger_platform.json"), reference("bestbot.json"), (3, 1), actions, 1000
    )
    check(positions, f"ubot_{schedule}_pos.csv")
    # The fitness the reference computed with numpy from EvoGym's positions.
    fitness = read_json("ubot_fitness.json")["scenarios"][schedule]
    assert np.mean(positions[1000][0]) - np.mean(positions[0][0]) == fitness[
        "fitness_mean_dx_voxels"
    ]
    # Past times are still readable: the simulator keeps every snapshot.
    assert_bits_equal(sim.object_pos_at_time(150, "robot"), positions[150], "read back at 150")


@pytest.mark.parametrize(
    "robot, actions, expected",
    [
        ("robots/ubot.json", "ubot_constant_actions.csv", "ubot_bare_constant_pos.csv"),
        ("robots/ubot.json", "ubot_square_actions.csv", "ubot_bare_square_pos.csv"),
        ("robots/small_bot.json", "small_bot_bare_constant_actions.csv",
         "small_bot_bare_constant_pos.csv"),
    ],
)
def test_robots_on_the_bare_ground(robot, actions, expected):
    from conftest import repo

    _, positions = run(
        reference("bare_ground_world.json"), repo(robot), (3, 2), read_table(actions), 1000
    )
    check(positions, expected)


def test_initial_positions_of_the_whole_world():
    world = EvoWorld.from_json(reference("bigger_platform.json"))
    robot = WorldObject.from_json(reference("bestbot.json"))
    world.add_from_array("robot", robot.get_structure(), 3, 1, connections=robot.get_connections())
    sim = EvoSim(world)
    everything = sim.pos_at_time(0)
    assert everything.shape == (2, 234)
    initial = read_table("ubot_initial_positions.csv")
    # ubot_initial_positions.csv: one row per point (point, x, y).
    xy = np.array([initial[p] for p in range(32)]).T
    assert_bits_equal(everything[:, :32], xy, "initial robot points")

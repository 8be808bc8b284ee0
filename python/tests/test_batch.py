"""SimBatch: N copies of a world, each bit for bit a lone EvoSim of it."""

import os

import numpy as np
import pytest

from spikewalk import EvoSim, EvoWorld, SimBatch, WorldObject, data_path

from conftest import assert_bits_equal


def ubot_world():
    world = EvoWorld.from_json(data_path("platform.json"))
    robot = WorldObject.from_json(data_path("ubot.json"))
    world.add_from_array("robot", robot.get_structure(), 3, 1, connections=robot.get_connections())
    return world


@pytest.mark.parametrize("copies, threads", [(1, 1), (5, 1), (19, 2), (3, 4)])
def test_every_copy_equals_a_lone_simulation(copies, threads):
    world = ubot_world()
    rng = np.random.default_rng(copies)
    steps = 60
    actions = rng.uniform(0.6, 1.6, size=(steps, copies, 8))
    batch = SimBatch(world, copies, threads=threads)
    # More threads than copies or than cores could not run at once, so are not started.
    assert batch.copies == copies and batch.threads == min(threads, copies, os.cpu_count())
    for t in range(steps):
        batch.set_action("robot", actions[t])
        flags = batch.step()
        assert flags.shape == (copies,) and flags.dtype == np.bool_ and not flags.any()
    positions = batch.object_pos("robot")
    velocities = batch.object_vel("robot")
    assert positions.shape == (copies, 2, 32) and velocities.shape == (copies, 2, 32)
    assert batch.get_time().tolist() == [steps] * copies
    for copy in range(copies):
        lone = EvoSim(world)
        for t in range(steps):
            lone.set_action("robot", actions[t, copy])
            lone.step()
        assert_bits_equal(positions[copy], lone.object_pos_at_time(steps, "robot"), f"copy {copy}")
        assert_bits_equal(velocities[copy], lone.object_vel_at_time(steps, "robot"), f"vel {copy}")


def test_reset_goes_back_to_time_zero_and_repeats():
    world = ubot_world()
    batch = SimBatch(world, 3)
    actions = np.tile(np.linspace(0.7, 1.5, 8), (3, 1))
    start = batch.object_pos("robot")
    for _ in range(30):
        batch.set_action("robot", actions)
        batch.step()
    after = batch.object_pos("robot")
    batch.reset()
    assert batch.get_time().tolist() == [0, 0, 0]
    assert_bits_equal(batch.object_pos("robot"), start, "reset positions")
    assert not batch.object_vel("robot").any()
    for _ in range(30):
        batch.set_action("robot", actions)
        batch.step()
    assert_bits_equal(batch.object_pos("robot"), after, "after reset")


def test_bad_batch_input_raises():
    world = ubot_world()
    with pytest.raises(ValueError, match="at least one copy"):
        SimBatch(world, 0)
    with pytest.raises(ValueError, match="threads must be at least 1"):
        SimBatch(world, 2, threads=0)
    with pytest.raises(TypeError):
        SimBatch(world, 2.5)
    batch = SimBatch(world, 4)
    with pytest.raises(ValueError, match=r"expected actions of shape \(4, 8\)"):
        batch.set_action("robot", np.ones((3, 8)))
    with pytest.raises(ValueError, match=r"expected actions of shape \(4, 8\)"):
        batch.set_action("robot", np.ones(8))
    bad = np.ones((4, 8))
    bad[2, 5] = np.nan
    with pytest.raises(ValueError, match=r"copy 2.*finite|finite.*copy 2"):
        batch.set_action("robot", bad)
    with pytest.raises(ValueError, match="nobody is not a valid robot name"):
        batch.set_action("nobody", np.ones((4, 8)))
    with pytest.raises(ValueError, match="nobody is not a valid object name"):
        batch.object_pos("nobody")


def test_lone_simulations_step_in_parallel_python_threads():
    """EvoSim releases the GIL while it steps: simulations in several Python threads run
    at once and still give the lone results."""
    import threading

    world = ubot_world()
    actions = np.random.default_rng(5).uniform(0.6, 1.6, size=(2, 40, 8))
    results = [None, None]

    def run(i):
        sim = EvoSim(world)
        for a in actions[i]:
            sim.set_action("robot", a)
            sim.step()
        results[i] = sim.object_pos_at_time(40, "robot")

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i in range(2):
        sim = EvoSim(world)
        sim.step_many("robot", actions[i])
        assert_bits_equal(results[i], sim.object_pos_at_time(40, "robot"), f"thread {i}")

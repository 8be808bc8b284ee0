"""Inputs beyond what can work are Python exceptions naming the limit, never an abort of
the interpreter; long native calls stop on Ctrl-C with KeyboardInterrupt."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

from spikewalk import EvoSim, EvoWorld, SimBatch, WorldObject, data_path, evaluate_genome
from spikewalk.envs import WalkerEnv

from conftest import repo


def ubot_world():
    world = EvoWorld.from_json(data_path("platform.json"))
    robot = WorldObject.from_json(data_path("ubot.json"))
    world.add_from_array("robot", robot.get_structure(), 3, 1, connections=robot.get_connections())
    return world


def test_actions_must_be_one_real_value_per_actuator():
    sim = EvoSim(ubot_world())
    k = sim.get_dim_action_space("robot")
    with pytest.raises(ValueError, match=r"1-D array.*shape \(2, 4\)"):
        sim.set_action("robot", np.ones((2, 4)))
    with pytest.raises(ValueError, match="complex"):
        sim.set_action("robot", np.ones(k) + 1j)
    with pytest.raises(ValueError, match="complex"):
        sim.step_many("robot", np.ones((3, k), dtype=complex))


def test_a_world_position_beyond_the_largest_world_is_refused():
    world = EvoWorld.from_json(data_path("platform.json"))
    world.add_from_array("robot", np.array([[3]]), 20000, 1)
    with pytest.raises(ValueError, match="MAX_WORLD_SIDE"):
        EvoSim(world)


def test_walker_on_a_body_without_actuators_says_so():
    with pytest.raises(ValueError, match="at least one actuator"):
        WalkerEnv(np.array([[1, 1], [1, 1]]))


def test_a_batch_too_large_for_memory_is_a_memory_error_and_threads_stop_at_the_cores():
    with pytest.raises(MemoryError, match="use fewer copies"):
        SimBatch(ubot_world(), 10**12)
    batch = SimBatch(ubot_world(), 4, threads=64)
    assert batch.threads <= min(4, os.cpu_count())


def test_a_step_many_history_beyond_memory_is_a_memory_error_that_keeps_the_steps():
    # In a fresh interpreter whose address space is limited to what it uses plus 64 MiB:
    # the history of ~10,000 steps fills it (a few seconds), an abort would kill it.
    script = textwrap.dedent(
        """
        import resource
        import numpy as np
        from test_limits import ubot_world
        from spikewalk import EvoSim
        sim = EvoSim(ubot_world())
        k = sim.get_dim_action_space("robot")
        actions = np.ones((1_000_000, k))
        with open("/proc/self/status") as status:
            used = int(status.read().split("VmSize:")[1].split()[0]) * 1024
        limit = used + (64 << 20)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        try:
            sim.step_many("robot", actions)
        except MemoryError as error:
            taken = sim.get_time()
            assert 0 < taken < len(actions), taken
            assert f"{taken} steps of this call" in str(error), (taken, str(error))
            sim.revert(0)
            sim.step()
            print("memory error after", taken, "steps")
        """
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         cwd=repo("python", "tests"), timeout=600)
    assert out.returncode == 0, out.stderr
    assert "memory error after" in out.stdout, out.stdout


def interrupt_after(seconds):
    """Sends this process SIGINT (a Ctrl-C) after `seconds`."""
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_interrupts_a_long_step_many():
    sim = EvoSim(ubot_world())
    k = sim.get_dim_action_space("robot")
    actions = np.ones((400_000, k))
    interrupt_after(0.5)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        sim.step_many("robot", actions)
    assert 0 < sim.get_time() < len(actions)
    assert time.monotonic() - start < 30


def test_ctrl_c_interrupts_a_long_evaluate_genome(tmp_path):
    path = tmp_path / "genome.json"
    genome = {"format_version": 1, "config": {"preset": "paper"}, "genome": [0.5] * 72}
    path.write_text(json.dumps(genome))
    interrupt_after(0.5)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        evaluate_genome(path, steps=100_000_000)
    assert time.monotonic() - start < 30

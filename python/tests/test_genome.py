"""evaluate_genome: the fitness `spikewalk run` prints, to the bit."""

import json
import math
import os
import re
import subprocess

import numpy as np
import pytest

from spikewalk import EvoSim, EvoWorld, WorldObject, data_path, evaluate_genome

from conftest import repo


def write_genome(path, config, genome):
    path.write_text(json.dumps({"format_version": 1, "config": config, "genome": list(genome)}))
    return path


def test_a_sine_genome_scores_what_its_actions_do_through_the_evogym_api(tmp_path):
    """The sine controller's actions depend on time alone, so the episode can be replayed
    through EvoSim: same trajectory, same fitness, bit for bit."""
    rng = np.random.default_rng(3)
    waves = rng.uniform([0.5, 0.2, 0.0], [3.0, 0.6, 6.0], size=(8, 3))
    config = {"preset": "paper", "controller": "sine", "sine_offset": 1.0, "control_every": 12}
    fitness = evaluate_genome(write_genome(tmp_path / "sine.json", config, waves.ravel()))

    world = EvoWorld.from_json(data_path("platform.json"))
    robot = WorldObject.from_json(data_path("ubot.json"))
    world.add_from_array("robot", robot.get_structure(), 3, 1, connections=robot.get_connections())
    sim = EvoSim(world)
    start = sim.object_pos_at_time(0, "robot")
    for step in range(1000):
        if step % 12 == 0:
            t = step / 50.0
            action = [
                min(max(a * math.sin(2.0 * math.pi * f * t + p) + 1.0, 0.6), 1.6)
                for f, a, p in waves
            ]
            sim.set_action("robot", np.array(action))
        sim.step()
    end = sim.object_pos_at_time(1000, "robot")
    assert fitness == 100.0 - (np.mean(end[0]) - np.mean(start[0]))


def cli():
    for candidate in (
        os.environ.get("SPIKEWALK_BIN"),
        repo("target", "debug", "spikewalk"),
        repo("target", "release", "spikewalk"),
    ):
        if candidate and os.path.isfile(candidate):
            return candidate
    return None


# CI (.ci/run) sets SPIKEWALK_REQUIRE_CLI: there a missing binary fails the test, never skips.
@pytest.mark.skipif(
    cli() is None and not os.environ.get("SPIKEWALK_REQUIRE_CLI"),
    reason="no spikewalk binary (cargo build) to compare with",
)
@pytest.mark.parametrize("preset", [None, "paper", "exp-framework"])
def test_snn_genomes_score_what_spikewalk_run_prints(tmp_path, preset):
    rng = np.random.default_rng(11)
    config = {"preset": "paper", "steps": 300}
    # 72 genes: the paper's networks for the Ubot's 8 actuators; exp-framework needs its own.
    genome = rng.normal(0.0, 1.0, size=72)
    path = write_genome(tmp_path / "snn.json", config, genome)
    args = [cli(), "run", "--genome", str(path), "--steps", "300"]
    if preset is not None:
        args += ["--preset", preset]
    done = subprocess.run(args, capture_output=True, text=True, cwd=repo())
    if done.returncode != 0:
        with pytest.raises(ValueError):
            evaluate_genome(path, preset=preset, steps=300)
        return
    printed = float(re.search(r"^fitness (\S+)$", done.stdout, re.M).group(1))
    assert evaluate_genome(path, preset=preset, steps=300) == printed


def test_bad_genomes_raise_with_the_librarys_message(tmp_path):
    short = write_genome(tmp_path / "short.json", {"preset": "paper"}, [0.0] * 5)
    with pytest.raises(ValueError, match="72"):
        evaluate_genome(short)
    with pytest.raises(ValueError, match="unknown|preset"):
        evaluate_genome(short, preset="no-such-preset")
    with pytest.raises(ValueError, match="missing.json"):
        evaluate_genome(tmp_path / "missing.json")
    broken = tmp_path / "broken.json"
    broken.write_text("{")
    with pytest.raises(ValueError, match="broken.json"):
        evaluate_genome(broken)
    with pytest.raises(ValueError, match="generation selects a row of a CSV"):
        evaluate_genome(short, generation=3)

"""``EvoViewer``: EvoGym's viewer calls write a Rerun recording that the Rerun CLI of the
tested version verifies, with one mesh per object on the ``step`` timeline; the camera
follows tracked objects; what cannot be done is refused with a message."""

import os
import shutil
import subprocess

import numpy as np
import pytest

from spikewalk import EvoSim, EvoViewer, EvoWorld, WorldObject
from spikewalk.viewer import MATERIAL_COLORS, _tint

from conftest import repo


def ubot_world():
    world = EvoWorld.from_json(repo("robots", "platform.json"))
    robot = WorldObject.from_json(repo("robots", "ubot.json"))
    world.add_from_array("robot", robot.get_structure(), 3, 1, connections=robot.get_connections())
    return world


def rerun_cli():
    """The Rerun CLI, with the SDK importable in this interpreter (EvoViewer needs both; a
    `rerun` on PATH from another interpreter is not enough)."""
    cli = shutil.which("rerun")
    try:
        import rerun  # noqa: F401
    except ImportError:
        cli = None
    if cli is None:
        # CI (.ci/run) requires the check: there a missing SDK or CLI is a failure, not a skip.
        if os.environ.get("SPIKEWALK_REQUIRE_RERUN"):
            pytest.fail("SPIKEWALK_REQUIRE_RERUN is set but the Rerun SDK or CLI is missing")
        pytest.skip("the Rerun SDK and CLI (pip install rerun-sdk==0.36.3) are not installed")
    return cli


def test_a_viewed_episode_is_a_verified_recording_with_every_object_on_the_step_timeline(tmp_path):
    cli = rerun_cli()
    sim = EvoSim(ubot_world())
    path = tmp_path / "episode.rrd"
    viewer = EvoViewer(sim, recording=str(path))
    viewer.track_objects("robot")
    for t in range(30):
        sim.set_action("robot", np.full(8, 1.6 if (t // 12) % 2 == 0 else 0.6))
        sim.step()
        viewer.render("screen")
    viewer.close()
    verified = subprocess.run([cli, "rrd", "verify", str(path)], capture_output=True, text=True)
    assert verified.returncode == 0, verified.stderr
    printed = subprocess.run([cli, "rrd", "print", str(path)], capture_output=True, text=True)
    assert printed.returncode == 0, printed.stderr
    for entity in ("/world/objects/robot", "/world/camera", "/legend"):
        assert entity in printed.stdout, f"{entity} missing from the recording"
    for name in sim.get_object_names():
        assert f"/world/objects/{name}" in printed.stdout


def test_actuators_are_tinted_lighter_when_expanded_and_darker_when_contracted():
    base = MATERIAL_COLORS[3]
    rest, expanded, contracted = _tint(base, np.array([0.0, 1.0, -1.0]))
    assert tuple(rest) == base
    assert all(e > b for e, b in zip(expanded, base))
    assert all(c < b for c, b in zip(contracted, base))


def test_the_viewer_refuses_what_it_cannot_do_with_a_message(tmp_path):
    rerun_cli()
    sim = EvoSim(ubot_world())
    viewer = EvoViewer(sim, recording=str(tmp_path / "refusals.rrd"))
    with pytest.raises(NotImplementedError, match="Rerun recording"):
        viewer.render("img")
    with pytest.raises(ValueError, match="mode must be"):
        viewer.render("rgb_array")
    with pytest.raises(ValueError, match="not a valid object name"):
        viewer.track_objects("nobody")
    with pytest.raises(ValueError, match="view_size must be positive"):
        viewer.set_view_size((0, 10))
    viewer.close()
    with pytest.raises(RuntimeError, match="closed"):
        viewer.render()
    with pytest.raises(TypeError, match="EvoSim"):
        EvoViewer("not a sim", recording=str(tmp_path / "x.rrd"))

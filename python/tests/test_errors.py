"""Bad worlds and robots raise Python exceptions with clear messages, never a crash."""

import json

import numpy as np
import pytest

from spikewalk import EvoSim, EvoWorld, WorldObject, data_path


def floor_world():
    return EvoWorld.from_json(data_path("platform.json"))


def test_bad_structures():
    world = floor_world()
    with pytest.raises(ValueError, match="voxel types are 0 empty"):
        world.add_from_array("robot", np.array([[3, 7]]), 3, 1)
        EvoSim(world)
    world = floor_world()
    with pytest.raises(ValueError, match="NaN"):
        world.add_from_array("robot", np.array([[3.0, np.nan]]), 3, 1)
    world = floor_world()
    with pytest.raises(ValueError, match="must be an integer"):
        world.add_from_array("robot", np.array([[3.0, 1.5]]), 3, 1)
        EvoSim(world)
    with pytest.raises(ValueError, match="2-D"):
        floor_world().add_from_array("robot", np.array([3, 3]), 3, 1)


def test_placement_errors():
    world = floor_world()
    with pytest.raises(ValueError, match="strictly non-negative"):
        world.add_from_array("robot", np.array([[3]]), -1, 1)
    with pytest.raises(ValueError, match="overlaps with an existing object"):
        world.add_from_array("robot", np.array([[3]]), 5, 0)
    world.add_from_array("robot", np.array([[3]]), 5, 1)
    with pytest.raises(ValueError, match="duplicate name"):
        world.add_from_array("robot", np.array([[3]]), 8, 1)


def test_connection_errors():
    world = floor_world()
    with pytest.raises(ValueError, match="invalid elements"):
        world.add_from_array("robot", np.array([[3, 0]]), 3, 1, connections=np.array([[0], [1]]))
    world = floor_world()
    world.add_from_array("robot", np.array([[3, 1, 1]]), 3, 1, connections=np.array([[0], [2]]))
    with pytest.raises(ValueError, match="not side by side"):
        EvoSim(world)
    world = floor_world()
    # Two voxels without a connection: EvoGym would build two loose pieces.
    world.add_from_array("robot", np.array([[3, 1]]), 3, 1, connections=np.zeros((2, 0)))
    with pytest.raises(ValueError, match="is not connected"):
        EvoSim(world)


def test_two_robots_are_refused():
    world = floor_world()
    world.add_from_array("a", np.array([[3]]), 3, 1)
    world.add_from_array("b", np.array([[4]]), 6, 1)
    with pytest.raises(ValueError, match="at most one robot"):
        EvoSim(world)


def test_a_robot_with_another_name():
    world = floor_world()
    world.add_from_array("walker", np.array([[3, 3]]), 3, 1)
    sim = EvoSim(world)
    assert sim.get_object_names() == ["walker", "new_object_1"]
    assert sim.get_dim_action_space("walker") == 2
    with pytest.raises(ValueError, match="robot is not a valid robot name"):
        sim.set_action("robot", np.ones(2))
    sim.set_action("walker", np.ones(2))
    assert sim.step() is False


def test_bad_json_files(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"grid_width": 2, "grid_height": 1, "objects": {
        "o": {"indices": [0, 1], "types": [1], "neighbors": {"0": [1], "1": [0]}}}}))
    with pytest.raises(ValueError, match="corrupted object o"):
        EvoWorld.from_json(str(bad))
    bad.write_text(json.dumps({"grid_width": 2, "grid_height": 1, "objects": {
        "o": {"indices": [0, 1], "types": [1, 1], "neighbors": {"0": [5], "1": [0]}}}}))
    with pytest.raises(ValueError, match="invalid neighbors"):
        EvoWorld.from_json(str(bad))
    with pytest.raises(ValueError, match="contains 0 objects"):
        bad.write_text(json.dumps({"grid_width": 2, "grid_height": 1, "objects": {}}))
        WorldObject.from_json(str(bad))
    with pytest.raises(FileNotFoundError):
        EvoWorld.from_json(str(tmp_path / "missing.json"))


def test_not_a_world():
    with pytest.raises(TypeError, match="expected an EvoWorld"):
        EvoSim("world.json")


def test_a_world_without_a_robot_steps():
    sim = EvoSim(floor_world())
    assert sim.step() is False
    with pytest.raises(ValueError, match="not a valid robot name"):
        sim.set_action("robot", np.ones(1))

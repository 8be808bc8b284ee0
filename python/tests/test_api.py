"""EvoGym's simulator API: names, shapes, dtypes, history, revert, and the values EvoGym
2.0.0 gave for the same calls (tests/reference/evogym_api_probes.json)."""

import math

import numpy as np
import pytest

from spikewalk import EvoSim, EvoWorld, WorldObject, data_path

from conftest import assert_bits_equal, read_json, repo

PROBES = read_json("evogym_api_probes.json")


def square_action(t, n=8):
    return np.full(n, 1.6 if (t // 12) % 2 == 0 else 0.6)


def probe_world():
    """The probes' scene: robots/platform.json with robots/ubot.json at (3, 1)."""
    world = EvoWorld.from_json(repo("robots", "platform.json"))
    robot = WorldObject.from_json(repo("robots", "ubot.json"))
    world.add_from_array("robot", robot.get_structure(), 3, 1, connections=robot.get_connections())
    return world


@pytest.fixture(scope="module")
def stepped():
    """The probes' run: 200 square-schedule steps, with every live read kept."""
    sim = EvoSim(probe_world())
    live = {0: (sim.object_pos_at_time(0, "robot"), sim.object_vel_at_time(0, "robot"))}
    returns = []
    for t in range(200):
        sim.set_action("robot", square_action(t))
        returns.append(sim.step())
        now = sim.get_time()
        live[now] = (sim.object_pos_at_time(now, "robot"), sim.object_vel_at_time(now, "robot"))
    return sim, live, returns


def test_shapes_and_types():
    world = probe_world()
    shapes = PROBES["shapes"]
    assert sorted(world.objects) == shapes["world_objects"]
    assert [world.grid_size.x, world.grid_size.y] == shapes["evoworld_grid_size"]
    sim = EvoSim(world)
    assert list(sim.pos_at_time(0).shape) == shapes["pos_at_time(0)"]
    assert list(sim.vel_at_time(0).shape) == shapes["vel_at_time(0)"]
    assert list(sim.object_pos_at_time(0, "robot").shape) == shapes["object_pos_at_time(0, robot)"]
    assert list(sim.object_pos_at_time(0, "new_object_1").shape) == shapes[
        "object_pos_at_time(0, new_object_1)"
    ]
    assert_bits_equal(sim.pos_at_time(0)[:, :32], sim.object_pos_at_time(0, "robot"), "robot first")
    assert sim.get_time() == 0 and type(sim.get_time()) is int
    indices = sim.get_actuator_indices("robot")
    assert indices.tolist() == shapes["get_actuator_indices(robot)"]
    assert indices.dtype == np.int32
    assert sim.get_dim_action_space("robot") == 8
    assert not sim.object_vel_at_time(0, "robot").any()
    # EvoGym's readers return Fortran-ordered arrays; numpy's means sum in that order.
    assert sim.object_pos_at_time(0, "robot").flags.f_contiguous
    assert sim.pos_at_time(0).dtype == np.float64


def test_step_returns_a_bool_and_the_time_advances(stepped):
    sim, _, returns = stepped
    assert all(r is False for r in returns)
    assert sim.get_time() == 200


def test_past_reads_equal_live_reads_and_evogym(stepped):
    sim, live, _ = stepped
    for t in PROBES["past_reads_at_time_200"]["times"]:
        assert_bits_equal(sim.object_pos_at_time(t, "robot"), live[t][0], f"pos at {t}")
        assert_bits_equal(sim.object_vel_at_time(t, "robot"), live[t][1], f"vel at {t}")
        assert_bits_equal(sim.vel_at_time(t)[:, :32], live[t][1], f"vel_at_time at {t}")
    for t, rows in PROBES["past_reads_at_time_200"]["object_vel_at_time_robot_voxel_units"].items():
        expected = np.array([[float(v) for v in row] for row in rows])
        assert_bits_equal(sim.object_vel_at_time(int(t), "robot"), expected, f"EvoGym's vel at {t}")


def test_orientation_matches_evogym(stepped):
    sim, _, _ = stepped
    reads = PROBES["past_reads_at_time_200"]
    for t, value in reads["object_orientation_at_time_robot"].items():
        ours = sim.object_orientation_at_time(int(t), "robot")
        assert 0.0 <= ours < 2 * math.pi
        assert_bits_equal(ours, float(value), f"orientation at {t}")
    platform = sim.object_orientation_at_time(200, "new_object_1")
    assert_bits_equal(platform, float(reads["platform_orientation_at_200"]), "platform at 200")


def test_bad_times_raise_evogym_errors(stepped):
    sim, _, _ = stepped
    with pytest.raises(ValueError, match=r"time 201 is outside valid range \[0, 200\]"):
        sim.object_pos_at_time(201, "robot")
    with pytest.raises(ValueError, match=r"time -1 is outside valid range \[0, 200\]"):
        sim.object_pos_at_time(-1, "robot")
    with pytest.raises(TypeError, match="time 5 is not of type int"):
        sim.object_pos_at_time(np.int64(5), "robot")
    with pytest.raises(TypeError):
        sim.pos_at_time(2.0)


def test_bad_names_and_actions_raise_evogym_errors():
    sim = EvoSim(probe_world())
    errors = PROBES["errors"]
    with pytest.raises(ValueError) as e:
        sim.get_actuator_indices("new_object_1")
    assert f"ValueError: {e.value}" == errors["get_actuator_indices(platform)"]
    with pytest.raises(ValueError) as e:
        sim.set_action("robot", np.ones(7))
    assert f"ValueError: {e.value}" == errors["set_action(robot, 7 values)"]
    with pytest.raises(ValueError) as e:
        sim.object_pos_at_time(0, "nobody")
    assert f"ValueError: {e.value}" == errors["object_pos_at_time(0, nobody)"]
    with pytest.raises(ValueError, match="must be finite"):
        sim.set_action("robot", np.array([1.0] * 7 + [np.nan]))
    with pytest.raises(ValueError, match="must be finite"):
        sim.set_action("robot", np.array([1.0] * 7 + [np.inf]))
    with pytest.raises(ValueError, match="array of numbers"):
        sim.set_action("robot", ["a"] * 8)
    # Nothing was changed by the refused calls.
    assert sim.get_time() == 0


def test_revert_restores_and_forgets(capsys):
    sim = EvoSim(probe_world())
    first = {}
    for t in range(200):
        sim.set_action("robot", square_action(t))
        sim.step()
        first[sim.get_time()] = sim.object_pos_at_time(sim.get_time(), "robot")
    vel_100 = sim.object_vel_at_time(100, "robot")
    sim.revert(100)
    assert sim.get_time() == 100
    assert_bits_equal(sim.object_pos_at_time(100, "robot"), first[100], "pos at 100")
    assert_bits_equal(sim.object_vel_at_time(100, "robot"), vel_100, "vel at 100")
    with pytest.raises(ValueError) as e:
        sim.object_pos_at_time(150, "robot")
    assert f"ValueError: {e.value}" == PROBES["revert"]["object_pos_at_time(150)_after_revert error"]
    for t in range(100, 200):
        sim.set_action("robot", square_action(t))
        sim.step()
        assert_bits_equal(sim.object_pos_at_time(t + 1, "robot"), first[t + 1], f"replay {t + 1}")
    sim.reset()
    assert sim.get_time() == 0
    with pytest.raises(TypeError):
        sim.revert(2.5)
    sim.revert(50)  # no snapshot of 50 any more: EvoGym prints and changes nothing
    assert sim.get_time() == 0
    assert "Could not revert simulation" in capsys.readouterr().out
    for t in range(200):
        sim.set_action("robot", square_action(t))
        sim.step()
    assert_bits_equal(sim.object_pos_at_time(200, "robot"), first[200], "after reset")


def test_full_connectivity_and_connectedness():
    from spikewalk.utils import get_full_connectivity, has_actuator, is_connected

    ubot = WorldObject.from_json(data_path("ubot.json")).get_structure()
    expected = PROBES["get_full_connectivity(ubot structure)"]
    pairs = get_full_connectivity(ubot)
    assert pairs.dtype == np.int64 and list(pairs.shape) == expected["shape"]
    assert pairs.tolist() == expected["value"]
    empty = get_full_connectivity(np.zeros((1, 1)))
    assert list(empty.shape) == expected["of a 1x1 empty structure"] and empty.dtype == np.float64
    cases = PROBES["is_connected"]
    assert is_connected(ubot) is cases["ubot"]
    assert is_connected(np.array([[1, 0, 1]])) is cases["[[1,0,1]]"]
    assert is_connected(np.array([[1, 0], [0, 1]])) is cases["[[1,0],[0,1]] (diagonal only)"]
    assert is_connected(np.zeros((2, 2))) is cases["[[0,0],[0,0]]"]
    assert is_connected(np.array([[3]])) is cases["[[3]]"]
    assert has_actuator(ubot) and not has_actuator(np.ones((2, 2)))


def test_sample_robot_draws_evogyms_robots():
    import random

    from spikewalk.utils import sample_robot

    for seed, expected in PROBES["sample_robot((5, 5)) after random.seed(s)"]["seeds"].items():
        random.seed(int(seed))
        structure, connections = sample_robot((5, 5))
        assert structure.dtype == np.float64
        assert structure.tolist() == expected["structure"], f"seed {seed}"
        assert list(connections.shape) == expected["connections_shape"]


def test_world_object_round_trip(ubot_structure):
    structure, connections = ubot_structure
    assert structure.tolist() == [
        [1, 3, 3, 3, 1], [2, 0, 2, 0, 2], [1, 3, 3, 3, 1], [1, 0, 0, 0, 1], [4, 0, 0, 0, 4]
    ]
    assert connections.shape == (2, 36)
    from spikewalk.utils import get_full_connectivity

    full = {tuple(p) for p in get_full_connectivity(structure).T}
    assert {tuple(sorted(p)) for p in connections.T} == full
    # An object made from the array gives the same pairs back.
    again = WorldObject.from_array("copy", structure)
    assert {tuple(sorted(p)) for p in again.get_connections().T} == full


def test_shipped_files_are_the_engines():
    # The package's copies of robots/*.json are the repository's files.
    for name in ("ubot.json", "platform.json"):
        with open(data_path(name)) as a, open(repo("robots", name)) as b:
            assert a.read() == b.read(), name


def test_step_many_equals_single_steps():
    actions = np.array([square_action(t) for t in range(80)])
    one = EvoSim(probe_world())
    for a in actions:
        one.set_action("robot", a)
        one.step()
    many = EvoSim(probe_world())
    flags = many.step_many("robot", actions[:50])
    assert flags.shape == (50,) and not flags.any()
    many.step_many("robot", actions[50:])
    assert many.get_time() == 80
    for t in (1, 50, 80):
        assert_bits_equal(many.object_pos_at_time(t, "robot"), one.object_pos_at_time(t, "robot"), t)
        assert_bits_equal(many.object_vel_at_time(t, "robot"), one.object_vel_at_time(t, "robot"), t)
    with pytest.raises(ValueError, match=r"shape \(T, 8\)"):
        many.step_many("robot", np.ones((3, 7)))
    bad = np.ones((3, 8))
    bad[1, 1] = np.nan
    with pytest.raises(ValueError, match="row 1"):
        many.step_many("robot", bad)
    assert many.get_time() == 80

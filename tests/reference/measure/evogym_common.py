"""Helpers shared by the measurement scripts in this directory (not a script itself).

The scripts drive EvoGym 2.0.0 (simulator 2.2.5) through its public Python API only. Set up
the interpreter once (EvoGym's wheel needs Python < 3.11):

    $(pyenv root)/versions/3.10.13/bin/python -m venv /work/evogym-venv
    /work/evogym-venv/bin/pip install numpy evogym==2.0.0

and run a script from anywhere, e.g. `/work/evogym-venv/bin/python tests/reference/measure/bare_ground.py`.
Paths are resolved relative to the repository, so the working directory does not matter.
"""

import csv
import os

import numpy as np
from evogym import EvoSim, EvoWorld, WorldObject

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.dirname(HERE)
ROOT = os.path.dirname(os.path.dirname(REFERENCE))

STEPS = 1000
# Rows of a trajectory file: every step to 200, then every 10th to 1000.
RECORDED = list(range(0, 201)) + list(range(210, STEPS + 1, 10))


def repo_path(*parts):
    return os.path.join(ROOT, *parts)


def reference_path(name):
    return os.path.join(REFERENCE, name)


def load_robot(path):
    """The single object of an EvoGym design-tool file, as a structure (row 0 = top) and its
    connections (as listed in the file's `neighbors`)."""
    obj = WorldObject.from_json(path)
    return obj.get_structure(), obj.get_connections()


def make_sim(world_file, robot_file, at):
    """`EvoSim` of the world file with the robot file's object added as "robot" at `at`
    (the bottom-left cell of its bounding box), the way the paper's code builds its world."""
    world = EvoWorld.from_json(world_file)
    structure, connections = load_robot(robot_file)
    world.add_from_array("robot", structure, at[0], at[1], connections=connections)
    return EvoSim(world), world


def square_action(t, n):
    return np.full(n, 1.6 if (t // 12) % 2 == 0 else 0.6)


def constant_action(value):
    return lambda t, n: np.full(n, value)


def run_schedule(sim, schedule, steps=STEPS):
    """Runs `steps` steps; the action for step t -> t+1 is `schedule(t, n)`, set as is (the
    reference schedules stay inside EvoGym's [0.6, 1.6]). Returns the actions and the robot's
    positions (voxel units) after every step, t = 0 the initial state."""
    n = sim.get_dim_action_space("robot")
    actions, positions = [], [sim.object_pos_at_time(sim.get_time(), "robot")]
    for t in range(steps):
        action = np.asarray(schedule(t, n), dtype=np.float64)
        actions.append(action)
        sim.set_action("robot", action)
        unstable = sim.step()
        assert not unstable, f"EvoGym reports an unstable simulation at step {t}"
        positions.append(sim.object_pos_at_time(sim.get_time(), "robot"))
    return actions, positions


def actions_rows(actions):
    header = ["t"] + [f"a{i}" for i in range(len(actions[0]))]
    return header, [[t] + [repr(float(v)) for v in a] for t, a in enumerate(actions)]


def positions_rows(positions, recorded=RECORDED):
    n = positions[0].shape[1]
    header = ["t"] + [f"x{i}" for i in range(n)] + [f"y{i}" for i in range(n)]
    rows = []
    for t in recorded:
        p = positions[t]
        rows.append([t] + [repr(float(v)) for v in p[0]] + [repr(float(v)) for v in p[1]])
    return header, rows


def csv_text(header, rows):
    """CSV as Python's `csv.writer` writes it (CRLF line ends), the layout of the shipped
    trajectory files."""
    lines = [",".join(header)] + [",".join(str(c) for c in row) for row in rows]
    return "\r\n".join(lines) + "\r\n"


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        f.write(csv_text(header, rows))

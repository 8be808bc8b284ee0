"""Robots dropped onto the bare ground: EvoGym 2.0.0 with a world file that lists no objects.

Run: /work/evogym-venv/bin/python tests/reference/measure/bare_ground.py
(set up the venv as `evogym_common.py` says). Deterministic: a rerun rewrites the same bytes.

Reads  robots/ubot.json, robots/small_bot.json, tests/reference/bare_ground_world.json
       (writes the last one first if it is missing: `{"grid_width": 100, "grid_height": 10,
       "objects": {}}`), tests/reference/ubot_{constant,square}_actions.csv (checked, not
       rewritten: the Ubot runs use those schedules).
Writes tests/reference/ubot_bare_constant_pos.csv, ubot_bare_square_pos.csv,
       small_bot_bare_constant_actions.csv, small_bot_bare_constant_pos.csv,
       bare_ground_runs.json.

Each scene: `EvoWorld.from_json(bare_ground_world.json)`, the robot added with
`add_from_array("robot", structure, x, y, connections)` (structure and connections from the
robot file), `EvoSim(world)`, then 1000 steps of `set_action` + `step`, positions read with
`object_pos_at_time` after every step.
"""

import json
import os

import numpy as np
from evogym import EvoSim, EvoWorld

from evogym_common import (STEPS, actions_rows, constant_action, csv_text, load_robot, make_sim,
                           positions_rows, reference_path, repo_path, run_schedule,
                           square_action, write_csv)

WORLD = reference_path("bare_ground_world.json")
if not os.path.exists(WORLD):
    with open(WORLD, "w") as f:
        f.write('{"grid_width": 100, "grid_height": 10, "objects": {}}\n')

SCENES = [
    # name, robot file, placement, schedule, actions file, schedule in words
    ("ubot_bare_constant", "robots/ubot.json", (3, 2), constant_action(1.0),
     "ubot_constant_actions.csv", "all actions 1.0"),
    ("ubot_bare_square", "robots/ubot.json", (3, 2), square_action,
     "ubot_square_actions.csv", "1.6 if (t // 12) % 2 == 0 else 0.6, every actuator"),
    ("small_bot_bare_constant", "robots/small_bot.json", (3, 2), constant_action(1.6),
     "small_bot_bare_constant_actions.csv", "all actions 1.6"),
]

summary = {
    "evogym": "2.0.0 (simulator 2.2.5)",
    "world_file": "bare_ground_world.json",
    "steps": STEPS,
    "substeps_per_step": 30,
    "scenes": {},
}
for name, robot, at, schedule, actions_file, words in SCENES:
    sim, world = make_sim(WORLD, repo_path(robot), at)
    assert list(world.objects) == ["robot"], "the bare world adds no objects"
    actions, positions = run_schedule(sim, schedule)
    actions_csv = csv_text(*actions_rows(actions))
    path = reference_path(actions_file)
    if os.path.exists(path) and name.startswith("ubot_"):
        with open(path, newline="") as f:
            assert f.read() == actions_csv, f"{actions_file} is not this schedule"
    else:
        with open(path, "w", newline="") as f:
            f.write(actions_csv)
    write_csv(reference_path(f"{name}_pos.csv"), *positions_rows(positions))
    ys = np.array([p[1] for p in positions])
    xs = np.array([p[0] for p in positions])
    summary["scenes"][name] = {
        "robot_file": robot,
        "at": list(at),
        "actions": words,
        "actions_file": actions_file,
        "positions_file": f"{name}_pos.csv",
        "points": int(positions[0].shape[1]),
        "actuator_indices": [int(i) for i in sim.get_actuator_indices("robot")],
        "evoworld_grid_size": [world.grid_size.x, world.grid_size.y],
        "sim_point_count": int(sim.pos_at_time(0).shape[1]),
        "initial_min_y": repr(float(ys[0].min())),
        "first_step_below_ground": int(np.argmax(ys.min(axis=1) < 0.0)),
        "lowest_y": repr(float(ys.min())),
        "final_min_y": repr(float(ys[-1].min())),
        "mean_x_displacement": repr(float(np.mean(xs[-1]) - np.mean(xs[0]))),
    }
# The grid EvoGym hands the simulator (grown to fit the objects) does not matter: the square run
# again, on a grid enlarged to 151 x 41 by adding and removing a far-away fixed voxel.
world = EvoWorld.from_json(WORLD)
world.add_from_array("far", np.array([[5]]), 150, 40)
world.remove_object("far")
structure, connections = load_robot(repo_path("robots/ubot.json"))
world.add_from_array("robot", structure, 3, 2, connections=connections)
_, enlarged = run_schedule(EvoSim(world), square_action)
square = make_sim(WORLD, repo_path("robots/ubot.json"), (3, 2))[0]
_, normal = run_schedule(square, square_action)
summary["ubot_bare_square_on_a_151_x_41_grid_is_bit_identical"] = all(
    bool((a == b).all()) for a, b in zip(enlarged, normal))

with open(reference_path("bare_ground_runs.json"), "w") as f:
    json.dump(summary, f, indent=1)
    f.write("\n")
print(json.dumps(summary, indent=1))

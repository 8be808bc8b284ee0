"""Small probes of EvoGym's Python API on the Ubot scene, for emulating it exactly.

Run: /work/evogym-venv/bin/python tests/reference/measure/evogym_api_probes.py
(set up the venv as `evogym_common.py` says). Deterministic.

Reads  robots/ubot.json, robots/platform.json
Writes tests/reference/evogym_api_probes.json

Scene: the platform with the Ubot at (3, 1) (the paper's world, as in ubot_square_*.csv),
driven by the square schedule. What is probed is listed under each key of the output:
array shapes, `step()`'s return value, velocities and orientations read back for past
times, `revert` (what it restores and what it does not), actuator indices, the errors of
bad calls, `get_full_connectivity`, `is_connected`, and `sample_robot` for a few seeds
(with a re-implementation from Python's `random` that reproduces it). Also, for Walker-v0:
whether a second episode after `reset()` repeats the first, and whether the platform file
gives the same run as Walker-v0's own world file.
"""

import json
import math
import os
import random

import gymnasium as gym
import numpy as np

import evogym
import evogym.envs  # registers the environments
from evogym import get_full_connectivity, is_connected, sample_robot
from evogym.simulator_cpp import Sim

from evogym_common import load_robot, make_sim, reference_path, repo_path, square_action


def r(v):
    return repr(float(v))


def rows(a):
    return [[r(v) for v in row] for row in np.asarray(a)]


def error_of(f):
    try:
        f()
    except Exception as e:  # noqa: BLE001 - the probe records whatever EvoGym raises
        return f"{type(e).__name__}: {e}"
    return None


out = {"evogym": "2.0.0 (simulator 2.2.5)", "scene": "robots/platform.json with robots/ubot.json "
       "added as \"robot\" at (3, 1); square schedule (1.6 for 12 steps, 0.6 for 12, ...)"}

sim, world = make_sim(repo_path("robots/platform.json"), repo_path("robots/ubot.json"), (3, 1))
names = list(world.objects)
platform = [n for n in names if n != "robot"][0]
n_act = sim.get_dim_action_space("robot")
out["shapes"] = {
    "world_objects": names,
    "evoworld_grid_size": [world.grid_size.x, world.grid_size.y],
    "pos_at_time(0)": list(sim.pos_at_time(0).shape),
    "vel_at_time(0)": list(sim.vel_at_time(0).shape),
    "object_pos_at_time(0, robot)": list(sim.object_pos_at_time(0, "robot").shape),
    f"object_pos_at_time(0, {platform})": list(sim.object_pos_at_time(0, platform).shape),
    "robot_points_are_the_first_columns_of_pos_at_time":
        bool((sim.pos_at_time(0)[:, :32] == sim.object_pos_at_time(0, "robot")).all()),
    "get_time() at start": sim.get_time(),
    "get_time type": type(sim.get_time()).__name__,
    "get_actuator_indices(robot)": [int(i) for i in sim.get_actuator_indices("robot")],
    "get_actuator_indices dtype": str(sim.get_actuator_indices("robot").dtype),
    "get_dim_action_space(robot)": n_act,
    "object_vel_at_time(0, robot) all zero": bool((sim.object_vel_at_time(0, "robot") == 0).all()),
}

live_pos, live_vel, live_ort = {0: sim.object_pos_at_time(0, "robot")}, {0: sim.object_vel_at_time(0, "robot")}, {}
live_ort[0] = sim.object_orientation_at_time(0, "robot")
step_returns = []
for t in range(200):
    sim.set_action("robot", square_action(t, n_act))
    step_returns.append(sim.step())
    live_pos[t + 1] = sim.object_pos_at_time(sim.get_time(), "robot")
    live_vel[t + 1] = sim.object_vel_at_time(sim.get_time(), "robot")
    live_ort[t + 1] = sim.object_orientation_at_time(sim.get_time(), "robot")
out["step"] = {
    "return_type": type(step_returns[0]).__name__,
    "returns_in_200_steps": sorted(set(bool(v) for v in step_returns)),
    "get_time_after_200_steps": sim.get_time(),
}


def orientation_model(pos_new, pos_old):
    """object_orientation_at_time as simulator 2.2.5's Environment.cpp describes it, restated
    with sequential sums: both point sets centred on their means, each point's unit vectors
    compared (dot clamped: 0.99999 if a magnitude product < 1e-7 or a dot > 1, -0.99999 if
    < -1), acos weighted by the point's distance from the first snapshot's centre; if the
    summed cross products are > 0, the angle is 2 * 3.1415926 - angle. Internal units."""
    n = pos_new.shape[1]

    def seq(values):
        total = values[0]
        for v in values[1:]:
            total = total + v
        return total

    cn = [seq(list(pos_new[k])) / n for k in range(2)]
    co = [seq(list(pos_old[k])) / n for k in range(2)]
    angles, mags, crosses = [], [], []
    for i in range(n):
        nx, ny = pos_new[0, i] - cn[0], pos_new[1, i] - cn[1]
        ox, oy = pos_old[0, i] - co[0], pos_old[1, i] - co[1]
        mn, mo = math.sqrt(nx * nx + ny * ny), math.sqrt(ox * ox + oy * oy)
        nx, ny, ox, oy = nx / mn, ny / mn, ox / mo, oy / mo
        dot = nx * ox + ny * oy
        if mn * mo < 1e-7 or dot > 1.0:
            dot = 0.99999
        if dot < -1.0:
            dot = -0.99999
        angles.append(math.acos(dot) * mo)
        mags.append(mo)
        crosses.append(nx * oy - ny * ox)
    angle = seq(angles) / seq(mags)
    return 2 * 3.1415926 - angle if seq(crosses) > 0 else angle


def raw_pos(t):
    """Positions in internal units straight from the C++ simulator (EvoSim divides by 0.1)."""
    return np.array(Sim.object_pos_at_time(sim, t, "robot"))


probe_times = [0, 1, 2, 50, 100, 150, 200]
out["past_reads_at_time_200"] = {
    "times": probe_times,
    "object_pos_at_time_equals_live_read": all(
        bool((sim.object_pos_at_time(t, "robot") == live_pos[t]).all()) for t in probe_times),
    "object_vel_at_time_equals_live_read": all(
        bool((sim.object_vel_at_time(t, "robot") == live_vel[t]).all()) for t in probe_times),
    "object_orientation_at_time_equals_live_read": all(
        sim.object_orientation_at_time(t, "robot") == live_ort[t] for t in probe_times),
    "vel_at_time_first_32_equal_object_vel": all(
        bool((sim.vel_at_time(t)[:, :32] == sim.object_vel_at_time(t, "robot")).all()) for t in probe_times),
    "object_vel_at_time_robot_voxel_units": {
        str(t): rows(sim.object_vel_at_time(t, "robot")) for t in [1, 100, 200]},
    "mean_finite_difference_velocity_at_200 ((pos(200) - pos(199)) / 0.003, voxel units, x and y)": [
        r(v) for v in ((live_pos[200] - live_pos[199]) / 0.003).mean(axis=1)],
    "mean_object_vel_at_200 (x and y)": [r(v) for v in live_vel[200].mean(axis=1)],
    "object_orientation_at_time_robot": {str(t): r(live_ort[t]) for t in probe_times},
    "orientation_model (see the script) minus EvoGym": {
        str(t): r(orientation_model(raw_pos(t), raw_pos(0)) - live_ort[t]) for t in probe_times},
    "raw C++ positions / 0.1 are what EvoSim returns": all(
        bool((raw_pos(t) / 0.1 == live_pos[t]).all()) for t in probe_times),
    "platform_orientation_at_200": r(sim.object_orientation_at_time(200, platform)),
    "object_pos_at_time(201) error": error_of(lambda: sim.object_pos_at_time(201, "robot")),
    "object_pos_at_time(numpy int) error": error_of(lambda: sim.object_pos_at_time(np.int64(5), "robot")),
    "object_pos_at_time(-1) error": error_of(lambda: sim.object_pos_at_time(-1, "robot")),
}

# revert: positions and velocities come back, the springs' rest lengths do not.
sim.revert(100)
after = {"get_time_after_revert(100)": sim.get_time(),
         "pos_at_100_unchanged": bool((sim.object_pos_at_time(100, "robot") == live_pos[100]).all()),
         "vel_at_100_unchanged": bool((sim.object_vel_at_time(100, "robot") == live_vel[100]).all()),
         "object_pos_at_time(150)_after_revert error": error_of(lambda: sim.object_pos_at_time(150, "robot"))}
redo = {}
for t in range(100, 200):
    sim.set_action("robot", square_action(t, n_act))
    sim.step()
    redo[t + 1] = sim.object_pos_at_time(sim.get_time(), "robot")
first_diff = next((t for t in range(101, 201) if not (redo[t] == live_pos[t]).all()), None)
after["replaying_steps_100_to_200_repeats_the_first_run"] = first_diff is None
after["first_differing_step_of_the_replay"] = first_diff
after["max_abs_difference_at_200_voxels"] = r(np.abs(redo[200] - live_pos[200]).max())
sim.revert(0)
after["get_time_after_revert(0)"] = sim.get_time()
sim.revert(50)  # not in the history any more: EvoGym prints an error and changes nothing
after["get_time_after_revert(50)_with_no_snapshot_at_50"] = sim.get_time()
again = []
for t in range(200):
    sim.set_action("robot", square_action(t, n_act))
    sim.step()
    again.append(sim.object_pos_at_time(sim.get_time(), "robot"))
first_diff0 = next((t + 1 for t in range(200) if not (again[t] == live_pos[t + 1]).all()), None)
after["revert(0)_then_the_same_200_steps_repeats_the_first_run"] = first_diff0 is None
after["first_differing_step_after_revert(0)"] = first_diff0
out["revert"] = after

out["errors"] = {
    "get_actuator_indices(platform)": error_of(lambda: sim.get_actuator_indices(platform)),
    "set_action(robot, 7 values)": error_of(lambda: sim.set_action("robot", np.ones(7))),
    "object_pos_at_time(0, nobody)": error_of(lambda: sim.object_pos_at_time(0, "nobody")),
}

structure, file_connections = load_robot(repo_path("robots/ubot.json"))
full = get_full_connectivity(structure)
out["get_full_connectivity(ubot structure)"] = {
    "shape": list(full.shape), "dtype": str(full.dtype), "value": full.astype(int).tolist(),
    "of a 1x1 empty structure": list(get_full_connectivity(np.zeros((1, 1))).shape),
}
out["is_connected"] = {
    "ubot": is_connected(structure),
    "[[1,0,1]]": is_connected(np.array([[1, 0, 1]])),
    "[[1,0],[0,1]] (diagonal only)": is_connected(np.array([[1, 0], [0, 1]])),
    "[[0,0],[0,0]]": is_connected(np.zeros((2, 2))),
    "[[3]]": is_connected(np.array([[3]])),
}


def sample_model(shape):
    """sample_robot's algorithm from Python's `random`: per attempt, cells row by row, each
    one `random.random()` compared with the cumulative sums of [0.6, .2, .2, .2, .2] / 1.4;
    repeat until 4-connected with an actuator."""
    pd = np.ones(5) / 5
    pd[0] = 0.6
    pd = pd / pd.sum()
    attempts = 0
    while True:
        attempts += 1
        robot = np.zeros(shape)
        for i in range(shape[0]):
            for j in range(shape[1]):
                u, acc = random.random(), 0.0
                for k in range(5):
                    acc += pd[k]
                    if u <= acc:
                        robot[i][j] = k
                        break
        if is_connected(robot) and ((robot == 3) | (robot == 4)).any():
            return robot, attempts


pd = np.ones(5) / 5
pd[0] = 0.6
pd = pd / pd.sum()
acc, cumulative = 0.0, []
for p in pd:
    acc += p
    cumulative.append(r(acc))
samples = {}
for seed in [0, 1, 2, 3, 7]:
    random.seed(seed)
    body, connections = sample_robot((5, 5))
    random.seed(seed)
    model, attempts = sample_model((5, 5))
    np.random.seed(seed + 1000)
    random.seed(seed)
    body_other_numpy_seed, _ = sample_robot((5, 5))
    samples[str(seed)] = {
        "structure": body.astype(int).tolist(),
        "dtype": str(body.dtype),
        "connections_shape": list(connections.shape),
        "attempts": attempts,
        "random_calls": attempts * 25,
        "model_reproduces_it": bool((model == body).all()),
        "numpy_seed_has_no_effect": bool((body_other_numpy_seed == body).all()),
    }
out["sample_robot((5, 5)) after random.seed(s)"] = {
    "draw_cumulative_thresholds": cumulative, "seeds": samples}

# Walker-v0: a second episode after reset(), and the world file.
structure, connections = load_robot(repo_path("robots/ubot.json"))
env = gym.make("Walker-v0", body=structure, connections=connections)
rng = np.random.default_rng(99)
acts = [rng.uniform(0.6, 1.6, n_act) for _ in range(100)]
episodes = []
for _ in range(2):
    obs, _ = env.reset(seed=1)
    trace = [obs]
    for a in acts:
        trace.append(env.step(a)[0])
    episodes.append(trace)
diff = next((t for t in range(101) if not (episodes[0][t] == episodes[1][t]).all()), None)
inner = env.unwrapped
out["walker_v0"] = {
    "second_episode_after_reset_repeats_the_first": diff is None,
    "first_differing_observation_of_the_second_episode (0 = reset)": diff,
    "reset_observations_equal": bool((episodes[0][0] == episodes[1][0]).all()),
    "world_objects": list(inner.world.objects),
    "world_grid_size": [inner.world.grid_size.x, inner.world.grid_size.y],
    "robot_pos": [inner.world.objects["robot"].pos.x, inner.world.objects["robot"].pos.y],
    "sim_point_count": int(inner.pos_at_time(0).shape[1]),
}
env.close()

# Walker-v0's world file against robots/platform.json: same 100 fixed voxels, different
# object name and neighbour-list order. Same run?
walker_json = os.path.join(evogym.envs.BenchmarkBase.DATA_PATH, "Walker-v0.json")
runs = []
for world_file in [walker_json, repo_path("robots/platform.json")]:
    s, _ = make_sim(world_file, repo_path("robots/ubot.json"), (1, 1))
    trace = []
    for t in range(300):
        s.set_action("robot", square_action(t, n_act))
        s.step()
        trace.append(s.pos_at_time(s.get_time()))
    runs.append(trace)
out["walker_v0"]["platform_json_gives_the_same_run_as_walker_v0_json (300 square steps, robot at (1, 1))"] = all(
    bool((a == b).all()) for a, b in zip(*runs))

with open(reference_path("evogym_api_probes.json"), "w") as f:
    json.dump(out, f, indent=1)
    f.write("\n")
print(json.dumps({k: v for k, v in out.items() if k not in ("get_full_connectivity(ubot structure)",)}, indent=1)[:6000])

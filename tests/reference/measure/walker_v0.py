"""EvoGym's `Walker-v0` gymnasium environment over one episode of random actions, for two bodies.

Run: /work/evogym-venv/bin/python tests/reference/measure/walker_v0.py
(set up the venv as `evogym_common.py` says; gymnasium comes with evogym). Deterministic.

Reads  robots/ubot.json
Writes tests/reference/walker_v0_ubot.csv, walker_v0_sampled.csv (one row per step) and
       walker_v0_bodies.json (the bodies, connections, seeds, spaces and episode summaries).

Bodies: "ubot", the Ubot's structure from robots/ubot.json in EvoGym's array layout (row 0 =
top, as `WorldObject.get_structure()` gives it) with the connections listed in its file
(`get_connections()`); "sampled", `evogym.sample_robot((5, 5))` after `random.seed(SAMPLE_SEED)`
(sample_robot draws with Python's `random` module, not numpy; numpy is seeded too, to no
effect) with the connections it returns. For each: `gym.make('Walker-v0', body=...,
connections=...)`, `reset(seed=RESET_SEED)`, then up to 500 steps (the episode ends by
truncation at 500) of actions `rng.uniform(low, high)` of the action space's bounds from
`numpy.random.default_rng(ACTION_SEED)`, one draw of the whole action vector per step.

CSV layout: `t, a0..a{n-1}, reward, terminated, truncated, o0..o{m-1}`. Row 0 is the reset:
its observation, the other cells empty. Row t >= 1 is step t: the action passed to `step`
and what it returned (flags as 0/1). Floats are `repr`, round-trip exact.
"""

import json
import random

import gymnasium as gym
import numpy as np

import evogym
import evogym.envs  # registers the environments
from evogym import sample_robot

from evogym.simulator_cpp import Sim
from evogym_common import load_robot, reference_path, repo_path

SAMPLE_SEED = 7
RESET_SEED = 42
ACTION_SEEDS = {"ubot": 2024, "sampled": 2025}
MAX_STEPS = 500


def bodies():
    structure, connections = load_robot(repo_path("robots/ubot.json"))
    yield "ubot", structure, connections, {
        "source": "robots/ubot.json: WorldObject.from_json(...).get_structure() and "
                  ".get_connections()"}
    random.seed(SAMPLE_SEED)
    np.random.seed(SAMPLE_SEED)
    structure, connections = sample_robot((5, 5))
    yield "sampled", structure, connections, {
        "source": f"random.seed({SAMPLE_SEED}); numpy.random.seed({SAMPLE_SEED}); "
                  "evogym.sample_robot((5, 5))"}


def pairs(connections):
    """The undirected voxel pairs of a `(2, k)` connections array."""
    return sorted({tuple(sorted(p)) for p in np.asarray(connections).T.astype(int).tolist()})


def seq_mean(values):
    """numpy's mean over axis 1 of EvoGym's (2, n) arrays, which are Fortran-ordered: a
    sequential left-to-right sum, divided by n."""
    total = values[0]
    for v in values[1:]:
        total = total + v
    return total / len(values)


def model(sim, t, t_before):
    """The observation and reward of Walker-v0 at time t, rebuilt from the C++ simulator's
    raw arrays (internal units) with the arithmetic written out, to check bit for bit the
    arithmetic spikewalk's Walker-v0 reproduces (tests/reference/README.md)."""
    pos = np.array(Sim.object_pos_at_time(sim, t, "robot")) / 0.1   # EvoSim: voxel units
    vel = np.array(Sim.object_vel_at_time(sim, t, "robot")) / 0.1
    cx, cy = seq_mean(list(pos[0])), seq_mean(list(pos[1]))
    obs = np.concatenate(([seq_mean(list(vel[0])) * 0.1, seq_mean(list(vel[1])) * 0.1],
                          (pos[0] - cx) * 0.1, (pos[1] - cy) * 0.1))
    if t_before is None:
        return obs, None
    before = (np.array(Sim.object_pos_at_time(sim, t_before, "robot")) / 0.1) * 0.1
    after = pos * 0.1
    return obs, seq_mean(list(after[0])) - seq_mean(list(before[0]))


def cell(v):
    return repr(float(v))


summary = {
    "evogym": "2.0.0 (simulator 2.2.5)",
    "gymnasium": gym.__version__,
    "numpy": np.__version__,
    "env_id": "Walker-v0",
    "reset_seed": RESET_SEED,
    "bodies": {},
}
for name, structure, connections, info in bodies():
    env = gym.make("Walker-v0", body=structure, connections=connections)
    low, high = env.action_space.low, env.action_space.high
    n = env.action_space.shape[0]
    obs, reset_info = env.reset(seed=RESET_SEED)
    sim = env.unwrapped.sim
    model_exact = bool((model(sim, 0, None)[0] == obs).all())
    m = obs.shape[0]
    rng = np.random.default_rng(ACTION_SEEDS[name])
    header = (["t"] + [f"a{i}" for i in range(n)] + ["reward", "terminated", "truncated"]
              + [f"o{i}" for i in range(m)])
    rows = [["0"] + [""] * (n + 3) + [cell(v) for v in obs]]
    total, t = 0.0, 0
    terminated = truncated = False
    while not (terminated or truncated) and t < MAX_STEPS:
        action = rng.uniform(low, high)
        obs, reward, terminated, truncated, step_info = env.step(action)
        t += 1
        expected_obs, expected_reward = model(sim, sim.get_time(), t - 1)
        model_exact &= bool((expected_obs == obs).all() and expected_reward == reward)
        total += reward
        rows.append([str(t)] + [cell(v) for v in action]
                    + [cell(reward), str(int(terminated)), str(int(truncated))]
                    + [cell(v) for v in obs])
    with open(reference_path(f"walker_v0_{name}.csv"), "w", newline="") as f:
        f.write("\r\n".join(",".join(r) for r in [header] + rows) + "\r\n")
    unwrapped = env.unwrapped
    summary["bodies"][name] = {
        **info,
        "structure_row0_top": np.asarray(structure).astype(int).tolist(),
        "structure_dtype": str(np.asarray(structure).dtype),
        "connections": np.asarray(connections).astype(int).tolist(),
        "connections_count": int(np.asarray(connections).shape[1]),
        "connections_same_pairs_as_full_connectivity": pairs(connections)
            == pairs(evogym.get_full_connectivity(np.asarray(structure))),
        "action_seed": ACTION_SEEDS[name],
        "action_draw": f"numpy.random.default_rng({ACTION_SEEDS[name]}).uniform(low, high) once per step",
        "actions_file": f"walker_v0_{name}.csv",
        "action_space": str(env.action_space),
        "action_low": [cell(v) for v in low],
        "action_high": [cell(v) for v in high],
        "observation_space": str(env.observation_space),
        "observation_size": m,
        "robot_points": int(unwrapped.object_pos_at_time(0, "robot").shape[1]),
        "actuator_indices": [int(i) for i in unwrapped.get_actuator_indices("robot")],
        "observation_and_reward_rebuilt_bit_for_bit_from_raw_arrays": model_exact,
        "reset_info": reset_info,
        "last_step_info": step_info,
        "steps": t,
        "terminated": bool(terminated),
        "truncated": bool(truncated),
        "total_reward": cell(total),
        "wrappers": str(env),
        "max_episode_steps": env.spec.max_episode_steps,
    }
    env.close()

with open(reference_path("walker_v0_bodies.json"), "w") as f:
    json.dump(summary, f, indent=1)
    f.write("\n")
print(json.dumps({k: {kk: vv for kk, vv in v.items() if kk not in ("structure_row0_top", "connections")}
                  for k, v in summary["bodies"].items()}, indent=1))

"""EvoGym's speed on this machine, for comparison with spikewalk's `bench`.

Run: /work/evogym-venv/bin/python tests/reference/measure/bench_evogym.py [--runs 7]
(set up the venv as `evogym_common.py` says). Writes no files: prints the figures, the date,
`nproc` and the load average as JSON on stdout.

1. The paper's episode: the platform (robots/platform.json) with the Ubot (robots/ubot.json)
   at (3, 1), 1000 steps of the square schedule, each step read positions (as the paper's
   controller does), set the action, step. CPU time (`time.process_time`) per episode, the
   world built outside the timed part; the median and the spread over `--runs` episodes.
   The same with the world's construction (`EvoWorld.from_json` ... `EvoSim`) inside.
2. Walker-v0 with the Ubot's body and uniform random actions: steps per second of
   `env.step` (CPU and wall clock), over `--runs` episodes of 500 steps; `reset` untimed.
"""

import argparse
import datetime
import json
import os
import statistics
import time

import gymnasium as gym
import numpy as np

import evogym.envs  # registers the environments

from evogym_common import load_robot, make_sim, repo_path, square_action

parser = argparse.ArgumentParser()
parser.add_argument("--runs", type=int, default=7)
args = parser.parse_args()

PLATFORM, UBOT = repo_path("robots/platform.json"), repo_path("robots/ubot.json")


def episode(sim):
    n = sim.get_dim_action_space("robot")
    for t in range(1000):
        sim.object_pos_at_time(sim.get_time(), "robot")
        sim.set_action("robot", square_action(t, n))
        sim.step()


def summary(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values),
            "runs": len(values)}


make_sim(PLATFORM, UBOT, (3, 1))  # warm up: imports, first allocation, version banner
steps_only, with_build = [], []
for _ in range(args.runs):
    sim, _ = make_sim(PLATFORM, UBOT, (3, 1))
    t0 = time.process_time()
    episode(sim)
    steps_only.append(time.process_time() - t0)
    t0 = time.process_time()
    sim, _ = make_sim(PLATFORM, UBOT, (3, 1))
    episode(sim)
    with_build.append(time.process_time() - t0)

structure, connections = load_robot(UBOT)
env = gym.make("Walker-v0", body=structure, connections=connections)
rng = np.random.default_rng(0)
cpu_rates, wall_rates = [], []
for _ in range(args.runs):
    env.reset(seed=0)
    actions = [rng.uniform(env.action_space.low, env.action_space.high) for _ in range(500)]
    c0, w0 = time.process_time(), time.perf_counter()
    for a in actions:
        env.step(a)
    cpu_rates.append(500 / (time.process_time() - c0))
    wall_rates.append(500 / (time.perf_counter() - w0))
env.close()

print(json.dumps({
    "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    "nproc": os.cpu_count(),
    "loadavg": os.getloadavg(),
    "ubot_platform_square_1000_steps_cpu_s": summary(steps_only),
    "ubot_platform_square_1000_steps_with_world_build_cpu_s": summary(with_build),
    "walker_v0_ubot_random_steps_per_cpu_s": summary(cpu_rates),
    "walker_v0_ubot_random_steps_per_wall_s": summary(wall_rates),
}, indent=1))

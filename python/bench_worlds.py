"""Step speed on each of EvoGym 2.0's 32 task worlds, spikewalk against EvoGym, one run.

Not a test. Run from the repository root after ``pip install ./python`` (a release build:
``pip install`` builds one by default) with EvoGym 2.0.0 in another interpreter:

    python3 python/bench_worlds.py [--steps 300] [--runs 5] [--copies 16]
                                   [--evogym-python /tmp/evogym310/bin/python] [--only NAME,...]

For every environment, the world its ``__init__`` builds (its JSON file from EvoGym's
``envs/sim_files``, the objects it adds in code, the robot at its placement; Catcher-v0's
package and pegs and Traverser-v0's blocks at their positions without the random offset),
with the Ubot as the robot (``robots/ubot.json``, 8 actuators) and uniform random actions in
[0.6, 1.6]: the CPU time per ``EvoSim.step`` (``set_action`` then ``step``, the world built
outside the timed part), the median over ``--runs``, through the same ``EvoSim`` API on both
sides; and spikewalk's ``SimBatch`` of ``--copies`` copies on one thread, per copy-step. Each
environment's two figures come from consecutive minutes (EvoGym's in a subprocess, then
spikewalk's). The environments' own observation and reward code is not timed: this measures
the physics on their worlds. Prints a Markdown table (docs/performance.md §8 holds one).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
UBOT = os.path.join(ROOT, "robots", "ubot.json")

# Environment -> (world file in EvoGym's envs/sim_files, robot's placement, objects added in
# code as (file, x, y, name)), as EvoGym 2.0.0's environments build them.
TRAVERSER_BLOCKS = [
    (20, 1, 3), (24, 1, 3), (27, 1, 2), (31, 1, 3), (34, 1, 3), (38, 1, 2), (41, 1, 3),
    (45, 1, 3), (21, 4, 3), (24, 4, 2), (26, 4, 1), (29, 4, 2), (31, 4, 3), (34, 4, 2),
    (36, 4, 2), (40, 4, 3), (43, 4, 2), (46, 4, 3),
] + [(x, 7, 2) for x in range(20, 45, 3)]
ENVS = {
    "Walker-v0": ("Walker-v0.json", (1, 1), []),
    "BridgeWalker-v0": ("BridgeWalker-v0.json", (2, 5), []),
    "CaveCrawler-v0": ("CaveCrawler-v0.json", (1, 2), []),
    "Jumper-v0": ("Jumper-v0.json", (32, 1), []),
    "Flipper-v0": ("Flipper-v0.json", (60, 1), []),
    "Balancer-v0": ("Balancer-v0.json", (15, 3), []),
    "Balancer-v1": ("Balancer-v1.json", (10, 1), []),
    "UpStepper-v0": ("UpStepper-v0.json", (1, 1), []),
    "DownStepper-v0": ("DownStepper-v0.json", (1, 11), []),
    "ObstacleTraverser-v0": ("ObstacleTraverser-v0.json", (2, 1), []),
    "ObstacleTraverser-v1": ("ObstacleTraverser-v1.json", (2, 4), []),
    "Hurdler-v0": ("Hurdler-v0.json", (2, 4), []),
    "GapJumper-v0": ("GapJumper-v0.json", (1, 6), []),
    "PlatformJumper-v0": ("PlatformJumper-v0.json", (1, 6), []),
    "Traverser-v0": (
        "Traverser-v0.json",
        (1, 9),
        [(f"rigid_{s}x{s}.json", x, y, f"block_{i}") for i, (x, y, s) in enumerate(TRAVERSER_BLOCKS)],
    ),
    "Lifter-v0": ("Lifter-v0.json", (2, 3), []),
    "Carrier-v0": ("Carrier-v0.json", (1, 1), []),
    "Carrier-v1": ("Carrier-v1.json", (1, 4), []),
    "Pusher-v0": ("Pusher-v0.json", (1, 1), []),
    "Pusher-v1": ("Pusher-v1.json", (13, 1), []),
    "BeamToppler-v0": ("BeamToppler-v0.json", (1, 1), []),
    "BeamSlider-v0": ("BeamSlider-v0.json", (1, 1), []),
    "Thrower-v0": ("Thrower-v0.json", (1, 1), []),
    "Catcher-v0": (
        "Walker-v0.json",
        (22, 1),
        [("package.json", 21, 41, "package"), ("peg.json", 17, 39, "peg1"), ("peg.json", 19, 25, "peg2")],
    ),
    "AreaMaximizer-v0": ("ShapeChange.json", (7, 1), []),
    "AreaMinimizer-v0": ("ShapeChange.json", (7, 1), []),
    "WingspanMazimizer-v0": ("ShapeChange.json", (7, 1), []),
    "HeightMaximizer-v0": ("ShapeChange.json", (7, 1), []),
    "Climber-v0": ("Climber-v0.json", (1, 1), []),
    "Climber-v1": ("Climber-v1.json", (1, 1), []),
    "Climber-v2": ("Climber-v2.json", (1, 1), []),
    "BidirectionalWalker-v0": ("BidirectionalWalker-v0.json", (33, 1), []),
}

# Runs inside either interpreter: times one environment's world through `module`'s EvoSim.
SNIPPET = r"""
import json, os, statistics, sys, time
import numpy as np
module, data, ubot, layout, steps, runs, copies = sys.argv[1:8]
layout, steps, runs, copies = json.loads(layout), int(steps), int(runs), int(copies)
if module == "evogym":
    from evogym import EvoSim, EvoWorld, WorldObject
else:
    sys.path = [p for p in sys.path if p not in ("", os.getcwd())]
    from spikewalk import EvoSim, EvoWorld, SimBatch, WorldObject
world_file, (x, y), extras = layout
robot = WorldObject.from_json(ubot)
def world():
    w = EvoWorld.from_json(os.path.join(data, world_file))
    w.add_from_array("robot", robot.get_structure(), x, y, connections=robot.get_connections())
    for file, ox, oy, name in extras:
        o = WorldObject.from_json(os.path.join(data, file))
        o.set_pos(ox, oy)
        o.rename(name)
        w.add_object(o)
    return w
def lone(run):
    sim = EvoSim(world())
    sim.reset()
    n = sim.get_dim_action_space("robot")
    actions = np.random.default_rng(run).uniform(0.6, 1.6, size=(steps, n))
    start = time.process_time()
    for t in range(steps):
        sim.set_action("robot", actions[t])
        sim.step()
    return (time.process_time() - start) / steps
def batch(run):
    b = SimBatch(world(), copies, threads=1)
    n = b.get_dim_action_space("robot")
    actions = np.random.default_rng(run).uniform(0.6, 1.6, size=(steps, copies, n))
    start = time.process_time()
    for t in range(steps):
        b.set_action("robot", actions[t])
        b.step()
    return (time.process_time() - start) / steps / copies
lone(0)
out = {"lone_ms": statistics.median([lone(r) for r in range(runs)]) * 1e3}
if module == "spikewalk":
    batch(0)
    out["batch_ms"] = statistics.median([batch(r) for r in range(runs)]) * 1e3
print(json.dumps(out))
"""


def measure(python, module, data, name, args):
    layout = json.dumps(ENVS[name])
    done = subprocess.run(
        [python, "-c", SNIPPET, module, data, UBOT, layout, str(args.steps), str(args.runs),
         str(args.copies)],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        lines = done.stderr.strip().splitlines() or ["(no message)"]
        return {"error": lines[-1]}
    return json.loads(done.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--copies", type=int, default=16)
    parser.add_argument("--evogym-python", default="/tmp/evogym310/bin/python")
    parser.add_argument("--only", default=None, help="comma-separated environment names")
    args = parser.parse_args()
    names = list(ENVS) if args.only is None else args.only.split(",")
    unknown = [n for n in names if n not in ENVS]
    if unknown:
        sys.exit(f"unknown environment {unknown[0]!r}; known: {', '.join(ENVS)}")
    if args.steps < 1 or args.runs < 1 or args.copies < 1:
        sys.exit("--steps, --runs and --copies must be at least 1")
    locate = "import evogym.envs, os; print(os.path.join(os.path.dirname(evogym.envs.__file__), 'sim_files'))"
    found = subprocess.run([args.evogym_python, "-c", locate], capture_output=True, text=True)
    if found.returncode != 0:
        sys.exit(f"EvoGym 2.0.0 does not import in {args.evogym_python} (DEVELOPERS.md: how to install it)")
    data = found.stdout.strip()
    print(f"# {time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC, {os.cpu_count()} cores, "
          f"steps {args.steps}, runs {args.runs}, copies {args.copies}", flush=True)
    print("| environment | EvoGym ms/step | spikewalk ms/step | ratio | SimBatch ms/copy-step | ratio |")
    print("|---|---:|---:|---:|---:|---:|", flush=True)
    for name in names:
        eg = measure(args.evogym_python, "evogym", data, name, args)
        sw = measure(sys.executable, "spikewalk", data, name, args)
        if "error" in eg or "error" in sw:
            print(f"| {name} | {eg.get('error', '')} | {sw.get('error', '')} | | | |", flush=True)
            continue
        lone, batch = eg["lone_ms"] / sw["lone_ms"], eg["lone_ms"] / sw["batch_ms"]
        print(f"| {name} | {eg['lone_ms']:.3f} | {sw['lone_ms']:.4f} | {lone:.1f}x "
              f"| {sw['batch_ms']:.4f} | {batch:.1f}x |", flush=True)


if __name__ == "__main__":
    main()

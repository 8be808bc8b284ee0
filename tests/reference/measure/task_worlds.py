"""The Ubot on EvoGym's task worlds: whole-world trajectories measured with EvoGym 2.0.0.

Run: /work/evogym-venv/bin/python tests/reference/measure/task_worlds.py
(set up the venv as `evogym_common.py` says). Deterministic: a rerun rewrites the same bytes.

Reads  worlds/evogym/*.json (EvoGym's own files, see its README), robots/ubot.json.
Writes tests/reference/task_worlds.json.

Each scene is the world an environment's `__init__` builds: its world file, the robot at the
environment's placement (here the Ubot), and for Traverser-v0 and Catcher-v0 the objects they
add in code (Catcher-v0's package and pegs without the random offset). Worlds with soft
terrain whose fixed voxels are part of an object that moves (BridgeWalker-v0, CaveCrawler-v0,
Climber-v1), many free objects (Traverser-v0's 26 blocks), and free objects with static ones
(Carrier-v0, BeamToppler-v0, Catcher-v0). Actions: each step, each actuator 0.6 + u with u
uniform in [0, 1) from a 64-bit LCG (Knuth's MMIX constants, the state advanced before each
draw, u = (state >> 11) / 2**53), seeded with the scene's seed: exact in any language. After
every step: whether EvoGym reported the simulation unstable (self-collision), and the mean x
of the robot's points (`object_pos_at_time`, summed one after the other in point order, then
divided by the count: no numpy reduction, whose order depends on the array's layout); at the recorded
steps, every point of the world (`pos_at_time`, voxel units, load order) as `repr` floats.
"""

import json
import os

import numpy as np
from evogym import EvoSim, EvoWorld, WorldObject

from evogym_common import load_robot, reference_path, repo_path

STEPS = 300
RECORDED = [1, 100, 300]
WORLDS = repo_path("worlds", "evogym")
TRAVERSER_BLOCKS = [
    (20, 1, 3), (24, 1, 3), (27, 1, 2), (31, 1, 3), (34, 1, 3), (38, 1, 2), (41, 1, 3),
    (45, 1, 3), (21, 4, 3), (24, 4, 2), (26, 4, 1), (29, 4, 2), (31, 4, 3), (34, 4, 2),
    (36, 4, 2), (40, 4, 3), (43, 4, 2), (46, 4, 3),
] + [(x, 7, 2) for x in range(20, 45, 3)]
# (environment, world file, robot placement, objects added in code as (file, x, y, name)).
SCENES = [
    ("BridgeWalker-v0", "BridgeWalker-v0.json", (2, 5), []),
    ("CaveCrawler-v0", "CaveCrawler-v0.json", (1, 2), []),
    ("Climber-v1", "Climber-v1.json", (1, 1), []),
    ("Traverser-v0", "Traverser-v0.json", (1, 9),
     [(f"rigid_{s}x{s}.json", x, y, f"block_{i}") for i, (x, y, s) in enumerate(TRAVERSER_BLOCKS)]),
    ("Carrier-v0", "Carrier-v0.json", (1, 1), []),
    ("BeamToppler-v0", "BeamToppler-v0.json", (1, 1), []),
    ("Catcher-v0", "Walker-v0.json", (22, 1),
     [("package.json", 21, 41, "package"), ("peg.json", 17, 39, "peg1"), ("peg.json", 19, 25, "peg2")]),
]
MASK = (1 << 64) - 1


class Lcg:
    def __init__(self, seed):
        self.state = seed & MASK

    def uniform(self):
        self.state = (self.state * 6364136223846793005 + 1442695040888963407) & MASK
        return (self.state >> 11) / float(1 << 53)


def scene_sim(world_file, at, extras):
    world = EvoWorld.from_json(os.path.join(WORLDS, world_file))
    structure, connections = load_robot(repo_path("robots", "ubot.json"))
    world.add_from_array("robot", structure, at[0], at[1], connections=connections)
    for file, x, y, name in extras:
        obj = WorldObject.from_json(os.path.join(WORLDS, file))
        obj.set_pos(x, y)
        obj.rename(name)
        world.add_object(obj)
    return EvoSim(world)


def measure(seed, world_file, at, extras):
    sim = scene_sim(world_file, at, extras)
    n = sim.get_dim_action_space("robot")
    rng = Lcg(seed)
    unstable, mean_x, recorded = [], [], {}
    for t in range(1, STEPS + 1):
        sim.set_action("robot", np.array([0.6 + rng.uniform() for _ in range(n)]))
        unstable.append(bool(sim.step()))
        xs = [float(v) for v in sim.object_pos_at_time(sim.get_time(), "robot")[0]]
        total = 0.0
        for v in xs:
            total += v
        mean_x.append(repr(total / len(xs)))
        if t in RECORDED:
            p = sim.pos_at_time(sim.get_time())
            recorded[str(t)] = {"x": [repr(float(v)) for v in p[0]], "y": [repr(float(v)) for v in p[1]]}
    return {"points": int(sim.pos_at_time(0).shape[1]), "unstable": unstable,
            "robot_mean_x": mean_x, "positions": recorded}


def main():
    out = {"evogym": "2.0.0", "robot": "robots/ubot.json", "steps": STEPS, "recorded": RECORDED,
           "scenes": []}
    for seed, (env, world_file, at, extras) in enumerate(SCENES, start=1):
        scene = {"environment": env, "world": world_file, "at": list(at), "seed": seed,
                 "added": [{"file": f, "at": [x, y], "name": name} for f, x, y, name in extras]}
        scene.update(measure(seed, world_file, at, extras))
        out["scenes"].append(scene)
        print(env, scene["points"], "points,", sum(scene["unstable"]), "unstable steps")
    with open(reference_path("task_worlds.json"), "w") as f:
        json.dump(out, f, indent=None, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main()

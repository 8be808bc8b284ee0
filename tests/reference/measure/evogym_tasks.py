"""EvoGym's environments that spikewalk's engine runs (the keys of ENVS: the walks, the
jump, the balancers, the seven traversals of fixed terrain, the lifter, carriers, pushers, beam tasks and thrower, the
four shape-change tasks, the three climbs, the flipper, the cave crawl, the block soup, the catch and the
walk to goals), over one episode of random actions each, for two bodies.

Run: /work/evogym-venv/bin/python tests/reference/measure/evogym_tasks.py [ENV_ID ...]
(set up the venv as `evogym_common.py` says; gymnasium comes with evogym). Deterministic.

Reads  robots/ubot.json
Writes tests/reference/walker_v0_ubot.csv, walker_v0_sampled.csv (one row per step) and
       walker_v0_bodies.json (the bodies, connections, seeds, spaces and episode summaries);
       the same for the other environments under the prefixes of ENVS (bridge_walker_v0_*,
       jumper_v0_*, balancer_v0_*, balancer_v1_*, up_stepper_v0_*, down_stepper_v0_*,
       obstacle_traverser_v0_*, obstacle_traverser_v1_*, hurdler_v0_*, gap_jumper_v0_*,
       platform_jumper_v0_*, carrier_v0_*, carrier_v1_*, pusher_v0_*, pusher_v1_*,
       thrower_v0_*, lifter_v0_*, beam_toppler_v0_*, beam_slider_v0_*, area_maximizer_v0_*, area_minimizer_v0_*,
       wingspan_mazimizer_v0_*, height_maximizer_v0_*, climber_v0_*, climber_v1_*,
       climber_v2_*, flipper_v0_*, cave_crawler_v0_*, traverser_v0_*,
       catcher_v0_*, bidirectional_walker_v0_*).

Bodies: "ubot", the Ubot's structure from robots/ubot.json in EvoGym's array layout (row 0 =
top, as `WorldObject.get_structure()` gives it) with the connections listed in its file
(`get_connections()`); "sampled", `evogym.sample_robot((5, 5))` after `random.seed(SAMPLE_SEED)`
(sample_robot draws with Python's `random` module, not numpy; numpy is seeded too, to no
effect) with the connections it returns. For each, in a process of its own:
`random.seed(RANDOM_SEEDS[body])` (Catcher-v0 draws its package's place from Python's
`random` in `gym.make` and again in `reset`, BidirectionalWalker-v0 its goals; the place
and the goals in effect are recorded as `package_offset` and `goals`), `gym.make(ENV_ID, body=..., connections=...)`, `reset(seed=RESET_SEED)`,
then steps until the episode ends (by
termination, or by truncation at the environment's max_episode_steps) of actions `rng.uniform(low, high)` of the action space's bounds from
`numpy.random.default_rng(ACTION_SEED)`, one draw of the whole action vector per step.

CSV layout: `t, a0..a{n-1}, reward, terminated, truncated, o0..o{m-1}`. Row 0 is the reset:
its observation, the other cells empty. Row t >= 1 is step t: the action passed to `step`
and what it returned (flags as 0/1). Floats are `repr`, round-trip exact.
"""

import json
import math
import os
import random
import sys

import gymnasium as gym
import numpy as np

import evogym
import evogym.envs  # registers the environments
from evogym import sample_robot

from evogym.envs.change_shape import ShapeBase
from evogym.simulator_cpp import Sim
from evogym_common import load_robot, reference_path, repo_path

SAMPLE_SEED = 7
RESET_SEED = 42
ACTION_SEEDS = {"ubot": 2024, "sampled": 2025}
RANDOM_SEEDS = {"ubot": 11, "sampled": 12}
MAX_STEPS = 1000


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


def robot_pos(sim, t):
    """The robot's positions at time t in EvoSim's voxel units (the C++ arrays are internal
    units, voxels times 0.1)."""
    return np.array(Sim.object_pos_at_time(sim, t, "robot")) / 0.1


def relative_pos(pos):
    cx, cy = seq_mean(list(pos[0])), seq_mean(list(pos[1]))
    return (pos[0] - cx) * 0.1, (pos[1] - cy) * 0.1


def walker_model(orientation, axis=0):
    def model(sim, t, t_before):
        """Walker-v0 / BridgeWalker-v0 (axis 0), Climber-v0 / -v1 (axis 1): velocity,
        [orientation], relative positions; reward the mean point's displacement along the
        axis (the goal's bonus left out: no recorded episode reaches a goal)."""
        pos = robot_pos(sim, t)
        vel = np.array(Sim.object_vel_at_time(sim, t, "robot")) / 0.1
        ort = [Sim.object_orientation_at_time(sim, t, "robot")] if orientation else []
        obs = np.concatenate(([seq_mean(list(vel[0])) * 0.1, seq_mean(list(vel[1])) * 0.1],
                              ort, *relative_pos(pos)))
        if t_before is None:
            return obs, None
        before = robot_pos(sim, t_before) * 0.1
        after = pos * 0.1
        return obs, seq_mean(list(after[axis])) - seq_mean(list(before[axis]))
    return model


def floor_sight(sim, t, pos, terrain, sight_dist, up=False):
    """The floor observation, per column from -sight_dist to sight_dist around the centre of
    mass: its height above the highest terrain point below it in that column (EvoSim's voxel
    units; no point: the sight range, 5), clipped to [0, 5], times 0.1. With `up`, the
    ceiling: the lowest point above it, less its height."""
    cx, cy = seq_mean(list(pos[0])), seq_mean(list(pos[1]))
    ground = np.concatenate([np.array(Sim.object_pos_at_time(sim, t, name)) / 0.1
                             for name in terrain], axis=1)
    d = sight_dist
    seen = [(x, y) for x, y in zip(ground[0], ground[1])
            if x > cx - (d + 0.5) and x < cx + (d + 0.5) and (y > cy if up else y < cy)]
    out = []
    for i in range(-d, d + 1):
        column = [y for x, y in seen if x > cx + (i - 0.5) and x < cx + (i + 0.5)]
        if up:
            level = min(column) if column else (0.0 + 5) + cy
            out.append(min(max(level - cy, 0.0), 5.0) * 0.1)
        else:
            level = max(column) if column else (0.0 - 5) + cy
            out.append(min(max(cy - level, 0.0), 5.0) * 0.1)
    return out


def pipe_model(sim, t, t_before):
    """Climber-v2: velocity, orientation, relative positions, the ceiling 3 columns to each
    side over the pipe; reward the rise plus 0.2 times the move right."""
    pos = robot_pos(sim, t)
    vel = np.array(Sim.object_vel_at_time(sim, t, "robot")) / 0.1
    ort = Sim.object_orientation_at_time(sim, t, "robot")
    obs = np.concatenate(([seq_mean(list(vel[0])) * 0.1, seq_mean(list(vel[1])) * 0.1], [ort],
                          *relative_pos(pos), floor_sight(sim, t, pos, ["pipe"], 3, up=True)))
    if t_before is None:
        return obs, None
    before = robot_pos(sim, t_before) * 0.1
    after = pos * 0.1
    x1, y1 = seq_mean(list(before[0])), seq_mean(list(before[1]))
    x2, y2 = seq_mean(list(after[0])), seq_mean(list(after[1]))
    return obs, (y2 - y1) + (x2 - x1) * 0.2


def jumper_model(sim, t, t_before):
    """Jumper-v0: velocity, relative positions, the floor 2 columns to each side; reward 10
    times the rise minus 5 times the sideways drift of the mean point."""
    pos = robot_pos(sim, t)
    vel = np.array(Sim.object_vel_at_time(sim, t, "robot")) / 0.1
    obs = np.concatenate(([seq_mean(list(vel[0])) * 0.1, seq_mean(list(vel[1])) * 0.1],
                          *relative_pos(pos), floor_sight(sim, t, pos, ["ground"], 2)))
    if t_before is None:
        return obs, None
    before = robot_pos(sim, t_before) * 0.1
    after = pos * 0.1
    x1, y1 = seq_mean(list(before[0])), seq_mean(list(before[1]))
    x2, y2 = seq_mean(list(after[0])), seq_mean(list(after[1]))
    return obs, (y2 - y1) * 10 - abs(x2 - x1) * 5


PLATFORMS = [f"platform_{i}" for i in range(1, 8)]


def traverse_model(terrain, goal=None, fall=None, turned=None):
    def model(sim, t, t_before):
        """The traversals: velocity, orientation, relative positions, the floor 5 columns to
        each side over `terrain`; reward the mean x's displacement, then +2 past the goal
        (voxels), -3 below the fall line (benchmark units), -3 turned over (strictly between
        the two angles)."""
        pos = robot_pos(sim, t)
        vel = np.array(Sim.object_vel_at_time(sim, t, "robot")) / 0.1
        ort = Sim.object_orientation_at_time(sim, t, "robot")
        obs = np.concatenate(([seq_mean(list(vel[0])) * 0.1, seq_mean(list(vel[1])) * 0.1],
                              [ort], *relative_pos(pos), floor_sight(sim, t, pos, terrain, 5)))
        if t_before is None:
            return obs, None
        before = robot_pos(sim, t_before) * 0.1
        after = pos * 0.1
        x2, y2 = seq_mean(list(after[0])), seq_mean(list(after[1]))
        reward = x2 - seq_mean(list(before[0]))
        if goal is not None and x2 > goal * 0.1:
            reward += 2.0
        if fall is not None and y2 < fall:
            reward -= 3.0
        if turned is not None and turned[0] < ort < turned[1]:
            reward -= 3.0
        return obs, reward
    return model


UPSIDE_DOWN = (math.pi / 2, 3 * math.pi / 2)


def package_model(kind):
    def model(sim, t, t_before):
        """Carrier-v0/v1, Pusher-v0/v1: the robot's mean velocity, the package's mean
        position relative to the robot's, the package's mean velocity (all from arrays times
        0.1), relative positions; the reward of each (goal bonus left out: not reached)."""
        def scaled(name, at, vel=False):
            read = Sim.object_vel_at_time if vel else Sim.object_pos_at_time
            return (np.array(read(sim, at, name)) / 0.1) * 0.1
        m = lambda a: (seq_mean(list(a[0])), seq_mean(list(a[1])))  # noqa: E731
        (rx2, ry2), (px2, py2) = m(scaled("robot", t)), m(scaled("package", t))
        rv, pv = m(scaled("robot", t, True)), m(scaled("package", t, True))
        ort = [Sim.object_orientation_at_time(sim, t, "package")] if kind == "lift" else []
        obs = np.concatenate(([rv[0], rv[1], px2 - rx2, py2 - ry2, pv[0], pv[1]], ort,
                              *relative_pos(robot_pos(sim, t))))
        if t_before is None:
            return obs, None
        (rx1, ry1), (px1, py1) = m(scaled("robot", t_before)), m(scaled("package", t_before))
        if kind == "lift":
            reward = (py2 - py1) * 10
            reward += (abs(5.5 * 0.1 - px1) - abs(5.5 * 0.1 - px2)) * 10
            if ry2 < 3 * 0.1:
                reward += 20 * (ry2 - ry1)
            return obs, reward
        if kind == "carry":
            reward = (px2 - px1) * 0.5
            reward += (rx2 - rx1) * 0.5
            low = 3.0 * 0.1
        elif kind == "throw":
            motion = (rx1 - rx2) * 0.25
            if rx2 < 0:
                motion *= -1
            return obs, px2 - px1 + motion
        elif kind == "table":
            reward = abs(40 * 0.1 - rx1) - abs(40 * 0.1 - rx2)
            low = 4.0 * 0.1 if px2 > 20 * 0.1 else 6.0 * 0.1
        else:
            reward = (px2 - px1) * 0.75
            reward += (rx2 - rx1) * 0.5
            reward += abs(rx1 - px1) - abs(rx2 - px2)
            low = 0.0 * 0.1
        if py2 < low:
            reward += 10 * (py2 - py1)
        return obs, reward
    return model


def held_object_model(name, reward):
    """The beam tasks (`name` "beam") and Catcher-v0 ("package"): the object's mean position
    minus the robot's, both mean velocities (mean, then times 0.1), the object's orientation,
    relative positions; `reward(r1, r2, b1, b2)` from the robot's and the object's mean
    positions before and after the step (the beam's bonus left out)."""
    def model(sim, t, t_before):
        def scaled(obj, at):
            return (np.array(Sim.object_pos_at_time(sim, at, obj)) / 0.1) * 0.1
        def vel(obj):
            v = np.array(Sim.object_vel_at_time(sim, t, obj)) / 0.1
            return seq_mean(list(v[0])) * 0.1, seq_mean(list(v[1])) * 0.1
        m = lambda a: (seq_mean(list(a[0])), seq_mean(list(a[1])))  # noqa: E731
        r2, b2 = m(scaled("robot", t)), m(scaled(name, t))
        obs = np.concatenate(([b2[0] - r2[0], b2[1] - r2[1]], vel("robot"), vel(name),
                              [Sim.object_orientation_at_time(sim, t, name)],
                              *relative_pos(robot_pos(sim, t))))
        if t_before is None:
            return obs, None
        r1, b1 = m(scaled("robot", t_before)), m(scaled(name, t_before))
        return obs, reward(r1, r2, b1, b2)
    return model


def topple_reward(r1, r2, b1, b2):
    """BeamToppler-v0: the robot's approach to the beam, then the beam's every move and fall."""
    reward = abs(b1[0] - r1[0]) - abs(b2[0] - r2[0])
    reward += abs(b2[0] - b1[0]) * 1.0
    reward += abs(b2[1] - b1[1]) * 3.0
    reward += (b1[1] - b2[1]) * 10
    return reward


def slide_reward(r1, r2, b1, b2):
    """BeamSlider-v0: the robot's approach to the beam, then the beam's move."""
    reward = abs(b1[0] - r1[0]) - abs(b2[0] - r2[0])
    reward += (b2[0] - b1[0]) * 1.0
    return reward


def catch_reward(r1, r2, p1, p2):
    """Catcher-v0: the robot keeping under the package in x, plus 10 times the package's fall
    while its mean height is below 5 voxels."""
    reward = abs(r1[0] - p1[0]) - abs(r2[0] - p2[0])
    if p2[1] < 5.0 * 0.1:
        reward += 10 * (p2[1] - p1[1])
    return reward


def balancer_model(target):
    def model(sim, t, t_before):
        """Balancer-v0 / -v1: orientation, relative positions; reward how much closer the
        mean point came to the target in x, plus in y."""
        pos = robot_pos(sim, t)
        obs = np.concatenate(([Sim.object_orientation_at_time(sim, t, "robot")],
                              *relative_pos(pos)))
        if t_before is None:
            return obs, None
        tx, ty = target[0] * 0.1, target[1] * 0.1
        before = robot_pos(sim, t_before) * 0.1
        after = pos * 0.1
        x1, y1 = seq_mean(list(before[0])), seq_mean(list(before[1]))
        x2, y2 = seq_mean(list(after[0])), seq_mean(list(after[1]))
        reward = abs(tx - x1) - abs(tx - x2)
        reward += abs(ty - y1) - abs(ty - y2)
        return obs, reward
    return model


def shape_model(measure):
    def model(sim, t, t_before):
        """The shape-change tasks: relative positions; reward the change of the convex hull's
        area (EvoGym's own march and shoelace sum, `ShapeBase.jarvis_march` and
        `convex_poly_area`, on the benchmark-unit positions) times 10, or of the width or
        height."""
        pos = robot_pos(sim, t)
        obs = np.concatenate(relative_pos(pos))
        if t_before is None:
            return obs, None
        before = robot_pos(sim, t_before) * 0.1
        after = pos * 0.1
        hull = ShapeBase.__new__(ShapeBase)
        area = lambda p: hull.convex_poly_area(hull.jarvis_march(np.transpose(p)))  # noqa: E731
        span = lambda p, k: np.max(p[k]) - np.min(p[k])  # noqa: E731
        if measure == "area_up":
            return obs, (area(after) - area(before)) * 10
        if measure == "area_down":
            return obs, (area(before) - area(after)) * 10
        k = 0 if measure == "width" else 1
        return obs, span(after, k) - span(before, k)
    return model


def cave_model(sim, t, t_before):
    """CaveCrawler-v0: velocity, relative positions, the cave's floor and ceiling 5 columns to
    each side, where the cave's points are at time t (its soft voxels move); reward the mean
    point's move right."""
    pos = robot_pos(sim, t)
    vel = np.array(Sim.object_vel_at_time(sim, t, "robot")) / 0.1
    obs = np.concatenate(([seq_mean(list(vel[0])) * 0.1, seq_mean(list(vel[1])) * 0.1],
                          *relative_pos(pos), floor_sight(sim, t, pos, ["terrain"], 5),
                          floor_sight(sim, t, pos, ["terrain"], 5, up=True)))
    if t_before is None:
        return obs, None
    before = robot_pos(sim, t_before) * 0.1
    after = pos * 0.1
    return obs, seq_mean(list(after[0])) - seq_mean(list(before[0]))


# The environment being measured (its goals, for goals_model), set by measure_body.
EPISODE = {}


def goals_model():
    """BidirectionalWalker-v0: velocity, relative positions, the index of the goal walked to,
    its x times 0.1 and that minus the mean x (the goal as it was before the step's reward);
    reward how much closer the mean x came to the goal walked to, moving on to the next goal
    for the same step while the goal is within 0.2 (the goal list is the environment's, drawn
    at reset; the last goal's bonus left out: no recorded episode reaches it)."""
    current = [0]

    def model(sim, t, t_before):
        goals = [g.x_goal for g in EPISODE["env"].goals]
        pos = robot_pos(sim, t)
        vel = np.array(Sim.object_vel_at_time(sim, t, "robot")) / 0.1
        x2 = seq_mean(list(pos[0] * 0.1))
        if t_before is None:
            current[0] = 0
        shown = current[0]
        obs = np.concatenate(([seq_mean(list(vel[0])) * 0.1, seq_mean(list(vel[1])) * 0.1],
                              *relative_pos(pos),
                              [shown, goals[shown] * 0.1, goals[shown] * 0.1 - x2]))
        if t_before is None:
            return obs, None
        x1 = seq_mean(list(robot_pos(sim, t_before)[0] * 0.1))
        reward = 0
        while current[0] < len(goals):
            g = goals[current[0]] * 0.1
            reward = abs(g - x1) - abs(g - x2)
            if abs(g - x2) < 2 * 0.1:
                current[0] += 1
            else:
                break
        return obs, reward
    return model


def flipper_model():
    """Flipper-v0: orientation, relative positions; reward the turn since the last step
    counter-clockwise, the orientation unwrapped by the flips counted so far (a crossing of
    0 from within pi/3 of it to within pi/3 of 2 pi counts one flip back, the other way one
    flip on). Keeps the count across the calls of one episode (t_before None starts one)."""
    flips = [0]

    def model(sim, t, t_before):
        pos = robot_pos(sim, t)
        ort_2 = Sim.object_orientation_at_time(sim, t, "robot")
        obs = np.concatenate(([ort_2], *relative_pos(pos)))
        if t_before is None:
            flips[0] = 0
            return obs, None
        ort_1 = Sim.object_orientation_at_time(sim, t_before, "robot")
        unwrapped_1 = flips[0] * 2 * math.pi + ort_1
        if ort_1 < math.pi / 3 and ort_2 > 5 * math.pi / 3:
            flips[0] -= 1
        if ort_1 > 5 * math.pi / 3 and ort_2 < math.pi / 3:
            flips[0] += 1
        return obs, (flips[0] * 2 * math.pi + ort_2) - unwrapped_1
    return model


# Environment id -> file prefix, and a model of its observation and reward (`model(sim, t,
# t_before)`: the observation and reward of the environment at time t, rebuilt from the C++
# simulator's raw arrays with the arithmetic written out, to check bit for bit the
# arithmetic spikewalk's tasks reproduce; tests/reference/README.md). The model leaves out
# the self-collision penalty (-3), which no recorded episode meets.
ENVS = {
    "Walker-v0": ("walker_v0", walker_model(False)),
    "BridgeWalker-v0": ("bridge_walker_v0", walker_model(True)),
    "Jumper-v0": ("jumper_v0", jumper_model),
    "Balancer-v0": ("balancer_v0", balancer_model((17, 5))),
    "Balancer-v1": ("balancer_v1", balancer_model((17.5, 6))),
    "UpStepper-v0": ("up_stepper_v0", traverse_model(
        ["ground"], goal=69, turned=(math.pi / 2 - math.pi / 12, 3 * math.pi / 2 + math.pi / 12))),
    "DownStepper-v0": ("down_stepper_v0", traverse_model(["ground"], goal=74, turned=UPSIDE_DOWN)),
    "ObstacleTraverser-v0": ("obstacle_traverser_v0",
                             traverse_model(["ground"], goal=79, turned=UPSIDE_DOWN)),
    "ObstacleTraverser-v1": ("obstacle_traverser_v1", traverse_model(["ground"], goal=59)),
    "Hurdler-v0": ("hurdler_v0", traverse_model(["ground"], turned=UPSIDE_DOWN)),
    "GapJumper-v0": ("gap_jumper_v0", traverse_model(PLATFORMS[:5], fall=4 * 0.1)),
    "PlatformJumper-v0": ("platform_jumper_v0",
                          traverse_model(PLATFORMS, fall=0.4, turned=UPSIDE_DOWN)),
    "Lifter-v0": ("lifter_v0", package_model("lift")),
    "Carrier-v0": ("carrier_v0", package_model("carry")),
    "Carrier-v1": ("carrier_v1", package_model("table")),
    "Pusher-v0": ("pusher_v0", package_model("push")),
    "Pusher-v1": ("pusher_v1", package_model("push")),
    "BeamToppler-v0": ("beam_toppler_v0", held_object_model("beam", topple_reward)),
    "BeamSlider-v0": ("beam_slider_v0", held_object_model("beam", slide_reward)),
    "Thrower-v0": ("thrower_v0", package_model("throw")),
    "AreaMaximizer-v0": ("area_maximizer_v0", shape_model("area_up")),
    "AreaMinimizer-v0": ("area_minimizer_v0", shape_model("area_down")),
    "WingspanMazimizer-v0": ("wingspan_mazimizer_v0", shape_model("width")),
    "HeightMaximizer-v0": ("height_maximizer_v0", shape_model("height")),
    "Climber-v0": ("climber_v0", walker_model(False, axis=1)),
    "Climber-v1": ("climber_v1", walker_model(False, axis=1)),
    "Climber-v2": ("climber_v2", pipe_model),
    "Flipper-v0": ("flipper_v0", flipper_model()),
    "CaveCrawler-v0": ("cave_crawler_v0", cave_model),
    # The floor over the ground and BlockSoup's 27 free blocks, where they are at time t.
    "Traverser-v0": ("traverser_v0",
                     traverse_model(["ground"] + [f"block_{i}" for i in range(27)], goal=59)),
    "Catcher-v0": ("catcher_v0", held_object_model("package", catch_reward)),
    "BidirectionalWalker-v0": ("bidirectional_walker_v0", goals_model()),
}


def cell(v):
    return repr(float(v))


def in_fresh_process(work):
    """`work()`'s result (JSON), computed in a forked child: EvoGym 2.0.0's simulator
    segfaults building a second Traverser-v0 in a process whose first one ran an episode,
    so every body's episode runs in a process of its own (the results do not change)."""
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read_end)
        status = 1
        try:
            with os.fdopen(write_end, "w") as out:
                json.dump(work(), out)
            status = 0
        finally:
            os._exit(status)
    os.close(write_end)
    with os.fdopen(read_end) as result:
        text = result.read()
    _, status = os.waitpid(pid, 0)
    if status != 0 or not text:
        sys.exit(f"the measuring process failed (wait status {status})")
    return json.loads(text)


def measure_body(env_id, prefix, model, name, structure, connections, info):
    """One body's episode of `env_id`: writes its CSV, returns its summary."""
    # Catcher-v0 places its package, BidirectionalWalker-v0 draws its goals with Python's
    # `random`, at `gym.make` and again at `reset`: seeded here, so that their episodes are
    # the same on every run.
    random.seed(RANDOM_SEEDS[name])
    env = gym.make(env_id, body=structure, connections=connections)
    low, high = env.action_space.low, env.action_space.high
    n = env.action_space.shape[0]
    obs, reset_info = env.reset(seed=RESET_SEED)
    EPISODE["env"] = env.unwrapped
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
    with open(reference_path(f"{prefix}_{name}.csv"), "w", newline="") as f:
        f.write("\r\n".join(",".join(r) for r in [header] + rows) + "\r\n")
    unwrapped = env.unwrapped
    summary = {
        **info,
        "structure_row0_top": np.asarray(structure).astype(int).tolist(),
        "structure_dtype": str(np.asarray(structure).dtype),
        "connections": np.asarray(connections).astype(int).tolist(),
        "connections_count": int(np.asarray(connections).shape[1]),
        "connections_same_pairs_as_full_connectivity": pairs(connections)
            == pairs(evogym.get_full_connectivity(np.asarray(structure))),
        "action_seed": ACTION_SEEDS[name],
        "python_random_seed": RANDOM_SEEDS[name],
        "python_random_draw": "random.seed(python_random_seed) just before gym.make",
        "package_offset": ([unwrapped.offsetx, unwrapped.offsety]
                           if hasattr(unwrapped, "offsetx") else None),
        "goals": ([g.x_goal for g in unwrapped.goals] if hasattr(unwrapped, "goals") else None),
        "action_draw": f"numpy.random.default_rng({ACTION_SEEDS[name]}).uniform(low, high) once per step",
        "actions_file": f"{prefix}_{name}.csv",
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
    return summary


def measure(env_id, prefix, model):
    summary = {
        "evogym": "2.0.0 (simulator 2.2.5)",
        "gymnasium": gym.__version__,
        "numpy": np.__version__,
        "env_id": env_id,
        "reset_seed": RESET_SEED,
        "bodies": {},
    }
    for name, structure, connections, info in bodies():
        summary["bodies"][name] = in_fresh_process(
            lambda: measure_body(env_id, prefix, model, name, structure, connections, info))

    with open(reference_path(f"{prefix}_bodies.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.write("\n")
    print(json.dumps({k: {kk: vv for kk, vv in v.items() if kk not in ("structure_row0_top", "connections")}
                        for k, v in summary["bodies"].items()}, indent=1))


# Optional arguments: the environments to measure (default: all of ENVS).
for env_id in sys.argv[1:] or list(ENVS):
    if env_id not in ENVS:
        sys.exit(f"unknown environment {env_id!r}; measured here: {', '.join(ENVS)}")
    prefix, model = ENVS[env_id]
    measure(env_id, prefix, model)

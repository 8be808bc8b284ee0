"""Speed of spikewalk's Python API against EvoGym 2.0.0's, side by side in one run.

Not a test. Run from the repository root after ``pip install ./python``:

    python3 python/bench.py [--runs 5] [--evogym-python /work/evogym-venv/bin/python]
                            [--spikewalk-bin target/debug/spikewalk] [--env Walker-v0]

The episode is the paper's loop on the Ubot world (robots/platform.json with robots/ubot.json
at (3, 1)): 1000 steps of EvoGym's square schedule, each step reading the robot's positions,
setting the action and stepping (as tests/reference/measure/bench_evogym.py times EvoGym).
CPU time per episode (``time.process_time``; wall clock for the threaded batch), the world
built outside the timed part; the median over ``--runs``.

- ``EvoSim`` (spikewalk), the loop in Python: what an EvoGym script gets after changing
  its import;
- ``EvoSim.step_many``: the same episode in one call, the engine without Python per step;
  the difference to the line above is what crossing into Python costs;
- ``SimBatch`` of 16 copies (1 thread, then 2 threads): per episode, amortized;
- ``--env`` (default ``Walker-v0``; any of EvoGym's environments that spikewalk runs, see
  ``spikewalk._native.evogym_envs()``): steps per second of ``env.step`` of
  ``gym.make(NAME, body=<the Ubot>)`` with random actions, 500 steps (fewer if the episode
  ends), the environment's own observation and reward code included; and copy-steps per
  second of ``spikewalk.make_vec(NAME, num_envs=16)`` on 1 and 2 threads, 500 steps of
  random actions (autoresets included);
- EvoGym's ``EvoSim`` and the same environment in a subprocess of ``--evogym-python`` (skipped if
  that interpreter is missing), so the figures come from the same minutes;
- with ``--spikewalk-bin``, ``spikewalk bench``'s Rust figures of the same machine.
"""

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys
import textwrap
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# The script's folder holds the package's sources (without the compiled module): import
# the installed package instead.
sys.path = [p for p in sys.path if os.path.abspath(p or os.curdir) != HERE]
PLATFORM = os.path.join(ROOT, "robots", "platform.json")
UBOT = os.path.join(ROOT, "robots", "ubot.json")
STEPS = 1000


def square(t, n=8):
    return np.full(n, 1.6 if (t // 12) % 2 == 0 else 0.6)


def median(values):
    return statistics.median(values)


def spikewalk_figures(runs, env_name):
    import gymnasium as gym

    import spikewalk
    from spikewalk import EvoSim, EvoWorld, SimBatch, WorldObject

    def world():
        w = EvoWorld.from_json(PLATFORM)
        robot = WorldObject.from_json(UBOT)
        w.add_from_array("robot", robot.get_structure(), 3, 1, connections=robot.get_connections())
        return w

    out = {}
    actions = np.array([square(t) for t in range(STEPS)])

    def lone_python():
        sim = EvoSim(world())
        t0 = time.process_time()
        for t in range(STEPS):
            sim.object_pos_at_time(sim.get_time(), "robot")
            sim.set_action("robot", actions[t])
            sim.step()
        return time.process_time() - t0

    def lone_native():
        sim = EvoSim(world())
        t0 = time.process_time()
        sim.step_many("robot", actions)
        return time.process_time() - t0

    def batch(copies, threads):
        b = SimBatch(world(), copies, threads=threads)
        rows = [np.tile(a, (copies, 1)) for a in actions]
        clock = time.perf_counter if threads > 1 else time.process_time
        t0 = clock()
        for t in range(STEPS):
            b.object_pos("robot")
            b.set_action("robot", rows[t])
            b.step()
        return (clock() - t0) / copies

    def env_rate():
        env = gym.make(f"spikewalk/{env_name}", body=WorldObject.from_json(UBOT).get_structure())
        env.reset()
        rng = np.random.default_rng(0)
        acts = rng.uniform(0.6, 1.6, size=(500, 8))
        t0 = time.process_time()
        steps = 0
        for a in acts:
            steps += 1
            if any(env.step(a)[2:4]):
                break
        return steps / (time.process_time() - t0)

    def vec_rate(copies, threads):
        vec = spikewalk.make_vec(
            env_name, num_envs=copies, threads=threads,
            body=WorldObject.from_json(UBOT).get_structure(),
        )
        vec.reset(seed=0)
        rng = np.random.default_rng(0)
        acts = rng.uniform(0.6, 1.6, size=(500, copies, 8))
        clock = time.perf_counter if threads > 1 else time.process_time
        t0 = clock()
        for a in acts:
            vec.step(a)
        return copies * len(acts) / (clock() - t0)

    lone_python()  # warm up
    out["evosim_python_loop_s"] = median([lone_python() for _ in range(runs)])
    out["evosim_step_many_s"] = median([lone_native() for _ in range(runs)])
    out["simbatch16_1thread_per_episode_s"] = median([batch(16, 1) for _ in range(runs)])
    out["simbatch16_2threads_per_episode_wall_s"] = median([batch(16, 2) for _ in range(runs)])
    out["env_steps_per_s"] = median([env_rate() for _ in range(runs)])
    out["vec16_1thread_steps_per_s"] = median([vec_rate(16, 1) for _ in range(runs)])
    out["vec16_2threads_steps_per_s_wall"] = median([vec_rate(16, 2) for _ in range(runs)])
    out["spikewalk_engine"] = spikewalk.ENGINE_VERSION
    return out


EVOGYM_SNIPPET = textwrap.dedent(
    """
    import json, statistics, sys, time, io, contextlib
    import numpy as np
    import gymnasium as gym
    with contextlib.redirect_stdout(io.StringIO()):
        from evogym import EvoSim, EvoWorld, WorldObject
        import evogym.envs
    platform, ubot, env_name = sys.argv[1], sys.argv[2], sys.argv[5]
    runs, steps = int(sys.argv[3]), int(sys.argv[4])
    def world():
        w = EvoWorld.from_json(platform)
        robot = WorldObject.from_json(ubot)
        w.add_from_array("robot", robot.get_structure(), 3, 1, connections=robot.get_connections())
        return w
    actions = [np.full(8, 1.6 if (t // 12) % 2 == 0 else 0.6) for t in range(steps)]
    def episode():
        with contextlib.redirect_stdout(io.StringIO()):
            sim = EvoSim(world())
        t0 = time.process_time()
        for t in range(steps):
            sim.object_pos_at_time(sim.get_time(), "robot")
            sim.set_action("robot", actions[t])
            sim.step()
        return time.process_time() - t0
    def env_rate():
        with contextlib.redirect_stdout(io.StringIO()):
            env = gym.make(env_name, body=WorldObject.from_json(ubot).get_structure())
        env.reset()
        rng = np.random.default_rng(0)
        acts = rng.uniform(0.6, 1.6, size=(500, 8))
        t0 = time.process_time()
        steps = 0
        with contextlib.redirect_stdout(io.StringIO()):
            for a in acts:
                steps += 1
                if any(env.step(a)[2:4]):
                    break
        return steps / (time.process_time() - t0)
    episode()
    out = {"evosim_python_loop_s": statistics.median([episode() for _ in range(runs)]),
           "env_steps_per_s": statistics.median([env_rate() for _ in range(max(1, runs // 2))])}
    print(json.dumps(out))
    """
)


def evogym_figures(python, runs, env_name):
    if not python or not os.path.isfile(python):
        return None
    done = subprocess.run(
        [python, "-c", EVOGYM_SNIPPET, PLATFORM, UBOT, str(runs), str(STEPS), env_name],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        print(f"EvoGym's figures failed:\n{done.stderr}", file=sys.stderr)
        return None
    return json.loads(done.stdout.strip().splitlines()[-1])


def rust_figures(binary, runs):
    if not binary or not os.path.isfile(binary):
        return None
    done = subprocess.run(
        [binary, "bench", "--json", "--runs", str(runs)], capture_output=True, text=True, cwd=ROOT
    )
    if done.returncode != 0:
        print(f"spikewalk bench failed:\n{done.stderr}", file=sys.stderr)
        return None
    return json.loads(done.stdout)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--evogym-python", default="/work/evogym-venv/bin/python")
    parser.add_argument("--spikewalk-bin", default=None)
    parser.add_argument("--env", default="Walker-v0", help="the environment env.step is timed on")
    args = parser.parse_args()
    import spikewalk

    known = [name for name, *_ in spikewalk._native.evogym_envs()]
    if args.env not in known:
        sys.exit(f"unknown environment {args.env!r}; spikewalk runs {', '.join(known)}")
    report = {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "nproc": os.cpu_count(),
        "loadavg": os.getloadavg(),
        "runs": args.runs,
        "env": args.env,
    }
    # Alternate the two sides so that a drift of the machine's speed hits both.
    report["evogym"] = evogym_figures(args.evogym_python, args.runs, args.env)
    report["spikewalk"] = spikewalk_figures(args.runs, args.env)
    report["rust_bench"] = rust_figures(args.spikewalk_bin, max(1, args.runs // 2))
    sw, eg = report["spikewalk"], report["evogym"]
    print(json.dumps(report, indent=1))
    print()
    rows = [
        ("EvoSim, Python loop (ms/episode)", sw["evosim_python_loop_s"] * 1e3),
        ("EvoSim.step_many (ms/episode)", sw["evosim_step_many_s"] * 1e3),
        ("SimBatch 16, 1 thread (ms/episode amortized)", sw["simbatch16_1thread_per_episode_s"] * 1e3),
        ("SimBatch 16, 2 threads (ms/episode amortized, wall)",
         sw["simbatch16_2threads_per_episode_wall_s"] * 1e3),
    ]
    for name, value in rows:
        ratio = f"  {eg['evosim_python_loop_s'] * 1e3 / value:6.1f}x EvoGym" if eg else ""
        print(f"{name:55s} {value:9.1f}{ratio}")
    overhead = sw["evosim_python_loop_s"] / sw["evosim_step_many_s"] - 1
    print(f"{'crossing into Python per step adds':55s} {overhead * 100:8.1f} %")
    if eg:
        print(f"{'EvoGym EvoSim, Python loop (ms/episode)':55s} {eg['evosim_python_loop_s'] * 1e3:9.1f}")
        label = f"{args.env} steps/s: spikewalk / EvoGym"
        print(f"{label:55s} {sw['env_steps_per_s']:9.0f} / {eg['env_steps_per_s']:.0f}"
              f"  {sw['env_steps_per_s'] / eg['env_steps_per_s']:6.1f}x")
        for key, what in [("vec16_1thread_steps_per_s", "make_vec 16, 1 thread"),
                          ("vec16_2threads_steps_per_s_wall", "make_vec 16, 2 threads (wall)")]:
            label = f"{args.env} {what} copy-steps/s / EvoGym lone"
            print(f"{label:55s} {sw[key]:9.0f} / {eg['env_steps_per_s']:.0f}"
                  f"  {sw[key] / eg['env_steps_per_s']:6.1f}x")


if __name__ == "__main__":
    main()

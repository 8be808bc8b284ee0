"""spikewalk.make_vec: copies of EvoGym's environments stepped together, each copy bit for
bit a lone environment (the recorded EvoGym episodes, lone environments under the same
actions, across autoresets), seeded copies drawing as lone environments after
random.seed(seed + i), and bad input refused."""

import random

import gymnasium as gym
import numpy as np
import pytest

import spikewalk  # noqa: F401 - registers the environments
from spikewalk.vector import make_vec

from conftest import read_json, read_rows

WALKER = read_json("walker_v0_bodies.json")["bodies"]["ubot"]


def ubot():
    return np.array(WALKER["structure_row0_top"]), np.array(WALKER["connections"])


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("threads", [1, 2])
def test_copy_zero_of_a_vector_replays_evogyms_walker_episode_bit_for_bit(threads):
    spec = WALKER
    body, connections = ubot()
    header, rows = read_rows(spec["actions_file"])
    k = sum(1 for h in header if h.startswith("a"))
    obs_cols = [i for i, h in enumerate(header) if h.startswith("o")]
    reward_col = header.index("reward")
    vec = make_vec("Walker-v0", num_envs=3, threads=threads, body=body, connections=connections)
    observations, _ = vec.reset(seed=42)
    expected = lambda row: np.array([float(row[i]) for i in obs_cols])  # noqa: E731
    for copy in range(3):
        assert (bits(observations[copy]) == bits(expected(rows[0]))).all()
    rng = np.random.default_rng(1)
    for row in rows[1:]:
        actions = rng.uniform(0.6, 1.6, size=(3, k))
        actions[0] = [float(v) for v in row[1 : 1 + k]]
        observations, rewards, terminated, truncated, _ = vec.step(actions)
        assert (bits(observations[0]) == bits(expected(row))).all(), row[0]
        assert bits(rewards[0]) == bits(float(row[reward_col]))
        assert int(terminated[0]) == int(row[reward_col + 1])
        assert int(truncated[0]) == int(row[reward_col + 2])
    assert truncated.all()


@pytest.mark.parametrize(
    "name", ["Flipper-v0", "Traverser-v0", "Catcher-v0", "BidirectionalWalker-v0"]
)
def test_every_copy_equals_a_lone_environment_across_autoresets(name):
    body, connections = ubot()
    copies = 3
    steps = gym.spec(f"spikewalk/{name}").max_episode_steps + 50
    vec = make_vec(name, num_envs=copies, threads=2, body=body, connections=connections)
    observations, _ = vec.reset(seed=7)
    # Copy i is a lone environment after random.seed(7 + i), with Python's generator in
    # that environment's own sequence at each of its resets.
    lone, states = [], []
    for i in range(copies):
        random.seed(7 + i)
        env = gym.make(f"spikewalk/{name}", body=body, connections=connections)
        first, _ = env.reset()
        assert (bits(first) == bits(observations[i])).all(), (name, i)
        lone.append(env)
        states.append(random.getstate())
    rng = np.random.default_rng(3)
    done = [False] * copies
    autoresets = 0
    for t in range(steps):
        actions = rng.uniform(0.6, 1.6, size=(copies, vec.single_action_space.shape[0]))
        observations, rewards, terminated, truncated, _ = vec.step(actions)
        for i, env in enumerate(lone):
            if done[i]:
                # gymnasium's NEXT_STEP: this step starts the copy's next episode.
                random.setstate(states[i])
                expected, reward, term, trunc = env.reset()[0], 0.0, False, False
                states[i] = random.getstate()
                autoresets += 1
            else:
                expected, reward, term, trunc, _ = env.step(actions[i])
            assert (bits(observations[i]) == bits(expected)).all(), (name, i, t)
            assert bits(rewards[i]) == bits(reward), (name, i, t)
            assert (bool(terminated[i]), bool(truncated[i])) == (term, trunc), (name, i, t)
            done[i] = term or trunc
    assert autoresets >= copies  # every copy went past its episode's step limit


def test_copies_on_one_world_share_lockstep_batches_and_random_worlds_run_alone():
    body, connections = ubot()
    walker = make_vec("Walker-v0", num_envs=6, threads=2, body=body, connections=connections)
    assert walker.batches < 6 and walker.threads == 2
    catcher = make_vec("Catcher-v0", num_envs=4, body=body, connections=connections)
    assert catcher.batches == 4
    walker2 = make_vec("BidirectionalWalker-v0", num_envs=3, body=body)
    walker2.reset(seed=11)
    for i, goals in enumerate(walker2.goals):
        random.seed(11 + i)
        env = gym.make("spikewalk/BidirectionalWalker-v0", body=body)
        env.reset()
        assert env.unwrapped.goals == goals


def test_bad_vector_input_is_refused_with_a_one_line_error():
    body, connections = ubot()
    with pytest.raises(ValueError, match="unknown task 'Walker-v9'"):
        make_vec("Walker-v9", num_envs=2, body=body)
    with pytest.raises(ValueError, match="num_envs must be a whole number of at least 1"):
        make_vec("Walker-v0", num_envs=0, body=body)
    with pytest.raises(ValueError, match="threads must be a whole number of at least 1"):
        make_vec("Walker-v0", num_envs=2, threads=0, body=body)
    vec = make_vec("spikewalk/Walker-v0", num_envs=2, body=body, connections=connections)
    vec.reset()
    with pytest.raises(ValueError, match=r"expected actions of shape \(2, 8\)"):
        vec.step(np.ones((2, 7)))
    actions = np.ones((2, 8))
    actions[1, 3] = np.nan
    with pytest.raises(ValueError, match="action value 3 for copy 1 is NaN; actions must be finite"):
        vec.step(actions)

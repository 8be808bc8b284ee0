"""``spikewalk.make_vec``: N copies of one of EvoGym's environments as a gymnasium vector
environment, stepped together by the engine without the GIL, each copy bit for bit a lone
``gym.make("spikewalk/<Name>")`` under the same actions.

How the copies are batched: an environment that draws nothing at random has one world for
every copy, so the copies run in the engine's lockstep batches (several copies advanced by
one pass over the world's springs), the batches in parallel on ``threads`` threads. Catcher-v0
(its package's place) and BidirectionalWalker-v0 (its goals) draw their own for every copy
and every episode, so their copies cannot share one world or task: each runs alone, the
copies in parallel.

Random draws: as EvoGym's environments, the copies draw from Python's ``random``. Unseeded,
the copies draw from the global generator in copy order, as N lone environments made one
after another would. ``reset(seed=S)`` gives copy ``i`` a generator of its own seeded with
``S + i`` (gymnasium's convention for vectors): its episodes are then those of a lone
environment after ``random.seed(S + i)``, ``gym.make`` and ``reset()``, and its next ones,
after autoresets, those of that environment's next resets.

Autoreset follows gymnasium's default (``NEXT_STEP``): the ``step`` after a copy's episode
ended starts its next episode instead, returning that episode's first observation with
reward 0 and both flags false.
"""

from __future__ import annotations

import random
from typing import Any, Dict, Optional

import gymnasium as gym
import numpy as np
from gymnasium.vector.utils import batch_space

from . import _native
from .envs import _SUITE, EvoGymTaskEnv

try:  # gymnasium >= 1.1 names the autoreset modes
    from gymnasium.vector import AutoresetMode

    _NEXT_STEP: Any = AutoresetMode.NEXT_STEP
except ImportError:  # pragma: no cover - gymnasium 1.0 has only NEXT_STEP, unnamed
    _NEXT_STEP = "next_step"


class EvoGymVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` copies of EvoGym's environment ``task`` (see the module documentation),
    the robot ``body`` with ``connections`` in each, stepped on ``threads`` threads."""

    metadata: Dict[str, Any] = {"autoreset_mode": _NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        task: str,
        num_envs: int,
        body: np.ndarray,
        connections: Optional[np.ndarray] = None,
        threads: int = 1,
    ) -> None:
        if task not in _SUITE:
            raise ValueError(f"unknown task {task!r}; the known ones are {', '.join(_SUITE)}")
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a whole number of at least 1, not {num_envs!r}")
        if not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ValueError(f"threads must be a whole number of at least 1, not {threads!r}")
        self._task = task
        self._draws = _SUITE[task][4]
        self.num_envs = int(num_envs)
        if self._draws is None:
            # One world for every copy: the copies share it in lockstep batches.
            self._copies = [EvoGymTaskEnv(body, connections, task=task)]
            sims = [self._copies[0].sim._sim] * self.num_envs
            goals = None
        else:
            # Each copy draws its own world or goals, as a lone environment made now would.
            self._copies = [
                EvoGymTaskEnv(body, connections, task=task) for _ in range(self.num_envs)
            ]
            sims = [copy.sim._sim for copy in self._copies]
            goals = [copy.goals for copy in self._copies] if self._draws[0] == "goals" else None
        self._native = _native.VecEnv(task, sims, goals, threads)
        self.single_action_space = self._copies[0].action_space
        self.single_observation_space = self._copies[0].observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.spec = None
        self._pending = np.zeros(self.num_envs, dtype=bool)

    @property
    def threads(self) -> int:
        """Threads the copies are stepped on (at most the cores and the copies)."""
        return self._native.threads

    @property
    def batches(self) -> int:
        """Number of lockstep batches the copies run in."""
        return self._native.batches

    @property
    def goals(self) -> Optional[list]:
        """Each copy's goals in its current episode (BidirectionalWalker-v0), else None."""
        if self._draws is None or self._draws[0] != "goals":
            return None
        return [copy.goals for copy in self._copies]

    def _redraw(self, i: int) -> None:
        """Copy ``i``'s next episode draws its world or goals, as a lone ``reset`` does."""
        copy = self._copies[i]
        if self._draws[0] == "offset":
            copy._build_world()
            self._native.replace(i, copy.sim._sim, None)
        else:
            copy.goals = copy._draw_goals()
            self._native.replace(i, copy.sim._sim, copy.goals)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        if self._draws is not None:
            for i, copy in enumerate(self._copies):
                if seed is not None:
                    # As a lone environment after random.seed(seed + i): the draw of its
                    # gym.make, then the one of its reset.
                    copy._random = random.Random(seed + i)
                    copy._build_world()
                    copy._draw_goals()
                self._redraw(i)
        self._native.reset()
        self._pending[:] = False
        return self._native.observe(), {}

    def step(self, actions):
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != (self.num_envs, self.single_action_space.shape[0]):
            raise ValueError(
                f"expected actions of shape {(self.num_envs, self.single_action_space.shape[0])}"
                f" but got {actions.shape}"
            )
        reset = self._pending.copy()
        if self._draws is not None:
            for i in np.flatnonzero(reset):
                self._redraw(int(i))
        rewards, terminated, truncated, unstable = self._native.step(actions, reset)
        if unstable.any():
            # EvoGym's environment says so on stdout, once per copy.
            for _ in range(int(unstable.sum())):
                print("SIMULATION UNSTABLE... TERMINATING")
        self._pending = terminated | truncated
        return self._native.observe(), rewards, terminated, truncated, {}

    def close_extras(self, **kwargs: Any) -> None:
        self._copies = []


def make_vec(
    name: str,
    num_envs: int = 1,
    threads: int = 1,
    *,
    body: np.ndarray,
    connections: Optional[np.ndarray] = None,
) -> EvoGymVectorEnv:
    """``num_envs`` copies of EvoGym's environment ``name`` (``"Walker-v0"``, or
    ``"spikewalk/Walker-v0"``) with the robot ``body`` and ``connections``, as a gymnasium
    vector environment stepped on ``threads`` threads (see :mod:`spikewalk.vector`)."""
    if name.startswith("spikewalk/"):
        name = name[len("spikewalk/") :]
    return EvoGymVectorEnv(name, num_envs, body, connections, threads)

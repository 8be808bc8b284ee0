"""gymnasium environments on spikewalk's engine, one physics step per ``env.step``.

- ``spikewalk/Walker-v0``: EvoGym 2.0's ``Walker-v0`` (a robot on a flat 100-voxel ground;
  observation: centre-of-mass velocity and point positions relative to the centre of mass;
  reward: forward motion of the centre of mass), equal to EvoGym's environment to the bit.
- ``spikewalk/UbotPlatform-v0``: the paper's task, the Ubot on the platform: observation =
  the spiking controllers' raw telemetry (per actuator, as the preset's ``snn_input`` says),
  action = actuator targets (clipped to [0.6, 1.6]), reward = forward displacement of the
  robot's mean x per step (voxels); the episode has the preset's length (1000 steps).
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native
from .sim import EvoSim, _action_array
from .world import EvoWorld, WorldObject

__all__ = ["WalkerEnv", "UbotPlatformEnv", "register_envs"]

def _data(name: str) -> str:
    from . import data_path

    return data_path(name)


class WalkerEnv(gym.Env):
    """EvoGym's ``Walker-v0`` (``evogym.envs.walk:WalkingFlat``): the robot ``body`` (a
    structure array, row 0 at the top) with ``connections`` (default: all side-by-side
    voxels) at voxel (1, 1) on a ground of 100 fixed voxels.

    The engine's ``Walker-v0`` task runs it, on the episode stepper every spikewalk episode
    runs on, equal to EvoGym's environment to the bit. Units follow EvoGym's benchmark
    environments: positions and velocities in internal units (voxel units times 0.1).
    ``step`` clips the action to [0.6, 1.6]; the reward is the x displacement of the mean
    point, minus 3 when the self-collision test fires (which ends the episode), plus 1 (and
    the episode ends) once the mean x passes 99 voxels. Registered with gymnasium's 500-step
    time limit. ``sim`` is the ``EvoSim`` the environment steps.
    """

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(self, body: np.ndarray, connections: Optional[np.ndarray] = None) -> None:
        super().__init__()
        self.world = EvoWorld.from_json(_data("Walker-v0.json"))
        self.world.add_from_array("robot", body, 1, 1, connections=connections)
        self._sim = EvoSim(self.world)
        self._env = _native.Env.walker(self._sim._sim)
        self.action_space = spaces.Box(
            low=0.6, high=1.6, shape=(self._env.action_size,), dtype=np.float64
        )
        self.observation_space = spaces.Box(
            low=-100.0, high=100.0, shape=(self._env.observation_size,), dtype=np.float64
        )

    @property
    def sim(self) -> EvoSim:
        return self._sim

    def step(self, action):
        observation, reward, terminated, truncated, unstable = self._env.step(_action(action))
        if unstable:
            # EvoGym's environment says so on stdout too.
            print("SIMULATION UNSTABLE... TERMINATING")
        return observation, reward, terminated, truncated, {}

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        # The environment has no randomness; seeding gymnasium's generator (which EvoGym
        # skips) changes nothing but lets gymnasium's checker pass.
        super().reset(seed=seed)
        return self._env.reset(), {}


class UbotPlatformEnv(gym.Env):
    """The paper's task: the preset's robot (the Ubot) on its world (the platform) at its
    placement, stepped one physics step per ``step`` by the engine's ``UbotPlatform-v0``
    task, the one ``spikewalk evolve`` scores its controllers with.

    Observation: the raw telemetry the spiking controllers read, per actuator in action
    order (``corners``: distances of the actuator's centre to the robot's top-left and
    bottom-right points; ``all_dist``: to every other actuator's centre), voxel units.
    Action: one target per actuator, clipped to [0.6, 1.6] as the paper's loop does.
    Reward: the step's change of the robot's mean x (voxels); ``info["displacement"]`` is
    the episode's displacement so far, as the fitness (100 minus it) counts it. The episode
    is truncated after the preset's steps and terminated if a position becomes NaN or
    infinite.
    """

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(self, preset: str = "paper") -> None:
        super().__init__()
        self._env = _native.Env.platform(preset)
        self.action_space = spaces.Box(
            low=0.6, high=1.6, shape=(self._env.action_size,), dtype=np.float64
        )
        self.observation_space = spaces.Box(
            low=0.0, high=1000.0, shape=(self._env.observation_size,), dtype=np.float64
        )
        self.max_steps = self._env.max_steps

    def step(self, action):
        observation, reward, terminated, truncated, collided = self._env.step(_action(action))
        info = {"displacement": self._env.displacement(), "self_collision": collided}
        return observation, float(reward), terminated, truncated, info

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        return self._env.reset(), {"displacement": 0.0}

    def robot_positions(self) -> np.ndarray:
        """The robot's points now, (2, n), voxel units."""
        return self._env.robot_positions()


def _action(action) -> np.ndarray:
    return _action_array(action)


def register_envs() -> None:
    """Registers the environments with gymnasium (done on ``import spikewalk``)."""
    registered = gym.envs.registry
    if "spikewalk/Walker-v0" not in registered:
        gym.register(
            id="spikewalk/Walker-v0",
            entry_point="spikewalk.envs:WalkerEnv",
            max_episode_steps=500,
        )
    if "spikewalk/UbotPlatform-v0" not in registered:
        gym.register(id="spikewalk/UbotPlatform-v0", entry_point="spikewalk.envs:UbotPlatformEnv")


def ubot_structure():
    """The Ubot's structure and connections (from the shipped ``ubot.json``)."""
    robot = WorldObject.from_json(_data("ubot.json"))
    return robot.get_structure(), robot.get_connections()

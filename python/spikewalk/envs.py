"""gymnasium environments on spikewalk's engine, one physics step per ``env.step``.

- ``spikewalk/Walker-v0``: EvoGym 2.0's ``Walker-v0`` (a robot on a flat 100-voxel ground;
  observation: centre-of-mass velocity and point positions relative to the centre of mass;
  reward: forward motion of the centre of mass), equal to EvoGym's environment to the bit.
- ``spikewalk/BridgeWalker-v0``: EvoGym 2.0's ``BridgeWalker-v0`` (a robot on a soft bridge
  whose ends are fixed; the observation adds the robot's orientation after its velocity; the
  goal is 60 voxels instead of 99), equal to EvoGym's environment to the bit.
- ``spikewalk/CaveCrawler-v0``: EvoGym 2.0's crawl through a cave of soft and fixed voxels
  (a robot at (1, 2); observation as ``Walker-v0``'s plus the cave's floor and ceiling seen 5
  voxel columns to each side, where the cave's points are at that step; goal 69 voxels), equal
  to EvoGym's environment to the bit; made by ``EvoGymTaskEnv`` itself.
- ``spikewalk/Jumper-v0``: EvoGym 2.0's ``Jumper-v0`` (a robot at (32, 1) on a flat ground;
  observation as ``Walker-v0``'s plus the floor seen 2 voxel columns to each side of the
  centre of mass; reward: 10 times the rise of the centre of mass minus 5 times its sideways
  drift), equal to EvoGym's environment to the bit; made by ``EvoGymTaskEnv`` itself.
- ``spikewalk/Balancer-v0``: EvoGym 2.0's ``Balancer-v0`` (a robot at (15, 3) on top of a
  thin pole; observation: the robot's orientation, then point positions relative to the
  centre of mass; reward: how much closer the centre of mass came to (17, 5) voxels in x and
  in y), equal to EvoGym's environment to the bit.
- ``spikewalk/Balancer-v1``: EvoGym 2.0's ``Balancer-v1`` (the robot at (10, 1) beside the
  pole, to jump onto it; the target is (17.5, 6)), equal to EvoGym's environment to the bit.
- ``spikewalk/UpStepper-v0``, ``DownStepper-v0``, ``ObstacleTraverser-v0``, ``-v1``,
  ``Hurdler-v0``, ``GapJumper-v0``, ``PlatformJumper-v0``: EvoGym 2.0's traversals of fixed
  terrain (observation: velocity, orientation, relative positions, the floor 5 columns to each
  side; reward: forward motion, +2 at the goal, -3 for falling or turning over, each of which
  ends the episode, as each environment has them), equal to EvoGym's to the bit; made by
  ``EvoGymTaskEnv`` itself.
- ``spikewalk/Lifter-v0``, ``Carrier-v0``, ``Carrier-v1``, ``Pusher-v0``, ``Pusher-v1``,
  ``Thrower-v0``: EvoGym 2.0's tasks of lifting, carrying, pushing or throwing a package (observation: the robot's velocity, the package's position
  relative to the robot and its velocity, then the robot's relative positions; reward as each
  environment has it), equal to EvoGym's to the bit; made by ``EvoGymTaskEnv`` itself.
- ``spikewalk/BeamToppler-v0``, ``BeamSlider-v0``: EvoGym 2.0's beam tasks (observation: the
  beam's position relative to the robot, both velocities, the beam's orientation, the robot's
  relative positions), equal to EvoGym's to the bit; made by ``EvoGymTaskEnv`` itself.
- ``spikewalk/AreaMaximizer-v0``, ``AreaMinimizer-v0``, ``WingspanMazimizer-v0`` (EvoGym's
  spelling), ``HeightMaximizer-v0``: EvoGym 2.0's shape-change tasks (a robot at (7, 1) on a
  flat ground; observation: point positions relative to the centre of mass; reward: the
  growth, or for ``AreaMinimizer-v0`` the shrinking, of the convex hull's area times 10, of
  the width or of the height), equal to EvoGym's environments to the bit; made by
  ``EvoGymTaskEnv`` itself (``task=`` the name, which the registration passes).
- ``spikewalk/Climber-v0``, ``spikewalk/Climber-v1``: EvoGym 2.0's climbs (a robot at (1, 1)
  in a vertical shaft, rigid or with soft walls; observation and reward as ``Walker-v0``'s,
  upwards: the reward is the centre of mass's rise, the goal a height of 86 or 65 voxels),
  equal to EvoGym's environments to the bit.
- ``spikewalk/Climber-v2``: EvoGym 2.0's climb through a winding pipe (observation:
  velocity, orientation, relative positions, the ceiling 3 columns to each side; reward: the
  rise plus 0.2 times the move right), equal to EvoGym's to the bit; made by
  ``EvoGymTaskEnv`` itself.
- ``spikewalk/Flipper-v0``: EvoGym 2.0's flips (a robot at (60, 1) on a flat ground;
  observation: orientation, relative positions; reward: the counter-clockwise turn, the
  orientation unwrapped by the flips counted so far; the episode ends when the centre of mass
  passes x = 0.1), equal to EvoGym's to the bit; made by ``EvoGymTaskEnv`` itself.
- ``spikewalk/Traverser-v0``: EvoGym 2.0's walk over a soup of 27 free rigid blocks (a
  robot at (1, 9); observation as the traversals', the floor seen over the ground and the
  blocks where they are at that step; goal 59 voxels), equal to EvoGym's to the bit; made by
  ``EvoGymTaskEnv`` itself.
- ``spikewalk/Catcher-v0``: EvoGym 2.0's catch (a robot at (22, 1) on ``Walker-v0``'s
  ground, a package falling from above onto two pegs, all three moved by an offset drawn
  from Python's ``random`` at ``gym.make`` and at every ``reset``, as EvoGym draws it;
  observation as the beam tasks' with the package for the beam; reward: staying under the
  package, and its fall once below 5 voxels), equal to EvoGym's to the bit after the same
  ``random.seed``; made by ``EvoGymTaskEnv`` itself.
- ``spikewalk/BidirectionalWalker-v0``: EvoGym 2.0's walk to goals left and right (a
  robot at (33, 1) on a flat ground; the goals drawn from Python's ``random`` at
  ``gym.make`` and at every ``reset``, as EvoGym draws them, and kept in ``env.goals``;
  observation: velocity, relative positions, the goal's index, its x and its distance in x;
  reward: coming closer to the goal, plus 1 once the last is reached), equal to EvoGym's to
  the bit after the same ``random.seed``; made by ``EvoGymTaskEnv`` itself.
- ``spikewalk/UbotPlatform-v0``: the paper's task, the Ubot on the platform: observation =
  the spiking controllers' raw telemetry (per actuator, as the preset's ``snn_input`` says),
  action = actuator targets (clipped to [0.6, 1.6]), reward = forward displacement of the
  robot's mean x per step (voxels); the episode has the preset's length (1000 steps).
"""

from __future__ import annotations

import random

from typing import Any, Dict, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native
from .base import BenchmarkBase, EvoGymBase
from .sim import EvoSim, _action_array
from .world import EvoWorld, WorldObject

__all__ = [
    "EvoGymBase",
    "BenchmarkBase",
    "EvoGymTaskEnv",
    "WalkerEnv",
    "BridgeWalkerEnv",
    "BalancerEnv",
    "BalancerJumpEnv",
    "ClimberEnv",
    "SoftClimberEnv",
    "UbotPlatformEnv",
    "register_envs",
]

def _data(name: str) -> str:
    from . import data_path

    return data_path(name)


# name -> (world file, (x, y) of the robot's placement, max_episode_steps, the objects the
# environment adds in code as (file, (x, y), name), the ranges of the random offset it moves
# them by at every reset or None), from the engine.
_SUITE = {entry[0]: entry[1:] for entry in _native.evogym_envs()}


class EvoGymTaskEnv(gym.Env):
    """One of EvoGym's environments, ``task`` (EvoGym's id, ``Walker-v0``): the robot
    ``body`` (a structure array, row 0 at the top) with ``connections`` (default: all
    side-by-side voxels) at the environment's placement on its world (EvoGym's own world
    file, shipped unchanged), stepped by the engine's task of the same name, on the episode
    stepper every spikewalk episode runs on, equal to EvoGym's environment to the bit.

    Units follow EvoGym's benchmark environments: positions and velocities in internal
    units (voxel units times 0.1). ``step`` clips the action to [0.6, 1.6]; when the
    self-collision test fires, the step loses 3 and ends the episode, and
    ``SIMULATION UNSTABLE... TERMINATING`` is printed as EvoGym does. ``sim`` is the
    ``EvoSim`` the environment steps."""

    metadata: Dict[str, Any] = {"render_modes": []}
    _TASK = ""

    def __init__(
        self,
        body: np.ndarray,
        connections: Optional[np.ndarray] = None,
        task: Optional[str] = None,
    ) -> None:
        super().__init__()
        task = task or self._TASK
        if task not in _SUITE:
            raise ValueError(
                f"unknown task {task!r}; the known ones are {', '.join(_SUITE)}"
            )
        self._task = task
        self._body, self._connections = body, connections
        self._build()
        self.action_space = spaces.Box(
            low=0.6, high=1.6, shape=(self._env.action_size,), dtype=np.float64
        )
        self.observation_space = spaces.Box(
            low=-100.0, high=100.0, shape=(self._env.observation_size,), dtype=np.float64
        )

    # Where the environment draws what EvoGym draws from Python's `random` (the `random`
    # module itself, as EvoGym; a vector's copy may have a generator of its own).
    _random: Any = random

    def _build(self) -> None:
        """The world as EvoGym's environment builds it, its simulator and the engine's task
        on it, drawing what EvoGym draws in ``__init__`` and in every ``reset``."""
        self._build_world()
        self._start_task()

    def _build_world(self) -> None:
        """The world as EvoGym's environment builds it (its world file, the robot at its
        placement, the objects it adds in code) and its simulator. An environment that moves
        its added objects by a random offset draws it here, as EvoGym's does."""
        world, at, _, added, draws = _SUITE[self._task]
        dx = dy = 0
        if draws is not None and draws[0] == "offset":
            x_low, x_high, y_low, y_high = draws[1]
            dx = self._random.randint(x_low, x_high)
            dy = self._random.randint(y_low, y_high)
        self.world = EvoWorld.from_json(_data(world))
        self.world.add_from_array("robot", self._body, *at, connections=self._connections)
        for file, (x, y), name in added:
            # As EvoGym's environment adds them: from_json, set_pos, rename, add_object.
            extra = WorldObject.from_json(_data(file))
            extra.set_pos(x + dx, y + dy)
            extra.rename(name)
            self.world.add_object(extra)
        self._sim = EvoSim(self.world)

    def _draw_goals(self) -> Optional[list]:
        """An environment that walks to goals draws them, as EvoGym's ``set_random_goals``:
        from ``start``, ``randrange(low, high)`` until the walk covers ``distance``."""
        draws = _SUITE[self._task][4]
        if draws is None or draws[0] != "goals":
            return None
        at, low, high, distance = draws[1]
        goals, covered = [], 0
        while covered < distance:
            goal = self._random.randrange(low, high)
            covered += abs(at - goal)
            at = goal
            goals.append(goal)
        return goals

    def _start_task(self) -> None:
        """The engine's task on the simulator, for goals drawn now if it walks to goals."""
        self.goals = self._draw_goals()
        self._env = _native.Env.evogym(self._task, self._sim._sim, self.goals)

    @property
    def sim(self) -> EvoSim:
        """The simulator the environment steps (a new one after every ``reset`` of an
        environment that places its objects at random, as EvoGym's)."""
        return self._sim

    def step(self, action):
        observation, reward, terminated, truncated, unstable = self._env.step(_action(action))
        if unstable:
            # EvoGym's environment says so on stdout too.
            print("SIMULATION UNSTABLE... TERMINATING")
        return observation, reward, terminated, truncated, {}

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        # `seed` seeds gymnasium's generator, which neither EvoGym's environments nor these
        # use (it lets gymnasium's checker pass). An environment that places its objects at
        # random (Catcher-v0) or draws goals (BidirectionalWalker-v0) draws again from
        # Python's `random`, as EvoGym's does: `random.seed(...)` before `gym.make` gives
        # EvoGym's episodes.
        super().reset(seed=seed)
        draws = _SUITE[self._task][4]
        if draws is not None and draws[0] == "offset":
            self._build()
        elif draws is not None:
            # The same world, new goals (EvoGym's reset resets the simulator, then draws).
            self._sim.reset()
            self._start_task()
        return self._env.reset(), {}


class WalkerEnv(EvoGymTaskEnv):
    """EvoGym's ``Walker-v0`` (``evogym.envs.walk:WalkingFlat``): the robot at voxel (1, 1)
    on a ground of 100 fixed voxels. The observation is the centre of mass's velocity, then
    every point's position relative to the centre of mass; the reward is the x displacement
    of the mean point, plus 1 (and the episode ends) once the mean x passes 99 voxels.
    Registered with gymnasium's 500-step time limit."""

    _TASK = "Walker-v0"


class BridgeWalkerEnv(EvoGymTaskEnv):
    """EvoGym's ``BridgeWalker-v0`` (``evogym.envs.walk:SoftBridge``): the robot at voxel
    (2, 5) on a soft bridge whose ends are fixed. As ``WalkerEnv``, with the robot's
    orientation (``object_orientation_at_time``, radians) after the velocity in the
    observation, and the goal at 60 voxels. Registered with gymnasium's 500-step time limit.
    """

    _TASK = "BridgeWalker-v0"


class BalancerEnv(EvoGymTaskEnv):
    """EvoGym's ``Balancer-v0`` (``evogym.envs.balance:Balance``): the robot at voxel (15, 3)
    on top of a thin pole. Observation: the robot's orientation (radians), then every
    point's position relative to the centre of mass. Reward: how much closer the centre of
    mass came to (17, 5) voxels, in x plus in y. Only the self-collision test ends an
    episode early. Registered with gymnasium's 600-step time limit."""

    _TASK = "Balancer-v0"


class BalancerJumpEnv(EvoGymTaskEnv):
    """EvoGym's ``Balancer-v1`` (``evogym.envs.balance:BalanceJump``): as ``BalancerEnv``,
    with the robot at voxel (10, 1) beside the pole, to jump onto it, and the target at
    (17.5, 6) voxels. Registered with gymnasium's 600-step time limit."""

    _TASK = "Balancer-v1"


class ClimberEnv(EvoGymTaskEnv):
    """EvoGym's ``Climber-v0`` (``evogym.envs.climb:Climb0``): the robot at voxel (1, 1) at
    the bottom of a vertical shaft of fixed voxels. As ``WalkerEnv``, upwards: the reward is
    the rise of the mean point, plus 1 (and the episode ends) once it passes a height of 86
    voxels. Registered with gymnasium's 400-step time limit."""

    _TASK = "Climber-v0"


class SoftClimberEnv(EvoGymTaskEnv):
    """EvoGym's ``Climber-v1`` (``evogym.envs.climb:Climb1``): as ``ClimberEnv`` in a shaft
    whose walls are soft, with the goal at a height of 65 voxels. Registered with
    gymnasium's 600-step time limit."""

    _TASK = "Climber-v1"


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
    classes = {cls._TASK: cls for cls in EvoGymTaskEnv.__subclasses__()}
    for name, (_, _, steps, _, draws) in _SUITE.items():
        if f"spikewalk/{name}" not in registered:
            cls = classes.get(name, EvoGymTaskEnv)
            gym.register(
                id=f"spikewalk/{name}",
                entry_point=f"spikewalk.envs:{cls.__name__}",
                kwargs={} if cls._TASK == name else {"task": name},
                max_episode_steps=steps,
                # An environment that places objects with Python's `random` is not fixed
                # by reset(seed=...): gymnasium's flag for that (EvoGym leaves it unset).
                nondeterministic=draws is not None,
            )
    if "spikewalk/UbotPlatform-v0" not in registered:
        gym.register(id="spikewalk/UbotPlatform-v0", entry_point="spikewalk.envs:UbotPlatformEnv")


def ubot_structure():
    """The Ubot's structure and connections (from the shipped ``ubot.json``)."""
    robot = WorldObject.from_json(_data("ubot.json"))
    return robot.get_structure(), robot.get_connections()

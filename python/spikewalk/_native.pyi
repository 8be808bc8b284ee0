"""Type stubs of ``spikewalk._native``, the native half of the ``spikewalk`` package (pyo3,
``python/src/``). The Python modules (``spikewalk.sim``, ``spikewalk.envs``,
``spikewalk.tasks``) wrap these classes in EvoGym's API; use those.

Positions are in voxel units, velocities in voxel units per second. Errors are Python
exceptions with the engine's message: ``ValueError`` for a bad value, ``TypeError`` for an
argument of the wrong type.
"""

from os import PathLike
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

# One object of a world: name, bottom-left voxel x and y, structure (row 0 at the top,
# EvoGym's voxel codes, float64) and connections (a 2 x k float64 array of flat indices into
# the flattened structure), as ``spikewalk.EvoWorld`` passes its objects.
_Object = Tuple[str, int, int, npt.NDArray[np.float64], npt.NDArray[np.float64]]

_Floats = npt.NDArray[np.float64]

ENGINE_VERSION: str
"""The version of the engine (``spikewalk-engine``) the module was built from."""

class Sim:
    """One world stepped by the engine (a one-lane lockstep batch), with a snapshot of every
    completed step: the native simulator behind ``spikewalk.EvoSim``."""

    def __init__(self, objects: Sequence[_Object]) -> None:
        """Builds the world from its objects."""
    def object_names(self) -> List[str]:
        """Object names in load order (robot first, then the others by name)."""
    def voxels(
        self,
    ) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Every voxel of the world: its object's load-order index, its EvoGym material code
        and its corner points (global indices into ``pos_at_time``'s columns) TL, TR, BR, BL
        as a (V, 4) array."""
    def point_count(self) -> int:
        """Number of points of the whole world."""
    def get_time(self) -> int:
        """Completed steps."""
    def get_actuator_indices(self, robot_name: str) -> npt.NDArray[np.int32]:
        """The robot's actuator voxels as flat indices of its structure (row 0 at the top),
        in action order."""
    def get_dim_action_space(self, robot_name: str) -> int:
        """Number of actuators of the robot."""
    def set_action(self, robot_name: str, action: _Floats) -> None:
        """Sets the robot's actuator targets until the next call: a contiguous 1-D float64
        array, one finite value per actuator (no clipping)."""
    def step(self) -> bool:
        """One step (30 substeps); True if the self-collision abort fired, in which case the
        time does not advance and no snapshot is taken."""
    def step_many(self, robot_name: str, actions: _Floats) -> npt.NDArray[np.bool_]:
        """``set_action(robot_name, actions[t])`` then ``step()`` for every row t of a (T, k)
        float64 array, in one call without the GIL; returns the T self-collision flags."""
    def revert(self, time: int) -> bool:
        """Goes back to the snapshot of ``time`` and forgets the later ones; False (and
        nothing changes) without one."""
    def pos_at_time(self, time: int) -> _Floats:
        """Positions of every point at ``time``, (2, N), Fortran-ordered."""
    def vel_at_time(self, time: int) -> _Floats:
        """Velocities of every point at ``time``, (2, N)."""
    def object_pos_at_time(self, time: int, object_name: str) -> _Floats:
        """Positions of one object's points at ``time``, (2, n)."""
    def object_vel_at_time(self, time: int, object_name: str) -> _Floats:
        """Velocities of one object's points at ``time``, (2, n)."""
    def object_orientation_at_time(self, time: int, object_name: str) -> float:
        """The object's rotation since time 0 at ``time``, radians in [0, 2π)."""

class SimBatch:
    """``copies`` copies of one world in the engine's lockstep batches, stepped on
    ``threads`` threads without the GIL: the native half of ``spikewalk.SimBatch``."""

    def __init__(self, objects: Sequence[_Object], copies: int, threads: int = 1) -> None:
        """``copies`` (at least 1) copies of the world of ``objects``, on ``threads`` (at
        least 1; no more than the copies are used)."""
    @property
    def copies(self) -> int:
        """Number of copies."""
    @property
    def threads(self) -> int:
        """Threads stepping them."""
    def object_names(self) -> List[str]:
        """Object names in load order."""
    def get_dim_action_space(self, robot_name: str) -> int:
        """Number of actuators of the robot."""
    def set_action(self, robot_name: str, actions: _Floats) -> None:
        """Sets every copy's actions: a (copies, k) float64 array, one row per copy (no
        clipping)."""
    def step(self) -> npt.NDArray[np.bool_]:
        """One step of every copy; each copy's self-collision flag, shape (copies,)."""
    def get_time(self) -> npt.NDArray[np.int64]:
        """Completed steps of every copy, shape (copies,)."""
    def object_pos(self, object_name: str) -> _Floats:
        """Positions of one object in every copy at its current time, (copies, 2, n)."""
    def object_vel(self, object_name: str) -> _Floats:
        """Velocities of one object in every copy at its current time, (copies, 2, n)."""
    def reset(self) -> None:
        """Every copy back to time 0 (actions stay, as EvoGym's ``reset``)."""

class VecEnv:
    """N copies of one of EvoGym's environments stepped together, the GIL released: the
    native half of ``spikewalk.make_vec``. Copies given one and the same ``Sim`` share its
    world in lockstep batches; otherwise each copy runs alone."""

    def __init__(
        self,
        name: str,
        sims: Sequence[Sim],
        goals: Optional[Sequence[Sequence[int]]] = None,
        threads: int = 1,
    ) -> None: ...
    @property
    def copies(self) -> int: ...
    @property
    def threads(self) -> int: ...
    @property
    def batches(self) -> int:
        """Number of lockstep batches the copies run in."""
    @property
    def action_size(self) -> int: ...
    @property
    def observation_size(self) -> int: ...
    def observe(self) -> _Floats:
        """Every copy's observation now, (copies, observation_size)."""
    def get_time(self) -> npt.NDArray[np.int64]:
        """Steps taken in each copy's episode, (copies,)."""
    def step(
        self, actions: _Floats, reset: npt.NDArray[np.bool_]
    ) -> Tuple[_Floats, npt.NDArray[np.bool_], npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
        """One step of every copy under its row of ``actions`` (clipped), except the copies
        ``reset`` marks, which start a new episode instead: rewards, terminated, truncated
        and self-collision flags, (copies,) each."""
    def reset(self) -> None:
        """Every copy back at time 0, a new episode in each."""
    def replace(self, copy: int, sim: Sim, goals: Optional[Sequence[int]] = None) -> None:
        """Copy ``copy`` on a new world (and goals) at time 0, for copies that run alone."""

class Env:
    """An episode of one of the engine's tasks on a native ``Sim``, one physics step per
    ``step``, on the episode stepper every spikewalk episode runs on: the native half of the
    gymnasium environments. Made by ``Env.evogym`` or ``Env.platform``."""

    @staticmethod
    def evogym(name: str, sim: Sim, goals: Optional[Sequence[int]] = None) -> "Env":
        """EvoGym's environment ``name`` (one of ``evogym_envs()``) on ``sim``, a world built
        as that environment builds its own (its world file, the robot at its placement, the
        objects it adds); ``goals`` (voxels) for an environment that walks to goals drawn for
        each episode (BidirectionalWalker-v0), and only for it.
        An unknown name raises ``ValueError`` listing the known ones."""
    @staticmethod
    def platform(preset: str) -> "Env":
        """The paper's task under ``preset`` (a built-in name such as ``paper``, or a config
        file): its robot on its world, its telemetry as observations, truncated after its
        episode length."""
    @property
    def sim(self) -> Sim:
        """The simulator the environment steps."""
    @property
    def name(self) -> str:
        """The task's name (``Walker-v0``, ``UbotPlatform-v0``)."""
    @property
    def action_size(self) -> int:
        """Number of actuators (the action length)."""
    @property
    def observation_size(self) -> int:
        """Length of an observation."""
    @property
    def max_steps(self) -> Optional[int]:
        """The step limit (``truncated`` from there on), or None."""
    def get_time(self) -> int:
        """Steps taken since the episode started."""
    def reset(self) -> _Floats:
        """A fresh episode (the simulator back at time 0); returns the first observation."""
    def step(self, action: _Floats) -> Tuple[_Floats, float, bool, bool, bool]:
        """One physics step under ``action`` (a contiguous 1-D float64 array, clipped to the
        action range): the observation, the reward, ``terminated``, ``truncated`` and whether
        the self-collision test fired."""
    def displacement(self) -> float:
        """The displacement of the robot's mean x since time 0 (voxels)."""
    def fitness(self) -> float:
        """The task's fitness of the episode so far (minimised): minus the return on EvoGym's
        tasks, 100 minus the displacement on the paper's platform."""
    def robot_positions(self) -> _Floats:
        """The robot's positions now, (2, n)."""

def evaluate_genome(
    path: Union[str, "PathLike[str]"],
    preset: Optional[str] = None,
    generation: Optional[int] = None,
    steps: Optional[int] = None,
) -> float:
    """The fitness of a genome file (or of a row of a CSV in the published layout), as
    ``spikewalk run`` prints it: ``preset`` overrides the file's configuration,
    ``generation`` picks the CSV row (default the best), ``steps`` the episode length."""

def evogym_envs() -> List[
    Tuple[
        str,
        str,
        Tuple[int, int],
        int,
        List[Tuple[str, Tuple[int, int], str]],
        Optional[Tuple[str, List[int]]],
    ]
]:
    """EvoGym's environments the engine runs, in EvoGym's order: ``(name, world file, (x, y)
    of the robot's placement, gymnasium's max_episode_steps, the objects it adds in code as
    (file, (x, y), name), and what it draws from Python's ``random`` at every reset: None,
    ``("offset", [x low, x high, y low, y high])`` (an offset of the added objects, both
    ends included) or ``("goals", [start, low, high, distance])`` (goals
    ``randrange(low, high)`` until the walk from ``start`` covers ``distance``))`` each."""

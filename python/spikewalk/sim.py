"""``EvoSim`` (EvoGym 2.0's simulator API) and ``SimBatch`` (N copies of a world stepped
together) on spikewalk's engine, which computes EvoGym's trajectories bit for bit."""

from __future__ import annotations

import operator
from typing import Optional

import numpy as np

from . import _native
from .world import EvoWorld

__all__ = ["EvoSim", "SimBatch"]


def _check_time(time) -> int:
    # EvoGym accepts only Python ints (a numpy integer is a TypeError there too).
    if not isinstance(time, int):
        raise TypeError(f"time {time} is not of type int")
    return time


def _real_array(values, what: str) -> np.ndarray:
    """``values`` as a float64 array; complex numbers and non-numbers are a ``ValueError``
    (numpy would drop an imaginary part with only a warning)."""
    if np.iscomplexobj(values):
        raise ValueError(f"{what} must be real numbers, got complex values")
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{what} must be an array of numbers: {error}") from None


def _action_array(action) -> np.ndarray:
    values = _real_array(action, "an action")
    if values.ndim != 1:
        raise ValueError(
            f"an action must be a 1-D array, one value per actuator, got shape {values.shape}"
        )
    return np.ascontiguousarray(values)


def _world_specs(world: EvoWorld):
    if not isinstance(world, EvoWorld):
        raise TypeError(f"expected an EvoWorld, got {type(world).__name__}")
    return world._engine_specs()


class EvoSim:
    """A running world, with the methods of EvoGym's ``EvoSim``.

    Positions and velocities are (2, n) arrays in voxel units (Fortran-ordered, as
    EvoGym's); every reader takes any time from 0 to ``get_time()``: the simulator keeps a
    snapshot of every completed step.
    """

    def __init__(self, world: EvoWorld) -> None:
        self._sim = _native.Sim(_world_specs(world))

    def get_actuator_indices(self, robot_name: str) -> np.ndarray:
        """The robot's actuator voxels as flat indices of its structure (row 0 at the top),
        in action order; int32."""
        return self._sim.get_actuator_indices(robot_name)

    def get_dim_action_space(self, robot_name: str) -> int:
        """Number of actuators of the robot."""
        return self._sim.get_dim_action_space(robot_name)

    def set_action(self, robot_name: str, action: np.ndarray) -> None:
        """Sets the robot's actuator targets (multiples of the rest length, one per
        actuator, no clipping) for the following steps."""
        self._sim.set_action(robot_name, _action_array(action))

    def step(self) -> bool:
        """One step (30 substeps of 1e-4 s). Returns True if EvoGym's self-collision test
        fired: the step then ended early and the time did not advance."""
        return self._sim.step()

    def step_many(self, robot_name: str, actions: np.ndarray) -> np.ndarray:
        """Not in EvoGym: ``set_action(robot_name, actions[t]); step()`` for every row of a
        (T, k) array in one call (no Python per step, the GIL released). Returns the T
        self-collision flags; the history grows as with single steps."""
        values = _real_array(actions, "actions")
        if values.ndim != 2:
            raise ValueError(f"expected a (T, k) array of actions, got shape {values.shape}")
        return self._sim.step_many(robot_name, np.ascontiguousarray(values))

    def get_time(self) -> int:
        """Completed steps."""
        return self._sim.get_time()

    def revert(self, time: int) -> None:
        """Goes back to the state after step ``time`` (positions and velocities; actions
        stay) and forgets the later snapshots. Without a snapshot of that time it prints
        EvoGym's message and changes nothing."""
        if not self._sim.revert(operator.index(time)):
            print("Error: Could not revert simulation - no save found for time argument.")

    def reset(self) -> None:
        """``revert(0)``."""
        self.revert(0)

    def pos_at_time(self, time: int) -> np.ndarray:
        """Positions of every point of the world (load order: robot first), (2, N)."""
        return self._sim.pos_at_time(_check_time(time))

    def vel_at_time(self, time: int) -> np.ndarray:
        """Velocities of every point, (2, N), voxel units per second."""
        return self._sim.vel_at_time(_check_time(time))

    def object_pos_at_time(self, time: int, object_name: str) -> np.ndarray:
        """Positions of one object's points, (2, n)."""
        return self._sim.object_pos_at_time(_check_time(time), object_name)

    def object_vel_at_time(self, time: int, object_name: str) -> np.ndarray:
        """Velocities of one object's points, (2, n)."""
        return self._sim.object_vel_at_time(_check_time(time), object_name)

    def object_orientation_at_time(self, time: int, object_name: str) -> float:
        """The object's rotation since time 0, radians in [0, 2π), computed as EvoGym
        computes it."""
        return self._sim.object_orientation_at_time(_check_time(time), object_name)

    def get_object_names(self):
        """Object names in load order (the robot first, then the others by name)."""
        return self._sim.object_names()


class SimBatch:
    """``copies`` copies of one world, stepped together; each copy has its own actions and
    is bit for bit what a lone ``EvoSim`` of the world computes.

    The copies run in the engine's lockstep batches (SIMD across copies) on ``threads``
    threads, without the GIL. Actions are (copies, k) arrays; positions come back as
    (copies, 2, n) arrays in voxel units, for each copy's current time.
    """

    def __init__(self, world: EvoWorld, copies: int, threads: Optional[int] = 1) -> None:
        if threads is None:
            import os

            threads = os.cpu_count() or 1
        if isinstance(copies, bool) or not isinstance(copies, (int, np.integer)):
            raise TypeError(f"copies must be an int, got {copies!r}")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
            raise TypeError(f"threads must be an int, got {threads!r}")
        if copies < 1:
            raise ValueError(f"a batch needs at least one copy, got {copies}")
        if threads < 1:
            raise ValueError(f"threads must be at least 1, got {threads}")
        self._batch = _native.SimBatch(_world_specs(world), int(copies), int(threads))

    @property
    def copies(self) -> int:
        return self._batch.copies

    @property
    def threads(self) -> int:
        return self._batch.threads

    def get_dim_action_space(self, robot_name: str) -> int:
        return self._batch.get_dim_action_space(robot_name)

    def set_action(self, robot_name: str, actions: np.ndarray) -> None:
        """Sets every copy's actuator targets: a (copies, k) array (no clipping)."""
        values = _real_array(actions, "actions")
        if values.ndim == 1 and self.copies == 1:
            values = values.reshape(1, -1)
        if values.ndim != 2:
            raise ValueError(
                f"expected actions of shape ({self.copies}, "
                f"{self._batch.get_dim_action_space(robot_name)}) but got {values.shape}"
            )
        self._batch.set_action(robot_name, np.ascontiguousarray(values))

    def step(self) -> np.ndarray:
        """One step of every copy; returns each copy's self-collision flag, shape (copies,)."""
        return self._batch.step()

    def get_time(self) -> np.ndarray:
        """Completed steps of every copy, shape (copies,)."""
        return self._batch.get_time()

    def object_pos(self, object_name: str) -> np.ndarray:
        """Positions of one object in every copy, (copies, 2, n), voxel units."""
        return self._batch.object_pos(object_name)

    def object_vel(self, object_name: str) -> np.ndarray:
        """Velocities of one object in every copy, (copies, 2, n), voxel units per second."""
        return self._batch.object_vel(object_name)

    def reset(self) -> None:
        """Every copy back to time 0 (actions stay, as EvoGym's ``reset``)."""
        self._batch.reset()

    def get_object_names(self):
        return self._batch.object_names()

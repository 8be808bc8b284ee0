"""``EvoGymBase`` and ``BenchmarkBase``: the base classes EvoGym 2.0's custom-environment
tutorial subclasses, with EvoGym's names, arguments and results, on spikewalk's ``EvoSim``.
A custom environment written against ``evogym.envs.EvoGymBase`` runs with its import
changed to ``from spikewalk.envs import EvoGymBase``.

The helpers read the simulator's arrays (EvoGym's layout: (2, n), Fortran-ordered, so that
numpy's means over the second axis add the points one after the other, as EvoGym's do) and
reduce them with numpy as EvoGym's helpers do, so each returns EvoGym's value to the bit
(python/tests/test_base.py replays EvoGym's recorded Walker-v0 and Jumper-v0 episodes
through environments written on them). ``BenchmarkBase`` scales positions, velocities and
terrain observations by the voxel size, 0.1, as EvoGym's benchmark environments do.

Rendering goes through ``spikewalk.EvoViewer`` (a Rerun recording instead of a window),
made on first use: ``default_viewer`` needs Rerun's SDK (``pip install "./python[viewer]"``).
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional

import gymnasium as gym
import numpy as np

from .sim import EvoSim
from .world import EvoWorld


class EvoGymBase(gym.Env):
    """EvoGym's ``EvoGymBase(world, render_mode=None, render_options=None)``: an
    ``EvoSim`` of ``world`` and the observation helpers. ``render_mode`` ``"screen"`` or
    ``"human"`` renders every ``step`` into the default viewer's recording."""

    metadata: Dict[str, Any] = {"render_modes": ["screen", "human", "img", "rgb_array"]}

    def __init__(
        self,
        world: EvoWorld,
        render_mode: Optional[str] = None,
        render_options: Optional[Dict[str, Any]] = None,
    ) -> None:
        self._sim = EvoSim(world)
        self._default_viewer = None
        self._render_mode = render_mode
        self._render_options = render_options

    def step(self, action: Dict[str, np.ndarray]) -> bool:
        """Sets each named robot's action (clipped to [0.6, 1.6]) and steps; returns whether
        the simulation became unstable (EvoGym's self-collision abort)."""
        for robot_name, a in action.items():
            self._sim.set_action(robot_name, np.clip(np.asarray(a, dtype=np.float64), 0.6, 1.6))
        unstable = self._sim.step()
        if self._render_mode in ("human", "screen"):
            self.render()
        return unstable

    def reset(self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> None:
        """The simulation back at time 0 (``seed`` seeds gymnasium's generator, as EvoGym's
        does, and nothing else)."""
        super().reset(seed=seed)
        self._sim.reset()

    @property
    def sim(self) -> EvoSim:
        """The environment's simulation."""
        return self._sim

    @property
    def default_viewer(self):
        """The environment's viewer, ``spikewalk.EvoViewer`` of its simulation, made on
        first use."""
        if self._default_viewer is None:
            from .viewer import EvoViewer

            self._default_viewer = EvoViewer(self._sim)
        return self._default_viewer

    def render(self) -> Optional[np.ndarray]:
        """Renders as ``render_mode`` and ``render_options`` (EvoGym's keys: ``verbose``,
        ``hide_background``, ``hide_grid``, ``hide_edges``, ``hide_voxels``) say; None without
        a render mode."""
        if self._render_mode is None:
            return None
        options = self._render_options or {}
        return self.default_viewer.render(
            self._render_mode,
            verbose=options.get("verbose", False),
            hide_background=options.get("hide_background", False),
            hide_grid=options.get("hide_grid", False),
            hide_edges=options.get("hide_edges", False),
            hide_voxels=options.get("hide_voxels", False),
        )

    def close(self) -> None:
        """Closes the viewer's recording, if one was made."""
        if self._default_viewer is not None:
            self._default_viewer.close()
            self._default_viewer = None

    def get_actuator_indices(self, robot_name: str) -> np.ndarray:
        return self._sim.get_actuator_indices(robot_name)

    def get_dim_action_space(self, robot_name: str) -> int:
        return self._sim.get_dim_action_space(robot_name)

    def get_time(self) -> int:
        return self._sim.get_time()

    def pos_at_time(self, time: int) -> np.ndarray:
        return self._sim.pos_at_time(time)

    def vel_at_time(self, time: int) -> np.ndarray:
        return self._sim.vel_at_time(time)

    def object_pos_at_time(self, time: int, object_name: str) -> np.ndarray:
        return self._sim.object_pos_at_time(time, object_name)

    def object_vel_at_time(self, time: int, object_name: str) -> np.ndarray:
        return self._sim.object_vel_at_time(time, object_name)

    def object_orientation_at_time(self, time: int, object_name: str) -> float:
        return self._sim.object_orientation_at_time(time, object_name)

    def get_pos_com_obs(self, object_name: str) -> np.ndarray:
        """The mean position of the object's points, (2,)."""
        points = self._sim.object_pos_at_time(self.get_time(), object_name)
        return np.mean(points, axis=1)

    def get_vel_com_obs(self, object_name: str) -> np.ndarray:
        """The mean velocity of the object's points, (2,)."""
        points = self._sim.object_vel_at_time(self.get_time(), object_name)
        return np.mean(points, axis=1)

    def get_relative_pos_obs(self, object_name: str) -> np.ndarray:
        """Every point's position minus the mean position, all x then all y, (2 n,)."""
        points = self._sim.object_pos_at_time(self.get_time(), object_name)
        centre = np.mean(points, axis=1)
        return (points - centre[:, None]).flatten()

    def get_ort_obs(self, object_name: str) -> np.ndarray:
        """The object's orientation, (1,)."""
        return np.array([self.object_orientation_at_time(self.get_time(), object_name)])

    def _terrain_levels(
        self, object_name: str, terrain_list: List[str], sight_dist: int, sight_range: float, up: bool
    ) -> Optional[np.ndarray]:
        """Per column from ``-sight_dist`` to ``sight_dist`` around the object's mean x: its
        height over the highest terrain point below its mean (``up``: the lowest above, less
        its height), clipped to [0, ``sight_range``]; a column without a point reads
        ``sight_range``."""
        if len(terrain_list) == 0:
            return None
        t = self.get_time()
        cx, cy = np.mean(self._sim.object_pos_at_time(t, object_name), axis=1)
        terrain = np.concatenate(
            [self._sim.object_pos_at_time(t, name) for name in terrain_list], axis=1
        )
        xs, ys = terrain[0], terrain[1]
        window = (xs > cx - (sight_dist + 0.5)) & (xs < cx + (sight_dist + 0.5))
        side = ys > cy if up else ys < cy
        xs, ys = xs[window & side], ys[window & side]
        levels = np.zeros(2 * sight_dist + 1) + (sight_range if up else -sight_range) + cy
        for k, i in enumerate(range(-sight_dist, sight_dist + 1)):
            column = ys[(xs > cx + (i - 0.5)) & (xs < cx + (i + 0.5))]
            if column.size:
                levels[k] = np.min(column) if up else np.max(column)
        return np.clip(levels - cy if up else cy - levels, 0, sight_range)

    def get_floor_obs(
        self, object_name: str, terrain_list: List[str], sight_dist: int, sight_range: float = 5
    ) -> Optional[np.ndarray]:
        """The terrain of ``terrain_list`` below the object, ``2 sight_dist + 1`` columns."""
        return self._terrain_levels(object_name, terrain_list, sight_dist, sight_range, False)

    def get_ceil_obs(
        self, object_name: str, terrain_list: List[str], sight_dist: int, sight_range: float = 5
    ) -> Optional[np.ndarray]:
        """The terrain of ``terrain_list`` above the object, ``2 sight_dist + 1`` columns."""
        return self._terrain_levels(object_name, terrain_list, sight_dist, sight_range, True)


class BenchmarkBase(EvoGymBase):
    """EvoGym's ``BenchmarkBase``: ``EvoGymBase`` in its benchmark environments' units,
    positions, velocities and terrain observations times ``VOXEL_SIZE`` (0.1)."""

    VOXEL_SIZE = 0.1

    def pos_at_time(self, time):
        return super().pos_at_time(time) * self.VOXEL_SIZE

    def vel_at_time(self, time):
        return super().vel_at_time(time) * self.VOXEL_SIZE

    def object_pos_at_time(self, time, object_name):
        return super().object_pos_at_time(time, object_name) * self.VOXEL_SIZE

    def object_vel_at_time(self, time, object_name):
        return super().object_vel_at_time(time, object_name) * self.VOXEL_SIZE

    def get_pos_com_obs(self, object_name):
        return super().get_pos_com_obs(object_name) * self.VOXEL_SIZE

    def get_vel_com_obs(self, object_name):
        return super().get_vel_com_obs(object_name) * self.VOXEL_SIZE

    def get_relative_pos_obs(self, object_name):
        return super().get_relative_pos_obs(object_name) * self.VOXEL_SIZE

    def get_floor_obs(self, object_name, terrain_list, sight_dist, sight_range=5):
        return super().get_floor_obs(object_name, terrain_list, sight_dist, sight_range) * self.VOXEL_SIZE

    def get_ceil_obs(self, object_name, terrain_list, sight_dist, sight_range=5):
        return super().get_ceil_obs(object_name, terrain_list, sight_dist, sight_range) * self.VOXEL_SIZE

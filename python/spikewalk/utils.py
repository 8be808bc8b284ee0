"""Robot-building helpers with the names and results of EvoGym 2.0's ``evogym.utils``.

Structures are numpy grids, row 0 at the top, with EvoGym's voxel codes (0 empty, 1 rigid,
2 soft, 3 horizontal actuator, 4 vertical actuator, 5 fixed). ``sample_robot`` draws from
Python's ``random`` module exactly as EvoGym does, so the same seed gives the same robot.
"""

from __future__ import annotations

import random
from typing import List, Optional, Sequence, Tuple

import numpy as np

#: EvoGym's voxel codes.
VOXEL_TYPES = {
    "EMPTY": 0,
    "RIGID": 1,
    "SOFT": 2,
    "H_ACT": 3,
    "V_ACT": 4,
    "FIXED": 5,
}

__all__ = [
    "VOXEL_TYPES",
    "get_full_connectivity",
    "is_connected",
    "has_actuator",
    "get_uniform",
    "draw",
    "sample_robot",
]


def _grid(robot) -> np.ndarray:
    grid = np.asarray(robot)
    if grid.ndim != 2:
        raise ValueError(f"a robot structure must be a 2-D array, got shape {grid.shape}")
    return grid


def get_full_connectivity(robot: np.ndarray) -> np.ndarray:
    """Every pair of side-by-side voxels, as EvoGym connects them by default.

    For each non-empty cell in row-major order (row 0 at the top): the pair with its right
    neighbour, then the pair with the neighbour below, when that one is not empty. Returns
    a (2, k) int64 array of flat indices into ``robot.flatten()``; a (2, 0) float64 array
    when there is no pair (as EvoGym).
    """
    grid = _grid(robot)
    rows, cols = grid.shape
    pairs: List[Tuple[int, int]] = []
    for r in range(rows):
        for c in range(cols):
            if grid[r, c] == 0:
                continue
            here = r * cols + c
            if c + 1 < cols and grid[r, c + 1] != 0:
                pairs.append((here, here + 1))
            if r + 1 < rows and grid[r + 1, c] != 0:
                pairs.append((here, here + cols))
    if not pairs:
        return np.empty((0, 2)).T
    return np.array(pairs).T


def is_connected(robot: np.ndarray) -> bool:
    """True if the non-empty voxels form one piece through their sides (not corners).

    False for a structure without voxels.
    """
    grid = _grid(robot)
    rows, cols = grid.shape
    filled = [(r, c) for r in range(rows) for c in range(cols) if grid[r, c] != 0]
    if not filled:
        return False
    seen = {filled[0]}
    stack = [filled[0]]
    while stack:
        r, c = stack.pop()
        for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= nr < rows and 0 <= nc < cols and grid[nr, nc] != 0 and (nr, nc) not in seen:
                seen.add((nr, nc))
                stack.append((nr, nc))
    return len(seen) == len(filled)


def has_actuator(robot: np.ndarray) -> bool:
    """True if any voxel is an actuator (type 3 or 4)."""
    grid = _grid(robot)
    return bool(np.any((grid == VOXEL_TYPES["H_ACT"]) | (grid == VOXEL_TYPES["V_ACT"])))


def get_uniform(x: int) -> np.ndarray:
    """A uniform probability distribution over ``x`` outcomes."""
    if x <= 0:
        raise ValueError(f"a distribution needs at least one outcome, got {x}")
    return np.ones((x,)) / x


def draw(pd: Sequence[float]) -> int:
    """One draw from the (not necessarily normalised) distribution ``pd``.

    Uses one ``random.uniform(0, 1)`` and returns the first index whose cumulative
    probability is at least the draw, as EvoGym does.
    """
    weights = np.asarray(pd, dtype=float)
    if weights.ndim != 1 or weights.size == 0:
        raise ValueError("pd must be a non-empty 1-D sequence of probabilities")
    if np.any(weights < 0) or not np.all(np.isfinite(weights)) or weights.sum() <= 0:
        raise ValueError("pd must hold finite, non-negative weights with a positive sum")
    weights = weights / weights.sum()
    u = random.uniform(0, 1)
    total = 0.0
    for index, weight in enumerate(weights):
        total += weight
        if u <= total:
            return index
    return len(weights) - 1


def sample_robot(
    robot_shape: Tuple[int, int], pd: Optional[np.ndarray] = None
) -> Tuple[np.ndarray, np.ndarray]:
    """A random connected robot with at least one actuator, and its full connectivity.

    Cells are drawn row by row (row 0 first) from ``pd`` over types 0..4, default
    ``[0.6, 0.2, 0.2, 0.2, 0.2]``; the grid is drawn again until it is connected and has an
    actuator. Returns the structure (float64, as EvoGym) and ``get_full_connectivity`` of it.
    """
    rows, cols = (int(v) for v in robot_shape)
    if rows <= 0 or cols <= 0:
        raise ValueError(f"robot_shape must be positive, got {robot_shape}")
    if pd is not None and len(pd) != 5:
        raise ValueError(f"pd must give a probability for each of the 5 types 0..4, got {len(pd)}")
    distribution = np.array([0.6, 0.2, 0.2, 0.2, 0.2]) if pd is None else np.asarray(pd, float)
    if distribution[3] + distribution[4] <= 0:
        raise ValueError("pd gives actuators (types 3 and 4) no chance: no robot could be drawn")
    while True:
        robot = np.zeros((rows, cols))
        for r in range(rows):
            for c in range(cols):
                robot[r, c] = draw(distribution)
        if is_connected(robot) and has_actuator(robot):
            return robot, get_full_connectivity(robot)

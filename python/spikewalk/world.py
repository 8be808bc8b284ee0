"""``EvoWorld`` and ``WorldObject`` with EvoGym 2.0's names and semantics.

A world is a set of named objects on a voxel grid (y = 0 the bottom row). Objects come from
EvoGym design-tool JSON files or from structure arrays (row 0 at the top), and keep their
neighbour lists: which voxels are joined.
"""

from __future__ import annotations

import copy as _copy
import json
import os
from typing import Dict, List, Optional, Tuple

import numpy as np

from .utils import get_full_connectivity

__all__ = ["EvoWorld", "WorldObject", "Pair"]


class Pair:
    """An integer (x, y) pair, hashable, as EvoGym's ``Pair``."""

    __slots__ = ("x", "y")

    def __init__(self, x: int, y: int) -> None:
        self.x = int(x)
        self.y = int(y)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Pair) and (self.x, self.y) == (other.x, other.y)

    def __hash__(self) -> int:
        return hash((self.x, self.y))

    def __add__(self, other: "Pair") -> "Pair":
        return Pair(self.x + other.x, self.y + other.y)

    def __sub__(self, other: "Pair") -> "Pair":
        return Pair(self.x - other.x, self.y - other.y)

    def copy(self) -> "Pair":
        return Pair(self.x, self.y)

    def __iter__(self):
        yield self.x
        yield self.y

    def __repr__(self) -> str:
        return f"({self.x}, {self.y})"


def _integer(value, what: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{what} must be an integer, got {value!r}")
    return int(value)


class WorldObject:
    """One object: its name, position (bottom-left cell of its bounding box), grid
    (``grid[y][x]``, y = 0 the bottom row) and neighbour lists."""

    def __init__(self) -> None:
        self.name = ""
        self.pos = Pair(0, 0)
        self.grid_size = Pair(0, 0)
        self.voxels: List[Pair] = []
        self.grid: np.ndarray = np.zeros((0, 0))
        self.neighbors: Dict[Pair, List[Pair]] = {}

    # --- loading -------------------------------------------------------------------------

    @classmethod
    def from_json(cls, file_path: str) -> "WorldObject":
        """The single object of a design-tool JSON file (``ValueError`` if it has another
        number of objects)."""
        world = EvoWorld.from_json(file_path)
        if len(world.objects) != 1:
            raise ValueError(
                f"loaded file, {file_path}, contains {len(world.objects)} objects, not one"
            )
        return next(iter(world.objects.values()))

    def load_from_json(self, file_path: str) -> None:
        """Replaces this object by the single object of a JSON file."""
        other = WorldObject.from_json(file_path)
        self.__dict__.update(other.__dict__)

    @classmethod
    def from_array(
        cls, name: str, structure: np.ndarray, connections: Optional[np.ndarray] = None
    ) -> "WorldObject":
        """An object from a structure array (row 0 at the top) and optional (2, k)
        connections (flat indices into ``structure.flatten()``; default: every pair of
        side-by-side voxels)."""
        out = cls()
        out.load_from_array(name, structure, connections)
        return out

    def load_from_array(
        self, name: str, structure: np.ndarray, connections: Optional[np.ndarray] = None
    ) -> None:
        structure = np.asarray(structure)
        if structure.ndim != 2 or structure.size == 0:
            raise ValueError(
                f"could not load object {name} from array -- the structure must be a "
                f"non-empty 2-D array, got shape {structure.shape}"
            )
        if not np.all(np.isfinite(structure.astype(float))):
            raise ValueError(
                f"could not load object {name} from array -- the structure holds NaN or infinity"
            )
        rows, cols = structure.shape
        if connections is None:
            pairs = get_full_connectivity(structure)
        else:
            pairs = np.asarray(connections)
            if pairs.size and (pairs.ndim != 2 or pairs.shape[0] != 2):
                raise ValueError(
                    f"could not load object {name} from array -- connections must be a (2, k) "
                    f"array, got shape {pairs.shape}"
                )
        self.name = name
        self.grid = np.flipud(structure)
        self.grid_size = Pair(cols, rows)
        self.pos = Pair(0, 0)
        self.voxels = []
        self.neighbors = {}
        index_to_voxel: Dict[int, Pair] = {}
        for y in range(rows):
            for x in range(cols):
                if self.grid[y][x] != 0:
                    voxel = Pair(x, y)
                    self.voxels.append(voxel)
                    index_to_voxel[y * cols + x] = voxel
        flat_pairs = pairs.reshape(2, -1).T if pairs.size else []
        for a, b in flat_pairs:
            ends = []
            for v in (a, b):
                if not float(v).is_integer():
                    raise ValueError(
                        f"could not load object {name} from array -- connections matrix "
                        f"contains invalid elements ({v} is not an index)"
                    )
                v = int(v)
                # Flat index with row 0 at the top -> index with y = 0 at the bottom.
                flipped = (rows - 1 - v // cols) * cols + v % cols if 0 <= v < rows * cols else -1
                if flipped not in index_to_voxel:
                    raise ValueError(
                        f"could not load object {name} from array -- connections matrix "
                        f"contains invalid elements"
                    )
                ends.append(index_to_voxel[flipped])
            va, vb = ends
            self.neighbors.setdefault(va, []).append(vb)
            self.neighbors.setdefault(vb, []).append(va)

    def _load_from_parsed_json(self, name: str, data: dict, grid_width: int) -> None:
        self.name = name
        indices = [_integer(i, f"object {name}: a voxel index") for i in data["indices"]]
        if not indices:
            raise ValueError(f"object {name} has no voxels")
        cells = [Pair(i % grid_width, i // grid_width) for i in indices]
        low = Pair(min(c.x for c in cells), min(c.y for c in cells))
        high = Pair(max(c.x for c in cells), max(c.y for c in cells))
        self.pos = low
        self.grid_size = Pair(high.x - low.x + 1, high.y - low.y + 1)
        local = {i: c - low for i, c in zip(indices, cells)}
        self.voxels = [local[i] for i in indices]
        grid = [[0] * self.grid_size.x for _ in range(self.grid_size.y)]
        self.neighbors = {voxel: [] for voxel in self.voxels}
        for index, kind in zip(indices, data["types"]):
            voxel = local[index]
            grid[voxel.y][voxel.x] = _integer(kind, f"object {name}: a voxel type")
            for other in data["neighbors"][f"{index}"]:
                if other not in local:
                    raise ValueError(f"object {name} has voxels with invalid neighbors")
                self.neighbors[voxel].append(local[other])
        self.grid = np.array(grid)

    # --- placement -----------------------------------------------------------------------

    def translate(self, dx: int, dy: int) -> None:
        """Moves the object by (dx, dy) voxels (``ValueError`` below 0)."""
        self.set_pos(self.pos.x + dx, self.pos.y + dy)

    def set_pos(self, x: int, y: int) -> None:
        """Puts the bottom-left cell of the bounding box at (x, y) (``ValueError`` below 0)."""
        x = _integer(x, "x")
        y = _integer(y, "y")
        if x < 0 or y < 0:
            raise ValueError(
                f"new pos for object {self.name}, ({x}, {y}), is invalid. "
                f"Pos must be strictly non-negative"
            )
        self.pos = Pair(x, y)

    # --- reading -------------------------------------------------------------------------

    def get_structure(self) -> np.ndarray:
        """The structure, row 0 at the top."""
        return np.flipud(self.grid)

    def get_connections(self) -> np.ndarray:
        """Every neighbour relation as a (2, k) array of flat indices into the flattened
        structure (row 0 at the top), each joined pair once per direction."""
        out = []
        for voxel, listed in self.neighbors.items():
            for other in listed:
                out.append(
                    [
                        (self.grid_size.y - voxel.y - 1) * self.grid_size.x + voxel.x,
                        (self.grid_size.y - other.y - 1) * self.grid_size.x + other.x,
                    ]
                )
        return np.array(out).T

    def get_pos(self) -> Tuple[int, int]:
        return (self.pos.x, self.pos.y)

    def rename(self, name: str) -> None:
        self.name = name

    def get_name(self) -> str:
        return self.name

    def copy(self) -> "WorldObject":
        return _copy.deepcopy(self)

    def __copy__(self) -> "WorldObject":
        return self.copy()

    def __repr__(self) -> str:
        return (
            f"WorldObject(name={self.name!r}, pos={self.pos}, size={self.grid_size}, "
            f"voxels={len(self.voxels)})"
        )

    def _engine_spec(self):
        """(name, x, y, structure, connections) as the native simulator takes them: the
        structure row 0 at the top, the connections of every listed neighbour."""
        structure = np.ascontiguousarray(self.get_structure(), dtype=np.float64)
        connections = self.get_connections()
        if connections.size == 0:
            connections = np.zeros((2, 0))
        connections = np.ascontiguousarray(connections, dtype=np.float64)
        return (self.name, self.pos.x, self.pos.y, structure, connections)


class EvoWorld:
    """The layout of a world: named objects on a grid that grows to fit them."""

    def __init__(self) -> None:
        self.grid = np.array([[0]])
        self.grid_size = Pair(1, 1)
        self.objects: Dict[str, WorldObject] = {}

    @classmethod
    def from_json(cls, file_path: str) -> "EvoWorld":
        """A world holding the objects of a design-tool JSON file."""
        out = cls()
        out.add_from_json(file_path)
        return out

    def add_from_json(self, file_path: str) -> None:
        """Adds the objects of a design-tool JSON file at their positions in it."""
        file_path = os.fspath(file_path)
        with open(file_path, "r") as infile:
            state = json.load(infile)
        for key in ("grid_width", "grid_height", "objects"):
            if key not in state:
                raise ValueError(f"cannot read in file {file_path}: it has no {key!r}")
        grid_width = _integer(state["grid_width"], "grid_width")
        if grid_width <= 0:
            raise ValueError(f"cannot read in file {file_path}: grid_width must be positive")
        for name, data in state["objects"].items():
            if len(data["indices"]) != len(data["types"]) or len(data["indices"]) != len(
                data["neighbors"]
            ):
                raise ValueError(f"cannot read in file {file_path} with corrupted object {name}")
            if name in self.objects:
                raise ValueError(
                    f"cannot read in file {file_path} with duplicate object name: {name}"
                )
            obj = WorldObject()
            obj._load_from_parsed_json(name, data, grid_width)
            self.add_object(obj)

    def add_from_array(
        self,
        name: str,
        structure: np.ndarray,
        x: int,
        y: int,
        connections: Optional[np.ndarray] = None,
    ) -> None:
        """Adds an object from a structure array (row 0 at the top) with the bottom-left
        cell of its bounding box at voxel (x, y)."""
        obj = WorldObject.from_array(name, structure, connections)
        obj.set_pos(x, y)
        self.add_object(obj)

    def add_object(self, obj: WorldObject) -> None:
        """Adds an object, growing the grid to fit; ``ValueError`` on a duplicate name or
        if its bounding box covers a voxel of another object."""
        if obj.name in self.objects:
            raise ValueError(f"cannot add object with duplicate name: {obj.name}")
        x0, y0 = obj.pos.x, obj.pos.y
        x1, y1 = x0 + obj.grid_size.x, y0 + obj.grid_size.y
        if x1 > self.grid_size.x or y1 > self.grid_size.y:
            grown = np.zeros((max(y1, self.grid_size.y), max(x1, self.grid_size.x)), dtype=int)
            grown[: self.grid_size.y, : self.grid_size.x] = self.grid
            self.grid = grown
            self.grid_size = Pair(grown.shape[1], grown.shape[0])
        if np.sum(self.grid[y0:y1, x0:x1]) != 0:
            raise ValueError(
                f"cannot add object {obj.name} to world since it overlaps with an existing object"
            )
        self.grid[y0:y1, x0:x1] = obj.grid
        self.objects[obj.name] = obj

    def remove_object(self, obj_name: str) -> WorldObject:
        """Removes and returns an object (``ValueError`` if there is none of that name)."""
        if obj_name not in self.objects:
            raise ValueError(f"cannot remove object {obj_name}: no object of that name")
        obj = self.objects.pop(obj_name)
        x0, y0 = obj.pos.x, obj.pos.y
        region = self.grid[y0 : y0 + obj.grid_size.y, x0 : x0 + obj.grid_size.x]
        region[obj.grid != 0] = 0
        return obj

    def translate_object(self, obj_name: str, dx: int, dy: int) -> None:
        """Moves an object by (dx, dy)."""
        obj = self.remove_object(obj_name)
        moved = obj.copy()
        try:
            moved.translate(dx, dy)
            self.add_object(moved)
        except ValueError:
            self.add_object(obj)
            raise

    def move_object(self, obj_name: str, x: int, y: int) -> None:
        """Moves an object to (x, y)."""
        obj = self.remove_object(obj_name)
        moved = obj.copy()
        try:
            moved.set_pos(x, y)
            self.add_object(moved)
        except ValueError:
            self.add_object(obj)
            raise

    def pretty_print(self) -> None:
        """Prints the grid, top row first."""
        for row in np.flipud(self.grid):
            print(" ".join("." if v == 0 else str(int(v)) for v in row))

    def _engine_specs(self):
        return [obj._engine_spec() for obj in self.objects.values()]

"""spikewalk's own task: a genome scored as ``spikewalk run`` scores it."""

from __future__ import annotations

import os
from typing import Optional

from . import _native

__all__ = ["evaluate_genome"]


def evaluate_genome(
    path,
    preset: Optional[str] = None,
    generation: Optional[int] = None,
    steps: Optional[int] = None,
) -> float:
    """The fitness (minimised: 100 minus the displacement of the robot's mean x, in voxels)
    of a genome, equal to what ``spikewalk run --genome PATH [--preset P]`` prints.

    ``path`` is a genome file (``.json``, as ``spikewalk evolve`` writes) or a CSV in the
    published study's layout (``generation`` picks its row, default the best). ``preset``
    (a built-in name such as ``paper`` or a config file) overrides the genome file's own
    configuration; ``steps`` the episode length. Errors are ``ValueError`` with the
    library's message.
    """
    return _native.evaluate_genome(os.fspath(path), preset, generation, steps)

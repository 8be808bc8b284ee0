"""spikewalk from Python: EvoGym 2.0's simulator API (``EvoWorld``, ``EvoSim``,
``WorldObject``, ``spikewalk.utils``) on spikewalk's engine, which computes EvoGym's
trajectories bit for bit; ``EvoViewer``, which writes EvoGym's viewer frames to a Rerun
recording; ``SimBatch`` for many copies of a world at once; gymnasium
environments (all 32 of EvoGym's as ``spikewalk/<Name>``, and ``spikewalk/UbotPlatform-v0``,
registered when gymnasium is installed) and ``make_vec``, many copies of one as a gymnasium
vector environment; and ``evaluate_genome``, the fitness ``spikewalk run`` prints.

A script written for EvoGym's simulator runs after changing its import::

    from spikewalk import EvoWorld, EvoSim, WorldObject
"""

from __future__ import annotations

import os as _os

from . import utils
from ._native import ENGINE_VERSION
from .sim import EvoSim, SimBatch
from .tasks import evaluate_genome
from .viewer import EvoViewer
from .world import EvoWorld, Pair, WorldObject

__all__ = [
    "EvoWorld",
    "EvoSim",
    "WorldObject",
    "Pair",
    "SimBatch",
    "EvoViewer",
    "evaluate_genome",
    "utils",
    "data_path",
    "ENGINE_VERSION",
]

__version__ = "0.1.0"

_DATA = _os.path.join(_os.path.dirname(__file__), "worlds")


def data_path(name: str) -> str:
    """Path of a world or robot file shipped with the package: ``ubot.json`` (the paper's
    Ubot), ``platform.json`` (the 100-voxel platform), ``Walker-v0.json`` (Walker-v0's
    ground), and EvoGym's own world files of the other tasks it runs, under their environments'
    names (``BridgeWalker-v0.json``, ``Jumper-v0.json``, ``Balancer-v0.json``, ``UpStepper-v0.json``, ``Carrier-v0.json``, ``BeamToppler-v0.json``, ``Balancer-v1.json``,
    ``Climber-v0.json``, ``Climber-v1.json``, ``Climber-v2.json``, ``Flipper-v0.json``, ``CaveCrawler-v0.json``, ``ShapeChange.json``)."""
    path = _os.path.join(_DATA, name)
    if not _os.path.isfile(path):
        shipped = ", ".join(sorted(_os.listdir(_DATA)))
        raise FileNotFoundError(f"no shipped file {name!r}; the package ships {shipped}")
    return path


try:  # gymnasium is optional: without it the simulator API works, the envs are not registered
    import gymnasium as _gymnasium  # noqa: F401
except ImportError:  # pragma: no cover - exercised only without gymnasium
    pass
else:
    from .envs import register_envs as _register_envs
    from .vector import make_vec

    _register_envs()
    __all__.append("make_vec")

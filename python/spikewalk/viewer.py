"""``EvoViewer``: where EvoGym's viewer opens an OpenGL window, spikewalk writes the frames
to a Rerun recording (an ``.rrd`` file, or a live viewer with ``spawn=True``), drawn as
spikewalk's own replays are: filled voxels coloured by material, each actuator lighter while
it expands and darker while it contracts, on a camera that follows the tracked objects.

Open the file with ``rerun FILE.rrd`` (``pip install rerun-sdk==0.36.3``, the version the
package is tested with). The frames sit on the ``step`` timeline at the simulator's time.
"""

from __future__ import annotations

import math
from typing import Iterable, Optional, Sequence, Tuple

import numpy as np

__all__ = ["EvoViewer", "MATERIAL_COLORS"]

# The recording's palette (crates/viz/src/colors.rs): EvoGym's colours per material
# code, and the background.
MATERIAL_COLORS = {
    1: (38, 38, 38),  # rigid
    2: (191, 191, 191),  # soft
    3: (253, 142, 62),  # horizontal actuator
    4: (109, 175, 214),  # vertical actuator
    5: (96, 86, 76),  # fixed
}
_MATERIAL_NAMES = {
    1: "rigid",
    2: "soft",
    3: "horizontal actuator",
    4: "vertical actuator",
    5: "fixed",
}
_BACKGROUND = (246, 246, 244)
# An actuator at this length ratio off its rest length is fully tinted (the measured
# plateau of a fully driven actuator, about 1.25 and 0.745), by this fraction toward white
# (expanding) or black (contracting).
_LENGTH_PLATEAU = 0.25
_TINT = 0.6
# Voxels are drawn this fraction smaller toward their centre, so that their edges show.
_VOXEL_INSET = 0.04
# The eye looks straight at the plane with this vertical field of view.
_FOV_Y_DEGREES = 55.0


def _rerun():
    try:
        import rerun
        import rerun.blueprint
    except ImportError:  # pragma: no cover - exercised only without rerun-sdk
        raise ImportError(
            "EvoViewer writes Rerun recordings and needs the Rerun SDK: "
            "pip install rerun-sdk==0.36.3"
        ) from None
    return rerun


def _tint(base: Tuple[int, int, int], drive: np.ndarray) -> np.ndarray:
    """``base`` moved toward white (drive > 0) or black (drive < 0); drive in [-1, 1]."""
    drive = np.clip(np.nan_to_num(drive), -1.0, 1.0)
    toward = np.where(drive >= 0.0, 255.0, 0.0)[:, None]
    base = np.asarray(base, dtype=np.float64)[None, :]
    return np.rint(base + (toward - base) * (_TINT * np.abs(drive))[:, None]).astype(np.uint8)


class EvoViewer:
    """EvoGym 2.0's ``EvoViewer(sim, target_rps, pos, view_size, resolution)`` as a Rerun
    recorder: every ``render()`` logs the world as it is at ``sim.get_time()``.

    ``recording`` is the ``.rrd`` file written (default ``evo_viewer.rrd``); with
    ``spawn=True`` the frames go to a live Rerun viewer instead. ``pos`` is the view's centre
    and ``view_size`` its extent, in voxels, as in EvoGym; ``track_objects`` makes the camera
    follow objects' mean x. ``target_rps`` and ``resolution`` are accepted for EvoGym's
    signature: the Rerun viewer plays the frames at its own pace and size.
    """

    def __init__(
        self,
        sim,
        target_rps: Optional[int] = 50,
        pos: Sequence[float] = (12, 4),
        view_size: Sequence[float] = (40, 20),
        resolution: Sequence[int] = (1200, 600),
        *,
        recording: Optional[str] = "evo_viewer.rrd",
        spawn: bool = False,
    ) -> None:
        from .sim import EvoSim

        if not isinstance(sim, EvoSim):
            raise TypeError(f"EvoViewer draws an EvoSim, got {type(sim).__name__}")
        rr = _rerun()
        self._rr = rr
        self._sim = sim
        self._names = list(sim.get_object_names())
        objects, kinds, corners = sim._sim.voxels()
        self._voxels = [
            (kinds[objects == index], corners[objects == index]) for index in range(len(self._names))
        ]
        self._tracked: list = []
        self._pos = self._pair(pos, "pos")
        self._view_size = self._pair(view_size, "view_size")
        if self._view_size[0] <= 0 or self._view_size[1] <= 0:
            raise ValueError(f"view_size must be positive, got {tuple(view_size)}")
        self._static_logged = False
        self._static: set = set()
        self._closed = False
        self._rec = rr.RecordingStream(application_id="spikewalk EvoViewer")
        if spawn:
            self._rec.spawn()
            self.path = None
        else:
            if not recording:
                raise ValueError("give EvoViewer a recording file (recording=...) or spawn=True")
            self._rec.save(str(recording))
            self.path = str(recording)
        self._send_blueprint()

    @staticmethod
    def _pair(value, what: str) -> Tuple[float, float]:
        try:
            x, y = (float(v) for v in value)
        except (TypeError, ValueError):
            raise ValueError(f"{what} must be two numbers, got {value!r}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"{what} must be finite, got {value!r}")
        return x, y

    def _send_blueprint(self) -> None:
        rrb = self._rr.blueprint
        height = self._view_size[1]
        distance = height / 2.0 / math.tan(math.radians(_FOV_Y_DEGREES) / 2.0)
        legend = rrb.TextDocumentView(origin="legend", name="materials")
        view = rrb.Spatial3DView(
            origin="world/camera",
            contents=["/world/**"],
            name="world",
            background=_BACKGROUND,
            line_grid=rrb.LineGrid3D(visible=False),
            spatial_information=rrb.SpatialInformation.from_fields(
                show_axes=False, show_bounding_box=False
            ),
            eye_controls=rrb.EyeControls3D(
                kind=rrb.Eye3DKind.Orbital,
                position=[0.0, 0.0, distance],
                look_target=[0.0, 0.0, 0.0],
                eye_up=[0.0, 1.0, 0.0],
            ),
        )
        self._rec.send_blueprint(
            rrb.Blueprint(rrb.Horizontal(view, legend, column_shares=[5, 1]), collapse_panels=True)
        )

    # EvoGym's camera controls.
    def track_objects(self, *objects: str) -> None:
        """Makes the camera follow the mean x of these objects' points (EvoGym's names)."""
        for name in objects:
            if name not in self._names:
                raise ValueError(f"{name} is not a valid object name")
        self._tracked = list(objects)

    def set_pos(self, pos: Sequence[float]) -> None:
        """The view's centre, in voxels (its x is replaced while objects are tracked)."""
        self._pos = self._pair(pos, "pos")

    def set_view_size(self, view_size: Sequence[float]) -> None:
        """The view's extent in voxels; its height sets the camera's distance."""
        size = self._pair(view_size, "view_size")
        if size[0] <= 0 or size[1] <= 0:
            raise ValueError(f"view_size must be positive, got {tuple(view_size)}")
        self._view_size = size
        self._send_blueprint()

    def set_target_rps(self, target_rps: Optional[int]) -> None:
        """Accepted for EvoGym's API: the Rerun viewer plays frames at its own pace."""

    def set_resolution(self, resolution: Sequence[int]) -> None:
        """Accepted for EvoGym's API: the Rerun viewer has its own window size."""

    def hide_debug_window(self) -> None:
        """Accepted for EvoGym's API: there is no debug window."""

    def show_debug_window(self) -> None:
        """Accepted for EvoGym's API: there is no debug window."""

    def render(
        self,
        mode: str = "screen",
        verbose: bool = False,
        hide_background: bool = False,
        hide_grid: bool = False,
        hide_edges: bool = False,
        hide_boxes: bool = False,
        hide_voxels: bool = False,
    ) -> None:
        """Logs the world at the simulator's current time on the ``step`` timeline.

        ``mode`` ``"screen"`` or ``"human"`` (EvoGym's window modes) records the frame;
        ``"img"`` is refused: there is no renderer to make pixels, take them from the Rerun
        viewer instead. ``hide_voxels`` leaves the voxels out; the grid, edges and boxes
        EvoGym can hide are never drawn here."""
        if self._closed:
            raise RuntimeError("this EvoViewer is closed")
        if mode == "img":
            raise NotImplementedError(
                "EvoViewer.render('img') needs EvoGym's OpenGL renderer; spikewalk writes the "
                "frames to a Rerun recording instead (mode 'screen' or 'human')"
            )
        if mode not in ("screen", "human"):
            raise ValueError(f"mode must be 'screen', 'human' or 'img', got {mode!r}")
        rr = self._rr
        rec = self._rec
        time = self._sim.get_time()
        positions = self._sim.pos_at_time(time)
        if not self._static_logged:
            self._static_logged = True
            self._log_legend()
        rr.set_time("step", sequence=time, recording=rec)
        tracked = self._tracked
        if tracked:
            xs = np.concatenate([self._sim.object_pos_at_time(time, n)[0] for n in tracked])
            camera_x = float(np.mean(xs))
        else:
            camera_x = self._pos[0]
        rec.log("world/camera", rr.Transform3D(translation=[camera_x, self._pos[1], 0.0]))
        for name, (kinds, corners) in zip(self._names, self._voxels):
            path = f"world/objects/{name}"
            if hide_voxels or len(kinds) == 0:
                rec.log(path, rr.Clear(recursive=False))
            elif np.all(kinds == 5):
                # Fixed voxels never move: logged once, for every step.
                if path not in self._static:
                    self._static.add(path)
                    rec.log(path, self._mesh(positions, kinds, corners), static=True)
            else:
                rec.log(path, self._mesh(positions, kinds, corners))
        if verbose:
            print(f"EvoViewer: step {time} recorded")

    def _mesh(self, positions: np.ndarray, kinds: np.ndarray, corners: np.ndarray):
        rr = self._rr
        x = positions[0][corners]  # (V, 4), TL TR BR BL
        y = positions[1][corners]
        cx = x.mean(axis=1, keepdims=True)
        cy = y.mean(axis=1, keepdims=True)
        vx = x + (cx - x) * _VOXEL_INSET
        vy = y + (cy - y) * _VOXEL_INSET
        vertices = np.stack([vx, vy, np.zeros_like(vx)], axis=-1).reshape(-1, 3)
        colors = np.array([MATERIAL_COLORS.get(int(k), (38, 38, 38)) for k in kinds], np.uint8)
        for code, pairs in ((3, ((0, 1), (3, 2))), (4, ((0, 3), (1, 2)))):
            mask = kinds == code
            if mask.any():
                lengths = [np.hypot(x[mask, a] - x[mask, b], y[mask, a] - y[mask, b]) for a, b in pairs]
                ratio = (lengths[0] + lengths[1]) / 2.0
                colors[mask] = _tint(MATERIAL_COLORS[code], (ratio - 1.0) / _LENGTH_PLATEAU)
        base = 4 * np.arange(len(kinds), dtype=np.uint32)[:, None]
        triangles = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=1).reshape(-1, 3)
        return rr.Mesh3D(
            vertex_positions=vertices,
            triangle_indices=triangles,
            vertex_colors=np.repeat(colors, 4, axis=0),
            face_rendering=rr.components.MeshFaceRendering.DoubleSided,
        )

    def _log_legend(self) -> None:
        lines = ["**Materials** (actuators: lighter = expanded, darker = contracted)", ""]
        for code, name in _MATERIAL_NAMES.items():
            r, g, b = MATERIAL_COLORS[code]
            lines.append(f"- {name}: rgb({r}, {g}, {b})")
        self._rec.log(
            "legend",
            self._rr.TextDocument("\n".join(lines), media_type="text/markdown"),
            static=True,
        )

    def close(self) -> None:
        """Finishes the recording (the file is complete and readable once this returns)."""
        self._finish(timeout_sec=1e38)

    def _finish(self, timeout_sec: float) -> None:
        if self._closed:
            return
        self._closed = True
        self._rec.flush(timeout_sec=timeout_sec)
        self._rec.disconnect()

    def __enter__(self) -> "EvoViewer":
        return self

    def __exit__(self, *exc: Iterable) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort for a viewer never closed
        try:
            self._finish(timeout_sec=5.0)
        except Exception:
            pass

"""An interactive 3-D viewer of a robot and its motion in the browser (plotly, an optional extra).

``pip install trunk-kinematics[view]`` brings plotly, which ships plotly.js inside its Python
package: a saved view is one self-contained HTML file (the script embedded, no network, no
server), and in Jupyter the view shows inline (plotly's own MIME type, which JupyterLab and VS
Code render offline, or the same self-contained HTML). Plotly is imported only when ``view`` is
called.

What is drawn, in the robot's units with equal scales on the three axes: the links as the
segments between their ends ``p_0 .. p_n`` (their kinematic lines), the joints as markers, the
end effector, the base frame (x red, y green, z blue), the goal path and the current goal,
obstacles ``(x, y, z, radius)`` as spheres, and an optional workspace cloud. A trajectory gets
a slider over its steps and a play button. Hovering a joint shows its link's number, the
activation angles of the link's actuator and how far each is from its limits; when the robot
has limits, the joints are coloured by their nearness to a limit (0 in the middle of every
range, 1 at a limit, above 1 outside). Links within 1 % of the robot's reach of an obstacle
are drawn red.

Long trajectories are thinned: at most ``max_frames`` steps (2000 by default, fewer for robots
of many links so that the frames take at most about 4 MB) are embedded, evenly sampled with the
first and the last step included; the page says how many. A saved view of 100,000 steps of a
six-link robot is 7 to 8 MB (with goals, an obstacle and a workspace cloud), 4.8 MB of which
is plotly.js; of a 40-link robot, 8.6 MB (747 frames).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from trunk_kinematics import _validate
from trunk_kinematics._core import Robot, Trajectory
from trunk_kinematics._files import atomic_write_text
from trunk_kinematics._validate import positive_int as _positive_int

__all__ = ["View", "frame_steps", "limits", "view"]

_INSTALL = "the viewer needs plotly: pip install trunk-kinematics[view]"
_Array = npt.NDArray[np.float64]

#: Frames embedded at most by default.
MAX_FRAMES = 2000
#: Bytes the frames (their data and slider steps) may take before fewer are embedded.
FRAME_BUDGET = 4_000_000
#: Workspace points embedded at most (evenly sampled).
MAX_CLOUD = 10_000
#: Goal-path points embedded at most (evenly sampled, the last included).
MAX_PATH = 10_000
#: Significant digits kept of coordinates, relative to the size of the scene.
DIGITS = 6
#: A link closer than this fraction of the reach to an obstacle is drawn as touching it.
TOUCH = 0.01
#: Obstacles drawn as spheres at most: those nearest the motion (clearances use every one).
MAX_OBSTACLES = 500
#: Numbers in one piece of the clearance computation (segments x obstacles x steps).
CLEARANCE_PIECE = 1_000_000

_TEMPLATE = "plotly_white"
_CONFIG = {"responsive": True, "displaylogo": False}
# plotly.js rejects the promise of an interrupted animation with no reason (the pause button,
# or the slider moved while playing); a button's rejection is never handled, so the browser
# would log "Uncaught (in promise) undefined". The interruption is what was asked for: such
# rejections, right after plotly says it interrupted an animation, are marked handled.
_QUIET_INTERRUPTIONS = """
var gd = document.getElementById('{plot_id}');
var interrupted = -Infinity;
gd.on('plotly_animationinterrupted', function () { interrupted = Date.now(); });
window.addEventListener('unhandledrejection', function (event) {
    if (event.reason === undefined && Date.now() - interrupted < 2000) event.preventDefault();
});
"""
_LINK = "#2c3e50"
_TOUCHING = "#e31a1c"
_GOAL = "#ff7f0e"
_END = "#6a3d9a"
_FREE_JOINT = "#7f7f7f"
_NEARNESS = [[0.0, "#1a9850"], [0.6, "#fee08b"], [0.85, "#fc8d59"], [1.0, "#d73027"]]


def _require_plotly() -> Any:
    """``plotly.io``, or an ImportError that says how to install it."""
    try:
        import plotly.io as pio  # type: ignore[import-untyped]
    except ImportError as err:
        raise ImportError(f"{_INSTALL} ({err})") from err
    return pio


def frame_steps(steps: int, max_frames: int = MAX_FRAMES) -> npt.NDArray[np.int64]:
    """The steps of a trajectory of ``steps`` steps that a view embeds: all of them when there
    are at most ``max_frames``, else ``max_frames`` evenly spaced steps, the first (0) and the
    last (``steps - 1``) included, increasing.

    >>> frame_steps(5).tolist(), frame_steps(10, 4).tolist()
    ([0, 1, 2, 3, 4], [0, 3, 6, 9])
    """
    steps = _positive_int(steps, "steps")
    max_frames = _positive_int(max_frames, "max_frames")
    if steps <= max_frames:
        return np.arange(steps, dtype=np.int64)
    if max_frames == 1:
        return np.array([steps - 1], dtype=np.int64)
    # Distinct because the spacing (steps - 1) / (max_frames - 1) is at least 1.
    picked: npt.NDArray[np.int64] = np.round(np.linspace(0, steps - 1, max_frames)).astype(np.int64)
    return picked


_array = _validate.array


_finite = _validate.finite


def _angles(robot: Robot, angles: object) -> tuple[_Array, list[str] | None]:
    """(T, n, 3) activation angles and, for a ``Trajectory``, a status text per step."""
    n = robot.n
    notes = None
    if isinstance(angles, Trajectory):
        array = np.asarray(angles.angles, dtype=np.float64)
        if array.ndim != 3:
            problems = _validate.shape(array.shape[:-2])
            raise ValueError(
                f"angles: a Trajectory of {problems} problems (solve_batch with goals of shape "
                f"{_validate.shape(array.shape[:-2] + (3,))}): view one trajectory of it, e.g. "
                "its angles[k], (T, n, 3)"
            )
        names = list(angles.status_names)
        status = np.asarray(angles.status)
        error = np.asarray(angles.error, dtype=np.float64)
        if status.shape == error.shape == array.shape[:1]:
            notes = [
                f"{names[int(c)] if int(c) < len(names) else int(c)}, error {e:.1e}"
                for c, e in zip(status, error, strict=True)
            ]
    else:
        array = _array(angles, "angles")
    if array.ndim == 2:
        array = array[None]
    if array.ndim != 3 or array.shape[1:] != (n, 3):
        shape = np.shape(angles.angles) if isinstance(angles, Trajectory) else array.shape
        other = (
            f" (a trajectory of a robot of {array.shape[1]} links?)"
            if array.ndim == 3 and array.shape[2] == 3
            else ""
        )
        raise ValueError(
            f"angles: expected (n, 3) or (T, n, 3) with n = {n}, the robot's links, got shape "
            f"{_validate.shape(shape)}{other}"
        )
    if len(array) == 0:
        raise ValueError("angles: a trajectory needs at least one step")
    _finite(array, "angles", "the angle")
    return array, notes


def _goals(goals: object, steps: int) -> _Array | None:
    """Goals (T, 3), one per step (a single goal (3,) is repeated), or None."""
    return _validate.goals(goals, steps)


def _obstacles(obstacles: object) -> _Array:
    return _validate.obstacles(obstacles)


def _workspace(robot: Robot, workspace: object) -> _Array | None:
    """Workspace points (m, 3): given, or ``robot.workspace(samples, seed=0)`` for an int."""
    if workspace is None:
        return None
    if isinstance(workspace, int | np.integer) and not isinstance(workspace, bool):
        samples = _positive_int(workspace, "workspace")
        return robot.workspace(samples, seed=0)
    array = _array(workspace, "workspace")
    if array.ndim != 2 or array.shape[1] != 3 or len(array) == 0:
        raise ValueError(
            f"workspace: expected a number of samples or points (m, 3), got shape {array.shape}"
        )
    _finite(array, "workspace", "the coordinate")
    return array


def limits(robot: Robot) -> tuple[_Array, _Array]:
    """The robot's angle limits (n, 3, 2), lower and upper, and bend limits (n,), radians;
    NaN where a link has none, for an open side and for a locked angle (a 2-DOF actuator's
    last axis, a braked joint: its range is one value, with no room to be near an end of;
    ``Robot.locked`` tells them)."""
    angle = np.array(robot.angle_limits, dtype=np.float64)
    angle[np.isinf(angle)] = np.nan  # an open side is no limit
    angle[robot.locked] = np.nan
    return angle, np.array(robot.bend_limits, dtype=np.float64)


def _bends(positions: _Array) -> _Array:
    """(F, n) angles between the directions of link i-1 (the base z axis) and link i."""
    lines = np.diff(positions, axis=1)
    lines /= np.linalg.norm(lines, axis=2, keepdims=True)
    before = np.concatenate(
        [np.broadcast_to([0.0, 0.0, 1.0], lines[:, :1].shape), lines[:, :-1]], 1
    )
    cos = np.clip((lines * before).sum(axis=2), -1.0, 1.0)
    bends: _Array = np.arccos(cos)
    return bends


def _nearness(
    angles: _Array, angle_limits: _Array, bends: _Array, bend_limits: _Array
) -> tuple[_Array, _Array]:
    """Distances (F, n, 3) of the angles to their nearest limit (negative outside, NaN
    without limits) and the nearness (F, n) of each joint to a limit: the largest over its
    angles of ``1 - distance / half range`` (pi for a range open on one side) and of
    ``bend / bend limit``; NaN for a joint without limits."""
    lo, hi = angle_limits[..., 0], angle_limits[..., 1]
    with np.errstate(invalid="ignore"):
        distance = np.fmin(angles - lo, hi - angles)
        half = np.where(np.isnan(lo) | np.isnan(hi), np.pi, (hi - lo) / 2.0)
        of_angles = 1.0 - distance / np.maximum(half, 1e-12)
        of_bend = bends / np.maximum(bend_limits, 1e-12)
    everything = np.concatenate([of_angles, of_bend[..., None]], axis=2)
    nearness = np.full(everything.shape[:2], np.nan)
    limited = ~np.isnan(everything).all(axis=2)
    nearness[limited] = np.nanmax(everything[limited], axis=1)
    return distance, nearness


def _gaps(positions: _Array, obstacles: _Array) -> tuple[_Array, _Array]:
    """The distance (F, n) of each link segment to the surface of the nearest obstacle
    (negative inside one; +inf without obstacles) and of each obstacle (k,) to the nearest
    segment, in pieces of obstacles so that the work arrays stay near ``CLEARANCE_PIECE``
    numbers however many obstacles there are."""
    frames, links = positions.shape[0], positions.shape[1] - 1
    clearance = np.full((frames, links), np.inf)
    nearest = np.full(len(obstacles), np.inf)
    if len(obstacles) == 0 or frames == 0:
        return clearance, nearest
    a = positions[:, :-1, None, :]
    ab = positions[:, 1:, None, :] - a
    length2 = np.maximum((ab * ab).sum(axis=3), 1e-300)
    piece = max(1, CLEARANCE_PIECE // (frames * links))
    for start in range(0, len(obstacles), piece):
        chunk = obstacles[start : start + piece]
        c = chunk[None, None, :, :3]
        t = np.clip(((c - a) * ab).sum(axis=3) / length2, 0, 1)
        gap = np.linalg.norm(c - (a + t[..., None] * ab), axis=3) - chunk[None, None, :, 3]
        np.minimum(clearance, gap.min(axis=2), out=clearance)
        nearest[start : start + len(chunk)] = gap.min(axis=(0, 1))
    return clearance, nearest


def _clearance(positions: _Array, obstacles: _Array) -> _Array:
    """(F, n) distance of each link segment to the surface of the nearest obstacle (negative
    inside one); +inf without obstacles."""
    return _gaps(positions, obstacles)[0]


def _round(values: _Array, decimals: int) -> list[Any]:
    rounded: list[Any] = np.round(values, decimals).tolist()
    return rounded


def _deg(values: _Array) -> _Array:
    degrees: _Array = np.round(np.degrees(values), 2).astype(np.float64)
    return degrees


def _fmt(value: float, open_side: str = "inf") -> str:
    """A limit in degrees, or ``open_side`` for none."""
    return f"{math.degrees(value):.1f}" if math.isfinite(value) else open_side


class View:
    """An interactive 3-D view of a robot (made by ``view``).

    Shows inline in Jupyter (plotly's MIME type, or self-contained HTML); ``save(path)`` writes one
    self-contained HTML file. ``steps`` are the trajectory steps embedded as frames,
    ``positions`` (F, n+1, 3) the link ends drawn in them, ``total_steps`` the trajectory's
    length, and ``figure`` the plotly figure (``plotly.graph_objects.Figure``).
    """

    def __init__(
        self, spec: dict[str, Any], steps: npt.NDArray[np.int64], positions: _Array, total: int
    ) -> None:
        self._spec = spec
        self.steps = steps
        self.positions = positions
        self.total_steps = total

    @property
    def spec(self) -> dict[str, Any]:
        """The figure as plotly.js reads it: ``data``, ``layout`` and ``frames``."""
        return self._spec

    @property
    def figure(self) -> Any:
        """The view as a ``plotly.graph_objects.Figure``, to restyle or show with plotly (built
        and validated on each call: some seconds for thousands of frames)."""
        _require_plotly()
        import plotly.graph_objects as go  # type: ignore[import-untyped]

        spec = dict(self._spec)
        if "frames" in spec:
            # plotly.js takes a frame's trace type from the trace it updates; plotly.py wants it.
            kinds = [trace["type"] for trace in spec["data"]]
            spec["frames"] = [
                {
                    **frame,
                    "data": [
                        {"type": kinds[t], **one}
                        for t, one in zip(frame["traces"], frame["data"], strict=True)
                    ],
                }
                for frame in spec["frames"]
            ]
        figure = go.Figure(spec)
        figure.update_layout(template=_TEMPLATE)
        return figure

    def _themed(self) -> dict[str, Any]:
        """The spec with plotly's white template written out (plotly.js cannot look it up)."""
        pio = _require_plotly()
        template = pio.templates[_TEMPLATE].to_plotly_json()
        return {**self._spec, "layout": {**self._spec["layout"], "template": template}}

    def _html(self, full_html: bool) -> str:
        pio = _require_plotly()
        html: str = pio.to_html(
            self._themed(),
            include_plotlyjs=True,
            include_mathjax=False,
            full_html=full_html,
            auto_play=False,
            validate=False,
            div_id=None if not full_html else "trunk-kinematics-view",
            default_height="100vh" if full_html else "640px",
            config=_CONFIG,
            post_script=_QUIET_INTERRUPTIONS,
        )
        return html

    def to_html(self) -> str:
        """The view as one self-contained HTML page (plotly.js embedded, no network needed)."""
        html = self._html(full_html=True)
        title = self._spec["layout"]["meta"]["title"]
        escaped = _escape(title)
        extra = f"<title>{escaped}</title><style>html, body {{ margin: 0; }}</style>"
        return html.replace("<head>", f"<head>\n    {extra}", 1)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the view to ``path`` (.html or .htm), one self-contained file; return it."""
        if not isinstance(path, str | os.PathLike) or str(path) == "":
            raise ValueError(f"path: expected a non-empty str or os.PathLike, got {path!r}")
        out = Path(path)
        if out.suffix.lower() not in (".html", ".htm"):
            raise ValueError(f"path: {out}: expected an .html file name")
        atomic_write_text(out, self.to_html())
        return out

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> dict[str, Any]:
        """Jupyter's display: plotly's own MIME type (JupyterLab, VS Code) and, for front ends
        without plotly's extension, a self-contained HTML fragment."""
        return {
            "application/vnd.plotly.v1+json": {**self._themed(), "config": _CONFIG},
            "text/html": self._html(full_html=False),
        }

    def __repr__(self) -> str:
        return f"View({len(self.steps)} of {self.total_steps} steps)"


def view(
    robot: Robot,
    angles: npt.ArrayLike | Trajectory,
    *,
    goals: npt.ArrayLike | None = None,
    obstacles: npt.ArrayLike | None = None,
    workspace: int | npt.ArrayLike | None = None,
    title: str | None = None,
    max_frames: int = MAX_FRAMES,
) -> View:
    """An interactive 3-D view of ``robot`` at ``angles``, shown inline in Jupyter, saved as one
    self-contained HTML file with ``.save("motion.html")``.

    ``angles``: one configuration (n, 3), a trajectory (T, n, 3), or a ``Trajectory`` (its
    status and error are shown per step). ``goals``: one goal (3,) or one per step (T, 3),
    drawn as a path with the current goal. ``obstacles``: (k, 4) rows ``(x, y, z, radius)``,
    drawn as spheres. ``workspace``: points (m, 3), or a number of samples for
    ``robot.workspace(samples, seed=0)``, drawn as a cloud (at most 10,000 points embedded).
    ``title``: the page's title (default: the robot's name). ``max_frames``: steps embedded at
    most (evenly sampled, the last included; see ``frame_steps``). Bad input raises
    ``ValueError`` naming the argument; a missing plotly raises ``ImportError``.
    """
    if not isinstance(robot, Robot):
        raise ValueError(f"robot: expected a trunk_kinematics.Robot, got {type(robot).__name__}")
    array, notes = _angles(robot, angles)
    total = len(array)
    goal_array = _goals(goals, total)
    obstacle_array = _obstacles(obstacles)
    cloud = _workspace(robot, workspace)
    if title is not None and not isinstance(title, str):
        raise ValueError(f"title: expected a str or None, got {type(title).__name__}")
    max_frames = _positive_int(max_frames, "max_frames")
    _require_plotly()
    builder = _Builder(robot, array, notes, goal_array, obstacle_array, cloud, title)
    steps = frame_steps(total, max_frames)
    if len(steps) > 1:
        per_frame = builder.frame_size(int(steps[-1]))
        affordable = max(2, FRAME_BUDGET // per_frame)
        if affordable < len(steps):
            steps = frame_steps(total, affordable)
    return builder.build(steps)


class _Builder:
    """The figure of a view: static traces, then one frame per embedded step."""

    def __init__(
        self,
        robot: Robot,
        angles: _Array,
        notes: list[str] | None,
        goals: _Array | None,
        obstacles: _Array,
        cloud: _Array | None,
        title: str | None,
    ) -> None:
        self.robot = robot
        self.angles = angles
        self.notes = notes
        self.goals = goals
        self.obstacles = obstacles
        self.drawn = self._drawn_obstacles()
        self.cloud = None if cloud is None else cloud[frame_steps(len(cloud), MAX_CLOUD)]
        self.title = title if title is not None else (robot.name or "trunk-kinematics")
        self.angle_limits, self.bend_limits = limits(robot)
        self.locked, self.lock_values = robot.locked, robot.lock_values
        self.limited = ~(np.isnan(self.angle_limits).all(axis=(1, 2)) & np.isnan(self.bend_limits))
        self.units = f" {robot.units}" if robot.units else ""
        self.reach = robot.total_length
        # Decimals that keep DIGITS significant digits of the scene's size.
        size = max(self.reach, float(np.abs(obstacles[:, :3]).max(initial=0.0)))
        if goals is not None:
            size = max(size, float(np.abs(goals).max(initial=0.0)))
        self.decimals = max(0, DIGITS - 1 - math.floor(math.log10(size)))
        self.static = self._static()
        # The traces that move: links, touching links, joints with and without limits, end
        # effector, current goal.
        self.dynamic = list(range(len(self.static), len(self.static) + 6))

    def _drawn_obstacles(self) -> npt.NDArray[np.int64]:
        """The obstacles drawn as spheres: every one up to ``MAX_OBSTACLES``, else the
        ``MAX_OBSTACLES`` nearest the motion (sampled at up to 200 steps), in their order."""
        count = len(self.obstacles)
        if count <= MAX_OBSTACLES:
            return np.arange(count, dtype=np.int64)
        sample = frame_steps(len(self.angles), 200)
        _, nearest = _gaps(self.robot.fk_batch(self.angles[sample]), self.obstacles)
        picked = np.sort(np.argsort(nearest, kind="stable")[:MAX_OBSTACLES])
        return picked.astype(np.int64)

    # One step's dynamic data -------------------------------------------------------------

    def _step(self, positions: _Array, steps: npt.NDArray[np.int64]) -> list[dict[str, Any]]:
        """Per step: the dynamic traces' data (links, touching links, joints with and without
        limits, end effector, current goal) and the title."""
        angles = self.angles[steps]
        bends = _bends(positions)
        distance, nearness = _nearness(angles, self.angle_limits, bends, self.bend_limits)
        clearance = _clearance(positions, self.obstacles)
        d = self.decimals
        out = []
        for f, step in enumerate(steps):
            p = positions[f]
            custom = np.concatenate(
                [
                    _deg(angles[f]),
                    np.nan_to_num(_deg(distance[f])),
                    _deg(bends[f])[:, None],
                    np.round(np.nan_to_num(nearness[f]), 3)[:, None],
                    np.round(np.nan_to_num(clearance[f], posinf=0.0), d)[:, None],
                ],
                axis=1,
            )
            touch: dict[str, list[Any]] = {"x": [], "y": [], "z": []}
            for i in np.flatnonzero(clearance[f] <= TOUCH * self.reach):
                for k, axis in enumerate("xyz"):
                    touch[axis] += [*_round(p[i : i + 2, k], d), None]
            traces: list[dict[str, Any]] = [_xyz(p, d), touch]
            for mask in (self.limited, ~self.limited):
                joint: dict[str, Any] = dict(_xyz(p[:-1][mask], d))
                joint["customdata"] = custom[mask].tolist()
                if mask is self.limited:
                    joint["marker"] = {"color": np.round(nearness[f][mask], 3).tolist()}
                traces.append(joint)
            traces.append(_xyz(p[-1:], d))
            traces.append({} if self.goals is None else _xyz(self.goals[step][None], d))
            out.append({"data": traces, "title": self._title(int(step), nearness[f])})
        return out

    def _title(self, step: int, nearness: _Array) -> str:
        """The title: the name, then a line on the step (its status for a ``Trajectory``) and
        the joint nearest a limit."""
        total = len(self.angles)
        # Steps counted from 1, as in the GIF's titles and the demo's table.
        parts = [f"step {step + 1} of {total}"] if total > 1 else []
        if self.notes is not None:
            parts.append(self.notes[step])
        if self.limited.any():
            i = int(np.nanargmax(nearness))
            parts.append(f"nearest a limit: link {i + 1} at {nearness[i]:.0%}")
        if not parts:
            return _escape(self.title)
        return f"{_escape(self.title)}<br><span style='font-size:13px'>{' · '.join(parts)}</span>"

    def frame_size(self, step: int) -> int:
        """Bytes of one frame's JSON and its slider step (an estimate for the budget)."""
        steps = np.array([step], dtype=np.int64)
        positions = self.robot.fk_batch(self.angles[steps])
        frame = self._frame(self._step(positions, steps)[0], step)
        return len(json.dumps(frame)) + len(json.dumps(_slider_step(step)))

    def _frame(self, data: dict[str, Any], step: int) -> dict[str, Any]:
        return {
            "name": str(step),
            "data": data["data"],
            "traces": self.dynamic,
            "layout": {"title": {"text": data["title"]}},
        }

    # The figure ---------------------------------------------------------------------------

    def build(self, steps: npt.NDArray[np.int64]) -> View:
        positions = self.robot.fk_batch(self.angles[steps])
        data = list(self.static)
        per_step = self._step(positions, steps)
        data += self._dynamic(per_step[0])
        layout = self._layout(positions, steps, per_step[0]["title"])
        spec: dict[str, Any] = {"data": data, "layout": layout}
        if len(steps) > 1:
            spec["frames"] = [
                self._frame(one, int(step)) for one, step in zip(per_step, steps, strict=True)
            ]
        return View(spec, steps, positions, len(self.angles))

    def _static(self) -> list[dict[str, Any]]:
        d = self.decimals
        data: list[dict[str, Any]] = []
        if self.cloud is not None:
            data.append(
                {
                    "type": "scatter3d",
                    "mode": "markers",
                    "name": f"workspace ({len(self.cloud)} samples)",
                    **_xyz(self.cloud, d),
                    "marker": {"size": 1.5, "color": "#1f77b4", "opacity": 0.25},
                    "hoverinfo": "skip",
                }
            )
        if len(self.obstacles):
            data.append(self._spheres())
        length = 0.15 * self.reach
        for k, (axis, color) in enumerate(
            zip("xyz", ["#d62728", "#2ca02c", "#1f77b4"], strict=True)
        ):
            tip = np.zeros(3)
            tip[k] = length
            data.append(
                {
                    "type": "scatter3d",
                    "mode": "lines",
                    "name": "base frame",
                    "legendgroup": "base",
                    "showlegend": k == 0,
                    **_xyz(np.stack([np.zeros(3), tip]), d),
                    "line": {"color": color, "width": 6},
                    "hovertemplate": f"base {axis} axis<extra></extra>",
                }
            )
        if self.goals is not None:
            path = self.goals[frame_steps(len(self.goals), MAX_PATH)]
            data.append(
                {
                    "type": "scatter3d",
                    "mode": "lines",
                    "name": "goal path",
                    **_xyz(path, d),
                    "line": {"color": _GOAL, "width": 2},
                    "hoverinfo": "skip",
                }
            )
        return data

    def _spheres(self) -> dict[str, Any]:
        """The obstacles as one mesh of UV spheres."""
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 17)[:-1], np.linspace(0, np.pi, 9))
        unit = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], -1)
        rows, cols = u.shape
        grid = np.arange(rows * cols).reshape(rows, cols)
        right = np.roll(grid, -1, axis=1)
        quads = np.stack([grid[:-1], right[:-1], right[1:], grid[1:]], -1).reshape(-1, 4)
        triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
        points: list[_Array] = []
        faces: list[npt.NDArray[np.int64]] = []
        text: list[str] = []
        for k, (x, y, z, r) in zip(self.drawn, self.obstacles[self.drawn], strict=True):
            points.append(unit.reshape(-1, 3) * r + [x, y, z])
            faces.append(triangles + len(faces) * rows * cols)
            text += [f"obstacle {k + 1}: centre ({x:g}, {y:g}, {z:g}), radius {r:g}{self.units}"]
            text += [text[-1]] * (rows * cols - 1)
        vertices = np.concatenate(points)
        ijk = np.concatenate(faces)
        return {
            "type": "mesh3d",
            "name": "obstacles",
            "showlegend": True,
            **_xyz(vertices, self.decimals),
            "i": ijk[:, 0].tolist(),
            "j": ijk[:, 1].tolist(),
            "k": ijk[:, 2].tolist(),
            "color": "#969696",
            "opacity": 0.35,
            "flatshading": False,
            "text": text,
            "hovertemplate": "%{text}<extra></extra>",
        }

    def _hover(self, i: int) -> str:
        """The hover text of link ``i`` (0-based): customdata columns 0-2 angles, 3-5 their
        distances to a limit, 6 bend, 7 nearness, 8 clearance."""
        locked = self.locked[i]
        if locked.all():
            kind = "braked joint at its base: rigidly attached to its parent"
        else:
            kind = f"{3 - int(locked.sum())}-DOF actuator at its base" if locked.any() else ""
        lines = [f"<b>link {i + 1}</b> ({kind or 'actuator at its base'})"]
        for a, axis in enumerate("xyz"):
            text = f"t<sub>{axis}</sub> %{{customdata[{a}]:.2f}}°"
            lo, hi = self.angle_limits[i, a]
            if locked[a]:
                text += f" locked at {_fmt(float(self.lock_values[i, a]))}°"
            elif not (math.isnan(lo) and math.isnan(hi)):
                text += (
                    f" in [{_fmt(lo, '-inf')}, {_fmt(hi, 'inf')}]°: "
                    f"%{{customdata[{a + 3}]:.1f}}° to spare"
                )
            lines.append(text)
        bend = "bend %{customdata[6]:.1f}°"
        if not math.isnan(self.bend_limits[i]):
            bend += f" of at most {_fmt(float(self.bend_limits[i]))}°"
        lines.append(bend)
        if self.limited[i]:
            lines.append("nearness to a limit %{customdata[7]:.0%}")
        elif not locked.any():
            lines.append("no limits")
        if len(self.obstacles):
            lines.append(f"clearance to obstacles %{{customdata[8]:.3g}}{self.units}")
        return "<br>".join(lines) + "<extra></extra>"

    def _dynamic(self, first: dict[str, Any]) -> list[dict[str, Any]]:
        links, touching, limited, free, end, goal = first["data"]
        have = np.arange(self.robot.n)
        return [
            {
                "type": "scatter3d",
                "mode": "lines",
                "name": "links",
                **links,
                "line": {"color": _LINK, "width": 9},
                "hoverinfo": "skip",
            },
            {
                "type": "scatter3d",
                "mode": "lines",
                "name": f"touching an obstacle (within {TOUCH:.0%} of the reach)",
                **touching,
                "line": {"color": _TOUCHING, "width": 12},
                "hoverinfo": "skip",
                "showlegend": bool(len(self.obstacles)),
            },
            {
                "type": "scatter3d",
                "mode": "markers",
                "name": "joints (nearness to a limit)",
                **limited,
                "marker": {
                    **limited.get("marker", {}),
                    "size": 7,
                    "cmin": 0.0,
                    "cmax": 1.0,
                    "colorscale": _NEARNESS,
                    "showscale": True,
                    "colorbar": {"title": {"text": "nearness<br>to a limit"}, "len": 0.5},
                    "line": {"color": "#000000", "width": 1},
                },
                "hovertemplate": [self._hover(i) for i in have[self.limited]],
                "showlegend": bool(self.limited.any()),
            },
            {
                "type": "scatter3d",
                "mode": "markers",
                "name": "joints" + (" (no limits)" if self.limited.any() else ""),
                **free,
                "marker": {"size": 6, "color": _FREE_JOINT},
                "hovertemplate": [self._hover(i) for i in have[~self.limited]],
                "showlegend": bool((~self.limited).any()),
            },
            {
                "type": "scatter3d",
                "mode": "markers",
                "name": "end effector",
                **end,
                "marker": {"size": 6, "color": _END, "symbol": "diamond"},
                "hovertemplate": "end effector (%{x:.4g}, %{y:.4g}, %{z:.4g})"
                f"{self.units}<extra></extra>",
            },
            {
                "type": "scatter3d",
                "mode": "markers",
                "name": "goal",
                **(goal or {"x": [], "y": [], "z": []}),
                "marker": {"size": 5, "color": _GOAL, "symbol": "cross"},
                "hovertemplate": "goal (%{x:.4g}, %{y:.4g}, %{z:.4g})"
                f"{self.units}<extra></extra>",
                "showlegend": self.goals is not None,
            },
        ]

    def _layout(
        self, positions: _Array, steps: npt.NDArray[np.int64], title: str
    ) -> dict[str, Any]:
        boxes = [positions.reshape(-1, 3), np.zeros((1, 3)), np.eye(3) * 0.15 * self.reach]
        if self.goals is not None:
            boxes.append(self.goals)
        if len(self.obstacles):
            r = self.obstacles[:, 3:4]
            boxes += [self.obstacles[:, :3] - r, self.obstacles[:, :3] + r]
        if self.cloud is not None:
            boxes.append(self.cloud)
        everything = np.concatenate(boxes)
        low, high = everything.min(axis=0), everything.max(axis=0)
        center = (low + high) / 2.0
        half = float((high - low).max()) / 2.0 * 1.05 or 1.0
        unit = f" ({self.robot.units})" if self.robot.units else ""
        scene: dict[str, Any] = {
            f"{axis}axis": {
                "range": [float(center[k] - half), float(center[k] + half)],
                "title": {"text": f"{axis}{unit}"},
                "autorange": False,
            }
            for k, axis in enumerate("xyz")
        }
        scene["aspectmode"] = "cube"
        scene["camera"] = {"eye": {"x": 1.5, "y": -1.5, "z": 0.9}}
        total = len(self.angles)
        if len(steps) == 1 < total:
            note = f"{total:,} steps; only step {int(steps[0])} embedded"
        elif len(steps) < total:
            note = (
                f"{total:,} steps; {len(steps):,} embedded, evenly sampled (one in "
                f"{(total - 1) / (len(steps) - 1):.3g}, the first and the last included)"
            )
        else:
            note = f"{total:,} step{'s' if total > 1 else ''}, all embedded"
        if self.limited.any():
            note += "; joints coloured by nearness to a limit (1 = at a limit)"
        if len(self.drawn) < len(self.obstacles):
            note += (
                f"; {len(self.obstacles):,} obstacles, the {len(self.drawn):,} nearest the motion "
                "drawn (clearances use every one)"
            )
        layout: dict[str, Any] = {
            "title": {"text": title, "x": 0.02, "xanchor": "left", "y": 0.98, "yanchor": "top"},
            "scene": scene,
            "margin": {"l": 0, "r": 0, "t": 90, "b": 0},
            "legend": {"x": 0.01, "y": 0.92, "bgcolor": "rgba(255,255,255,0.6)"},
            "uirevision": "view",
            "meta": {"title": self.title, "total_steps": total, "embedded": len(steps)},
            "annotations": [
                {
                    "text": note,
                    "xref": "paper",
                    "yref": "paper",
                    "x": 0.01,
                    "y": 1.0,
                    "xanchor": "left",
                    "yanchor": "bottom",
                    "showarrow": False,
                    "font": {"size": 11, "color": "#555555"},
                }
            ],
        }
        if len(steps) > 1:
            layout["margin"]["b"] = 90
            layout["sliders"] = [
                {
                    "active": 0,
                    "steps": [_slider_step(int(s)) for s in steps],
                    "currentvalue": {"prefix": "step ", "font": {"size": 13, "color": "#2a3f5f"}},
                    "x": 0.12,
                    "len": 0.86,
                    "y": 0.02,
                    "pad": {"t": 10, "b": 10},
                    "ticklen": 0,
                    "minorticklen": 0,
                    "tickcolor": "rgba(0,0,0,0)",
                    "font": {"color": "rgba(0,0,0,0)", "size": 1},
                    "transition": {"duration": 0},
                }
            ]
            layout["updatemenus"] = [
                {
                    "type": "buttons",
                    "direction": "left",
                    "x": 0.0,
                    "y": 0.02,
                    "xanchor": "left",
                    "yanchor": "top",
                    "pad": {"t": 45, "r": 10},
                    "showactive": False,
                    "buttons": [
                        {
                            "label": "▶",
                            "method": "animate",
                            "args": [
                                None,
                                {
                                    "mode": "immediate",
                                    "fromcurrent": True,
                                    "frame": {"duration": 40, "redraw": True},
                                    "transition": {"duration": 0},
                                },
                            ],
                        },
                        {
                            "label": "❚❚",
                            "method": "animate",
                            "args": [
                                [None],
                                {
                                    "mode": "immediate",
                                    "frame": {"duration": 0, "redraw": False},
                                    "transition": {"duration": 0},
                                },
                            ],
                        },
                    ],
                }
            ]
        return layout


def _escape(text: str) -> str:
    """``text`` for HTML (plotly's titles take HTML tags)."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _slider_step(step: int) -> dict[str, Any]:
    return {
        "label": str(step + 1),
        "method": "animate",
        "args": [
            [str(step)],
            {
                "mode": "immediate",
                "frame": {"duration": 0, "redraw": True},
                "transition": {"duration": 0},
            },
        ],
    }


def _xyz(points: _Array, decimals: int) -> dict[str, list[Any]]:
    """Trace coordinates ``x``, ``y``, ``z`` of points (m, 3), rounded."""
    return {axis: _round(points[:, k], decimals) for k, axis in enumerate("xyz")}

"""The figure of a view, as plotly.js reads it: the static traces (workspace cloud, obstacles,
base frame, goal path), one frame of moving traces per embedded step (links, links touching an
obstacle, joints coloured by their nearness to a limit with their hover texts, end effector,
current goal), the layout (equal axis scales, the slider and play button)."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import numpy.typing as npt

from trunk_kinematics._core import Robot
from trunk_kinematics._view_data import frame_steps, limits, nearest_obstacles, shifted_margins
from trunk_kinematics._view_page import View, _escape

_Array = npt.NDArray[np.float64]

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

_LINK = "#2c3e50"
_TOUCHING = "#e31a1c"
_GOAL = "#ff7f0e"
_END = "#6a3d9a"
_FREE_JOINT = "#7f7f7f"
_NEARNESS = [[0.0, "#1a9850"], [0.6, "#fee08b"], [0.85, "#fc8d59"], [1.0, "#d73027"]]


def _round(values: _Array, decimals: int) -> list[Any]:
    rounded: list[Any] = np.round(values, decimals).tolist()
    return rounded


def _deg(values: _Array) -> _Array:
    degrees: _Array = np.round(np.degrees(values), 2).astype(np.float64)
    return degrees


def _fmt(value: float, open_side: str = "inf") -> str:
    """A limit in degrees, or ``open_side`` for none."""
    return f"{math.degrees(value):.1f}" if math.isfinite(value) else open_side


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
        offsets: _Array | None = None,
        path: _Array | None = None,
        tube_radius: float = 0.0,
    ) -> None:
        self.robot = robot
        self.angles = angles
        self.offsets = offsets
        self.path = None if path is None else path[frame_steps(len(path), MAX_PATH)]
        self.tube_radius = tube_radius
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
        if self.path is not None:
            size = max(size, float(np.abs(self.path).max(initial=0.0)))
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
        if self.offsets is not None:
            # Seen from the base of the step in the middle of the sample (the feed axis).
            seen = self.obstacles.copy()
            seen[:, :3] -= self.offsets[sample[len(sample) // 2]]
            return nearest_obstacles(self.robot, self.angles[sample], seen, MAX_OBSTACLES)
        return nearest_obstacles(self.robot, self.angles[sample], self.obstacles, MAX_OBSTACLES)

    def positions(self, steps: npt.NDArray[np.int64]) -> _Array:
        """The link ends of the steps (F, n + 1, 3), each robot's base on the feed axis when
        the trajectory has depths."""
        positions = self.robot.fk_batch(self.angles[steps])
        if self.offsets is not None:
            positions = positions + self.offsets[steps][:, None, :]
        return positions

    # One step's dynamic data -------------------------------------------------------------

    def _step(self, positions: _Array, steps: npt.NDArray[np.int64]) -> list[dict[str, Any]]:
        """Per step: the dynamic traces' data (links, touching links, joints with and without
        limits, end effector, current goal) and the title."""
        angles = self.angles[steps]
        offsets = None if self.offsets is None else self.offsets[steps]
        bends, distance, nearness, clearance = shifted_margins(
            self.robot, angles, self.obstacles, offsets
        )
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
        positions = self.positions(steps)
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
        positions = self.positions(steps)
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
        if self.path is not None:
            data.append(self._tube())
        if self.offsets is not None:
            data.append(self._port())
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

    def _tube(self) -> dict[str, Any]:
        """The path as a tube of radius ``tube_radius``: a ring of 12 points about each sample,
        perpendicular to the path there, consecutive rings joined by triangles."""
        path, r = self.path, self.tube_radius
        assert path is not None
        tangent = np.gradient(path, axis=0)
        tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-300)
        helper = np.where(np.abs(tangent[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
        a = np.cross(tangent, helper)
        a /= np.linalg.norm(a, axis=1, keepdims=True)
        b = np.cross(tangent, a)
        angle = np.linspace(0.0, 2.0 * np.pi, 13)[:-1]
        ring = np.cos(angle)[None, :, None] * a[:, None] + np.sin(angle)[None, :, None] * b[:, None]
        vertices = (path[:, None, :] + r * ring).reshape(-1, 3)
        grid = np.arange(len(path) * 12).reshape(len(path), 12)
        right = np.roll(grid, -1, axis=1)
        quads = np.stack([grid[:-1], right[:-1], right[1:], grid[1:]], -1).reshape(-1, 4)
        ijk = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
        return {
            "type": "mesh3d",
            "name": f"path (tube of radius {r:g}{self.units})",
            "showlegend": True,
            **_xyz(vertices, self.decimals),
            "i": ijk[:, 0].tolist(),
            "j": ijk[:, 1].tolist(),
            "k": ijk[:, 2].tolist(),
            "color": "#9467bd",
            "opacity": 0.2,
            "hoverinfo": "skip",
        }

    def _port(self) -> dict[str, Any]:
        """The port at the origin that the feed axis (z) goes through: a ring in the xy
        plane."""
        r = max(2.0 * self.tube_radius, 0.04 * self.reach)
        angle = np.linspace(0.0, 2.0 * np.pi, 33)
        ring = np.stack([r * np.cos(angle), r * np.sin(angle), np.zeros_like(angle)], axis=1)
        return {
            "type": "scatter3d",
            "mode": "lines",
            "name": "port (feed along z)",
            **_xyz(ring, self.decimals),
            "line": {"color": "#8c564b", "width": 5},
            "hoverinfo": "skip",
        }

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
        if self.path is not None:
            boxes += [self.path - self.tube_radius, self.path + self.tube_radius]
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

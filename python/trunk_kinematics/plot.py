"""3-D pictures and animations of a robot (matplotlib, an optional extra).

``pip install trunk-kinematics[plot]`` brings matplotlib and pillow; they are imported only when
a function here is called, so the rest of the package works without them.

Links are drawn as segments between their ends ``p_0 .. p_n`` (the kinematic lines, so a curved
link is drawn as its chord), joints as markers, the base frame as three short axes (x red,
y green, z blue), an optional goal as a star, an optional goal path as a line and optional
obstacles, rows ``(x, y, z, radius)``, as spheres. The three axes always have equal scales and
are labelled in the robot's ``units`` (when it has them); every picture has a title and a
legend of what it draws, and every frame of an animation shows its step number in the title.

``plot_workspace`` draws a sampled workspace (``Robot.workspace``): a 3-D point cloud of end
effectors, or a 2-D density histogram of the samples in a slab around a coordinate plane.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from trunk_kinematics._core import Robot, Trajectory
from trunk_kinematics._files import atomic_path
from trunk_kinematics._validate import goals as _goals
from trunk_kinematics._validate import obstacles as _obstacles
from trunk_kinematics._validate import positive_int as _positive_int
from trunk_kinematics._validate import positive_number
from trunk_kinematics._validate import robot as _robot
from trunk_kinematics._validate import shape as _shape
from trunk_kinematics._validate import title as _title

if TYPE_CHECKING:
    from matplotlib.axes import Axes

# mpl_toolkits.mplot3d has no type information: its axes and lines are handled as Any.
Axes3D = Any
Line3D = Any

__all__ = ["animate", "plot", "plot_workspace"]

_INSTALL = "plotting needs matplotlib and pillow: pip install trunk-kinematics[plot]"
_Array = npt.NDArray[np.float64]

#: The frame rates an animation may have: a GIF holds frame durations of 10 ms to 655 s.
MIN_FPS = 0.01
MAX_FPS = 100.0


def _require_matplotlib() -> Any:
    """``matplotlib.pyplot``, or an ImportError that says how to install it."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise ImportError(f"{_INSTALL} ({err})") from err
    return plt


def _finite(value: object, name: str, shape: tuple[int | None, ...], what: str) -> _Array:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: cannot be read as a numeric array ({err})") from err
    ok = array.ndim == len(shape) and all(
        want is None or got == want for got, want in zip(array.shape, shape, strict=False)
    )
    if not ok:
        raise ValueError(f"{name}: expected shape {what}, got {_shape(array.shape)}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name}: values must be finite")
    return array


def _steps(robot: Robot, trajectory: Trajectory, name: str) -> _Array:
    """The angles (T, n, 3) of a ``Trajectory`` of ``robot`` (a solve_trajectory's, or one row
    of a batch of trajectories)."""
    angles = np.asarray(trajectory.angles, dtype=np.float64)
    if angles.ndim != 3 or angles.shape[1:] != (robot.n, 3) or len(angles) == 0:
        raise ValueError(
            f"{name}: expected a Trajectory of steps (T, {robot.n}, 3), got one of shape "
            f"{angles.shape} (a batch of trajectories: pass one row, traj[b])"
        )
    return angles


def _goal(goal: object) -> _Array | None:
    return None if goal is None else _finite(goal, "goal", (3,), "(3,)")


def _name(robot: Robot) -> str:
    """How a picture's title names the robot."""
    links = f"{robot.n} link" + ("" if robot.n == 1 else "s")
    return f"{robot.name} ({links})" if robot.name else f"trunk robot, {links}"


def _unit(robot: Robot) -> str:
    return f" ({robot.units})" if robot.units else ""


def _legend(ax: Any) -> None:
    ax.legend(loc="upper left", fontsize="small", framealpha=0.8)


def _axes(ax: object) -> Axes3D:
    if getattr(ax, "name", None) != "3d":
        raise ValueError(
            "ax: expected 3-D matplotlib Axes (e.g. fig.add_subplot(projection='3d')), "
            f"got {type(ax).__name__}"
        )
    return ax


def _frame_length(robot: Robot) -> float:
    return 0.15 * robot.total_length


def _extent(
    robot: Robot,
    points: _Array,
    goal: _Array | None,
    obstacles: _Array,
    goals: _Array | None = None,
) -> _Array:
    """(2, 3) lower and upper corners of everything drawn."""
    boxes = [points.reshape(-1, 3), np.zeros((1, 3)), np.eye(3) * _frame_length(robot)]
    if goal is not None:
        boxes.append(goal[None, :])
    if goals is not None:
        boxes.append(goals)
    if len(obstacles):
        r = obstacles[:, 3:4]
        boxes += [obstacles[:, :3] - r, obstacles[:, :3] + r]
    everything = np.concatenate(boxes)
    return np.stack([everything.min(axis=0), everything.max(axis=0)])


def _set_equal(ax: Axes3D, extent: _Array) -> None:
    """Cubic limits around ``extent`` with equal scales on the three axes."""
    center = extent.mean(axis=0)
    half = float((extent[1] - extent[0]).max()) / 2.0 * 1.05
    if not half > 0.0:
        half = 1.0
    ax.set_xlim(center[0] - half, center[0] + half)
    ax.set_ylim(center[1] - half, center[1] + half)
    ax.set_zlim(center[2] - half, center[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))


def _scene(
    ax: Axes3D,
    robot: Robot,
    goal: _Array | None,
    obstacles: _Array,
    goals: _Array | None = None,
) -> tuple[Line3D, Line3D, Line3D]:
    """Draw what does not move, with legend labels and axis labels in the robot's units;
    return the (empty) artists of links, joints and end effector."""
    length = _frame_length(robot)
    for k, color in enumerate(["tab:red", "tab:green", "tab:blue"]):
        tip = np.zeros(3)
        tip[k] = length
        ax.plot(
            [0.0, tip[0]],
            [0.0, tip[1]],
            [0.0, tip[2]],
            color=color,
            linewidth=1.5,
            label=f"base frame {'xyz'[k]}",
        )
    u, v = np.meshgrid(np.linspace(0.0, 2.0 * np.pi, 24), np.linspace(0.0, np.pi, 12))
    for k, (x, y, z, r) in enumerate(obstacles):
        ax.plot_surface(
            x + r * np.cos(u) * np.sin(v),
            y + r * np.sin(u) * np.sin(v),
            z + r * np.cos(v),
            color="tab:gray",
            alpha=0.35,
            linewidth=0.0,
            label="obstacle" if k == 0 else None,
        )
    if goals is not None:
        ax.plot(
            goals[:, 0],
            goals[:, 1],
            goals[:, 2],
            color="tab:orange",
            linewidth=1.0,
            label="goal path",
        )
    if goal is not None:
        ax.plot(
            [goal[0]],
            [goal[1]],
            [goal[2]],
            linestyle="",
            marker="*",
            markersize=14,
            color="tab:orange",
            label="goal",
        )
    (links,) = ax.plot(
        [], [], [], color="#2c3e50", linewidth=3.0, solid_capstyle="round", label="links"
    )
    (joints,) = ax.plot(
        [], [], [], linestyle="", marker="o", markersize=6, color="black", label="joints"
    )
    (end,) = ax.plot(
        [],
        [],
        [],
        linestyle="",
        marker="D",
        markersize=7,
        color="tab:purple",
        label="end effector",
    )
    unit = _unit(robot)
    ax.set_xlabel(f"x{unit}")
    ax.set_ylabel(f"y{unit}")
    ax.set_zlabel(f"z{unit}")
    return links, joints, end


def _pose(artists: tuple[Line3D, Line3D, Line3D], positions: _Array) -> None:
    links, joints, end = artists
    links.set_data_3d(positions[:, 0], positions[:, 1], positions[:, 2])
    joints.set_data_3d(positions[:-1, 0], positions[:-1, 1], positions[:-1, 2])
    end.set_data_3d(positions[-1:, 0], positions[-1:, 1], positions[-1:, 2])


def plot(
    robot: Robot,
    angles: npt.ArrayLike | Trajectory,
    ax: Axes | None = None,
    goal: npt.ArrayLike | None = None,
    obstacles: npt.ArrayLike | None = None,
    *,
    goals: npt.ArrayLike | None = None,
    title: str | None = None,
) -> Axes:
    """Draw ``robot`` at activation ``angles`` (n, 3) on 3-D axes and return them (for a
    ``Trajectory``, at its last step).

    ``ax``: 3-D matplotlib Axes to draw on (a new figure when None). ``goal``: a point (3,)
    drawn as a star. ``obstacles``: (k, 4) rows ``(x, y, z, radius)`` drawn as spheres.
    ``goals``: a goal path (m, 3) drawn as a line. ``title``: the title (default: the robot's
    name and number of links). The limits contain everything drawn, with equal scales; the
    axes are labelled in ``robot.units`` and a legend names what is drawn. Bad input raises
    ``ValueError``; a missing matplotlib raises ``ImportError``.
    """
    robot = _robot(robot)
    if isinstance(angles, Trajectory):
        angles = _steps(robot, angles, "angles")[-1]
    positions = robot.fk(angles).positions
    goal_array = _goal(goal)
    obstacle_array = _obstacles(obstacles)
    goal_path = _goals(goals)
    heading = _title(title)
    if ax is None:
        plt = _require_matplotlib()
        ax = plt.figure(figsize=(6.0, 6.0)).add_subplot(projection="3d")
    else:
        _require_matplotlib()
        ax = _axes(ax)
    artists = _scene(ax, robot, goal_array, obstacle_array, goal_path)
    _pose(artists, positions)
    _set_equal(ax, _extent(robot, positions, goal_array, obstacle_array, goal_path))
    ax.set_title(_name(robot) if heading is None else heading)
    _legend(ax)
    drawn: Axes = ax
    return drawn


def _frames(rows: int, every: object) -> list[int]:
    """Rows 0, every, 2 every, ... of a trajectory of ``rows`` rows, and always the last."""
    if isinstance(every, bool) or not isinstance(every, int | np.integer) or every <= 0:
        raise ValueError(f"every: expected a positive integer, got {every!r}")
    picked = list(range(0, rows, int(every)))
    if picked[-1] != rows - 1:
        picked.append(rows - 1)
    return picked


def _movie(
    robot: Robot,
    trajectory: npt.ArrayLike | Trajectory,
    *,
    goal: npt.ArrayLike | None = None,
    goals: npt.ArrayLike | None = None,
    obstacles: npt.ArrayLike | None = None,
    every: int = 1,
    title: str | None = None,
) -> tuple[Any, Callable[[int], tuple[Line3D, Line3D, Line3D]], list[int]]:
    """The figure of an animation, the function that draws frame ``k`` (row ``k`` of the
    trajectory: the pose, the current goal and the title with the step number) and the rows
    that are frames. Checks every argument before matplotlib is needed."""
    robot = _robot(robot)
    n = robot.n
    if isinstance(trajectory, Trajectory):
        trajectory = _steps(robot, trajectory, "trajectory")
    angles = _finite(trajectory, "trajectory", (None, n, 3), f"(T, {n}, 3)")
    if len(angles) == 0:
        raise ValueError("trajectory: needs at least one frame")
    goal_array = _goal(goal)
    goal_path = _goals(goals, len(angles))
    obstacle_array = _obstacles(obstacles)
    heading = _name(robot) if _title(title) is None else title
    rows = _frames(len(angles), every)
    plt = _require_matplotlib()
    positions = robot.fk_batch(angles)
    fig = plt.figure(figsize=(5.0, 5.0))
    ax: Axes3D = fig.add_subplot(projection="3d")
    artists = _scene(ax, robot, goal_array, obstacle_array, goal_path)
    current = None
    if goal_path is not None:
        (current,) = ax.plot(
            [],
            [],
            [],
            linestyle="",
            marker="*",
            markersize=12,
            color="tab:red",
            label="current goal",
        )
    _set_equal(ax, _extent(robot, positions, goal_array, obstacle_array, goal_path))
    _legend(ax)

    def frame(k: int) -> tuple[Line3D, Line3D, Line3D]:
        _pose(artists, positions[k])
        if current is not None and goal_path is not None:
            current.set_data_3d(
                goal_path[k : k + 1, 0], goal_path[k : k + 1, 1], goal_path[k : k + 1, 2]
            )
        ax.set_title(f"{heading}\nstep {k + 1} of {len(positions)}")
        return artists

    return fig, frame, rows


def animate(
    robot: Robot,
    trajectory: npt.ArrayLike | Trajectory,
    path: str | Path,
    fps: float = 20,
    *,
    goal: npt.ArrayLike | None = None,
    goals: npt.ArrayLike | None = None,
    obstacles: npt.ArrayLike | None = None,
    every: int = 1,
    title: str | None = None,
) -> Path:
    """Write an animation of ``robot`` along ``trajectory`` (T, n, 3), or a ``Trajectory``, to
    ``path``; return it.

    A ``.gif`` path is written with pillow; an ``.mp4`` path needs ffmpeg on the PATH. One frame
    per ``every``-th row of the trajectory (rows 0, every, 2 every, ... and always the last) at
    ``fps`` frames per second, with fixed limits that contain the whole motion (and ``goal``
    and ``obstacles``, as in ``plot``). ``goals`` (T, 3), the goal of each row: drawn as the
    goal path, with the current goal marked in every frame. Each frame's title is ``title``
    (default: the robot's name and number of links) and ``step k of T``, ``k`` the row's number
    from 1. The legend and axis labels are those of ``plot``. Bad input raises ``ValueError``.
    """
    fps = positive_number(fps, "fps", MIN_FPS, MAX_FPS, " of frames per second")
    if not isinstance(path, str | Path) or str(path) == "":
        raise ValueError(f"path: expected a non-empty str or pathlib.Path, got {path!r}")
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"path: {out}: expected a .gif or .mp4 file name")
    # Every argument is checked (by _movie) before ffmpeg is looked for.
    fig, frame, rows = _movie(
        robot, trajectory, goal=goal, goals=goals, obstacles=obstacles, every=every, title=title
    )
    plt = _require_matplotlib()
    from matplotlib import animation

    try:
        if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
            raise ValueError(
                f"path: {out}: writing .mp4 needs ffmpeg, which was not found; use .gif"
            )
        movie = animation.FuncAnimation(fig, frame, frames=rows, blit=False)
        rate: Any = fps  # matplotlib's stubs say int; any positive rate works
        writer: animation.AbstractMovieWriter = (
            animation.PillowWriter(fps=rate)
            if suffix == ".gif"
            else animation.FFMpegWriter(fps=rate)
        )
        with atomic_path(out) as temporary:
            movie.save(str(temporary), writer=writer)
    finally:
        plt.close(fig)
    return out


_PLANES = {"xy": (0, 1, 2), "xz": (0, 2, 1), "yz": (1, 2, 0)}


def plot_workspace(
    robot: Robot,
    samples: int = 20000,
    seed: int | None = None,
    ax: Axes | None = None,
    kind: str = "cloud",
    plane: str = "xz",
    *,
    thickness: float | None = None,
    offset: float = 0.0,
    bins: int = 80,
) -> Axes:
    """Draw the workspace of ``robot`` sampled by ``robot.workspace(samples, seed)``.

    ``kind="cloud"``: the sampled end effectors as a 3-D point cloud with the base frame, equal
    scales (``ax`` 3-D Axes, or None for a new figure). ``kind="slice"``: a 2-D density
    histogram (``bins`` per side, a colour bar of sample counts) of the end effectors within
    ``thickness / 2`` of the ``plane`` ("xy", "xz" or "yz") shifted by ``offset`` along its
    normal; ``thickness`` defaults to 5 % of the total length (``ax`` 2-D Axes, or None). Returns
    the Axes. Bad input raises ``ValueError``; a missing matplotlib raises ``ImportError``.
    """
    robot = _robot(robot)
    samples = _positive_int(samples, "samples")
    bins = _positive_int(bins, "bins")
    if kind not in ("cloud", "slice"):
        raise ValueError(f'kind: expected "cloud" or "slice", got {kind!r}')
    if plane not in _PLANES:
        raise ValueError(f'plane: expected "xy", "xz" or "yz", got {plane!r}')
    width = 0.05 * robot.total_length if thickness is None else thickness
    if isinstance(width, bool) or not isinstance(width, int | float) or not width > 0:
        raise ValueError(f"thickness: expected a positive number, got {thickness!r}")
    if not math.isfinite(width):
        raise ValueError(f"thickness: expected a positive number, got {thickness!r}")
    if isinstance(offset, bool) or not isinstance(offset, int | float):
        raise ValueError(f"offset: expected a finite number, got {offset!r}")
    if not math.isfinite(offset):
        raise ValueError(f"offset: expected a finite number, got {offset!r}")
    if ax is not None and (getattr(ax, "name", None) == "3d") != (kind == "cloud"):
        want = "3-D" if kind == "cloud" else "2-D"
        raise ValueError(f"ax: kind={kind!r} draws on {want} Axes, got {type(ax).__name__}")
    ends = robot.workspace(samples, seed)
    plt = _require_matplotlib()
    if kind == "cloud":
        if ax is None:
            ax = plt.figure(figsize=(6.0, 6.0)).add_subplot(projection="3d")
        cloud: Axes3D = ax
        _scene(cloud, robot, None, np.zeros((0, 4)))
        size = 1.0 if samples > 5000 else 4.0
        cloud.scatter(
            ends[:, 0],
            ends[:, 1],
            ends[:, 2],
            s=size,
            alpha=0.3,
            c="tab:blue",
            label="sampled end effectors",
        )
        _set_equal(cloud, _extent(robot, ends, None, np.zeros((0, 4))))
        cloud.set_title(f"workspace of the {_name(robot)}: {samples} sampled end effectors")
        _legend(cloud)
        drawn: Axes = cloud
        return drawn
    u, v, normal = _PLANES[plane]
    inside = np.abs(ends[:, normal] - offset) <= width / 2.0
    if not inside.any():
        raise ValueError(
            f"no sample within {width:g} of the {plane} plane at {offset:g}: raise samples or "
            "thickness"
        )
    if ax is None:
        ax = plt.figure(figsize=(6.0, 5.0)).add_subplot()
    flat: Any = ax
    reach = robot.total_length
    edges = np.linspace(-reach, reach, bins + 1)
    *_, image = flat.hist2d(
        ends[inside, u], ends[inside, v], bins=[edges, edges], cmin=1, cmap="viridis"
    )
    flat.figure.colorbar(image, ax=flat, label="samples")
    flat.plot([0.0], [0.0], marker="+", color="tab:red", markersize=10, linestyle="", label="base")
    flat.set_aspect("equal")
    unit = _unit(robot)
    flat.set_xlabel(f"{plane[0]}{unit}")
    flat.set_ylabel(f"{plane[1]}{unit}")
    axis = "xyz"[normal]
    flat.set_title(
        f"workspace of the {_name(robot)}\nslice |{axis} - {offset:g}| <= {width / 2:g}: "
        f"{inside.sum()} samples"
    )
    # The histogram's colours are explained by the colour bar; the legend names the marks.
    from matplotlib.patches import Patch

    handles, _ = flat.get_legend_handles_labels()
    density = Patch(color=image.cmap(0.6), label="end effectors in the slice")
    flat.legend(handles=[density, *handles], loc="upper left", fontsize="small", framealpha=0.8)
    return ax

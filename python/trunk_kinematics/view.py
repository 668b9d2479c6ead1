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

import numpy.typing as npt

from trunk_kinematics._core import Robot, Trajectory
from trunk_kinematics._validate import goals as _goals
from trunk_kinematics._validate import obstacles as _obstacles
from trunk_kinematics._validate import positive_int as _positive_int
from trunk_kinematics._view_data import MAX_FRAMES as MAX_FRAMES
from trunk_kinematics._view_data import (
    _angles,
    _workspace,
    feed_offsets,
    feed_path,
    frame_steps,
    limits,
)
from trunk_kinematics._view_figure import DIGITS as DIGITS
from trunk_kinematics._view_figure import MAX_CLOUD as MAX_CLOUD
from trunk_kinematics._view_figure import MAX_OBSTACLES as MAX_OBSTACLES
from trunk_kinematics._view_figure import MAX_PATH as MAX_PATH
from trunk_kinematics._view_figure import TOUCH as TOUCH
from trunk_kinematics._view_figure import _Builder
from trunk_kinematics._view_page import View, _require_plotly

__all__ = ["View", "frame_steps", "limits", "view"]

#: Bytes the frames (their data and slider steps) may take before fewer are embedded.
FRAME_BUDGET = 4_000_000


def view(
    robot: Robot,
    angles: npt.ArrayLike | Trajectory,
    *,
    goals: npt.ArrayLike | None = None,
    obstacles: npt.ArrayLike | None = None,
    workspace: int | npt.ArrayLike | None = None,
    title: str | None = None,
    max_frames: int = MAX_FRAMES,
    path: npt.ArrayLike | None = None,
    tube_radius: float | None = None,
    depths: npt.ArrayLike | None = None,
) -> View:
    """An interactive 3-D view of ``robot`` at ``angles``, shown inline in Jupyter, saved as one
    self-contained HTML file with ``.save("motion.html")``.

    ``angles``: one configuration (n, 3), a trajectory (T, n, 3), or a ``Trajectory`` (its
    status and error are shown per step). ``goals``: one goal (3,) or one per step (T, 3),
    drawn as a path with the current goal. ``obstacles``: (k, 4) rows ``(x, y, z, radius)``,
    drawn as spheres. ``workspace``: points (m, 3), or a number of samples for
    ``robot.workspace(samples, seed=0)``, drawn as a cloud (at most 10,000 points embedded).
    ``title``: the page's title (default: the robot's name). ``max_frames``: steps embedded at
    most (evenly sampled, the last included; see ``frame_steps``). ``path``: points (m, 3) of a
    path drawn as a tube of radius ``tube_radius`` (default 2 % of the reach), e.g. the path of
    ``robot.follow_the_leader``; a ``Trajectory`` with ``depths`` (from ``follow_the_leader``)
    is drawn on the feed axis, each step's base at ``(0, 0, depth - total length)``, with the
    port at the origin. ``depths``: the feed depths of plain angles, one number for every step
    or one per step (T,), within the robot's travel (``robot.feed``, else [0, total length]),
    drawn the same way (a ``Trajectory`` with ``depths`` takes none). Bad input raises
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
    offsets = feed_offsets(robot, angles, array, depths)
    tube, radius = feed_path(path, robot.total_length, tube_radius)
    _require_plotly()
    builder = _Builder(
        robot, array, notes, goal_array, obstacle_array, cloud, title, offsets, tube, radius
    )
    steps = frame_steps(total, max_frames)
    if len(steps) > 1:
        per_frame = builder.frame_size(int(steps[-1]))
        affordable = max(2, FRAME_BUDGET // per_frame)
        if affordable < len(steps):
            steps = frame_steps(total, affordable)
    return builder.build(steps)

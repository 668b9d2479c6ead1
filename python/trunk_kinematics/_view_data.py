"""What a view shows, read and checked: the angles of its steps (with a ``Trajectory``'s status
per step), its workspace cloud, the steps it embeds (``frame_steps``), the robot's limits
(``limits``, from its getters) and, per step, how far the robot is from them and from the
obstacles (``margins``, from the core: ``tk.bends``, ``tk.limit_margins``,
``tk.nearest_clearances``)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from trunk_kinematics import _validate
from trunk_kinematics._core import (
    Robot,
    Trajectory,
    bends,
    limit_margins,
    nearest_clearances,
)
from trunk_kinematics._validate import positive_int as _positive_int

_Array = npt.NDArray[np.float64]

#: Frames embedded at most by default.
MAX_FRAMES = 2000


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


class Margins(NamedTuple):
    """How far the robot is from its limits and the obstacles at some steps (F of them)."""

    #: (F, n) bend of each link against its parent's line, radians.
    bends: _Array
    #: (F, n, 3) distance of each angle to its nearest bound (negative outside, NaN without).
    distance: _Array
    #: (F, n) nearness of each joint to a limit (0 in the middle, 1 at a limit; NaN without).
    nearness: _Array
    #: (F, n) clearance of each link segment to the nearest obstacle (negative inside one,
    #: +inf without obstacles).
    clearance: _Array


def margins(robot: Robot, angles: _Array, obstacles: _Array) -> Margins:
    """The ``Margins`` of ``robot`` at ``angles`` (F, n, 3) among ``obstacles`` (k, 4)."""
    distance, nearness = limit_margins(robot, angles)
    clearance, _ = nearest_clearances(robot, angles, obstacles)
    return Margins(bends(robot, angles), distance, nearness, clearance)


def feed_offsets(
    robot: Robot, angles: object, array: _Array, depths: object = None
) -> _Array | None:
    """The base of each step on the feed axis, ``(0, 0, depth - total length)`` (T, 3), for
    the ``depths`` of a ``Trajectory`` of ``follow_the_leader`` or the ``depths`` given (one
    number for every step, or one per step) with the angles ``array`` (T, n, 3); else None.
    Given depths are checked by the core (finite, within the robot's travel: ``feed``, else
    [0, total length]), as ``Robot.end_effector_batch(angles, depths)`` checks them."""
    steps = len(array)
    carried = getattr(angles, "depths", None)
    if depths is not None:
        if carried is not None:
            raise ValueError(
                "depths: the Trajectory carries its own depths (from follow_the_leader); "
                "give one or the other"
            )
        given = _array(depths, "depths")
        if given.ndim == 0:
            given = np.full(steps, float(given))
        if given.shape != (steps,):
            raise ValueError(
                f"depths: expected a number or ({steps},) depths, one per step, got shape "
                f"{_validate.shape(given.shape)}"
            )
        robot.end_effector_batch(array, depths=given)
        depth = given
    elif carried is None:
        return None
    else:
        depth = np.asarray(carried, dtype=np.float64).reshape(-1)
        if depth.shape != (steps,):
            raise ValueError(f"angles: {depth.shape[0]} depths for {steps} steps")
    offsets = np.zeros((steps, 3))
    offsets[:, 2] = depth - robot.total_length
    return offsets


def feed_path(value: object, reach: float, tube_radius: object) -> tuple[_Array | None, float]:
    """The path drawn as a tube (m, 3), ``m >= 2`` finite points, and the tube's radius
    (default: 2 % of the reach)."""
    if value is None:
        return None, 0.0
    path = _validate.goals(value, None, "path")
    if path is None or len(path) < 2:
        raise ValueError("path: expected (m, 3) points with m >= 2")
    radius = (
        0.02 * reach
        if tube_radius is None
        else _validate.positive_number(tube_radius, "tube_radius")
    )
    return path, radius


def shifted_margins(
    robot: Robot, angles: _Array, obstacles: _Array, offsets: _Array | None
) -> Margins:
    """``margins`` of a robot whose base sits at ``offsets`` (F, 3) per step (the feed axis):
    the obstacles seen from each step's base."""
    if offsets is None or not len(obstacles):
        return margins(robot, angles, obstacles)
    parts = []
    for f in range(len(angles)):
        seen = obstacles.copy()
        seen[:, :3] -= offsets[f]
        parts.append(margins(robot, angles[f : f + 1], seen))
    return Margins(*(np.concatenate(column) for column in zip(*parts, strict=True)))


def nearest_obstacles(
    robot: Robot, angles: _Array, obstacles: _Array, count: int
) -> npt.NDArray[np.int64]:
    """The ``count`` obstacles nearest the motion ``angles`` (F, n, 3) (their smallest
    clearance to any link at any of the steps), in their order."""
    _, nearest = nearest_clearances(robot, angles, obstacles)
    picked = np.sort(np.argsort(nearest, kind="stable")[:count])
    return picked.astype(np.int64)

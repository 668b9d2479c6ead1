"""Independent numpy reference of the conventions in shared/design/kinematics.md."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
AXES = {"x": 0, "y": 1, "z": 2}


def rot(axis: str, a: float) -> Array:
    """Right-handed active rotation about a coordinate axis."""
    c, s = np.cos(a), np.sin(a)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def activation(order: str, t: Sequence[float] | Array) -> Array:
    """A = R_c(t_c) R_b(t_b) R_a(t_a) for order "abc"; angles indexed by axis."""
    m = np.eye(3)
    for axis in order:
        m = rot(axis, float(t[AXES[axis]])) @ m
    return m


def fk(lines: Array, actions: Sequence[str], order: str, angles: Array) -> tuple[Array, Array]:
    """Link ends (n+1, 3) and global frames (n, 3, 3) by plain matrix products."""
    frame = np.eye(3)
    p = np.zeros(3)
    points = [p.copy()]
    frames = []
    for line, action, t in zip(lines, actions, angles, strict=True):
        a = activation(order, t)
        local = a if action == "direct" else a.T
        frame = frame @ local
        p = p + frame @ line
        points.append(p.copy())
        frames.append(frame.copy())
    return np.array(points), np.array(frames)

"""``Status``: how a solve ended, one type for ``Solution.status`` and ``Trajectory.status``."""

from __future__ import annotations

import enum

from trunk_kinematics._core import STATUS_NAMES

# The core's names by code (one tuple lookup: str() of a status is on the path of every solve
# whose result is checked).
_NAMES = tuple(STATUS_NAMES)


class Status(enum.IntEnum):
    """How a solve ended, decided by measuring FK of the returned angles.

    ``Solution.status`` is a ``Status``; ``Trajectory.status`` is a ``uint8`` array of the same
    codes: ``tk.Status(code)`` is the member of one code, and ``traj.status ==
    tk.Status.CONVERGED`` compares a whole array. The codes are the core's
    (``trunk_kinematics::status_code``), and ``STATUS_NAMES[code]`` is the member's name:

    - 0 ``CONVERGED``: FK of the angles is within ``tol`` of the goal, no obstacle is entered
      and every angle and bend lies within the robot's limits;
    - 1 ``UNREACHABLE``: the goal is provably out of reach (the nearest configuration found);
    - 2 ``MAX_ITER``: neither converged nor provably unreachable within the iteration cap;
    - 3 ``BLOCKED``: the configuration enters an obstacle;
    - 4 ``OUTSIDE_LIMITS``: on the goal, but an angle or a bend breaks the robot's limits.

    ``str()`` and ``format()`` give the lowercase name (``"converged"``), ``int()`` the code.
    ``Status("converged")`` looks a member up by that name. A member also compares equal to
    its lowercase name, so ``sol.status == "converged"`` holds; its hash is the code's (as for
    every ``IntEnum``), so in sets and as dict keys use members or codes, not names.

    >>> import trunk_kinematics as tk
    >>> s = tk.Status(0)
    >>> s is tk.Status.CONVERGED, str(s), int(s), s == "converged", s == 0
    (True, 'converged', 0, True, True)
    >>> tk.Status("outside_limits"), f"{tk.Status.MAX_ITER}"
    (<Status.OUTSIDE_LIMITS: 4>, 'max_iter')
    """

    CONVERGED = 0
    UNREACHABLE = 1
    MAX_ITER = 2
    BLOCKED = 3
    OUTSIDE_LIMITS = 4

    def __str__(self) -> str:
        return _NAMES[self]

    def __format__(self, format_spec: str) -> str:
        return format(_NAMES[self], format_spec)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, str):
            return _NAMES[self] == other
        # NotImplemented for other types: Python then asks ``other`` (a numpy array compares
        # element by element).
        return int.__eq__(self, other)

    def __ne__(self, other: object) -> bool:
        if isinstance(other, str):
            return _NAMES[self] != other
        return int.__ne__(self, other)

    def __hash__(self) -> int:
        return int.__hash__(self)

    @classmethod
    def _missing_(cls, value: object) -> Status | None:
        if isinstance(value, str) and value in _NAMES:
            return cls(_NAMES.index(value))
        return None

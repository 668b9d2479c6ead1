"""``Status``: how a solve ended, one type for ``Solution.status`` and the elements of
``Trajectory.status``, a ``StatusArray`` of their codes."""

from __future__ import annotations

import enum
from collections.abc import Iterator
from typing import Any

import numpy as np
import numpy.typing as npt

from trunk_kinematics._core import STATUS_NAMES

# The core's names by code (one tuple lookup: str() of a status is on the path of every solve
# whose result is checked).
_NAMES = tuple(STATUS_NAMES)


class Status(enum.IntEnum):
    """How a solve ended, decided by measuring FK of the returned angles.

    ``Solution.status`` is a ``Status``; ``Trajectory.status`` is a ``StatusArray``, a
    ``uint8`` array of the same codes that compares with members and names alike
    (``traj.status == tk.Status.CONVERGED``, ``traj.status == "converged"``); ``tk.Status(code)``
    is the member of one code. The codes are the core's
    (``trunk_kinematics::status_code``), and ``STATUS_NAMES[code]`` is the member's name:

    - 0 ``CONVERGED``: FK of the angles is within ``tol`` of the goal, no obstacle is entered
      and every angle and bend lies within the robot's limits;
    - 1 ``UNREACHABLE``: the goal is provably out of reach (the nearest configuration found);
    - 2 ``MAX_ITER``: neither converged nor provably unreachable within the iteration cap;
    - 3 ``BLOCKED``: the configuration enters an obstacle;
    - 4 ``OUTSIDE_LIMITS``: on the goal, but an angle or a bend breaks the robot's limits.

    ``str()`` and ``format()`` give the lowercase name (``"converged"``), ``int()`` and an
    integer format (``f"{s:d}"``) the code.
    ``Status("converged")`` looks a member up by that name. A member also compares equal to
    its lowercase name, so ``sol.status == "converged"`` holds; its hash is the code's (as for
    every ``IntEnum``), so in sets and as dict keys use members or codes, not names.

    >>> import trunk_kinematics as tk
    >>> s = tk.Status(0)
    >>> s is tk.Status.CONVERGED, str(s), int(s), s == "converged", s == 0
    (True, 'converged', 0, True, True)
    >>> tk.Status("outside_limits"), f"{tk.Status.MAX_ITER}", f"{tk.Status.MAX_ITER:d}"
    (<Status.OUTSIDE_LIMITS: 4>, 'max_iter', '2')
    """

    CONVERGED = 0
    UNREACHABLE = 1
    MAX_ITER = 2
    BLOCKED = 3
    OUTSIDE_LIMITS = 4

    def __str__(self) -> str:
        return _NAMES[self]

    def __format__(self, format_spec: str) -> str:
        # An integer presentation type formats the code (numpy prints arrays of statuses so).
        if format_spec[-1:] in tuple("bcdoxXn"):
            return int.__format__(int(self), format_spec)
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


def _code(name: str) -> int:
    """The code of a status name, or ``ValueError``."""
    if name not in _NAMES:
        raise ValueError(f"not a status name: {name!r} (expected one of {', '.join(_NAMES)})")
    return _NAMES.index(name)


def _codes(other: object) -> Any:
    """``other`` with status names replaced by their codes: a name (``"converged"``) or an
    array or sequence of names; ``ValueError`` for a name that is no status. Anything else (a
    member, a code, an array of codes) is returned as it is."""
    if isinstance(other, str):
        return _code(other)
    if isinstance(other, (list, tuple, np.ndarray)):
        array = np.asarray(other)
        if array.dtype.kind in "US" or (
            array.dtype.kind == "O" and any(isinstance(v, str) for v in array.flat)
        ):
            return np.vectorize(lambda v: _code(v) if isinstance(v, str) else int(v))(array)
    return other


class StatusArray(np.ndarray[Any, np.dtype[np.uint8]]):
    """The status codes of a ``Trajectory``'s steps, a ``uint8`` array that compares with names
    as well as with members and codes: ``traj.status == "converged"``, ``traj.status ==
    tk.Status.CONVERGED`` and ``traj.status == 0`` are the same mask (an unknown name raises
    ``ValueError``). One element is a ``Status`` (``traj.status[5] == "converged"``); the
    numbers are the codes (``tolist()``, ``np.bincount``).

    >>> import numpy as np, trunk_kinematics as tk
    >>> six = tk.Robot.paper_six_link()
    >>> traj = six.solve_batch([[1.5, -2.0, 3.0], [0.0, 0.0, 9.0]])
    >>> (traj.status == "converged").tolist(), (traj.status != tk.Status.UNREACHABLE).tolist()
    ([True, False], [True, False])
    >>> traj.status[1], traj.status.tolist()
    (<Status.UNREACHABLE: 1>, [0, 1])
    """

    def __eq__(self, other: object) -> npt.NDArray[np.bool_]:  # type: ignore[override]
        codes: npt.NDArray[np.uint8] = self.view(np.ndarray)
        return np.asarray(codes == _codes(other))

    def __ne__(self, other: object) -> npt.NDArray[np.bool_]:  # type: ignore[override]
        codes: npt.NDArray[np.uint8] = self.view(np.ndarray)
        return np.asarray(codes != _codes(other))

    def __getitem__(self, key: Any) -> Any:
        item = super().__getitem__(key)
        return item if isinstance(item, np.ndarray) else Status(int(item))

    def __iter__(self) -> Iterator[Any]:
        for k in range(len(self)):
            yield self[k]

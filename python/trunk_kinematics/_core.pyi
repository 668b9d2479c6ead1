"""Type stubs of the compiled core (checked with ``mypy.stubtest``).

Exceptions (one policy for every function and method): ``ValueError`` for any bad input
(shape, dtype, NaN or infinity, magnitudes beyond 1e150, wrong argument types or values);
``OSError`` for a robot file that cannot be read or written; ``TypeError`` only for a wrong
keyword or number of arguments; ``TrunkKinematicsError`` for an internal failure (a bug).
"""

import os
from collections.abc import Callable, Sequence
from typing import Literal, TypeAlias, final

import numpy as np
import numpy.typing as npt
from typing_extensions import disjoint_base

from trunk_kinematics._status import Status

__all__ = [
    "STATUS_NAMES",
    "Pose",
    "Robot",
    "Solution",
    "Step",
    "Trajectory",
    "TrunkKinematicsError",
    "__version__",
    "helix",
]

__version__: str

class TrunkKinematicsError(RuntimeError):
    """An internal failure (a bug). Bad input raises ``ValueError``; unreadable or unwritable
    robot files raise ``OSError``; only a wrong keyword or number of arguments raises
    ``TypeError``."""

STATUS_NAMES: list[str]

@final
class Solution:
    @property
    def angles(self) -> _Array: ...
    @property
    def corrections(self) -> _Array: ...
    @property
    def sequences(self) -> npt.NDArray[np.uint8]:
        """The axis sequence S of each link's correction, (n,): 1 = x then y, 2 = y then x; 0
        for the Jacobian baselines, which produce no table."""
    @property
    def rolls(self) -> _Array: ...
    @property
    def error(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def status(self) -> Status:
        """How the solve ended, a ``Status`` (``str()`` is its lowercase name)."""
    @property
    def within_limits(self) -> bool: ...

@final
class Trajectory:
    @property
    def angles(self) -> _Array: ...
    @property
    def corrections(self) -> _Array: ...
    @property
    def sequences(self) -> npt.NDArray[np.uint8]:
        """The axis sequence S of every correction, (..., n): 1 = x then y, 2 = y then x; 0 for
        the Jacobian baselines."""
    @property
    def rolls(self) -> _Array: ...
    @property
    def error(self) -> _Array: ...
    @property
    def iterations(self) -> npt.NDArray[np.uint32]: ...
    @property
    def status(self) -> npt.NDArray[np.uint8]: ...
    @property
    def status_names(self) -> list[str]: ...
    def __len__(self) -> int: ...

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
# The names the binding accepts (the core's `Method` and `Policy`); any other str is a ValueError.
_Method: TypeAlias = Literal["geometric", "paper", "rm", "dls"]
_Policy: TypeAlias = Literal["smallest", "nearest", "limits"]

@final
class Pose:
    @property
    def positions(self) -> _Array: ...
    @property
    def projections(self) -> _Array: ...
    @property
    def rotations(self) -> _Array: ...
    @property
    def local_rotations(self) -> _Array: ...
    @property
    def end(self) -> _Array: ...

@final
class Step:
    @property
    def corrections(self) -> _Array: ...
    @property
    def sequences(self) -> npt.NDArray[np.uint8]:
        """The axis sequence S of each link's correction, (n,): 1 = x then y
        (``C = Ry(fy) Rx(fx)``), 2 = y then x (``C = Rx(fx) Ry(fy)``)."""
    @property
    def angles(self) -> _Array: ...
    @property
    def local_rotations(self) -> _Array:
        """Local rotations R_i^{i-1} after the correction, (n, 3, 3): each link relative to its
        parent, as ``Pose.local_rotations``."""
    @property
    def within_limits(self) -> bool: ...

@disjoint_base
class Robot:
    def __new__(
        cls,
        lengths: _ArrayLike | None = None,
        actions: str | Sequence[str] | None = None,
        order: str = "xyz",
        *,
        lines: _ArrayLike | None = None,
        bend_limits: _ArrayLike | None = None,
        angle_limits: _ArrayLike | None = None,
        name: str | None = None,
        units: str | None = None,
    ) -> Robot: ...
    @staticmethod
    def paper_six_link(length: float = 1.0) -> Robot: ...
    @staticmethod
    def table1_angles() -> _Array: ...
    @property
    def n(self) -> int: ...
    def __len__(self) -> int: ...
    @property
    def lengths(self) -> _Array: ...
    @property
    def lines(self) -> _Array: ...
    @property
    def actions(self) -> list[str]: ...
    @property
    def order(self) -> str: ...
    @property
    def total_length(self) -> float: ...
    @property
    def name(self) -> str | None: ...
    @property
    def units(self) -> str | None: ...
    @staticmethod
    def load(path: str | os.PathLike[str]) -> Robot: ...
    def save(self, path: str | os.PathLike[str]) -> None: ...
    @staticmethod
    def from_toml(text: str) -> Robot: ...
    @staticmethod
    def from_json(text: str) -> Robot: ...
    def to_toml(self) -> str: ...
    def to_json(self) -> str: ...
    def to_urdf(self, name: str = "trunk") -> str: ...
    def __reduce__(self) -> tuple[Callable[[str], Robot], tuple[str]]: ...
    def fk(self, angles: _ArrayLike) -> Pose: ...
    def fk_batch(self, angles: _ArrayLike, out: _Array | None = None) -> _Array: ...
    def end_effector(self, angles: _ArrayLike) -> _Array:
        """The end effector p_n for activation angles (n, 3): a (3,) array, ``fk(angles).end``
        without the rest of the pose."""
    def end_effector_batch(self, angles: _ArrayLike) -> _Array:
        """The end effectors of a batch, angles (B, n, 3) -> (B, 3) (``fk_batch(angles)[:, -1]``),
        in parallel with the GIL released."""
    def jacobian(self, angles: _ArrayLike) -> _Array:
        """The positional Jacobian d p_n / d angles at angles (n, 3): a (3, 3n) array whose
        column ``3 i + k`` is the derivative with respect to ``angles[i, k]`` (angle k = tx, ty,
        tz of joint i, whatever the activation order), so that ``jacobian(angles) @
        dq.ravel()`` is the first-order move of the end effector for a change ``dq`` (n, 3)."""
    def correct(
        self, angles: _ArrayLike, projections: _ArrayLike, policy: _Policy = "smallest"
    ) -> Step: ...
    def correct_all(
        self, angles: _ArrayLike, projections: _ArrayLike, max_branches: int = 4096
    ) -> list[Step]: ...
    def solve(
        self,
        goal: _ArrayLike,
        angles0: _ArrayLike,
        method: _Method = "geometric",
        direction: _ArrayLike | None = None,
        obstacles: _ArrayLike | None = None,
        tol: float | None = None,
        max_iter: int | None = None,
    ) -> Solution: ...
    def workspace(self, samples: int, seed: int | None = None, links: bool = False) -> _Array: ...
    def reachable(
        self,
        goals: _ArrayLike,
        *,
        tol: float | None = None,
        max_iter: int | None = None,
        obstacles: _ArrayLike | None = None,
    ) -> npt.NDArray[np.bool_]: ...
    def solve_trajectory(
        self,
        goals: _ArrayLike,
        angles0: _ArrayLike,
        directions: _ArrayLike | None = None,
        *,
        method: _Method = "geometric",
        obstacles: _ArrayLike | None = None,
        tol: float | None = None,
        max_iter: int | None = None,
        progress: bool = False,
    ) -> Trajectory: ...
    def solve_batch(
        self,
        goals: _ArrayLike,
        angles0: _ArrayLike,
        directions: _ArrayLike | None = None,
        *,
        method: _Method = "geometric",
        obstacles: _ArrayLike | None = None,
        tol: float | None = None,
        max_iter: int | None = None,
        progress: bool = False,
    ) -> Trajectory: ...

def helix(reach: float, steps: int) -> _Array:
    """The smooth test path of trajectories: ``steps`` goals, an array (steps, 3), on two
    turns of a helix about the base z axis for a chain of total length ``reach``
    (``robot.total_length``; ``n`` for ``n`` unit links).

    Goal ``k`` is at ``s = k / (steps - 1)`` (``numpy.linspace(0, 1, steps)``: both ends
    included; ``s = 0`` for one goal), angle ``a = 4 pi s``, at
    ``(0.35 reach cos a, 0.35 reach sin a, reach (0.45 + 0.2 s))``: every goal lies at 57 %
    to 74 % of ``reach`` from the base, well inside the workspace. ``reach`` must be positive,
    at least 1e-150 (the shortest link length) and at most 1e150, and ``steps`` a
    non-negative integer of at most 1e8, else ``ValueError``.

    >>> import numpy as np, trunk_kinematics as tk
    >>> path = tk.helix(6.0, 200)  # for six unit links
    >>> path.shape, path[0].round(12).tolist(), path[-1].round(12).tolist()
    ((200, 3), [2.1, 0.0, 2.7], [2.1, -0.0, 3.9])
    >>> float((np.linalg.norm(path, axis=1) / 6.0).min().round(3))
    0.57
    """

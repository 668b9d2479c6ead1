"""Type stubs of the compiled core (checked with ``mypy.stubtest``).

Exceptions (one policy for every function and method): ``ValueError`` for any bad input
(shape, dtype, NaN or infinity, magnitudes beyond 1e150, wrong argument types or values);
``OSError`` for a robot file that cannot be read or written; ``TypeError`` only for a wrong
keyword or number of arguments; ``TrunkKinematicsError`` for an internal failure (a bug).
"""

import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any, Literal, TypeAlias, final, overload

import numpy as np
import numpy.typing as npt
from typing_extensions import disjoint_base

from trunk_kinematics._status import Status, StatusArray

__all__ = [
    "STATUS_NAMES",
    "CurveFit",
    "Pose",
    "Robot",
    "Solution",
    "Step",
    "Trajectory",
    "TrunkKinematicsError",
    "__version__",
    "bends",
    "clearances",
    "helix",
    "limit_margins",
    "nearest_clearances",
]

__version__: str
"""The package's version (``trunk-kinematics --version`` prints it)."""

class TrunkKinematicsError(RuntimeError):
    """An internal failure (a bug). Bad input raises ``ValueError``; unreadable or unwritable
    robot files raise ``OSError``; only a wrong keyword or number of arguments raises
    ``TypeError``."""

STATUS_NAMES: list[str]
"""The status names by code: ``STATUS_NAMES[code] == str(tk.Status(code))`` (``"converged"``,
``"unreachable"``, ``"max_iter"``, ``"blocked"``, ``"outside_limits"``)."""

@final
class Solution:
    """The result of `Robot.solve`."""
    @property
    def angles(self) -> _Array:
        """Activation angles, (n, 3)."""
    @property
    def corrections(self) -> _Array:
        """The correction angles of the paper's table from the start angles, (n, 2): fx, fy
        (radians) of each link, in the order of ``sequences``; NaN for the Jacobian baselines,
        which produce no table."""
    @property
    def sequences(self) -> npt.NDArray[np.uint8]:
        """The axis sequence S of each link's correction, (n,): 1 = x then y, 2 = y then x; 0
        for the Jacobian baselines, which produce no table."""
    @property
    def rolls(self) -> _Array:
        """The roll of each link (n,): the turn about its own line after the paper's correction
        (see the README); NaN for the Jacobian baselines, 0 for the paper's method."""
    @property
    def error(self) -> float:
        """Measured error (a length): end-effector distance to the goal, plus the direction
        error."""
    @property
    def iterations(self) -> int:
        """Iterations used."""
    @property
    def status(self) -> Status:
        """How the solve ended, a ``Status`` (``str()`` is its lowercase name)."""
    @property
    def within_limits(self) -> bool:
        """Whether the angles and bends lie within the robot's limits."""
    def __reduce__(self) -> tuple[Callable[..., Solution], tuple[Any, ...]]: ...

@final
class Trajectory:
    """The result of `Robot.solve_trajectory` / `Robot.solve_batch`: arrays, created once.

    ``angles`` (..., n, 3), ``corrections`` (..., n, 2) (fx, fy from the previous step; NaN for
    the Jacobian baselines), ``sequences`` (..., n) uint8 (their axis sequence S: 1 = x then y,
    2 = y then x; 0 for the baselines), ``rolls`` (..., n) (the roll after each correction),
    ``error`` (...,), ``iterations`` (...,) uint32 and ``status`` (...,), a ``StatusArray`` of
    the codes of ``trunk_kinematics.Status`` (0 converged, 1 unreachable, 2 max_iter, 3
    blocked, 4 outside_limits) that compares with names and members alike
    (``traj.status == "converged"``, ``traj.status == tk.Status.CONVERGED``); ``converged`` is
    that mask. ``...`` is (T,), (B,) or (B, T).

    A trajectory is a sequence of its steps: ``len(traj)``, ``traj[k]`` (a ``Solution``, for a
    (T,) or (B,) result; row ``k``, a ``Trajectory`` of (T,), for a (B, T) one), ``traj[a:b]``
    and masks (a ``Trajectory``), ``for step in traj``. It pickles and copies exactly."""
    @property
    def angles(self) -> _Array:
        """Activation angles of every link.
        Shape (..., n, 3), dtype float64."""
    @property
    def corrections(self) -> _Array:
        """The correction angles `(fx, fy)` of every link from the previous step, in the order of
        its sequence (NaN for the Jacobian baselines, which produce no correction table).
        Shape (..., n, 2), dtype float64."""
    @property
    def sequences(self) -> npt.NDArray[np.uint8]:
        """The axis sequence S of every correction (1 for x then y, 2 for y then x; 0 for the
        Jacobian baselines).
        Shape (..., n), dtype uint8."""
    @property
    def rolls(self) -> _Array:
        """The roll of every link after its correction, its turn about its own kinematic line
        (NaN for the Jacobian baselines).
        Shape (..., n), dtype float64."""
    @property
    def error(self) -> _Array:
        """The measured error of every step, a length: the distance of FK of the answer from
        the goal, plus the end direction's miss when one is asked for.
        Shape (...,), dtype float64."""
    @property
    def iterations(self) -> npt.NDArray[np.uint32]:
        """The iterations of every step.
        Shape (...,), dtype uint32."""
    @property
    def status(self) -> StatusArray:
        """The status code of every step (0 converged, 1 unreachable, 2 max_iter, 3 blocked, 4
        outside_limits).
        Shape (...,), dtype uint8.
        A ``StatusArray`` that compares with names and members
        (``traj.status == "converged"``); an element is a ``Status``."""
    @property
    def status_names(self) -> list[str]:
        """The status names by code, ``STATUS_NAMES``: ``status_names[code] ==
        str(tk.Status(code))``."""
    @property
    def converged(self) -> npt.NDArray[np.bool_]:
        """Which steps converged, (...,) bool: ``status == "converged"``."""
    @property
    def depths(self) -> _Array | None:
        """The feed depth of every step, (...,), of a trajectory of ``Robot.follow_the_leader``
        (the base at (0, 0, depth - total_length)); ``None`` for the others."""
    @property
    def distances(self) -> _Array | None:
        """Every link end's distance from its place at every step, (..., n), of a trajectory of
        ``Robot.follow_the_leader`` (past the port: its place on the path; behind it: on the -z
        axis; past the end of a path too short: the nearest point of the path); ``error`` is
        their largest. ``None`` for the others."""
    def __len__(self) -> int: ...
    @overload
    def __getitem__(self, key: int | np.integer[Any], /) -> Solution | Trajectory: ...
    @overload
    def __getitem__(self, key: slice | npt.NDArray[Any] | tuple[Any, ...], /) -> Trajectory: ...
    def __iter__(self) -> Iterator[Solution | Trajectory]: ...
    def __reduce__(self) -> tuple[Callable[..., Trajectory], tuple[Any, ...]]: ...

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
# The names the binding accepts (the core's `Method` and `Policy`); any other str is a ValueError.
_Method: TypeAlias = Literal["geometric", "paper", "rm", "dls"]
_Policy: TypeAlias = Literal["smallest", "nearest", "limits"]
_Joints: TypeAlias = Literal["ball", "hinge"]
_UrdfJoints: TypeAlias = Literal["revolute", "spherical"]

@final
class CurveFit:
    """The result of ``Robot.fit_curve``: arrays of leading shape ``()`` for one curve, ``(B,)``
    for a batch.

    ``angles`` (..., n, 3); ``distances`` (..., n), every link end's distance (forward
    kinematics) from its place on the curve, or, past the end of a curve too short, from the
    curve; ``status`` (...), a ``StatusArray`` (``"converged"``: every link end within 1e-9 of
    the reach of its place and every limit kept; ``"unreachable"``: the curve too short;
    ``"outside_limits"``: a bend the angle limits or bend cone of a joint cannot make);
    ``link`` (...) int, the first link that fails, 1-based (0 when none does); ``reason``
    (...) str (``""``, ``"curve too short"``, ``"angle limit"``, ``"bend limit"`` or ``"off
    curve"``); ``excess`` (...) by how much (the length missing, or the radians beyond the
    limit; 0 when none fails)."""
    @property
    def angles(self) -> _Array:
        """Activation angles (..., n, 3)."""
    @property
    def distances(self) -> _Array:
        """Distance of every link end from its place on the curve (..., n)."""
    @property
    def status(self) -> StatusArray:
        """Status code of every fit (...): a ``StatusArray``."""
    @property
    def link(self) -> npt.NDArray[np.int64]:
        """The first link that fails, 1-based; 0 when none does (...)."""
    @property
    def reason(self) -> npt.NDArray[np.str_]:
        """Why it fails (...): ``""`` when it does not."""
    @property
    def excess(self) -> _Array:
        """By how much it fails (...): a length or radians, 0 when it does not."""
    def __reduce__(self) -> tuple[Callable[..., CurveFit], tuple[Any, ...]]: ...

@final
class Pose:
    """The result of forward kinematics."""
    @property
    def positions(self) -> _Array:
        """Link ends p_0 .. p_n, (n+1, 3); p_0 = 0."""
    @property
    def projections(self) -> _Array:
        """Global projections T_i^0 = p_i - p_{i-1}, (n, 3)."""
    @property
    def rotations(self) -> _Array:
        """Global orientations R_i^0, (n, 3, 3)."""
    @property
    def local_rotations(self) -> _Array:
        """Local rotations R_i^{i-1}, (n, 3, 3)."""
    @property
    def end(self) -> _Array:
        """The end effector p_n, (3,)."""
    def __reduce__(self) -> tuple[Callable[..., Pose], tuple[Any, ...]]: ...

@final
class Step:
    """The result of one geometric IK step."""
    @property
    def corrections(self) -> _Array:
        """The correction angles of the paper's table, (n, 2): fx, fy (radians) of each link,
        applied in the order of ``sequences``."""
    @property
    def sequences(self) -> npt.NDArray[np.uint8]:
        """The axis sequence S of each link's correction, (n,) uint8: 1 = x then y (``C = Ry(fy)
        Rx(fx)``), 2 = y then x (``C = Rx(fx) Ry(fy)``)."""
    @property
    def angles(self) -> _Array:
        """Activation angles after the correction, (n, 3)."""
    @property
    def local_rotations(self) -> _Array:
        """Local rotations R_i^{i-1} after the correction (each link relative to its parent, as
        ``Pose.local_rotations``; ``robot.fk(step.angles).rotations`` are the global ones),
        (n, 3, 3)."""
    @property
    def within_limits(self) -> bool:
        """Whether the new angles and bends are inside the robot's limits."""
    def __reduce__(self) -> tuple[Callable[..., Step], tuple[Any, ...]]: ...

@disjoint_base
class Robot:
    """A trunk-like robot: links joined by spherical piezo actuators.

    Robot(lengths=None, actions="direct", order="xyz", *, lines=None, bend_limits=None,
          angle_limits=None, two_dof=None, locks=None, brakes=None, name=None, units=None,
          feed=None)

    Give either ``lengths`` (n,) for straight links along their local z axis, or ``lines``
    (n, 3) for the kinematic-line vectors of curved links. ``actions`` is "direct" or "inverse",
    or one of those per link. ``order`` is the activation sequence (a permutation of "xyz").
    ``bend_limits`` (n,): largest angle in radians between the directions of link i-1 and link i
    (link 0 is the base z axis). ``angle_limits`` (n, 3, 2): lower/upper activation angles.
    Locked angles (a lock is an angle range with lower == upper; each applies on top of
    ``angle_limits`` and of the locks before it, and must lie within the angle's range there):
    ``two_dof``, True or one bool per link, makes actuators 2-DOF, the last axis of ``order``
    locked at 0 (tz for "xyz"; the paper's reduction "to facilitate the evaluation of inverse
    kinematics"); ``locks``, a mapping {link index: {"x" | "y" | "z": value}}, locks any angles;
    ``brakes``, a mapping {link index: (tx, ty, tz)}, brakes joints, all three angles locked
    (the paper's braking "to lock the joints with passive links"). Link indices are 0-based.
    ``name`` and ``units`` (the unit of length, e.g. "m") are metadata kept in robot files.
    ``feed``: the robot rides a feed axis (a linear stage along z through a port at the
    origin; at depth d the base sits at (0, 0, d - total_length)): True for a stage that
    travels the whole of [0, total_length], or its travel (min, max) within it.
    Invalid input raises ``ValueError`` naming the argument and link."""
    def __new__(
        cls,
        lengths: _ArrayLike | None = None,
        actions: str | Sequence[str] | None = None,
        order: str = "xyz",
        *,
        lines: _ArrayLike | None = None,
        bend_limits: _ArrayLike | None = None,
        angle_limits: _ArrayLike | None = None,
        two_dof: bool | Sequence[bool] | _ArrayLike | None = None,
        locks: Mapping[int, Mapping[str, float]] | None = None,
        brakes: Mapping[int, _ArrayLike] | None = None,
        name: str | None = None,
        units: str | None = None,
        feed: bool | tuple[float, float] | Sequence[float] | _Array | None = None,
    ) -> Robot: ...
    @staticmethod
    def paper_six_link(length: float = 1.0) -> Robot:
        """The paper's six-link robot of Table 1 (straight direct links of equal ``length``)."""
    @staticmethod
    def table1_angles() -> _Array:
        """The tightened position of paper Table 1, (6, 3) radians."""
    @property
    def n(self) -> int:
        """Number of links n."""
    def __len__(self) -> int: ...
    @property
    def lengths(self) -> _Array:
        """Link lengths, (n,)."""
    @property
    def lines(self) -> _Array:
        """Kinematic-line vectors T_i^pr, (n, 3)."""
    @property
    def actions(self) -> list[str]:
        """Actuator actions, one "direct" or "inverse" per link."""
    @property
    def order(self) -> str:
        """Activation sequence, e.g. "xyz"."""
    @property
    def total_length(self) -> float:
        """Sum of the link lengths."""
    @property
    def angle_limits(self) -> _Array:
        """Activation-angle limits, (n, 3, 2): lower and upper bound of (tx, ty, tz) per link,
        ``-inf``/``inf`` where unbounded (a link without limits is unbounded on all three); a
        locked angle has ``lower == upper``."""
    @property
    def bend_limits(self) -> _Array:
        """Bend limits, (n,) radians; NaN for a link without one."""
    @property
    def locked(self) -> npt.NDArray[np.bool_]:
        """Which activation angles are locked, (n, 3) bool: (tx, ty, tz) per link, True where the
        angle's range is a single value (a 2-DOF actuator's last axis, a brake, ``locks``)."""
    @property
    def lock_values(self) -> _Array:
        """The values of the locked angles, (n, 3): the value where ``locked`` is True, 0.0 where
        the angle is free."""
    @property
    def braked(self) -> npt.NDArray[np.bool_]:
        """Which joints are braked, (n,) bool: all three angles locked."""
    @property
    def dofs(self) -> npt.NDArray[np.int64]:
        """Free activation angles per actuator, (n,) int64: 3, 2 for a 2-DOF actuator, 0 for a
        braked joint."""
    @property
    def end_faces(self) -> _Array:
        """The end faces E_i, (n, 3, 3): the fixed rotation at the end of each link, between its
        turned frame and its child's (robot files' ``end_face``); the identity for a link
        without one."""
    @property
    def two_dof_axis(self) -> str:
        """The angle a 2-DOF actuator locks: the last axis of the activation order, "x", "y" or
        "z" ("z" for the default "xyz")."""
    @property
    def name(self) -> str | None:
        """The robot's name (metadata from the constructor or a robot file), or None."""
    @property
    def units(self) -> str | None:
        """The unit of length of the link lengths (informational, e.g. "m"), or None."""
    @property
    def feed(self) -> tuple[float, float] | None:
        """The travel (min, max) of the robot's feed axis (the depths its stage reaches; (0,
        total_length) unless the robot declares less), or None for a robot without one."""
    @staticmethod
    def load(path: str | os.PathLike[str]) -> Robot:
        """Read a robot file, TOML or JSON by its extension (``.toml`` or ``.json``).

        ``path`` is a str or os.PathLike. A file that cannot be read raises ``OSError``
        (``FileNotFoundError`` when it does not exist, ``IsADirectoryError`` for a directory).
        Raises ``ValueError`` naming the file for: an unknown extension; a path that is not a
        regular file (a FIFO, a socket, a device), refused at once, before anything is read
        from it, so that loading a FIFO never blocks; a byte that is not UTF-8 (with its line
        and column); a description that does not follow the schema (with line and column, the
        message quoting at most about 80 characters of the line); an invalid robot (with the
        link)."""
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the robot to a file, TOML or JSON by its extension (``.toml`` or ``.json``);
        ``Robot.load`` gives it back identically. An existing file is replaced."""
    @staticmethod
    def from_toml(text: str) -> Robot:
        """Parse a robot description in TOML (schema in docs/robot-format.md)."""
    @staticmethod
    def from_json(text: str) -> Robot:
        """Parse a robot description in JSON (schema in docs/robot-format.md)."""
    def to_toml(self) -> str:
        """The robot as a TOML description; ``Robot.from_toml`` gives it back identically."""
    def to_json(self) -> str:
        """The robot as a JSON description; ``Robot.from_json`` gives it back identically.
        Infinite angle limits cannot be written as JSON (``ValueError``; use TOML)."""
    def to_urdf(self, name: str | None = None, joints: _UrdfJoints = "revolute") -> str:
        """The robot as a URDF document whose ``<robot>`` is named ``name`` (by default the robot's
        ``name``, or "trunk" for a robot without one). With
        ``joints="revolute"`` (the default), joint ``j{i}_{x|y|z}`` (i from 1) takes the
        activation angle t_x, t_y or t_z of actuator i unchanged; ``link{i}`` is link i and
        ``tip`` the end effector. With ``joints="spherical"`` (MuJoCo's URDF extension), an
        actuator whose three angles are free is the spherical joint ``j{i}``; locked angles
        have no joint. A robot with a feed axis has the root link ``port`` and the prismatic
        joint ``feed`` along z to ``base`` (position depth - total_length; see docs/mjcf.md)."""
    def to_mjcf(self, joints: _Joints = "ball", name: str | None = None) -> str:
        """The robot as an MJCF (MuJoCo) model named ``name`` (by default the robot's ``name``,
        or "trunk"), with ``joints="ball"`` (one ball
        joint ``j{i}`` per actuator whose three angles are free) or ``"hinge"`` (one hinge
        ``j{i}_{x|y|z}`` per free activation angle, its range the angle limits). Body
        ``link{i}`` is link i (its frame at the link's start), site ``tip`` the end effector;
        locked angles have no joint. ``mjcf_qpos`` gives the ``qpos`` of angles. A robot with
        a feed axis has body ``base`` on the slide joint ``feed`` along z (qpos the base's z,
        depth - total_length; range the travel so mapped). See docs/mjcf.md."""
    def mjcf_qpos(
        self, angles: _ArrayLike, joints: _Joints = "ball", depths: _ArrayLike | None = None
    ) -> _Array:
        """The MuJoCo ``qpos`` of activation angles for the model of ``to_mjcf(joints)``: angles
        (n, 3) -> (nq,), or a trajectory (T, n, 3) -> (T, nq). Per link in order: a ball joint's
        unit quaternion (w, x, y, z) of R_i^{i-1} (w >= 0), or its hinges' angles, the
        activation angles unchanged. Locked angles have no entry, and must equal their lock
        value (``ValueError`` otherwise). A robot with a feed axis needs ``depths`` (a number
        for angles (n, 3), (T,) for a trajectory): its qpos starts with the slide joint
        ``feed``'s position, the base's z, depth - total_length."""
    def mjcf_nq(self, joints: _Joints = "ball") -> int:
        """The length ``nq`` of ``mjcf_qpos`` for ``joints``: 4 per ball joint, 1 per hinge, 1 for
        the slide joint ``feed`` of a feed axis."""
    def __reduce__(self) -> tuple[Callable[[str], Robot], tuple[str]]: ...
    def fk(self, angles: _ArrayLike, depth: float | None = None) -> Pose:
        """Forward kinematics for activation angles (n, 3) in radians, (tx, ty, tz) per joint, or
        the same numbers flat, (3n,). With ``depth``, the robot on its feed axis at that feed
        position: the link ends translated to the base at (0, 0, depth - total_length), the
        depth within the stage's travel (``feed``, by default [0, total_length])."""
    def fk_batch(
        self, angles: _ArrayLike, out: _Array | None = None, *, depths: _ArrayLike | None = None
    ) -> _Array:
        """Forward kinematics of a batch: angles (B, n, 3) -> link ends (B, n+1, 3), in parallel
        with the GIL released (results identical whatever the number of threads), a piece of
        configurations at a time (Ctrl-C interrupts between pieces with ``KeyboardInterrupt``).
        With `out` (a writeable C-contiguous float64 array of that shape) the points go there
        and `out` is returned: reusing one buffer saves the first-touch page faults of a fresh
        result (about a fifth of the time on large batches). On an error (non-finite angles) or
        an interrupt, `out` may have been partly written. With ``depths`` (B,), configuration
        b on the feed axis at ``depths[b]``, as ``fk(angles[b], depth=depths[b])``."""
    def end_effector(self, angles: _ArrayLike, depth: float | None = None) -> _Array:
        """The end effector p_n for activation angles (n, 3) (or flat, (3n,)): a (3,) array,
        equal to ``fk(angles, depth).end`` without computing the rest of the pose."""
    def end_effector_batch(self, angles: _ArrayLike, depths: _ArrayLike | None = None) -> _Array:
        """The end effectors of a batch: angles (B, n, 3) -> (B, 3), row k equal to
        ``end_effector(angles[k])`` and to ``fk_batch(angles)[:, -1]``; in parallel with the GIL
        released (results identical whatever the number of threads), without holding every link
        end of the batch at once; Ctrl-C interrupts between blocks. With ``depths`` (B,), row k
        is configuration k on the feed axis at ``depths[k]``, as ``end_effector(angles[k],
        depths[k])`` and ``fk_batch(angles, depths=depths)[:, -1]``."""
    def jacobian(self, angles: _ArrayLike) -> _Array:
        """The positional Jacobian of the end effector at activation angles (n, 3) (or flat,
        (3n,)): a (3, 3n) array, d p_n / d angles. Column ``3 i + k`` is the derivative with
        respect to ``angles[i, k]``, angle k (0 = tx, 1 = ty, 2 = tz) of joint i (0-based),
        whatever the activation order: the columns follow the row-major order of ``angles``, so
        that ``jacobian(angles) @ dq.ravel()`` is the first-order move of ``end_effector`` for
        a change ``dq`` (n, 3)."""
    def correct(
        self, angles: _ArrayLike, projections: _ArrayLike, policy: _Policy = "smallest"
    ) -> Step:
        """One geometric IK step (paper section 4): from activation ``angles`` (n, 3) to the desired
        global ``projections`` (n, 3), one branch per link chosen by ``policy``:
        "smallest" (default; smallest correction rotation), "nearest" (new angles nearest the
        current ones) or "limits" (inside the angle limits; ``within_limits`` says if none fit)."""
    def correct_all(
        self, angles: _ArrayLike, projections: _ArrayLike, max_branches: int = 4096
    ) -> list[Step]:
        """Every branch combination of the geometric step (at most 4**n, refused with ValueError
        above ``max_branches``, before any is stored). A result larger than the memory the
        process can hold raises ``MemoryError`` before it is allocated; Ctrl-C interrupts the
        enumeration (``KeyboardInterrupt``)."""
    def solve(
        self,
        goal: _ArrayLike,
        angles0: _ArrayLike | None = None,
        method: _Method = "geometric",
        direction: _ArrayLike | None = None,
        obstacles: _ArrayLike | None = None,
        tol: float | None = None,
        max_iter: int | None = None,
    ) -> Solution:
        """Inverse kinematics for an end-effector ``goal`` (3,) from activation angles ``angles0``
        (n, 3) or flat (3n,); by default the neutral start, every angle 0 (clamped into its
        angle limits). ``method``: "geometric" (the backbone of least bending, then every link
        turned onto it with its roll chosen; default), "paper" (FABRIK and the paper's step,
        which carries each roll along), "rm" (pseudo-inverse resolved motion) or "dls" (damped
        least squares). ``direction`` (3,): the last link's kinematic line must point that way.
        ``obstacles`` (k, 4): spheres (centre xyz, radius) no link may enter. ``tol`` defaults
        to 1e-9 of the total length. An unreachable goal is a status, not an exception."""
    def fit_curve(self, curve: _ArrayLike, angles0: _ArrayLike | None = None) -> CurveFit:
        """Fit the trunk to ``curve``: samples (m, 3) of a space curve starting at the base (the
        origin), joined by straight segments (the polyline through them; sample a smooth curve
        as finely as it must be followed), or a batch (B, m, 3) of curves. Every link end is
        placed on the curve in order along it: the first point of the rest of the curve at the
        link's chord length from the link's start; each link is then turned onto its chord with
        its roll chosen as the default method chooses it (the least turn from ``angles0``,
        within the angle limits where a roll fits them). ``angles0`` (n, 3) defaults to the
        neutral start. Returns a ``CurveFit`` with the angles, every link end's distance to the
        curve and the measured status, the failing link and by how much. The GIL is released."""
    def follow_the_leader(
        self, path: _ArrayLike, depths: _ArrayLike, angles0: _ArrayLike | None = None
    ) -> Trajectory:
        """Follow the leader through the port: the robot is pushed along the z axis through a port
        at the origin by a linear stage (its feed axis, see ``Robot.feed``); at feed position
        ``depth`` its base sits at (0, 0, depth - total_length). ``path`` (m, 3): samples of a
        curve from the port (its first sample the origin) leaving it towards +z, the polyline
        through them; or a batch (B, m, 3) of paths. ``depths`` (T,): feed positions, never
        decreasing, each in the stage's travel (``Robot.feed``, by default [0, total_length]);
        for a batch, (T,) shared by every path or (B, T), each path's own. At every depth every
        link end past the port lies on the path, the tip leading, and the link ends behind the
        port on the -z axis, the links there straight; each depth starts from the angles of the
        depth before (``angles0``, by default the neutral start, for the first), so the angles
        move continuously. Returns a ``Trajectory`` of shape (T,), or (B, T) for a batch (row b
        bit-identical to the call with ``path[b]`` alone), with ``depths`` beside the angles
        and ``distances`` (..., n), every link end's distance from its place; a step's
        ``error`` is the largest of them, its status the measured one (``"unreachable"``: the
        path too short at that depth; ``"outside_limits"``: a bend a joint cannot make). The
        GIL is released; the paths of a batch are followed on several threads."""
    def positions_at(self, angles: _ArrayLike, depth: float) -> _Array:
        """The link ends (n+1, 3) of ``angles`` at feed position ``depth``: forward kinematics with
        the base at (0, 0, depth - total_length), the depth within the stage's travel
        (``feed``, by default [0, total_length]); the same as ``fk(angles, depth).positions``."""
    def workspace(self, samples: int, seed: int | None = None, links: bool = False) -> _Array:
        """Sample the workspace: ``samples`` random configurations within the joint limits (each
        angle uniform in its ``angle_limits``, else in [-pi, pi); a link whose bend exceeds its
        bend limit is resampled), through forward kinematics. Returns the end effectors
        (samples, 3), or with ``links=True`` every link end (samples, n+1, 3). Deterministic for
        a ``seed`` (``None`` means 0) whatever the number of threads; GIL released, Ctrl-C
        interrupts between pieces with ``KeyboardInterrupt``."""
    def reachable(
        self,
        goals: _ArrayLike,
        *,
        tol: float | None = None,
        max_iter: int | None = None,
        obstacles: _ArrayLike | None = None,
    ) -> npt.NDArray[np.bool_]:
        """Which ``goals`` (k, 3) the geometric solver reaches: each solved independently, in
        parallel, from the neutral start (zero angles, clamped into any angle limits); ``True``
        iff the status is "converged" (FK of the solution within ``tol`` of the goal, no
        obstacle entered). ``False``: out of reach, blocked, or not found within ``max_iter``.
        ``obstacles`` (m, 4): spheres (centre xyz, radius). Returns a bool array (k,). GIL
        released; Ctrl-C interrupts between pieces of goals with ``KeyboardInterrupt``."""
    def solve_trajectory(
        self,
        goals: _ArrayLike,
        angles0: _ArrayLike | None = None,
        directions: _ArrayLike | None = None,
        *,
        method: _Method = "geometric",
        obstacles: _ArrayLike | None = None,
        tol: float | None = None,
        max_iter: int | None = None,
        progress: bool = False,
    ) -> Trajectory:
        """Solve a trajectory of ``goals`` (T, 3), each step warm-started from the previous
        solution (the first from ``angles0``, (n, 3) or flat (3n,), by default the neutral start
        of ``solve``); ``directions`` (T, 3) optional. Returns a
        ``Trajectory`` of arrays. A step that fails is reported in ``status`` and the next
        starts from the configuration it returned. ``progress=True`` shows a tqdm bar; Ctrl-C
        interrupts between chunks with ``KeyboardInterrupt``."""
    def solve_batch(
        self,
        goals: _ArrayLike,
        angles0: _ArrayLike | None = None,
        directions: _ArrayLike | None = None,
        *,
        method: _Method = "geometric",
        obstacles: _ArrayLike | None = None,
        tol: float | None = None,
        max_iter: int | None = None,
        progress: bool = False,
    ) -> Trajectory:
        """Solve independent problems in parallel (GIL released, results identical whatever the
        number of threads): ``goals`` (B, 3) are B problems from ``angles0`` (by default the
        neutral start of ``solve``); (B, T, 3) are B
        trajectories of T warm-started steps, each from ``angles0`` (long ones side by side, a
        range of steps at a time; the progress bar counts their steps). ``directions`` has the
        shape of ``goals``. Returns a ``Trajectory`` of arrays with leading shape (B,) or (B, T)."""

def helix(reach: float, steps: int) -> _Array:
    """The smooth test path of trajectories: ``steps`` goals, an array (steps, 3), on two turns of
    a helix about the base z axis for a chain of total length ``reach`` (``robot.total_length``;
    ``n`` for ``n`` unit links). Goal k is at s = k / (steps - 1) (``numpy.linspace(0, 1,
    steps)``: both ends included; s = 0 for one goal), angle a = 4 pi s, at
    (0.35 reach cos a, 0.35 reach sin a, reach (0.45 + 0.2 s)): every goal lies at 57 % to 74 %
    of ``reach`` from the base. ``reach`` must be positive and at most 1e150 and ``steps`` a
    non-negative integer of at most 1e8, else ``ValueError``."""

def bends(robot: Robot, angles: _ArrayLike) -> _Array:
    """The bend of every link (radians, in [0, pi]): the angle between the direction of link i-1
    (the base z axis for link 1) and that of link i, their global projections (the angle a bend
    limit bounds). ``angles``: one configuration (n, 3) or a batch (B, n, 3); returns (n,) or
    (B, n). Computed on the link ends of ``Robot.fk_batch``, GIL released."""

def limit_margins(robot: Robot, angles: _ArrayLike) -> tuple[_Array, _Array]:
    """How near every angle and joint is to its limits: ``(distances, nearness)``.
    ``distances`` (..., n, 3), radians: each activation angle's distance to its nearest finite
    bound, ``min(t - lower, upper - t)``, negative outside its range; NaN for an angle without
    a finite bound and for a locked angle. ``nearness`` (..., n): per joint the largest of
    ``1 - distance / half range`` over its angles (the half range is pi for a range open on one
    side) and of ``bend / bend limit``: 0 in the middle of every range with no bend, 1 at a
    limit, above 1 outside; NaN for a joint without limits. ``angles``: (n, 3) or (B, n, 3).
    GIL released."""

def clearances(robot: Robot, angles: _ArrayLike, obstacles: _ArrayLike) -> _Array:
    """The signed clearance of every link segment to every obstacle: the distance from the
    sphere's centre to the segment p_{i-1} p_i minus its radius, negative inside.
    ``obstacles``: (k, 4) rows ``(x, y, z, radius)``, radii non-negative. ``angles``: (n, 3)
    or (B, n, 3); returns (n, k) or (B, n, k). GIL released."""

def nearest_clearances(
    robot: Robot, angles: _ArrayLike, obstacles: _ArrayLike
) -> tuple[_Array, _Array]:
    """The nearest obstacle of every link segment and the nearest segment of every obstacle,
    without the table of ``clearances``: ``(segments, per_obstacle)``. ``segments`` (..., n):
    each segment's smallest clearance over the obstacles (inf without obstacles);
    ``per_obstacle`` (k,): each obstacle's smallest clearance over every segment of every
    configuration. ``angles``: (n, 3) or (B, n, 3); ``obstacles``: (k, 4). GIL released."""

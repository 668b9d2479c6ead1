"""The default method on constrained actuators: 2-DOF actuators, locked angles, braked joints and
ranges not symmetric about 0 (the tracking solver), obstacles that leave an answer alone unless
it enters them, and ``max_iter`` as a cap for every method.

Every goal of a trajectory or a cold solve is FK of a configuration inside the limits, so it is
reachable inside the limits by construction; answers are checked against an independent numpy
FK (plain matrix products of the conventions in shared/design/kinematics.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import trunk_kinematics as tk

ORDERS = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"]
AXES = "xyz"
CONVERGED, MAX_ITER, BLOCKED, OUTSIDE_LIMITS = 0, 2, 3, 4
METHODS = ["geometric", "paper", "rm", "dls"]


# --- an independent FK, vectorised over configurations -------------------------------------


def _rot(axis: int, a: np.ndarray) -> np.ndarray:
    """Elementary rotations (..., 3, 3) about axis 0, 1 or 2 (right-handed, active)."""
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    if axis == 0:
        rows = [[one, zero, zero], [zero, c, -s], [zero, s, c]]
    elif axis == 1:
        rows = [[c, zero, s], [zero, one, zero], [-s, zero, c]]
    else:
        rows = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def ref_points(case: Case, q: np.ndarray) -> np.ndarray:
    """Link ends p_0 .. p_n, (..., n+1, 3), for angles q (..., n, 3): M_i = M_{i-1} A_i [T_i]."""
    q = np.asarray(q, dtype=float)
    batch = q.shape[:-2]
    frame = np.broadcast_to(np.eye(3), batch + (3, 3))
    p = np.zeros(batch + (3,))
    points = [p]
    for i in range(case.n):
        a = np.broadcast_to(np.eye(3), batch + (3, 3))
        for axis in case.order:
            k = AXES.index(axis)
            a = _rot(k, q[..., i, k]) @ a
        if case.actions[i] == "inverse":
            a = np.swapaxes(a, -1, -2)
        frame = frame @ a
        p = p + frame @ case.lines[i]
        points.append(p)
    return np.stack(points, axis=-2)


def clearance(case: Case, q: np.ndarray, obstacles: np.ndarray) -> float:
    """Smallest (distance from a link segment to a sphere's centre) - radius."""
    p = ref_points(case, q)
    a, b = p[:-1], p[1:]
    ab = b - a
    worst = math.inf
    for o in obstacles:
        t = np.clip(((o[:3] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
        d = np.linalg.norm(a + t[:, None] * ab - o[:3], axis=-1) - o[3]
        worst = min(worst, float(d.min()))
    return worst


# --- random constrained robots --------------------------------------------------------------


@dataclass
class Case:
    """A robot and what the test expects of it, computed independently of the robot's getters."""

    kwargs: dict[str, Any]
    n: int
    order: str
    actions: list[str]
    lines: np.ndarray
    lo: np.ndarray  # (n, 3) expected ranges, locks applied
    hi: np.ndarray
    locked: np.ndarray  # (n, 3) bool
    values: np.ndarray  # (n, 3) lock values, 0 where free
    robot: tk.Robot = field(init=False)

    def __post_init__(self) -> None:
        self.robot = tk.Robot(**self.kwargs)

    @property
    def reach(self) -> float:
        return float(np.linalg.norm(self.lines, axis=1).sum())

    def describe(self) -> str:
        kw = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in self.kwargs.items()}
        return f"tk.Robot(**{kw!r})"


def make_case(
    seed: int,
    n: int,
    constrained: bool = True,
    curved: bool = True,
    brake: bool | None = None,
    trunk: bool = False,
    min_range: float = 0.05,
) -> Case:
    """A random robot from `seed`: lengths 0.3..2, random actions and order, some curved links;
    if `constrained`, asymmetric ranges (at least `min_range` each way), 2-DOF actuators, random
    locks and sometimes a brake. A `trunk` is a robot like those the paper describes: lengths
    0.5..1.5, ranges of 0.45..0.9 rad each way (or shifted to one side), 2-DOF actuators and
    sometimes a brake, no other locks."""
    rng = np.random.default_rng(seed)
    order = ORDERS[rng.integers(6)]
    actions = [("direct", "inverse")[rng.integers(2)] for _ in range(n)]
    lengths = rng.uniform(0.5, 1.5, n) if trunk else rng.uniform(0.3, 2.0, n)
    lines = np.zeros((n, 3))
    lines[:, 2] = lengths
    bent = curved and rng.random() < 0.5
    if bent:
        tilt = 0.3 if trunk else 0.5
        for i in np.flatnonzero(rng.random(n) < 0.4):
            v = np.array([*rng.uniform(-tilt, tilt, 2), 1.0])
            lines[i] = lengths[i] * v / np.linalg.norm(v)
    kwargs: dict[str, Any] = {"order": order, "actions": actions}
    if bent:
        kwargs["lines"] = lines
    else:
        kwargs["lengths"] = lengths
    lo, hi = np.full((n, 3), -np.inf), np.full((n, 3), np.inf)
    locked, values = np.zeros((n, 3), bool), np.zeros((n, 3))
    if not constrained:
        return Case(kwargs, n, order, actions, lines, lo, hi, locked, values)
    # Asymmetric ranges, most containing 0 (a 2-DOF actuator locks its last axis at 0).
    lo = -rng.uniform(0.45, 0.9, (n, 3)) if trunk else -rng.uniform(min_range, 1.0, (n, 3))
    hi = rng.uniform(0.45, 0.9, (n, 3)) if trunk else rng.uniform(min_range, 1.0, (n, 3))
    shifted = rng.random((n, 3)) < 0.15
    lo[shifted] = np.abs(lo[shifted]) * 0.3
    hi[shifted] = lo[shifted] + rng.uniform(0.2, 1.0, int(shifted.sum()))
    last = AXES.index(order[2])
    two_dof = rng.random(n) < 0.4
    lo[two_dof, last] = -np.abs(lo[two_dof, last]) - 0.05
    hi[two_dof, last] = np.abs(hi[two_dof, last]) + 0.05
    kwargs["angle_limits"] = np.stack([lo, hi], axis=-1)
    if two_dof.any():
        kwargs["two_dof"] = two_dof.tolist()
        locked[two_dof, last] = True
    locks: dict[int, dict[str, float]] = {}
    for i in range(n):
        for k in range(3):
            if not trunk and not locked[i, k] and rng.random() < 0.15:
                v = float(rng.uniform(lo[i, k], hi[i, k]))
                locks.setdefault(i, {})[AXES[k]] = v
                locked[i, k], values[i, k] = True, v
    if locks:
        kwargs["locks"] = locks
    if brake is None:
        brake = rng.random() < 0.4
    if brake:
        i = int(rng.integers(n))
        b = np.where(locked[i], values[i], rng.uniform(lo[i], hi[i]))
        kwargs["brakes"] = {i: tuple(float(x) for x in b)}
        locked[i], values[i] = True, b
    lo, hi = np.where(locked, values, lo), np.where(locked, values, hi)
    return Case(kwargs, n, order, actions, lines, lo, hi, locked, values)


def config_path(
    lo: np.ndarray, hi: np.ndarray, steps: int, seed: int, turns: int = 3
) -> np.ndarray:
    """A smooth closed path (steps, n, 3) of configurations strictly inside [lo, hi] (a locked
    angle at its value exactly); the same curve for any number of steps."""
    rng = np.random.default_rng(seed)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    ph = rng.uniform(0, 2 * np.pi, lo.shape + (2,))
    s = np.linspace(0, 2 * np.pi * turns, steps)[:, None, None]
    wave = 0.55 * np.sin(s + ph[..., 0]) + 0.3 * np.sin(2 * s + ph[..., 1])
    return mid + 0.9 * half * wave


def path_box(case: Case, c: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The ranges of the configuration paths: the robot's, narrowed to [-c, c] where that leaves
    some room (a locked angle keeps its value, an unbounded one gets [-c, c])."""
    lo, hi = np.maximum(case.lo, -c), np.minimum(case.hi, c)
    keep = lo >= hi
    lo[keep], hi[keep] = case.lo[keep], case.hi[keep]
    return lo, hi


def check_robot_matches(case: Case) -> None:
    """The robot holds the ranges and locks the test computed (so the test's expectations are
    the robot's)."""
    np.testing.assert_array_equal(case.robot.locked, case.locked)
    np.testing.assert_array_equal(case.robot.lock_values, case.values)
    np.testing.assert_array_equal(case.robot.angle_limits[..., 0], case.lo)
    np.testing.assert_array_equal(case.robot.angle_limits[..., 1], case.hi)
    np.testing.assert_array_equal(case.robot.braked, case.locked.all(axis=1))


def check_in_limits(case: Case, angles: np.ndarray, what: str) -> None:
    a = np.asarray(angles)
    low = a < case.lo - 1e-9
    high = a > case.hi + 1e-9
    if low.any() or high.any():
        idx = np.argwhere(low | high)[0]
        raise AssertionError(
            f"{what}: angle {tuple(idx.tolist())} = {a[tuple(idx)]!r} outside "
            f"[{case.lo[tuple(idx[-2:])]}, {case.hi[tuple(idx[-2:])]}]; {case.describe()}"
        )
    lk = np.broadcast_to(case.locked, a.shape)
    vals = np.broadcast_to(case.values, a.shape)
    off = np.abs(a[lk] - vals[lk])
    assert off.size == 0 or off.max() <= 1e-12, (
        f"{what}: a locked angle moved by {off.max():.3g}; {case.describe()}"
    )


robot_seeds = st.integers(0, 2**32 - 1)


# --- the trajectory property ----------------------------------------------------------------


def check_trajectory(
    case: Case, steps: int, path_seed: int, converged: float, jumps: float = 0.0
) -> None:
    """A smooth in-limit configuration path of `steps` configurations, its goals by FK, solved as
    a trajectory from its first configuration, then the same curve twice as finely: at least the
    fraction `converged` of the steps converged (checked by the independent FK), every step
    inside the limits with the locks exact, and on both paths every change of an angle between
    converged steps (but a fraction `jumps` of them) at most 25x the largest goal step (relative
    to the reach). A jump to another
    branch is a change of its own size however fine the path: the finer path's bound, half as
    large, catches what the coarser one lets through."""
    check_robot_matches(case)
    robot = case.robot
    plo, phi = path_box(case)
    q1 = config_path(plo, phi, steps, path_seed)
    q2 = config_path(plo, phi, 2 * steps - 1, path_seed)  # the same curve, twice as finely
    np.testing.assert_array_equal(q2[::2], q1)
    check_in_limits(case, q1, "the configuration path")
    reach = case.reach
    label = f"{case.describe()}, path seed {path_seed}, {steps} steps"
    for q in (q1, q2):
        goals = np.asarray(robot.end_effector_batch(q))
        # The goals are the independent FK of the path.
        np.testing.assert_allclose(ref_points(case, q)[:, -1], goals, rtol=0, atol=1e-12 * reach)
        tr = robot.solve_trajectory(goals, q1[0])
        a = np.asarray(tr.angles)
        ok = np.asarray(tr.status) == CONVERGED
        assert a.shape == (len(goals), case.n, 3)
        bad = np.flatnonzero(~ok)
        assert ok.mean() >= converged, (
            f"{bad.size}/{len(goals)} steps not converged, first step {bad[0]} status "
            f"{np.asarray(tr.status)[bad[0]]} (error {np.asarray(tr.error)[bad[0]]:.3g}); {label}"
        )
        # Whatever the status, inside the limits with the locks exact.
        check_in_limits(case, a, f"trajectory of {len(goals)} steps; {label}")
        miss = np.linalg.norm(ref_points(case, a[ok])[:, -1] - goals[ok], axis=1)
        assert miss.size == 0 or miss.max() <= 2e-9 * reach, f"FK misses by {miss.max():.3g}"
        step = np.linalg.norm(np.diff(goals, axis=0), axis=1).max() / reach
        both = ok[1:] & ok[:-1]
        change = np.abs(np.diff(a, axis=0)).max(axis=(1, 2))[both]
        over = int((change > 25 * step).sum())
        assert over <= jumps * len(goals), (
            f"{len(goals)} steps: {over} angle changes over 25x the goal step, the largest "
            f"{change.max():.4g} (x{change.max() / step:.0f}); {label}"
        )


# Dead ends: a redundant robot reaches most goals with many answers, and the one a trajectory
# follows is fixed by the path so far. Near the edge of the workspace the ranges leave, a goal
# can be out of reach of every answer near the current one, though other answers reach it: the
# step reports max_iter and the trajectory goes on continuously (docs/kinematics.md, "Dead
# ends"). On random trunks that happens on about one robot in a hundred (damped least squares
# misses goals of the same paths on one in seven), on robots of few links with narrow ranges
# more often; the bars below say so, and the examples run in the same order on every run.


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    seed=robot_seeds,
    n=st.integers(5, 10),
    steps=st.integers(1000, 2000),
    path_seed=st.integers(0, 2**32 - 1),
)
def test_trunk_trajectories_converge_inside_the_limits_and_continuously(
    seed: int, n: int, steps: int, path_seed: int
) -> None:
    check_trajectory(make_case(seed, n, trunk=True), steps, path_seed, converged=0.95)


@settings(max_examples=40, deadline=None, derandomize=True)
@example(seed=1, n=3, steps=1000, path_seed=1)
@given(
    seed=robot_seeds,
    n=st.integers(3, 10),
    steps=st.integers(1000, 2000),
    path_seed=st.integers(0, 2**32 - 1),
)
def test_trajectories_stay_inside_the_limits_and_continuous(
    seed: int, n: int, steps: int, path_seed: int
) -> None:
    """Any robot of three links or more, ranges as narrow as 0.3 rad each way, locks and (on
    five links or more) brakes: at least 80% of the steps converged, and no more than one step
    in a hundred over 25x the goal step (on few links with narrow ranges the answer can swing
    fast along its free directions near a dead end)."""
    case = make_case(seed, n, min_range=0.3, brake=None if n >= 5 else False)
    check_trajectory(case, steps, path_seed, converged=0.8, jumps=0.01)


# --- cold solves ------------------------------------------------------------------------------

# A cold solve from zeros is a non-convex problem inside a box of ranges (some far from zero, few
# free angles on short robots): no local method reaches every in-limit goal from one start. The
# project's bar (shared/checks/constrained.py) is 99 % of in-limit goals on its 6- and 8-link
# robots; on random robots of 6..10 links (2-DOF actuators, locks, brakes, curved links, ranges
# as narrow as 0.1 rad that need not contain 0) we ask 98 %, on random 2..5-link robots (as few
# as 2 free angles) 90 %, and on both at least as many as damped least squares from the same
# start (an independent baseline). Failures must be honest: status max_iter, off the goal.
COLD_BARS = {(6, 10): 0.98, (2, 5): 0.90}


@pytest.mark.parametrize("sizes", list(COLD_BARS))
def test_cold_solves_from_zeros_converge_inside_the_limits(sizes: tuple[int, int]) -> None:
    total, good, dls_good = 0, 0, 0
    failures = []
    for seed in range(30):
        n = sizes[0] + seed % (sizes[1] - sizes[0] + 1)
        case = make_case(1000 + 100 * n + seed, n)
        robot = case.robot
        rng = np.random.default_rng(seed)
        plo, phi = path_box(case)
        qc = rng.uniform(plo, phi, (30, case.n, 3))
        goals = np.asarray(robot.end_effector_batch(qc))
        start = np.clip(np.zeros((case.n, 3)), case.lo, case.hi)
        for k, g in enumerate(goals):
            sol = robot.solve(g, start)
            a = np.asarray(sol.angles)
            # Whatever the status, the answer is inside the limits, its locks exact.
            check_in_limits(case, a, f"cold solve {k}; {case.describe()}")
            assert sol.within_limits
            miss = float(np.linalg.norm(ref_points(case, a)[-1] - g))
            if int(sol.status) == CONVERGED:
                assert miss <= 2e-9 * case.reach, f"converged but misses by {miss:.3g}"
                good += 1
            else:
                assert int(sol.status) == MAX_ITER and miss > 1e-9 * case.reach, sol
                failures.append((case.describe(), g.tolist(), sol.error))
            dls_good += int(robot.solve(g, start, method="dls").status) == CONVERGED
            total += 1
    bar = COLD_BARS[sizes]
    assert good >= bar * total, f"{good}/{total} cold solves converged; first: {failures[:1]}"
    assert good >= dls_good, f"{good}/{total} cold solves converged, dls {dls_good}"


@settings(max_examples=30, deadline=None)
@given(seed=robot_seeds, n=st.integers(2, 10))
def test_a_start_off_the_locks_still_answers_at_the_locks(seed: int, n: int) -> None:
    """A start with locked angles elsewhere (outside the ranges too) is clamped: the answer keeps
    every lock exactly and every angle in its range."""
    case = make_case(seed, n)
    rng = np.random.default_rng(seed)
    plo, phi = path_box(case)
    goal = case.robot.end_effector(rng.uniform(plo, phi))
    start = rng.uniform(-2.0, 2.0, (n, 3))
    sol = case.robot.solve(goal, start)
    check_in_limits(case, np.asarray(sol.angles), "solve from a start off the locks")
    assert sol.within_limits
    if int(sol.status) == CONVERGED:
        assert np.linalg.norm(ref_points(case, sol.angles)[-1] - goal) <= 2e-9 * case.reach


# --- obstacles --------------------------------------------------------------------------------


def far_obstacle(case: Case, rng: np.random.Generator) -> np.ndarray:
    d = rng.normal(size=3)
    return np.array([[*(3.0 * case.reach * d / np.linalg.norm(d)), 0.05 * case.reach]])


def assert_same_solution(a: Any, b: Any, what: str) -> None:
    assert np.array_equal(np.asarray(a.angles), np.asarray(b.angles)), f"{what}: angles differ"
    assert int(a.status) == int(b.status), f"{what}: status {a.status} vs {b.status}"
    assert a.iterations == b.iterations, f"{what}: iterations {a.iterations} vs {b.iterations}"
    assert a.error == b.error or (math.isnan(a.error) and math.isnan(b.error)), what
    assert a.within_limits == b.within_limits, what


@settings(max_examples=40, deadline=None)
@given(seed=robot_seeds, n=st.integers(2, 10), constrained=st.booleans())
def test_a_far_obstacle_changes_nothing(seed: int, n: int, constrained: bool) -> None:
    case = make_case(seed, n, constrained=constrained)
    robot = case.robot
    rng = np.random.default_rng(seed + 1)
    far = far_obstacle(case, rng)
    plo, phi = path_box(case, 0.8)
    start = np.clip(np.zeros((n, 3)), case.lo, case.hi)
    # Reachable goals, and random points of the ball of the reach (some out of reach).
    goals = list(np.asarray(robot.end_effector_batch(rng.uniform(plo, phi, (4, n, 3)))))
    goals += list(rng.uniform(-1.2, 1.2, (2, 3)) * case.reach)
    for k, g in enumerate(goals):
        a = robot.solve(g, start)
        b = robot.solve(g, start, obstacles=far)
        assert clearance(case, a.angles, far) > 0.5 * case.reach  # far from every link
        assert_same_solution(a, b, f"goal {k} {g.tolist()}; {case.describe()}; obstacle {far}")
    q = config_path(plo, phi, 120, seed)
    path = np.asarray(robot.end_effector_batch(q))
    ta = robot.solve_trajectory(path, q[0])
    tb = robot.solve_trajectory(path, q[0], obstacles=far)
    for name in ("angles", "status", "error", "iterations"):
        assert np.array_equal(np.asarray(getattr(ta, name)), np.asarray(getattr(tb, name))), (
            f"trajectory {name} differ with a far obstacle; {case.describe()}; obstacle {far}"
        )


def check_honest(case: Case, sol: Any, goal: np.ndarray, obstacles: np.ndarray, what: str) -> None:
    """The status says what the answer is: converged iff at the goal, clear and within limits;
    blocked iff it enters an obstacle."""
    a = np.asarray(sol.angles)
    gap = clearance(case, a, obstacles)
    miss = float(np.linalg.norm(ref_points(case, a)[-1] - goal))
    tol = 1e-9 * case.reach
    status = int(sol.status)
    assert status in (CONVERGED, MAX_ITER, BLOCKED, OUTSIDE_LIMITS, 1), what
    if status == CONVERGED:
        assert gap >= -1e-9 and miss <= 2 * tol and sol.within_limits, (
            f"{what}: converged but clearance {gap:.3g}, miss {miss:.3g}"
        )
    if gap < -1e-9:
        assert status == BLOCKED, f"{what}: enters an obstacle by {-gap:.3g} but says {status}"
    if status == BLOCKED:
        assert gap < 1e-9, f"{what}: says blocked but is clear by {gap:.3g}"


@settings(max_examples=40, deadline=None)
@given(seed=robot_seeds, n=st.integers(3, 10), constrained=st.booleans())
def test_an_obstacle_in_the_way_ends_clear_or_reports_blocked(
    seed: int, n: int, constrained: bool
) -> None:
    case = make_case(seed, n, constrained=constrained, brake=False)
    robot = case.robot
    rng = np.random.default_rng(seed + 2)
    plo, phi = path_box(case)
    goal = robot.end_effector(rng.uniform(plo, phi))
    start = np.clip(np.zeros((n, 3)), case.lo, case.hi)
    open_ = robot.solve(goal, start)
    p = ref_points(case, open_.angles)
    # A small sphere on the middle of a middle link of the unobstructed answer.
    i = int(rng.integers(1, n - 1))
    r = 0.15 * float(np.linalg.norm(case.lines[i]))
    centre = (p[i] + p[i + 1]) / 2
    obstacles = np.array([[*centre, r]])
    if np.linalg.norm(goal - centre) < 2 * r or np.linalg.norm(centre) < 2 * r:
        return
    assert clearance(case, open_.angles, obstacles) < 0  # the open answer enters it
    what = f"{case.describe()}; goal {goal.tolist()}; obstacle {obstacles.tolist()}"
    sol = robot.solve(goal, start, obstacles=obstacles)
    check_honest(case, sol, goal, obstacles, what)
    assert not np.array_equal(np.asarray(sol.angles), np.asarray(open_.angles)) or (
        int(sol.status) == BLOCKED
    )
    if sol.within_limits:
        check_in_limits(case, np.asarray(sol.angles), what)


def test_obstacles_in_the_way_of_free_robots_are_mostly_avoided() -> None:
    """On free robots, a small sphere (a tenth of a link) on the open answer's middle link: the
    default method (FABRIK from the start, which pushes links out of obstacles) goes round it
    for three goals in four; the rest stall beside it and say so (max_iter, off the goal)."""
    cleared, total, stuck = 0, 0, []
    for seed in range(40):
        case = make_case(2000 + seed, 4 + seed % 6, constrained=False)
        robot = case.robot
        rng = np.random.default_rng(seed)
        goal = robot.end_effector(rng.uniform(-0.5, 0.5, (case.n, 3)))
        start = np.zeros((case.n, 3))
        p = ref_points(case, robot.solve(goal, start).angles)
        i = case.n // 2
        centre = (p[i] + p[i + 1]) / 2
        obstacles = np.array([[*centre, 0.1 * float(np.linalg.norm(case.lines[i]))]])
        sol = robot.solve(goal, start, obstacles=obstacles)
        check_honest(case, sol, goal, obstacles, case.describe())
        if int(sol.status) == CONVERGED:
            cleared += 1
        else:
            stuck.append((2000 + seed, case.n, str(sol.status), round(sol.error, 4)))
        total += 1
    assert cleared >= 0.75 * total, f"{cleared}/{total} went round the obstacle; not: {stuck}"


# --- max_iter ---------------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=robot_seeds, n=st.integers(2, 10), constrained=st.booleans())
def test_max_iter_is_a_cap_for_every_method(seed: int, n: int, constrained: bool) -> None:
    case = make_case(seed, n, constrained=constrained)
    robot = case.robot
    rng = np.random.default_rng(seed + 3)
    plo, phi = path_box(case, 0.7)
    goals = np.asarray(robot.end_effector_batch(rng.uniform(plo, phi, (4, n, 3))))
    start = np.clip(np.zeros((n, 3)), case.lo, case.hi)
    at_start = ref_points(case, start)[-1]
    tol = 1e-9 * case.reach
    for method in METHODS:
        for cap in (0, 1, 2, 5):
            for k, g in enumerate(goals):
                what = f"{method}, max_iter={cap}, goal {k}; {case.describe()}"
                sol = robot.solve(g, start, method=method, max_iter=cap)
                assert 0 <= sol.iterations <= cap, f"{what}: {sol.iterations} iterations"
                status = int(sol.status)
                miss = float(np.linalg.norm(ref_points(case, sol.angles)[-1] - g))
                if cap == 0 and np.linalg.norm(at_start - g) > tol:
                    assert status == MAX_ITER, f"{what}: status {sol.status} without iterating"
                if status != CONVERGED and sol.iterations == cap and miss > tol:
                    # The goal is reachable (FK of an in-limit configuration): the cap stopped it.
                    assert status == MAX_ITER, f"{what}: status {sol.status}"
            tr = robot.solve_trajectory(goals, start, method=method, max_iter=cap)
            it = np.asarray(tr.iterations)
            assert (it <= cap).all(), f"{method}, trajectory max_iter={cap}: {it.max()}"
            a = np.asarray(tr.angles)
            miss = np.linalg.norm(ref_points(case, a)[:, -1] - goals, axis=1)
            status = np.asarray(tr.status)
            stopped = (status != CONVERGED) & (it == cap) & (miss > tol)
            assert (status[stopped] == MAX_ITER).all(), (
                f"{method}, trajectory max_iter={cap}: statuses {status.tolist()}, "
                f"misses {miss.tolist()}; {case.describe()}"
            )


def test_max_iter_stops_a_far_solve_with_status_max_iter() -> None:
    """A goal far from the start: every method, stopped by a cap below the iterations it needs,
    says that the cap stopped it (max_iter), not that the goal is out of reach."""
    for case in (
        make_case(7, 6, constrained=False, curved=False),
        make_case(8, 6, constrained=True, curved=False, brake=True),
    ):
        robot = case.robot
        q = np.clip(np.full((case.n, 3), 0.6), case.lo, case.hi)
        q = np.where(case.locked, case.values, q)
        goal = robot.end_effector(q)
        start = np.clip(np.zeros((case.n, 3)), case.lo, case.hi)
        assert np.linalg.norm(ref_points(case, start)[-1] - goal) > 0.1 * case.reach
        for method in METHODS:
            full = robot.solve(goal, start, method=method)
            # The baselines ("paper", "rm") may leave the limits: they reach the goal all the same.
            assert int(full.status) in (CONVERGED, OUTSIDE_LIMITS), f"{method}: {full.status}"
            for cap in range(min(full.iterations, 6)):
                sol = robot.solve(goal, start, method=method, max_iter=cap)
                what = f"{method}, max_iter={cap} (needs {full.iterations}); {case.describe()}"
                assert sol.iterations <= cap, what
                miss = float(np.linalg.norm(ref_points(case, sol.angles)[-1] - goal))
                if miss > 1e-9 * case.reach:
                    assert int(sol.status) == MAX_ITER, f"{what}: {sol.status}"
                else:
                    assert int(sol.status) in (CONVERGED, OUTSIDE_LIMITS), what
            assert int(robot.solve(goal, start, method=method, max_iter=0).status) == MAX_ITER


# --- bad input --------------------------------------------------------------------------------
# tests/test_locks.py covers unknown axes, link indices, NaN/inf locks, brakes of the wrong
# length and locks outside a symmetric range; these are the cases it does not reach.

LIMITS = np.array([[[-0.2, 0.6], [0.1, 0.9], [-0.5, -0.1]]] * 2)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"locks": {0: {"x": float(np.float64("nan"))}}}, "tx is locked at NaN"),
        ({"locks": {0: {"x": np.float64(np.nan)}}}, "tx is locked at NaN"),
        ({"locks": {1: {"y": -math.inf}}}, "ty is locked at -inf"),
        ({"brakes": {0: (0.0, math.inf, -0.2)}}, "brakes[0]"),
        # Outside an asymmetric range, just beyond either bound.
        ({"locks": {0: {"x": 0.61}}}, "tx is locked at 0.61, outside its angle_limits [-0.2, 0.6]"),
        ({"locks": {0: {"x": -0.21}}}, "outside its angle_limits [-0.2, 0.6]"),
        ({"locks": {1: {"y": 0.0}}}, "link 2: ty is locked at 0, outside"),
        # A 2-DOF actuator locks its last axis at 0: not in a range that excludes 0.
        ({"two_dof": True}, "tz is locked at 0, outside its angle_limits [-0.5, -0.1]"),
        ({"two_dof": [False, True]}, "link 2: tz is locked at 0"),
        ({"brakes": {1: (0.0, 0.05, -0.3)}}, "link 2: ty is locked at 0.05, outside"),
    ],
)
def test_bad_locks_on_asymmetric_ranges_raise_value_error(
    kwargs: dict[str, Any], message: str
) -> None:
    with pytest.raises(ValueError) as err:
        tk.Robot(lengths=[1.0, 1.0], angle_limits=LIMITS, **kwargs)
    assert message in str(err.value), str(err.value)


def test_locks_at_the_bounds_are_accepted() -> None:
    robot = tk.Robot(
        lengths=[1.0, 1.0],
        angle_limits=LIMITS,
        locks={0: {"x": -0.2, "y": 0.9}},
        brakes={1: (0.6, 0.1, -0.1)},
    )
    assert robot.angle_limits[0].tolist() == [[-0.2, -0.2], [0.9, 0.9], [-0.5, -0.1]]
    assert robot.braked.tolist() == [False, True]


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_bad_solve_input_on_a_locked_robot_raises_value_error(bad: float) -> None:
    robot = tk.Robot(
        lengths=[1.0] * 3, angle_limits=np.tile(LIMITS[:1], (3, 1, 1)), brakes={1: (0, 0.5, -0.3)}
    )
    start = np.clip(np.zeros((3, 3)), robot.angle_limits[..., 0], robot.angle_limits[..., 1])
    goal = robot.end_effector(start)
    with pytest.raises(ValueError):
        robot.solve(goal, np.where(np.eye(3, dtype=bool), bad, start))
    with pytest.raises(ValueError):
        robot.solve([bad, 0.0, 1.0], start)
    with pytest.raises(ValueError):
        robot.solve_trajectory(np.array([goal, [0.0, bad, 1.0]]), start)
    with pytest.raises(ValueError):
        robot.solve(goal, start, obstacles=[[0.0, 0.0, bad, 0.1]])
    with pytest.raises(ValueError):
        robot.solve(goal, start, max_iter=-1)

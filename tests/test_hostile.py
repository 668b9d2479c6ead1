"""Hostile input to every public function: the documented exception or a correct result.

Every call either raises ``ValueError`` (``OSError`` for files; ``TypeError`` only where Python
itself raises it, for a wrong keyword or number of arguments) or returns finite numbers that pass
the call's own postcondition, checked here independently. Which it must be is decided here,
independently of the binding, from the documented rules: a call whose every argument is valid
(numeric arrays of the right shape, finite, within the documented ranges; known names; numbers
and integers in range) must succeed, a call with an argument that breaks a rule must raise
``ValueError``, and only the few cases the rules do not decide here (a robot description's
text, a file's content, a 1-element array where a number is expected) may do either.
``TrunkKinematicsError`` (an internal failure) and any other exception fail the test.
"""

from __future__ import annotations

import importlib.util
import math
import os
import string
import subprocess
import sys
import threading
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from reference import fk as ref_fk

import trunk_kinematics as tk

T = TypeVar("T")

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

DTYPES = [
    np.float16,
    np.float32,
    np.float64,
    np.int8,
    np.int64,
    np.uint8,
    np.uint64,
    np.bool_,
    np.complex128,
]


def any_array() -> st.SearchStrategy[Any]:
    """numpy arrays of 0-4 dimensions of every kind, NaN/inf/huge/subnormal values included."""
    shapes = hnp.array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=4)
    numeric = hnp.arrays(st.sampled_from(DTYPES), shapes)
    objects = hnp.arrays(
        object,
        shapes,
        elements=st.one_of(st.none(), st.floats(), st.text(max_size=3), st.integers()),
    )
    strings = hnp.arrays(hnp.unicode_string_dtypes(max_len=3), shapes)
    return st.one_of(numeric, objects, strings)


def hostile_float() -> st.SearchStrategy[float]:
    special = st.sampled_from(
        [0.0, -0.0, math.nan, math.inf, -math.inf, 1e300, -1e300, 5e-324, 1e-310, 1e155, 1e150]
    )
    return st.one_of(special, st.floats(), st.floats(-10, 10))


def shaped(shape: tuple[int, ...]) -> st.SearchStrategy[Any]:
    """Arrays of the right shape with hostile values (so that value checks are reached)."""
    return hnp.arrays(np.float64, shape, elements=hostile_float())


def good(shape: tuple[int, ...], bound: float = 1e150) -> st.SearchStrategy[Any]:
    """Valid arrays: the right shape, finite values of magnitude at most ``bound`` (subnormal
    and extreme ones included), in any numeric dtype or as nested lists."""
    elements = st.one_of(
        st.floats(-bound, bound, allow_nan=False),
        st.floats(-10, 10),
        st.sampled_from([0.0, -0.0, 5e-324, 1e-310, bound, -bound]),
    )
    arrays = hnp.arrays(np.float64, shape, elements=elements)
    small = hnp.arrays(
        st.sampled_from([np.float32, np.int64, np.uint8]), shape, elements=st.integers(0, 100)
    )
    return st.one_of(arrays, arrays.map(lambda a: a.tolist()), small)


def positive(shape: tuple[int, ...], low: float, high: float) -> st.SearchStrategy[Any]:
    """Valid arrays of values in [low, high], as arrays or nested lists."""
    arrays = hnp.arrays(np.float64, shape, elements=st.floats(low, high))
    return st.one_of(arrays, arrays.map(lambda a: a.tolist()))


class Draws:
    """Arguments of one example: in half the examples only valid ones (so that valid calls,
    which must succeed, are common), in the others hostile ones, valid ones among them."""

    def __init__(self, data: st.DataObject) -> None:
        self.data = data
        self.honest = data.draw(st.booleans(), label="only valid arguments")

    def __call__(self, valid: st.SearchStrategy[Any], hostile: st.SearchStrategy[Any]) -> Any:
        return self.data.draw(valid if self.honest else st.one_of(valid, hostile))


def anything() -> st.SearchStrategy[Any]:
    """Any argument at all: arrays, lists, None, scalars, strings, bytes, objects."""
    return st.one_of(
        any_array(),
        st.none(),
        hostile_float(),
        st.integers(),
        st.booleans(),
        st.text(max_size=5),
        st.binary(max_size=5),
        st.lists(hostile_float(), max_size=4),
        st.lists(st.lists(hostile_float(), max_size=4), max_size=4),
        st.just(object()),
        st.just({"a": 1}),
    )


# --- what a call must do -----------------------------------------------------------------

# True: every argument is valid, the call must succeed; False: an argument breaks a documented
# rule, the call must raise ValueError; None: not decided here, either is fine.
Verdict = bool | None


def outcome(verdict: Verdict, f: Callable[..., T], *args: Any, **kwargs: Any) -> T | None:
    """The result of ``f(...)``, or ``None`` when it raises ``ValueError``; a valid call that
    raises, or an invalid one that returns, fails the test."""
    event(f"{f.__name__}: {'valid' if verdict else 'invalid' if verdict is False else 'either'}")
    try:
        result = f(*args, **kwargs)
    except tk.TrunkKinematicsError as e:  # an internal failure: always a bug
        pytest.fail(f"TrunkKinematicsError from {f.__name__}: {e}")
    except ValueError as e:
        if verdict is True:
            pytest.fail(f"{f.__name__} rejected valid input: {e}\nargs: {args!r} {kwargs!r}")
        return None
    if verdict is False:
        pytest.fail(f"{f.__name__} accepted invalid input\nargs: {args!r} {kwargs!r}")
    return result


def all_of(*verdicts: Verdict) -> Verdict:
    """Valid if every part is, invalid if any part is."""
    if any(v is False for v in verdicts):
        return False
    return True if all(v is True for v in verdicts) else None


def numbers(x: Any) -> np.ndarray | None:
    """``x`` as the binding reads an array argument (``numpy.asarray``, float64), or ``None``
    when it is refused: not an array of integers or floats."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            a = np.asarray(x)
    except Exception:
        return None
    if a.dtype.kind not in "fiu":
        return None
    return a.astype(np.float64)


def array_ok(
    x: Any,
    shape: tuple[int | None, ...],
    bound: float | None = None,
    rows: Callable[[np.ndarray], Verdict] | None = None,
) -> Verdict:
    """A numeric array of ``shape`` (None: any size), finite, at most ``bound`` in magnitude,
    passing ``rows``."""
    a = numbers(x)
    if a is None or a.ndim != len(shape):
        return False
    if any(want is not None and got != want for got, want in zip(a.shape, shape, strict=True)):
        return False
    if not np.isfinite(a).all() or (bound is not None and (np.abs(a) > bound).any()):
        return False
    return True if rows is None else rows(a)


def angles_ok(x: Any, n: int, bound: float | None = None, default: bool = False) -> Verdict:
    """Activation angles of one configuration of ``n`` links: ``(n, 3)`` or flat ``(3n,)``
    (or None, where the argument has a default)."""
    if default and x is None:
        return True
    return array_ok(x, (n, 3), bound) or array_ok(x, (3 * n,), bound)


def real(x: Any) -> float | bool | None:
    """The float of a number argument, ``False`` for what the binding refuses as one, ``None``
    for an array (numpy arrays of one element convert, with a warning)."""
    if isinstance(x, np.ndarray):
        return None
    if isinstance(x, bool | np.bool_) or not isinstance(x, int | float | np.integer | np.floating):
        return False
    try:
        return float(x)
    except OverflowError:
        return False


def number_ok(x: Any, valid: Callable[[float], Verdict]) -> Verdict:
    v = real(x)
    return v if v is None or v is False else valid(v)


def integer_ok(x: Any, low: int, high: int) -> Verdict:
    """An integer argument (``__index__``, not a bool) in ``[low, high]``."""
    if isinstance(x, np.ndarray):
        return None
    if isinstance(x, bool | np.bool_) or not isinstance(x, int | np.integer):
        return False
    return low <= int(x) <= high


def bool_ok(x: Any) -> Verdict:
    """A bool argument (Python or numpy bool), or None for the default."""
    if isinstance(x, np.ndarray):
        return None
    return x is None or isinstance(x, bool | np.bool_)


def name_ok(x: Any, names: Sequence[str]) -> Verdict:
    """One of ``names``, or None for the default."""
    return x is None or (isinstance(x, str) and x in names)


MAX = 1e150  # the largest length or coordinate accepted
MIN_LENGTH = 1e-150
U64 = 2**64 - 1


def robust_norm(rows: np.ndarray) -> np.ndarray:
    m = np.abs(rows).max(axis=-1, keepdims=True)
    with np.errstate(all="ignore"):
        return np.where(m[..., 0] > 0, m[..., 0] * np.linalg.norm(rows / m, axis=-1), 0.0)


MAX_REACH = 1e153  # the largest sum of link lengths accepted


MIN_RELATIVE = 1e-9  # the shortest link accepted, as a fraction of the reach


def lengths_ok(lengths: np.ndarray) -> Verdict:
    """Link lengths in [1e-150, 1e150], each at least 1e-9 of their sum, the sum at most 1e153
    (None within rounding of a bound)."""
    near = np.isclose(lengths, MIN_LENGTH, rtol=1e-12, atol=0) | np.isclose(
        lengths, MAX, rtol=1e-12, atol=0
    )
    total = math.fsum(lengths)
    if near.any() or math.isclose(total, MAX_REACH, rel_tol=1e-12):
        return None
    each = bool(((lengths >= MIN_LENGTH) & (lengths <= MAX)).all())
    if not (each and total <= MAX_REACH):
        return False
    relative = lengths / total
    if np.isclose(relative, MIN_RELATIVE, rtol=1e-9, atol=0).any():
        return None
    return bool((relative >= MIN_RELATIVE).all())


def finite(a: Any) -> bool:
    return bool(np.all(np.isfinite(np.asarray(a, dtype=np.float64))))


def robots() -> st.SearchStrategy[tk.Robot]:
    """Valid robots: 1-5 links, straight or curved, any action and order, some limits."""

    @st.composite
    def build(draw: st.DrawFn) -> tk.Robot:
        n = draw(st.integers(1, 5))
        scale = 10.0 ** draw(st.integers(-3, 3))
        lengths = np.array(draw(st.lists(st.floats(0.1, 10), min_size=n, max_size=n))) * scale
        actions = draw(st.lists(st.sampled_from(["direct", "inverse"]), min_size=n, max_size=n))
        order = draw(st.sampled_from(["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"]))
        kwargs: dict[str, Any] = {}
        if draw(st.booleans()):
            dirs = np.array(
                draw(st.lists(st.tuples(*[st.floats(-1, 1)] * 3), min_size=n, max_size=n))
            )
            dirs[np.linalg.norm(dirs, axis=1) < 1e-3] = [0, 0, 1]
            kwargs["lines"] = dirs / np.linalg.norm(dirs, axis=1, keepdims=True) * lengths[:, None]
        else:
            kwargs["lengths"] = lengths
        if draw(st.booleans()):
            kwargs["bend_limits"] = np.full(n, draw(st.floats(0.3, math.pi)))
        if draw(st.booleans()):
            lo = draw(st.floats(-4, 0))
            kwargs["angle_limits"] = np.tile([[lo, lo + 4.0]], (n, 3, 1))
        return tk.Robot(actions=actions, order=order, **kwargs)

    return build()


def reference_ends(robot: tk.Robot, angles: np.ndarray) -> np.ndarray:
    return ref_fk(robot.lines, robot.actions, robot.order, angles)[0]


# --- constructor -------------------------------------------------------------------------

ACTIONS = ("direct", "inverse")


def actions_ok(actions: Any, n: int) -> Verdict:
    if actions is None or isinstance(actions, str):
        return name_ok(actions, ACTIONS)
    if isinstance(actions, list):
        return len(actions) == n and all(name_ok(a, ACTIONS) is True for a in actions)
    return None if isinstance(actions, np.ndarray | tuple) else False


def order_ok(order: Any) -> Verdict:
    """None, or a permutation of "xyz" in either case (ASCII)."""
    if order is None:
        return True
    if not isinstance(order, str):
        return False
    lower = order.translate(str.maketrans(string.ascii_uppercase, string.ascii_lowercase))
    return sorted(lower) == ["x", "y", "z"]


def limits_ok(bend_limits: Any, angle_limits: Any, n: int) -> Verdict:
    bends = bend_limits is None or array_ok(
        bend_limits, (n,), rows=lambda b: bool(((b >= 0) & (b <= math.pi)).all())
    )
    angles = angle_limits is None or array_ok(
        angle_limits, (n, 3, 2), rows=lambda a: bool((a[..., 0] <= a[..., 1]).all())
    )
    return all_of(bends, angles)


def valid_orders() -> st.SearchStrategy[str | None]:
    orders = st.permutations("xyz").map("".join)
    return st.one_of(st.none(), orders, orders.map(str.upper))


@SETTINGS
@given(data=st.data())
def test_constructor(data: st.DataObject) -> None:
    draw = Draws(data)
    k = data.draw(st.integers(1, 4))
    lengths = draw(positive((k,), 1e-3, 1e3), st.one_of(anything(), shaped((3,)), good((3,), 1e4)))
    actions = draw(
        st.one_of(
            st.none(),
            st.sampled_from(ACTIONS),
            st.lists(st.sampled_from(ACTIONS), min_size=k, max_size=k),
        ),
        st.one_of(anything(), st.sampled_from(["direct", "inverse", ["direct"] * 3, "up"])),
    )
    order = draw(valid_orders(), st.one_of(anything(), st.sampled_from(["xxy", "xy", "xyzz", ""])))
    bend_limits = draw(
        st.one_of(st.none(), positive((k,), 0, math.pi)),
        st.one_of(anything(), shaped((3,)), good((3,), 3.2)),
    )
    angle_limits = draw(
        st.one_of(st.none(), good((k, 3, 2), 1e3).map(lambda a: np.sort(np.asarray(a), axis=-1))),
        st.one_of(anything(), shaped((3, 3, 2)), good((3, 3, 2))),
    )
    name = draw(st.one_of(st.none(), st.text(max_size=8)), st.integers())
    a = numbers(lengths)
    n = a.shape[0] if a is not None and a.ndim == 1 else -1
    valid = all_of(
        array_ok(lengths, (None,), rows=lambda v: len(v) > 0 and lengths_ok(v)),
        n > 0 and actions_ok(actions, n),
        order_ok(order),
        n > 0 and limits_ok(bend_limits, angle_limits, n),
        name is None or isinstance(name, str),
    )
    robot = outcome(
        valid,
        tk.Robot,
        lengths,
        actions,
        order,
        bend_limits=bend_limits,
        angle_limits=angle_limits,
        name=name,
    )
    if robot is not None:
        assert finite(robot.lengths) and (robot.lengths > 0).all()
        np.testing.assert_array_equal(robot.lengths, numbers(lengths))
        assert np.isfinite(robot.total_length)
        assert finite(robot.fk(np.zeros((robot.n, 3))).positions)


def lines_ok(lines: Any) -> Verdict:
    def rows(v: np.ndarray) -> Verdict:
        return len(v) > 0 and lengths_ok(robust_norm(v))

    return array_ok(lines, (None, 3), rows=rows)


@SETTINGS
@given(data=st.data())
def test_constructor_lines_and_paper_robot(data: st.DataObject) -> None:
    draw = Draws(data)
    lines = draw(
        positive((data.draw(st.integers(1, 4)), 3), 0.1, 1e3),
        st.one_of(anything(), shaped((2, 3)), good((2, 3), 1e4)),
    )
    length = draw(
        st.one_of(st.none(), st.floats(1e-150, 1e150), st.integers(1, 10**6)),
        st.one_of(anything(), hostile_float()),
    )
    robot = outcome(lines_ok(lines), tk.Robot, lines=lines)
    if robot is not None:
        assert finite(robot.fk(np.zeros((robot.n, 3))).positions)
        np.testing.assert_array_equal(robot.lines, numbers(lines))
    valid = length is None or number_ok(length, lambda v: v == v and lengths_ok(np.array([v])))
    six = outcome(valid, tk.Robot.paper_six_link, length)
    if six is not None:
        assert finite(six.fk(tk.Robot.table1_angles()).positions)


# --- forward kinematics ------------------------------------------------------------------


@SETTINGS
@given(robot=robots(), data=st.data())
def test_fk_and_fk_batch(robot: tk.Robot, data: st.DataObject) -> None:
    n = robot.n
    draw = Draws(data)
    angles = draw(good((n, 3), 1e300), st.one_of(anything(), shaped((n, 3))))
    valid = angles_ok(angles, n)
    pose = outcome(valid, robot.fk, angles)
    if pose is not None:
        assert finite(pose.positions) and finite(pose.rotations)
        np.testing.assert_array_equal(pose.end, pose.positions[-1])
        a = np.asarray(angles, dtype=np.float64).reshape(n, 3)  # flat (3n,) too
        scale = robot.total_length
        np.testing.assert_allclose(pose.positions, reference_ends(robot, a), atol=1e-9 * scale)
    end = outcome(valid, robot.end_effector, angles)
    if end is not None:
        assert pose is not None and end.shape == (3,)
        np.testing.assert_allclose(end, pose.end, rtol=0, atol=1e-12 * robot.total_length)
    jac = outcome(valid, robot.jacobian, angles)
    if jac is not None:
        assert jac.shape == (3, 3 * n) and finite(jac)
        # Column j is w x (p_n - p_i) for a unit axis w: at most the reach in length.
        assert (np.linalg.norm(jac, axis=0) <= robot.total_length * (1 + 1e-9)).all()
    b = data.draw(st.integers(0, 3))
    batch = draw(good((b, n, 3), 1e300), st.one_of(anything(), shaped((b, n, 3))))
    valid = array_ok(batch, (None, n, 3))
    out = outcome(valid, robot.fk_batch, batch)
    if out is not None:
        b = np.asarray(batch, dtype=np.float64)
        assert out.shape == (b.shape[0], n + 1, 3)
        assert finite(out)
        for k in range(b.shape[0]):
            np.testing.assert_array_equal(out[k], robot.fk(b[k]).positions)
    ends = outcome(valid, robot.end_effector_batch, batch)
    if ends is not None:
        assert out is not None
        np.testing.assert_array_equal(ends, out[:, -1])


# --- the geometric step ------------------------------------------------------------------


def check_step(robot: tk.Robot, projections: Any, step: tk.Step) -> None:
    assert finite(step.angles) and finite(step.corrections)
    assert set(np.unique(step.sequences)) <= {1, 2}
    got = robot.fk(step.angles).projections
    want = np.asarray(projections, dtype=np.float64)
    err = np.linalg.norm(got - want, axis=1)
    assert (err <= 1e-9 * robot.lengths).all(), (err, robot.lengths)


def projections_for(robot: tk.Robot, directions: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        norms = np.linalg.norm(directions, axis=1, keepdims=True)
        out = directions / norms * robot.lengths[:, None]
    return np.where(np.isfinite(out), out, directions)


def projections_ok(robot: tk.Robot, projections: Any) -> Verdict:
    """Finite rows of the links' lengths (relative tolerance 1e-9; None near it)."""

    def rows(p: np.ndarray) -> Verdict:
        off = np.abs(robust_norm(p) - robot.lengths) / robot.lengths
        if (off > 1e-8).any():
            return False
        return True if (off <= 1e-11).all() else None

    return array_ok(projections, (robot.n, 3), rows=rows)


POLICIES = ("smallest", "nearest", "limits")


@SETTINGS
@given(robot=robots(), data=st.data())
def test_correct_and_correct_all(robot: tk.Robot, data: st.DataObject) -> None:
    n = robot.n
    draw = Draws(data)
    angles = draw(good((n, 3), 1e3), st.one_of(anything(), shaped((n, 3))))
    directions = draw(
        positive((n, 3), -10, 10).filter(lambda d: (np.abs(d).max(axis=1) > 1e-3).all()),
        st.one_of(shaped((n, 3)), good((n, 3))),
    )
    projections = draw(st.just(projections_for(robot, np.asarray(directions))), anything())
    policy = draw(st.one_of(st.none(), st.sampled_from(POLICIES)), anything())
    arrays = all_of(angles_ok(angles, n), projections_ok(robot, projections))
    step = outcome(
        all_of(arrays, name_ok(policy, POLICIES)), robot.correct, angles, projections, policy
    )
    if step is not None:
        check_step(robot, projections, step)
    bound = draw(
        st.one_of(st.integers(0, 64), st.just(4**n)), st.sampled_from([-1, 2**70, 1.5, "4", None])
    )
    if bound is None:
        return
    # Valid arguments may still ask for fewer branches than there are: then a ValueError, and
    # the unbounded enumeration must show that there are more.
    valid = all_of(arrays, integer_ok(bound, 0, U64))
    steps = outcome(None if valid else valid, robot.correct_all, angles, projections, bound)
    if steps is not None:
        assert len(steps) <= bound
        for s in steps:
            check_step(robot, projections, s)
    elif valid:
        assert len(robot.correct_all(angles, projections, 4**n)) > bound


# --- solvers -----------------------------------------------------------------------------


def check_solution(
    robot: tk.Robot,
    goal: np.ndarray,
    angles: np.ndarray,
    error: float,
    status: tk.Status,
    tol: Any,
) -> None:
    assert isinstance(status, tk.Status)
    assert finite(angles), angles
    assert np.isfinite(error) and error >= 0
    end = reference_ends(robot, angles)[-1]
    slack = 1e-9 * (robot.total_length + np.linalg.norm(goal))
    assert np.linalg.norm(end - goal) <= error + slack
    if status is tk.Status.CONVERGED:
        assert error <= (1e-9 * robot.total_length if tol is None else tol)


METHODS = ("geometric", "paper", "rm", "dls")


def options(draw: Draws) -> dict[str, Any]:
    valid = st.fixed_dictionaries(
        {},
        optional={
            "method": st.one_of(st.none(), st.sampled_from(METHODS)),
            "tol": st.one_of(st.none(), st.floats(1e-12, 1e3), st.sampled_from([1, 1e300])),
            "max_iter": st.one_of(st.none(), st.integers(0, 300)),
            "obstacles": st.one_of(
                st.none(),
                hnp.arrays(np.float64, (2, 4), elements=st.floats(-10, 10)).map(np.abs),
            ),
        },
    )
    hostile = st.fixed_dictionaries(
        {},
        optional={
            "method": st.one_of(st.sampled_from(METHODS), anything()),
            "tol": st.one_of(st.none(), hostile_float(), anything()),
            "max_iter": st.one_of(st.none(), st.integers(-1, 300), st.just(2**70), anything()),
            "obstacles": st.one_of(st.none(), shaped((1, 4)), good((1, 4), 1e3), anything()),
        },
    )
    result: dict[str, Any] = draw(valid, hostile)
    return result


def options_ok(kwargs: dict[str, Any], goals: bool = True) -> Verdict:
    """The solve options: their types always, their values only where there are goals (the
    core checks the values of a trajectory's options only when it has steps to solve)."""
    tol = kwargs.get("tol")
    obstacles = kwargs.get("obstacles")
    typed = all_of(
        name_ok(kwargs.get("method"), METHODS),
        tol is None or number_ok(tol, lambda v: True),
        kwargs.get("max_iter") is None or integer_ok(kwargs.get("max_iter"), 0, U64),
        obstacles is None or array_ok(obstacles, (None, 4)),
    )
    if not goals or typed is False:
        return typed

    def spheres(o: np.ndarray) -> bool:
        return bool(((np.abs(o[:, :3]) <= MAX).all() and (o[:, 3] >= 0) & (o[:, 3] <= MAX)).all())

    return all_of(
        typed,
        tol is None or number_ok(tol, lambda v: 0 < v < math.inf),
        obstacles is None or array_ok(obstacles, (None, 4), rows=spheres),
    )


@SETTINGS
@given(robot=robots(), data=st.data())
def test_solve(robot: tk.Robot, data: st.DataObject) -> None:
    n = robot.n
    draw = Draws(data)
    goal = draw(good((3,)), st.one_of(shaped((3,)), anything()))
    angles0 = draw(
        st.one_of(good((n, 3), 1e3), st.just(np.zeros((n, 3)))),
        st.one_of(shaped((n, 3)), anything()),
    )
    kwargs = options(draw)
    valid = all_of(
        array_ok(goal, (3,), MAX), angles_ok(angles0, n, default=True), options_ok(kwargs)
    )
    if data.draw(st.booleans()):
        kwargs["direction"] = direction = draw(
            positive((3,), 0.01, 10), st.one_of(shaped((3,)), good((3,)), anything())
        )
        direction_ok = array_ok(direction, (3,), rows=lambda d: bool(d.any()))
        valid = all_of(valid, direction is None or direction_ok)
    sol = outcome(valid, robot.solve, goal, angles0, **kwargs)
    if sol is not None:
        assert sol.status in tk.STATUS_NAMES
        g = np.asarray(goal, dtype=np.float64)
        check_solution(robot, g, sol.angles, sol.error, sol.status, kwargs.get("tol"))


@SETTINGS
@given(robot=robots(), data=st.data())
def test_solve_trajectory_and_batch(robot: tk.Robot, data: st.DataObject) -> None:
    n = robot.n
    steps = data.draw(st.integers(0, 3))
    lead = data.draw(st.sampled_from([(steps,), (2, steps)]))
    draw = Draws(data)
    goals = draw(good((*lead, 3)), st.one_of(shaped((*lead, 3)), anything()))
    angles0 = draw(
        st.one_of(st.just(np.zeros((n, 3))), good((n, 3), 1e3)),
        st.one_of(shaped((n, 3)), anything()),
    )
    kwargs = options(draw)
    kwargs.pop("obstacles", None)
    if data.draw(st.booleans()):
        kwargs["progress"] = draw(st.sampled_from([None, False, np.False_]), anything())
        if kwargs["progress"] is True:
            kwargs["progress"] = False  # no bars in the test output
    g = numbers(goals)
    some = g is not None and g.size > 0
    common = all_of(
        angles_ok(angles0, n, default=True),
        options_ok(kwargs, some),
        bool_ok(kwargs.get("progress")),
    )
    for call, shapes in (
        (robot.solve_trajectory, [(None, 3)]),
        (robot.solve_batch, [(None, 3), (None, None, 3)]),
    ):
        shaped_ok = max(
            (array_ok(goals, s, MAX) for s in shapes), key=lambda v: {False: 0, None: 1, True: 2}[v]
        )
        out = outcome(all_of(shaped_ok, common), call, goals, angles0, **kwargs)
        if out is None:
            continue
        flat = np.asarray(goals, dtype=np.float64).reshape(-1, 3)
        angles = out.angles.reshape(-1, n, 3)
        names = out.status_names
        for k in range(len(flat)):
            code = int(out.status.reshape(-1)[k])
            assert names[code] == str(tk.Status(code))
            error = float(out.error.reshape(-1)[k])
            check_solution(robot, flat[k], angles[k], error, tk.Status(code), kwargs.get("tol"))


@SETTINGS
@given(robot=robots(), data=st.data())
def test_workspace_and_reachable(robot: tk.Robot, data: st.DataObject) -> None:
    draw = Draws(data)
    samples = draw(
        st.integers(1, 50).map(lambda k: data.draw(st.sampled_from([k, np.int64(k)]))),
        st.one_of(st.integers(-2, 50), st.sampled_from([2**70, 2.0, "3"])),
    )
    seed = draw(
        st.one_of(st.none(), st.integers(0, 2**64 - 1)),
        st.one_of(st.integers(-1, 2**64), anything()),
    )
    links = draw(st.one_of(st.none(), st.booleans()), anything())
    valid = all_of(
        integer_ok(samples, 1, 10**8),
        seed is None or integer_ok(seed, 0, U64),
        bool_ok(links),
    )
    # A bend limit the sampler cannot meet by rejection (a curved link's, say) is the one
    # documented ValueError of valid arguments.
    cones = "bend_limit" in robot.to_toml()
    ws = outcome(None if cones and valid else valid, robot.workspace, samples, seed, links)
    if ws is None and valid and cones:
        with pytest.raises(ValueError, match="too tight to sample"):
            robot.workspace(samples, seed, links)
    if ws is not None:
        assert finite(ws) and len(ws) == samples
        reach = np.linalg.norm(ws.reshape(-1, 3), axis=1)
        assert (reach <= robot.total_length * (1 + 1e-12)).all()
    k = data.draw(st.integers(0, 3))
    goals = draw(good((k, 3)), st.one_of(shaped((k, 3)), anything()))
    kwargs = options(draw)
    kwargs.pop("method", None)
    g = numbers(goals)
    valid = all_of(
        array_ok(goals, (None, 3), MAX), options_ok(kwargs, g is not None and g.size > 0)
    )
    ok = outcome(valid, robot.reachable, goals, **kwargs)
    if ok is not None:
        assert ok.dtype == np.bool_ and ok.shape == (len(np.asarray(goals)),)


@SETTINGS
@given(data=st.data())
def test_helix(data: st.DataObject) -> None:
    draw = Draws(data)
    reach = draw(
        st.one_of(st.floats(1e-150, 1e150), st.integers(1, 10**6), st.just(np.float32(6.0))),
        st.one_of(hostile_float(), anything()),
    )
    steps = draw(
        st.one_of(st.integers(0, 50), st.just(np.int64(3))),
        st.one_of(st.integers(-2, 50), st.sampled_from([10**8 + 1, 2**70, 2.0, "3"]), anything()),
    )
    valid = all_of(
        number_ok(reach, lambda v: MIN_LENGTH <= v <= MAX),
        integer_ok(steps, 0, 10**8),
    )
    path = outcome(valid, tk.helix, reach, steps)
    if path is not None:
        assert path.shape == (steps, 3) and path.dtype == np.float64 and finite(path)
        d = np.linalg.norm(path, axis=1) / float(reach)
        assert ((d > 0.569) & (d < 0.739)).all(), d


def test_wrong_keywords_and_arity_raise_type_error() -> None:
    robot = tk.Robot.paper_six_link()
    with pytest.raises(TypeError):
        robot.solve(np.zeros(3), np.zeros((6, 3)), colour="red")  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        robot.fk()  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        tk.Robot([1.0], "direct", "xyz", None)  # type: ignore[misc]
    with pytest.raises(TypeError):
        tk.helix(6.0)  # type: ignore[call-arg]


@pytest.mark.parametrize(
    ("call", "arg"),
    [
        ("tol", "1e-3"),
        ("tol", [1.0]),
        ("tol", True),
        ("max_iter", -1),
        ("max_iter", 2**70),
        ("max_iter", 2.5),
        ("method", 3),
        ("progress", "yes"),
    ],
)
def test_argument_types_raise_value_error(call: str, arg: Any) -> None:
    robot = tk.Robot.paper_six_link()
    kwargs = {call: arg}
    with pytest.raises(ValueError, match=call):
        if call == "progress":
            robot.solve_batch(np.ones((2, 3)), np.zeros((6, 3)), **kwargs)
        else:
            robot.solve(np.ones(3), np.zeros((6, 3)), **kwargs)
    for bad in (3, None, b"xyz"):
        if bad is not None:
            with pytest.raises(ValueError, match="order"):
                tk.Robot([1.0], order=bad)
        with pytest.raises(ValueError, match="policy"):
            robot.correct(np.zeros((6, 3)), np.tile([0, 0, 1.0], (6, 1)), bad or 1.5)
    with pytest.raises(ValueError, match="max_branches"):
        robot.correct_all(np.zeros((6, 3)), np.tile([0, 0, 1.0], (6, 1)), -1)
    with pytest.raises(ValueError, match="length"):
        tk.Robot.paper_six_link("1")  # type: ignore[arg-type]


# --- files and URDF ----------------------------------------------------------------------


@SETTINGS
@given(text=st.one_of(st.text(max_size=200), anything()), data=st.data())
def test_from_toml_and_json(text: Any, data: st.DataObject) -> None:
    # A str's content is the parser's to judge; anything else is refused.
    valid = None if isinstance(text, str) else False
    for parse, write in ((tk.Robot.from_toml, "to_toml"), (tk.Robot.from_json, "to_json")):
        robot = outcome(valid, parse, text)
        if robot is not None:
            again = outcome(None, getattr(robot, write))  # JSON cannot hold infinite limits
            if again is not None:
                assert parse(again) == robot
            assert finite(robot.fk(np.zeros((robot.n, 3))).positions)
    # Descriptions of valid robots (finite limits) are written and read back in both formats.
    robot = data.draw(robots())
    for parse, write in ((tk.Robot.from_toml, "to_toml"), (tk.Robot.from_json, "to_json")):
        text = outcome(True, getattr(robot, write))
        assert outcome(True, parse, text) == robot


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("hostile")


@SETTINGS
@given(content=st.one_of(st.binary(max_size=100), st.text(max_size=100)), data=st.data())
def test_load(files: Path, content: bytes | str, data: st.DataObject) -> None:
    suffix = data.draw(st.sampled_from([".toml", ".json", ".TOML", ".txt", ""]))
    path = files / f"robot{suffix}"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    arg = data.draw(
        st.sampled_from(
            [path, str(path), files, files / "missing.toml", "", None, 3, b"robot.toml"]
        )
    )
    # A path's file is the loader's to judge; an empty path or a non-path is refused.
    valid = None if isinstance(arg, Path | bytes) or (isinstance(arg, str) and arg) else False
    try:
        robot = outcome(valid, tk.Robot.load, arg)
    except OSError:
        assert valid is None
        return
    if robot is not None:
        assert finite(robot.fk(np.zeros((robot.n, 3))).positions)


@SETTINGS
@given(robot=robots(), data=st.data())
def test_to_urdf(robot: tk.Robot, data: st.DataObject) -> None:
    name = Draws(data)(
        st.one_of(st.none(), st.text(st.characters(exclude_categories=["Z", "Cc"]), min_size=1)),
        st.one_of(st.text(max_size=10), anything()),
    )
    # None is the default name; a name of only white space is refused (as white space is
    # defined in Rust, which Python's str.strip covers but does not equal).
    if name is None:
        valid: Verdict = True
    elif isinstance(name, str):
        # A lone surrogate is no Unicode text: a ValueError naming `name`.
        if any("\ud800" <= c <= "\udfff" for c in name):
            valid = False
        else:
            valid = True if name.strip() else None
    else:
        valid = False
    urdf = outcome(valid, robot.to_urdf, name)
    if urdf is not None:
        root = ET.fromstring(urdf)  # always well-formed XML
        assert root.tag == "robot"
        if isinstance(name, str) and all(c >= " " or c in "\t\n\r" for c in name):
            assert root.get("name") == name


# --- singularities -----------------------------------------------------------------------


def chain(n: int) -> tk.Robot:
    return tk.Robot(lengths=np.ones(n), actions=["inverse"] + ["direct"] * (n - 1))


@pytest.mark.parametrize("method", ["geometric", "rm", "dls"])
@pytest.mark.parametrize(
    "case", ["straight start", "folded start", "goal at base", "full reach", "beyond reach"]
)
def test_singular_configurations(method: str, case: str) -> None:
    n = 4
    robot = chain(n)
    start = np.zeros((n, 3))
    goal = np.array([1.0, 0.5, 2.0])
    if case == "folded start":
        start[1:, 0] = [math.pi, math.pi, math.pi]  # links fold back onto each other
    elif case == "goal at base":
        goal = np.zeros(3)
    elif case == "full reach":
        goal = np.array([0.0, 0.6, 0.8]) * n
    elif case == "beyond reach":
        goal = np.array([0.0, 0.0, n + 1.0])
    sol = robot.solve(goal, start, method=method)
    check_solution(robot, goal, sol.angles, sol.error, sol.status, None)
    if method == "geometric":
        assert sol.status == ("unreachable" if case == "beyond reach" else "converged"), sol
    if case == "beyond reach":
        assert sol.status == "unreachable"
        assert sol.error == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("order", ["xyz", "zyx", "yzx"])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_gimbal_lock_in_the_decomposition(order: str, sign: float) -> None:
    # The middle angle of the order at +-pi/2: the first and last angles are not unique, the
    # decomposition must still give angles whose FK reproduces the projections.
    robot = tk.Robot(lengths=[1.0, 2.0, 1.5], actions=["direct", "inverse", "direct"], order=order)
    middle = {"x": 0, "y": 1, "z": 2}[order[1]]
    angles = np.array([[0.3, -0.2, 0.4]] * 3)
    angles[:, middle] = sign * math.pi / 2
    pose = robot.fk(angles)
    for start in (np.zeros((3, 3)), angles + 0.1, angles):
        for policy in ("smallest", "nearest", "limits"):
            step = robot.correct(start, pose.projections, policy)
            check_step(robot, pose.projections, step)
        for s in robot.correct_all(start, pose.projections):
            check_step(robot, pose.projections, s)
    # Straight through the lock: a trajectory whose goals pass the singular pose.
    goals = np.array([robot.fk(angles * f).end for f in np.linspace(0.9, 1.1, 9)])
    traj = robot.solve_trajectory(goals, angles * 0.9)
    assert finite(traj.angles)
    for k in range(len(goals)):
        status = tk.Status(traj.status[k])
        check_solution(robot, goals[k], traj.angles[k], traj.error[k], status, None)
    assert (traj.status == 0).all()


# --- crashes, hangs and huge messages ----------------------------------------------------


def run_python(code: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """``code`` in a fresh interpreter (so that an abort or a hang fails the test, not the run)."""
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout
    )


# Each result needs more memory than the address space left to the child: numpy cannot
# allocate it. (The inputs are allocated, and the thread pool started, before the limit.)
RESULTS = {
    "fk_batch": (
        "r1 = tk.Robot(lengths=[1.0]); a = np.zeros((20_000_000, 1, 3))",
        "r1.fk_batch(a)",
    ),
    "solve_batch": (
        "g = np.ones((1_000_000, 3)); a0 = np.zeros((24, 3))",
        "r24.solve_batch(g, a0)",
    ),
    "solve_trajectory": (
        "g = np.ones((1_000_000, 3)); a0 = np.zeros((24, 3))",
        "r24.solve_trajectory(g, a0)",
    ),
    "workspace": ("", "r.workspace(14_000_000, links=True)"),
    "helix": ("", "tk.helix(6.0, 100_000_000)"),
}


@pytest.mark.parametrize("name", sorted(RESULTS))
def test_a_result_numpy_cannot_allocate_is_a_memory_error(name: str) -> None:
    prepare, call = RESULTS[name]
    code = f"""
import resource, numpy as np, trunk_kinematics as tk
r = tk.Robot(lengths=[1.0] * 6, actions="direct")
r24 = tk.Robot(lengths=[1.0] * 24, actions="direct")
r.fk_batch(np.zeros((5000, 6, 3))); r.workspace(5000)  # the thread pool started
{prepare}
with open("/proc/self/status") as f:
    size = next(int(x.split()[1]) * 1024 for x in f if x.startswith("VmSize:"))
resource.setrlimit(resource.RLIMIT_AS, (size + 300 * 2**20, resource.RLIM_INFINITY))
try:
    {call}
    print("no error")
except MemoryError as e:
    print("MemoryError:", e)
"""
    if not sys.platform.startswith("linux"):
        pytest.skip("reads /proc/self/status")
    run = run_python(code)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith(f"MemoryError: {name}: cannot allocate"), run.stdout


def test_an_input_another_call_is_writing_is_a_value_error() -> None:
    # One thread writes into `out` with the GIL released; meanwhile every call given `out` as
    # an input raises ValueError naming its argument (never numpy's borrow panic).
    r = tk.Robot(lengths=[1.0] * 6, actions="direct")
    angles = np.zeros((200_000, 6, 3))
    out = np.zeros((200_000, 7, 3))
    seen: list[str] = []
    panics: list[BaseException] = []
    done = threading.Event()

    def writer() -> None:
        for _ in range(200):
            r.fk_batch(angles, out=out)
            if len(seen) > 20:
                break
        done.set()

    thread = threading.Thread(target=writer)
    thread.start()
    calls: list[tuple[str, Callable[[], Any]]] = [
        ("angles", lambda: r.fk(out)),
        ("angles", lambda: r.fk_batch(out)),
        ("angles", lambda: r.end_effector_batch(out)),
        ("goals", lambda: r.reachable(out)),
        ("goals", lambda: r.solve_batch(out, np.zeros((6, 3)))),
    ]
    try:
        while not done.is_set():
            for name, call in calls:
                try:
                    call()
                except ValueError as e:
                    if "being written" in str(e):
                        assert str(e).startswith(f"{name}: "), e
                        seen.append(str(e))
                except BaseException as e:  # numpy's panic is a BaseException
                    panics.append(e)
                    done.set()
    finally:
        thread.join()
    assert not panics, panics[0]
    assert seen, "no call overlapped the writer"


def test_an_input_written_by_the_call_in_progress_is_a_value_error() -> None:
    # Deterministic: a signal handler runs between two pieces of fk_batch (while it writes
    # `out`) and passes `out` to other calls.
    code = """
import signal, numpy as np, trunk_kinematics as tk
r = tk.Robot(lengths=[1.0] * 6, actions="direct")
angles = np.zeros((2_000_000, 6, 3))
out = np.zeros((2_000_000, 7, 3))
inside, seen = [False], []
def handler(signum, frame):
    if not inside[0]:
        return
    for call in (lambda: r.fk(out), lambda: r.end_effector_batch(out), lambda: r.fk_batch(out)):
        try:
            call()
        except ValueError as e:
            seen.append(str(e))
signal.signal(signal.SIGALRM, handler)
for _ in range(20):
    signal.setitimer(signal.ITIMER_REAL, 0.001)
    inside[0] = True
    r.fk_batch(angles, out=out)
    inside[0] = False
    if seen:
        break
print(seen[0] if seen else "no overlap")
"""
    run = run_python(code)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith("angles: the array is being written"), run.stdout


def test_loading_a_fifo_is_a_value_error_at_once(tmp_path: Path) -> None:
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs here")
    fifo = tmp_path / "robot.toml"
    os.mkfifo(fifo)
    code = f"""
import trunk_kinematics as tk
try:
    tk.Robot.load({str(fifo)!r})
except ValueError as e:
    print("ValueError:", e)
"""
    try:
        run = run_python(code, timeout=30)
    except subprocess.TimeoutExpired:
        pytest.fail("Robot.load blocked on a FIFO")
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith(f"ValueError: {fifo}: a FIFO"), run.stdout
    assert "not a regular file" in run.stdout


def test_a_robot_file_that_is_not_utf8_is_a_value_error_at_its_byte(tmp_path: Path) -> None:
    for name, content, where in (
        ("robot.toml", b'[[links]]\nlength = 1.0\nname = "r\xffb"\n', "line 3, column 10"),
        ("robot.json", b'{"links": [{"length": 1.0}],\n "name": "\xc3"}', "line 2, column 11"),
    ):
        path = tmp_path / name
        path.write_bytes(content)
        with pytest.raises(ValueError) as info:
            tk.Robot.load(path)
        message = str(info.value)
        assert message.startswith(f"{path}: "), message
        assert where in message and "not UTF-8" in message, message


LONG = 600_000


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("nested.toml", "a = " + "[" * LONG),
        ("nested.json", "[" * LONG),
        ("key.toml", "[[links]]\nlength = 1.0\n" + "k" * LONG + " = 1\n"),
        ("key.json", '{"links": [{"length": 1.0, "' + "k" * LONG + '": 1}]}'),
        ("order.toml", 'order = "' + "x" * LONG + '"\n[[links]]\nlength = 1.0\n'),
        ("value.toml", "[[links]]\nlength = 1.0 " + "9" * LONG + "\n"),
        ("tail.toml", "[[links]]\nlength = 1.0\nx = 1 " + "# " * LONG + "\n"),
    ],
)
def test_robot_file_errors_quote_a_short_excerpt(tmp_path: Path, name: str, text: str) -> None:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    parse = tk.Robot.from_toml if name.endswith(".toml") else tk.Robot.from_json
    for call, arg in ((tk.Robot.load, path), (parse, text)):
        with pytest.raises(ValueError) as info:
            call(arg)
        message = str(info.value)
        assert len(message) < 600, f"{len(message)} characters: {message[:300]}..."
        assert "line " in message or "link" in message, message


def test_a_link_too_short_for_the_reach_is_an_error_naming_it() -> None:
    # Below the rounding of its parent's end a link has no direction: the geometric method
    # returned NaN angles for this robot (found by fuzzing `solve`).
    with pytest.raises(ValueError, match=r"^link 2: length 7\.3e-38 is below 1e-9 of the reach"):
        tk.Robot(lengths=[3.513671875, 7.3e-38], actions=["direct", "inverse"])
    text = "[[links]]\nlength = 3.5\nbend_limit = 0.104\n\n[[links]]\nlength = 7.3e-38\n"
    with pytest.raises(ValueError, match=r"^<string>: link 2: length 7\.3e-38 is below"):
        tk.Robot.from_toml(text)
    # At a billionth of the reach and above, links are accepted and solved finitely.
    robot = tk.Robot(lengths=[1.0, 2e-9], actions=["direct", "inverse"])
    sol = robot.solve(np.zeros(3), np.zeros((2, 3)))
    assert np.isfinite(np.asarray(sol.angles)).all() and np.isfinite(sol.error)


def test_a_reach_too_large_to_square_is_an_error_about_the_link_lengths() -> None:
    # Each length within the limit, their sum (1.35e154) above it: squared distances across
    # the robot would overflow.
    for kwargs in ({"lengths": [1e150] * 13_500}, {"lines": [[0.0, 0.0, 1e150]] * 13_500}):
        with pytest.raises(ValueError, match="^link lengths: .*reach") as info:
            tk.Robot(**kwargs)
        assert "projections" not in str(info.value)
    text = "[[links]]\nlength = 1e150\n" * 13_500
    with pytest.raises(ValueError, match=r"^<string>: link lengths: .* is 1\.350e154, above"):
        tk.Robot.from_toml(text)
    assert tk.Robot(lengths=[1e150] * 6).total_length == 6e150


# --- branch enumeration: memory and Ctrl-C ----------------------------------------------------

# A chain of many links whose every link has several candidates: more branches than any
# bound, each of about 130 bytes a link.
BRANCHY = """
import resource, signal, threading, os, time, numpy as np, trunk_kinematics as tk
def branchy(n):
    robot = tk.Robot(lengths=np.ones(n), actions=["inverse"] * n)
    p = np.random.default_rng(1).normal(size=(n, 3))
    return robot, np.zeros((n, 3)), p / np.linalg.norm(p, axis=1, keepdims=True)
def limit(extra_mb):
    with open("/proc/self/status") as f:
        size = next(int(x.split()[1]) * 1024 for x in f if x.startswith("VmSize:"))
    resource.setrlimit(resource.RLIMIT_AS, (size + extra_mb * 2**20, resource.RLIM_INFINITY))
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
@pytest.mark.parametrize(("n", "max_branches"), [(5000, 10**6), (14, 10**9)])
def test_correct_all_beyond_memory_is_a_memory_error_not_an_abort(
    n: int, max_branches: int
) -> None:
    code = f"""{BRANCHY}
robot, a, p = branchy({n})
try:
    robot.correct_all(a, p, max_branches=8)  # refused: the thread pool and code paths warm
except ValueError:
    pass
limit(1500)
try:
    robot.correct_all(a, p, max_branches={max_branches})
    print("no error")
except MemoryError as e:
    print("MemoryError:", e)
except ValueError as e:
    print("ValueError:", e)
"""
    run = run_python(code, timeout=60)
    assert run.returncode == 0, run.stderr[-2000:]  # an abort is -6 (SIGABRT)
    assert run.stdout.startswith("MemoryError: correct_all: "), run.stdout
    assert f"branches of {n} links need at least" in run.stdout


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_correct_all_refuses_too_many_branches_before_storing_them() -> None:
    # 4096 branches of 5000 links are 2.6 GB: refused holding none of them (more than
    # max_branches, or more than the 2 GB left to the process).
    code = f"""{BRANCHY}
robot, a, p = branchy(5000)
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
limit(2000)
try:
    robot.correct_all(a, p)
    print("no error")
except (ValueError, MemoryError) as e:
    print(type(e).__name__ + ":", e)
print((resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base) // 1024, "MB more")
"""
    run = run_python(code, timeout=60)
    assert run.returncode == 0, run.stderr[-2000:]
    first, second = run.stdout.splitlines()
    assert first.startswith(
        ("ValueError: more than 4096 branch combinations", "MemoryError: correct_all: ")
    ), run.stdout
    assert int(second.split()[0]) < 200, run.stdout


def test_correct_all_answers_ctrl_c_while_it_enumerates() -> None:
    code = f"""{BRANCHY}
robot, a, p = branchy(14)
threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
start = time.monotonic()
try:
    robot.correct_all(a, p, max_branches=10**9)
    print("finished")
except KeyboardInterrupt:
    print(f"interrupted after {{time.monotonic() - start:.2f}} s")
except (ValueError, MemoryError) as e:
    print(type(e).__name__ + ":", e)
"""
    run = run_python(code, timeout=30)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith("interrupted after "), run.stdout
    assert float(run.stdout.split()[2]) < 2.0, run.stdout


# --- writers: symbolic links, concurrent saves, a full disk -----------------------------------


def _view(text: str) -> Any:
    pytest.importorskip("plotly")
    return tk.view(tk.Robot(lengths=[1.0, 1.0]), np.zeros((2, 3)), title=text)


def _plant(folder: Path, victim: Path, names: Sequence[str]) -> None:
    for name in names:
        (folder / name).symlink_to(victim)


def test_savers_never_write_through_a_planted_symlink(tmp_path: Path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    out = tmp_path / "out"
    out.mkdir()
    # Symbolic links at every temporary name a writer could predict.
    pid = os.getpid()
    _plant(out, victim, [".v.html.tmp", ".robot.toml.tmp"])
    _plant(out, victim, [f"robot.toml.{pid}-{k}.tmp" for k in range(200)])
    _plant(out, victim, [f".robot.toml.{pid}-{k}.tmp" for k in range(200)])
    robot = tk.Robot.paper_six_link(1.0)
    robot.save(out / "robot.toml")
    if importlib.util.find_spec("plotly") is not None:
        _view("page").save(out / "v.html")
        assert (out / "v.html").is_file() and not (out / "v.html").is_symlink()
    assert victim.read_text() == "precious\n"
    assert not (out / "robot.toml").is_symlink()
    assert tk.Robot.load(out / "robot.toml").to_toml() == robot.to_toml()
    left = {p.name for p in out.iterdir() if not p.is_symlink()}
    assert left <= {"robot.toml", "v.html"}, left


def test_concurrent_saves_to_one_path_each_succeed_with_one_complete_file(tmp_path: Path) -> None:
    pages = [_view("first"), _view("second " * 1000)]
    texts = [page.to_html() for page in pages]
    robots = [tk.Robot.paper_six_link(1.0), tk.Robot(lengths=[2.0, 3.0], name="other")]
    tomls = [r.to_toml() for r in robots]
    errors: list[BaseException] = []

    def save(k: int) -> None:
        try:
            pages[k].save(tmp_path / "v.html")
            robots[k].save(tmp_path / "r.toml")
        except BaseException as err:  # reported below
            errors.append(err)

    for _ in range(15):
        threads = [threading.Thread(target=save, args=(k,)) for k in (0, 1, 0, 1)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert not errors, errors
        assert (tmp_path / "v.html").read_text(encoding="utf-8") in texts
        assert (tmp_path / "r.toml").read_text() in tomls
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.toml", "v.html"]


FULL_DISK = """
import os, resource, sys, numpy as np, trunk_kinematics as tk
from pathlib import Path
folder = Path(sys.argv[1])
robot = tk.Robot.paper_six_link(1.0)
motion = np.linspace(np.zeros((6, 3)), np.full((6, 3), 0.8), 40)
resource.setrlimit(resource.RLIMIT_FSIZE, (64 << 10, resource.RLIM_INFINITY))
def attempt(name, f):
    try:
        f()
        print(name, "no error")
    except OSError as e:
        print(name, "OSError", e.errno, e)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_FSIZE")
def test_a_write_that_fails_part_way_keeps_the_old_file_and_leaves_no_temporary(
    tmp_path: Path,
) -> None:
    pytest.importorskip("matplotlib")
    pytest.importorskip("plotly")
    old_gif, old_html = b"GIF89a old", b"<html>old</html>"
    (tmp_path / "motion.gif").write_bytes(old_gif)
    (tmp_path / "view.html").write_bytes(old_html)
    (tmp_path / "folder.html").mkdir()
    code = (
        FULL_DISK
        + """
attempt("gif", lambda: tk.animate(robot, motion, folder / "motion.gif", fps=10))
v = tk.view(robot, motion)
attempt("html", lambda: v.save(folder / "view.html"))
attempt("dir", lambda: v.save(folder / "folder.html"))
"""
    )
    run = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr[-2000:]
    lines = run.stdout.splitlines()
    assert [line.split()[:2] for line in lines] == [["gif", "OSError"]] * 1 + [
        ["html", "OSError"],
        ["dir", "OSError"],
    ], run.stdout
    assert "cannot write" in lines[1] and "view.html" in lines[1] and ".tmp" not in lines[1]
    assert (tmp_path / "motion.gif").read_bytes() == old_gif
    assert (tmp_path / "view.html").read_bytes() == old_html
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["folder.html", "motion.gif", "view.html"], names
    assert not any((tmp_path / "folder.html").iterdir())


# --- the viewer with many obstacles, and its odd inputs --------------------------------------


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_view_with_many_obstacles_is_bounded_in_memory_and_size() -> None:
    pytest.importorskip("plotly")
    code = f"""{BRANCHY}
import plotly
robot = tk.Robot.paper_six_link(1.0)
motion = np.linspace(np.zeros((6, 3)), np.full((6, 3), 0.5), 2000)
rng = np.random.default_rng(0)
many = np.column_stack([rng.uniform(-9, 9, (3000, 3)) + [0, 0, 20], np.full(3000, 0.1)])
tk.view(robot, motion[:2], obstacles=many[:2])  # plotly imported
limit(1000)
v = tk.view(robot, motion, obstacles=many)
print("steps", len(v.steps))
crowd = np.column_stack([rng.uniform(-9, 9, (20000, 3)), np.full(20000, 0.01)])
page = tk.view(robot, motion[0], obstacles=crowd).to_html()
print("page", len(page), "note", "20,000 obstacles, the 500 nearest the motion drawn" in page)
"""
    run = run_python(code, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    lines = run.stdout.splitlines()
    assert lines[0].startswith("steps "), run.stdout
    size = int(lines[1].split()[1])
    assert size < 20_000_000 and lines[1].endswith("note True"), run.stdout


def test_view_odd_inputs_raise_value_error_or_work() -> None:
    pytest.importorskip("plotly")
    robot = tk.Robot.paper_six_link(1.0)
    motion = np.linspace(np.zeros((6, 3)), np.full((6, 3), 0.5), 5)
    one = tk.view(robot, motion, max_frames=1)
    assert one.steps.tolist() == [4] and one.total_steps == 5
    assert "only step 4 embedded" in one.to_html()
    goals = np.tile(robot.end_effector(np.full((6, 3), 0.1)), (4, 50, 1))
    batch = robot.solve_batch(goals, np.zeros((6, 3)), max_iter=2)
    with pytest.raises(ValueError, match=r"angles: a Trajectory of \(4, 50\) problems"):
        tk.view(robot, batch)
    for radius in (1e308, 1e151):
        with pytest.raises(ValueError, match="obstacles: the value at index .* not finite or"):
            tk.view(robot, motion, obstacles=[0.0, 0.0, 0.0, radius])


# --- messages that say what is wrong ---------------------------------------------------------


def test_robot_files_with_a_byte_order_mark_or_a_top_level_array(tmp_path: Path) -> None:
    robot = tk.Robot.paper_six_link(1.0)
    (tmp_path / "bom.json").write_bytes(b"\xef\xbb\xbf" + robot.to_json().encode())
    assert tk.Robot.load(tmp_path / "bom.json").to_toml() == robot.to_toml()
    (tmp_path / "list.json").write_text("[" + robot.to_json() + "]")
    with pytest.raises(ValueError, match=r"line 1, column 1: a robot file is one JSON object"):
        tk.Robot.load(tmp_path / "list.json")
    tiny = robot.to_toml().replace("length = 1.0", "length = 1e-400", 1)
    assert tiny != robot.to_toml()
    with pytest.raises(ValueError, match=r"got 0 \(a length below about 1e-308"):
        tk.Robot.from_toml(tiny)


def test_an_obstacle_radius_is_printed_short() -> None:
    robot = tk.Robot.paper_six_link(1.0)
    with pytest.raises(ValueError, match=r"got 1e151$"):
        robot.solve([1.0, 1.0, 1.0], np.zeros((6, 3)), obstacles=[[0.0, 0.0, 0.0, 1e151]])


@pytest.mark.parametrize("fps", [1e-300, 1e300, 0.001, 1000.0])
def test_animate_refuses_frame_rates_a_gif_cannot_hold(tmp_path: Path, fps: float) -> None:
    robot = tk.Robot.paper_six_link(1.0)
    with pytest.raises(ValueError, match="fps: expected a positive number from 0.01 to 100"):
        tk.animate(robot, np.zeros((3, 6, 3)), tmp_path / "m.gif", fps=fps)

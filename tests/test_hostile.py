"""Hostile input to every public function: the documented exception or a correct result.

Every call either raises ``ValueError`` (``OSError`` for files; ``TypeError`` only where Python
itself raises it, for a wrong keyword or number of arguments) or returns finite numbers that pass
the call's own postcondition, checked here independently. ``TrunkKinematicsError`` (an internal
failure) and any other exception fail the test.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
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


def outcome(f: Callable[..., T], *args: Any, **kwargs: Any) -> T | None:
    """The result of ``f(...)``, or ``None`` when it raises a documented ``ValueError``."""
    try:
        return f(*args, **kwargs)
    except tk.TrunkKinematicsError as e:  # an internal failure: always a bug
        pytest.fail(f"TrunkKinematicsError from {f.__name__}: {e}")
    except ValueError:
        return None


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


@SETTINGS
@given(
    lengths=st.one_of(anything(), shaped((3,))),
    actions=st.one_of(anything(), st.sampled_from(["direct", "inverse", ["direct"] * 3, "up"])),
    order=st.one_of(anything(), st.sampled_from(["xyz", "zyx", "xxy", "XYZ", ""])),
    bend_limits=st.one_of(anything(), shaped((3,))),
    angle_limits=st.one_of(anything(), shaped((3, 3, 2))),
    name=st.one_of(st.none(), st.text(max_size=8), st.integers()),
)
def test_constructor(
    lengths: Any, actions: Any, order: Any, bend_limits: Any, angle_limits: Any, name: Any
) -> None:
    robot = outcome(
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
        assert np.isfinite(robot.total_length)
        assert finite(robot.fk(np.zeros((robot.n, 3))).positions)


@SETTINGS
@given(lines=st.one_of(anything(), shaped((2, 3))), length=st.one_of(anything(), hostile_float()))
def test_constructor_lines_and_paper_robot(lines: Any, length: Any) -> None:
    robot = outcome(tk.Robot, lines=lines)
    if robot is not None:
        assert finite(robot.fk(np.zeros((robot.n, 3))).positions)
    six = outcome(tk.Robot.paper_six_link, length)
    if six is not None:
        assert finite(six.fk(tk.Robot.table1_angles()).positions)


# --- forward kinematics ------------------------------------------------------------------


@SETTINGS
@given(robot=robots(), data=st.data())
def test_fk_and_fk_batch(robot: tk.Robot, data: st.DataObject) -> None:
    n = robot.n
    angles = data.draw(st.one_of(anything(), shaped((n, 3))))
    pose = outcome(robot.fk, angles)
    if pose is not None:
        assert finite(pose.positions) and finite(pose.rotations)
        np.testing.assert_array_equal(pose.end, pose.positions[-1])
        a = np.asarray(angles, dtype=np.float64)
        scale = robot.total_length
        np.testing.assert_allclose(pose.positions, reference_ends(robot, a), atol=1e-9 * scale)
    batch = data.draw(st.one_of(anything(), shaped((data.draw(st.integers(0, 3)), n, 3))))
    out = outcome(robot.fk_batch, batch)
    if out is not None:
        b = np.asarray(batch, dtype=np.float64)
        assert out.shape == (b.shape[0], n + 1, 3)
        assert finite(out)
        for k in range(b.shape[0]):
            np.testing.assert_array_equal(out[k], robot.fk(b[k]).positions)


# --- the geometric step ------------------------------------------------------------------


def check_step(robot: tk.Robot, projections: Any, step: tk.Step) -> None:
    assert finite(step.angles) and finite(step.corrections)
    got = robot.fk(step.angles).projections
    want = np.asarray(projections, dtype=np.float64)
    err = np.linalg.norm(got - want, axis=1)
    assert (err <= 1e-9 * robot.lengths).all(), (err, robot.lengths)


def projections_for(robot: tk.Robot, directions: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        norms = np.linalg.norm(directions, axis=1, keepdims=True)
        out = directions / norms * robot.lengths[:, None]
    return np.where(np.isfinite(out), out, directions)


@SETTINGS
@given(robot=robots(), data=st.data())
def test_correct_and_correct_all(robot: tk.Robot, data: st.DataObject) -> None:
    n = robot.n
    angles = data.draw(st.one_of(anything(), shaped((n, 3))))
    directions = data.draw(shaped((n, 3)))
    projections = data.draw(st.one_of(anything(), st.just(projections_for(robot, directions))))
    policy = data.draw(st.one_of(st.sampled_from(["smallest", "nearest", "limits"]), anything()))
    step = outcome(robot.correct, angles, projections, policy)
    if step is not None:
        check_step(robot, projections, step)
    bound = data.draw(st.one_of(st.integers(-2, 64), st.sampled_from([2**70, 1.5, "4"]), st.none()))
    steps = outcome(robot.correct_all, angles, projections, bound) if bound is not None else None
    if steps is not None:
        assert len(steps) <= bound
        for s in steps:
            check_step(robot, projections, s)


# --- solvers -----------------------------------------------------------------------------


def check_solution(
    robot: tk.Robot, goal: np.ndarray, angles: np.ndarray, error: float, status: str, tol: Any
) -> None:
    assert finite(angles), angles
    assert np.isfinite(error) and error >= 0
    end = reference_ends(robot, angles)[-1]
    slack = 1e-9 * (robot.total_length + np.linalg.norm(goal))
    assert np.linalg.norm(end - goal) <= error + slack
    if status == "converged":
        assert error <= (1e-9 * robot.total_length if tol is None else tol)


def options() -> st.SearchStrategy[dict[str, Any]]:
    return st.fixed_dictionaries(
        {},
        optional={
            "method": st.one_of(st.sampled_from(["geometric", "rm", "dls"]), anything()),
            "tol": st.one_of(st.none(), hostile_float(), anything()),
            "max_iter": st.one_of(st.none(), st.integers(-1, 300), st.just(2**70), anything()),
            "obstacles": st.one_of(st.none(), shaped((1, 4)), anything()),
        },
    )


@SETTINGS
@given(robot=robots(), data=st.data())
def test_solve(robot: tk.Robot, data: st.DataObject) -> None:
    n = robot.n
    goal = data.draw(st.one_of(shaped((3,)), anything()))
    angles0 = data.draw(st.one_of(shaped((n, 3)), st.just(np.zeros((n, 3))), anything()))
    kwargs = data.draw(options())
    if data.draw(st.booleans()):
        kwargs["direction"] = data.draw(st.one_of(shaped((3,)), anything()))
    sol = outcome(robot.solve, goal, angles0, **kwargs)
    if sol is not None:
        assert sol.status in tk.STATUS_NAMES
        g = np.asarray(goal, dtype=np.float64)
        check_solution(robot, g, sol.angles, sol.error, sol.status, kwargs.get("tol"))


@SETTINGS
@given(robot=robots(), data=st.data())
def test_solve_trajectory_and_batch(robot: tk.Robot, data: st.DataObject) -> None:
    n = robot.n
    steps = data.draw(st.integers(0, 3))
    goals = data.draw(st.one_of(shaped((steps, 3)), anything()))
    angles0 = data.draw(st.one_of(st.just(np.zeros((n, 3))), shaped((n, 3)), anything()))
    kwargs = data.draw(options())
    kwargs.pop("obstacles", None)
    if data.draw(st.booleans()):
        kwargs["progress"] = data.draw(st.one_of(st.booleans(), anything()))
        if kwargs["progress"] is True:
            kwargs["progress"] = False  # no bars in the test output
    for call in (robot.solve_trajectory, robot.solve_batch):
        out = outcome(call, goals, angles0, **kwargs)
        if out is None:
            continue
        g = np.asarray(goals, dtype=np.float64).reshape(-1, 3)
        angles = out.angles.reshape(-1, n, 3)
        names = out.status_names
        for k in range(len(g)):
            status = names[int(out.status.reshape(-1)[k])]
            error = float(out.error.reshape(-1)[k])
            check_solution(robot, g[k], angles[k], error, status, kwargs.get("tol"))


@SETTINGS
@given(robot=robots(), data=st.data())
def test_workspace_and_reachable(robot: tk.Robot, data: st.DataObject) -> None:
    samples = data.draw(st.one_of(st.integers(-2, 50), st.sampled_from([2**70, 2.0, "3"])))
    seed = data.draw(st.one_of(st.none(), st.integers(-1, 2**64), anything()))
    links = data.draw(st.one_of(st.booleans(), anything()))
    ws = outcome(robot.workspace, samples, seed, links)
    if ws is not None:
        assert finite(ws) and len(ws) == samples
        reach = np.linalg.norm(ws.reshape(-1, 3), axis=1)
        assert (reach <= robot.total_length * (1 + 1e-12)).all()
    goals = data.draw(st.one_of(shaped((data.draw(st.integers(0, 3)), 3)), anything()))
    kwargs = data.draw(options())
    kwargs.pop("method", None)
    ok = outcome(robot.reachable, goals, **kwargs)
    if ok is not None:
        assert ok.dtype == np.bool_ and ok.shape == (len(np.asarray(goals)),)


@SETTINGS
@given(
    reach=st.one_of(hostile_float(), anything()),
    steps=st.one_of(st.integers(-2, 50), st.sampled_from([10**8 + 1, 2**70, 2.0, "3"]), anything()),
)
def test_helix(reach: Any, steps: Any) -> None:
    path = outcome(tk.helix, reach, steps)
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
    for parse, write in ((tk.Robot.from_toml, "to_toml"), (tk.Robot.from_json, "to_json")):
        robot = outcome(parse, text)
        if robot is not None:
            again = outcome(getattr(robot, write))
            if again is not None:
                assert parse(again) == robot
            assert finite(robot.fk(np.zeros((robot.n, 3))).positions)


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
    try:
        robot = outcome(tk.Robot.load, arg)
    except OSError:
        return
    if robot is not None:
        assert finite(robot.fk(np.zeros((robot.n, 3))).positions)


@SETTINGS
@given(robot=robots(), name=st.one_of(st.text(max_size=10), anything()))
def test_to_urdf(robot: tk.Robot, name: Any) -> None:
    urdf = outcome(robot.to_urdf, name)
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
        check_solution(robot, goals[k], traj.angles[k], traj.error[k], "", None)
    assert (traj.status == 0).all()

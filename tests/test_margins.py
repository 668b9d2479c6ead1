"""Bends, distances to the angle limits, nearness to a limit and clearances to obstacles
(``tk.bends``, ``tk.limit_margins``, ``tk.clearances``, ``tk.nearest_clearances``) against an
independent numpy computation on the reference forward kinematics, and bad input."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import fk as ref_fk

import trunk_kinematics as tk

ORDERS = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"]


@dataclass
class Case:
    robot: tk.Robot
    lines: np.ndarray
    actions: list[str]
    order: str
    limits: np.ndarray | None  # (n, 3, 2) as given, locks included
    locked: np.ndarray  # (n, 3) bool
    bend_limits: np.ndarray  # (n,), NaN for none
    angles: np.ndarray  # (B, n, 3)
    obstacles: np.ndarray  # (k, 4)


@st.composite
def cases(draw: st.DrawFn) -> Case:
    n = draw(st.integers(1, 8))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    actions = [str(a) for a in rng.choice(["direct", "inverse"], size=n)]
    order = draw(st.sampled_from(ORDERS))
    lines = rng.normal(size=(n, 3)) * rng.uniform(0.2, 5.0, size=(n, 1))
    if draw(st.booleans()):
        lines[:, :2] = 0.0
        lines[:, 2] = np.abs(lines[:, 2]) + 0.1
    kwargs: dict[str, object] = {"lines": lines, "actions": actions, "order": order}
    limits = None
    locked = np.zeros((n, 3), dtype=bool)
    if draw(st.booleans()):
        lo = rng.uniform(-2.0, 0.5, size=(n, 3))
        limits = np.stack([lo, lo + rng.uniform(0.0, 2.5, size=(n, 3))], axis=-1)
        locked = rng.uniform(size=(n, 3)) < 0.2
        limits[locked, 1] = limits[locked, 0]
        kwargs["angle_limits"] = limits
    # Bend limits for every link or none (pi is the bend limit that bounds nothing).
    bend_limits = np.full(n, np.nan)
    if draw(st.booleans()):
        bend_limits = np.where(rng.uniform(size=n) < 0.5, rng.uniform(0.0, np.pi, size=n), np.pi)
        kwargs["bend_limits"] = bend_limits
    robot = tk.Robot(**kwargs)  # type: ignore[arg-type]
    b = draw(st.integers(0, 6))
    angles = rng.uniform(-2.5, 2.5, size=(b, n, 3))
    if limits is not None:
        angles[:, locked] = limits[locked, 0]
    reach = float(np.linalg.norm(lines, axis=1).sum())
    k = draw(st.integers(0, 4))
    centres = rng.uniform(-reach, reach, size=(k, 3))
    radii = rng.uniform(0.0, 0.5 * reach, size=(k, 1))
    obstacles = np.concatenate([centres, radii], axis=1)
    return Case(robot, lines, actions, order, limits, locked, bend_limits, angles, obstacles)


def reference_points(case: Case) -> np.ndarray:
    """Link ends (B, n+1, 3) by the reference's plain matrix products."""
    points = [ref_fk(case.lines, case.actions, case.order, a)[0] for a in case.angles]
    return np.array(points).reshape(len(case.angles), case.robot.n + 1, 3)


def reference_bends(points: np.ndarray) -> np.ndarray:
    """Angle between consecutive link directions (base z before link 1), by atan2 of the cross
    and dot products (not the core's arccos of the cosine)."""
    lines = np.diff(points, axis=1)
    before = np.concatenate(
        [np.broadcast_to([0.0, 0.0, 1.0], lines[:, :1].shape), lines[:, :-1]], 1
    )
    cross = np.linalg.norm(np.cross(before, lines), axis=2)
    bends: np.ndarray = np.arctan2(cross, (before * lines).sum(axis=2))
    return bends


def reference_clearances(points: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """(B, n, k): distance of each sphere's centre to each segment, minus its radius; the
    nearest point found as the segment's end or the foot of the perpendicular."""
    b, ends = points.shape[:2]
    out = np.zeros((b, ends - 1, len(obstacles)))
    for f in range(b):
        for i in range(ends - 1):
            a, e = points[f, i], points[f, i + 1]
            for j, (x, y, z, r) in enumerate(obstacles):
                c = np.array([x, y, z])
                u = (e - a) / np.linalg.norm(e - a)
                along = float(np.dot(c - a, u))
                foot = a + min(max(along, 0.0), float(np.linalg.norm(e - a))) * u
                out[f, i, j] = np.linalg.norm(c - foot) - r
    return out


@settings(max_examples=150, deadline=None)
@given(cases())
def test_bends_and_clearances_match_the_reference(case: Case) -> None:
    points = reference_points(case)
    reach = float(np.linalg.norm(case.lines, axis=1).sum())
    bends = tk.bends(case.robot, case.angles)
    assert bends.shape == case.angles.shape[:2]
    # The core takes the arccos of the cosine: 1e-8 rad near a straight joint.
    np.testing.assert_allclose(bends, reference_bends(points), rtol=0, atol=1e-7)
    table = tk.clearances(case.robot, case.angles, case.obstacles)
    expected = reference_clearances(points, case.obstacles)
    assert table.shape == expected.shape
    np.testing.assert_allclose(table, expected, rtol=0, atol=1e-11 * reach)
    segments, per_obstacle = tk.nearest_clearances(case.robot, case.angles, case.obstacles)
    assert segments.shape == case.angles.shape[:2] and per_obstacle.shape == (len(case.obstacles),)
    np.testing.assert_array_equal(segments, table.min(axis=2, initial=np.inf))
    np.testing.assert_array_equal(per_obstacle, table.min(axis=(0, 1), initial=np.inf))


@settings(max_examples=150, deadline=None)
@given(cases())
def test_limit_margins_match_the_reference(case: Case) -> None:
    distances, nearness = tk.limit_margins(case.robot, case.angles)
    b, n = case.angles.shape[:2]
    assert distances.shape == (b, n, 3) and nearness.shape == (b, n)
    bends = reference_bends(reference_points(case))
    for f in range(b):
        for i in range(n):
            terms = []
            for a in range(3):
                t = case.angles[f, i, a]
                if case.limits is None or case.locked[i, a]:
                    assert np.isnan(distances[f, i, a])
                    continue
                lo, hi = case.limits[i, a]
                want = min(t - lo, hi - t)
                assert abs(distances[f, i, a] - want) <= 1e-12
                terms.append(1.0 - want / max((hi - lo) / 2.0, 1e-12))
            if not np.isnan(case.bend_limits[i]):
                terms.append(bends[f, i] / max(case.bend_limits[i], 1e-12))
            if terms:
                assert abs(nearness[f, i] - max(terms)) <= 1e-6 * max(1.0, abs(max(terms)))
            else:
                assert np.isnan(nearness[f, i])


@settings(max_examples=30, deadline=None)
@given(cases())
def test_one_configuration_is_its_row_of_a_batch(case: Case) -> None:
    """Same bits for a configuration alone and inside a batch (of pieces on several threads)."""
    if len(case.angles) == 0:
        return
    big = np.concatenate([case.angles] * (5000 // case.robot.n + 1))
    for f in range(len(case.angles)):
        one = case.angles[f]
        np.testing.assert_array_equal(tk.bends(case.robot, one), tk.bends(case.robot, big)[f])
        for alone, batch in zip(
            tk.limit_margins(case.robot, one), tk.limit_margins(case.robot, big), strict=True
        ):
            np.testing.assert_array_equal(alone, batch[f])
        np.testing.assert_array_equal(
            tk.clearances(case.robot, one, case.obstacles),
            tk.clearances(case.robot, big, case.obstacles)[f],
        )
    _, per_obstacle = tk.nearest_clearances(case.robot, big, case.obstacles)
    np.testing.assert_array_equal(
        per_obstacle, tk.nearest_clearances(case.robot, case.angles, case.obstacles)[1]
    )


def test_the_bends_are_those_of_the_forward_kinematics() -> None:
    robot = tk.Robot.paper_six_link()
    angles = np.random.default_rng(3).uniform(-1.0, 1.0, size=(50, 6, 3))
    lines = np.diff(robot.fk_batch(angles), axis=1)
    before = np.concatenate([np.broadcast_to([0.0, 0.0, 1.0], (50, 1, 3)), lines[:, :-1]], 1)
    cos = (
        (before * lines).sum(axis=2)
        / np.linalg.norm(before, axis=2)
        / np.linalg.norm(lines, axis=2)
    )
    np.testing.assert_allclose(tk.bends(robot, angles), np.arccos(np.clip(cos, -1, 1)), atol=1e-13)


def test_an_open_side_is_no_limit() -> None:
    text = tk.Robot(lengths=[1.0], angle_limits=[[[-0.8, 0.8]] * 3]).to_toml()
    robot = tk.Robot.from_toml(
        text.replace("[-0.8, 0.8]", "[-inf, 0.8]", 1).replace("[-0.8, 0.8]", "[-inf, inf]", 1)
    )
    assert robot.angle_limits[0, :2].tolist() == [[-np.inf, 0.8], [-np.inf, np.inf]]
    distances, nearness = tk.limit_margins(robot, [[0.3, 5.0, 0.4]])
    assert distances[0, 0] == pytest.approx(0.5) and np.isnan(distances[0, 1])
    assert distances[0, 2] == pytest.approx(0.4)
    # t_x: 0.5 from its one bound, of a half range of pi; t_z: 0.4 from a bound, of 0.8.
    assert nearness[0] == pytest.approx(max(1.0 - 0.5 / np.pi, 1.0 - 0.4 / 0.8))


def test_inside_an_obstacle_is_negative() -> None:
    robot = tk.Robot(lengths=[1.0, 1.0])
    straight = np.zeros((2, 3))
    table = tk.clearances(robot, straight, [[0.0, 0.1, 1.5, 0.3], [0.0, 0.0, 3.0, 0.5]])
    np.testing.assert_allclose(table, [[np.hypot(0.1, 0.5) - 0.3, 2.0 - 0.5], [0.1 - 0.3, 0.5]])
    segments, per_obstacle = tk.nearest_clearances(robot, straight, np.zeros((0, 4)))
    assert segments.tolist() == [np.inf, np.inf] and per_obstacle.shape == (0,)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda r: tk.bends("robot", np.zeros((2, 3))), "robot: expected a trunk_kinematics.Robot"),
        (
            lambda r: tk.bends(r, np.zeros((3, 3))),
            r"angles: expected shape \(2, 3\) or \(B, 2, 3\)",
        ),
        (lambda r: tk.bends(r, np.zeros((1, 1, 2, 3))), r"got \(1, 1, 2, 3\)"),
        (lambda r: tk.bends(r, [["a"] * 3] * 2), "angles: expected a numeric"),
        (
            lambda r: tk.limit_margins(r, np.array([[[0, 0, 0], [0, np.nan, 0]]])),
            r"angles: value at index \(0, 1, 1\) is not finite",
        ),
        (
            lambda r: tk.clearances(r, np.zeros((2, 3)), [[0, 0, 0]]),
            r"obstacles: expected \(k, 4\): x, y, z, radius, got shape \(1, 3\)",
        ),
        (
            lambda r: tk.clearances(r, np.zeros((2, 3)), [[0, 0, 0, -1]]),
            "obstacles: obstacle 0: radius",
        ),
        (
            lambda r: tk.nearest_clearances(r, np.zeros((2, 3)), [[0, np.inf, 0, 1]]),
            "obstacles: value at index",
        ),
    ],
)
def test_bad_input_raises_a_value_error_naming_the_argument(call: object, message: str) -> None:
    robot = tk.Robot(lengths=[1.0, 1.0])
    with pytest.raises(ValueError, match=message):
        call(robot)  # type: ignore[operator]

"""The geometric IK step from Python: Table 2, FK round trips (numpy reference), bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import fk as ref_fk
from test_fk import robots

import trunk_kinematics as tk

POLICIES = ["smallest", "nearest", "limits"]

# Table 2 rows 1, 2 and 5: initial angles (deg), desired projections, (S, fx, fy) per link.
TABLE2 = [
    ([0, 0, 0], [0, 0, 0], [10, 10, 10], [15, 15, 15], [(1, 0.785, -0.616), (1, 3.142, 3.142)]),
    (
        [30, 30, 30],
        [30, 30, 30],
        [5, 10, 15],
        [5, 10, 15],
        [(1, 0.530, -0.626), (1, -0.281, 5.608)],
    ),
    (
        [30, -30, 30],
        [45, 45, 45],
        [10, 10, 15],
        [10, 10, 15],
        [(1, 0.041, 0.042), (1, 2.857, 4.164)],
    ),
]


def same_angle(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    d = np.mod(np.asarray(a) - np.asarray(b), 2 * np.pi)
    return bool(np.all(np.minimum(d, 2 * np.pi - d) < tol))


@pytest.mark.parametrize(("a1", "a2", "p1", "p2", "expected"), TABLE2)
def test_table2_rows_among_branches(a1, a2, p1, p2, expected) -> None:  # type: ignore[no-untyped-def]
    desired = np.array([p1, p2], dtype=float)
    robot = tk.Robot(lengths=np.linalg.norm(desired, axis=1), actions=["inverse", "direct"])
    angles = np.radians([a1, a2])
    steps = robot.correct_all(angles, desired)
    want = np.array(expected, dtype=float)
    hits = [
        s
        for s in steps
        if np.array_equal(s.sequences, want[:, 0]) and same_angle(s.corrections, want[:, 1:], 1e-3)
    ]
    assert hits, [s.corrections.round(3).tolist() for s in steps]
    lines = np.zeros((2, 3))
    lines[:, 2] = robot.lengths
    for s in steps:
        points, _ = ref_fk(lines, robot.actions, "xyz", s.angles)
        np.testing.assert_allclose(np.diff(points, axis=0), desired, rtol=0, atol=1e-12 * 26)
        assert s.corrections.shape == (2, 2) and s.local_rotations.shape == (2, 3, 3)
        assert s.sequences.shape == (2,) and s.sequences.dtype == np.uint8


def test_step_local_rotations_are_the_fk_local_rotations() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0, 3.0], actions=["direct", "inverse", "direct"], order="yzx")
    rng = np.random.default_rng(3)
    start, goal = rng.uniform(-3, 3, (2, 3, 3))
    step = robot.correct(start, robot.fk(goal).projections)
    pose = robot.fk(step.angles)
    np.testing.assert_allclose(step.local_rotations, pose.local_rotations, atol=1e-12)
    # Independently: the numpy reference's global frames, each relative to its parent's.
    _, frames = ref_fk(robot.lines, robot.actions, robot.order, step.angles)
    parents = np.concatenate([np.eye(3)[None], frames[:-1]])
    local = np.swapaxes(parents, -1, -2) @ frames
    np.testing.assert_allclose(step.local_rotations, local, atol=1e-12)
    np.testing.assert_allclose(pose.rotations, frames, atol=1e-12)
    assert not hasattr(step, "rotations")
    assert step.within_limits


@settings(max_examples=150, deadline=None)
@given(robots(max_links=64), st.integers(0, 2**32 - 1))
def test_correct_lands_for_every_policy(case, seed) -> None:  # type: ignore[no-untyped-def]
    robot, lines, actions, order = case
    rng = np.random.default_rng(seed)
    start, goal = rng.uniform(-3.5, 3.5, size=(2, robot.n, 3))
    target = robot.fk(goal).projections
    lengths = np.linalg.norm(lines, axis=1, keepdims=True)
    for policy in POLICIES:
        step = robot.correct(start, target, policy=policy)
        points, _ = ref_fk(lines, actions, order, step.angles)
        err = np.linalg.norm(np.diff(points, axis=0) - target, axis=1, keepdims=True) / lengths
        assert err.max() < 1e-10, (policy, err.max())
        assert set(np.unique(step.sequences)) <= {1, 2}


def rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def local_frames(lines: np.ndarray, actions: list[str], order: str, angles: np.ndarray):  # type: ignore[no-untyped-def]
    """Local rotations R_i^{i-1} from the numpy reference's global frames."""
    _, frames = ref_fk(lines, actions, order, angles)
    parents = np.concatenate([np.eye(3)[None], frames[:-1]])
    return np.swapaxes(parents, -1, -2) @ frames


@settings(max_examples=100, deadline=None)
@given(robots(max_links=12), st.integers(0, 2**32 - 1))
def test_corrections_and_sequences_compose_to_the_new_rotations(case, seed) -> None:  # type: ignore[no-untyped-def]
    # The table's meaning (docs/kinematics.md): C = Ry(fy) Rx(fx) for S = 1, Rx(fx) Ry(fy) for
    # S = 2; the new local rotation is C R_old (direct action) or R_old C^T (inverse).
    robot, lines, actions, order = case
    rng = np.random.default_rng(seed)
    start, goal = rng.uniform(-3.5, 3.5, size=(2, robot.n, 3))
    target = robot.fk(goal).projections
    old = local_frames(lines, actions, order, start)
    steps = [robot.correct(start, target, policy=p) for p in POLICIES]
    if robot.n <= 4:
        steps += robot.correct_all(start, target)
    for step in steps:
        assert step.corrections.shape == (robot.n, 2) and step.corrections.dtype == np.float64
        assert step.sequences.shape == (robot.n,) and step.sequences.dtype == np.uint8
        new = local_frames(lines, actions, order, step.angles)
        rows = zip(step.corrections, step.sequences, actions, strict=True)
        for i, ((fx, fy), seq, action) in enumerate(rows):
            assert seq in (1, 2)
            c = ry(fy) @ rx(fx) if seq == 1 else rx(fx) @ ry(fy)
            composed = c @ old[i] if action == "direct" else old[i] @ c.T
            np.testing.assert_allclose(composed, new[i], atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(robots(max_links=4), st.integers(0, 2**32 - 1))
def test_every_branch_lands(case, seed) -> None:  # type: ignore[no-untyped-def]
    robot, lines, actions, order = case
    rng = np.random.default_rng(seed)
    start, goal = rng.uniform(-3.5, 3.5, size=(2, robot.n, 3))
    target = robot.fk(goal).projections
    steps = robot.correct_all(start, target)
    assert 1 <= len(steps) <= 4**robot.n
    for s in steps:
        points, _ = ref_fk(lines, actions, order, s.angles)
        assert np.abs(np.diff(points, axis=0) - target).max() < 1e-10 * lines.std() * 10 + 1e-10


def test_bad_input_raises_value_error() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0])
    ok = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 2.0]])
    zeros = np.zeros((2, 3))
    with pytest.raises(ValueError, match="link 2.*2.5"):
        robot.correct(zeros, [[0, 0, 1.0], [0, 0, 2.5]])
    with pytest.raises(ValueError, match="projections"):
        robot.correct(zeros, ok[:1])
    with pytest.raises(ValueError, match="projections.*not finite"):
        robot.correct(zeros, [[0, 0, np.nan], [0, 0, 2.0]])
    with pytest.raises(ValueError, match="angles"):
        robot.correct(np.zeros((3, 3)), ok)
    with pytest.raises(ValueError, match="policy"):
        robot.correct(zeros, ok, policy="best")
    eight = tk.Robot(lengths=np.ones(8))
    targets = np.array([[0.6 * np.cos(i), 0.6 * np.sin(i), 0.8] for i in range(8)])
    with pytest.raises(ValueError, match="branch"):
        eight.correct_all(np.full((8, 3), 0.1), targets, max_branches=100)

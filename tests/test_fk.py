"""Forward kinematics against the numpy reference, batches, and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import fk as ref_fk

import trunk_kinematics as tk

ORDERS = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"]


@st.composite
def robots(draw: st.DrawFn, max_links: int = 24) -> tuple[tk.Robot, np.ndarray, list[str], str]:
    n = draw(st.integers(1, max_links))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    actions = [str(a) for a in rng.choice(["direct", "inverse"], size=n)]
    order = draw(st.sampled_from(ORDERS))
    if draw(st.booleans()):
        lines = rng.normal(size=(n, 3)) * rng.uniform(0.1, 10.0, size=(n, 1))
        robot = tk.Robot(lines=lines, actions=actions, order=order)
    else:
        lengths = rng.uniform(0.1, 10.0, size=n)
        lines = np.zeros((n, 3))
        lines[:, 2] = lengths
        robot = tk.Robot(lengths=lengths, actions=actions, order=order)
    return robot, lines, actions, order


@settings(max_examples=200, deadline=None)
@given(robots(), st.integers(0, 2**32 - 1))
def test_fk_matches_numpy_reference(
    case: tuple[tk.Robot, np.ndarray, list[str], str], seed: int
) -> None:
    robot, lines, actions, order = case
    angles = np.random.default_rng(seed).uniform(-np.pi, np.pi, size=(robot.n, 3))
    pose = robot.fk(angles)
    points, frames = ref_fk(lines, actions, order, angles)
    scale = float(np.linalg.norm(lines, axis=1).sum())
    np.testing.assert_allclose(pose.positions, points, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(pose.rotations, frames, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        pose.projections, np.diff(points, axis=0), rtol=0, atol=1e-12 * scale
    )
    np.testing.assert_allclose(pose.end, points[-1], rtol=0, atol=1e-12 * scale)
    assert pose.positions.shape == (robot.n + 1, 3)
    assert pose.rotations.shape == (robot.n, 3, 3)


def test_paper_example_and_table1() -> None:
    robot = tk.Robot(lengths=[10.0, 15.0], actions=["inverse", "direct"])
    assert robot.fk(np.zeros((2, 3))).end.tolist() == [0.0, 0.0, 25.0]
    six = tk.Robot.paper_six_link(2.0)
    angles = tk.Robot.table1_angles()
    np.testing.assert_allclose(np.degrees(angles[:, 0]), [77, -154, 154, -154, 154, -154])
    points, _ = ref_fk(np.tile([0.0, 0.0, 2.0], (6, 1)), ["direct"] * 6, "xyz", angles)
    np.testing.assert_allclose(six.fk(angles).positions, points, atol=1e-12)


def test_fk_batch_equals_loop() -> None:
    rng = np.random.default_rng(7)
    robot = tk.Robot(lengths=rng.uniform(0.5, 2.0, 6), actions="inverse", order="zyx")
    angles = rng.uniform(-4, 4, size=(50, 6, 3))
    batch = robot.fk_batch(angles)
    assert batch.shape == (50, 7, 3)
    for k in range(50):
        np.testing.assert_array_equal(batch[k], robot.fk(angles[k]).positions)


def test_fk_batch_into_out() -> None:
    rng = np.random.default_rng(8)
    robot = tk.Robot(
        lengths=rng.uniform(0.5, 2.0, 5), actions=["direct", "inverse"] * 2 + ["direct"]
    )
    angles = rng.uniform(-4, 4, size=(3000, 5, 3))
    out = np.full((3000, 6, 3), np.nan)
    got = robot.fk_batch(angles, out=out)
    assert got is out
    np.testing.assert_array_equal(out, robot.fk_batch(angles))
    # Reused: overwritten whole, whatever was there.
    robot.fk_batch(angles[::-1].copy(), out=out)
    np.testing.assert_array_equal(out, robot.fk_batch(angles)[::-1])


@pytest.mark.parametrize(
    ("make_out", "message"),
    [
        (lambda: np.zeros((10, 3, 3), dtype=np.float32), "float64"),
        (lambda: [[0.0] * 3] * 30, "float64"),
        (lambda: np.zeros((10, 4, 3)), r"expected shape \(10, 3, 3\)"),
        (lambda: np.zeros((3, 10, 3)).transpose(1, 0, 2), "C-contiguous"),
    ],
)
def test_fk_batch_bad_out(make_out: object, message: str) -> None:
    robot = tk.Robot(lengths=[1.0, 2.0])
    angles = np.zeros((10, 2, 3))
    out = make_out()  # type: ignore[operator]
    with pytest.raises(ValueError, match=message):
        robot.fk_batch(angles, out=out)


def test_fk_batch_non_finite_angles_name_their_index() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0])
    angles = np.zeros((5000, 2, 3))  # more than one parallel chunk
    angles[3500, 1, 2] = np.nan
    for out in (None, np.zeros((5000, 3, 3))):
        with pytest.raises(
            ValueError, match=r"angles: value at index \(3500, 1, 2\) is not finite"
        ):
            robot.fk_batch(angles, out=out)


def test_fk_batch_out_read_only_or_shared() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0])
    out = np.zeros((10, 3, 3))
    out.setflags(write=False)
    with pytest.raises(ValueError, match="not writeable or shared"):
        robot.fk_batch(np.zeros((10, 2, 3)), out=out)
    base = np.zeros((10, 3, 3))
    with pytest.raises(ValueError, match="not writeable or shared"):
        robot.fk_batch(base[:, :2, :], out=base)
    np.testing.assert_array_equal(base, 0.0)  # nothing written


@pytest.mark.parametrize(
    "convert",
    [
        lambda a: a.astype(np.float32),
        lambda a: a.astype(np.float16),
        lambda a: np.asfortranarray(a),
        lambda a: a[::-1][::-1],
        lambda a: np.repeat(a, 2, axis=1)[:, ::2],
        lambda a: a.tolist(),
        lambda a: np.round(a).astype(np.int64),
    ],
)
def test_any_float_dtype_and_contiguity(convert: object) -> None:
    robot = tk.Robot(lengths=[1.0, 2.0, 3.0])
    angles = np.random.default_rng(1).uniform(-1, 1, size=(3, 3))
    converted = convert(angles)  # type: ignore[operator]
    expected = robot.fk(np.asarray(converted, dtype=np.float64)).positions
    np.testing.assert_array_equal(robot.fk(converted).positions, expected)
    batch = np.stack([np.asarray(converted)] * 4)
    np.testing.assert_array_equal(robot.fk_batch(batch)[2], expected)


BAD_ANGLES = [
    (np.zeros((3, 3)), "expected shape (2, 3)"),
    (np.zeros((2, 4)), "expected shape (2, 3)"),
    (np.zeros(5), "expected shape (2, 3) or (6,)"),
    (np.array([[0, 0, np.nan], [0, 0, 0]]), "not finite"),
    (np.array([[0, 0, 0], [np.inf, 0, 0]]), "not finite"),
    (np.array([["a", "b", "c"]] * 2), "numeric"),
    (np.zeros((2, 3), dtype=complex), "numeric"),
    (np.zeros((2, 3), dtype=bool), "numeric"),
    ([[0, 0], [0, 0, 0]], "angles"),
    ("abc", "numeric"),
]


@pytest.mark.parametrize(("angles", "message"), BAD_ANGLES)
def test_bad_angles_raise_value_error(angles: object, message: str) -> None:
    robot = tk.Robot(lengths=[1.0, 2.0])
    with pytest.raises(ValueError, match="angles"):
        robot.fk(angles)
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        robot.fk(angles)


def test_bad_batches_raise_value_error() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0])
    for bad in [np.zeros((4, 3, 3)), np.zeros((2, 3)), np.full((4, 2, 3), np.nan)]:
        with pytest.raises(ValueError, match="angles"):
            robot.fk_batch(bad)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"lengths": [1.0, -2.0]}, "link 2"),
        ({"lengths": [1.0, 0.0]}, "link 2"),
        ({"lengths": [np.nan]}, "not finite"),
        ({"lengths": []}, "at least one link"),
        ({"lengths": [[1.0]]}, "lengths"),
        ({"lines": [[0.0, 0.0, 0.0]]}, "link 1"),
        ({"lines": [[1.0, 2.0]]}, "lines"),
        ({"lengths": [1.0], "lines": [[0.0, 0.0, 1.0]]}, "exactly one"),
        ({}, "exactly one"),
        ({"lengths": [1.0, 2.0], "actions": ["direct"]}, "actions"),
        ({"lengths": [1.0], "actions": "sideways"}, "direct"),
        ({"lengths": [1.0], "actions": 3}, "actions"),
        ({"lengths": [1.0], "order": "xxz"}, "permutation"),
        ({"lengths": [1.0], "bend_limits": [-1.0]}, "bend limit"),
        ({"lengths": [1.0], "bend_limits": [1.0, 2.0]}, "bend_limits"),
        ({"lengths": [1.0], "angle_limits": np.zeros((1, 3))}, "angle_limits"),
        ({"lengths": [1.0], "angle_limits": [[[1, -1], [0, 0], [0, 0]]]}, "lower <= upper"),
    ],
)
def test_bad_robots_raise_value_error(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        tk.Robot(**kwargs)  # type: ignore[arg-type]


def test_robot_properties() -> None:
    robot = tk.Robot(
        lines=[[1.0, 2.0, 2.0], [0.0, 0.0, 4.0]], actions=["inverse", "direct"], order="zyx"
    )
    assert robot.n == len(robot) == 2
    np.testing.assert_allclose(robot.lengths, [3.0, 4.0])
    assert robot.total_length == pytest.approx(7.0)
    assert robot.actions == ["inverse", "direct"]
    assert robot.order == "zyx"
    assert robot == tk.Robot(lines=robot.lines, actions=robot.actions, order="zyx")
    assert robot != tk.Robot(lines=robot.lines, actions="direct", order="zyx")
    assert "Robot(n=2" in repr(robot)

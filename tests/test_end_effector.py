"""``end_effector``, ``end_effector_batch`` and ``jacobian``: against the numpy reference, the
full pose, central finite differences in numpy, and bad input."""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import fk as ref_fk
from test_fk import ORDERS, robots

import trunk_kinematics as tk

Case = tuple[tk.Robot, np.ndarray, list[str], str]


@st.composite
def faced_robots(draw: st.DrawFn, max_links: int = 8) -> tk.Robot:
    """Curved links with tilted end faces (robot files are the way to give them)."""
    n = draw(st.integers(1, max_links))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    order = draw(st.sampled_from(ORDERS))
    links = []
    for _ in range(n):
        line = rng.normal(size=3) * rng.uniform(0.1, 5.0)
        face = rng.uniform(-1.5, 1.5, 3)
        action = rng.choice(["direct", "inverse"])
        links.append(
            f"[[links]]\nline = {line.tolist()}\nend_face_rpy = {face.tolist()}\n"
            f'action = "{action}"'
        )
    return tk.Robot.from_toml(f'order = "{order}"\n\n' + "\n\n".join(links))


def central_differences(robot: tk.Robot, angles: np.ndarray, h: float) -> np.ndarray:
    """d end / d angles by central differences of ``end_effector``, columns in the row-major
    order of ``angles``."""
    columns = []
    for i in range(robot.n):
        for k in range(3):
            step = np.zeros_like(angles)
            step[i, k] = h
            plus, minus = robot.end_effector(angles + step), robot.end_effector(angles - step)
            columns.append((plus - minus) / (2 * h))
    return np.stack(columns, axis=1)


@settings(max_examples=150, deadline=None)
@given(robots(), st.integers(0, 2**32 - 1))
def test_end_effector_is_the_last_link_end(case: Case, seed: int) -> None:
    robot, lines, actions, order = case
    angles = np.random.default_rng(seed).uniform(-np.pi, np.pi, (robot.n, 3))
    end = robot.end_effector(angles)
    assert end.shape == (3,) and end.dtype == np.float64
    scale = float(np.linalg.norm(lines, axis=1).sum())
    points, _ = ref_fk(lines, actions, order, angles)
    np.testing.assert_allclose(end, points[-1], rtol=0, atol=1e-12 * scale)
    pose = robot.fk(angles)
    np.testing.assert_allclose(end, pose.end, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(end, pose.positions[-1], rtol=0, atol=1e-13 * scale)


@settings(max_examples=60, deadline=None)
@given(st.one_of(robots(max_links=8).map(lambda c: c[0]), faced_robots()), st.data())
def test_end_effector_batch_is_every_end_effector(robot: tk.Robot, data: st.DataObject) -> None:
    b = data.draw(st.integers(0, 40))
    seed = data.draw(st.integers(0, 2**32 - 1))
    angles = np.random.default_rng(seed).uniform(-4, 4, (b, robot.n, 3))
    ends = robot.end_effector_batch(angles)
    assert ends.shape == (b, 3) and ends.dtype == np.float64
    # The same core walk as fk_batch: bit for bit its last link ends.
    np.testing.assert_array_equal(ends, robot.fk_batch(angles)[:, -1])
    for k in range(b):
        np.testing.assert_allclose(
            ends[k], robot.end_effector(angles[k]), rtol=0, atol=1e-13 * robot.total_length
        )
    # Any numeric dtype, any memory layout.
    np.testing.assert_array_equal(robot.end_effector_batch(np.asfortranarray(angles)), ends)
    np.testing.assert_array_equal(
        robot.end_effector_batch(angles.astype(np.float32)),
        robot.end_effector_batch(angles.astype(np.float32).astype(np.float64)),
    )


def test_large_batches_span_blocks_and_release_the_gil() -> None:
    robot = tk.Robot(lengths=np.linspace(0.5, 1.5, 6), actions=["inverse"] + ["direct"] * 5)
    angles = np.random.default_rng(1).uniform(-np.pi, np.pi, (300_000, 6, 3))
    ticks = []
    done = threading.Event()

    def tick() -> None:
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        t0 = time.perf_counter()
        ends = robot.end_effector_batch(angles)
        t1 = time.perf_counter()
    finally:
        done.set()
        thread.join()
    np.testing.assert_array_equal(ends, robot.fk_batch(angles)[:, -1])
    # The other thread ran while the batch was computed (it could not with the GIL held).
    assert any(t0 < t < t1 for t in ticks) or t1 - t0 < 0.005


@settings(max_examples=100, deadline=None)
@given(st.one_of(robots(max_links=10).map(lambda c: c[0]), faced_robots()), st.data())
def test_jacobian_matches_central_differences(robot: tk.Robot, data: st.DataObject) -> None:
    seed = data.draw(st.integers(0, 2**32 - 1))
    angles = np.random.default_rng(seed).uniform(-np.pi, np.pi, (robot.n, 3))
    j = robot.jacobian(angles)
    assert j.shape == (3, 3 * robot.n) and j.dtype == np.float64
    h = 1e-5
    # Central differences: truncation about h**2 * reach, rounding about eps * reach / h.
    np.testing.assert_allclose(
        j, central_differences(robot, angles, h), rtol=0, atol=1e-8 * robot.total_length
    )
    # The columns follow the row-major order of angles: J @ dq.ravel() is the first-order move.
    dq = np.random.default_rng(seed + 1).normal(size=(robot.n, 3))
    t = 1e-6
    move = (robot.end_effector(angles + t * dq) - robot.end_effector(angles - t * dq)) / (2 * t)
    np.testing.assert_allclose(j @ dq.ravel(), move, rtol=0, atol=1e-7 * robot.total_length)


def test_jacobian_of_the_straight_chain() -> None:
    # Six unit links straight up: tx of joint i swings the rest of the chain (6 - i long)
    # about x, so d p / d tx_i = (0, -(6 - i), 0); ty about y: (6 - i, 0, 0); tz: nothing.
    six = tk.Robot.paper_six_link(1.0)
    j = six.jacobian(np.zeros((6, 3))).reshape(3, 6, 3)
    rest = 6.0 - np.arange(6)
    np.testing.assert_allclose(j[:, :, 0], np.stack([0 * rest, -rest, 0 * rest]), atol=1e-15)
    np.testing.assert_allclose(j[:, :, 1], np.stack([rest, 0 * rest, 0 * rest]), atol=1e-15)
    np.testing.assert_allclose(j[:, :, 2], 0.0, atol=1e-15)
    # Other activation orders keep the column meaning (angle k of joint i).
    for order in ORDERS:
        robot = tk.Robot(lengths=[1.0, 2.0], actions=["direct", "inverse"], order=order)
        angles = np.array([[0.3, -0.2, 0.5], [0.1, 0.4, -0.6]])
        np.testing.assert_allclose(
            robot.jacobian(angles), central_differences(robot, angles, 1e-5), atol=1e-8
        )


BAD: list[tuple[Any, str]] = [
    (np.full((6, 3), np.nan), r"angles: value at index \(0, 0\) is not finite"),
    (np.pad(np.zeros((5, 3)), ((1, 0), (0, 0)), constant_values=np.inf), "angles.*not finite"),
    (np.zeros((5, 3)), r"angles: expected shape \(6, 3\) or \(18,\), got \(5, 3\)"),
    (np.zeros((6, 4)), "angles: expected shape"),
    (np.zeros(17), r"angles: expected shape \(6, 3\) or \(18,\), got \(17,\)"),
    (np.zeros((6, 3), dtype=np.complex128), "angles: expected a numeric"),
    (np.zeros((6, 3), dtype=bool), "angles: expected a numeric"),
    (np.full((6, 3), "0"), "angles: expected a numeric"),
    ([[0.0, 0.0]] * 6, "angles: expected shape"),
    ([[0.0, 0.0, 0.0]] * 5 + [[0.0, 0.0]], "angles"),
    ("angles", "angles"),
    (None, "angles"),
    (3.0, "angles: expected shape"),
]


@pytest.mark.parametrize(("angles", "message"), BAD)
def test_bad_angles_raise_value_error(angles: Any, message: str) -> None:
    six = tk.Robot.paper_six_link()
    with pytest.raises(ValueError, match=message):
        six.end_effector(angles)
    with pytest.raises(ValueError, match=message):
        six.jacobian(angles)


@pytest.mark.parametrize(
    ("angles", "message"),
    [
        (np.zeros((4, 5, 3)), r"angles: expected shape \(B, 6, 3\), got \(4, 5, 3\)"),
        (np.zeros((6, 3)), r"angles: expected shape \(B, 6, 3\)"),
        (np.zeros((2, 6, 3), dtype=np.complex64), "angles: expected a numeric"),
        (np.zeros((2, 6, 3), dtype=object), "angles: expected a numeric"),
        ("x", "angles"),
    ],
)
def test_bad_batches_raise_value_error(angles: Any, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        tk.Robot.paper_six_link().end_effector_batch(angles)


def test_a_bad_value_deep_in_a_large_batch_is_named_by_its_index() -> None:
    six = tk.Robot.paper_six_link()
    angles = np.zeros((20_000, 6, 3))
    angles[17_345, 4, 2] = np.nan
    with pytest.raises(ValueError, match=r"angles: value at index \(17345, 4, 2\) is not finite"):
        six.end_effector_batch(angles)
    angles[17_345, 4, 2] = -np.inf
    with pytest.raises(ValueError, match=r"\(17345, 4, 2\) is not finite \(-inf\)"):
        six.end_effector_batch(angles)

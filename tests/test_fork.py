"""A process forked after parallel calls (multiprocessing's "fork" start method, as dask and
joblib workers on Linux) runs the same calls, sequentially, with the same results."""

import multiprocessing
import sys

import numpy as np
import pytest

import trunk_kinematics as tk

pytestmark = pytest.mark.skipif(
    "fork" not in multiprocessing.get_all_start_methods(), reason="no fork start method"
)


def _robot() -> tk.Robot:
    return tk.Robot(lengths=[1.0] * 6, actions="direct")


def _work(_: int) -> list[np.ndarray]:
    """Every parallel entry point once; the arrays they return."""
    robot = _robot()
    goals = tk.helix(robot.total_length, 1000)
    start = np.zeros((6, 3))
    angles = np.random.default_rng(3).uniform(-1, 1, (20_000, 6, 3))
    batch = robot.solve_batch(goals, start)
    traj = robot.solve_trajectory(goals[:100], start)
    trajs = robot.solve_batch(goals.reshape(10, 100, 3), start)
    return [
        np.asarray(batch.angles),
        np.asarray(traj.angles),
        np.asarray(trajs.angles),
        np.asarray(robot.fk_batch(angles)),
        np.asarray(robot.workspace(20_000, seed=1)),
        np.asarray(robot.reachable(goals[:200])),
    ]


@pytest.mark.skipif(sys.platform == "darwin", reason="fork is unsafe on macOS")
def test_a_child_forked_after_parallel_calls_works() -> None:
    # The parent starts the thread pool first (every entry point, so every path).
    want = _work(0)
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(2) as pool:
        got = pool.map_async(_work, range(2)).get(timeout=120)
    for child in got:
        assert len(child) == len(want)
        for a, b in zip(child, want, strict=True):
            np.testing.assert_array_equal(a, b)

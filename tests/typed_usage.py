"""A small typed use of the public API, checked by mypy in CI (and run by pytest)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

import trunk_kinematics as tk


def end_effector(robot: tk.Robot, angles: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    pose: tk.Pose = robot.fk(angles)
    return pose.end


def one_step(robot: tk.Robot, goal_angles: npt.NDArray[np.float64]) -> tk.Step:
    target = robot.fk(goal_angles).projections
    return robot.correct(np.zeros((robot.n, 3)), target, policy="nearest")


def converged(sol: tk.Solution) -> bool:
    status: tk.Status = sol.status
    return status is tk.Status.CONVERGED


def test_typed_usage() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0], actions=["inverse", "direct"])
    angles = np.full((2, 3), 0.25)
    assert end_effector(robot, angles).shape == (3,)
    step = one_step(robot, angles)
    np.testing.assert_allclose(robot.fk(step.angles).end, end_effector(robot, angles), atol=1e-12)
    corrections: npt.NDArray[np.float64] = step.corrections
    sequences: npt.NDArray[np.uint8] = step.sequences
    local: npt.NDArray[np.float64] = step.local_rotations
    assert corrections.shape == (2, 2) and sequences.shape == (2,) and local.shape == (2, 3, 3)
    batch: npt.NDArray[np.float64] = robot.fk_batch(np.zeros((4, 2, 3)))
    assert batch.shape == (4, 3, 3)
    end: npt.NDArray[np.float64] = robot.end_effector(angles)
    ends: npt.NDArray[np.float64] = robot.end_effector_batch(np.zeros((4, 2, 3)))
    jacobian: npt.NDArray[np.float64] = robot.jacobian(angles)
    assert end.shape == (3,) and ends.shape == (4, 3) and jacobian.shape == (3, 6)
    bends: npt.NDArray[np.float64] = tk.bends(robot, np.zeros((4, 2, 3)))
    distances, nearness = tk.limit_margins(robot, angles)
    spheres = np.array([[0.0, 0.0, 1.0, 0.5]])
    table: npt.NDArray[np.float64] = tk.clearances(robot, angles, spheres)
    segments, per_obstacle = tk.nearest_clearances(robot, angles, spheres)
    assert bends.shape == (4, 2) and distances.shape == (2, 3) and nearness.shape == (2,)
    assert table.shape == (2, 1) and segments.shape == (2,) and per_obstacle.shape == (1,)
    path: npt.NDArray[np.float64] = tk.helix(robot.total_length, 10)
    traj: tk.Trajectory = robot.solve_trajectory(path, np.zeros((2, 3)), method="geometric")
    assert traj.angles.shape == (10, 2, 3)
    codes: npt.NDArray[np.uint8] = traj.status
    first: tk.Status = tk.Status(int(codes[0]))
    assert str(first) in tk.STATUS_NAMES
    sol = robot.solve(path[0], np.zeros((2, 3)), method="dls")
    assert converged(sol) == (sol.status == "converged")
    with pytest.raises(ValueError, match="method"):
        robot.solve(path[0], np.zeros((2, 3)), method="newton")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="policy"):
        robot.correct(angles, robot.fk(angles).projections, policy="best")  # type: ignore[arg-type]


def test_typed_feed_axis() -> None:
    robot = tk.Robot(lengths=[1.0, 1.0, 1.0], feed=(0.5, 3.0))
    travel: tuple[float, float] | None = robot.feed
    assert travel == (0.5, 3.0)
    angles = np.zeros((3, 3))
    pose: tk.Pose = robot.fk(angles, depth=1.0)
    end: npt.NDArray[np.float64] = robot.end_effector(angles, depth=1.0)
    ends: npt.NDArray[np.float64] = robot.fk_batch(np.zeros((2, 3, 3)), depths=[0.5, 3.0])
    assert pose.positions[0, 2] == -2.0 and end[2] == 1.0 and ends.shape == (2, 4, 3)
    tips: npt.NDArray[np.float64] = robot.end_effector_batch(np.zeros((2, 3, 3)), depths=[0.5, 3.0])
    assert tips[:, 2].tolist() == [0.5, 3.0]
    qpos: npt.NDArray[np.float64] = robot.mjcf_qpos(angles, "hinge", depths=1.0)
    assert qpos[0] == -2.0 and qpos.shape == (robot.mjcf_nq("hinge"),)
    s = np.linspace(0.0, 4.0, 50)
    path = np.stack([0 * s, 0 * s, s], axis=1)
    paths = np.stack([path, path])
    batch: tk.Trajectory = robot.follow_the_leader(paths, np.linspace(0.5, 3.0, 6))
    distances: npt.NDArray[np.float64] | None = batch.distances
    assert distances is not None and distances.shape == (2, 6, 3)

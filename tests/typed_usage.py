"""A small typed use of the public API, checked by mypy in CI (and run by pytest)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

import trunk_kinematics as tk


def end_effector(robot: tk.Robot, angles: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    pose: tk.Pose = robot.fk(angles)
    return pose.end


def one_step(robot: tk.Robot, goal_angles: npt.NDArray[np.float64]) -> tk.Step:
    target = robot.fk(goal_angles).projections
    return robot.correct(np.zeros((robot.n, 3)), target, policy="nearest")


def test_typed_usage() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0], actions=["inverse", "direct"])
    angles = np.full((2, 3), 0.25)
    assert end_effector(robot, angles).shape == (3,)
    step = one_step(robot, angles)
    np.testing.assert_allclose(robot.fk(step.angles).end, end_effector(robot, angles), atol=1e-12)
    batch: npt.NDArray[np.float64] = robot.fk_batch(np.zeros((4, 2, 3)))
    assert batch.shape == (4, 3, 3)
    path: npt.NDArray[np.float64] = tk.helix(robot.total_length, 10)
    traj: tk.Trajectory = robot.solve_trajectory(path, np.zeros((2, 3)))
    assert traj.angles.shape == (10, 2, 3)

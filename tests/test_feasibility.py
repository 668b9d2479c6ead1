"""What a real trunk needs of the default solver: continuous, bounded angles inside the limits.

Every measure is computed here from forward kinematics with numpy (ball turns from the local
rotations, bends from the link ends), independently of the solver.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import trunk_kinematics as tk


def local_rotations(robot: tk.Robot, angles: np.ndarray) -> np.ndarray:
    rg = np.array([robot.fk(a).rotations for a in angles])
    parent = np.concatenate([np.broadcast_to(np.eye(3), (len(angles), 1, 3, 3)), rg[:, :-1]], 1)
    return np.swapaxes(parent, -1, -2) @ rg


def ball_turns(robot: tk.Robot, angles: np.ndarray) -> np.ndarray:
    local = local_rotations(robot, angles)
    d = np.swapaxes(local[:-1], -1, -2) @ local[1:]
    return np.arccos(np.clip((np.trace(d, axis1=-2, axis2=-1) - 1) / 2, -1, 1))


def largest_bend(robot: tk.Robot, angles: np.ndarray) -> float:
    p = np.array([robot.fk(a).positions for a in angles])
    d = np.diff(p, axis=1)
    d /= np.linalg.norm(d, axis=2)[..., None]
    d = np.concatenate([np.broadcast_to([0.0, 0.0, 1.0], (len(d), 1, 3)), d], axis=1)
    return float(np.degrees(np.arccos(np.clip((d[:, 1:] * d[:, :-1]).sum(2), -1, 1))).max())


def circle(reach: float, steps: int, turns: int = 3) -> np.ndarray:
    s = np.linspace(0, 2 * np.pi * turns, steps)
    return np.stack(
        [0.25 * reach * np.cos(s), 0.25 * reach * np.sin(s), reach * (0.58 + 0.08 * np.sin(s / 7))],
        axis=1,
    )


ROBOTS = {
    "direct": tk.Robot(lengths=[1.0] * 6, actions="direct"),
    "inverse": tk.Robot(lengths=[1.0] * 6, actions="inverse"),
    "curved, mixed": tk.Robot(
        lines=[[0.1 * (-1) ** i, 0.05 * i, 1.0] for i in range(6)],
        actions=["inverse", "direct"] * 3,
    ),
    "order zyx": tk.Robot(lengths=[1.0] * 5, actions="direct", order="zyx"),
}


def solve_path(robot: tk.Robot, goals: np.ndarray, method: str = "geometric") -> tk.Trajectory:
    q0 = robot.solve(goals[0], np.zeros((robot.n, 3)), method=method).angles
    return robot.solve_trajectory(goals, q0, method=method)


@pytest.mark.parametrize("name", list(ROBOTS))
@pytest.mark.parametrize("path", ["helix", "circle"])
def test_trajectories_are_continuous_bounded_and_spread(name: str, path: str) -> None:
    robot = ROBOTS[name]
    reach = robot.total_length
    make = tk.helix if path == "helix" else circle
    coarse, fine = make(reach, 3000), make(reach, 6000)
    step = np.linalg.norm(np.diff(coarse, axis=0), axis=1).max() / reach
    a, b = solve_path(robot, coarse), solve_path(robot, fine)
    assert (a.status == 0).all() and (b.status == 0).all()
    turn_a, turn_b = ball_turns(robot, a.angles).max(), ball_turns(robot, b.angles).max()
    change_a = np.abs(np.diff(a.angles, axis=0)).max()
    change_b = np.abs(np.diff(b.angles, axis=0)).max()
    assert turn_a <= 25 * step and change_a <= 25 * step, (turn_a / step, change_a / step)
    # Continuous motion halves with the step; a jump would not.
    assert turn_b <= 0.7 * turn_a and change_b <= 0.7 * change_a
    assert np.abs(a.angles).max() <= 2 * np.pi
    dls = solve_path(robot, coarse, "dls")
    assert ball_turns(robot, a.angles).sum() <= 3 * ball_turns(robot, dls.angles).sum()
    assert largest_bend(robot, a.angles[::10]) <= largest_bend(robot, dls.angles[::10]) + 5


def limited(lo: float, hi: float, n: int = 6) -> tk.Robot:
    lims = np.zeros((n, 3, 2))
    lims[..., 0], lims[..., 1] = lo, hi
    return tk.Robot(lengths=[1.0] * n, actions="direct", angle_limits=lims)


def test_angle_limits_are_kept_and_never_reported_converged_when_broken() -> None:
    robot = limited(-0.6, 0.6)
    rng = np.random.default_rng(5)
    configurations = rng.uniform(-0.6, 0.6, (60, 6, 3))
    inside = 0
    for q in configurations:
        goal = robot.fk(q).end
        for method in ("geometric", "rm", "dls"):
            sol = robot.solve(goal, np.zeros((6, 3)), method=method)
            assert sol.status != "converged" or sol.within_limits, method
            if sol.status == "outside_limits":
                assert sol.error <= 1e-9 * robot.total_length and not sol.within_limits
            if method == "geometric":
                inside += sol.status == "converged"
                a = sol.angles
                if sol.within_limits:
                    assert ((a >= -0.6 - 1e-9) & (a <= 0.6 + 1e-9)).all()
    assert inside >= 59


def test_bend_cones_are_kept_by_the_default_method() -> None:
    robot = tk.Robot(lengths=[1.0] * 6, actions="direct", bend_limits=[0.4] * 6)
    goals = tk.helix(robot.total_length, 30)
    for method in ("geometric", "rm", "dls"):
        for g in goals:
            sol = robot.solve(g, np.zeros((6, 3)), method=method)
            assert sol.status != "converged" or sol.within_limits, method
            if sol.status == "converged":
                assert largest_bend(robot, sol.angles[None]) <= np.degrees(0.4) + 1e-6
    # A trajectory through in-cone shapes converges inside the cones.
    q = np.zeros((6, 3))
    q[:, 0], q[:, 1] = 0.2, -0.25
    path = np.array([robot.fk(q * t).end for t in np.linspace(0.2, 1.0, 300)])
    tr = solve_path(robot, path)
    assert (tr.status == 0).all()
    assert largest_bend(robot, tr.angles) <= np.degrees(0.4) + 1e-6


def test_the_correction_table_composes_to_the_new_rotations() -> None:
    # R_new = C R_old Rot(z, roll) for direct links, R_old C^T Rot(z, roll) for inverse ones,
    # with C = Ry(fy) Rx(fx) (S = 1) or Rx(fx) Ry(fy) (S = 2).
    def rx(a: float) -> np.ndarray:
        c, s = np.cos(a), np.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    def ry(a: float) -> np.ndarray:
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def rz(a: float) -> np.ndarray:
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    robot = tk.Robot(lengths=[1.0, 0.8, 1.2], actions=["inverse", "direct", "inverse"])
    start = np.array([[0.2, -0.1, 0.3], [0.1, 0.4, -0.2], [-0.3, 0.2, 0.1]])
    sol = robot.solve([0.8, -0.5, 2.0], start)
    assert sol.status == "converged" and sol.rolls.shape == (3,)
    old, new = local_rotations(robot, np.array([start, sol.angles]))
    rows = zip(sol.corrections, sol.sequences, sol.rolls, strict=True)
    for i, ((fx, fy), seq, roll) in enumerate(rows):
        c = ry(fy) @ rx(fx) if seq == 1 else rx(fx) @ ry(fy)
        composed = c @ old[i] if i == 1 else old[i] @ c.T  # link 2 direct, the others inverse
        np.testing.assert_allclose(composed @ rz(roll), new[i], atol=1e-9)
    # The paper's method carries the roll along: no roll of its own.
    paper = robot.solve([0.8, -0.5, 2.0], start, method="paper")
    assert (paper.rolls == 0).all()
    assert np.isnan(robot.solve([0.8, -0.5, 2.0], start, method="dls").rolls).all()
    tr = robot.solve_trajectory(tk.helix(robot.total_length, 5), start)
    assert tr.rolls.shape == (5, 3)
    assert "outside_limits" in tk.STATUS_NAMES


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(2, 7),
    seed=st.integers(0, 2**32 - 1),
    bound=st.floats(0.3, 1.2),
    inverse=st.booleans(),
)
def test_in_limit_goals_are_solved_inside_the_limits_or_say_so(
    n: int, seed: int, bound: float, inverse: bool
) -> None:
    rng = np.random.default_rng(seed)
    lims = np.zeros((n, 3, 2))
    lims[..., 0], lims[..., 1] = -bound, bound
    robot = tk.Robot(
        lengths=rng.uniform(0.5, 1.5, n),
        actions="inverse" if inverse else "direct",
        angle_limits=lims,
    )
    q = rng.uniform(-bound, bound, (n, 3))
    goal = robot.fk(q).end
    sol = robot.solve(goal, np.zeros((n, 3)))
    tol = 1e-9 * robot.total_length
    err = np.linalg.norm(robot.fk(sol.angles).end - goal)
    assert abs(err - sol.error) <= 1e-3 * tol + 1e-15
    inside = bool(((sol.angles >= -bound - 1e-9) & (sol.angles <= bound + 1e-9)).all())
    assert sol.within_limits == inside
    if sol.status == "converged":
        assert err <= tol and inside
    elif sol.status == "outside_limits":
        assert err <= tol and not inside
    else:
        assert sol.status in ("max_iter", "unreachable")

"""End-effector IK from Python: reach, constraints, honest status, baselines, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from reference import fk as ref_fk

import trunk_kinematics as tk


def chain(n: int, **kwargs: object) -> tk.Robot:
    actions = ["inverse"] + ["direct"] * (n - 1)
    return tk.Robot(lengths=np.ones(n), actions=actions, **kwargs)  # type: ignore[arg-type]


def ends(robot: tk.Robot, angles: np.ndarray) -> np.ndarray:
    lines = np.zeros((robot.n, 3))
    lines[:, 2] = robot.lengths
    return ref_fk(lines, robot.actions, robot.order, angles)[0]


@pytest.mark.parametrize("n", [2, 6, 24, 100])
def test_random_reachable_goals_converge(n: int) -> None:
    robot = chain(n)
    rng = np.random.default_rng(n)
    for _ in range(40 if n < 100 else 10):
        goal = robot.fk(rng.uniform(-np.pi, np.pi, (n, 3))).end
        sol = robot.solve(goal, rng.uniform(-np.pi, np.pi, (n, 3)))
        assert sol.status == "converged"
        err = np.linalg.norm(ends(robot, sol.angles)[-1] - goal)
        assert err <= 1e-9 * robot.total_length
        assert sol.error == pytest.approx(err, abs=1e-12 * n)
        assert sol.corrections.shape == (n, 2) and sol.sequences.shape == (n,)
        assert sol.sequences.dtype == np.uint8 and set(np.unique(sol.sequences)) <= {1, 2}


def test_goals_under_tension_take_a_few_newton_steps() -> None:
    """Near full reach and well off the base axis the least-bending chain is under tension;
    its Newton steps still land (no stall at the last digits, no fallback after the cap of
    sixty): a few iterations from the neutral start, on the goal by an independent FK. (A
    sweep, not a sample: about one goal in three hundred stalled.)"""
    rng = np.random.default_rng(1)
    for n in (4, 6, 8, 12):
        for k in range(300):
            lengths = np.ones(n) if k % 2 == 0 else rng.uniform(0.5, 1.5, n)
            robot = tk.Robot(lengths=lengths)
            a, azimuth = np.radians(rng.uniform(20.0, 80.0)), rng.uniform(-np.pi, np.pi)
            direction = np.array(
                [np.sin(a) * np.cos(azimuth), np.sin(a) * np.sin(azimuth), np.cos(a)]
            )
            goal = direction * rng.uniform(0.85, 0.99) * robot.total_length
            sol = robot.solve(goal)
            assert sol.status == "converged" and sol.iterations <= 8, (n, k, goal, sol.iterations)
            lines = np.zeros((n, 3))
            lines[:, 2] = lengths
            end = ref_fk(lines, robot.actions, robot.order, np.asarray(sol.angles))[0][-1]
            assert np.linalg.norm(end - goal) <= 1e-9 * robot.total_length


def test_bend_limits_hold() -> None:
    n = 8
    limit = 0.5
    robot = chain(n, bend_limits=np.full(n, limit))
    rng = np.random.default_rng(1)
    converged = 0
    for _ in range(30):
        # Goals reachable under the limits: FK of gently bent configurations.
        goal = robot.fk(rng.uniform(-0.15, 0.15, (n, 3))).end
        sol = robot.solve(goal, np.zeros((n, 3)))
        pts = ends(robot, sol.angles)
        dirs = np.diff(pts, axis=0)
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        prev = np.vstack([[0, 0, 1.0], dirs[:-1]])
        bends = np.arccos(np.clip((prev * dirs).sum(axis=1), -1, 1))
        assert bends.max() <= limit + 1e-9
        assert sol.within_limits
        converged += sol.status == "converged"
    assert converged >= 27


def segment_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    ab = b - a
    t = np.clip(np.dot(c - a, ab) / np.dot(ab, ab), 0, 1)
    return float(np.linalg.norm(a + t * ab - c))


def test_obstacles_are_avoided_or_reported() -> None:
    n = 6
    robot = chain(n)
    obstacles = np.array([[0.0, 0.0, 2.5, 0.6], [1.5, 0.0, 4.0, 0.4]])
    rng = np.random.default_rng(2)
    seen = {tk.Status.CONVERGED: 0, tk.Status.BLOCKED: 0}
    for _ in range(30):
        goal = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(2.5, 4.5)])
        if min(np.linalg.norm(goal - o[:3]) - o[3] for o in obstacles) < 0.1:
            continue
        sol = robot.solve(goal, np.zeros((n, 3)) + 0.1, obstacles=obstacles)
        pts = ends(robot, sol.angles)
        clear = all(
            segment_distance(pts[i], pts[i + 1], o[:3]) >= o[3] - 1e-9
            for i in range(n)
            for o in obstacles
        )
        if sol.status is tk.Status.CONVERGED:
            assert clear
            assert np.linalg.norm(pts[-1] - goal) <= 1e-9 * n
        if not clear:
            assert sol.status is tk.Status.BLOCKED
        seen[sol.status] = seen.get(sol.status, 0) + 1
    assert seen[tk.Status.CONVERGED] >= 15


def test_unreachable_straight_out_is_the_closest_boundary_point() -> None:
    robot = chain(6)
    rng = np.random.default_rng(3)
    for _ in range(10):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        goal = 2 * robot.total_length * u
        sol = robot.solve(goal, rng.uniform(-1, 1, (6, 3)))
        assert sol.status == "unreachable"
        end = ends(robot, sol.angles)[-1]
        np.testing.assert_allclose(end, robot.total_length * u, atol=1e-9)
        assert sol.error == pytest.approx(robot.total_length, rel=1e-9)


def test_direction_goal() -> None:
    robot = chain(6)
    goal = np.array([1.0, 2.0, 3.0])
    direction = np.array([0.0, 1.0, 1.0])
    sol = robot.solve(goal, np.zeros((6, 3)), direction=direction)
    assert sol.status == "converged"
    pts = ends(robot, sol.angles)
    last = pts[-1] - pts[-2]
    np.testing.assert_allclose(last / np.linalg.norm(last), direction / np.sqrt(2), atol=1e-9)
    np.testing.assert_allclose(pts[-1], goal, atol=1e-9)


@pytest.mark.parametrize("method", ["rm", "dls"])
def test_baselines_converge_or_say_so(method: str) -> None:
    robot = chain(6)
    rng = np.random.default_rng(4)
    converged = 0
    for _ in range(20):
        goal = robot.fk(rng.uniform(-1, 1, (6, 3))).end
        sol = robot.solve(goal, rng.uniform(-1, 1, (6, 3)), method=method)
        err = np.linalg.norm(ends(robot, sol.angles)[-1] - goal)
        if sol.status == "converged":
            assert err <= 1e-9 * robot.total_length
            converged += 1
        else:
            assert err > 1e-9 * robot.total_length
        assert np.isnan(sol.corrections).all() and sol.corrections.shape == (6, 2)
        assert (sol.sequences == 0).all() and sol.sequences.shape == (6,)
    assert converged >= 18


def test_never_a_false_converged_beyond_reach() -> None:
    robot = chain(3)
    for method in ["geometric", "rm", "dls"]:
        sol = robot.solve([0.0, 0.0, 3.5], np.full((3, 3), 0.2), method=method)
        assert sol.status != "converged"
        assert sol.error >= 0.5 - 1e-9


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"goal": [1.0, 2.0]}, "goal"),
        ({"goal": [np.nan, 0, 0]}, "goal.*not finite"),
        ({"angles0": np.zeros((5, 3))}, "angles0"),
        ({"method": "newton"}, "method"),
        ({"direction": [0.0, 0.0, 0.0]}, "direction"),
        ({"direction": [1.0, np.inf, 0.0]}, "direction"),
        ({"obstacles": [[0, 0, 1.0]]}, "obstacles"),
        ({"obstacles": [[0, 0, 1.0, -0.5]]}, "radius"),
        ({"tol": 0.0}, "tol"),
        ({"tol": -1.0}, "tol"),
        ({"tol": float("nan")}, "tol"),
    ],
)
def test_bad_input_raises_value_error(kwargs: dict[str, object], message: str) -> None:
    robot = chain(6)
    args: dict[str, object] = {"goal": [1.0, 1.0, 3.0], "angles0": np.zeros((6, 3))}
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        robot.solve(**args)  # type: ignore[arg-type]


def test_negative_max_iter_is_rejected() -> None:
    with pytest.raises((ValueError, OverflowError)):
        chain(2).solve([0, 0, 1.0], np.zeros((2, 3)), max_iter=-1)


@pytest.mark.parametrize("constrained", [False, True])
def test_a_solutions_table_is_the_trajectorys_first_row(constrained: bool) -> None:
    """A solution's correction table, sequences and rolls (computed when first read) are those
    of a one-step trajectory from the same start, bit for bit, and reading them twice gives the
    same arrays."""
    rng = np.random.default_rng(3)
    limits = np.tile([[-0.6, 0.3], [-0.2, 0.8], [-0.4, 0.4]], (6, 1, 1)) if constrained else None
    robot = tk.Robot(lengths=np.ones(6), actions=["inverse", "direct"] * 3, angle_limits=limits)
    for _ in range(5):
        start = rng.uniform(-0.2, 0.2, (6, 3))
        goal = robot.end_effector(rng.uniform(-0.2, 0.2, (6, 3)))
        sol = robot.solve(goal, start)
        traj = robot.solve_trajectory(goal[None], start)
        np.testing.assert_array_equal(sol.angles, traj.angles[0])
        for name in ("corrections", "sequences", "rolls"):
            first = getattr(sol, name)
            np.testing.assert_array_equal(first, getattr(traj, name)[0])
            np.testing.assert_array_equal(first, getattr(sol, name))
        assert np.isfinite(sol.corrections).all() and set(sol.sequences) <= {1, 2}

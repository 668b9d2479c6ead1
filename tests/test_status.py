"""``tk.Status``: one status type for solutions and trajectories, the core's codes and names."""

from __future__ import annotations

import doctest
import pickle

import numpy as np
import pytest

import trunk_kinematics as tk
import trunk_kinematics._status

NAMES = ["converged", "unreachable", "max_iter", "blocked", "outside_limits"]


def test_codes_and_names_are_the_cores() -> None:
    assert tk.STATUS_NAMES == NAMES
    assert [int(s) for s in tk.Status] == list(range(len(NAMES)))
    assert [str(s) for s in tk.Status] == tk.STATUS_NAMES
    for code, name in enumerate(tk.STATUS_NAMES):
        s = tk.Status(code)
        assert s.name == name.upper() and s.value == code
        assert tk.Status(name) is s and tk.Status[name.upper()] is s
        assert str(s) == name and f"{s}" == name and f"{s:>16}" == f"{name:>16}"
        assert repr(s) == f"<Status.{name.upper()}: {code}>"


def test_comparisons() -> None:
    c = tk.Status.CONVERGED
    assert isinstance(c, int) and c == 0 and 0 == c and c != 1
    assert c == "converged" and "converged" == c
    assert not (c != "converged") and c != "unreachable" and c != "CONVERGED"
    assert c != tk.Status.UNREACHABLE and tk.Status.BLOCKED > c
    assert c != 0.5 and c != None  # noqa: E711
    # The hash is the code's, as for every IntEnum: sets and dict keys hold members or codes.
    assert hash(c) == hash(0)
    assert {c: "a"}[0] == "a" and 0 in {c} and tk.Status.MAX_ITER in {2}
    # A whole array of codes compares with a member, element by element.
    codes = np.array([0, 1, 0, 4], dtype=np.uint8)
    np.testing.assert_array_equal(codes == c, [True, False, True, False])
    np.testing.assert_array_equal(c == codes, [True, False, True, False])
    np.testing.assert_array_equal(codes != c, [False, True, False, True])


def test_unknown_codes_and_names_raise_value_error() -> None:
    for bad in (5, -1, "Converged", "", 0.5, None):
        with pytest.raises(ValueError):
            tk.Status(bad)


def test_pickle_and_docstring() -> None:
    for s in tk.Status:
        assert pickle.loads(pickle.dumps(s)) is s
    assert doctest.testmod(trunk_kinematics._status).failed == 0
    assert tk.Status.__doc__ and "CONVERGED" in tk.Status.__doc__


def chain(n: int = 6, **kwargs: object) -> tk.Robot:
    actions = ["inverse"] + ["direct"] * (n - 1)
    return tk.Robot(lengths=np.ones(n), actions=actions, **kwargs)  # type: ignore[arg-type]


def solutions() -> dict[str, tk.Solution]:
    """One solve ending in each status."""
    robot = chain()
    start = np.zeros((6, 3))
    limits = np.zeros((6, 3, 2))
    limits[..., 0], limits[..., 1] = -0.3, 0.3
    limited = chain(angle_limits=limits)
    # A sphere about the base: the first link enters it whatever the answer.
    obstacles = np.array([[0.0, 0.0, 0.0, 0.5]])
    return {
        "converged": robot.solve([1.0, 1.0, 3.0], start),
        "unreachable": robot.solve([0.0, 0.0, 10.0], start),
        "max_iter": robot.solve([3.0, 1.0, 2.0], start, method="dls", max_iter=1),
        "blocked": robot.solve([1.0, 1.0, 3.0], start + 0.1, obstacles=obstacles),
        "outside_limits": limited.solve([3.0, 1.0, 2.0], start),
    }


def test_every_solution_status_is_a_status_member() -> None:
    for name, sol in solutions().items():
        assert type(sol.status) is tk.Status
        assert sol.status is tk.Status(name)
        assert str(sol.status) == name and sol.status == name
        assert repr(sol).startswith(f'Solution(status="{name}"')


def test_trajectory_codes_are_the_solutions_statuses() -> None:
    robot = chain()
    goals = tk.helix(6.0, 20)
    goals[7] = [0.0, 0.0, 10.0]  # out of reach
    traj = robot.solve_trajectory(goals, np.zeros((6, 3)))
    assert traj.status.dtype == np.uint8
    assert traj.status_names == tk.STATUS_NAMES
    prev = np.zeros((6, 3))
    for k, goal in enumerate(goals):
        sol = robot.solve(goal, prev)
        assert tk.Status(traj.status[k]) is sol.status
        assert traj.status_names[traj.status[k]] == str(sol.status)
        prev = sol.angles
    assert tk.Status(traj.status[7]) is tk.Status.UNREACHABLE
    np.testing.assert_array_equal(traj.status == tk.Status.CONVERGED, np.arange(20) != 7)
    batch = robot.solve_batch(goals, np.zeros((6, 3)), method="dls", max_iter=1)
    for k, goal in enumerate(goals):
        sol = robot.solve(goal, np.zeros((6, 3)), method="dls", max_iter=1)
        assert tk.Status(batch.status[k]) is sol.status

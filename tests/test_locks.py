"""Locked angles from Python: 2-DOF actuators, ``locks`` and braked joints, their getters,
their errors, and their round trip through robot files."""

from __future__ import annotations

import math
import pickle
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import trunk_kinematics as tk

ROBOTS = Path(__file__).resolve().parent.parent / "robots"
INF = math.inf


def test_two_dof_locks_the_last_axis_of_the_order() -> None:
    robot = tk.Robot(lengths=[1.0] * 3, two_dof=True)
    assert robot.two_dof_axis == "z"
    assert robot.locked.tolist() == [[False, False, True]] * 3
    assert robot.dofs.tolist() == [2, 2, 2] and robot.dofs.dtype == np.int64
    assert robot.angle_limits[0].tolist() == [[-INF, INF], [-INF, INF], [0.0, 0.0]]
    assert "dofs=[2, 2, 2]" in repr(robot)
    zyx = tk.Robot(lengths=[1.0] * 2, order="zyx", two_dof=[False, True])
    assert zyx.two_dof_axis == "x"
    assert zyx.locked.tolist() == [[False] * 3, [True, False, False]]
    assert tk.Robot(lengths=[1.0], two_dof=False) == tk.Robot(lengths=[1.0])
    assert tk.Robot(lengths=[1.0, 1.0], two_dof=np.array([True, False])).dofs.tolist() == [2, 3]
    assert "dofs" not in repr(tk.Robot(lengths=[1.0]))


def test_locks_brakes_and_the_getters() -> None:
    robot = tk.Robot(
        lengths=[1.0] * 4,
        angle_limits=np.tile([-0.8, 0.8], (4, 3, 1)),
        bend_limits=[0.5, 1.0, 1.5, 2.0],
        two_dof=[True, False, False, False],
        locks={1: {"x": 0.25, "y": -0.5}},
        brakes={3: (0.1, 0.2, 0.3)},
    )
    assert robot.locked.tolist() == [
        [False, False, True],
        [True, True, False],
        [False, False, False],
        [True, True, True],
    ]
    np.testing.assert_array_equal(
        robot.lock_values, [[0, 0, 0], [0.25, -0.5, 0], [0, 0, 0], [0.1, 0.2, 0.3]]
    )
    assert robot.braked.tolist() == [False, False, False, True]
    assert robot.dofs.tolist() == [2, 1, 3, 0]
    assert robot.angle_limits.shape == (4, 3, 2)
    assert robot.angle_limits[1].tolist() == [[0.25, 0.25], [-0.5, -0.5], [-0.8, 0.8]]
    assert robot.bend_limits.tolist() == [0.5, 1.0, 1.5, 2.0]
    assert np.isnan(tk.Robot(lengths=[1.0, 1.0]).bend_limits).all()
    assert (tk.Robot(lengths=[1.0]).angle_limits == [[-INF, INF]] * 3).all()
    # A lock is an angle range with lower == upper: the same robot either way.
    limits = np.array(robot.angle_limits)
    same = tk.Robot(lengths=[1.0] * 4, angle_limits=limits, bend_limits=robot.bend_limits)
    assert same == robot
    text = robot.to_toml()
    assert "dof = 2" in text and "brake = [0.1, 0.2, 0.3]" in text and "[links.lock]" in text
    assert tk.Robot.from_json(robot.to_json()) == robot
    assert pickle.loads(pickle.dumps(robot)) == robot


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"locks": {0: {"w": 0.0}}}, 'locks[0]: unknown axis "w"'),
        ({"locks": {0: {"xy": 0.0}}}, "unknown axis"),
        ({"locks": {2: {"x": 0.0}}}, "locks: link index 2 is out of range for 2 links"),
        ({"locks": {-1: {"x": 0.0}}}, "link index -1 is out of range"),
        ({"locks": {0.5: {"x": 0.0}}}, "locks: expected integer link indices"),
        ({"locks": {True: {"x": 0.0}}}, "expected integer link indices"),
        ({"locks": [0.0]}, "locks: expected a mapping"),
        ({"locks": {0: 0.0}}, "locks[0]: expected a mapping"),
        ({"locks": {0: {"x": "0"}}}, "expected a number"),
        (
            {"locks": {0: {"x": math.nan}}},
            "link 1: tx is locked at NaN: a lock value must be finite",
        ),
        ({"locks": {1: {"z": math.inf}}}, "link 2: tz is locked at inf"),
        (
            {"locks": {0: {"y": 1.0}}},
            "link 1: ty is locked at 1, outside its angle_limits [-0.8, 0.8]",
        ),
        ({"brakes": {0: (0.0, 0.0)}}, "brakes[0]"),
        ({"brakes": {0: (0.0, 0.0, 0.0, 0.0)}}, "brakes[0]"),
        ({"brakes": {0: (0.0, math.nan, 0.0)}}, "brakes[0]"),
        ({"brakes": {5: (0.0, 0.0, 0.0)}}, "brakes: link index 5 is out of range"),
        ({"brakes": {1: (0.0, 0.9, 0.0)}}, "link 2: ty is locked at 0.9, outside"),
        ({"two_dof": [True]}, "two_dof: expected 2 entries"),
        ({"two_dof": "yes"}, "two_dof: expected a bool or a sequence of 2 bools"),
        ({"two_dof": 1}, "two_dof: expected a bool"),
        # A later lock must agree with an earlier one.
        ({"two_dof": True, "locks": {0: {"z": 0.1}}}, "tz is locked at 0.1, outside"),
        ({"locks": {0: {"x": 0.1}}, "brakes": {0: (0.2, 0.0, 0.0)}}, "tx is locked at 0.2"),
    ],
)
def test_bad_locks_raise_value_error(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError) as err:
        tk.Robot(lengths=[1.0, 1.0], angle_limits=np.tile([-0.8, 0.8], (2, 3, 1)), **kwargs)
    assert message in str(err.value)


def test_agreeing_locks_are_accepted() -> None:
    robot = tk.Robot(
        lengths=[1.0], two_dof=True, locks={0: {"z": 0.0}}, brakes={0: (0.1, 0.2, 0.0)}
    )
    assert robot.braked.tolist() == [True]


def test_fk_of_a_braked_joint_is_fk_of_its_angles() -> None:
    brake = (0.3, -0.2, 0.1)
    robot = tk.Robot(lengths=[1.0, 2.0, 1.5], brakes={1: brake})
    free = tk.Robot(lengths=[1.0, 2.0, 1.5])
    angles = np.array([[0.1, 0.2, 0.0], brake, [-0.4, 0.0, 0.2]])
    np.testing.assert_array_equal(robot.fk(angles).positions, free.fk(angles).positions)


def test_shipped_files_with_locks() -> None:
    two_dof = tk.Robot.load(ROBOTS / "two_dof.toml")
    assert two_dof.n == 8 and two_dof.dofs.tolist() == [2] * 8
    assert (two_dof.angle_limits[:, :2] == [-0.8, 0.8]).all()
    braked = tk.Robot.load(ROBOTS / "braked.toml")
    assert braked.braked.tolist() == [False] * 3 + [True] + [False] * 4
    assert braked.lock_values[3].tolist() == [0.3, 0.0, 0.0]


angle = st.floats(-3.0, 3.0, allow_nan=False)


@st.composite
def locked_robots(draw: st.DrawFn) -> dict[str, Any]:
    """Constructor arguments of a robot with random limits, 2-DOF actuators, locks, brakes."""
    n = draw(st.integers(1, 6))
    kwargs: dict[str, Any] = {
        "lengths": [1.0] * n,
        "order": draw(st.sampled_from(["xyz", "zyx", "yxz"])),
    }
    if draw(st.booleans()):
        kwargs["angle_limits"] = np.tile([-4.0, 4.0], (n, 3, 1))
    kwargs["two_dof"] = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    index = st.integers(0, n - 1)
    kwargs["locks"] = draw(
        st.dictionaries(index, st.dictionaries(st.sampled_from("xyz"), angle, max_size=3))
    )
    kwargs["brakes"] = draw(st.dictionaries(index, st.tuples(angle, angle, angle)))
    return kwargs


@settings(max_examples=60, deadline=None)
@given(locked_robots(), st.sampled_from([".toml", ".json"]))
def test_locks_round_trip_through_files(kwargs: dict[str, Any], suffix: str) -> None:
    try:
        robot = tk.Robot(**kwargs)
    except ValueError as err:
        # Only locks that disagree: a later lock of an angle already locked at another value.
        assert "outside its angle_limits" in str(err)
        return
    n = robot.n
    locked = np.zeros((n, 3), dtype=bool)
    values = np.zeros((n, 3))
    last = "xyz".index(kwargs["order"][2])
    for i, flag in enumerate(kwargs["two_dof"]):
        if flag:
            locked[i, last] = True
    for i, axes in kwargs["locks"].items():
        for axis, v in axes.items():
            locked[i, "xyz".index(axis)], values[i, "xyz".index(axis)] = True, v
    for i, brake in kwargs["brakes"].items():
        locked[i], values[i] = True, brake
    np.testing.assert_array_equal(robot.locked, locked)
    np.testing.assert_array_equal(robot.lock_values, values)
    np.testing.assert_array_equal(robot.braked, locked.all(axis=1))
    np.testing.assert_array_equal(robot.dofs, 3 - locked.sum(axis=1))
    lims = robot.angle_limits
    np.testing.assert_array_equal(lims[locked][:, 0], values[locked])
    np.testing.assert_array_equal(lims[locked][:, 1], values[locked])
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"robot{suffix}"
        robot.save(path)
        again = tk.Robot.load(path)
    assert again == robot
    np.testing.assert_array_equal(again.locked, robot.locked)
    np.testing.assert_array_equal(again.lock_values, robot.lock_values)

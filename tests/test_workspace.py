"""Workspace sampling and reachability from Python: shapes, determinism, agreement with solve,
limits, pictures, bad input."""

from __future__ import annotations

import io
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from reference import fk as ref_fk

import trunk_kinematics as tk

PAPER = tk.Robot.paper_six_link(1.0)


def limited() -> tk.Robot:
    return tk.Robot(
        lengths=[1.0, 0.7, 1.2],
        actions=["inverse", "direct", "direct"],
        bend_limits=[np.pi, 0.6, 1.0],
        angle_limits=[[[-0.5, 0.5], [0.0, 0.3], [-1.0, 1.0]]] + [[[-np.pi, np.pi]] * 3] * 2,
    )


def test_shapes_and_seed_determinism() -> None:
    ends = PAPER.workspace(3000, seed=11)
    assert ends.shape == (3000, 3) and ends.dtype == np.float64
    links = PAPER.workspace(3000, seed=11, links=True)
    assert links.shape == (3000, 7, 3)
    np.testing.assert_array_equal(links[:, -1], ends)  # the same samples
    np.testing.assert_array_equal(links[:, 0], 0.0)
    np.testing.assert_array_equal(PAPER.workspace(3000, seed=11), ends)
    assert not np.array_equal(PAPER.workspace(3000, seed=12), ends)
    np.testing.assert_array_equal(PAPER.workspace(3000), PAPER.workspace(3000, seed=0))
    np.testing.assert_array_equal(PAPER.workspace(100, seed=11), ends[:100])  # a prefix


def test_samples_lie_in_the_reach_sphere_with_exact_link_lengths() -> None:
    links = PAPER.workspace(2000, seed=3, links=True)
    assert (np.linalg.norm(links[:, -1], axis=1) <= PAPER.total_length * (1 + 1e-12)).all()
    lengths = np.linalg.norm(np.diff(links, axis=1), axis=2)
    np.testing.assert_allclose(lengths, 1.0, atol=1e-12)
    # Spread over the whole sphere: every octant is visited.
    octants = {tuple(row) for row in (links[:, -1] > 0)}
    assert len(octants) == 8


def test_bend_limits_are_respected() -> None:
    robot = limited()
    links = robot.workspace(4000, seed=5, links=True)
    d = np.diff(links, axis=1)
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    previous = np.concatenate([np.broadcast_to([0.0, 0.0, 1.0], (len(d), 1, 3)), d[:, :-1]], 1)
    bends = np.arccos(np.clip((d * previous).sum(axis=2), -1.0, 1.0))
    assert (bends[:, 1] <= 0.6 + 1e-12).all() and (bends[:, 2] <= 1.0 + 1e-12).all()
    assert bends[:, 1].max() > 0.55  # the limit is reached, not just respected
    # Link 1 has angle limits |tx| <= 0.5, ty in [0, 0.3]: it bends at most 0.577 rad.
    assert bends[:, 0].max() <= 0.58


def test_reachable_agrees_with_solve_from_the_neutral_start() -> None:
    rng = np.random.default_rng(2)
    goals = np.concatenate([rng.uniform(-7.0, 7.0, (30, 3)), PAPER.workspace(20, seed=1)])
    ok = PAPER.reachable(goals)
    assert ok.shape == (50,) and ok.dtype == np.bool_
    for goal, verdict in zip(goals, ok, strict=True):
        sol = PAPER.solve(goal, np.zeros((6, 3)))
        assert verdict == (sol.status == "converged")
    assert ok[30:].all()  # sampled ends are reachable
    assert not ok[np.linalg.norm(goals, axis=1) > 6.0 + 1e-6].any()
    assert PAPER.reachable(np.zeros((0, 3))).shape == (0,)


def test_reachable_options() -> None:
    goal = [[1.5, -2.0, 3.0]]
    assert PAPER.reachable(goal).tolist() == [True]
    assert PAPER.reachable(goal, max_iter=0).dtype == np.bool_
    # A goal inside an obstacle cannot be reached.
    assert PAPER.reachable(goal, obstacles=[[1.5, -2.0, 3.0, 0.3]]).tolist() == [False]
    assert PAPER.reachable(goal, tol=1e-3).tolist() == [True]


def test_workspace_is_fk_of_uniform_angles_reference() -> None:
    # Statistical check against numpy: the mean squared reach of uniform angles.
    ends = PAPER.workspace(20000, seed=4)
    rng = np.random.default_rng(0)
    lines = np.zeros((6, 3))
    lines[:, 2] = 1.0
    ref = np.array(
        [
            ref_fk(lines, PAPER.actions, PAPER.order, rng.uniform(-np.pi, np.pi, (6, 3)))[0][-1]
            for _ in range(2000)
        ]
    )
    got = (np.linalg.norm(ends, axis=1) ** 2).mean()
    want = (np.linalg.norm(ref, axis=1) ** 2).mean()
    assert got == pytest.approx(want, rel=0.08)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"samples": 0}, "samples: expected a positive integer"),
        ({"samples": -5}, "samples: expected a positive integer"),
        ({"samples": 10**12}, "samples: expected a positive integer of at most"),
        ({"samples": 2.5}, "samples: expected a positive integer"),
        ({"samples": True}, "samples: expected a positive integer"),
        ({"samples": "10"}, "samples: expected a positive integer"),
        ({"samples": 20_000_000, "links": True}, "exceed the limit"),
        ({"samples": 10, "seed": -1}, r"seed: expected an integer in \[0, 2\*\*64\)"),
        ({"samples": 10, "seed": 2**64}, "seed: expected an integer"),
        ({"samples": 10, "seed": 1.5}, "seed: expected an integer"),
    ],
)
def test_workspace_rejects_bad_input(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        PAPER.workspace(**kwargs)


def test_workspace_rejects_a_bend_limit_too_tight_to_sample() -> None:
    tight = tk.Robot(lengths=[1.0, 1.0], bend_limits=[np.pi, 0.0])
    with pytest.raises(ValueError, match="link 2: bend limit 0 is too tight to sample"):
        tight.workspace(10)


@pytest.mark.parametrize(
    ("goals", "kwargs", "message"),
    [
        ([1.0, 2.0, 3.0], {}, r"goals: expected shape \(B, 3\)"),
        ([[1.0, 2.0]], {}, r"goals: expected shape \(B, 3\)"),
        ([[np.nan, 0.0, 1.0]], {}, r"goals: value at index \(0, 0\) is not finite"),
        ([["a", "b", "c"]], {}, "goals: expected a numeric"),
        ([[1.0, 2.0, 3.0]], {"tol": -1.0}, "tol: must be positive"),
        ([[1.0, 2.0, 3.0]], {"tol": float("nan")}, "tol: must be positive"),
        ([[1.0, 2.0, 3.0]], {"max_iter": -1}, "max_iter: expected a non-negative integer"),
        ([[1.0, 2.0, 3.0]], {"obstacles": [[0.0, 0.0, 1.0]]}, r"obstacles: expected \(k, 4\)"),
        ([[1.0, 2.0, 3.0]], {"obstacles": [[0.0, 0.0, 1.0, -1.0]]}, "radius must be non-neg"),
    ],
)
def test_reachable_rejects_bad_input(goals: Any, kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        PAPER.reachable(goals, **kwargs)


# --- plot_workspace -----------------------------------------------------------------------


@pytest.fixture
def plt() -> Iterator[Any]:
    matplotlib: Any = pytest.importorskip("matplotlib", reason="matplotlib not installed")
    matplotlib.use("Agg")
    pyplot: Any = pytest.importorskip("matplotlib.pyplot")
    yield pyplot
    pyplot.close("all")


def grey_png(ax: Any) -> np.ndarray:
    image: Any = pytest.importorskip("PIL.Image", reason="pillow not installed")
    buffer = io.BytesIO()
    ax.figure.savefig(buffer, format="png", dpi=60)
    return np.asarray(image.open(io.BytesIO(buffer.getvalue())).convert("L"), dtype=np.float64)


def test_plot_workspace_cloud_renders(plt: Any) -> None:
    ax: Any = tk.plot_workspace(PAPER, samples=3000, seed=1)
    assert ax.name == "3d"
    assert grey_png(ax).std() > 10.0
    (cloud,) = [c for c in ax.collections if len(c.get_offsets()) == 3000]
    low = np.array([ax.get_xlim()[0], ax.get_ylim()[0], ax.get_zlim()[0]])
    high = np.array([ax.get_xlim()[1], ax.get_ylim()[1], ax.get_zlim()[1]])
    ends = PAPER.workspace(3000, seed=1)
    assert ((ends >= low) & (ends <= high)).all()
    given = plt.figure().add_subplot(projection="3d")
    assert tk.plot_workspace(PAPER, samples=100, ax=given) is given


def test_plot_workspace_has_a_title_a_legend_and_axis_units(plt: Any) -> None:
    robot = tk.Robot(lengths=[1.0] * 3, name="three", units="cm")
    cloud: Any = tk.plot_workspace(robot, samples=500, seed=3)
    assert cloud.get_title() == "workspace of the three (3 links): 500 sampled end effectors"
    assert (cloud.get_xlabel(), cloud.get_ylabel(), cloud.get_zlabel()) == (
        "x (cm)",
        "y (cm)",
        "z (cm)",
    )
    labels = [t.get_text() for t in cloud.get_legend().get_texts()]
    assert "sampled end effectors" in labels and "base frame z" in labels
    flat: Any = tk.plot_workspace(robot, samples=2000, seed=3, kind="slice", plane="yz")
    assert flat.get_title().startswith("workspace of the three (3 links)\nslice |x - 0| <= ")
    assert (flat.get_xlabel(), flat.get_ylabel()) == ("y (cm)", "z (cm)")
    labels = [t.get_text() for t in flat.get_legend().get_texts()]
    assert labels == ["end effectors in the slice", "base"]


@pytest.mark.parametrize("plane", ["xy", "xz", "yz"])
def test_plot_workspace_slice_renders(plt: Any, plane: str) -> None:
    ax: Any = tk.plot_workspace(PAPER, samples=5000, seed=2, kind="slice", plane=plane)
    assert ax.name != "3d"
    assert grey_png(ax).std() > 10.0
    assert ax.get_xlabel() == plane[0] and ax.get_ylabel() == plane[1]
    given = plt.figure().add_subplot()
    assert tk.plot_workspace(PAPER, 500, kind="slice", ax=given, thickness=1.0) is given


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"robot": "six"}, "robot: expected a trunk_kinematics.Robot"),
        ({"samples": 0}, "samples: expected a positive integer"),
        ({"samples": 1.5}, "samples: expected a positive integer"),
        ({"seed": -1}, "seed: expected an integer"),
        ({"kind": "surface"}, 'kind: expected "cloud" or "slice"'),
        ({"kind": "slice", "plane": "xx"}, 'plane: expected "xy", "xz" or "yz"'),
        ({"kind": "slice", "thickness": 0.0}, "thickness: expected a positive number"),
        ({"kind": "slice", "thickness": float("inf")}, "thickness: expected a positive"),
        ({"kind": "slice", "offset": float("nan")}, "offset: expected a finite number"),
        ({"kind": "slice", "bins": 0}, "bins: expected a positive integer"),
        ({"kind": "slice", "offset": 100.0}, "no sample within"),
    ],
)
def test_plot_workspace_rejects_bad_input(plt: Any, kwargs: dict[str, Any], message: str) -> None:
    args: dict[str, Any] = {"robot": PAPER, "samples": 200, **kwargs}
    with pytest.raises(ValueError, match=message):
        tk.plot_workspace(**args)


def test_plot_workspace_rejects_axes_of_the_wrong_kind(plt: Any) -> None:
    with pytest.raises(ValueError, match="ax: kind='cloud' draws on 3-D Axes"):
        tk.plot_workspace(PAPER, 100, ax=plt.figure().add_subplot())
    flat = plt.figure().add_subplot(projection="3d")
    with pytest.raises(ValueError, match="ax: kind='slice' draws on 2-D Axes"):
        tk.plot_workspace(PAPER, 100, kind="slice", ax=flat)

"""Whole-body motion from Python: ``Robot.fit_curve`` and ``Robot.follow_the_leader``, checked
against forward kinematics and an independent distance to the polyline."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import trunk_kinematics as tk
from trunk_kinematics.cli import main


def polyline_distance(points: np.ndarray, p: np.ndarray) -> float:
    """The distance from ``p`` to the polyline through ``points``."""
    a, b = points[:-1], points[1:]
    e = b - a
    qa = np.einsum("ij,ij->i", e, e)
    t = np.clip(np.einsum("ij,ij->i", p - a, e) / np.where(qa > 0, qa, 1.0), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + e * t[:, None] - p, axis=1)))


def arc(radius: float, angle: float, samples: int = 800) -> np.ndarray:
    """A planar arc from the origin, leaving along +z and bending towards +x."""
    a = np.linspace(0.0, angle, samples)
    return np.stack([radius * (1 - np.cos(a)), 0 * a, radius * np.sin(a)], axis=1)


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 12),
    inverse=st.lists(st.booleans(), min_size=12, max_size=12),
    seed=st.integers(0, 2**32 - 1),
)
def test_every_link_end_lies_on_a_random_curve(n: int, inverse: list[bool], seed: int) -> None:
    rng = np.random.default_rng(seed)
    robot = tk.Robot(
        lengths=list(rng.uniform(0.5, 2.0, n)),
        actions=["inverse" if i else "direct" for i in inverse[:n]],
    )
    steps = rng.normal(size=(400, 3)) * 0.2 + [0.0, 0.0, 0.3]
    curve = np.concatenate([np.zeros((1, 3)), np.cumsum(steps, axis=0)])
    fit = robot.fit_curve(curve)
    ends = robot.fk(fit.angles).positions[1:]
    reach = sum(robot.lengths)
    if fit.status == "converged":
        assert all(polyline_distance(curve, p) <= 1e-12 * reach for p in ends)
        assert fit.link == 0 and fit.reason == "" and fit.excess == 0.0
    else:
        assert fit.status == "unreachable" and fit.reason == "curve too short"
        assert polyline_distance(curve, ends[int(fit.link) - 1]) > 1e-9 * reach
    assert np.allclose(fit.distances[: max(int(fit.link) - 1, 0)], 0.0, atol=1e-12 * reach)


def test_a_batch_is_the_fits_one_by_one() -> None:
    robot = tk.Robot(lengths=[1.0] * 6)
    curves = np.stack([arc(r, np.pi) for r in (2.0, 3.0, 1.0, 0.4)])
    batch = robot.fit_curve(curves)
    assert batch.angles.shape == (4, 6, 3) and batch.status.shape == (4,)
    for k, curve in enumerate(curves):
        one = robot.fit_curve(curve)
        np.testing.assert_array_equal(one.angles, batch.angles[k])
        assert one.status == batch.status[k] and one.link == batch.link[k]
    # A half circle of radius 0.4 never gets farther than 0.8 from the base: link 1 misses 0.2.
    assert batch.status[3] == "unreachable" and batch.link[3] == 1
    assert batch.reason[3] == "curve too short"
    assert batch.excess[3] == pytest.approx(0.2, abs=1e-6)


def test_a_bend_beyond_the_cone_is_reported_with_its_link_and_excess() -> None:
    robot = tk.Robot(lengths=[1.0, 1.0], bend_limits=[np.pi, 0.3])
    curve = np.array([[0.0, 0, 0], [0, 0, 1.0], [2.0, 0, 1.0]])
    fit = robot.fit_curve(curve)
    assert fit.status == tk.Status.OUTSIDE_LIMITS
    assert (fit.link, fit.reason) == (2, "bend limit")
    assert fit.excess == pytest.approx(np.pi / 2 - 0.3, abs=1e-12)


def test_follow_the_leader() -> None:
    robot = tk.Robot(lengths=[1.0] * 10)
    path = arc(4.0, np.pi, 2000)
    reach = 10.0
    depths = np.linspace(0.0, reach, 1001)
    traj = robot.follow_the_leader(path, depths)
    assert traj.depths is not None
    np.testing.assert_array_equal(traj.depths, depths)
    assert traj.converged.all()
    for k in range(0, len(depths), 50):
        ends = robot.positions_at(traj.angles[k], depths[k])[1:]
        for p in ends:
            if p[2] > 1e-12:
                assert polyline_distance(path, p) <= 1e-9 * reach
            else:
                assert np.hypot(p[0], p[1]) <= 1e-12 * reach
    change = np.abs(np.diff(traj.angles, axis=0)).max()
    assert change <= 25 * (depths[1] - depths[0]) / reach
    again = pickle.loads(pickle.dumps(traj))
    np.testing.assert_array_equal(again.depths, depths)
    np.testing.assert_array_equal(traj[3:7].depths, depths[3:7])


def test_bad_input_names_the_argument() -> None:
    robot = tk.Robot(lengths=[1.0, 1.0])
    good = arc(3.0, 1.0)
    for curve in (good[:1], np.full((3, 3), np.nan), good + [0.1, 0, 0], np.zeros((3, 2))):
        with pytest.raises(ValueError, match="^curve"):
            robot.fit_curve(curve)
    for depths in ([1.0, 0.5], [2.5], [-0.1], [np.nan]):
        with pytest.raises(ValueError, match="^depths"):
            robot.follow_the_leader(good, depths)
    for path in (good[:1], good + [0.0, 0.0, 1.0], -good):
        with pytest.raises(ValueError, match="^path"):
            robot.follow_the_leader(path, [0.0])
    with pytest.raises(ValueError, match="^angles0"):
        robot.fit_curve(good, np.zeros((3, 3)))


def test_the_cli_fits_and_follows(tmp_path: Path) -> None:
    robot = tk.Robot(lengths=[1.0] * 4)
    robot_file = tmp_path / "robot.toml"
    robot.save(robot_file)
    curve = tmp_path / "curve.npy"
    np.save(curve, arc(3.0, np.pi))
    out = tmp_path / "fit.npz"
    assert main(["fit", "--robot", str(robot_file), "--curve", str(curve), "-o", str(out)]) == 0
    with np.load(out) as data:
        np.testing.assert_array_equal(data["angles"], robot.fit_curve(arc(3.0, np.pi)).angles)
    out = tmp_path / "follow.npz"
    argv = ["follow", "--robot", str(robot_file), "--path", str(curve), "--steps", "9"]
    assert main([*argv, "-o", str(out)]) == 0
    with np.load(out) as data:
        np.testing.assert_array_equal(data["depths"], np.linspace(0, 4, 9))
        assert (data["status"] == 0).all()
    bad = tmp_path / "bad.npy"
    np.save(bad, arc(3.0, np.pi) + [1.0, 0.0, 0.0])
    assert main(["fit", "--robot", str(robot_file), "--curve", str(bad)]) == 2


def test_the_viewer_draws_the_feed_axis_the_path_and_the_port() -> None:
    pytest.importorskip("plotly")
    robot = tk.Robot(lengths=[1.0] * 6)
    s = np.linspace(0.0, 1.0, 200)
    path = np.stack([0.8 * np.sin(2 * s), 0.5 * (1 - np.cos(3 * s)), 3 * s], axis=1)
    depths = np.linspace(0.5, 4.0, 30)
    traj = robot.follow_the_leader(path, depths)
    view = tk.view(robot, traj, path=path, tube_radius=0.05)
    data = view.spec["data"]
    names = [t.get("name", "") for t in data]
    tube = data[next(i for i, n in enumerate(names) if n.startswith("path"))]
    assert "port (feed along z)" in names
    # The tube's vertices lie at its radius from the path's samples.
    vertices = np.stack([tube["x"], tube["y"], tube["z"]], axis=1).reshape(-1, 12, 3)
    radii = np.linalg.norm(vertices - path[:, None, :], axis=2)
    np.testing.assert_allclose(radii, 0.05, atol=1e-5)
    # Every frame draws the robot on the feed axis: its link ends those of positions_at.
    links = data[names.index("links")]
    drawn = np.stack([links["x"], links["y"], links["z"]], axis=1)
    np.testing.assert_allclose(drawn, robot.positions_at(traj.angles[0], depths[0]), atol=1e-5)
    for frame in view.spec["frames"]:
        step = int(frame["name"])  # the step's index
        first = frame["data"][0]
        drawn = np.stack([first["x"], first["y"], first["z"]], axis=1)
        want = robot.positions_at(traj.angles[step], depths[step])
        np.testing.assert_allclose(drawn, want, atol=1e-5)
    # Without depths, no port; a path of one point is refused.
    plain = tk.view(robot, np.zeros((6, 3)), path=path)
    assert "port (feed along z)" not in [t.get("name", "") for t in plain.spec["data"]]
    with pytest.raises(ValueError, match="path"):
        tk.view(robot, traj, path=[[0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="tube_radius"):
        tk.view(robot, traj, path=path, tube_radius=0.0)


def test_a_curve_fit_pickles_and_copies_exactly() -> None:
    import copy

    robot = tk.Robot(lengths=[1.0] * 4)
    s = np.linspace(0.0, 1.0, 100)
    curve = np.stack([0.5 * np.sin(2 * s), 0 * s, 4.5 * s], axis=1)
    for fits in (robot.fit_curve(curve), robot.fit_curve(np.stack([curve, curve * [1, 1, 0.1]]))):
        for back in (pickle.loads(pickle.dumps(fits)), copy.deepcopy(fits)):
            assert isinstance(back, tk.CurveFit)
            for name in ("angles", "distances", "status", "link", "excess", "reason"):
                a, b = np.asarray(getattr(fits, name)), np.asarray(getattr(back, name))
                assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
            assert (back.status == "converged").tolist() == (fits.status == "converged").tolist()
    with pytest.raises(ValueError, match="CurveFit state"):
        tk.CurveFit._from_arrays(
            np.zeros((4, 2)),
            np.zeros(4),
            np.zeros((), np.uint8),
            np.zeros((), np.int64),
            np.str_(""),
            np.zeros(()),
        )

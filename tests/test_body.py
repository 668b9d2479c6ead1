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
        np.testing.assert_array_equal(
            data["distances"], robot.follow_the_leader(arc(3.0, np.pi), data["depths"]).distances
        )
    # A robot file that declares a feed axis: the depths over its travel.
    fed = tmp_path / "fed.toml"
    fed.write_text(robot_file.read_text() + "\n[feed]\nrange = [1.0, 3.0]\n")
    argv = ["follow", "--robot", str(fed), "--path", str(curve), "--steps", "5"]
    assert main([*argv, "-o", str(out)]) == 0
    with np.load(out) as data:
        np.testing.assert_array_equal(data["depths"], np.linspace(1, 3, 5))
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


def feed_curve(path: np.ndarray, depth: float, reach: float) -> np.ndarray:
    """The curve of a feed depth, independently: the -z axis from the base to the port, then
    the path."""
    return np.concatenate([[[0.0, 0.0, depth - reach]], path])


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 9),
    seed=st.integers(0, 2**32 - 1),
    lo=st.floats(0.0, 0.5),
    width=st.floats(0.0, 0.5),
    at=st.floats(0.0, 1.0),
)
def test_forward_kinematics_at_a_depth_translates_the_base(
    n: int, seed: int, lo: float, width: float, at: float
) -> None:
    rng = np.random.default_rng(seed)
    lengths = rng.uniform(0.3, 2.0, n)
    reach = float(np.sum(lengths))
    travel = (lo * reach, min((lo + width) * reach, reach))
    robot = tk.Robot(lengths=lengths, order=str(rng.choice(["xyz", "zyx", "yxz"])), feed=travel)
    assert robot.feed == pytest.approx(travel, abs=0.0)
    depth = travel[0] + at * (travel[1] - travel[0])
    angles = rng.uniform(-2.0, 2.0, (n, 3))
    base = np.array([0.0, 0.0, depth - robot.total_length])
    plain = robot.fk(angles)
    pose = robot.fk(angles, depth=depth)
    np.testing.assert_allclose(pose.positions, plain.positions + base, rtol=0, atol=1e-12 * reach)
    np.testing.assert_array_equal(pose.rotations, plain.rotations)
    np.testing.assert_array_equal(robot.positions_at(angles, depth), pose.positions)
    np.testing.assert_allclose(
        robot.end_effector(angles, depth=depth), pose.end, rtol=0, atol=1e-12 * reach
    )
    batch = np.stack([angles, -angles, 0.5 * angles])
    depths = np.array([travel[0], depth, travel[1]])
    ends = robot.fk_batch(batch, depths=depths)
    for k in range(3):
        np.testing.assert_array_equal(ends[k], robot.positions_at(batch[k], depths[k]))
    np.testing.assert_array_equal(robot.fk_batch(batch)[1] + base, ends[1])
    with pytest.raises(ValueError, match="^depth: depth is .* outside"):
        robot.fk(angles, depth=travel[1] + 1e-6 * reach + 1e-9)
    with pytest.raises(ValueError, match="^depths: depth 2 is .* outside"):
        robot.fk_batch(batch, depths=[travel[0], travel[0], -1.0])
    with pytest.raises(ValueError, match="^depths"):
        robot.fk_batch(batch, depths=[travel[0]])


@settings(max_examples=30, deadline=None)
@given(n=st.integers(1, 8), b=st.integers(0, 30), seed=st.integers(0, 2**32 - 1))
def test_end_effector_batch_at_depths_is_fk_batch_at_depths(n: int, b: int, seed: int) -> None:
    """Row k is the end effector at ``depths[k]``: fk_batch's last link end at the same depths
    bit for bit, and the plain end effector plus the base (0, 0, depth - L) in numpy."""
    rng = np.random.default_rng(seed)
    lengths = rng.uniform(0.3, 2.0, n)
    reach = float(np.sum(lengths))
    travel = tuple(sorted(rng.uniform(0.0, reach, 2).tolist()))
    robot = tk.Robot(
        lengths=lengths, actions=list(rng.choice(["direct", "inverse"], n)), feed=travel
    )
    angles = rng.uniform(-np.pi, np.pi, (b, n, 3))
    depths = rng.uniform(travel[0], travel[1], b)
    ends = robot.end_effector_batch(angles, depths=depths)
    assert ends.shape == (b, 3) and ends.dtype == np.float64
    np.testing.assert_array_equal(ends, robot.fk_batch(angles, depths=depths)[:, -1])
    plain = robot.end_effector_batch(angles)
    bases = np.stack([np.zeros(b), np.zeros(b), depths - reach], axis=1)
    np.testing.assert_allclose(ends, plain + bases, rtol=0, atol=1e-12 * reach)
    for k in range(b):
        np.testing.assert_allclose(
            ends[k], robot.end_effector(angles[k], depth=depths[k]), rtol=0, atol=1e-13 * reach
        )
    np.testing.assert_array_equal(robot.end_effector_batch(angles, depths=None), plain)


def test_end_effector_batch_at_depths_spans_blocks_and_checks_depths() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0, 1.5], feed=(0.5, 4.0))
    rng = np.random.default_rng(4)
    angles = rng.uniform(-np.pi, np.pi, (20_000, 3, 3))  # more than one block of 4096 a thread
    depths = rng.uniform(0.5, 4.0, 20_000)
    ends = robot.end_effector_batch(angles, depths)
    np.testing.assert_array_equal(ends, robot.fk_batch(angles, depths=depths)[:, -1])
    bad = depths.copy()
    bad[12_345] = 4.5
    with pytest.raises(ValueError, match=r"^depths: depth 12345 is 4.5, outside \[0.5, 4\]"):
        robot.end_effector_batch(angles, bad)
    bad[12_345] = np.nan
    with pytest.raises(ValueError, match=r"^depths: "):
        robot.end_effector_batch(angles, bad)
    with pytest.raises(ValueError, match=r"^depths: "):
        robot.end_effector_batch(angles, depths[:-1])
    with pytest.raises(ValueError, match=r"^depths: "):
        robot.end_effector_batch(angles, "deep")


def test_the_feed_axis_in_robot_files_and_pickles(tmp_path: Path) -> None:
    robot = tk.Robot(lengths=[1.0, 2.0], feed=(0.5, 2.5), name="fed")
    assert robot.feed == (0.5, 2.5) and "feed=(0.5, 2.5)" in repr(robot)
    assert tk.Robot(lengths=[1.0, 2.0]).feed is None
    assert tk.Robot(lengths=[1.0, 2.0], feed=True).feed == (0.0, 3.0)
    assert tk.Robot(lengths=[1.0, 2.0], feed=False).feed is None
    assert tk.Robot(lengths=[1.0, 2.0], feed=True) == tk.Robot(lengths=[1.0, 2.0], feed=(0, 3))
    for name in ("fed.toml", "fed.json"):
        robot.save(tmp_path / name)
        again = tk.Robot.load(tmp_path / name)
        assert again == robot and again.feed == (0.5, 2.5)
    assert pickle.loads(pickle.dumps(robot)) == robot
    assert "[feed]\nrange = [0.5, 2.5]" in robot.to_toml()
    for bad, match in (
        ((2.0, 1.0), "^feed.range: .* min > max"),
        ((0.0, 3.5), "^feed.range: .* within \\[0, 3\\]"),
        ((np.nan, 1.0), "^feed"),
        ((1.0,), "^feed"),
        ("yes", "^feed"),
    ):
        with pytest.raises(ValueError, match=match):
            tk.Robot(lengths=[1.0, 2.0], feed=bad)
    text = "[[links]]\nlength = 1.0\n\n[feed]\nrange = [0.0, 2.0]\n"
    with pytest.raises(ValueError, match="feed.range"):
        tk.Robot.from_toml(text)
    # Depths of follow_the_leader keep to the travel.
    with pytest.raises(ValueError, match="^depths: depth 0 is 0.25, outside \\[0.5, 2.5\\]"):
        robot.follow_the_leader(arc(3.0, 1.0), [0.25, 1.0])


def test_follow_the_leader_through_fk_at_its_depths_and_its_distances() -> None:
    robot = tk.Robot(lengths=[1.0] * 8, feed=True)
    reach = robot.total_length
    path = arc(3.0, 2.0, 600)[:450]  # about 6 long: too short for the last depths
    depths = np.linspace(0.0, reach, 81)
    traj = robot.follow_the_leader(path, depths)
    assert traj.distances is not None and traj.distances.shape == (81, 8)
    np.testing.assert_array_equal(traj.error, traj.distances.max(axis=1))
    assert (traj.status == "unreachable").any() and (traj.status == "converged").any()
    ends = robot.fk_batch(traj.angles, depths=depths)
    for k, depth in enumerate(depths):
        np.testing.assert_array_equal(ends[k], robot.positions_at(traj.angles[k], depth))
        np.testing.assert_array_equal(
            robot.fk(traj.angles[k], depth=depth).positions,
            robot.positions_at(traj.angles[k], depth),
        )
        curve = feed_curve(path, depth, reach)
        off = np.array([polyline_distance(curve, p) for p in ends[k, 1:]])
        # A place is a point of the curve: the distance to the curve is at most the distance
        # from the place, and both vanish where the step converged.
        assert np.all(off <= traj.distances[k] + 1e-12 * reach)
        if traj.status[k] == "converged":
            assert traj.distances[k].max() <= 1e-9 * reach
        else:
            # Past the end of the path, the distance is the distance to the polyline itself.
            link = int(np.argmax(traj.distances[k] > 1e-9 * reach))
            np.testing.assert_allclose(
                traj.distances[k, link:], off[link:], rtol=1e-12, atol=1e-12 * reach
            )
    again = pickle.loads(pickle.dumps(traj))
    np.testing.assert_array_equal(again.distances, traj.distances)
    np.testing.assert_array_equal(traj[10:20].distances, traj.distances[10:20])


def test_a_batch_of_paths_is_the_paths_one_by_one() -> None:
    robot = tk.Robot(lengths=[1.0, 1.2, 0.8, 1.0, 1.1], bend_limits=[0.7] * 5)
    reach = robot.total_length
    paths = np.stack([arc(r, 3.0, 500) for r in (1.0, 1.5, 2.0, 3.0, 5.0, 8.0, 0.6)])
    shared = np.linspace(0.0, reach, 41)
    own = shared * np.linspace(0.4, 1.0, len(paths))[:, None]
    start = np.full((5, 3), 0.05)
    for depths in (shared, own):
        batch = robot.follow_the_leader(paths, depths, start)
        assert batch.angles.shape == (7, 41, 5, 3) and batch.distances is not None
        assert batch.depths is not None and batch.depths.shape == (7, 41)
        for b, path in enumerate(paths):
            mine = depths if depths.ndim == 1 else depths[b]
            one = robot.follow_the_leader(path, mine, start)
            np.testing.assert_array_equal(batch.depths[b], mine)
            for name in ("angles", "corrections", "sequences", "rolls", "error", "status"):
                np.testing.assert_array_equal(getattr(batch, name)[b], getattr(one, name))
            np.testing.assert_array_equal(batch.distances[b], one.distances)
        assert not batch.converged.all() and batch.converged.any()
    with pytest.raises(ValueError, match="^depths: expected shape \\(T,\\) or \\(7, T\\)"):
        robot.follow_the_leader(paths, own[:3])
    bad = paths.copy()
    bad[4, 0] = [0.0, 0.0, 0.5]
    with pytest.raises(ValueError, match="^path: path 4: the path must start at the port"):
        robot.follow_the_leader(bad, shared)
    wrong = own.copy()
    wrong[2, 5] = 2 * reach
    with pytest.raises(ValueError, match="^depths: path 2: depth 5 is"):
        robot.follow_the_leader(paths, wrong)

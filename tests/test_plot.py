"""Plots and animations: pictures are not blank, limits contain the robot, bad input is refused."""

from __future__ import annotations

import importlib
import io
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import trunk_kinematics as tk

matplotlib: Any = pytest.importorskip("matplotlib", reason="matplotlib not installed")
matplotlib.use("Agg")
plt: Any = pytest.importorskip("matplotlib.pyplot")
Image: Any = pytest.importorskip("PIL.Image", reason="pillow not installed")

PAPER = tk.Robot.paper_six_link(1.0)
TABLE1 = tk.Robot.table1_angles()


@pytest.fixture(autouse=True)
def close_figures() -> Iterator[None]:
    yield
    plt.close("all")


def limits(ax: Any) -> np.ndarray:
    return np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]).T  # (2, 3): low, high


def contains(ax: Any, points: np.ndarray) -> bool:
    low, high = limits(ax)
    return bool(((points >= low) & (points <= high)).all())


def png(ax: Any) -> np.ndarray:
    buffer = io.BytesIO()
    ax.figure.savefig(buffer, format="png", dpi=60)
    return np.asarray(Image.open(io.BytesIO(buffer.getvalue())).convert("L"), dtype=np.float64)


def test_plot_draws_a_picture_that_contains_the_robot() -> None:
    ax = tk.plot(PAPER, TABLE1)
    assert ax.name == "3d"
    pixels = png(ax)
    assert pixels.std() > 10.0, "the picture is blank"
    assert contains(ax, PAPER.fk(TABLE1).positions)
    low, high = limits(ax)
    np.testing.assert_allclose(high - low, (high - low)[0])  # equal scales


def test_plot_draws_links_joints_goal_and_obstacles() -> None:
    robot = tk.Robot(lines=[[0.0, 1.0, 1.0], [1.0, 0.0, 2.0]], actions=["inverse", "direct"])
    angles = np.full((2, 3), 0.4)
    goal = np.array([3.0, -2.0, 1.0])
    obstacles = np.array([[-2.0, 0.0, 1.0, 0.5], [0.0, 2.0, 4.0, 1.0]])
    ax: Any = tk.plot(robot, angles, goal=goal, obstacles=obstacles)
    positions = robot.fk(angles).positions
    assert contains(ax, positions)
    assert contains(ax, goal[None, :])
    assert contains(ax, obstacles[:, :3] - obstacles[:, 3:]) and contains(
        ax, obstacles[:, :3] + obstacles[:, 3:]
    )
    # The link polyline runs through every link end; one surface per obstacle.
    drawn = [np.array(line.get_data_3d()).T for line in ax.get_lines()]
    assert any(d.shape == positions.shape and np.allclose(d, positions) for d in drawn)
    assert len(ax.collections) == len(obstacles)
    assert png(ax).std() > 10.0


def test_plot_on_given_axes_returns_them() -> None:
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    assert tk.plot(PAPER, np.zeros((6, 3)), ax=ax) is ax
    assert contains(ax, PAPER.fk(np.zeros((6, 3))).positions)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"angles": np.zeros((5, 3))}, r"angles: expected shape \(6, 3\)"),
        ({"angles": np.zeros((6, 2))}, r"angles: expected shape \(6, 3\)"),
        ({"angles": np.zeros(17)}, r"angles: expected shape \(6, 3\) or \(18,\)"),
        ({"angles": np.full((6, 3), np.nan)}, r"angles: value at index \(0, 0\) is not finite"),
        ({"goal": [1.0, 2.0]}, r"goal: expected shape \(3,\)"),
        ({"goal": [1.0, np.inf, 0.0]}, "goal: values must be finite"),
        ({"goal": "up"}, "goal: cannot be read"),
        ({"obstacles": [[0.0, 0.0, 1.0]]}, r"obstacles: expected \(k, 4\)"),
        ({"obstacles": [[0.0, 0.0, 1.0, -0.5]]}, "obstacles: every radius"),
        (
            {"obstacles": [[0.0, 0.0, np.nan, 0.5]]},
            "obstacles: the value at index .* is not finite",
        ),
    ],
)
def test_plot_rejects_bad_input(kwargs: dict[str, Any], message: str) -> None:
    args: dict[str, Any] = {"angles": TABLE1, **kwargs}
    with pytest.raises(ValueError, match=message):
        tk.plot(PAPER, **args)


def test_plot_rejects_a_bad_robot_and_2d_axes() -> None:
    with pytest.raises(ValueError, match="robot: expected a trunk_kinematics.Robot, got list"):
        tk.plot([1.0, 2.0], np.zeros((2, 3)))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="ax: expected 3-D matplotlib Axes"):
        tk.plot(PAPER, TABLE1, ax=plt.figure().add_subplot())


def legend_labels(ax: Any) -> list[str]:
    legend = ax.get_legend()
    assert legend is not None, "the picture has no legend"
    return [text.get_text() for text in legend.get_texts()]


def test_plot_has_a_title_a_legend_and_axis_units() -> None:
    robot = tk.Robot.load(Path(__file__).parents[1] / "robots" / "table1.toml")
    assert robot.units == "m"
    goals = tk.helix(robot.total_length, 20)
    ax: Any = tk.plot(robot, TABLE1, goal=goals[-1], goals=goals, obstacles=[[1.0, 1.0, 1.0, 0.3]])
    assert ax.get_title() == "paper-table1 (6 links)"
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (m)", "y (m)", "z (m)")
    labels = legend_labels(ax)
    for label in ["links", "joints", "end effector", "goal", "goal path", "obstacle"]:
        assert label in labels, label
    assert {"base frame x", "base frame y", "base frame z"} <= set(labels)
    assert labels.count("obstacle") == 1
    # The goal path is drawn whole and inside the limits.
    drawn = [np.array(line.get_data_3d()).T for line in ax.get_lines()]
    assert any(d.shape == goals.shape and np.allclose(d, goals) for d in drawn)
    assert contains(ax, goals)
    assert png(ax).std() > 10.0


def test_plot_title_is_given_or_names_an_unnamed_robot() -> None:
    assert tk.plot(PAPER, TABLE1).get_title() == "trunk robot, 6 links"
    one = tk.Robot(lengths=[2.0], units="mm")
    ax: Any = tk.plot(one, np.zeros((1, 3)), title="one link")
    assert ax.get_title() == "one link"
    assert ax.get_xlabel() == "x (mm)"
    assert legend_labels(ax)[:3] == ["base frame x", "base frame y", "base frame z"]
    # Without units the labels carry none.
    assert tk.plot(PAPER, TABLE1).get_zlabel() == "z"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"goals": [1.0, 2.0, 3.0]}, r"goals: expected \(m, 3\)"),
        ({"goals": np.zeros((0, 3))}, r"goals: expected \(m, 3\), got shape \(0, 3\)"),
        ({"goals": [[0.0, 0.0, np.nan]]}, "goals: the coordinate at index .* is not finite"),
        ({"title": 3}, "title: expected a str or None, got int"),
    ],
)
def test_plot_rejects_a_bad_goal_path_or_title(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        tk.plot(PAPER, TABLE1, **kwargs)


def trajectory(frames: int) -> np.ndarray:
    return np.linspace(0.0, 1.0, frames)[:, None, None] * TABLE1[None]


def test_animate_writes_a_gif_with_one_frame_per_pose(tmp_path: Path) -> None:
    path = tk.animate(PAPER, trajectory(7), tmp_path / "motion.gif", fps=10)
    assert path == tmp_path / "motion.gif"
    with Image.open(path) as gif:
        assert gif.n_frames == 7
        assert gif.info["duration"] == pytest.approx(100, abs=1)
        gif.seek(3)
        assert np.asarray(gif.convert("L"), dtype=np.float64).std() > 10.0
    assert plt.get_fignums() == []  # the animation's figure is closed


def test_animate_takes_a_str_path_goal_and_obstacles(tmp_path: Path) -> None:
    out = tk.animate(
        PAPER,
        trajectory(3).tolist(),
        str(tmp_path / "m.GIF"),
        goal=[0.5, 0.5, 1.0],
        obstacles=[[1.0, 0.0, 0.5, 0.2]],
    )
    with Image.open(out) as gif:
        assert gif.n_frames == 3


def movie_module() -> Any:
    return importlib.import_module("trunk_kinematics.plot")


def test_animation_frames_show_the_step_the_goal_path_and_the_current_goal() -> None:
    goals = np.linspace([0.5, 0.0, 3.0], [1.5, 1.0, 4.0], 9)
    fig, frame, rows = movie_module()._movie(
        PAPER, trajectory(9), goals=goals, every=4, title="along a line"
    )
    try:
        assert rows == [0, 4, 8]
        ax = fig.axes[0]
        labels = legend_labels(ax)
        for label in ["links", "joints", "end effector", "goal path", "current goal"]:
            assert label in labels, label
        lines = {line.get_label(): line for line in ax.get_lines()}
        assert np.allclose(np.array(lines["goal path"].get_data_3d()).T, goals)
        for k in rows:
            frame(k)
            assert ax.get_title() == f"along a line\nstep {k + 1} of 9"
            current = np.array(lines["current goal"].get_data_3d()).T
            np.testing.assert_allclose(current, goals[k : k + 1])
            links = np.array(lines["links"].get_data_3d()).T
            np.testing.assert_allclose(links, PAPER.fk(trajectory(9)[k]).positions)
        assert contains(ax, goals)
    finally:
        plt.close(fig)


def test_animation_titles_name_the_robot_by_default() -> None:
    fig, frame, rows = movie_module()._movie(PAPER, trajectory(3))
    try:
        assert rows == [0, 1, 2]
        frame(2)
        assert fig.axes[0].get_title() == "trunk robot, 6 links\nstep 3 of 3"
        assert "current goal" not in legend_labels(fig.axes[0])  # no goals, no current goal
    finally:
        plt.close(fig)


def test_animate_every_writes_every_kth_row_and_the_last(tmp_path: Path) -> None:
    goals = np.linspace([0.5, 0.0, 3.0], [1.5, 1.0, 4.0], 10)
    path = tk.animate(PAPER, trajectory(10), tmp_path / "m.gif", goals=goals, every=3)
    with Image.open(path) as gif:
        assert gif.n_frames == 4  # rows 0, 3, 6, 9


def test_animate_mp4_needs_ffmpeg(tmp_path: Path) -> None:
    from matplotlib import animation

    path = tmp_path / "motion.mp4"
    if animation.writers.is_available("ffmpeg"):
        tk.animate(PAPER, trajectory(3), path)
        assert path.stat().st_size > 0
    else:
        with pytest.raises(ValueError, match="needs ffmpeg"):
            tk.animate(PAPER, trajectory(3), path)
        assert not path.exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ({"trajectory": TABLE1}, r"trajectory: expected shape \(T, 6, 3\)"),
        ({"trajectory": np.zeros((4, 5, 3))}, r"trajectory: expected shape \(T, 6, 3\)"),
        ({"trajectory": np.zeros((0, 6, 3))}, "trajectory: needs at least one frame"),
        ({"trajectory": np.full((2, 6, 3), np.nan)}, "trajectory: values must be finite"),
        ({"fps": 0}, "fps: expected a positive number"),
        ({"fps": -5.0}, "fps: expected a positive number"),
        ({"fps": float("nan")}, "fps: expected a positive number"),
        ({"fps": True}, "fps: expected a positive number"),
        ({"fps": "20"}, "fps: expected a positive number"),
        ({"path": "motion.avi"}, "path: .*expected a .gif or .mp4"),
        ({"path": ""}, "path: expected a non-empty"),
        ({"path": 3}, "path: expected a non-empty"),
        ({"obstacles": [[0.0, 0.0, 0.0, 0.0]]}, "obstacles: every radius"),
        ({"goals": np.zeros((3, 3))}, r"goals: expected \(3,\) or one goal per step, \(2, 3\)"),
        ({"every": 0}, "every: expected a positive integer"),
        ({"every": 1.5}, "every: expected a positive integer"),
        ({"title": ["a"]}, "title: expected a str or None"),
    ],
)
def test_animate_rejects_bad_input(tmp_path: Path, args: dict[str, Any], message: str) -> None:
    call: dict[str, Any] = {"trajectory": trajectory(2), "path": tmp_path / "m.gif", **args}
    with pytest.raises(ValueError, match=message):
        tk.animate(PAPER, **call)
    assert not (tmp_path / "m.gif").exists()


def test_missing_matplotlib_says_how_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ["matplotlib", "matplotlib.pyplot", "matplotlib.animation"]:
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(ImportError, match=r"pip install trunk-kinematics\[plot\]"):
        tk.plot(PAPER, TABLE1)
    with pytest.raises(ImportError, match=r"pip install trunk-kinematics\[plot\]"):
        tk.animate(PAPER, trajectory(2), "never.gif")


def test_importing_the_package_does_not_import_matplotlib() -> None:
    code = "import sys, trunk_kinematics; print('matplotlib' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.stdout.strip() == "False", result.stderr

"""The 3-D viewer: the embedded data is the robot's forward kinematics, long trajectories are
sampled with their last step, files stay small and offline, bad input is refused before anything
is written; and the saved page works in a real headless browser with the network blocked."""

from __future__ import annotations

import io
import json
import os
import re
import shutil
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import trunk_kinematics as tk
from trunk_kinematics.view import MAX_FRAMES, View, frame_steps, limits

pytest.importorskip("plotly", reason="plotly not installed (pip install trunk-kinematics[view])")

ROOT = Path(__file__).resolve().parent.parent
SCREENSHOT = ROOT / "docs" / "images" / "viewer.png"

# The scene of the browser test and the documentation's screenshot: six unit links whose
# activation angles are limited to +-0.8 rad, the helix of goals, an obstacle that the links
# meet on the way (every step converges).
LIMITED = tk.Robot(
    lengths=[1.0] * 6,
    angle_limits=[[[-0.8, 0.8]] * 3] * 6,
    units="m",
    name="Six links, activation angles within 0.8 rad, around an obstacle",
)
OBSTACLE = np.array([[1.0, -0.8, 1.2, 0.5]])
GOALS = tk.helix(LIMITED.total_length, 400)


def solved() -> tk.Trajectory:
    return LIMITED.solve_trajectory(GOALS, np.zeros((6, 3)), obstacles=OBSTACLE)


def wavy(robot: tk.Robot, steps: int) -> np.ndarray:
    """A smooth (steps, n, 3) motion, quicker for the far links."""
    s = np.linspace(0.0, 1.0, steps)[:, None, None]
    link = np.arange(1, robot.n + 1)[None, :, None]
    phase = np.array([0.0, 0.3, 0.6])[None, None, :]
    angles: np.ndarray = 0.5 * np.sin(2.0 * np.pi * (s * link + phase))
    return angles


def trace(spec: dict[str, Any], name: str) -> dict[str, Any]:
    """The trace called ``name`` (or, when none is, the one whose name starts so)."""
    found = [t for t in spec["data"] if t.get("name") == name] or [
        t for t in spec["data"] if t.get("name", "").startswith(name)
    ]
    assert len(found) == 1, [t.get("name") for t in spec["data"]]
    return found[0]


def index(spec: dict[str, Any], name: str) -> int:
    return spec["data"].index(trace(spec, name))


def drawn(spec: dict[str, Any], frame: dict[str, Any] | None, name: str) -> dict[str, Any]:
    """A trace as drawn in ``frame`` (the initial data for None)."""
    if frame is None:
        return trace(spec, name)
    return dict(frame["data"][frame["traces"].index(index(spec, name))])


def xyz(t: dict[str, Any]) -> np.ndarray:
    return np.array([t["x"], t["y"], t["z"]], dtype=np.float64).T


# --- the data embedded ------------------------------------------------------------------------


def test_the_drawn_link_ends_are_the_forward_kinematics_of_every_embedded_step() -> None:
    traj = solved()
    shown = tk.view(LIMITED, traj, goals=GOALS, obstacles=OBSTACLE)
    assert isinstance(shown, View)
    assert shown.steps.tolist() == list(range(400)) and shown.total_steps == 400
    spec = shown.spec
    assert len(spec["frames"]) == 400
    tolerance = 1e-5 * LIMITED.total_length  # coordinates keep 6 significant digits
    for k in [0, 1, 137, 399]:
        frame = spec["frames"][k]
        assert frame["name"] == str(k)
        want = LIMITED.fk(traj.angles[k]).positions
        np.testing.assert_allclose(xyz(drawn(spec, frame, "links")), want, atol=tolerance)
        np.testing.assert_allclose(shown.positions[k], want, atol=1e-12)
        np.testing.assert_allclose(
            xyz(drawn(spec, frame, "end effector"))[0], want[-1], atol=tolerance
        )
        np.testing.assert_allclose(xyz(drawn(spec, frame, "goal"))[0], GOALS[k], atol=tolerance)
        joints = drawn(spec, frame, "joints (nearness")
        np.testing.assert_allclose(xyz(joints), want[:-1], atol=tolerance)
        angles = np.array(joints["customdata"])[:, :3]
        np.testing.assert_allclose(angles, np.degrees(traj.angles[k]), atol=0.006)
    # The initial data is the first step; the goal path is the goals.
    np.testing.assert_allclose(
        xyz(trace(spec, "links")), LIMITED.fk(traj.angles[0]).positions, atol=tolerance
    )
    np.testing.assert_allclose(xyz(trace(spec, "goal path")), GOALS, atol=tolerance)
    # The links meet the obstacle on the way: those steps draw the touching links.
    touching = [f["name"] for f in spec["frames"] if drawn(spec, f, "touching")["x"]]
    assert 10 < len(touching) < 400
    # The status of a Trajectory is in each step's title.
    status = traj.status_names[traj.status[399]]
    assert f"step 400 of 400 · {status}, error" in spec["frames"][399]["layout"]["title"]["text"]


def test_one_configuration_has_no_slider_and_a_single_goal_is_the_path() -> None:
    robot = tk.Robot.paper_six_link(1.0)
    angles = tk.Robot.table1_angles()
    shown = tk.view(robot, angles, goals=[1.5, -2.0, 3.0], title="Table 1")
    spec = shown.spec
    assert "frames" not in spec and "sliders" not in spec["layout"]
    assert shown.steps.tolist() == [0] and shown.total_steps == 1
    np.testing.assert_allclose(xyz(trace(spec, "links")), robot.fk(angles).positions, atol=1e-5)
    np.testing.assert_allclose(xyz(trace(spec, "goal"))[0], [1.5, -2.0, 3.0])
    assert spec["layout"]["title"]["text"] == "Table 1"
    assert spec["layout"]["annotations"][0]["text"].startswith("1 step, all embedded")


def test_equal_axis_scales_containing_everything_and_the_robots_units() -> None:
    angles = wavy(LIMITED, 50)
    cloud = LIMITED.workspace(500, seed=1)
    spec = tk.view(LIMITED, angles, obstacles=[[4.0, 4.0, 4.0, 1.0]], workspace=cloud).spec
    scene = spec["layout"]["scene"]
    ranges = np.array([scene[f"{a}axis"]["range"] for a in "xyz"])  # (3, 2)
    assert scene["aspectmode"] == "cube"
    np.testing.assert_allclose(ranges[:, 1] - ranges[:, 0], ranges[0, 1] - ranges[0, 0])
    everything = np.concatenate(
        [LIMITED.fk_batch(angles).reshape(-1, 3), cloud, [[5.0, 5.0, 5.0], [3.0, 3.0, 3.0]]]
    )
    assert (everything >= ranges[:, 0]).all() and (everything <= ranges[:, 1]).all()
    assert [scene[f"{a}axis"]["title"]["text"] for a in "xyz"] == ["x (m)", "y (m)", "z (m)"]
    assert len(trace(spec, "workspace")["x"]) == 500
    # Without units, bare axis names.
    plain = tk.view(tk.Robot(lengths=[1.0, 2.0]), np.zeros((2, 3))).spec["layout"]["scene"]
    assert plain["xaxis"]["title"]["text"] == "x"


def test_a_number_of_workspace_samples_is_sampled_by_the_robot() -> None:
    spec = tk.view(LIMITED, np.zeros((6, 3)), workspace=300).spec
    np.testing.assert_allclose(
        xyz(trace(spec, "workspace")), LIMITED.workspace(300, seed=0), atol=1e-5
    )


def test_joints_are_coloured_by_their_nearness_to_a_limit() -> None:
    robot = tk.Robot(
        lengths=[1.0, 1.0, 1.0],
        angle_limits=[[[-1.0, 1.0], [-1.0, 1.0], [-2.0, 2.0]], [[0.0, 1.0]] * 3, [[-1.0, 1.0]] * 3],
        bend_limits=[np.pi, 1.0, np.pi],
    )
    angle, bend = limits(robot)
    assert angle.shape == (3, 3, 2) and bend.tolist() == [np.pi, 1.0, np.pi]
    angles = np.array([[0.0, 0.0, 1.0], [0.5, 0.5, 1.0], [-1.5, 0.0, 0.0]])
    spec = tk.view(robot, angles).spec
    joints = trace(spec, "joints (nearness")
    custom = np.array(joints["customdata"])
    # link 1: t_z halfway to its limit; link 2: t_z at its upper limit; link 3: t_x 0.5 beyond.
    np.testing.assert_allclose(joints["marker"]["color"], [0.5, 1.0, 1.5], atol=1e-3)
    np.testing.assert_allclose(
        custom[:, 3:6], np.degrees([[1, 1, 1], [0.5, 0.5, 0], [-0.5, 1, 1]]), atol=0.01
    )
    np.testing.assert_allclose(custom[:, 7], [0.5, 1.0, 1.5], atol=1e-3)
    assert joints["marker"]["cmax"] == 1.0 and joints["marker"]["showscale"] is True
    assert "link 3" in joints["hovertemplate"][2] and "to spare" in joints["hovertemplate"][2]
    assert "in [-57.3, 57.3]°" in joints["hovertemplate"][0]
    assert "bend %{customdata[6]:.1f}° of at most 57.3°" in joints["hovertemplate"][1]
    bend_2 = np.degrees(np.arccos(np.cos(0.5) * np.cos(0.5)))  # t_x then t_y of 0.5 rad
    assert abs(custom[1, 6] - bend_2) < 0.01 and custom[1, 6] < 57.3
    assert "frames" not in spec


def test_without_limits_the_joints_are_grey_and_say_so() -> None:
    robot = tk.Robot(lengths=[1.0, 1.0])
    assert np.isnan(limits(robot)[0]).all() and np.isnan(limits(robot)[1]).all()
    spec = tk.view(robot, np.zeros((2, 3))).spec
    joints = trace(spec, "joints")
    assert joints["marker"]["color"] == "#7f7f7f"
    assert all("no limits" in h for h in joints["hovertemplate"])
    assert trace(spec, "joints (nearness")["x"] == []
    assert "nearest a limit" not in spec["layout"]["title"]["text"]


def test_a_one_sided_angle_limit_is_read_from_the_description() -> None:
    text = LIMITED.to_toml().replace("[-0.8, 0.8]", "[-inf, 0.8]", 1)
    robot = tk.Robot.from_toml(text)
    angle, _ = limits(robot)
    assert np.isnan(angle[0, 0, 0]) and angle[0, 0, 1] == 0.8 and angle[5, 2, 0] == -0.8
    tk.view(robot, np.zeros((6, 3)))


def test_locked_angles_and_braked_joints_are_marked() -> None:
    robot = tk.Robot(
        lengths=[1.0] * 3,
        angle_limits=[[[-0.8, 0.8]] * 3] * 3,
        two_dof=[True, False, False],
        brakes={2: (0.2, 0.0, 0.0)},
    )
    angle, _ = limits(robot)
    # A locked angle has no range to be near an end of.
    assert np.isnan(angle[0, 2]).all() and np.isnan(angle[2]).all()
    assert angle[0, 0].tolist() == [-0.8, 0.8] and angle[1, 2].tolist() == [-0.8, 0.8]
    angles = np.array([[0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.2, 0.0, 0.0]])
    spec = tk.view(robot, angles).spec
    limited = trace(spec, "joints (nearness")["hovertemplate"]
    free = trace(spec, "joints (no limits)")["hovertemplate"]
    assert "2-DOF actuator" in limited[0] and "locked at 0.0°" in limited[0]
    assert "actuator at its base" in limited[1] and "locked" not in limited[1]
    (braked,) = free
    assert "braked joint" in braked and "no limits" not in braked
    assert "t<sub>x</sub> %{customdata[0]:.2f}° locked at 11.5°" in braked


def test_links_touching_an_obstacle_are_drawn_red() -> None:
    robot = tk.Robot(lengths=[1.0, 1.0])
    angles = np.zeros((2, 3))  # straight up the z axis
    spec = tk.view(robot, angles, obstacles=[[0.3, 0.0, 1.5, 0.3], [5.0, 5.0, 5.0, 0.5]]).spec
    touching = trace(spec, "touching")
    assert touching["x"] == [0.0, 0.0, None]  # link 2 alone, as a segment
    np.testing.assert_allclose(touching["z"][:2], [1.0, 2.0])
    custom = np.array(trace(spec, "joints")["customdata"])  # no limits: the grey joints
    np.testing.assert_allclose(custom[:, 8], [np.hypot(0.3, 0.5) - 0.3, 0.0], atol=1e-5)
    assert trace(spec, "obstacles")["type"] == "mesh3d"


# --- long trajectories ------------------------------------------------------------------------


def test_frame_steps_embeds_everything_up_to_the_maximum() -> None:
    assert frame_steps(1).tolist() == [0]
    assert frame_steps(MAX_FRAMES).tolist() == list(range(MAX_FRAMES))
    assert frame_steps(7, 1).tolist() == [6]
    assert frame_steps(100_000)[-1] == 99_999 and len(frame_steps(100_000)) == MAX_FRAMES


@given(st.integers(1, 200_000), st.integers(2, 5000))
def test_frame_steps_are_evenly_spaced_and_include_the_first_and_the_last(
    steps: int, most: int
) -> None:
    picked = frame_steps(steps, most)
    assert len(picked) == min(steps, most)
    assert picked[0] == 0 and picked[-1] == steps - 1
    gaps = np.diff(picked)
    assert (gaps >= 1).all()
    if len(gaps):
        assert gaps.max() - gaps.min() <= 1  # evenly: the gaps differ by one at most


def test_100000_steps_make_a_file_under_10_mb_with_the_sampling_said_in_the_page(
    tmp_path: Path,
) -> None:
    robot = tk.Robot.paper_six_link(1.0)
    angles = wavy(robot, 100_000)
    goals = robot.fk_batch(angles)[:, -1]
    shown = tk.view(robot, angles, goals=goals, obstacles=OBSTACLE, workspace=20_000)
    assert len(shown.steps) == MAX_FRAMES and shown.steps[-1] == 99_999
    out = shown.save(tmp_path / "long.html")
    size = out.stat().st_size
    assert size < 10_000_000, size
    html = out.read_text(encoding="utf-8")
    assert "100,000 steps; 2,000 embedded, evenly sampled" in html
    last = shown.spec["frames"][-1]
    assert last["name"] == "99999"
    np.testing.assert_allclose(
        xyz(drawn(shown.spec, last, "links")), robot.fk(angles[-1]).positions, atol=1e-5 * 6
    )
    # A robot of many links embeds fewer frames, so that the file stays as small.
    many = tk.Robot(lengths=[0.25] * 40, angle_limits=[[[-0.5, 0.5]] * 3] * 40)
    long = tk.view(many, wavy(many, 100_000) * 0.5, goals=goals)
    assert 2 <= len(long.steps) < MAX_FRAMES and long.steps[-1] == 99_999
    assert long.save(tmp_path / "many.html").stat().st_size < 10_000_000


def test_the_saved_file_is_self_contained(tmp_path: Path) -> None:
    out = tk.view(LIMITED, wavy(LIMITED, 30), title="a <title> & more").save(tmp_path / "v.html")
    html = out.read_text(encoding="utf-8")
    assert "<title>a &lt;title&gt; &amp; more</title>" in html
    assert not re.search(r"<script[^>]+src=", html), "a script from elsewhere"
    assert not re.search(r"<link[^>]+href=", html), "a style sheet from elsewhere"
    assert "plotly.js v" in html[:2_000_000]  # the library itself is embedded
    assert len(html) > 3_000_000


def test_jupyter_gets_plotlys_mime_type_and_html() -> None:
    shown = tk.view(LIMITED, wavy(LIMITED, 5))
    bundle = shown._repr_mimebundle_()
    figure = bundle["application/vnd.plotly.v1+json"]
    assert len(figure["frames"]) == 5 and "template" in figure["layout"]
    assert figure["config"]["displaylogo"] is False
    assert "<html" not in bundle["text/html"][:1000] and "Plotly.newPlot" in bundle["text/html"]
    assert repr(shown) == "View(5 of 5 steps)"


def test_figure_is_a_plotly_figure() -> None:
    go = pytest.importorskip("plotly.graph_objects")
    figure = tk.view(LIMITED, wavy(LIMITED, 3), goals=GOALS[:3]).figure
    assert isinstance(figure, go.Figure) and len(figure.frames) == 3


# --- bad input --------------------------------------------------------------------------------

SIX = np.zeros((6, 3))
BAD: list[tuple[str, dict[str, Any], str]] = [
    ("robot", {"robot": "table1.toml"}, "robot: expected a trunk_kinematics.Robot"),
    ("shape", {"angles": np.zeros((5, 3))}, r"angles: expected \(n, 3\) or \(T, n, 3\) with n = 6"),
    ("flat", {"angles": np.zeros(18)}, "angles: expected"),
    ("4-D", {"angles": np.zeros((2, 2, 6, 3))}, "angles: expected"),
    ("empty", {"angles": np.zeros((0, 6, 3))}, "angles: a trajectory needs at least one step"),
    (
        "NaN",
        {"angles": np.where(np.arange(3) == 1, np.nan, 0.0) * np.ones((4, 6, 3))},
        r"angles: the angle at index \[0, 0, 1\] is not finite",
    ),
    ("inf", {"angles": np.full((6, 3), np.inf)}, "angles: .* not finite"),
    ("text", {"angles": [["a"] * 3] * 6}, "angles: expected real numbers"),
    ("ragged", {"angles": [[0.0, 0.0], [0.0]]}, "angles: cannot be read"),
    ("another robot", {"angles": "other"}, r"a trajectory of a robot of 3 links"),
    (
        "goals shape",
        {"goals": np.zeros((3, 3))},
        r"goals: expected \(3,\) or one goal per step, \(4, 3\)",
    ),
    ("goals NaN", {"goals": [0.0, np.nan, 1.0]}, "goals: the coordinate at index"),
    ("obstacle shape", {"obstacles": np.zeros((2, 3))}, r"obstacles: expected \(k, 4\)"),
    ("obstacle radius", {"obstacles": [[0.0, 0.0, 0.0, -1.0]]}, "obstacles: every radius"),
    ("obstacle NaN", {"obstacles": [[np.nan, 0.0, 0.0, 1.0]]}, "obstacles: the value"),
    ("workspace shape", {"workspace": np.zeros((5, 2))}, "workspace: expected a number of samples"),
    ("workspace zero", {"workspace": 0}, "workspace: expected a positive integer"),
    ("workspace bool", {"workspace": True}, "workspace: expected"),
    ("workspace NaN", {"workspace": [[np.nan, 0.0, 0.0]]}, "workspace: the coordinate"),
    ("title", {"title": 3}, "title: expected a str or None"),
    ("max_frames", {"max_frames": 0}, "max_frames: expected a positive integer"),
]


@pytest.mark.parametrize(("case", "change", "message"), BAD, ids=[b[0] for b in BAD])
def test_bad_input_raises_a_value_error_naming_the_argument_before_writing(
    case: str, change: dict[str, Any], message: str, tmp_path: Path
) -> None:
    args: dict[str, Any] = {"robot": LIMITED, "angles": np.zeros((4, 6, 3))}
    args.update(change)
    if isinstance(args["angles"], str):  # "other": a solved trajectory of a three-link robot
        three = tk.Robot(lengths=[1.0, 1.0, 1.0])
        args["angles"] = three.solve_trajectory(tk.helix(3.0, 4), np.zeros((3, 3)))
    robot, angles = args.pop("robot"), args.pop("angles")
    out = tmp_path / "view.html"
    with pytest.raises(ValueError, match=message):
        tk.view(robot, angles, **args).save(out)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("path", "message"),
    [("view.png", r"path: .*view.png: expected an \.html file name"), ("", "path: expected")],
)
def test_save_refuses_a_path_that_is_not_html(path: str, message: str, tmp_path: Path) -> None:
    shown = tk.view(LIMITED, SIX)
    with pytest.raises(ValueError, match=message):
        shown.save(tmp_path / path if path else path)
    assert list(tmp_path.iterdir()) == []


def test_without_plotly_view_says_how_to_install_it(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "plotly.io", None)
    with pytest.raises(ImportError, match=re.escape("pip install trunk-kinematics[view]")):
        tk.view(LIMITED, SIX)
    with pytest.raises(ValueError, match="angles"):  # bad input is still named first
        tk.view(LIMITED, np.zeros(3))


# --- in a real browser ------------------------------------------------------------------------


def chromium() -> str | None:
    """The system's chromium (``TRUNK_KINEMATICS_CHROMIUM`` to choose another)."""
    chosen = os.environ.get("TRUNK_KINEMATICS_CHROMIUM")
    if chosen:
        return chosen
    for name in ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"]:
        found = shutil.which(name)
        if found:
            return found
    return None


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Headless chromium driven by playwright (WebGL by SwiftShader, no GPU needed); skipped
    when either is missing, except in CI, which installs both."""
    executable = chromium()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    if executable is None or sync_playwright is None:
        missing = "chromium" if executable is None else "playwright"
        reason = (
            f"the browser test needs {missing}: apt-get install chromium and "
            "pip install playwright (CI does both)"
        )
        if os.environ.get("CI"):
            pytest.fail(reason)
        pytest.skip(reason)
    with sync_playwright() as driver:
        launched = driver.chromium.launch(
            executable_path=executable,
            headless=True,
            args=["--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader"],
        )
        yield launched
        launched.close()


class Page:
    """One page with the network blocked (any request but file:, data: and blob: is aborted and
    recorded) and its console errors and uncaught exceptions recorded."""

    def __init__(self, browser: Any) -> None:
        self.page = browser.new_page(viewport={"width": 1000, "height": 760})
        self.errors: list[str] = []
        self.blocked: list[str] = []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.route("**/*", self._route)

    def _route(self, route: Any) -> None:
        url = route.request.url
        if url.startswith(("file:", "data:", "blob:", "about:")):
            route.continue_()
        else:
            self.blocked.append(url)
            route.abort()

    def ready(self) -> None:
        """Wait until plotly has drawn the scene."""
        self.page.wait_for_function(
            "() => { const g = document.querySelector('.js-plotly-plot');"
            " return g && g._fullLayout && g._fullLayout.scene && g._fullLayout.scene._scene; }",
            timeout=180_000,
        )

    def js(self, body: str) -> Any:
        return self.page.evaluate(
            "() => { const g = document.querySelector('.js-plotly-plot'); " + body + " }"
        )

    def links(self) -> np.ndarray:
        """The link ends drawn now, from the page's data."""
        x, y, z = self.js(
            "const t = g.data.find(d => d.name === 'links');"
            " return [Array.from(t.x), Array.from(t.y), Array.from(t.z)];"
        )
        return np.array([x, y, z], dtype=np.float64).T

    def canvas(self) -> dict[str, float]:
        box: dict[str, float] = self.page.locator(
            ".js-plotly-plot .gl-container canvas"
        ).first.bounding_box()
        return box

    def on_screen(self, points: np.ndarray) -> np.ndarray:
        """Page coordinates (m, 2) of data points (m, 3), through the scene's camera."""
        camera = self.js(
            "const s = g._fullLayout.scene._scene, c = s.glplot.cameraParams;"
            " return [Array.from(c.projection), Array.from(c.view), Array.from(c.model),"
            " s.dataScale];"
        )
        projection, view, model = (
            np.array(m, dtype=np.float64).reshape(4, 4).T for m in camera[:3]
        )
        scaled = np.concatenate([points * np.array(camera[3]), np.ones((len(points), 1))], axis=1)
        clip = (projection @ view @ model @ scaled.T).T
        ndc = clip[:, :2] / clip[:, 3:4]
        box = self.canvas()
        return np.stack(
            [
                box["x"] + (ndc[:, 0] + 1.0) / 2.0 * box["width"],
                box["y"] + (1.0 - ndc[:, 1]) / 2.0 * box["height"],
            ],
            axis=1,
        )

    def hover(self, x: float, y: float) -> str:
        """The hover label's text with the mouse at (x, y) (a screenshot makes the scene
        render its picking pass)."""
        self.page.mouse.move(x, y)
        self.page.wait_for_timeout(300)
        self.page.screenshot()
        text: str = self.page.evaluate(
            "() => Array.from(document.querySelectorAll('.hovertext'))"
            ".map(e => e.textContent).join(' | ')"
        )
        return text.replace("\u200b", "")

    def scene(self) -> np.ndarray:
        """A screenshot (RGB) of the 3-D scene."""
        from PIL import Image

        png = self.page.screenshot(clip=self.canvas())
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int32)


def robot_pixels(rgb: np.ndarray) -> int:
    """Pixels of the links' colour (#2c3e50)."""
    return int((np.abs(rgb - np.array([0x2C, 0x3E, 0x50])).max(axis=2) <= 12).sum())


def test_the_saved_view_works_offline_in_a_browser(browser: Any, tmp_path: Path) -> None:
    traj = solved()
    shown = tk.view(LIMITED, traj, goals=GOALS, obstacles=OBSTACLE, max_frames=200)
    assert shown.steps[-1] == 399 and len(shown.steps) == 200
    out = shown.save(tmp_path / "motion.html")
    page = Page(browser)
    page.page.goto(out.resolve().as_uri())
    page.ready()
    page.page.wait_for_timeout(500)

    tolerance = 1e-5 * LIMITED.total_length
    np.testing.assert_allclose(page.links(), LIMITED.fk(traj.angles[0]).positions, atol=tolerance)
    labels = page.js("return g.layout.sliders[0].steps.map(s => s.label);")
    assert labels == [str(s + 1) for s in shown.steps]  # steps counted from 1
    assert "400 steps; 200 embedded" in page.page.inner_text("body")
    first = page.scene()

    # The play button moves the steps on; the pause button stops them.
    page.page.get_by_text("▶").click()
    page.page.wait_for_function(
        "() => document.querySelector('.js-plotly-plot').layout.sliders[0].active >= 3",
        timeout=120_000,
    )
    page.page.get_by_text("❚❚").click()
    page.page.wait_for_timeout(500)

    # Drag the slider's handle to the right end of its rail: the last frame is drawn.
    rail = page.page.locator(".slider-rail-rect").bounding_box()
    grip = page.page.locator(".slider-grip-rect").bounding_box()
    page.page.mouse.move(grip["x"] + grip["width"] / 2, grip["y"] + grip["height"] / 2)
    page.page.mouse.down()
    page.page.mouse.move(rail["x"] + rail["width"] + 20, rail["y"] + rail["height"] / 2, steps=8)
    page.page.mouse.up()
    page.page.wait_for_function(
        "() => { const g = document.querySelector('.js-plotly-plot');"
        " return g.layout.sliders[0].active === g.layout.sliders[0].steps.length - 1; }",
        timeout=60_000,
    )
    page.page.wait_for_function(
        "() => { const g = document.querySelector('.js-plotly-plot');"
        " return g.layout.title.text.includes('step 400 of 400'); }",
        timeout=60_000,
    )
    page.page.wait_for_timeout(500)
    np.testing.assert_allclose(page.links(), LIMITED.fk(traj.angles[-1]).positions, atol=tolerance)
    assert "step 400" in page.page.inner_text("body")
    last = page.scene()

    # Hovering a joint names its link and shows its angles and their margins to the limits.
    positions = LIMITED.fk(traj.angles[-1]).positions
    named = 0
    for i, (x, y) in enumerate(page.on_screen(positions[:-1])):
        text = page.hover(float(x), float(y))
        if text.startswith(f"link {i + 1} "):
            named += 1
            for axis, angle in zip("xyz", np.degrees(traj.angles[-1][i]), strict=True):
                found = re.search(
                    rf"t{axis} (-?[\d.]+)° in \[-45.8, 45.8\]°: (-?[\d.]+)° to spare", text
                )
                assert found, text
                assert abs(float(found[1]) - angle) < 0.006
                assert abs(float(found[2]) - (np.degrees(0.8) - abs(angle))) < 0.06
            assert "nearness to a limit" in text and "clearance to obstacles" in text
    assert named >= 4, "the joints' hover labels"
    page.page.mouse.move(1, 1)

    # Not blank: the links' pixels are there, they moved, and they go with the links.
    assert last.std() > 10.0
    assert robot_pixels(last) > 300, robot_pixels(last)
    assert (np.abs(first - last).max(axis=2) > 30).sum() > 100
    if os.environ.get("TRUNK_KINEMATICS_WRITE_SCREENSHOT") == "1":
        SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
        page.page.screenshot(path=str(SCREENSHOT))
    page.js(
        "return Plotly.restyle(g, {visible: false}, [g.data.findIndex(d => d.name === 'links')]);"
    )
    page.page.wait_for_timeout(500)
    hidden = robot_pixels(page.scene())
    print("robot pixels", robot_pixels(first), robot_pixels(last), hidden)
    assert hidden < robot_pixels(last) / 10

    assert page.errors == []
    assert page.blocked == []
    page.page.close()


def test_the_jupyter_html_works_offline_in_a_browser(browser: Any) -> None:
    angles = wavy(LIMITED, 20)
    html = tk.view(LIMITED, angles, workspace=500)._repr_mimebundle_()["text/html"]
    page = Page(browser)
    page.page.set_content(f"<!DOCTYPE html><html><body>{html}</body></html>")
    page.ready()
    page.page.wait_for_timeout(500)
    np.testing.assert_allclose(page.links(), LIMITED.fk(angles[0]).positions, atol=1e-4)
    assert robot_pixels(page.scene()) > 300
    assert page.errors == [] and page.blocked == []
    page.page.close()


def test_the_embedded_frames_can_be_read_back_as_json(tmp_path: Path) -> None:
    """The page's figure is plain JSON: its frames parse and hold the step names."""
    out = tk.view(LIMITED, wavy(LIMITED, 12)).save(tmp_path / "v.html")
    html = out.read_text(encoding="utf-8")
    names = re.findall(r'"name": ?"(\d+)", ?"data"', html)
    assert names == [str(k) for k in range(12)]
    json.dumps(tk.view(LIMITED, wavy(LIMITED, 3)).spec)  # no numpy object left


# --- the command line -------------------------------------------------------------------------


def cli(argv: list[str]) -> int:
    from trunk_kinematics.cli import main

    return main(argv)


def one_error_line(capsys: pytest.CaptureFixture[str], *parts: str) -> None:
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("trunk-kinematics: error: "), err
    for part in parts:
        assert part in lines[0], err


def test_cli_view_of_a_solved_trajectory_is_the_python_view(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot_file = ROOT / "robots" / "table1.toml"
    robot = tk.Robot.load(robot_file)
    goals = tk.helix(robot.total_length, 50)
    np.save(tmp_path / "goals.npy", goals)
    solved_file = tmp_path / "out.npz"
    assert (
        cli(
            [
                "trajectory",
                "--robot",
                str(robot_file),
                "--goals",
                str(tmp_path / "goals.npy"),
                "-o",
                str(solved_file),
            ]
        )
        == 0
    )
    out = tmp_path / "view.html"
    assert (
        cli(["view", "--robot", str(robot_file), "--trajectory", str(solved_file), "-o", str(out)])
        == 0
    )
    assert f"view of 50 step(s); written to {out}" in capsys.readouterr().out
    with np.load(solved_file) as saved:
        angles = saved["angles"]
    assert out.read_text(encoding="utf-8") == tk.view(robot, angles, goals=goals).to_html()


def test_cli_view_of_angles_and_of_one_configuration(tmp_path: Path) -> None:
    robot_file = ROOT / "robots" / "table1.toml"
    robot = tk.Robot.load(robot_file)
    np.save(tmp_path / "one.npy", tk.Robot.table1_angles())
    np.save(tmp_path / "many.npy", wavy(robot, 30))
    for name, steps in [("one", 1), ("many", 30)]:
        out = tmp_path / f"{name}.html"
        assert (
            cli(
                [
                    "view",
                    "--robot",
                    str(robot_file),
                    "--angles",
                    str(tmp_path / f"{name}.npy"),
                    "-o",
                    str(out),
                ]
            )
            == 0
        )
        html = out.read_text(encoding="utf-8")
        assert f"{steps} step{'s' if steps > 1 else ''}, all embedded" in html
        assert bool(re.search(r'"prefix": ?"step "', html)) == (steps > 1)  # the slider


def test_cli_view_refuses_a_trajectory_of_another_robot_before_writing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    three = tmp_path / "three.toml"
    tk.Robot(lengths=[1.0, 1.0, 1.0]).save(three)
    np.save(tmp_path / "goals.npy", tk.helix(3.0, 5))
    solved_file = tmp_path / "three.npz"
    assert (
        cli(
            [
                "trajectory",
                "--robot",
                str(three),
                "--goals",
                str(tmp_path / "goals.npy"),
                "-o",
                str(solved_file),
            ]
        )
        == 0
    )
    capsys.readouterr()
    out = tmp_path / "view.html"
    table1 = str(ROOT / "robots" / "table1.toml")
    assert cli(["view", "--robot", table1, "--trajectory", str(solved_file), "-o", str(out)]) == 2
    one_error_line(capsys, "three.npz: angles of shape (5, 3, 3) do not fit a robot of 6 links")
    np.save(tmp_path / "bad.npy", np.full((6, 3), np.nan))
    assert (
        cli(["view", "--robot", table1, "--angles", str(tmp_path / "bad.npy"), "-o", str(out)]) == 2
    )
    one_error_line(capsys, "configuration 1, link 1 has an angle that is not finite")
    assert (
        cli(
            ["view", "--robot", table1, "--trajectory", str(tmp_path / "goals.npy"), "-o", str(out)]
        )
        == 2
    )
    one_error_line(capsys, "--trajectory", "expected a .npz file")
    assert (
        cli(["view", "--robot", table1, "--trajectory", str(tmp_path / "none.npz"), "-o", str(out)])
        == 2
    )
    one_error_line(capsys, "--trajectory: no such file:")
    assert (
        cli(["view", "--robot", table1, "--angles", str(tmp_path / "bad.npy"), "-o", "v.png"]) == 2
    )
    one_error_line(capsys, "-o: v.png: expected a .html or .htm file name")
    np.savez(tmp_path / "other.npz", goals=np.zeros((3, 3)))
    assert (
        cli(
            ["view", "--robot", table1, "--trajectory", str(tmp_path / "other.npz"), "-o", str(out)]
        )
        == 2
    )
    one_error_line(capsys, "no array 'angles'")
    with pytest.raises(SystemExit) as exc:
        cli(["view", "--robot", table1, "--angles", "a.npy", "--trajectory", "t.npz"])
    assert exc.value.code == 2
    assert not out.exists()


def test_the_demo_writes_demo_html(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli(["demo"]) == 0
    assert "interactive 3-D view of the trajectory: demo.html" in capsys.readouterr().out
    html = (tmp_path / "demo.html").read_text(encoding="utf-8")
    assert "200 steps, all embedded" in html and "<title>The paper&#x27;s" not in html
    assert "The paper's six-link robot (Table 1) along a helix of goals" in html


def test_the_demo_without_plotly_prints_a_note(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import importlib.util

    monkeypatch.chdir(tmp_path)
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "plotly" else real(name, *a)
    )
    assert cli(["demo"]) == 0
    notes = [line for line in capsys.readouterr().out.splitlines() if "demo.html" in line]
    assert notes == [
        "note: demo.html not written: pip install trunk-kinematics[view] for the viewer"
    ]
    assert not (tmp_path / "demo.html").exists()
    assert cli(["view", "--robot", str(ROOT / "robots" / "table1.toml"), "--angles", "a.npy"]) == 1
    one_error_line(capsys, "the viewer needs plotly: pip install trunk-kinematics[view]")


def test_cli_view_has_help(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli(["view", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "usage: trunk-kinematics view" in out and "--trajectory OUT.npz" in out


# --- the feed axis ----------------------------------------------------------------------------


FED = tk.Robot(lengths=[1.0, 0.8, 1.2, 1.0], feed=(1.0, 3.5), name="fed")


def test_plain_angles_at_given_depths_are_drawn_on_the_feed_axis_with_the_port() -> None:
    angles = wavy(FED, 25)
    depths = np.linspace(1.0, 3.5, 25)
    shown = tk.view(FED, angles, depths=depths)
    spec = shown.spec
    assert trace(spec, "port (feed along z)")
    tolerance = 1e-5 * FED.total_length
    for k in [0, 7, 24]:
        frame = spec["frames"][k]
        want = FED.positions_at(angles[k], float(depths[k]))
        # Independently: the plain link ends with the base at (0, 0, depth - L).
        base = np.array([0.0, 0.0, depths[k] - FED.total_length])
        np.testing.assert_allclose(want, FED.fk(angles[k]).positions + base, atol=1e-12)
        np.testing.assert_allclose(xyz(drawn(spec, frame, "links")), want, atol=tolerance)
        np.testing.assert_allclose(shown.positions[k], want, atol=1e-12)
        np.testing.assert_allclose(
            xyz(drawn(spec, frame, "end effector"))[0], want[-1], atol=tolerance
        )
    # One number is the depth of every step; one configuration takes a number too.
    same = tk.view(FED, angles, depths=2.0)
    for k in [0, 24]:
        want = FED.fk(angles[k], depth=2.0).positions
        np.testing.assert_allclose(same.positions[k], want, atol=1e-12)
    one = tk.view(FED, angles[3], depths=1.5)
    np.testing.assert_allclose(
        xyz(trace(one.spec, "links")), FED.fk(angles[3], depth=1.5).positions, atol=tolerance
    )
    assert trace(one.spec, "port (feed along z)")
    # A follow_the_leader trajectory is drawn as with its own depths, given or carried.
    s = np.linspace(0.0, 1.0, 300)
    path = np.stack([0.6 * np.sin(2 * s), 0 * s, 4.0 * s], axis=1)
    traj = FED.follow_the_leader(path, np.linspace(1.0, 3.5, 12))
    assert traj.depths is not None
    carried = tk.view(FED, traj, path=path)
    given = tk.view(FED, traj.angles, depths=traj.depths, path=path)
    np.testing.assert_array_equal(carried.positions, given.positions)


def test_depths_of_a_view_are_checked_against_the_travel() -> None:
    angles = wavy(FED, 5)
    cases: list[tuple[Any, str]] = [
        (0.5, r"^depths: depth 0 is 0.5, outside \[1, 3.5\] \(the robot's feed range\)"),
        ([1.0, 2.0, 3.0, 4.0, 2.0], r"^depths: depth 3 is 4"),
        ([1.0, 2.0], r"^depths: expected a number or \(5,\) depths, one per step"),
        ([1.0, np.nan, 1.0, 1.0, 1.0], r"^depths: "),
        ("deep", r"^depths: "),
    ]
    for depths, message in cases:
        with pytest.raises(ValueError, match=message):
            tk.view(FED, angles, depths=depths)
    s = np.linspace(0.0, 1.0, 100)
    traj = FED.follow_the_leader(np.stack([0 * s, 0 * s, 4.0 * s], axis=1), [1.0, 2.0])
    with pytest.raises(ValueError, match=r"^depths: the Trajectory carries its own depths"):
        tk.view(FED, traj, depths=[1.0, 2.0])
    # A robot without a feed axis takes depths within [0, L].
    plain = tk.Robot(lengths=[1.0, 1.0])
    shown = tk.view(plain, np.zeros((2, 3)), depths=0.5)
    np.testing.assert_allclose(shown.positions[0][:, 2], [-1.5, -0.5, 0.5], atol=1e-12)
    with pytest.raises(ValueError, match=r"^depths: depth 0 is 2.5, outside \[0, 2\]"):
        tk.view(plain, np.zeros((2, 3)), depths=2.5)


def test_cli_view_of_a_follow_file_draws_its_depths_and_path(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot_file = tmp_path / "fed.toml"
    FED.save(robot_file)
    s = np.linspace(0.0, 1.0, 300)
    path = np.stack([0.6 * np.sin(2 * s), 0.2 * s, 4.0 * s], axis=1)
    np.save(tmp_path / "path.npy", path)
    followed = tmp_path / "follow.npz"
    args = ["--robot", str(robot_file)]
    assert (
        cli(
            ["follow", *args, "--path", str(tmp_path / "path.npy"), "--steps", "9"]
            + ["-o", str(followed)]
        )
        == 0
    )
    out = tmp_path / "view.html"
    assert cli(["view", *args, "--trajectory", str(followed), "-o", str(out)]) == 0
    assert "view of 9 step(s)" in capsys.readouterr().out
    with np.load(followed) as saved:
        angles, depths = saved["angles"], saved["depths"]
        np.testing.assert_array_equal(saved["path"], path)
    np.testing.assert_array_equal(depths, np.linspace(1.0, 3.5, 9))
    shown = tk.view(FED, angles, depths=depths, path=path)
    assert out.read_text(encoding="utf-8") == shown.to_html()
    for k in range(9):
        np.testing.assert_allclose(
            shown.positions[k], FED.positions_at(angles[k], float(depths[k])), atol=1e-12
        )
    # Depths outside the robot's travel (a motion of another robot) are refused, naming the file.
    np.savez(tmp_path / "other.npz", angles=angles, depths=depths + 0.5, path=path)
    assert cli(["view", *args, "--trajectory", str(tmp_path / "other.npz"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "other.npz: depths: depth 7 is 3.6875, outside [1, 3.5]" in err
    np.savez(tmp_path / "short.npz", angles=angles, depths=depths[:3])
    assert cli(["view", *args, "--trajectory", str(tmp_path / "short.npz"), "-o", str(out)]) == 2
    assert "depths of shape (3,) for 9 steps" in capsys.readouterr().err
    np.savez(tmp_path / "flat.npz", angles=angles, path=path[:, :2])
    assert cli(["view", *args, "--trajectory", str(tmp_path / "flat.npz"), "-o", str(out)]) == 2
    assert "path of shape (300, 2)" in capsys.readouterr().err

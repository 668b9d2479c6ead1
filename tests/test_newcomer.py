"""What a new user meets first: the install and quick start of the README and the docs, results
that pickle, index and compare like the values they hold, and robots that say what they are."""

from __future__ import annotations

import copy
import importlib.metadata
import pickle
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import trunk_kinematics as tk

ROOT = Path(__file__).parents[1]
README = ROOT / "README.md"
EXAMPLE = ROOT / "crates" / "trunk-kinematics" / "examples" / "quick_start.rs"
PAGES = [
    README,
    ROOT / "crates" / "trunk-kinematics" / "README.md",
    *sorted((ROOT / "docs").glob("*.md")),
]


def blocks(path: Path, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", path.read_text(encoding="utf-8"), re.DOTALL)


# --- The Rust install and quick start ---------------------------------------------------------


def test_the_rust_dependency_lines_name_the_repository_not_a_registry_version() -> None:
    """The crate is not on crates.io: every `trunk-kinematics = ...` line of the pages is a git or
    a path dependency, and no page links docs.rs or tells to `cargo add` it from the registry."""
    seen = 0
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        assert "docs.rs" not in text, page
        assert not re.search(r"cargo add trunk-kinematics(?! --git)", text), page
        for block in blocks(page, "toml"):
            for line in block.splitlines():
                line = line.lstrip("# ")
                if line.startswith("trunk-kinematics ="):
                    seen += 1
                    value = line.split("=", 1)[1].strip()
                    assert re.fullmatch(r"\{ (git|path) = \"[^\"]+\" \}", value), (page, line)
    assert seen >= 4


def test_the_readme_rust_quick_start_is_the_example_program() -> None:
    """The README shows `examples/quick_start.rs` (which `cargo test` compiles and `cargo run
    --example quick_start` runs) as it is, without its first doc line."""
    (rust,) = blocks(README, "rust")
    source = EXAMPLE.read_text(encoding="utf-8")
    assert source.startswith("//! ")
    assert rust == source.split("\n", 2)[2]
    assert "fn main() -> Result<(), trunk_kinematics::Error>" in rust
    assert "cargo run -p trunk-kinematics --example quick_start" in README.read_text(
        encoding="utf-8"
    ).replace("\n", " ")


def test_no_page_shows_doctest_scaffolding() -> None:
    """Hidden doctest lines (`# Ok::<...>`, `# fn main`) are shown literally by mkdocs and
    GitHub: every Rust block of the pages is a whole program with its own `fn main`."""
    for page in PAGES:
        for block in blocks(page, "rust"):
            assert not re.search(r"^\s*# ", block, re.MULTILINE), page
            assert "fn main()" in block, page


# --- Statuses compare naturally ------------------------------------------------------------

SIX = tk.Robot.paper_six_link()
# Reachable goals, one out of reach (unreachable) and reachable ones again.
MIXED = np.concatenate([tk.helix(6.0, 5), [[0.0, 0.0, 9.0]], tk.helix(6.0, 4)])


def test_a_trajectorys_status_compares_with_names_members_and_codes() -> None:
    traj = SIX.solve_trajectory(MIXED)
    codes = np.asarray(traj.status).view(np.ndarray)
    expected = codes == 0
    assert expected.sum() == 9 and not expected[5]
    for same in ("converged", tk.Status.CONVERGED, 0):
        mask = traj.status == same
        assert type(mask) is np.ndarray and mask.dtype == np.bool_
        np.testing.assert_array_equal(mask, expected)
        np.testing.assert_array_equal(traj.status != same, ~expected)
    np.testing.assert_array_equal(traj.status == "unreachable", codes == 1)
    np.testing.assert_array_equal(traj.converged, expected)
    names = [tk.STATUS_NAMES[c] for c in codes]
    np.testing.assert_array_equal(traj.status == names, np.ones(len(codes), bool))
    with pytest.raises(ValueError, match=r"not a status name: 'convergd'"):
        _ = traj.status == "convergd"
    # One element is a Status, which compares with its name.
    assert traj.status[5] == "unreachable" and traj.status[5] is tk.Status.UNREACHABLE
    assert [str(s) for s in traj.status] == names
    # A batch of trajectories: the same, element by element.
    batch = SIX.solve_batch(np.stack([MIXED, MIXED[::-1]]))
    np.testing.assert_array_equal(batch.status == "converged", np.asarray(batch.status) == 0)


def test_a_trajectorys_repr_says_how_many_steps_converged() -> None:
    traj = SIX.solve_trajectory(MIXED)
    assert repr(traj) == "Trajectory(shape=(10,), n=6, converged=9 of 10, unreachable=1)"
    assert repr(SIX.solve_trajectory(tk.helix(6.0, 3))).endswith("converged=3 of 3)")


# --- Results pickle, copy, index and iterate ------------------------------------------------


def same_bits(a: object, b: object) -> bool:
    x, y = np.asarray(a), np.asarray(b)
    return x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()


SOLUTION_FIELDS = ("angles", "corrections", "sequences", "rolls", "error", "iterations")
TRAJECTORY_FIELDS = (*SOLUTION_FIELDS, "status")


def round_trips(value: object) -> list[object]:
    return [pickle.loads(pickle.dumps(value)), copy.deepcopy(value), copy.copy(value)]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    steps=st.integers(1, 12),
    scale=st.floats(0.2, 1.7),
    method=st.sampled_from(["geometric", "paper", "dls", "rm"]),
    limited=st.booleans(),
)
def test_results_pickle_and_copy_exactly(
    steps: int, scale: float, method: str, limited: bool
) -> None:
    """Every result comes back bit for bit (NaN corrections of the baselines included), with
    equal statuses: random trajectories (some goals beyond reach), every method, with and
    without limits."""
    robot = (
        tk.Robot(lengths=[1.0] * 6, angle_limits=[[[-0.7, 0.6]] * 3] * 6, name="lim", units="m")
        if limited
        else SIX
    )
    goals = tk.helix(6.0, steps) * scale
    traj = robot.solve_trajectory(goals, method=method)  # type: ignore[arg-type]
    for back in round_trips(traj):
        assert isinstance(back, tk.Trajectory)
        for field in TRAJECTORY_FIELDS:
            assert same_bits(getattr(back, field), getattr(traj, field)), field
        assert repr(back) == repr(traj)
        assert back[-1].within_limits == traj[-1].within_limits
    sol = robot.solve(goals[-1], method=method)  # type: ignore[arg-type]
    for back in round_trips(sol):
        assert isinstance(back, tk.Solution)
        for field in SOLUTION_FIELDS:
            assert same_bits(getattr(back, field), getattr(sol, field)), field
        assert back.status == sol.status and back.within_limits == sol.within_limits
    pose = robot.fk(traj.angles[-1])
    for back in round_trips(pose):
        assert isinstance(back, tk.Pose)
        for field in ("positions", "projections", "rotations", "local_rotations", "end"):
            assert same_bits(getattr(back, field), getattr(pose, field)), field
    step = robot.correct(traj.angles[0], pose.projections)
    for back in round_trips(step):
        assert isinstance(back, tk.Step)
        for field in ("corrections", "sequences", "angles", "local_rotations"):
            assert same_bits(getattr(back, field), getattr(step, field)), field
        assert back.within_limits == step.within_limits


def test_a_trajectory_is_a_sequence_of_its_steps() -> None:
    goals = np.concatenate([MIXED, tk.helix(6.0, 20)])
    batch = SIX.solve_batch(goals)  # independent problems: each step is robot.solve's answer
    assert len(batch) == 30
    for k in (0, 5, 17, -1, -30):
        step = batch[k]
        assert isinstance(step, tk.Solution)
        alone = SIX.solve(goals[k])
        for field in ("angles", "error", "iterations"):
            assert same_bits(getattr(step, field), getattr(alone, field)), (k, field)
        assert step.status == alone.status and step.within_limits == alone.within_limits
        for field in ("angles", "corrections", "sequences", "rolls"):
            assert same_bits(getattr(step, field), getattr(batch, field)[k]), (k, field)
        assert same_bits(np.float64(step.error), batch.error[k])
        assert step.iterations == batch.iterations[k]
    part = batch[10:20]
    assert isinstance(part, tk.Trajectory) and len(part) == 10
    for field in TRAJECTORY_FIELDS:
        assert same_bits(getattr(part, field), getattr(batch, field)[10:20]), field
    assert (part.status == "converged").all()
    masked = batch[batch.status != "converged"]
    assert len(masked) == 1 and masked[0].status == "unreachable"
    assert [s.iterations for s in batch] == batch.iterations.tolist()
    for bad in (30, -31):
        with pytest.raises(IndexError):
            batch[bad]
    with pytest.raises(IndexError):
        batch[..., 0]
    # (B, T): a row is a trajectory, two indices a step.
    rows = SIX.solve_batch(np.stack([MIXED, MIXED]))
    assert isinstance(rows[1], tk.Trajectory) and len(rows[1]) == len(MIXED)
    assert same_bits(rows[1, 3].angles, rows.angles[1, 3])
    assert len(list(rows)) == 2


def test_a_trajectory_steps_say_whether_they_lie_within_the_limits() -> None:
    robot = tk.Robot(lengths=[1.0] * 6, angle_limits=[[[-0.4, 0.4]] * 3] * 6)
    traj = robot.solve_batch(tk.helix(6.0, 40) * 1.3, method="dls")
    for k, step in enumerate(traj):
        inside = bool(
            (
                (traj.angles[k] >= robot.angle_limits[..., 0] - 1e-9)
                & (traj.angles[k] <= robot.angle_limits[..., 1] + 1e-9)
            ).all()
        )
        assert step.within_limits == inside
        if step.status == "outside_limits":
            assert not step.within_limits
        if step.status == "converged":
            assert step.within_limits


# --- The pictures and the viewer take a Trajectory ------------------------------------------


def test_animate_and_plot_take_a_trajectory(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    traj = SIX.solve_trajectory(tk.helix(6.0, 4))
    one = tk.animate(SIX, traj, tmp_path / "traj.gif")
    other = tk.animate(SIX, traj.angles, tmp_path / "array.gif")
    assert one.read_bytes() == other.read_bytes()
    ax = tk.plot(SIX, traj)
    expected = tk.plot(SIX, traj.angles[-1])
    np.testing.assert_array_equal(ax.lines[0].get_data_3d(), expected.lines[0].get_data_3d())
    rows = SIX.solve_batch(np.stack([tk.helix(6.0, 3)] * 2))
    with pytest.raises(ValueError, match=r"trajectory: .*pass one row"):
        tk.animate(SIX, rows, tmp_path / "rows.gif")
    tk.animate(SIX, rows[1], tmp_path / "row.gif")


# --- Robots say what they are ---------------------------------------------------------------

FACED = tk.Robot.from_toml(
    """
name = "faced"
units = "mm"
[[links]]
length = 2.0
end_face_rpy = [0.5, 0.0, 0.0]
bend_limit = 0.7
[[links]]
length = 3.0
angle_limits = [[-0.5, 0.5], [-0.25, 0.75], [0.0, 0.0]]
"""
)


def test_robot_getters_are_read_only_arrays_of_what_it_was_built_from() -> None:
    rx = np.array(
        [[1.0, 0.0, 0.0], [0.0, np.cos(0.5), -np.sin(0.5)], [0.0, np.sin(0.5), np.cos(0.5)]]
    )
    np.testing.assert_allclose(FACED.end_faces[0], rx, atol=1e-15)
    np.testing.assert_array_equal(FACED.end_faces[1], np.eye(3))
    np.testing.assert_array_equal(FACED.bend_limits, [0.7, np.nan])
    np.testing.assert_array_equal(FACED.angle_limits[1], [[-0.5, 0.5], [-0.25, 0.75], [0.0, 0.0]])
    np.testing.assert_array_equal(FACED.locked, [[False] * 3, [False, False, True]])
    for name in (
        "lengths",
        "lines",
        "angle_limits",
        "bend_limits",
        "end_faces",
        "locked",
        "lock_values",
        "braked",
        "dofs",
    ):
        value = getattr(FACED, name)
        assert isinstance(value, np.ndarray) and not value.flags.writeable, name
        with pytest.raises(ValueError, match="read-only"):
            value[0] = 0
    assert tk.Robot.from_toml(FACED.to_toml()) == FACED


def test_robot_repr_shows_name_units_links_and_limits() -> None:
    assert repr(FACED) == (
        'Robot(name="faced", n=2, units="mm", lengths=[2, 3], actions="direct", order="xyz", '
        "angle_limits=[-0.5, 0.75] on 1 of 2 links, bend_limits=0.7 on 1 of 2 links, "
        "dofs=[3, 2], end_faces on 1 of 2 links)"
    )
    long = tk.Robot(lengths=np.arange(1.0, 11.0))
    assert repr(long) == (
        'Robot(n=10, lengths=[1, 2, 3, 4, 5, ..., 9, 10], actions="direct", order="xyz")'
    )


def test_the_viewer_reads_limits_from_the_getters() -> None:
    package = ROOT / "python" / "trunk_kinematics"
    modules = [package / "view.py", *sorted(package.glob("_view_*.py"))]
    assert len(modules) > 1
    for module in modules:
        source = module.read_text(encoding="utf-8")
        for round_trip in ("to_json", "to_toml", "from_json", "from_toml", "json.loads"):
            assert round_trip not in source, module.name


# --- Smaller things ---------------------------------------------------------------------


def test_solve_starts_from_the_neutral_angles_by_default() -> None:
    goal = [1.5, -2.0, 3.0]
    assert same_bits(SIX.solve(goal).angles, SIX.solve(goal, np.zeros((6, 3))).angles)
    # Zero outside a range: the nearest bound.
    shifted = tk.Robot(lengths=[1.0] * 3, angle_limits=[[[0.1, 0.5], [-0.5, 0.5], [-0.5, 0.5]]] * 3)
    start = np.array([[0.1, 0.0, 0.0]] * 3)
    assert same_bits(
        shifted.solve([0.5, 0.5, 2.5]).angles, shifted.solve([0.5, 0.5, 2.5], start).angles
    )
    goals = tk.helix(6.0, 5)
    assert same_bits(
        SIX.solve_trajectory(goals).angles, SIX.solve_trajectory(goals, np.zeros(18)).angles
    )
    assert same_bits(SIX.solve_batch(goals).angles, SIX.solve_batch(goals, np.zeros((6, 3))).angles)


def test_a_configuration_may_be_flat() -> None:
    angles = tk.Robot.table1_angles()
    flat = angles.ravel()
    assert same_bits(SIX.fk(flat).positions, SIX.fk(angles).positions)
    assert same_bits(SIX.end_effector(flat), SIX.end_effector(angles))
    assert same_bits(SIX.jacobian(flat), SIX.jacobian(angles))
    assert same_bits(
        SIX.solve([1.5, -2.0, 3.0], flat).angles, SIX.solve([1.5, -2.0, 3.0], angles).angles
    )
    with pytest.raises(
        ValueError, match=r"angles: expected shape \(6, 3\) or \(18,\), got \(17,\)"
    ):
        SIX.fk(np.zeros(17))


@pytest.mark.parametrize(
    "call",
    [
        lambda: SIX.fk(np.zeros((5, 3))),
        lambda: SIX.fk_batch(np.zeros((2, 5, 3))),
        lambda: SIX.fk_batch(np.zeros((2, 6, 3)), out=np.zeros((2, 6, 3))),
        lambda: SIX.solve([1.0, 2.0]),
        lambda: SIX.solve_trajectory(np.zeros((4, 2))),
        lambda: SIX.solve_batch(np.zeros((2, 4, 2))),
        lambda: SIX.solve_trajectory(np.zeros((4, 3)), directions=np.ones((3, 3))),
        lambda: SIX.fk(np.full((6, 3), np.nan)),
        lambda: tk.Robot(lengths=[1.0, 1.0], angle_limits=np.zeros((2, 3))),
    ],
)
def test_shapes_in_errors_are_written_as_python_tuples(call: Any) -> None:
    with pytest.raises(ValueError) as err:
        call()
    message = str(err.value)
    assert re.search(r"\(\d+(, \d+)*,?\)", message), message
    assert not re.search(r"\[\d+(, \d+)*\]", message), message


def test_to_urdf_names_the_robot_by_its_name() -> None:
    assert '<robot name="faced">' in FACED.to_urdf()
    assert '<robot name="trunk">' in SIX.to_urdf()
    assert '<robot name="other">' in FACED.to_urdf("other")


def test_the_viewer_counts_steps_from_one() -> None:
    pytest.importorskip("plotly")
    traj = SIX.solve_trajectory(tk.helix(6.0, 5))
    spec = tk.view(SIX, traj).spec
    titles = [frame["layout"]["title"]["text"] for frame in spec["frames"]]
    assert "step 1 of 5" in titles[0] and "step 5 of 5" in titles[-1]
    labels = [s["label"] for s in spec["layout"]["sliders"][0]["steps"]]
    assert labels == ["1", "2", "3", "4", "5"]


def test_the_demo_numbers_steps_from_one_and_wraps_angles(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from trunk_kinematics.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    ik = out.split("End-effector IK", 1)[1].split("FK of the solution", 1)[0]
    joints = [line.split() for line in ik.splitlines() if re.match(r"\s+\d\s", line)]
    assert len(joints) == 6
    degrees = np.array([[float(v) for v in row[1:4]] for row in joints])
    assert (degrees > -180).all() and (degrees <= 180).all()
    table = out.split("Goal trajectory", 1)[1].split("steps:", 1)[0]
    steps = [int(line.split()[0]) for line in table.splitlines() if re.match(r"\s*\d+\s+\(", line)]
    assert steps[0] == 1 and steps[-1] == 200


def test_the_package_metadata_names_license_authors_and_home() -> None:
    meta = importlib.metadata.metadata("trunk-kinematics")
    assert meta["License-Expression"] == "MIT OR Apache-2.0"
    assert meta["Author"] or meta["Author-email"]
    assert {Path(f).name for f in meta.get_all("License-File") or []} >= {
        "LICENSE-MIT",
        "LICENSE-APACHE",
    }
    urls = dict(u.split(", ", 1) for u in meta.get_all("Project-URL") or [])
    assert urls["Homepage"].startswith("https://github.com/trunk-kinematics/")


def test_the_first_cargo_test_does_not_build_the_benches() -> None:
    tomllib = pytest.importorskip("tomllib", reason="Python 3.11 or later reads Cargo.toml")
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text(encoding="utf-8"))
    assert "benches" not in cargo["workspace"]["default-members"]
    assert "crates/docs-examples" in cargo["workspace"]["default-members"]
    docs = (ROOT / "crates" / "docs-examples" / "Cargo.toml").read_text(encoding="utf-8")
    assert "criterion" not in docs


def test_a_status_array_prints_and_a_status_formats_as_a_code_or_a_name() -> None:
    robot = tk.Robot(lengths=[1.0] * 3)
    traj = robot.solve_batch(np.array([[0.0, 0.0, 2.5], [0.0, 0.0, 9.0]]), np.zeros((3, 3)))
    assert str(traj.status) == "[0 1]"
    assert repr(traj.status) == "StatusArray([0, 1], dtype=uint8)"
    assert f"{tk.Status.UNREACHABLE}" == "unreachable"
    assert f"{tk.Status.UNREACHABLE:d}" == "1"
    assert f"{tk.Status.UNREACHABLE:>12}" == " unreachable"

"""The command line: the demo runs, errors exit non-zero with one line."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import BinaryIO

import numpy as np
import pytest

import trunk_kinematics as tk
from trunk_kinematics.cli import main

ROBOTS = Path(__file__).resolve().parent.parent / "robots"
TABLE1 = ROBOTS / "table1.toml"


@pytest.fixture(autouse=True)
def in_tmp_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every command runs in a fresh directory (the demo writes demo.png there)."""
    monkeypatch.chdir(tmp_path)


def test_demo_prints_fk_and_the_correction_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    assert "Table 1" in out and "end effector: [0.     0.     1.3497]" in out
    assert "0.7854   -0.6155" in out  # Table 2 row 1, link 1
    assert "branch 2 of\n16" in out
    assert "-0.0000" not in out


def test_installed_command_runs() -> None:
    exe = shutil.which("trunk-kinematics")
    cmd = [exe, "demo"] if exe else [sys.executable, "-m", "trunk_kinematics", "demo"]
    result = subprocess.run(cmd, capture_output=True, text=True, check=True)
    assert "Forward kinematics" in result.stdout


def test_unknown_command_exits_non_zero(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["fly"])
    assert exc.value.code == 2


def is_png(path: Path) -> bool:
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_demo_writes_its_picture(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("matplotlib", reason="matplotlib not installed")
    assert main(["demo"]) == 0
    assert is_png(tmp_path / "demo.png")
    assert "picture of the Table 1 robot: demo.png" in capsys.readouterr().out
    assert main(["demo", "--output", str(tmp_path / "other.png")]) == 0
    assert is_png(tmp_path / "other.png")


def test_installed_demo_command_writes_demo_png(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib", reason="matplotlib not installed")
    exe = shutil.which("trunk-kinematics")
    cmd = [exe, "demo"] if exe else [sys.executable, "-m", "trunk_kinematics", "demo"]
    subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=tmp_path)
    assert is_png(tmp_path / "demo.png")


def test_demo_without_matplotlib_prints_a_note(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    for name in ["matplotlib", "matplotlib.figure", "matplotlib.pyplot"]:
        monkeypatch.setitem(sys.modules, name, None)
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    notes = [line for line in out.splitlines() if line.startswith("note:")]
    assert notes == ["note: demo.png not written: pip install trunk-kinematics[plot] for pictures"]
    assert not (tmp_path / "demo.png").exists()


def test_demo_rejects_a_bad_output(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("matplotlib", reason="matplotlib not installed")
    assert main(["demo", "--output", "demo.txt"]) == 2
    assert_one_error_line(capsys, "--output: demo.txt: expected a .png")
    assert main(["demo", "--output", "no/such/dir/demo.png"]) == 2
    assert_one_error_line(capsys, "no/such/dir/demo.png")


@pytest.mark.parametrize("command", ["demo", "export-urdf", "fk", "solve", "trajectory"])
def test_every_command_has_help(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    assert f"usage: trunk-kinematics {command}" in capsys.readouterr().out


def assert_one_error_line(capsys: pytest.CaptureFixture[str], *parts: str) -> None:
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("trunk-kinematics: error: "), err
    for part in parts:
        assert part in lines[0], err


def test_export_urdf_to_stdout_and_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = tk.Robot.load(TABLE1)
    assert main(["export-urdf", "--robot", str(TABLE1)]) == 0
    assert capsys.readouterr().out == robot.to_urdf("paper-table1")
    out = tmp_path / "six.urdf"
    assert main(["export-urdf", "--robot", str(TABLE1), "--name", "six", "-o", str(out)]) == 0
    assert out.read_text() == robot.to_urdf("six")
    nameless = tmp_path / "nameless.json"
    tk.Robot(lengths=[1.0]).save(nameless)
    assert main(["export-urdf", "--robot", str(nameless)]) == 0
    assert '<robot name="trunk">' in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "parts"),
    [
        (["export-urdf"], ["the following arguments are required: --robot"]),
        (["export-urdf", "--robot", "missing.toml"], ["--robot: no such file: missing.toml"]),
        (["export-urdf", "--robot", "robot.yaml"], ["--robot: robot.yaml: expected a .toml or"]),
        (["export-urdf", "--robot", str(TABLE1), "--name", ""], ["name: must not be empty"]),
        (["export-urdf", "--robot", str(TABLE1), "-o", "no/dir/x.urdf"], ["no/dir/x.urdf"]),
        (["fk", "--robot", str(TABLE1)], ["the following arguments are required: --angles"]),
        (["fk", "--robot", str(TABLE1), "--angles", "none.npy"], ["none.npy"]),
        (["fk", "--robot", str(TABLE1), "--angles", "none.csv"], ["none.csv"]),
        (["fk", "--robot", str(TABLE1), "--angles", "a.txt"], ["expected a .npy or .csv"]),
        (["fk", "--robot", str(TABLE1), "--angles", "a.npy", "-o", "x.json"], [".csv or .npz"]),
        (["fly"], ["invalid choice: 'fly'"]),
    ],
)
def test_bad_input_exits_2_with_one_line(
    argv: list[str], parts: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    try:
        code = main(argv)
    except SystemExit as exc:  # usage errors, from argparse
        code = exc.code  # type: ignore[assignment]
    assert code == 2
    assert_one_error_line(capsys, *parts)


def test_bad_robot_file_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[[links]]\nlenght = 1.0\n")
    assert main(["export-urdf", "--robot", str(bad)]) == 2
    assert_one_error_line(capsys, "bad.toml", "line 2", "unknown field `lenght`")


def table1_csv_text(batch: np.ndarray) -> str:
    return "\n".join(",".join(repr(float(v)) for v in row) for row in batch.reshape(len(batch), -1))


def read_csv_output(text: str) -> np.ndarray:
    lines = text.strip().splitlines()
    assert lines[0].startswith("p0_x,p0_y,p0_z,p1_x") and lines[0].endswith("p6_z")
    return np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


def batch_of_angles() -> np.ndarray:
    rng = np.random.default_rng(6)
    return np.concatenate([tk.Robot.table1_angles()[None], rng.uniform(-1, 1, (3, 6, 3))])


@pytest.mark.parametrize("layout", ["n3", "b_n3", "b_3n", "csv", "csv_header"])
def test_fk_reads_every_angle_layout(
    layout: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = tk.Robot.load(TABLE1)
    angles = batch_of_angles()[:1] if layout == "n3" else batch_of_angles()
    if layout.startswith("csv"):
        path = tmp_path / "angles.csv"
        header = "# radians\n" + ",".join(f"t{i}" for i in range(18)) + "\n"
        path.write_text((header if layout == "csv_header" else "") + table1_csv_text(angles))
    else:
        path = tmp_path / "angles.npy"
        shaped = {"n3": angles[0], "b_n3": angles, "b_3n": angles.reshape(len(angles), 18)}
        np.save(path, shaped[layout])
    assert main(["fk", "--robot", str(TABLE1), "--angles", str(path)]) == 0
    got = read_csv_output(capsys.readouterr().out)
    want = robot.fk_batch(angles).reshape(len(angles), -1)
    np.testing.assert_array_equal(got, want)  # written in full precision


def test_fk_writes_csv_and_npz_files(tmp_path: Path) -> None:
    robot = tk.Robot.load(TABLE1)
    angles = batch_of_angles()
    np.save(tmp_path / "a.npy", angles)
    assert main(["fk", "--robot", str(TABLE1), "--angles", "a.npy", "-o", "out.csv"]) == 0
    got = read_csv_output((tmp_path / "out.csv").read_text())
    np.testing.assert_array_equal(got, robot.fk_batch(angles).reshape(len(angles), -1))
    assert main(["fk", "--robot", str(TABLE1), "--angles", "a.npy", "-o", "out.npz"]) == 0
    with np.load(tmp_path / "out.npz") as out:
        np.testing.assert_array_equal(out["angles"], angles)
        np.testing.assert_array_equal(out["positions"], robot.fk_batch(angles))
        np.testing.assert_array_equal(out["end"], robot.fk_batch(angles)[:, -1])


@pytest.mark.parametrize(
    ("name", "content", "parts"),
    [
        ("a.npy", np.zeros((2, 5, 3)), ["shape (2, 5, 3) do not fit a robot of 6 links"]),
        ("a.npy", np.zeros(17), ["shape (17,)"]),
        ("a.npy", np.array(["x"] * 18), ["expected numbers"]),
        ("a.npy", np.full((6, 3), np.nan), ["not finite"]),
        ("a.npy", b"not a numpy file", ["not a numpy .npy file"]),
        ("a.csv", "1,2,3\n", ["shape (1, 3) do not fit"]),
        ("a.csv", "1,2\n1,2,3\n", ["line 2: 3 columns, the first row has 2"]),
        ("a.csv", "t\nx,y\n", ["line 2, column 1: not a number: 'x'"]),
        ("a.csv", "# nothing\n", ["no rows of angles"]),
        ("a.csv", b"\xff\xfe", ["a.csv"]),
    ],
)
def test_fk_rejects_bad_angle_files(
    name: str, content: object, parts: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / name
    if isinstance(content, np.ndarray):
        np.save(path, content)
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(str(content))
    assert main(["fk", "--robot", str(TABLE1), "--angles", str(path)]) == 2
    assert_one_error_line(capsys, *parts)
    assert capsys.readouterr().out == ""


# --- solve and trajectory ----------------------------------------------------------------


def read_solution_csv(text: str, n: int, steps: bool) -> tuple[list[str], np.ndarray]:
    lines = text.strip().splitlines()
    header = lines[0].split(",")
    first = ["step"] if steps else []
    assert header[: len(first) + 6] == [
        *first,
        *["goal_x", "goal_y", "goal_z", "status", "error", "iterations"],
    ]
    assert header[-1] == f"t{n}_z" and len(header) == len(first) + 6 + 3 * n
    cells = [line.split(",") for line in lines[1:]]
    k = len(first)
    status = [row[k + 3] for row in cells]
    numbers = np.array([[float(v) for j, v in enumerate(row) if j != k + 3] for row in cells])
    return status, numbers


@pytest.mark.parametrize("layout", ["npy", "one_npy", "csv", "csv_header"])
def test_solve_reads_goals_and_matches_solve_batch(
    layout: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = tk.Robot.load(TABLE1)
    goals = np.vstack([tk.helix(6.0, 5), [[0.0, 0.0, 10.0]]])  # the last one is out of reach
    if layout == "one_npy":
        goals = goals[:1]
    path = tmp_path / ("goals.csv" if layout.startswith("csv") else "goals.npy")
    if layout.startswith("csv"):
        header = "x,y,z\n" if layout == "csv_header" else "# goals\n"
        path.write_text(header + table1_csv_text(goals) + "\n")
    else:
        np.save(path, goals[0] if layout == "one_npy" else goals)
    assert main(["solve", "--robot", str(TABLE1), "--goals", str(path)]) == 0
    status, numbers = read_solution_csv(capsys.readouterr().out, 6, steps=False)
    want = robot.solve_batch(goals, np.zeros((6, 3)))
    assert status == [tk.STATUS_NAMES[c] for c in want.status]
    np.testing.assert_array_equal(numbers[:, :3], goals)
    np.testing.assert_array_equal(numbers[:, 3], want.error)
    np.testing.assert_array_equal(numbers[:, 4], want.iterations)
    np.testing.assert_array_equal(numbers[:, 5:], want.angles.reshape(len(goals), -1))
    if layout != "one_npy":
        assert status[-1] == "unreachable" and status[0] == "converged"


def test_solve_options_and_npz_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = tk.Robot.load(TABLE1)
    goals = tk.helix(6.0, 4)
    np.save(tmp_path / "g.npy", goals)
    start = np.full((6, 3), 0.1)
    np.save(tmp_path / "start.npy", start)
    argv = ["solve", "--robot", str(TABLE1), "--goals", "g.npy", "--start", "start.npy"]
    argv += ["--method", "dls", "--tol", "1e-6", "--max-iter", "50", "-o", "out.npz"]
    assert main(argv) == 0
    assert capsys.readouterr().out == "4 goals: 4 converged; written to out.npz\n"
    want = robot.solve_batch(goals, start, method="dls", tol=1e-6, max_iter=50)
    with np.load(tmp_path / "out.npz") as out:
        np.testing.assert_array_equal(out["goals"], goals)
        np.testing.assert_array_equal(out["angles"], want.angles)
        np.testing.assert_array_equal(out["status"], want.status)
        np.testing.assert_array_equal(out["error"], want.error)
        assert out["status_names"].tolist() == tk.STATUS_NAMES
    assert main([*argv[:-1], "out.csv"]) == 0
    status, numbers = read_solution_csv((tmp_path / "out.csv").read_text(), 6, steps=False)
    np.testing.assert_array_equal(numbers[:, 5:], want.angles.reshape(4, -1))


def test_trajectory_matches_solve_trajectory(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = tk.Robot.load(TABLE1)
    goals = tk.helix(6.0, 50)
    np.save(tmp_path / "g.npy", goals)
    start = tk.Robot.table1_angles()
    (tmp_path / "start.csv").write_text(table1_csv_text(start[None]) + "\n")
    argv = ["trajectory", "--robot", str(TABLE1), "--goals", "g.npy", "--start", "start.csv"]
    assert main(argv) == 0
    status, numbers = read_solution_csv(capsys.readouterr().out, 6, steps=True)
    want = robot.solve_trajectory(goals, start)
    np.testing.assert_array_equal(numbers[:, 0], np.arange(50))
    assert status == [tk.STATUS_NAMES[c] for c in want.status]
    np.testing.assert_array_equal(numbers[:, 6:], want.angles.reshape(50, -1))
    assert main([*argv, "-o", "t.npz", "--progress"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "50 goals: 50 converged; written to t.npz\n"
    with np.load(tmp_path / "t.npz") as out:
        np.testing.assert_array_equal(out["angles"], want.angles)
        np.testing.assert_array_equal(out["corrections"], want.corrections)
        np.testing.assert_array_equal(out["sequences"], want.sequences)
        assert out["corrections"].shape == (50, 6, 2) and out["sequences"].dtype == np.uint8
        np.testing.assert_array_equal(out["rolls"], want.rolls)


def test_trajectory_progress_without_tqdm_is_a_note(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "tqdm", None)
    np.save(tmp_path / "g.npy", tk.helix(6.0, 3))
    argv = ["trajectory", "--robot", str(TABLE1), "--goals", "g.npy", "--progress"]
    assert main([*argv, "-o", "t.csv"]) == 0
    assert capsys.readouterr().err == "note: --progress needs tqdm: pip install tqdm\n"
    assert (tmp_path / "t.csv").read_text().count("\n") == 4


@pytest.mark.parametrize("command", ["solve", "trajectory"])
def test_solve_commands_have_help(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert f"usage: trunk-kinematics {command}" in out and "--goals" in out and "--method" in out


@pytest.mark.parametrize("command", ["solve", "trajectory"])
@pytest.mark.parametrize(
    ("extra", "files", "parts"),
    [
        ([], {}, ["the following arguments are required: --goals"]),
        (["--goals", "none.npy"], {}, ["none.npy"]),
        (["--goals", "g.txt"], {"g.txt": "1,2,3"}, ["--goals: g.txt: expected a .npy or .csv"]),
        (["--goals", "g.csv"], {"g.csv": "1,2\n"}, ["goals of shape (1, 2)"]),
        (["--goals", "g.csv"], {"g.csv": "1,2,nan\n"}, ["goal 1 is not finite"]),
        (["--goals", "g.csv"], {"g.csv": "# none\n"}, ["no rows of goals"]),
        (["--goals", "g.npy"], {"g.npy": np.zeros((2, 2, 3))}, ["goals of shape (2, 2, 3)"]),
        (["--goals", "g.csv", "--method", "newton"], {"g.csv": "1,2,3\n"}, ["invalid choice"]),
        (
            ["--goals", "g.csv", "--tol", "-1"],
            {"g.csv": "1,2,3\n"},
            ["argument --tol: expected a positive length, got '-1'"],
        ),
        (
            ["--goals", "g.csv", "--tol", "x"],
            {"g.csv": "1,2,3\n"},
            ["--tol: expected a positive length"],
        ),
        (["--goals", "g.csv", "--max-iter", "-3"], {"g.csv": "1,2,3\n"}, ["non-negative"]),
        (["--goals", "g.csv", "-o", "out.json"], {"g.csv": "1,2,3\n"}, [".csv or .npz"]),
        (["--goals", "g.csv", "--start", "s.csv"], {"g.csv": "1,2,3\n"}, ["s.csv"]),
        (
            ["--goals", "g.csv", "--start", "s.npy"],
            {"g.csv": "1,2,3\n", "s.npy": np.zeros((2, 6, 3))},
            ["--start: s.npy: needs one configuration, got 2"],
        ),
        (
            ["--goals", "g.csv", "--start", "s.npy"],
            {"g.csv": "1,2,3\n", "s.npy": np.zeros((5, 3))},
            ["do not fit a robot of 6 links"],
        ),
    ],
)
def test_solve_commands_reject_bad_input(
    command: str,
    extra: list[str],
    files: dict[str, object],
    parts: list[str],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    for name, content in files.items():
        if isinstance(content, np.ndarray):
            np.save(tmp_path / name, content)
        else:
            (tmp_path / name).write_text(str(content))
    try:
        code = main([command, "--robot", str(TABLE1), *extra])
    except SystemExit as exc:  # usage errors, from argparse
        code = exc.code  # type: ignore[assignment]
    assert code == 2
    assert_one_error_line(capsys, *parts)
    assert capsys.readouterr().out == ""


# --- the demo's IK and trajectory ------------------------------------------------------------


def test_demo_solves_a_goal_and_a_trajectory(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    assert "End-effector IK for the Table 1 robot: goal (1.5, -2, 3)" in out
    assert "status converged, error" in out
    assert "Goal trajectory for the Table 1 robot: 200 goals" in out
    assert "200 steps: 200 converged" in out
    robot = tk.Robot.paper_six_link(1.0)
    sol = robot.solve([1.5, -2.0, 3.0], tk.Robot.table1_angles())
    assert f"iterations {sol.iterations}" in out
    assert "-0.0000" not in out


def test_demo_animate_writes_a_gif(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("matplotlib", reason="matplotlib not installed")
    pytest.importorskip("PIL", reason="pillow not installed")
    assert main(["demo", "--animate", "--output", "pic.png"]) == 0
    assert is_png(tmp_path / "pic.png")
    assert (tmp_path / "pic.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    assert "animation of the trajectory: pic.gif" in capsys.readouterr().out
    from PIL import Image

    with Image.open(tmp_path / "pic.gif") as gif:  # steps 1, 4, ..., 199 and the last, 200
        assert gif.n_frames == len(range(0, 200, 3)) + 1


# --- input checks, atomic outputs, --version --------------------------------------------------


def run_cli(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exc:  # usage errors and --version, from argparse
        return int(exc.code or 0)


@pytest.mark.parametrize(
    ("content", "parts"),
    [
        ("1,2,abc\n", ["g.csv, line 1, column 3: not a number: 'abc'"]),
        ("x,y,z\n1,2,3\n4,five,6\n", ["g.csv, line 3, column 2: not a number: 'five'"]),
        ("x,2,z\n1,2,3\n", ["g.csv, line 1, column 1: not a number: 'x'"]),  # not all names
        ("1 2 3\n4 5 6\n", ["g.csv, line 1, column 1: not a number", "separated by commas"]),
        ("# goals\n\n1,2,3\n4,,6\n", ["g.csv, line 4, column 2: not a number: ''"]),
        ("x,y,z\nx,y,z\n", ["g.csv, line 2, column 1: not a number: 'x'"]),  # one header only
    ],
)
@pytest.mark.parametrize("command", ["solve", "trajectory"])
def test_goal_rows_that_are_not_numbers_name_line_and_column(
    command: str, content: str, parts: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "g.csv").write_text(content)
    argv = [command, "--robot", str(TABLE1), "--goals", "g.csv", "-o", "out.csv"]
    assert run_cli(argv) == 2
    assert_one_error_line(capsys, *parts, f"(see trunk-kinematics {command} --help)")
    assert not (tmp_path / "out.csv").exists()


def test_a_header_of_names_is_skipped(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "g.csv").write_text("goal x, goal y, goal z\n1.5,-2.0,3.0\n")
    assert main(["solve", "--robot", str(TABLE1), "--goals", "g.csv"]) == 0
    status, numbers = read_solution_csv(capsys.readouterr().out, 6, steps=False)
    assert status == ["converged"]
    np.testing.assert_array_equal(numbers[:, :3], [[1.5, -2.0, 3.0]])


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["fk", "--robot", "none.toml", "--angles", "a.csv"], "--robot: no such file: none.toml"),
        (["fk", "--robot", str(TABLE1), "--angles", "none.csv"], "--angles: no such file: none"),
        (["fk", "--robot", str(TABLE1), "--angles", "sub"], "--angles: sub: expected a .npy or"),
        (["fk", "--robot", str(TABLE1), "--angles", "sub.csv"], "--angles: not a file: sub.csv"),
        (["solve", "--robot", str(TABLE1), "--goals", "x.csv"], "--goals: no such file: x.csv"),
        (
            ["solve", "--robot", str(TABLE1), "--goals", "g.csv", "--start", "s.npy"],
            "--start: no such file: s.npy",
        ),
        (
            ["trajectory", "--robot", "none.json", "--goals", "g.csv"],
            "--robot: no such file: none.json",
        ),
        (["export-urdf", "--robot", "none.toml"], "--robot: no such file: none.toml"),
        (
            ["solve", "--robot", str(TABLE1), "--goals", "g.csv", "-o", "nodir/out.csv"],
            "-o: no such folder: nodir (for nodir/out.csv)",
        ),
        (
            ["trajectory", "--robot", str(TABLE1), "--goals", "g.csv", "-o", "nodir/out.npz"],
            "-o: no such folder: nodir",
        ),
        (
            ["fk", "--robot", str(TABLE1), "--angles", "a.csv", "-o", "nodir/p.csv"],
            "-o: no such folder: nodir",
        ),
        (["fk", "--robot", str(TABLE1), "--angles", "a.csv", "-o", "sub.csv"], "is a folder"),
        (
            ["export-urdf", "--robot", str(TABLE1), "-o", "nodir/x.urdf"],
            "-o: no such folder: nodir",
        ),
        (["demo", "--output", "nodir/demo.png"], "--output: no such folder: nodir"),
    ],
)
def test_inputs_and_outputs_are_checked_before_any_work(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "g.csv").write_text("1.5,-2.0,3.0\n")
    (tmp_path / "a.csv").write_text(",".join(["0"] * 18) + "\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub.csv").mkdir()
    before = sorted(p.name for p in tmp_path.iterdir())
    assert run_cli(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""  # nothing was solved, drawn or printed
    lines = captured.err.splitlines()
    assert len(lines) == 1 and message in lines[0], captured.err
    assert lines[0].endswith(f"(see trunk-kinematics {argv[0]} --help)"), captured.err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
@pytest.mark.parametrize("command", ["fk", "solve", "trajectory"])
def test_a_failed_write_leaves_no_partial_file(
    command: str,
    suffix: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import trunk_kinematics.cli as cli

    (tmp_path / "g.csv").write_text("1.5,-2.0,3.0\n")
    (tmp_path / "a.csv").write_text(",".join(["0"] * 18) + "\n")
    out = tmp_path / f"out{suffix}"
    out.write_bytes(b"old")

    def failing(file: BinaryIO, *args: object, **kwargs: object) -> None:
        file.write(b"partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", failing)

    class Text(str):  # a text whose encoding fails: the CSV write stops half-way
        def encode(self, *args: object, **kwargs: object) -> bytes:
            raise OSError(28, "No space left on device")

    if suffix == ".csv":
        real_write = cli.atomic_write_text
        monkeypatch.setattr(
            cli, "atomic_write_text", lambda path, text: real_write(path, Text(text))
        )
    inputs = ["--angles", "a.csv"] if command == "fk" else ["--goals", "g.csv"]
    argv = [command, "--robot", str(TABLE1), *inputs, "-o", out.name]
    assert run_cli(argv) == 2
    assert_one_error_line(capsys, "No space left on device")
    assert out.read_bytes() == b"old"  # the old file untouched, no partial new one
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["g.csv", "a.csv", out.name])


def test_outputs_are_complete_files_with_ordinary_permissions(tmp_path: Path) -> None:
    (tmp_path / "g.csv").write_text("1.5,-2.0,3.0\n")
    assert main(["solve", "--robot", str(TABLE1), "--goals", "g.csv", "-o", "out.npz"]) == 0
    assert main(["export-urdf", "--robot", str(TABLE1), "-o", "t.urdf"]) == 0
    umask = os.umask(0)
    os.umask(umask)
    for name in ["out.npz", "t.urdf"]:
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o666 & ~umask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.csv", "out.npz", "t.urdf"]


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert run_cli(["--version"]) == 0
    assert capsys.readouterr().out == f"trunk-kinematics {tk.__version__}\n"


@pytest.mark.parametrize("command", ["fk", "solve", "trajectory", "export-urdf"])
def test_usage_errors_point_at_the_subcommands_help(
    command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert run_cli([command, "--robot", str(TABLE1), "--bogus"]) == 2
    assert_one_error_line(capsys, f"(see trunk-kinematics {command} --help)")


def test_animate_help_names_the_file_it_writes(capsys: pytest.CaptureFixture[str]) -> None:
    assert run_cli(["demo", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "--output name with the suffix .gif (default: demo.gif)" in out


def test_the_default_start_holds_locked_angles_at_their_values(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = tk.Robot.load(ROBOTS / "braked.toml")
    angles = np.zeros((8, 3))
    angles[:, 0] = 0.3
    goals = robot.end_effector(angles)[None]
    np.save(tmp_path / "g.npy", goals)
    argv = ["solve", "--robot", str(ROBOTS / "braked.toml"), "--goals", str(tmp_path / "g.npy")]
    assert main([*argv, "-o", str(tmp_path / "out.npz")]) == 0
    capsys.readouterr()
    want = robot.solve_batch(goals, robot.lock_values)
    with np.load(tmp_path / "out.npz") as out:
        np.testing.assert_array_equal(out["angles"], want.angles)
        assert (out["angles"][0, 3] == [0.3, 0.0, 0.0]).all()


# --- outputs that are inputs, standard output, confirmations ---------------------------------


def test_an_output_that_is_an_input_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy(TABLE1, "robot.toml")
    robot_text = Path("robot.toml").read_text()
    Path("goals.csv").write_text("1.5,-2.0,3.0\n")
    os.symlink("goals.csv", "link.csv")
    cases = [
        (["export-urdf", "--robot", "robot.toml", "-o", "robot.toml"], "--robot (robot.toml)"),
        (["solve", "--robot", "robot.toml", "--goals", "goals.csv", "-o", "goals.csv"], "--goals"),
        (["trajectory", "--robot", "robot.toml", "--goals", "goals.csv", "-o", "link.csv"], ""),
        (["fk", "--robot", "robot.toml", "--angles", "goals.csv", "-o", "./goals.csv"], ""),
    ]
    for argv, part in cases:
        assert run_cli(argv) == 2
        assert_one_error_line(capsys, "-o: ", "is the input of", part)
    assert Path("robot.toml").read_text() == robot_text
    assert Path("goals.csv").read_text() == "1.5,-2.0,3.0\n"


@pytest.mark.parametrize("command", ["export-urdf", "fk", "solve"])
def test_dash_output_is_standard_output(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    Path("g.csv").write_text("1.5,-2.0,3.0\n")
    Path("a.csv").write_text(",".join(["0"] * 18) + "\n")
    extra = {"export-urdf": [], "fk": ["--angles", "a.csv"], "solve": ["--goals", "g.csv"]}
    assert main([command, "--robot", str(TABLE1), *extra[command], "-o", "-"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(
        "<?xml" if command == "export-urdf" else ("p0_x" if command == "fk" else "goal_x")
    )
    assert not Path("-").exists()


@pytest.mark.parametrize("command", ["export-urdf", "fk", "solve", "trajectory"])
def test_every_file_output_is_confirmed_the_same_way(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    Path("g.csv").write_text("1.5,-2.0,3.0\n")
    Path("a.csv").write_text(",".join(["0"] * 18) + "\n")
    extra = {
        "export-urdf": ["-o", "t.urdf"],
        "fk": ["--angles", "a.csv", "-o", "out.csv"],
        "solve": ["--goals", "g.csv", "-o", "out.csv"],
        "trajectory": ["--goals", "g.csv", "-o", "out.npz"],
    }
    assert main([command, "--robot", str(TABLE1), *extra[command]]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1 and lines[0].endswith(f"; written to {extra[command][-1]}"), lines


# --- errors name the target, early ----------------------------------------------------------


def test_view_into_a_missing_folder_is_refused_before_any_work(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    view_module = sys.modules["trunk_kinematics.view"]

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("the view was built before the output was checked")

    monkeypatch.setattr(view_module, "view", never)
    Path("a.csv").write_text(",".join(["0"] * 18) + "\n")
    argv = ["view", "--robot", str(TABLE1), "--angles", "a.csv", "-o", "/nonexistent/v.html"]
    assert run_cli(argv) == 2
    assert_one_error_line(capsys, "-o: no such folder: /nonexistent")
    assert ".tmp" not in capsys.readouterr().err


def test_a_temporary_that_cannot_be_created_is_reported_as_the_output(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import tempfile

    def refused(*args: object, dir: str = ".", **kwargs: object) -> None:
        raise PermissionError(13, "Permission denied", os.path.join(dir, ".out.csv.ckfdu7so.csv"))

    monkeypatch.setattr(tempfile, "mkstemp", refused)
    Path("g.csv").write_text("1.5,-2.0,3.0\n")
    assert run_cli(["solve", "--robot", str(TABLE1), "--goals", "g.csv", "-o", "out.csv"]) == 2
    assert_one_error_line(capsys, "cannot write out.csv: Permission denied")


# --- the readers: quoted numbers, byte-order marks, separators, .npy headers -----------------


@pytest.mark.parametrize(
    "text",
    [
        '"1.5","-2.0","3.0"\n"1.5","-2.0","3.1"\n',
        "\ufeff1.5,-2.0,3.0\n1.5,-2.0,3.1\n",
        '\ufeff"1.5","-2.0","3.0"\r\n1.5, "-2.0" ,3.1\r\n',
        "x,y,z\n1.5,-2.0,3.0\n1.5,-2.0,3.1\n",
        '"x","y","z"\n# comment\n\n1.5,-2.0,3.0\n1.5,-2.0,3.1\n',
    ],
)
def test_quoted_numbers_and_byte_order_marks_are_read_and_no_row_is_dropped(
    text: str, capsys: pytest.CaptureFixture[str]
) -> None:
    Path("g.csv").write_text(text, encoding="utf-8")
    assert main(["solve", "--robot", str(TABLE1), "--goals", "g.csv"]) == 0
    rows = capsys.readouterr().out.splitlines()[1:]
    assert [row.split(",")[:3] for row in rows] == [["1.5", "-2.0", "3.0"], ["1.5", "-2.0", "3.1"]]


@pytest.mark.parametrize(
    ("text", "part"),
    [
        ('"1.5","-2.0","3.0"\n', None),
        (
            "1.5;-2.0;3.0\n",
            "line 1, column 1: not a number: '1.5;-2.0;3.0' (fields are separated by commas, "
            "not ';')",
        ),
        ("1.5\t-2.0\t3.0\n", "(fields are separated by commas, not tabs)"),
        ("x,y,z\n", "no rows of goals (only the header, line 1)"),
        ("x,y\n1,2,3\n", "line 2: 3 columns, the header (line 1) has 2"),
        ("1,2,3\n4,5\n", "line 2: 2 columns, the first row has 3"),
    ],
)
def test_csv_refusals_name_the_option_file_and_line(
    text: str, part: str | None, capsys: pytest.CaptureFixture[str]
) -> None:
    Path("g.csv").write_text(text)
    code = run_cli(["solve", "--robot", str(TABLE1), "--goals", "g.csv"])
    if part is None:  # a one-line file of quoted numbers is one goal
        assert code == 0
        assert capsys.readouterr().out.splitlines()[1].startswith("1.5,-2.0,3.0,")
    else:
        assert code == 2
        assert_one_error_line(capsys, "--goals: g.csv", part)


def test_npy_refusals_say_what_the_file_is(capsys: pytest.CaptureFixture[str]) -> None:
    Path("text.npy").write_text("1.5,-2.0,3.0\n")
    with open("huge.npy", "wb") as file:  # a header that asks for 134 GiB, and no data
        header = {"shape": (6_000_000_000, 3), "fortran_order": False, "descr": "<f8"}
        np.lib.format.write_array_header_1_0(file, header)
    np.save("objects.npy", np.array([1, "a"], dtype=object), allow_pickle=True)
    for name, part in [
        ("text.npy", "--goals: text.npy: not a numpy .npy file (no .npy header"),
        (
            "huge.npy",
            "--goals: huge.npy: truncated or damaged: its header describes (6000000000, 3)",
        ),
        ("objects.npy", "--goals: objects.npy: expected numbers, got dtype object"),
    ]:
        assert run_cli(["solve", "--robot", str(TABLE1), "--goals", name]) == 2
        assert_one_error_line(capsys, part)


READ_BIG = """
import resource, sys
from pathlib import Path
from trunk_kinematics.cli import read_goals
with open("/proc/self/status") as f:
    size = next(int(x.split()[1]) * 1024 for x in f if x.startswith("VmSize:"))
resource.setrlimit(resource.RLIMIT_AS, (size + int(sys.argv[2]) * 2**20, resource.RLIM_INFINITY))
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
goals = read_goals(Path(sys.argv[1]))
grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base) * 1024
print(goals.shape[0], goals.nbytes, grown)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_the_csv_reader_needs_a_small_multiple_of_the_array(tmp_path: Path) -> None:
    rows = 2_000_000
    goals = np.random.default_rng(0).uniform(-3.0, 3.0, (rows, 3))
    np.savetxt(tmp_path / "big.csv", goals, delimiter=",", fmt="%.6f")
    for reader in ["fast", "line by line"]:
        path = tmp_path / "big.csv"
        if reader != "fast":  # a quoted field: numpy's reader refuses ' "1.5"' with a space
            path = tmp_path / "quoted.csv"
            with open(tmp_path / "big.csv") as src, open(path, "w") as dst:
                dst.write('1.0, "2.0",3.0\n')
                shutil.copyfileobj(src, dst)
        run = subprocess.run(
            [sys.executable, "-c", READ_BIG, str(path), "400"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert run.returncode == 0, (reader, run.stderr[-2000:])
        count, nbytes, grown = map(int, run.stdout.split())
        assert count >= rows and grown < 3 * nbytes, (reader, count, nbytes, grown)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_running_out_of_memory_while_reading_is_one_error_line(tmp_path: Path) -> None:
    np.savetxt(tmp_path / "big.csv", np.ones((1_000_000, 3)), delimiter=",", fmt="%.6f")
    code = """
import resource, sys
from trunk_kinematics.cli import main
with open("/proc/self/status") as f:
    size = next(int(x.split()[1]) * 1024 for x in f if x.startswith("VmSize:"))
resource.setrlimit(resource.RLIMIT_AS, (size + 8 * 2**20, resource.RLIM_INFINITY))
sys.exit(main(["solve", "--robot", sys.argv[1], "--goals", sys.argv[2]]))
"""
    run = subprocess.run(
        [sys.executable, "-c", code, str(TABLE1), str(tmp_path / "big.csv")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 2, run.stderr[-2000:]
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and "not enough memory" in lines[0], run.stderr[-2000:]
    assert lines[0].startswith("trunk-kinematics: error: --goals: "), lines


# --- help and README list every command and format ------------------------------------------


def test_help_and_readme_list_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    import argparse

    from trunk_kinematics.cli import COMMANDS, parser

    subcommands = next(
        a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)
    ).choices
    assert sorted(COMMANDS) == sorted(subcommands)
    assert {"demo", "export-mjcf", "export-urdf", "fk", "solve", "trajectory", "view"} <= set(
        COMMANDS
    )
    assert run_cli(["--help"]) == 0
    top = " ".join(capsys.readouterr().out.split())
    readme = (ROBOTS.parent / "README.md").read_text()
    for name in COMMANDS:
        assert name in top
        assert f"| `trunk-kinematics {name}" in readme, name
    assert run_cli(["demo", "--help"]) == 0
    demo_help = " ".join(capsys.readouterr().out.split())
    for part in (".png", ".svg", ".pdf", "demo.html"):
        assert part in demo_help, part
    for command in ("fk", "solve", "trajectory"):
        assert run_cli([command, "--help"]) == 0
        text = " ".join(capsys.readouterr().out.split())
        assert "OUT.csv or OUT.npz, or - for CSV on standard output" in text

"""The command line: the demo runs, errors exit non-zero with one line."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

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


@pytest.mark.parametrize("command", ["demo", "export-urdf", "fk"])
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
        (["export-urdf", "--robot", "missing.toml"], ["missing.toml", "cannot read"]),
        (["export-urdf", "--robot", "robot.yaml"], ["unknown robot file format"]),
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
        ("a.csv", "t\nx,y\n", ["line 2: not a row of numbers"]),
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

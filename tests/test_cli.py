"""The command line: the demo runs, errors exit non-zero with one line."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from trunk_kinematics.cli import main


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

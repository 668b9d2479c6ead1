"""The README's install commands: the first block, run as written on a fresh machine, installs
what the demo's picture needs (its Python examples are doctests: ``--doctest-glob=README.md``)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
README = ROOT / "README.md"


def first_shell_block() -> list[str]:
    """The commands of the README's first ``sh`` block, without their comments."""
    match = re.search(r"```sh\n(.*?)```", README.read_text(encoding="utf-8"), re.DOTALL)
    assert match, "the README has no sh block"
    lines = [line.split("#", 1)[0].strip() for line in match.group(1).splitlines()]
    return [line for line in lines if line]


def test_first_command_block_installs_the_plot_extra_then_runs_the_demo() -> None:
    commands = first_shell_block()
    assert commands[0].startswith("git clone https://github.com/trunk-kinematics/")
    assert commands[1] == "cd trunk-kinematics"
    assert commands[-1] == "trunk-kinematics demo"
    (install,) = [c for c in commands if c.startswith("pip install")]
    target = shlex.split(install)[-1]
    assert re.fullmatch(r"\.\[([a-z,]+)\]", target), install
    extras = target[2:-1].split(",")
    assert "plot" in extras, f"{install}: the demo's picture needs the plot extra"


def test_the_plot_extra_holds_what_the_picture_and_animation_import() -> None:
    tomllib = pytest.importorskip("tomllib", reason="Python 3.11 or later reads pyproject.toml")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    plot = project["optional-dependencies"]["plot"]
    names = {re.split(r"[<>=!~\[ ;]", requirement, maxsplit=1)[0].lower() for requirement in plot}
    assert {"matplotlib", "pillow"} <= names  # tk.plot and the demo; tk.animate's GIF writer

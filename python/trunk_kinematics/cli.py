"""The ``trunk-kinematics`` command line.

``demo`` (the paper's robots, and a picture ``demo.png``), ``export-urdf`` (a robot file as
URDF) and ``fk`` (forward kinematics of angles from a .npy or .csv file). Bad input exits with
code 2 and one line ``trunk-kinematics: error: ...`` on stderr.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

import numpy as np
import numpy.typing as npt

from trunk_kinematics import Robot, plot

PROG = "trunk-kinematics"


def _num(v: float) -> str:
    text = f"{v:.4f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def _table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    cells = [[str(h) for h in header]] + [
        [_num(v) if isinstance(v, float) else str(v) for v in row] for row in rows
    ]
    widths = [max(len(r[k]) for r in cells) for k in range(len(header))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def demo(args: argparse.Namespace) -> int:
    """Forward kinematics of the paper's six-link robot (Table 1), then one geometric step;
    the robot's picture goes to ``args.output``."""
    robot = Robot.paper_six_link(1.0)
    angles = Robot.table1_angles()
    pose = robot.fk(angles)
    print("Forward kinematics of the paper's six-link robot, tightened position (Table 1)")
    print("link length 1.0; activation angles in degrees\n")
    rows = [
        (i + 1, *np.degrees(angles[i]).round(1).tolist(), *pose.positions[i + 1].tolist())
        for i in range(robot.n)
    ]
    print(_table(["joint", "tx", "ty", "tz", "p_x", "p_y", "p_z"], rows))
    print(f"\nend effector: {np.array2string(pose.end, precision=4)}")

    # Paper Table 2, row 1: two links (inverse, direct), from zero to (10,10,10), (15,15,15).
    desired = np.array([[10.0, 10.0, 10.0], [15.0, 15.0, 15.0]])
    two = Robot(lengths=np.linalg.norm(desired, axis=1), actions=["inverse", "direct"])
    step = two.correct(np.zeros((2, 3)), desired)
    print("\nGeometric IK step, paper Table 2 row 1 (link 1 inverse, link 2 direct)")
    print("from zero angles to desired projections (10,10,10) and (15,15,15):\n")
    c = step.corrections
    rows = [(i + 1, int(c[i, 2]), float(c[i, 0]), float(c[i, 1])) for i in range(2)]
    print(_table(["link", "S", "fx (rad)", "fy (rad)"], rows))
    reached = two.fk(step.angles).projections
    print(f"\nFK of the new angles: {np.array2string(reached, precision=6)}")
    print(f"largest projection error: {np.abs(reached - desired).max():.2e}")
    branches = two.correct_all(np.zeros((2, 3)), desired)
    paper = np.array([[0.785, -0.616], [3.142, 3.142]])
    for k, b in enumerate(branches):
        d = np.mod(b.corrections[:, :2] - paper + np.pi, 2 * np.pi) - np.pi
        if np.abs(d).max() < 1e-3 and (b.corrections[:, 2] == 1).all():
            print(f"the paper's printed branch (link 2: fx = fy = pi) is branch {k + 1} of")
            print(f"{len(branches)} (correct_all); its FK error is also at rounding level:")
            err = np.abs(two.fk(b.angles).projections - desired).max()
            print(f"  corrections {np.array2string(b.corrections, precision=3)}, error {err:.2e}")
    _demo_picture(robot, angles, Path(args.output))
    return 0


def _demo_picture(robot: Robot, angles: npt.NDArray[np.float64], output: Path) -> None:
    """The Table 1 robot drawn with ``trunk_kinematics.plot``, or a note without matplotlib."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        print(f"\nnote: {output} not written: pip install trunk-kinematics[plot] for pictures")
        return
    if output.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise ValueError(f"--output: {output}: expected a .png, .svg or .pdf file name")
    figure = Figure(figsize=(6.0, 6.0), dpi=100)
    ax = plot(robot, angles, ax=figure.add_subplot(projection="3d"))
    ax.set_title("The paper's six-link robot, tightened position (Table 1)")
    figure.savefig(output)
    print(f"\npicture of the Table 1 robot: {output}")


def export_urdf(args: argparse.Namespace) -> int:
    """Write a robot file as URDF (to ``args.output``, or standard output)."""
    robot = Robot.load(args.robot)
    name = args.name if args.name is not None else (robot.name or "trunk")
    urdf = robot.to_urdf(name)
    if args.output is None:
        sys.stdout.write(urdf)
    else:
        Path(args.output).write_text(urdf, encoding="utf-8")
    return 0


def _read_csv(path: Path) -> npt.NDArray[np.float64]:
    """Rows of numbers separated by commas; blank lines, ``#`` comments and one header skipped."""
    try:
        content = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise ValueError(f"{path}: not a UTF-8 text file ({err})") from None
    rows: list[list[float]] = []
    header = False
    for number, line in enumerate(content.splitlines(), start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        try:
            rows.append([float(cell) for cell in text.split(",")])
        except ValueError:
            if rows or header:
                raise ValueError(f"{path}, line {number}: not a row of numbers: {line!r}") from None
            header = True
            continue
        if len(rows[-1]) != len(rows[0]):
            raise ValueError(
                f"{path}, line {number}: {len(rows[-1])} columns, the first row has {len(rows[0])}"
            )
    if not rows:
        raise ValueError(f"{path}: no rows of angles")
    return np.array(rows, dtype=np.float64)


def read_angles(path: Path, n: int) -> npt.NDArray[np.float64]:
    """Angles for a robot of ``n`` links from a .npy or .csv file, as a batch (B, n, 3).

    A .npy file holds (n, 3), (B, n, 3) or (B, 3n); a .csv file one configuration per row, the
    3n numbers ``t1_x, t1_y, t1_z, t2_x, ...``.
    """
    suffix = path.suffix.lower()
    if suffix == ".csv":
        values = _read_csv(path)
    elif suffix == ".npy":
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such angle file")
        try:
            loaded = np.load(path, allow_pickle=False)
        except Exception as err:
            raise ValueError(f"{path}: not a numpy .npy file ({err})") from None
        if loaded.dtype.kind not in "iuf":
            raise ValueError(f"{path}: expected numbers, got dtype {loaded.dtype}")
        values = loaded.astype(np.float64)
    else:
        raise ValueError(f"--angles: {path}: expected a .npy or .csv file")
    if values.shape == (n, 3):
        values = values[None]
    elif values.ndim == 2 and values.shape[1] == 3 * n:
        values = values.reshape(-1, n, 3)
    if values.ndim != 3 or values.shape[1:] != (n, 3) or len(values) == 0:
        raise ValueError(
            f"{path}: angles of shape {values.shape} do not fit a robot of {n} links "
            f"(expected (n, 3), (B, n, 3), or rows of 3n = {3 * n} numbers)"
        )
    return values


def fk(args: argparse.Namespace) -> int:
    """Forward kinematics of every configuration in ``args.angles``.

    CSV out (standard output or ``-o OUT.csv``): one row per configuration, the link ends
    ``p0_x, p0_y, p0_z, ..., pn_z``. ``-o OUT.npz``: arrays ``angles`` (B, n, 3),
    ``positions`` (B, n+1, 3) and ``end`` (B, 3).
    """
    output = None if args.output is None else Path(args.output)
    if output is not None and output.suffix.lower() not in (".csv", ".npz"):
        raise ValueError(f"-o: {output}: expected a .csv or .npz file name")
    robot = Robot.load(args.robot)
    angles = read_angles(Path(args.angles), robot.n)
    positions = robot.fk_batch(angles)
    if output is not None and output.suffix.lower() == ".npz":
        np.savez(output, angles=angles, positions=positions, end=positions[:, -1])
        return 0
    header = ",".join(f"p{i}_{a}" for i in range(robot.n + 1) for a in "xyz")
    rows = positions.reshape(len(positions), -1)
    lines = [header] + [",".join(repr(float(v)) for v in row) for row in rows]
    text = "\n".join(lines) + "\n"
    if output is None:
        sys.stdout.write(text)
    else:
        output.write_text(text, encoding="utf-8")
    return 0


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line ``trunk-kinematics: error: ...`` and exit code 2."""

    def error(self, message: str) -> NoReturn:
        hint = f" (see {self.prog} --help)"
        self.exit(2, f"{PROG}: error: {message}{hint}\n")


def _one_line(err: BaseException) -> str:
    """The message on one line (parse errors of robot files come with a source excerpt)."""
    lines = [line.strip() for line in str(err).splitlines()]
    kept = [line for line in lines if line and not re.match(r"^\d*\s*\|", line)]
    return "; ".join(kept) or type(err).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``trunk-kinematics`` command."""
    parser = _Parser(
        prog=PROG,
        description="Kinematics of trunk-like robots with spherical piezo actuators.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = commands.add_parser(
        "demo",
        help="run the demonstration on the paper's robots",
        description="Forward kinematics of the paper's six-link robot (Table 1), the geometric "
        "step of Table 2, and a picture of the Table 1 robot (needs matplotlib).",
    )
    p.add_argument(
        "--output", default="demo.png", metavar="PNG", help="picture file (default: demo.png)"
    )
    p.set_defaults(func=demo)

    p = commands.add_parser(
        "export-urdf",
        help="write a robot file as URDF",
        description="Write a robot file (TOML or JSON, docs/robot-format.md) as URDF: joint "
        "j{i}_{x|y|z} takes the activation angle t_x|t_y|t_z of actuator i unchanged.",
    )
    p.add_argument("--robot", required=True, metavar="FILE", help="robot file, .toml or .json")
    p.add_argument("--name", help="the URDF robot name (default: the robot's name, or trunk)")
    p.add_argument("-o", "--output", metavar="OUT", help="URDF file (default: standard output)")
    p.set_defaults(func=export_urdf)

    p = commands.add_parser(
        "fk",
        help="forward kinematics of angles from a file",
        description="Forward kinematics of every configuration in an angle file: a .npy of "
        "shape (n, 3), (B, n, 3) or (B, 3n), or a .csv with one configuration (3n numbers "
        "t1_x, t1_y, t1_z, t2_x, ...) per row. Writes the link ends p0..pn as CSV (one row per "
        "configuration), or arrays angles, positions and end to a .npz.",
    )
    p.add_argument("--robot", required=True, metavar="FILE", help="robot file, .toml or .json")
    p.add_argument("--angles", required=True, metavar="FILE", help="angles, .npy or .csv")
    p.add_argument(
        "-o", "--output", metavar="OUT", help="OUT.csv or OUT.npz (default: CSV on standard output)"
    )
    p.set_defaults(func=fk)

    args = parser.parse_args(argv)
    try:
        result: int = args.func(args)
    except (ValueError, OSError) as err:
        print(f"{PROG}: error: {_one_line(err)}", file=sys.stderr)
        return 2
    return result


if __name__ == "__main__":
    sys.exit(main())

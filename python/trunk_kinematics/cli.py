"""The ``trunk-kinematics`` command line: its parser and commands.

``demo`` (the paper's robots, a picture, an animation and a view), ``export-urdf`` (a robot
file as URDF), ``fk`` (forward kinematics of angles from a .npy or .csv file), ``solve``
(independent end-effector goals), ``trajectory`` (a warm-started goal trajectory), ``fit`` (the
trunk laid along a curve), ``follow`` (fed through a port along a path) and ``view``
(an interactive 3-D view as one HTML file). Bad input exits with code 2 and one line
``trunk-kinematics: error: ...`` on stderr, naming the argument and the file and pointing at the
subcommand's ``--help``. Every input file and every output (its folder, and that it is none of
the inputs) is checked before any work starts; ``-o -`` is standard output for the text formats
(CSV, URDF, HTML); every file output is written atomically (``_files``) and confirmed by one
line ``...; written to OUT``. The readers are in ``_readers``, the demo in ``_demo``.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
import numpy.typing as npt

from trunk_kinematics import STATUS_NAMES, Robot, Trajectory, __version__
from trunk_kinematics._demo import PICTURE_SUFFIXES, demo
from trunk_kinematics._files import (
    STDOUT,
    atomic_write,
    atomic_write_text,
    check_input,
    check_output,
)
from trunk_kinematics._readers import read_numbers
from trunk_kinematics._validate import shape

__all__ = ["main"]

PROG = "trunk-kinematics"
ROBOT_SUFFIXES = (".toml", ".json")
NUMBER_SUFFIXES = (".npy", ".csv")
HTML_SUFFIXES = (".html", ".htm")

_Array = npt.NDArray[np.float64]


def _confirm(what: str, output: Path) -> None:
    """The one line that confirms a written file."""
    print(f"{what}; written to {output}")


def _emit(output: Path | None, text: str) -> None:
    """Text to standard output (``output`` None) or, atomically, to a file."""
    if output is None:
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        atomic_write_text(output, text)


def _output(
    value: str | None,
    suffixes: Sequence[str],
    inputs: Sequence[tuple[str, str]],
    option: str = "-o",
) -> Path | None:
    """The checked ``-o`` file, or None for standard output (no ``-o``, or ``-o -``)."""
    if value is None or value == STDOUT:
        return None
    return check_output(value, option, suffixes, inputs)


def load_robot(value: str) -> Robot:
    """The robot of ``--robot`` (checked, then loaded; its errors name the option)."""
    path = check_input(value, "--robot", ROBOT_SUFFIXES)
    try:
        return Robot.load(path)
    except (ValueError, OSError) as err:
        raise ValueError(f"--robot: {err}") from None


def read_angles(path: Path, n: int, option: str = "--angles") -> _Array:
    """Angles for a robot of ``n`` links from a .npy or .csv file, as a batch (B, n, 3).

    A .npy file holds (n, 3), (3n,), (B, n, 3) or (B, 3n); a .csv file one configuration per
    row, the 3n numbers ``t1_x, t1_y, t1_z, t2_x, ...``.
    """
    values = read_numbers(path, option, "angles")
    if values.shape in ((n, 3), (3 * n,)):
        values = values.reshape(1, n, 3)
    elif values.ndim == 2 and values.shape[1] == 3 * n:
        values = values.reshape(-1, n, 3)
    if values.ndim != 3 or values.shape[1:] != (n, 3) or len(values) == 0:
        raise ValueError(
            f"{option}: {path}: angles of shape {shape(values.shape)} do not fit a robot of {n} "
            f"links (expected (n, 3), (B, n, 3), or rows of 3n = {3 * n} numbers)"
        )
    if not np.isfinite(values).all():
        at = np.argwhere(~np.isfinite(values))[0]
        raise ValueError(
            f"{option}: {path}: configuration {int(at[0]) + 1}, link {int(at[1]) + 1} has an "
            f"angle that is not finite: {values[at[0], at[1]].tolist()}"
        )
    return values


def read_goals(path: Path) -> _Array:
    """End-effector goals (k, 3) from a .npy of shape (k, 3) or (3,), or a .csv with one goal
    ``x, y, z`` per row."""
    values = read_numbers(path, "--goals", "goals")
    if values.shape == (3,):
        values = values[None]
    if values.ndim != 2 or values.shape[1] != 3 or len(values) == 0:
        raise ValueError(
            f"--goals: {path}: goals of shape {shape(values.shape)}: expected (k, 3), x, y, z "
            "per row"
        )
    if not np.isfinite(values).all():
        row = int(np.argwhere(~np.isfinite(values))[0, 0])
        raise ValueError(f"--goals: {path}: goal {row + 1} is not finite: {values[row].tolist()}")
    return values


def read_start(path: str | None, robot: Robot) -> _Array:
    """The start angles (n, 3) of ``--start`` (one configuration), or zeros with every locked
    angle (a 2-DOF actuator's, a braked joint's) at its value."""
    if path is None:
        default: _Array = robot.lock_values
        return default
    start = read_angles(Path(path), robot.n, "--start")
    if len(start) != 1:
        raise ValueError(f"--start: {path}: needs one configuration, got {len(start)}")
    first: _Array = start[0]
    return first


def view(args: argparse.Namespace) -> int:
    """Write the interactive 3-D view (``tk.view``) of a robot at the angles of ``--angles``
    (one configuration or a trajectory, as for ``fk``) or along a trajectory solved by
    ``trunk-kinematics trajectory -o OUT.npz`` (its angles and goals) or followed by
    ``trunk-kinematics follow -o OUT.npz`` (its angles on the feed axis at its depths, with the
    port and its path as a tube) to ``args.output``."""
    source = ("--angles", args.angles) if args.angles is not None else None
    source = source or ("--trajectory", args.trajectory)
    output = _output(args.output, HTML_SUFFIXES, [("--robot", args.robot), source])
    if importlib.util.find_spec("plotly") is None:
        print(
            f"{PROG}: error: the viewer needs plotly: pip install trunk-kinematics[view]",
            file=sys.stderr,
        )
        return 1
    if args.angles is not None:
        angles_path = check_input(args.angles, "--angles", NUMBER_SUFFIXES)
    else:
        trajectory_path = check_input(args.trajectory, "--trajectory", (".npz",))
    robot = load_robot(args.robot)
    goals = depths = path = None
    if args.angles is not None:
        angles = read_angles(angles_path, robot.n)
    else:
        angles, goals, depths, path = _read_trajectory(trajectory_path, robot)
    from trunk_kinematics.view import view as make_view

    shown = make_view(
        robot, angles if len(angles) > 1 else angles[0], goals=goals, depths=depths, path=path
    )
    if output is None:
        _emit(None, shown.to_html())
        return 0
    shown.save(output)
    embedded = "" if len(shown.steps) == shown.total_steps else f", {len(shown.steps)} embedded"
    _confirm(f"view of {shown.total_steps} step(s){embedded}", output)
    return 0


def _read_trajectory(
    path: Path, robot: Robot
) -> tuple[_Array, _Array | None, _Array | None, _Array | None]:
    """The angles (T, n, 3), goals (T, 3), feed depths (T,) and path (m, 3) of a .npz of
    ``trunk-kinematics trajectory`` (angles and goals) or ``follow`` (angles, depths and
    path); the arrays a file does not hold are None. The depths are checked against the
    robot's travel."""
    n = robot.n
    where = f"--trajectory: {path}"
    try:
        with np.load(path, allow_pickle=False) as saved:
            keys = ("angles", "goals", "depths", "path")
            arrays = {key: saved[key] for key in keys if key in saved}
    except MemoryError:
        raise ValueError(f"{where}: not enough memory to read it") from None
    except Exception as err:
        raise ValueError(f"{where}: not a numpy .npz file ({err})") from None
    if "angles" not in arrays:
        raise ValueError(f"{where}: no array 'angles' (written by trunk-kinematics trajectory?)")
    angles = np.asarray(arrays["angles"], dtype=np.float64)
    if angles.ndim != 3 or angles.shape[1:] != (n, 3):
        raise ValueError(
            f"{where}: angles of shape {shape(angles.shape)} do not fit a robot of {n} links "
            f"(expected (T, {n}, 3): a trajectory of another robot?)"
        )
    goals = arrays.get("goals")
    if goals is not None and goals.shape != (len(angles), 3):
        raise ValueError(
            f"{where}: goals of shape {shape(goals.shape)} for {len(angles)} steps "
            f"(expected ({len(angles)}, 3))"
        )
    depths, feed_path = arrays.get("depths"), arrays.get("path")
    if depths is not None:
        if depths.shape != (len(angles),) or not np.issubdtype(depths.dtype, np.number):
            raise ValueError(
                f"{where}: depths of shape {shape(depths.shape)} for {len(angles)} steps "
                f"(expected ({len(angles)},))"
            )
        depths = np.asarray(depths, dtype=np.float64)
        try:
            robot.end_effector_batch(angles, depths=depths)
        except ValueError as err:
            raise ValueError(f"{where}: {err} (a motion of another robot?)") from None
    if feed_path is not None:
        if feed_path.ndim != 2 or feed_path.shape[1:] != (3,) or len(feed_path) < 2:
            raise ValueError(
                f"{where}: path of shape {shape(feed_path.shape)} (expected (m, 3) with m >= 2)"
            )
        feed_path = np.asarray(feed_path, dtype=np.float64)
        if not np.isfinite(feed_path).all():
            raise ValueError(f"{where}: the path has a value that is not finite")
    return angles, goals, depths, feed_path


def export_urdf(args: argparse.Namespace) -> int:
    """Write a robot file as URDF (to ``args.output``, or standard output)."""
    output = _output(args.output, (), [("--robot", args.robot)])
    robot = load_robot(args.robot)
    name = args.name if args.name is not None else (robot.name or "trunk")
    try:
        urdf = robot.to_urdf(name)
    except ValueError as err:
        raise ValueError(f"--name: {err}") from None
    _emit(output, urdf)
    if output is not None:
        _confirm(f"URDF of {robot.n} links, robot name {name!r}", output)
    return 0


def export_mjcf(args: argparse.Namespace) -> int:
    """Write a robot file as an MJCF (MuJoCo) model (to ``args.output``, or standard output)."""
    output = _output(args.output, (), [("--robot", args.robot)])
    robot = load_robot(args.robot)
    name = args.name if args.name is not None else (robot.name or "trunk")
    try:
        mjcf = robot.to_mjcf(args.joints, name)
    except ValueError as err:
        raise ValueError(f"--name: {err}") from None
    _emit(output, mjcf)
    if output is not None:
        _confirm(f"MJCF of {robot.n} links ({args.joints} joints), model name {name!r}", output)
    return 0


def _write_solutions(
    output: Path | None,
    robot: Robot,
    goals: _Array,
    result: Trajectory,
    steps: bool,
) -> None:
    """CSV rows ``[step,] goal_x, goal_y, goal_z, status, error, iterations, t1_x, ...`` (to
    standard output or ``output``), or the arrays to a .npz."""
    if output is not None and output.suffix.lower() == ".npz":
        arrays: dict[str, Any] = dict(
            goals=goals,
            angles=result.angles,
            corrections=result.corrections,
            sequences=result.sequences,
            rolls=result.rolls,
            error=result.error,
            iterations=result.iterations,
            status=result.status,
            status_names=np.array(STATUS_NAMES),
        )
        atomic_write(output, lambda file: np.savez(file, **arrays))
        return
    angle_names = [f"t{i + 1}_{a}" for i in range(robot.n) for a in "xyz"]
    header = ["goal_x", "goal_y", "goal_z", "status", "error", "iterations", *angle_names]
    lines = [",".join((["step"] if steps else []) + header)]
    angles = result.angles.reshape(len(goals), -1)
    for k, goal in enumerate(goals):
        cells = [repr(float(v)) for v in goal]
        cells += [STATUS_NAMES[result.status[k]], repr(float(result.error[k]))]
        cells += [str(int(result.iterations[k]))] + [repr(float(v)) for v in angles[k]]
        lines.append(",".join(([str(k)] if steps else []) + cells))
    _emit(output, "\n".join(lines) + "\n")


def _summary(result: Trajectory) -> str:
    counts = np.bincount(result.status, minlength=len(STATUS_NAMES))
    parts = [f"{c} {name}" for c, name in zip(counts, STATUS_NAMES, strict=True) if c]
    return f"{len(result.status)} goals: " + ", ".join(parts)


def _points_setup(
    args: argparse.Namespace, option: str, read: Callable[[Path], _Array]
) -> tuple[Path | None, Robot, _Array, _Array]:
    """The output, robot, points and start of a command that reads ``--robot``, points of
    ``option`` (``--goals``, ``--curve``, ``--path``: read by ``read``) and ``--start``, every
    file checked before any is read."""
    points_arg = getattr(args, option.removeprefix("--"))
    inputs = [("--robot", args.robot), (option, points_arg), ("--start", args.start)]
    output = _output(args.output, (".csv", ".npz"), inputs)
    check_input(args.robot, "--robot", ROBOT_SUFFIXES)
    points_path = check_input(points_arg, option, NUMBER_SUFFIXES)
    if args.start is not None:
        check_input(args.start, "--start", NUMBER_SUFFIXES)
    robot = load_robot(args.robot)
    points = read(points_path)
    start = read_start(args.start, robot)
    return output, robot, points, start


def solve(args: argparse.Namespace) -> int:
    """Solve every goal of ``args.goals`` independently from the start angles (solve_batch)."""
    output, robot, goals, start = _points_setup(args, "--goals", read_goals)
    result = robot.solve_batch(
        goals, start, method=args.method, tol=args.tol, max_iter=args.max_iter
    )
    _write_solutions(output, robot, goals, result, steps=False)
    if output is not None:
        _confirm(_summary(result), output)
    return 0


def trajectory(args: argparse.Namespace) -> int:
    """Solve the goals of ``args.goals`` as one trajectory, each step warm-started from the
    previous one (solve_trajectory); ``--progress`` shows a tqdm bar when tqdm is installed."""
    output, robot, goals, start = _points_setup(args, "--goals", read_goals)
    progress = bool(args.progress) and importlib.util.find_spec("tqdm") is not None
    if args.progress and not progress:
        print("note: --progress needs tqdm: pip install tqdm", file=sys.stderr)
    result = robot.solve_trajectory(
        goals, start, method=args.method, tol=args.tol, max_iter=args.max_iter, progress=progress
    )
    _write_solutions(output, robot, goals, result, steps=True)
    if output is not None:
        _confirm(_summary(result), output)
    return 0


def fk(args: argparse.Namespace) -> int:
    """Forward kinematics of every configuration in ``args.angles``.

    CSV out (standard output, ``-o -`` or ``-o OUT.csv``): one row per configuration, the link
    ends ``p0_x, p0_y, p0_z, ..., pn_z``. ``-o OUT.npz``: arrays ``angles`` (B, n, 3),
    ``positions`` (B, n+1, 3) and ``end`` (B, 3).
    """
    output = _output(
        args.output, (".csv", ".npz"), [("--robot", args.robot), ("--angles", args.angles)]
    )
    check_input(args.robot, "--robot", ROBOT_SUFFIXES)
    angles_path = check_input(args.angles, "--angles", NUMBER_SUFFIXES)
    robot = load_robot(args.robot)
    angles = read_angles(angles_path, robot.n)
    positions = robot.fk_batch(angles)
    what = f"{len(angles)} configuration" + ("" if len(angles) == 1 else "s")
    if output is not None and output.suffix.lower() == ".npz":
        end = positions[:, -1]
        atomic_write(
            output, lambda file: np.savez(file, angles=angles, positions=positions, end=end)
        )
        _confirm(what, output)
        return 0
    header = ",".join(f"p{i}_{a}" for i in range(robot.n + 1) for a in "xyz")
    rows = positions.reshape(len(positions), -1)
    lines = [header] + [",".join(repr(float(v)) for v in row) for row in rows]
    _emit(output, "\n".join(lines) + "\n")
    if output is not None:
        _confirm(what, output)
    return 0


def read_curve(path: Path, option: str) -> _Array:
    """Samples (m, 3) of a curve from a .npy of that shape or a .csv with ``x, y, z`` per row."""
    values = read_numbers(path, option, "samples")
    if values.ndim != 2 or values.shape[1] != 3 or len(values) < 2:
        raise ValueError(
            f"{option}: {path}: samples of shape {shape(values.shape)}: expected (m, 3) with "
            "m >= 2, x, y, z per row"
        )
    if not np.isfinite(values).all():
        row = int(np.argwhere(~np.isfinite(values))[0, 0])
        raise ValueError(f"{option}: {path}: sample {row + 1} is not finite")
    return values


def fit(args: argparse.Namespace) -> int:
    """Fit the trunk to the curve of ``args.curve`` (``Robot.fit_curve``).

    CSV out: a header, then one row per link ``link, distance, t_x, t_y, t_z`` and a last
    comment line with the status; ``-o OUT.npz``: arrays ``curve``, ``angles``, ``distances``,
    ``status``, ``link``, ``reason`` and ``excess``.
    """
    output, robot, curve, start = _points_setup(args, "--curve", lambda p: read_curve(p, "--curve"))
    try:
        result = robot.fit_curve(curve, start)
    except ValueError as err:
        raise ValueError(f"--curve: {args.curve}: {err}") from None
    status = STATUS_NAMES[int(result.status)]
    what = f"fit: {status}"
    if int(result.link):
        what += f" (link {int(result.link)}: {result.reason}, by {float(result.excess):.3g})"
    if output is not None and output.suffix.lower() == ".npz":
        atomic_write(
            output,
            lambda file: np.savez(
                file,
                curve=curve,
                angles=result.angles,
                distances=result.distances,
                status=np.asarray(result.status, dtype=np.uint8),
                link=result.link,
                reason=result.reason,
                excess=result.excess,
            ),
        )
        _confirm(what, output)
        return 0
    lines = ["link,distance,t_x,t_y,t_z"]
    for i, (d, t) in enumerate(zip(result.distances, result.angles, strict=True)):
        lines.append(",".join([str(i + 1), repr(float(d))] + [repr(float(v)) for v in t]))
    lines.append(f"# {what}")
    _emit(output, "\n".join(lines) + "\n")
    if output is not None:
        _confirm(what, output)
    return 0


def follow(args: argparse.Namespace) -> int:
    """Follow the leader along ``args.path`` (``Robot.follow_the_leader``) at ``--steps``
    depths evenly over the travel of the robot's feed axis (``Robot.feed``, as its file
    declares it), by default from 0 to the robot's length.

    CSV out: one row per step ``step, depth, status, error, t1_x, ..., tn_z``; ``-o OUT.npz``:
    arrays ``path``, ``depths``, ``angles``, ``corrections``, ``sequences``, ``rolls``,
    ``error``, ``distances`` (steps, n), ``iterations`` and ``status`` (codes into
    ``status_names``).
    """
    output, robot, path, start = _points_setup(args, "--path", lambda p: read_curve(p, "--path"))
    if args.steps < 2:
        raise ValueError(f"--steps: expected at least 2 steps, got {args.steps}")
    low, high = robot.feed or (0.0, robot.total_length)
    depths = np.linspace(low, high, args.steps)
    try:
        result = robot.follow_the_leader(path, depths, start)
    except ValueError as err:
        raise ValueError(f"--path: {args.path}: {err}") from None
    what = _summary(result).replace(" goals:", " depths:", 1)
    distances = result.distances
    assert distances is not None  # a trajectory of follow_the_leader has them
    if output is not None and output.suffix.lower() == ".npz":
        atomic_write(
            output,
            lambda file: np.savez(
                file,
                path=path,
                depths=depths,
                angles=result.angles,
                corrections=result.corrections,
                sequences=result.sequences,
                rolls=result.rolls,
                error=result.error,
                distances=distances,
                iterations=result.iterations,
                status=np.asarray(result.status, dtype=np.uint8),
                status_names=np.array(STATUS_NAMES),
            ),
        )
        _confirm(what, output)
        return 0
    n = robot.n
    header = "step,depth,status,error," + ",".join(f"t{i + 1}_{a}" for i in range(n) for a in "xyz")
    lines = [header]
    for k in range(len(depths)):
        row = [str(k), repr(float(depths[k])), STATUS_NAMES[int(result.status[k])]]
        row.append(repr(float(result.error[k])))
        row += [repr(float(v)) for v in result.angles[k].ravel()]
        lines.append(",".join(row))
    _emit(output, "\n".join(lines) + "\n")
    if output is not None:
        _confirm(what, output)
    return 0


def _count(text: str) -> int:
    """A non-negative integer option value."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}")
    return value


def _length(text: str) -> float:
    """A positive, finite length option value."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (0.0 < value < math.inf):
        raise argparse.ArgumentTypeError(f"expected a positive length, got {text!r}")
    return value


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


_OUT_HELP = "OUT.csv or OUT.npz, or - for CSV on standard output (the default)"

COMMANDS = {
    "demo": "run the demonstration on the paper's robots",
    "export-mjcf": "write a robot file as an MJCF (MuJoCo) model",
    "export-urdf": "write a robot file as URDF",
    "fit": "fit the trunk to a curve from a file",
    "fk": "forward kinematics of angles from a file",
    "follow": "follow the leader through a port along a path from a file",
    "solve": "solve end-effector goals from a file, independently",
    "trajectory": "solve a goal trajectory from a file, warm-started",
    "view": "write an interactive 3-D view of a robot's motion (HTML)",
}


def _robot_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", required=True, metavar="FILE", help="robot file, .toml or .json")


def parser() -> argparse.ArgumentParser:
    """The command line's parser: every command, its options and their formats."""
    top = _Parser(
        prog=PROG,
        description="Kinematics of trunk-like robots with spherical piezo actuators. "
        "Commands: " + "; ".join(f"{name}: {text}" for name, text in COMMANDS.items()) + ".",
    )
    top.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    commands = top.add_subparsers(dest="command", required=True, metavar="COMMAND")
    pictures = ", ".join(PICTURE_SUFFIXES)
    p = commands.add_parser(
        "demo",
        help=COMMANDS["demo"],
        description="Forward kinematics of the paper's six-link robot (Table 1), the geometric "
        "step of Table 2, an end-effector goal and a goal trajectory for the Table 1 robot; a "
        f"picture of the robot with the goal path ({pictures}; needs matplotlib) and an "
        "interactive view of the trajectory next to it with the suffix .html (demo.html by "
        "default; needs plotly).",
    )
    p.add_argument(
        "--output",
        default="demo.png",
        metavar="PICTURE",
        help=f"picture file, {pictures} (default: demo.png); the view goes to the same name "
        "with the suffix .html",
    )
    p.add_argument(
        "--animate",
        action="store_true",
        help="also write an animation of the trajectory as a GIF next to the picture: the "
        "--output name with the suffix .gif (default: demo.gif)",
    )
    p.set_defaults(func=demo)

    p = commands.add_parser(
        "export-urdf",
        help=COMMANDS["export-urdf"],
        description="Write a robot file (TOML or JSON, docs/robot-format.md) as URDF: joint "
        "j{i}_{x|y|z} takes the activation angle t_x|t_y|t_z of actuator i unchanged.",
    )
    _robot_option(p)
    p.add_argument("--name", help="the URDF robot name (default: the robot's name, or trunk)")
    p.add_argument(
        "-o", "--output", metavar="OUT", help="URDF file, or - for standard output (the default)"
    )
    p.set_defaults(func=export_urdf)

    p = commands.add_parser(
        "export-mjcf",
        help=COMMANDS["export-mjcf"],
        description="Write a robot file as an MJCF model: body link{i} per link, site tip, one "
        "ball joint j{i} or hinges j{i}_{x|y|z} per actuator (docs/mjcf.md).",
    )
    _robot_option(p)
    p.add_argument("--joints", choices=["ball", "hinge"], default="ball", help="(default: ball)")
    p.add_argument("--name", help="the model name (default: the robot's name, or trunk)")
    p.add_argument(
        "-o", "--output", metavar="OUT", help="MJCF file, or - for standard output (the default)"
    )
    p.set_defaults(func=export_mjcf)

    p = commands.add_parser(
        "fk",
        help=COMMANDS["fk"],
        description="Forward kinematics of every configuration in an angle file: a .npy of "
        "shape (n, 3), (3n,), (B, n, 3) or (B, 3n), or a .csv with one configuration (3n "
        "numbers t1_x, t1_y, t1_z, t2_x, ...) per row. Writes the link ends p0..pn as CSV (one "
        "row per configuration), or arrays angles, positions and end to a .npz.",
    )
    _robot_option(p)
    p.add_argument("--angles", required=True, metavar="FILE", help="angles, .npy or .csv")
    p.add_argument("-o", "--output", metavar="OUT", help=_OUT_HELP)
    p.set_defaults(func=fk)

    for name, func, text in [
        (
            "solve",
            solve,
            "Solve every end-effector goal of a file independently (in parallel) from the start "
            "angles.",
        ),
        (
            "trajectory",
            trajectory,
            "Solve the goals of a file as one trajectory, each step warm-started from the "
            "previous solution (the first from the start angles).",
        ),
    ]:
        p = commands.add_parser(
            name,
            help=COMMANDS[name],
            description=f"{text} Goals: a .npy of shape (k, 3) or a .csv with x, y, z per row. "
            "Writes CSV rows "
            + ("step, " if name == "trajectory" else "")
            + "goal_x, goal_y, goal_z, status, error, iterations, t1_x, ..., tn_z (standard "
            "output, -o - or -o OUT.csv), or arrays goals, angles, corrections (fx, fy), "
            "sequences (S), rolls, error, iterations, status (codes into status_names) to -o "
            "OUT.npz.",
        )
        _robot_option(p)
        p.add_argument("--goals", required=True, metavar="FILE", help="goals, .npy or .csv")
        p.add_argument(
            "--start",
            metavar="FILE",
            help="start angles, one configuration in .npy or .csv (default: zeros, locked "
            "angles at their values)",
        )
        p.add_argument(
            "--method",
            choices=["geometric", "paper", "rm", "dls"],
            default="geometric",
            help="solver (default: geometric)",
        )
        p.add_argument(
            "--tol",
            type=_length,
            metavar="T",
            help="tolerance, a positive length (default: 1e-9 of reach)",
        )
        p.add_argument(
            "--max-iter", type=_count, metavar="N", help="iteration cap per goal (default: 1000)"
        )
        p.add_argument("-o", "--output", metavar="OUT", help=_OUT_HELP)
        if name == "trajectory":
            p.add_argument(
                "--progress", action="store_true", help="show a progress bar (needs tqdm)"
            )
        p.set_defaults(func=func)

    for name, func, samples_option, text in [
        (
            "fit",
            fit,
            "--curve",
            "Fit the trunk to a curve: every link end on the curve, in order along it (samples "
            "from the base, a .npy of shape (m, 3) or a .csv with x, y, z per row, joined by "
            "straight segments). Writes CSV rows link, distance, t_x, t_y, t_z and the status "
            "(standard output, -o - or -o OUT.csv), or arrays to -o OUT.npz.",
        ),
        (
            "follow",
            follow,
            "--path",
            "Follow the leader: the robot pushed along z through a port at the origin, every "
            "link end past it on the path (samples from the port, leaving it towards +z), at "
            "--steps depths over the travel of the robot's feed axis (its file's [feed] range; "
            "by default 0 to the robot's length). Writes CSV rows step, depth, status, "
            "error, t1_x, ..., tn_z, or arrays (with depths) to -o OUT.npz.",
        ),
    ]:
        p = commands.add_parser(name, help=COMMANDS[name], description=text)
        _robot_option(p)
        p.add_argument(samples_option, required=True, metavar="FILE", help="samples, .npy or .csv")
        p.add_argument(
            "--start",
            metavar="FILE",
            help="start angles, one configuration in .npy or .csv (default: zeros, locked "
            "angles at their values)",
        )
        if name == "follow":
            p.add_argument(
                "--steps", type=_count, default=101, metavar="T", help="depths (default: 101)"
            )
        p.add_argument("-o", "--output", metavar="OUT", help=_OUT_HELP)
        p.set_defaults(func=func)

    p = commands.add_parser(
        "view",
        help=COMMANDS["view"],
        description="Write one self-contained HTML file (no network needed) with the robot in "
        "3-D: at the angles of --angles (a .npy or .csv, as for fk: one configuration or a "
        "trajectory) or along the .npz that trunk-kinematics trajectory writes (with its goals), "
        "with a slider and a play button over the steps (needs plotly).",
    )
    _robot_option(p)
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--angles", metavar="FILE", help="angles, .npy or .csv")
    source.add_argument(
        "--trajectory",
        metavar="OUT.npz",
        help="the .npz of trunk-kinematics trajectory -o or follow -o (drawn at its depths)",
    )
    p.add_argument(
        "-o",
        "--output",
        default="view.html",
        metavar="HTML",
        help=".html or .htm file, or - for standard output (default: view.html)",
    )
    p.set_defaults(func=view)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``trunk-kinematics`` command."""
    top = parser()
    args, extra = top.parse_known_args(argv)
    if extra:  # reported by the subcommand's parser, so that the hint is its --help
        commands = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
        commands.choices[args.command].error(f"unrecognized arguments: {' '.join(extra)}")
    hint = f" (see {PROG} {args.command} --help)"
    try:
        result: int = args.func(args)
    except (ValueError, OSError) as err:
        print(f"{PROG}: error: {_one_line(err)}{hint}", file=sys.stderr)
        return 2
    except MemoryError as err:
        detail = f" ({_one_line(err)})" if str(err) else ""
        print(f"{PROG}: error: not enough memory{detail}{hint}", file=sys.stderr)
        return 2
    return result


if __name__ == "__main__":
    sys.exit(main())

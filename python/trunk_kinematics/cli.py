"""The ``trunk-kinematics`` command line.

``demo`` (the paper's robots, and a picture ``demo.png``), ``export-urdf`` (a robot file as
URDF), ``fk`` (forward kinematics of angles from a .npy or .csv file), ``solve`` (independent
end-effector goals) and ``trajectory`` (a warm-started goal trajectory). Bad input exits with
code 2 and one line ``trunk-kinematics: error: ...`` on stderr, naming the argument and pointing
at the subcommand's ``--help``. Every input file and every output's folder is checked before any
work starts, and outputs are written atomically (a temporary file in the same folder, then
``os.replace``), so that a failure leaves no partial file.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import os
import re
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import IO, Any, NoReturn

import numpy as np
import numpy.typing as npt

from trunk_kinematics import STATUS_NAMES, Robot, Trajectory, __version__, animate, plot

PROG = "trunk-kinematics"
ROBOT_SUFFIXES = (".toml", ".json")
PICTURE_SUFFIXES = (".png", ".svg", ".pdf")


def _expected(suffixes: Sequence[str]) -> str:
    return suffixes[0] if len(suffixes) == 1 else ", ".join(suffixes[:-1]) + f" or {suffixes[-1]}"


def check_input(value: str, option: str, suffixes: Sequence[str] = ()) -> Path:
    """The path of an input file, checked before any work: its extension (when ``suffixes``
    are given), that it exists, is a file and can be opened for reading."""
    path = Path(value)
    if suffixes and path.suffix.lower() not in suffixes:
        raise ValueError(f"{option}: {value}: expected a {_expected(suffixes)} file")
    if not path.exists():
        raise ValueError(f"{option}: no such file: {value}")
    if not path.is_file():
        raise ValueError(f"{option}: not a file: {value}")
    try:
        with path.open("rb"):
            pass
    except OSError as err:
        raise ValueError(f"{option}: cannot read {value}: {err.strerror or err}") from None
    return path


def check_output(value: str, option: str, suffixes: Sequence[str] = ()) -> Path:
    """The path of an output file, checked before any work: its extension (when ``suffixes``
    are given), that its folder exists and is writable, and that it is not a folder."""
    path = Path(value)
    if suffixes and path.suffix.lower() not in suffixes:
        raise ValueError(f"{option}: {value}: expected a {_expected(suffixes)} file name")
    folder = path.parent
    if not folder.is_dir():
        raise ValueError(f"{option}: no such folder: {folder} (for {value})")
    if path.is_dir():
        raise ValueError(f"{option}: {value} is a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{option}: folder not writable: {folder} (for {value})")
    return path


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary path in ``path``'s folder (with its suffix) that replaces ``path`` when the
    block succeeds, and is removed when it fails: readers never see a partial file."""
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    temporary = Path(name)
    try:
        yield temporary
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp's 0600 is for the temporary only
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def write_atomically(path: Path, write: Callable[[IO[bytes]], object]) -> None:
    """Call ``write`` on a binary file that becomes ``path`` only once it is complete."""
    with atomic_path(path) as temporary, temporary.open("wb") as file:
        write(file)


def write_text_atomically(path: Path, text: str) -> None:
    """``path.write_text(text)``, atomically."""
    write_atomically(path, lambda file: file.write(text.encode("utf-8")))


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
    """Forward kinematics of the paper's six-link robot (Table 1), one geometric step (Table 2),
    an end-effector goal and a goal trajectory for the Table 1 robot; the robot at the end of
    the trajectory, with the goal path, goes to ``args.output`` (and an animation of the
    trajectory next to it with ``args.animate``: the same name with the suffix ``.gif``)."""
    output = check_output(args.output, "--output", PICTURE_SUFFIXES)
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
    c, seq = step.corrections, step.sequences
    rows = [(i + 1, int(seq[i]), float(c[i, 0]), float(c[i, 1])) for i in range(2)]
    print(_table(["link", "S", "fx (rad)", "fy (rad)"], rows))
    reached = two.fk(step.angles).projections
    print(f"\nFK of the new angles: {np.array2string(reached, precision=6)}")
    print(f"largest projection error: {np.abs(reached - desired).max():.2e}")
    branches = two.correct_all(np.zeros((2, 3)), desired)
    paper = np.array([[0.785, -0.616], [3.142, 3.142]])
    for k, b in enumerate(branches):
        d = np.mod(b.corrections - paper + np.pi, 2 * np.pi) - np.pi
        if np.abs(d).max() < 1e-3 and (b.sequences == 1).all():
            print(f"the paper's printed branch (link 2: fx = fy = pi) is branch {k + 1} of")
            print(f"{len(branches)} (correct_all); its FK error is also at rounding level:")
            err = np.abs(two.fk(b.angles).projections - desired).max()
            print(f"  corrections {np.array2string(b.corrections, precision=3)}, error {err:.2e}")
    _demo_goal(robot, angles)
    goals, motion = _demo_trajectory(robot, angles)
    _demo_picture(robot, motion, goals, output, args.animate)
    _demo_view(robot, motion, goals, output.with_suffix(".html"))
    return 0


DEMO_GOAL = (1.5, -2.0, 3.0)
DEMO_STEPS = 200


def _demo_goal(robot: Robot, angles: npt.NDArray[np.float64]) -> None:
    """One end-effector goal for the Table 1 robot, from the tightened position."""
    sol = robot.solve(DEMO_GOAL, angles)
    goal = ", ".join(f"{v:g}" for v in DEMO_GOAL)
    print(f"\nEnd-effector IK for the Table 1 robot: goal ({goal}) from the tightened position")
    print("(geometric method: the backbone of least bending, then each link with its roll)\n")
    print(f"status {sol.status}, error {sol.error:.1e}, iterations {sol.iterations}")
    c, seq = sol.corrections, sol.sequences
    # The angles wrapped to (-180, 180] degrees: the same actuator positions.
    degrees = 180.0 - np.degrees(np.pi - sol.angles) % 360.0
    rows = [
        (i + 1, *degrees[i].tolist(), int(seq[i]), float(c[i, 0]), float(c[i, 1]))
        for i in range(robot.n)
    ]
    print(_table(["joint", "tx (deg)", "ty (deg)", "tz (deg)", "S", "fx (rad)", "fy (rad)"], rows))
    end = robot.fk(sol.angles).end
    print(f"\nFK of the solution: {np.array2string(end, precision=6)}")


def demo_goals(robot: Robot, angles: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The demo's goal path: a widening helix of ``DEMO_STEPS`` goals, one and a half turns up
    to radius 1.4 and 3.5 higher, starting at the end effector of ``angles`` (so that the
    trajectory starts where the robot is; not ``helix``, the test path of the tests and
    benchmarks, which starts away from any given pose)."""
    start = robot.fk(angles).end
    s = np.linspace(0.0, 1.0, DEMO_STEPS)
    radius = 1.4 * s
    turn = 3.0 * np.pi * s
    return np.stack(
        [start[0] + radius * np.cos(turn), start[1] + radius * np.sin(turn), start[2] + 3.5 * s],
        axis=1,
    )


def _demo_trajectory(
    robot: Robot, angles: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """A goal trajectory for the Table 1 robot, warm-started from the tightened position."""
    goals = demo_goals(robot, angles)
    traj = robot.solve_trajectory(goals, angles)
    motion = np.concatenate([angles[None], traj.angles])
    change = np.abs(np.diff(motion, axis=0)).max(axis=(1, 2))
    print(
        f"\nGoal trajectory for the Table 1 robot: {DEMO_STEPS} goals on a widening helix from "
        "the tightened\nposition, each step warm-started from the previous solution:\n"
    )
    rows = []
    for k in [0, 1, 50, 100, 150, DEMO_STEPS - 1]:
        goal = ", ".join(_num(float(v)) for v in goals[k])
        status = STATUS_NAMES[traj.status[k]]
        rows.append((k + 1, f"({goal})", status, f"{traj.error[k]:.1e}", float(change[k])))
    print(_table(["step", "goal", "status", "error", "max |dt| (rad)"], rows))
    counts = np.bincount(traj.status, minlength=len(STATUS_NAMES))
    summary = ", ".join(f"{c} {n}" for c, n in zip(counts, STATUS_NAMES, strict=True) if c)
    biggest = f"largest joint change in one step {change.max():.3f} rad"
    print(f"\n{DEMO_STEPS} steps: {summary}; {biggest}")
    print("(activation angles move fastest where bends cross 90 degrees, the correction's")
    print("singularity: the tightened position starts at bends of 154 degrees)")
    return goals, traj.angles


def _demo_picture(
    robot: Robot,
    motion: npt.NDArray[np.float64],
    goals: npt.NDArray[np.float64],
    output: Path,
    animation: bool,
) -> None:
    """The Table 1 robot at the end of the trajectory with the goal path (``tk.plot``), and
    optionally an animation of the trajectory; a note instead without matplotlib."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        print(f"\nnote: {output} not written: pip install trunk-kinematics[plot] for pictures")
        return
    figure = Figure(figsize=(6.0, 6.0), dpi=100)
    title = "The paper's six-link robot (Table 1) after a helix of goals"
    plot(
        robot,
        motion[-1],
        ax=figure.add_subplot(projection="3d"),
        goal=goals[-1],
        goals=goals,
        title=title,
    )
    with atomic_path(output) as temporary:
        figure.savefig(temporary)
    print(f"\npicture of the Table 1 robot: {output} (end of the trajectory, with the goal path)")
    if animation:
        movie = output.with_suffix(".gif")
        with atomic_path(movie) as temporary:
            animate(
                robot,
                motion,  # one row per goal
                temporary,
                fps=20,
                goals=goals,
                every=max(1, len(motion) // 60),
                title="The paper's six-link robot (Table 1) along a helix of goals",
            )
        print(f"animation of the trajectory: {movie} (the goal path, the step in the title)")


def _demo_view(
    robot: Robot, motion: npt.NDArray[np.float64], goals: npt.NDArray[np.float64], output: Path
) -> None:
    """The trajectory in the interactive 3-D viewer (``tk.view``); a note without plotly."""
    if importlib.util.find_spec("plotly") is None:
        print(f"note: {output} not written: pip install trunk-kinematics[view] for the viewer")
        return
    from trunk_kinematics.view import view as make_view

    title = "The paper's six-link robot (Table 1) along a helix of goals"
    make_view(robot, motion, goals=goals, title=title).save(output)
    print(f"interactive 3-D view of the trajectory: {output} (open it in a browser)")


def view(args: argparse.Namespace) -> int:
    """Write the interactive 3-D view (``tk.view``) of a robot at the angles of ``--angles``
    (one configuration or a trajectory, as for ``fk``) or along a trajectory solved by
    ``trunk-kinematics trajectory -o OUT.npz`` (its angles and goals) to ``args.output``."""
    output = Path(args.output)
    if output.suffix.lower() not in (".html", ".htm"):
        raise ValueError(f"-o: {output}: expected an .html file name")
    if importlib.util.find_spec("plotly") is None:
        print(
            f"{PROG}: error: the viewer needs plotly: pip install trunk-kinematics[view]",
            file=sys.stderr,
        )
        return 1
    robot = Robot.load(args.robot)
    goals = None
    if args.angles is not None:
        angles = read_angles(Path(args.angles), robot.n)
    else:
        path = Path(args.trajectory)
        if path.suffix.lower() != ".npz":
            raise ValueError(
                f"--trajectory: {path}: expected the .npz of trunk-kinematics trajectory"
            )
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such trajectory file")
        try:
            with np.load(path, allow_pickle=False) as saved:
                arrays = {key: saved[key] for key in ("angles", "goals") if key in saved}
        except Exception as err:
            raise ValueError(f"{path}: not a numpy .npz file ({err})") from None
        if "angles" not in arrays:
            raise ValueError(f"{path}: no array 'angles' (written by trunk-kinematics trajectory?)")
        angles = np.asarray(arrays["angles"], dtype=np.float64)
        if angles.ndim != 3 or angles.shape[1:] != (robot.n, 3):
            raise ValueError(
                f"{path}: angles of shape {angles.shape} do not fit a robot of {robot.n} links "
                f"(expected (T, {robot.n}, 3): a trajectory of another robot?)"
            )
        goals = arrays.get("goals")
        if goals is not None and goals.shape != (len(angles), 3):
            raise ValueError(f"{path}: goals of shape {goals.shape} for {len(angles)} steps")
    from trunk_kinematics.view import view as make_view

    shown = make_view(robot, angles if len(angles) > 1 else angles[0], goals=goals)
    shown.save(output)
    embedded = "" if len(shown.steps) == shown.total_steps else f", {len(shown.steps)} embedded"
    print(f"view of {shown.total_steps} step(s){embedded}: {output}")
    return 0


def export_urdf(args: argparse.Namespace) -> int:
    """Write a robot file as URDF (to ``args.output``, or standard output)."""
    output = None if args.output is None else check_output(args.output, "-o")
    robot_path = check_input(args.robot, "--robot", ROBOT_SUFFIXES)
    robot = Robot.load(robot_path)
    name = args.name if args.name is not None else (robot.name or "trunk")
    urdf = robot.to_urdf(name)
    if output is None:
        sys.stdout.write(urdf)
    else:
        write_text_atomically(output, urdf)
    return 0


def _number(cell: str) -> float | None:
    try:
        return float(cell)
    except ValueError:
        return None


def _is_name(cell: str) -> bool:
    """A header field: not a number, nor numbers separated by spaces (a file whose fields are
    separated by whitespace, not commas, is an error at its first line, not a header)."""
    words = cell.split()
    return not words or not all(_number(word) is not None for word in words)


def _read_csv(path: Path, what: str = "angles") -> npt.NDArray[np.float64]:
    """Rows of numbers separated by commas; blank lines and ``#`` comments skipped, and a first
    row whose fields are all non-numeric (a header). Any other field that is not a number is an
    error naming the file, line and column."""
    try:
        content = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise ValueError(f"{path}: not a UTF-8 text file ({err})") from None
    rows: list[list[float]] = []
    first = True
    for number, line in enumerate(content.splitlines(), start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        cells = [cell.strip() for cell in text.split(",")]
        values = [_number(cell) for cell in cells]
        if first and all(v is None and _is_name(c) for v, c in zip(values, cells, strict=True)):
            first = False
            continue  # the header
        first = False
        for column, (value, cell) in enumerate(zip(values, cells, strict=True), start=1):
            if value is None:
                hint = " (fields are separated by commas)" if len(cell.split()) > 1 else ""
                raise ValueError(
                    f"{path}, line {number}, column {column}: not a number: {cell!r}{hint}"
                )
        rows.append([v for v in values if v is not None])
        if len(rows[-1]) != len(rows[0]):
            raise ValueError(
                f"{path}, line {number}: {len(rows[-1])} columns, the first row has {len(rows[0])}"
            )
    if not rows:
        raise ValueError(f"{path}: no rows of {what}")
    return np.array(rows, dtype=np.float64)


def _read_numbers(path: Path, option: str, what: str) -> npt.NDArray[np.float64]:
    """The numbers of a .csv (rows, see ``_read_csv``) or .npy file, as float64."""
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return _read_csv(path, f"{what}s")
    if suffix != ".npy":
        raise ValueError(f"{option}: {path}: expected a .npy or .csv file")
    try:
        loaded = np.load(path, allow_pickle=False)
    except Exception as err:
        raise ValueError(f"{path}: not a numpy .npy file ({err})") from None
    if loaded.dtype.kind not in "iuf":
        raise ValueError(f"{path}: expected numbers, got dtype {loaded.dtype}")
    values: npt.NDArray[np.float64] = loaded.astype(np.float64)
    return values


def read_angles(path: Path, n: int, option: str = "--angles") -> npt.NDArray[np.float64]:
    """Angles for a robot of ``n`` links from a .npy or .csv file, as a batch (B, n, 3).

    A .npy file holds (n, 3), (B, n, 3) or (B, 3n); a .csv file one configuration per row, the
    3n numbers ``t1_x, t1_y, t1_z, t2_x, ...``.
    """
    values = _read_numbers(path, option, "angle")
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


def read_goals(path: Path) -> npt.NDArray[np.float64]:
    """End-effector goals (k, 3) from a .npy of shape (k, 3) or (3,), or a .csv with one goal
    ``x, y, z`` per row."""
    values = _read_numbers(path, "--goals", "goal")
    if values.shape == (3,):
        values = values[None]
    if values.ndim != 2 or values.shape[1] != 3 or len(values) == 0:
        raise ValueError(f"{path}: goals of shape {values.shape}: expected (k, 3), x, y, z per row")
    if not np.isfinite(values).all():
        row = int(np.argwhere(~np.isfinite(values))[0, 0])
        raise ValueError(f"{path}: goal {row + 1} is not finite: {values[row].tolist()}")
    return values


def read_start(path: str | None, robot: Robot) -> npt.NDArray[np.float64]:
    """The start angles (n, 3) of ``--start`` (one configuration), or zeros with every locked
    angle (a 2-DOF actuator's, a braked joint's) at its value."""
    if path is None:
        default: npt.NDArray[np.float64] = robot.lock_values
        return default
    start = read_angles(Path(path), robot.n, "--start")
    if len(start) != 1:
        raise ValueError(f"{path}: --start needs one configuration, got {len(start)}")
    first: npt.NDArray[np.float64] = start[0]
    return first


def _output(value: str | None) -> Path | None:
    """The ``-o`` file of fk, solve and trajectory (.csv or .npz), checked before any work."""
    return None if value is None else check_output(value, "-o", (".csv", ".npz"))


def _write_solutions(
    output: Path | None,
    robot: Robot,
    goals: npt.NDArray[np.float64],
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
        write_atomically(output, lambda file: np.savez(file, **arrays))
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
    text = "\n".join(lines) + "\n"
    if output is None:
        sys.stdout.write(text)
    else:
        write_text_atomically(output, text)


def _summary(result: Trajectory) -> str:
    counts = np.bincount(result.status, minlength=len(STATUS_NAMES))
    parts = [f"{c} {name}" for c, name in zip(counts, STATUS_NAMES, strict=True) if c]
    return f"{len(result.status)} goals: " + ", ".join(parts)


def _solve_setup(
    args: argparse.Namespace,
) -> tuple[Path | None, Robot, npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    output = _output(args.output)
    robot_path = check_input(args.robot, "--robot", ROBOT_SUFFIXES)
    goals_path = check_input(args.goals, "--goals", (".npy", ".csv"))
    if args.start is not None:
        check_input(args.start, "--start", (".npy", ".csv"))
    robot = Robot.load(robot_path)
    goals = read_goals(goals_path)
    start = read_start(args.start, robot)
    return output, robot, goals, start


def solve(args: argparse.Namespace) -> int:
    """Solve every goal of ``args.goals`` independently from the start angles (solve_batch)."""
    output, robot, goals, start = _solve_setup(args)
    result = robot.solve_batch(
        goals, start, method=args.method, tol=args.tol, max_iter=args.max_iter
    )
    _write_solutions(output, robot, goals, result, steps=False)
    if output is not None:
        print(f"{_summary(result)}; written to {output}")
    return 0


def trajectory(args: argparse.Namespace) -> int:
    """Solve the goals of ``args.goals`` as one trajectory, each step warm-started from the
    previous one (solve_trajectory); ``--progress`` shows a tqdm bar when tqdm is installed."""
    output, robot, goals, start = _solve_setup(args)
    progress = bool(args.progress) and importlib.util.find_spec("tqdm") is not None
    if args.progress and not progress:
        print("note: --progress needs tqdm: pip install tqdm", file=sys.stderr)
    result = robot.solve_trajectory(
        goals, start, method=args.method, tol=args.tol, max_iter=args.max_iter, progress=progress
    )
    _write_solutions(output, robot, goals, result, steps=True)
    if output is not None:
        print(f"{_summary(result)}; written to {output}")
    return 0


def fk(args: argparse.Namespace) -> int:
    """Forward kinematics of every configuration in ``args.angles``.

    CSV out (standard output or ``-o OUT.csv``): one row per configuration, the link ends
    ``p0_x, p0_y, p0_z, ..., pn_z``. ``-o OUT.npz``: arrays ``angles`` (B, n, 3),
    ``positions`` (B, n+1, 3) and ``end`` (B, 3).
    """
    output = _output(args.output)
    robot_path = check_input(args.robot, "--robot", ROBOT_SUFFIXES)
    angles_path = check_input(args.angles, "--angles", (".npy", ".csv"))
    robot = Robot.load(robot_path)
    angles = read_angles(angles_path, robot.n)
    positions = robot.fk_batch(angles)
    if output is not None and output.suffix.lower() == ".npz":
        end = positions[:, -1]
        write_atomically(
            output, lambda file: np.savez(file, angles=angles, positions=positions, end=end)
        )
        return 0
    header = ",".join(f"p{i}_{a}" for i in range(robot.n + 1) for a in "xyz")
    rows = positions.reshape(len(positions), -1)
    lines = [header] + [",".join(repr(float(v)) for v in row) for row in rows]
    text = "\n".join(lines) + "\n"
    if output is None:
        sys.stdout.write(text)
    else:
        write_text_atomically(output, text)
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
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = commands.add_parser(
        "demo",
        help="run the demonstration on the paper's robots",
        description="Forward kinematics of the paper's six-link robot (Table 1), the geometric "
        "step of Table 2, an end-effector goal and a goal trajectory for the Table 1 robot, and "
        "a picture of the robot with the goal path (needs matplotlib).",
    )
    p.add_argument(
        "--output", default="demo.png", metavar="PNG", help="picture file (default: demo.png)"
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

    for name, func, short, text in [
        (
            "solve",
            solve,
            "solve end-effector goals from a file, independently",
            "Solve every end-effector goal of a file independently (in parallel) from the start "
            "angles.",
        ),
        (
            "trajectory",
            trajectory,
            "solve a goal trajectory from a file, warm-started",
            "Solve the goals of a file as one trajectory, each step warm-started from the "
            "previous solution (the first from the start angles).",
        ),
    ]:
        p = commands.add_parser(
            name,
            help=short,
            description=f"{text} Goals: a .npy of shape (k, 3) or a .csv with x, y, z per row. "
            "Writes CSV rows "
            + ("step, " if name == "trajectory" else "")
            + "goal_x, goal_y, goal_z, status, error, iterations, t1_x, ..., tn_z (standard "
            "output or -o OUT.csv), or arrays goals, angles, corrections (fx, fy), sequences "
            "(S), rolls, error, iterations, status (codes into status_names) to -o OUT.npz.",
        )
        p.add_argument("--robot", required=True, metavar="FILE", help="robot file, .toml or .json")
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
            "--tol", type=float, metavar="T", help="tolerance, a length (default: 1e-9 of reach)"
        )
        p.add_argument(
            "--max-iter", type=_count, metavar="N", help="iteration cap per goal (default: 1000)"
        )
        p.add_argument(
            "-o",
            "--output",
            metavar="OUT",
            help="OUT.csv or OUT.npz (default: CSV on standard output)",
        )
        if name == "trajectory":
            p.add_argument(
                "--progress", action="store_true", help="show a progress bar (needs tqdm)"
            )
        p.set_defaults(func=func)

    p = commands.add_parser(
        "view",
        help="write an interactive 3-D view of a robot's motion (HTML)",
        description="Write one self-contained HTML file (no network needed) with the robot in "
        "3-D: at the angles of --angles (a .npy or .csv, as for fk: one configuration or a "
        "trajectory) or along the .npz that trunk-kinematics trajectory writes (with its goals), "
        "with a slider and a play button over the steps (needs plotly).",
    )
    p.add_argument("--robot", required=True, metavar="FILE", help="robot file, .toml or .json")
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--angles", metavar="FILE", help="angles, .npy or .csv")
    source.add_argument(
        "--trajectory", metavar="OUT.npz", help="the .npz of trunk-kinematics trajectory -o"
    )
    p.add_argument(
        "-o", "--output", default="view.html", metavar="HTML", help="(default: view.html)"
    )
    p.set_defaults(func=view)

    args, extra = parser.parse_known_args(argv)
    if extra:  # reported by the subcommand's parser, so that the hint is its --help
        commands.choices[args.command].error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        result: int = args.func(args)
    except (ValueError, OSError) as err:
        hint = f" (see {PROG} {args.command} --help)"
        print(f"{PROG}: error: {_one_line(err)}{hint}", file=sys.stderr)
        return 2
    return result


if __name__ == "__main__":
    sys.exit(main())

"""The ``trunk-kinematics demo`` command: the paper's examples printed, and a picture, an
animation and an interactive view of the Table 1 robot along a helix of goals."""

from __future__ import annotations

import argparse
import importlib.util
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt

from trunk_kinematics import STATUS_NAMES, Robot, animate, plot
from trunk_kinematics._files import atomic_path, check_output

PICTURE_SUFFIXES = (".png", ".svg", ".pdf")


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
        animate(
            robot,
            motion,  # one row per goal
            movie,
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

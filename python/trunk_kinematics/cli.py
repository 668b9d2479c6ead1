"""The ``trunk-kinematics`` command line."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from trunk_kinematics import Robot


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


def demo(_args: argparse.Namespace) -> int:
    """Forward kinematics of the paper's six-link robot (Table 1), then one geometric step."""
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
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``trunk-kinematics`` command."""
    parser = argparse.ArgumentParser(
        prog="trunk-kinematics",
        description="Kinematics of trunk-like robots with spherical piezo actuators.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = commands.add_parser("demo", help="run the demonstration on the paper's robots")
    p.set_defaults(func=demo)
    args = parser.parse_args(argv)
    try:
        result: int = args.func(args)
    except (ValueError, OSError) as err:
        print(f"trunk-kinematics: error: {err}", file=sys.stderr)
        return 2
    return result


if __name__ == "__main__":
    sys.exit(main())

"""Replay a solved trajectory in MuJoCo and measure how far the tip is from the goals.

The robot (the paper's six-link robot of Table 1, or a robot file) follows a helix of goals,
solved by `Robot.solve_trajectory`; the answer is exported with `Robot.to_mjcf` and every step
is set as MuJoCo's `qpos` (`Robot.mjcf_qpos`, unit quaternions w, x, y, z for ball joints).
MuJoCo's own forward kinematics (`mj_kinematics`, no rendering needed) then place the site
`tip`, whose distance to each goal is printed, for ball joints and for hinge joints.

    python examples/mujoco_replay.py
    python examples/mujoco_replay.py --robot robots/two_dof.toml --steps 500

Needs `pip install "trunk-kinematics[mjcf]"` (MuJoCo). Exits with status 1 if a step the solver
reports converged is more than 1e-9 of the reach away from its goal in MuJoCo.
"""

from __future__ import annotations

import argparse
from typing import Literal

import mujoco
import numpy as np
import numpy.typing as npt

import trunk_kinematics as tk


def replay(
    robot: tk.Robot, goals: npt.NDArray[np.float64], joints: Literal["ball", "hinge"] = "ball"
) -> npt.NDArray[np.float64]:
    """Solve ``goals`` (T, 3) as one trajectory from the zero pose (locked angles at their
    values), replay it in MuJoCo with ``joints`` and return the distance of MuJoCo's tip to
    each goal, (T,); NaN for a step the solver did not report converged."""
    start = robot.lock_values
    trajectory = robot.solve_trajectory(goals, start)
    model = mujoco.MjModel.from_xml_string(robot.to_mjcf(joints))
    data = mujoco.MjData(model)
    qpos = robot.mjcf_qpos(trajectory.angles, joints)  # (T, nq)
    tip = model.site("tip").id
    deviations = np.empty(len(goals))
    for step, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        deviations[step] = np.linalg.norm(data.site_xpos[tip] - goals[step])
    deviations[trajectory.status != tk.Status.CONVERGED] = np.nan
    return deviations


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", help="robot file, .toml or .json (default: the paper's)")
    parser.add_argument("--steps", type=int, default=400, help="goals on the helix (400)")
    args = parser.parse_args()
    robot = tk.Robot.load(args.robot) if args.robot else tk.Robot.paper_six_link(1.0)
    goals = tk.helix(robot.total_length, args.steps)
    worst = 0.0
    joint_kinds: tuple[Literal["ball", "hinge"], ...] = ("ball", "hinge")
    for joints in joint_kinds:
        deviations = replay(robot, goals, joints)
        solved = deviations[np.isfinite(deviations)]
        largest = float(solved.max()) if len(solved) else 0.0
        worst = max(worst, largest)
        print(
            f"{joints}: {len(solved)} of {len(goals)} steps converged; largest deviation of the "
            f"tip from the goals in MuJoCo: {largest:.3e} (reach {robot.total_length})"
        )
    return 0 if worst <= 1e-9 * robot.total_length else 1


if __name__ == "__main__":
    raise SystemExit(main())

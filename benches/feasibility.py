"""Can a real trunk follow what the solver returns? The default method beside damped least squares.

Run after `pip install .` (a release build):

    python benches/feasibility.py [--steps 20000]

Robots: six straight unit links (direct actions), six curved links with mixed actions, 24
straight links of length 0.25; paths: `tk.helix` and a 10-turn circle. For each case it prints
one Markdown row. Trajectory cases (solved from a converged first step):

- turn: the largest turn of any actuator's ball between two steps (the angle of
  `R_old^T R_new` of its local rotation), over the largest goal step relative to the reach; in
  brackets the ratio of that turn on the path sampled twice as finely (about 0.5 when the
  motion is continuous, about 1 for a jump);
- change: the same for the largest change of any activation angle;
- |angle|: the largest activation angle;
- travel: the sum of all ball turns along the path, and DLS's;
- bend: the largest bend between consecutive kinematic lines (degrees), and DLS's;
- steps/s of both methods on the same path (best of three runs each, after a warm-up solve
  that starts the thread pool) and their ratio.

Limited robots: goals made by FK of random configurations inside the limits, solved from
zeros; how many come back converged (which includes "inside the limits") by each method, the
mean time of one solve, how many any method reports converged with a limit broken, and a
400-step trajectory between two in-limit shapes (converged steps, inside the limits, turn).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import trunk_kinematics as tk


def circle(reach: float, steps: int) -> np.ndarray:
    s = np.linspace(0, 20 * np.pi, steps)
    return np.stack(
        [0.25 * reach * np.cos(s), 0.25 * reach * np.sin(s), reach * (0.58 + 0.08 * np.sin(s / 7))],
        axis=1,
    )


def ball_turns(robot: tk.Robot, angles: np.ndarray) -> np.ndarray:
    """(T - 1, n) angles of R_old^T R_new of every link's local rotation between steps."""
    rg = np.array([robot.fk(a).rotations for a in angles])
    parent = np.concatenate([np.broadcast_to(np.eye(3), (len(angles), 1, 3, 3)), rg[:, :-1]], 1)
    local = np.swapaxes(parent, -1, -2) @ rg
    d = np.swapaxes(local[:-1], -1, -2) @ local[1:]
    return np.arccos(np.clip((np.trace(d, axis1=-2, axis2=-1) - 1) / 2, -1, 1))


def largest_bend(robot: tk.Robot, angles: np.ndarray) -> float:
    p = np.array([robot.fk(a).positions for a in angles])
    d = np.diff(p, axis=1)
    d /= np.linalg.norm(d, axis=2)[..., None]
    d = np.concatenate([np.broadcast_to([0.0, 0.0, 1.0], (len(d), 1, 3)), d], axis=1)
    cos = np.clip((d[:, 1:] * d[:, :-1]).sum(2), -1, 1)
    return float(np.degrees(np.arccos(cos)).max())


def run(robot: tk.Robot, goals: np.ndarray, method: str) -> dict[str, float]:
    n = robot.n
    q0 = robot.solve(goals[0], np.zeros((n, 3)), method=method).angles
    best, tr = 0.0, None
    for _ in range(3):
        tr = None  # (the last result freed before the clock starts)
        t0 = time.perf_counter()
        tr = robot.solve_trajectory(goals, q0, method=method)
        best = max(best, len(goals) / (time.perf_counter() - t0))
    a = tr.angles
    turns = ball_turns(robot, a)
    return {
        "converged": float((tr.status == 0).mean()),
        "turn": float(turns.max()),
        "change": float(np.abs(np.diff(a, axis=0)).max()),
        "wind": float(np.abs(a).max()),
        "travel": float(turns.sum()),
        "bend": largest_bend(robot, a[::10]),
        "rate": best,
    }


def trajectory_row(label: str, robot: tk.Robot, path, steps: int) -> str:
    reach = robot.total_length
    g1, g2 = path(reach, steps), path(reach, 2 * steps)
    step = np.linalg.norm(np.diff(g1, axis=0), axis=1).max() / reach
    geo, fine, dls = run(robot, g1, "geometric"), run(robot, g2, "geometric"), run(robot, g1, "dls")
    return (
        f"| {label} | {geo['converged']:.0%} | {geo['turn'] / step:.1f} "
        f"({fine['turn'] / geo['turn']:.2f}) | {dls['turn'] / step:.1f} | "
        f"{geo['change'] / step:.1f} ({fine['change'] / geo['change']:.2f}) | {geo['wind']:.2f} | "
        f"{dls['wind']:.2f} | {geo['travel']:.0f} / {dls['travel']:.0f} | "
        f"{geo['bend']:.0f} / {dls['bend']:.0f} | {geo['rate']:,.0f} / {dls['rate']:,.0f} "
        f"({geo['rate'] / dls['rate']:.1f}x) |"
    )


def limited_row(label: str, robot: tk.Robot, configurations: np.ndarray) -> str:
    n = robot.n
    goals = np.array([robot.fk(q).end for q in configurations])
    solved, seconds, lying = {}, {}, 0
    for m in ("geometric", "dls", "rm"):
        ok = 0
        t0 = time.perf_counter()
        for g in goals:
            r = robot.solve(g, np.zeros((n, 3)), method=m)
            ok += r.status == "converged"
            lying += r.status == "converged" and not r.within_limits
        seconds[m] = (time.perf_counter() - t0) / len(goals)
        solved[m] = ok
    qa, qb = 0.8 * configurations[0], 0.8 * configurations[1]
    path = np.array([robot.fk(qa + (qb - qa) * t).end for t in np.linspace(0, 1, 400)])
    tr = robot.solve_trajectory(path, robot.solve(path[0], np.zeros((n, 3))).angles)
    step = np.linalg.norm(np.diff(path, axis=0), axis=1).max() / robot.total_length
    turn = ball_turns(robot, tr.angles).max() / step
    inside = sum(
        robot.solve(g, q).within_limits for g, q in zip(path[::40], tr.angles[::40], strict=True)
    )
    k = len(goals)
    return (
        f"| {label} | {solved['geometric']}/{k} | {solved['dls']}/{k} | {solved['rm']}/{k} | "
        f"{seconds['geometric'] * 1e6:.0f} / {seconds['dls'] * 1e6:.0f} us | {lying} | "
        f"{int((tr.status == 0).sum())}/400, {turn:.1f}, in limits {inside}/10 |"
    )


def in_cone(n: int, cone: float, k: int, rng: np.random.Generator) -> np.ndarray:
    """k configurations of n direct unit links whose every bend is within `cone`."""
    free = tk.Robot(lengths=[1.0] * n, actions="direct")
    out = []
    while len(out) < k:
        q = np.zeros((n, 3))
        a, b = rng.uniform(0, 2 * np.pi, n), cone * np.sqrt(rng.uniform(0, 1, n))
        q[:, 0], q[:, 1] = b * np.cos(a), b * np.sin(a)
        if largest_bend(free, q[None]) <= np.degrees(cone) - 1e-6:
            out.append(q)
    return np.array(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="goals per path (default 20000)")
    steps = parser.parse_args().steps
    six = tk.Robot(lengths=[1.0] * 6, actions="direct")
    # Warm-up: the thread pool started, the allocator's arenas sized, before any clock runs.
    six.solve_trajectory(tk.helix(6.0, steps), np.zeros((6, 3)))
    mixed = tk.Robot(
        lines=[[0.1 * (-1) ** i, 0.05 * i, 1.0] for i in range(6)],
        actions=["inverse", "direct"] * 3,
    )
    helix = lambda r, s: tk.helix(r, s)  # noqa: E731
    print(
        "| trajectory | converged | turn / goal step (finer) | dls | change / goal step (finer) "
        "| max angle | dls | travel, rad (dls) | bend, deg (dls) | steps/s (dls) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for label, robot, path in [
        ("six links, helix", six, helix),
        ("six links, 10-turn circle", six, circle),
        ("six curved links, mixed actions, helix", mixed, helix),
        ("24 links, helix", tk.Robot(lengths=[0.25] * 24, actions="direct"), helix),
    ]:
        print(trajectory_row(label, robot, path, steps), flush=True)
    print()
    print(
        "| limited robot | converged, geometric | dls | rm | one solve (dls) "
        "| converged outside limits | 400-step trajectory: converged, turn / step, inside |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    rng = np.random.default_rng(3)
    lims = np.zeros((6, 3, 2))
    lims[..., 0], lims[..., 1] = -0.6, 0.6
    limited = tk.Robot(lengths=[1.0] * 6, actions="direct", angle_limits=lims)
    print(limited_row("six links, angles +-0.6", limited, rng.uniform(-0.6, 0.6, (300, 6, 3))))
    coned = tk.Robot(lengths=[1.0] * 6, actions="direct", bend_limits=[0.4] * 6)
    print(limited_row("six links, bend cones 0.4 rad", coned, in_cone(6, 0.4, 200, rng)))


if __name__ == "__main__":
    main()

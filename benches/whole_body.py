"""Whole-body motion against the published figures: time per step and deviation from the path.

Run after `pip install .` (a release build):

    python benches/whole_body.py [--steps 20000] [--paths 32] [--repeat 5]

For n = 10 and n = 30 straight unit links (direct actions) the robot follows the leader through
the port at the origin along a space curve (out along +z, then a helix of radius 0.6 n / pi
about an axis bent away from z, sampled every 0.01 of a link), at `--steps` feed depths from 0
to its length, in one call from Python (`Robot.follow_the_leader`, a batch of depths). It
prints the best time per step of `--repeat` calls, and the largest deviation of any link end
past the port from the path (independent forward kinematics, `Robot.positions_at`, and the
distance to the polyline), relative to the reach; then a batch of `--paths` paths (the
helix turned about z, each path its own) at `--steps / --paths` depths each, in one call
(`follow_the_leader` of a (B, m, 3) batch, the paths on every thread of the pool:
`RAYON_NUM_THREADS`, else one per core), per step of all the paths, with the deviation
checked on every path; then the same for `Robot.fit_curve` on a batch of curves.

Published figures quoted beside them: a geometric follow-the-leader for a serpentine arm,
under 0.5 ms per step at 10 sections (doi 10.1177/1729881419874638); a cable-driven snake arm,
about 1.6 ms per step with under 0.8 mm deviation from the path (Xue & Fan 2022); a
sampling-based planner for continuum robots, 1.9 % mean shape deviation of the robot's length.
Targets here: under 5 us a step at 10 links, and 1e-9 of the reach.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import trunk_kinematics as tk


def path_for(n: int) -> np.ndarray:
    """Out of the port along +z for one link, then a helix bending away from z."""
    step = 0.01
    straight = np.stack([np.zeros(100), np.zeros(100), np.arange(100) * step], axis=1)
    radius, pitch = 0.6 * n / np.pi, 0.15 * n
    s = np.arange(1, int(3 * n / step)) * step
    a = s / np.hypot(radius, pitch / (2 * np.pi))
    helix = np.stack(
        [radius * (1 - np.cos(a)), pitch * a / (2 * np.pi), radius * np.sin(a)], axis=1
    )
    return np.concatenate([straight, helix + straight[-1] + [0, 0, step]])


def deviation(robot: tk.Robot, path: np.ndarray, traj: tk.Trajectory, every: int) -> float:
    """The largest distance of a link end past the port from the path, over every `every`-th
    step, relative to the reach."""
    assert traj.depths is not None
    a, e = path[:-1], np.diff(path, axis=0)
    qa = np.einsum("ij,ij->i", e, e)
    worst = 0.0
    for k in range(0, len(traj.depths), every):
        for p in robot.positions_at(traj.angles[k], float(traj.depths[k]))[1:]:
            if p[2] <= 0:
                continue
            t = np.clip(np.einsum("ij,ij->i", p - a, e) / qa, 0, 1)
            worst = max(worst, float(np.min(np.linalg.norm(a + e * t[:, None] - p, axis=1))))
    return worst / sum(robot.lengths)


def turned(path: np.ndarray, angle: float) -> np.ndarray:
    """The path turned by `angle` about the z axis (still out of the port along +z)."""
    c, s = np.cos(angle), np.sin(angle)
    return path @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--paths", type=int, default=32)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print("published: 0.5 ms/step at 10 sections; 1.6 ms/step, 0.8 mm; 1.9 % of length")
    print(f"{'links':>5} {'what':>18} {'us/step':>9} {'converged':>10} {'max deviation':>14}")
    for n in (10, 30):
        robot = tk.Robot(lengths=[1.0] * n)
        path = path_for(n)
        depths = np.linspace(0.0, float(n), args.steps)
        best, traj = np.inf, None
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            traj = robot.follow_the_leader(path, depths)
            best = min(best, time.perf_counter() - t0)
        assert traj is not None
        dev = deviation(robot, path, traj, max(1, args.steps // 200))
        ok = int(traj.converged.sum())
        print(
            f"{n:>5} {'follow the leader':>18} {best / args.steps * 1e6:>9.2f} "
            f"{ok:>5}/{args.steps:<4} {dev:>14.2e}"
        )
        per_path = max(2, args.steps // args.paths)
        paths = np.stack([turned(path, 2 * np.pi * b / args.paths) for b in range(args.paths)])
        depths = np.linspace(0.0, float(n), per_path)
        best, batch = np.inf, None
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            batch = robot.follow_the_leader(paths, depths)
            best = min(best, time.perf_counter() - t0)
        assert batch is not None
        dev = max(
            deviation(robot, paths[b], batch[b], max(1, per_path // 20)) for b in range(args.paths)
        )
        ok = int(batch.converged.sum())
        print(
            f"{n:>5} {f'batch {args.paths}x{per_path}':>18} "
            f"{best / (args.paths * per_path) * 1e6:>9.2f} "
            f"{ok:>5}/{args.paths * per_path:<4} {dev:>14.2e}"
        )
        curves = np.stack([path[: int(1.5 * n / 0.01)]] * 1000)
        best = np.inf
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            fit = robot.fit_curve(curves)
            best = min(best, time.perf_counter() - t0)
        ok = int((fit.status == "converged").sum())
        dev = float(fit.distances.max()) / n
        print(
            f"{n:>5} {'fit (m=' + str(curves.shape[1]) + ')':>18} {best / len(curves) * 1e6:>9.2f} "
            f"{ok:>5}/{len(curves):<4} {dev:>14.2e}"
        )


if __name__ == "__main__":
    main()

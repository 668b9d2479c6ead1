"""Peak memory of a 1,000,000-goal trajectory solve for six links.

Run after a release install (`pip install .`):

    python benches/memory.py [--goals N]

Robot: six straight unit links, the first inverse, the others direct; goals `tk.helix` from
the zero start, default method. Prints the output-array bytes, the resident set size before,
the peak (`ru_maxrss`) and the growth, so that "little more than the output arrays" is
measured, not assumed. The output bytes it prints leave out `rolls` (8 bytes per link and
step, 46 MiB for the default million goals), which the "overhead" line therefore includes.
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

import trunk_kinematics as tk


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", type=int, default=1_000_000)
    args = parser.parse_args()
    n = 6
    robot = tk.Robot(lengths=np.ones(n), actions=["inverse"] + ["direct"] * (n - 1))
    goals = tk.helix(n, args.goals)
    before = rss_mb()
    peak_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t0 = time.perf_counter()
    traj = robot.solve_trajectory(goals, np.zeros((n, 3)))
    seconds = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    arrays = (traj.angles, traj.corrections, traj.sequences, traj.rolls, traj.error)
    out = sum(x.nbytes for x in (*arrays, traj.iterations, traj.status))
    print(
        f"goals: {args.goals:,}  n: {n}  time: {seconds:.1f} s "
        f"({args.goals / seconds / 1e3:.0f} k steps/s)"
    )
    print(f"output arrays: {out / 2**20:.1f} MiB")
    print(f"RSS before: {before:.1f} MiB (peak so far {peak_before:.1f} MiB)")
    print(f"peak RSS: {peak:.1f} MiB; growth over the start: {peak - before:.1f} MiB")
    print(f"overhead beyond the outputs: {peak - before - out / 2**20:.1f} MiB")
    print(f"converged: {int((traj.status == 0).sum()):,}")


if __name__ == "__main__":
    main()

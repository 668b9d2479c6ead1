"""Python benchmarks: the binding's call overhead and the throughput of batches and trajectories.

Run after a release install (`pip install .`):

    python benches/bench_python.py [--quick]

Robot: n straight unit links with alternating direct and inverse actions, n = 6, 24, 100.
Columns: one `fk` call and `fk(...).end` at random angles; `fk_batch` of 200,000 random
configurations (50,000 for n = 100) into a new array and into a reused one (`out=`); one
`solve` call (a reachable goal from a random start); `solve_trajectory` along `tk.helix` from
the zero start (100,000, 20,000 and 5,000 steps), `solve_batch` of the helix's two halves as
two trajectories, and `solve_batch` of as many random reachable goals. `--quick` runs a tenth
of the batches and steps, with fewer repetitions.

Prints a Markdown table of medians over repeated runs (single timings vary with the machine's
load, see docs/performance.md). Compare the single-call rows with the criterion figures of
`cargo bench -p trunk-kinematics-benches` for the same n.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

import trunk_kinematics as tk


def median_seconds(fn: Callable[[], object], repeat: int, number: int) -> float:
    """Median over `repeat` runs of the mean time of `number` calls."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def robot(n: int) -> tk.Robot:
    actions = ["direct" if i % 2 == 0 else "inverse" for i in range(n)]
    return tk.Robot(lengths=np.ones(n), actions=actions)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions and goals")
    args = parser.parse_args()
    repeat = 5 if args.quick else 15
    rng = np.random.default_rng(0)
    rows = []
    for n in (6, 24, 100):
        r = robot(n)
        a = rng.uniform(-1.5, 1.5, size=(n, 3))
        fk_call = median_seconds(lambda r=r, a=a: r.fk(a), repeat, 2000)
        fk_end = median_seconds(lambda r=r, a=a: r.fk(a).end, repeat, 2000)
        batch = (200_000 if n <= 24 else 50_000) // (10 if args.quick else 1)
        angles = rng.uniform(-1.5, 1.5, size=(batch, n, 3))
        t_fk = median_seconds(lambda r=r, x=angles: r.fk_batch(x), max(3, repeat // 3), 1)
        buf = np.empty((batch, n + 1, 3))  # reused: no allocation, no first-touch page faults
        t_out = median_seconds(
            lambda r=r, x=angles, o=buf: r.fk_batch(x, out=o), max(3, repeat // 3), 1
        )
        goal = r.fk(rng.uniform(-np.pi, np.pi, (n, 3))).end
        start = rng.uniform(-np.pi, np.pi, (n, 3))
        solve_call = median_seconds(lambda r=r, g=goal, s=start: r.solve(g, s), repeat, 200)
        steps = {6: 100_000, 24: 20_000, 100: 5_000}[n] // (10 if args.quick else 1)
        path = tk.helix(n, steps)  # the smooth path of the trajectory benchmarks
        zeros = np.zeros((n, 3))
        t_traj = median_seconds(lambda r=r, p=path, z=zeros: r.solve_trajectory(p, z), 3, 1)
        # The same steps as two independent trajectories (the two halves of the helix), which
        # `solve_batch` runs side by side.
        halves = path[: steps - steps % 2].reshape(2, steps // 2, 3)
        t_two = median_seconds(lambda r=r, h=halves, z=zeros: r.solve_batch(h, z), 3, 1)
        goals = r.fk_batch(rng.uniform(-np.pi, np.pi, (steps, n, 3)))[:, -1]
        t_batch = median_seconds(lambda r=r, g=goals, z=zeros: r.solve_batch(g, z), 3, 1)
        rows.append(
            (n, fk_call, fk_end, batch / t_fk, batch / t_out, solve_call)
            + (steps / t_traj, halves.shape[0] * halves.shape[1] / t_two, steps / t_batch)
        )
    print(
        "| n | `fk` call | `fk(...).end` | `fk_batch` | `fk_batch(out=)` | `solve` call "
        "| `solve_trajectory` (helix) | `solve_batch` (its two halves) "
        "| `solve_batch` (random goals) |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n, fc, fe, fb, fo, sc, tr, t2, sb in rows:
        print(
            f"| {n} | {fc * 1e9:.0f} ns | {fe * 1e9:.0f} ns | {fb / 1e6:.2f} M/s "
            f"| {fo / 1e6:.2f} M/s | {sc * 1e6:.1f} us | {tr / 1e3:.0f} k steps/s "
            f"| {t2 / 1e3:.0f} k steps/s | {sb / 1e3:.0f} k/s |"
        )


if __name__ == "__main__":
    main()

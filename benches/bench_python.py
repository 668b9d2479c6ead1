"""Python-side benchmarks: call overhead of the binding and batch throughput.

Run after `pip install .` (a release build):

    python benches/bench_python.py [--quick]

Prints a Markdown table of medians over repeated runs (the machines are shared and noisy:
medians and ratios, not single timings). Compare the single-call rows with the criterion
figures of `cargo bench -p trunk-kinematics-benches` for the same n.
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
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = parser.parse_args()
    repeat = 5 if args.quick else 15
    rng = np.random.default_rng(0)
    rows = []
    for n in (6, 24, 100):
        r = robot(n)
        a = rng.uniform(-1.5, 1.5, size=(n, 3))
        single = median_seconds(lambda r=r, a=a: r.fk(a), repeat, 2000)
        single_end = median_seconds(lambda r=r, a=a: r.fk(a).end, repeat, 2000)
        batch = 200_000 if n <= 24 else 50_000
        angles = rng.uniform(-1.5, 1.5, size=(batch, n, 3))
        t_batch = median_seconds(lambda r=r, x=angles: r.fk_batch(x), max(3, repeat // 3), 1)
        rows.append((n, single * 1e9, single_end * 1e9, batch / t_batch))
    print("| n | `fk` call (ns) | `fk(...).end` (ns) | `fk_batch` configurations/s |")
    print("|---:|---:|---:|---:|")
    for n, s, e, b in rows:
        print(f"| {n} | {s:.0f} | {e:.0f} | {b / 1e6:.2f} M |")


if __name__ == "__main__":
    main()

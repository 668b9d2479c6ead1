"""Soak test: millions of random problems across the API, checking every output and the memory.

Run after a release install (`pip install .`):

    python benches/soak.py [N] [--seed S] [--every SECONDS]

Runs N problems (default 10,000,000; a batch call or a trajectory counts each of its problems)
in a loop over a mix of ``fk``, ``fk_batch``, ``correct`` (every policy), ``solve``,
``solve_batch`` and ``solve_trajectory`` (the geometric, rm and dls methods, with and without
obstacles, single solves also with goal directions) on random robots (1-12 links, straight or
curved, with or without limits, any activation order; replaced now and then), and hostile
inputs (NaN, wrong shapes, bad options) that must raise ``ValueError``. Every output is checked
for NaN and infinities, ``correct`` for reproducing its projections, the solves for their
reported error. The resident set size is sampled from ``/proc/self/statm`` every few seconds;
the summary gives problems, time, RSS at start, maximum and end, and the growth. Exits 1 on
any failure.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from collections import Counter
from typing import Any

import numpy as np

import trunk_kinematics as tk

PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_bytes() -> int:
    """Current resident set size (``/proc/self/statm``; peak RSS from ``resource`` elsewhere)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * PAGE
    except OSError:  # not Linux: the peak is the best we have
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def random_robot(rng: np.random.Generator) -> tk.Robot:
    n = int(rng.integers(1, 13))
    lengths = rng.uniform(0.2, 3.0, n) * 10.0 ** rng.integers(-2, 3)
    kwargs: dict[str, Any] = {}
    if rng.random() < 0.3:
        dirs = rng.normal(size=(n, 3))
        kwargs["lines"] = dirs / np.linalg.norm(dirs, axis=1, keepdims=True) * lengths[:, None]
    else:
        kwargs["lengths"] = lengths
    if rng.random() < 0.25:
        kwargs["bend_limits"] = np.full(n, rng.uniform(0.5, np.pi))
    if rng.random() < 0.25:
        lo = rng.uniform(-4, 0)
        kwargs["angle_limits"] = np.tile([[lo, lo + 4.0]], (n, 3, 1))
    return tk.Robot(
        actions=list(rng.choice(["direct", "inverse"], n)),
        order=str(rng.choice(["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"])),
        **kwargs,
    )


class Failure(Exception):
    pass


def check(ok: bool, what: str) -> None:
    if not ok:
        raise Failure(what)


def finite(a: Any) -> bool:
    return bool(np.isfinite(a).all())


HOSTILE = [
    ("fk", lambda r, rng: r.fk(np.full((r.n, 3), np.nan))),
    ("fk", lambda r, rng: r.fk(np.zeros((r.n + 1, 3)))),
    ("fk_batch", lambda r, rng: r.fk_batch(np.zeros((2, r.n, 2)))),
    ("fk_batch", lambda r, rng: r.fk_batch(np.array([[[np.inf] * 3] * r.n]))),
    ("solve", lambda r, rng: r.solve([np.nan, 0, 0], np.zeros((r.n, 3)))),
    ("solve", lambda r, rng: r.solve([1e300, 0, 0], np.zeros((r.n, 3)))),
    ("solve", lambda r, rng: r.solve([1, 0, 0], np.zeros((r.n, 3)), tol=-1.0)),
    ("solve", lambda r, rng: r.solve([1, 0, 0], np.zeros((r.n, 3)), method="newton")),
    ("solve", lambda r, rng: r.solve([1, 0, 0], np.zeros((r.n, 3)), max_iter=-3)),
    ("solve", lambda r, rng: r.solve([1, 0, 0], np.zeros((r.n, 3)), direction=[0, 0, 0])),
    ("correct", lambda r, rng: r.correct(np.zeros((r.n, 3)), np.ones((r.n, 3)) * 1e9)),
    ("correct", lambda r, rng: r.correct(np.zeros((r.n, 3)), "projections")),
    ("solve_batch", lambda r, rng: r.solve_batch(np.zeros((2, 2)), np.zeros((r.n, 3)))),
    ("robot", lambda r, rng: tk.Robot(lengths=[1.0, -1.0])),
    ("robot", lambda r, rng: tk.Robot(lengths=[1.0], bend_limits=[4.0])),
    ("robot", lambda r, rng: tk.Robot.from_toml("links = 3")),
]


def soak(total: int, seed: int, every: float) -> int:
    rng = np.random.default_rng(seed)
    robots = [random_robot(rng) for _ in range(32)]
    counts: Counter[str] = Counter()
    done = 0
    t0 = time.perf_counter()
    rss0 = rss_bytes()
    rss_max = rss0
    samples = [(0.0, rss0)]
    next_sample = t0 + every
    while done < total:
        if rng.random() < 0.02:
            robots[int(rng.integers(len(robots)))] = random_robot(rng)
        robot = robots[int(rng.integers(len(robots)))]
        n = robot.n
        op = rng.choice(
            ["fk", "fk_batch", "correct", "solve", "solve_batch", "trajectory", "hostile"],
            p=[0.15, 0.15, 0.15, 0.1, 0.15, 0.05, 0.25],
        )
        if op == "fk":
            pose = robot.fk(rng.uniform(-7, 7, (n, 3)))
            check(finite(pose.positions) and finite(pose.rotations), "fk: not finite")
            k = 1
        elif op == "fk_batch":
            k = int(rng.integers(1, 8192))
            out = robot.fk_batch(rng.uniform(-7, 7, (k, n, 3)))
            check(out.shape == (k, n + 1, 3) and finite(out), "fk_batch: not finite")
        elif op == "correct":
            want = robot.fk(rng.uniform(-4, 4, (n, 3))).projections
            policy = str(rng.choice(["smallest", "nearest", "limits"]))
            step = robot.correct(rng.uniform(-4, 4, (n, 3)), want, policy)
            got = robot.fk(step.angles).projections
            err = np.linalg.norm(got - want, axis=1)
            check(finite(step.angles) and (err <= 1e-9 * robot.lengths).all(), "correct: wrong")
            k = 1
        elif op in ("solve", "solve_batch", "trajectory"):
            method = str(rng.choice(["geometric", "geometric", "rm", "dls"]))
            kwargs: dict[str, Any] = {"method": method, "max_iter": 200}
            if rng.random() < 0.2:
                c = rng.normal(size=3) * robot.total_length
                kwargs["obstacles"] = np.array([[*c, 0.1 * robot.total_length]])
            reach = robot.total_length
            if op == "solve":
                goal = rng.normal(size=3) * reach * 0.6
                if rng.random() < 0.2:
                    kwargs["direction"] = rng.normal(size=3)
                sol = robot.solve(goal, rng.uniform(-3, 3, (n, 3)), **kwargs)
                end = robot.fk(sol.angles).end
                slack = 1e-9 * (reach + np.linalg.norm(goal))
                check(finite(sol.angles) and np.isfinite(sol.error), "solve: not finite")
                check(np.linalg.norm(end - goal) <= sol.error + slack, "solve: error understated")
                k = 1
            else:
                if op == "solve_batch":
                    k = int(rng.integers(1, 2048 if method == "geometric" else 256))
                    goals = rng.normal(size=(k, 3)) * reach * 0.6
                    out = robot.solve_batch(goals, np.zeros((n, 3)), **kwargs)
                else:
                    k = int(rng.integers(1, 512))
                    goals = np.cumsum(rng.normal(size=(k, 3)) * 0.02 * reach, axis=0)
                    out = robot.solve_trajectory(goals, np.zeros((n, 3)), **kwargs)
                check(finite(out.angles) and finite(out.error), f"{op}: not finite")
                check(bool((out.status < len(tk.Status)).all()), f"{op}: bad status")
                ends = robot.fk_batch(out.angles.reshape(-1, n, 3))[:, -1]
                slack = 1e-9 * (reach + np.linalg.norm(goals, axis=1))
                gap = np.linalg.norm(ends - goals, axis=1)
                check(bool((gap <= out.error + slack).all()), f"{op}: error understated")
        else:
            name, call = HOSTILE[int(rng.integers(len(HOSTILE)))]
            try:
                call(robot, rng)
            except ValueError:
                pass
            else:
                raise Failure(f"hostile {name}: no ValueError")
            k = 1
            op = f"hostile {name}"
        counts[str(op)] += k
        done += k
        now = time.perf_counter()
        if now >= next_sample:
            rss = rss_bytes()
            rss_max = max(rss_max, rss)
            samples.append((now - t0, rss))
            next_sample = now + every
            rate = done / (now - t0)
            print(
                f"{done:>12,} problems  {now - t0:7.1f} s  {rate:>10,.0f}/s  "
                f"RSS {rss / 2**20:7.1f} MiB",
                flush=True,
            )
    elapsed = time.perf_counter() - t0
    rss_end = rss_bytes()
    rss_max = max(rss_max, rss_end)
    # Growth after warm-up: the first sample taken after 10% of the run against the end.
    warm = next((r for t, r in samples if t >= 0.1 * elapsed), rss0)
    print("\nsummary")
    print(f"  problems   {done:,} ({', '.join(f'{k} {v:,}' for k, v in sorted(counts.items()))})")
    print(f"  time       {elapsed:.1f} s ({done / elapsed:,.0f} problems/s)")
    print(
        f"  RSS        start {rss0 / 2**20:.1f} MiB, max {rss_max / 2**20:.1f} MiB, "
        f"end {rss_end / 2**20:.1f} MiB"
    )
    print(
        f"  growth     {(rss_end - rss0) / 2**20:+.1f} MiB over the run, "
        f"{(rss_end - warm) / 2**20:+.1f} MiB after warm-up"
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("n", nargs="?", type=int, default=10_000_000, help="problems to run")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--every", type=float, default=5.0, help="seconds between RSS samples")
    args = parser.parse_args(argv)
    try:
        return soak(args.n, args.seed, args.every)
    except Failure as e:
        print(f"FAILED: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

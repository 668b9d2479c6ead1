"""Concurrency and determinism: shared robots used from many threads at once, and outputs that
are bit-identical whatever the number of threads (in-process and across rayon thread counts)."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import textwrap
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest

import trunk_kinematics as tk


def problems(seed: int) -> tuple[tk.Robot, dict[str, Any]]:
    rng = np.random.default_rng(seed)
    n = 6
    robot = tk.Robot(
        lengths=rng.uniform(0.5, 2.0, n),
        actions=list(rng.choice(["direct", "inverse"], n)),
        bend_limits=np.full(n, 1.2) if seed % 2 else None,
    )
    angles = rng.uniform(-np.pi, np.pi, (200, n, 3))
    goals = robot.fk_batch(rng.uniform(-1, 1, (300, n, 3)))[:, -1]
    pose = robot.fk(rng.uniform(-np.pi, np.pi, (n, 3)))
    return robot, {
        "angles": angles,
        "goals": goals,
        "paths": goals[:60].reshape(6, 10, 3),
        "start": np.zeros((n, 3)),
        "projections": pose.projections,
    }


def work(robot: tk.Robot, d: dict[str, Any], k: int) -> list[bytes]:
    """One thread's calls, as raw bytes (bit-for-bit comparison)."""
    out = [robot.fk_batch(d["angles"]).tobytes(), robot.end_effector_batch(d["angles"]).tobytes()]
    out.append(robot.jacobian(d["angles"][k]).tobytes())
    batch = robot.solve_batch(d["goals"], d["start"], method=["geometric", "dls"][k % 2])
    out += [batch.angles.tobytes(), batch.error.tobytes(), batch.status.tobytes()]
    paths = robot.solve_batch(d["paths"], d["start"])
    out += [paths.angles.tobytes(), paths.iterations.tobytes()]
    step = robot.correct(d["angles"][k], d["projections"], ["smallest", "nearest", "limits"][k % 3])
    out += [step.angles.tobytes(), step.corrections.tobytes(), step.sequences.tobytes()]
    out.append(robot.solve(d["goals"][k], d["start"]).angles.tobytes())
    return out


@pytest.mark.parametrize("threads", [4, 8])
def test_shared_robots_from_many_threads_match_serial_calls(threads: int) -> None:
    cases = [problems(seed) for seed in range(2)]
    jobs = [(robot, d, k) for robot, d in cases for k in range(6)]
    serial = [work(*job) for job in jobs]
    with ThreadPoolExecutor(threads) as pool:
        # Every job three times, interleaved: the same robot objects used concurrently.
        futures = [pool.submit(work, *job) for _ in range(3) for job in jobs]
        results = [f.result() for f in futures]
    for i, got in enumerate(results):
        assert got == serial[i % len(jobs)], f"job {i % len(jobs)} differs"


def test_concurrent_fk_on_one_robot() -> None:
    robot, d = problems(3)
    calls: list[Callable[[], bytes]] = [
        lambda: robot.fk(d["angles"][0]).positions.tobytes(),
        lambda: robot.fk_batch(d["angles"]).tobytes(),
    ] * 8
    want = [c() for c in calls]
    with ThreadPoolExecutor(8) as pool:
        for _ in range(5):
            assert list(pool.map(lambda c: c(), calls)) == want


SCRIPT = textwrap.dedent(
    """
    import hashlib, sys
    import numpy as np
    import trunk_kinematics as tk
    rng = np.random.default_rng(7)
    n = 8
    robot = tk.Robot(lengths=rng.uniform(0.5, 2, n), bend_limits=np.full(n, 1.0))
    h = hashlib.sha256()
    angles = rng.uniform(-np.pi, np.pi, (5000, n, 3))
    h.update(robot.fk_batch(angles).tobytes())
    h.update(robot.end_effector_batch(rng.uniform(-np.pi, np.pi, (30000, n, 3))).tobytes())
    goals = robot.fk_batch(rng.uniform(-0.5, 0.5, (3000, n, 3)))[:, -1]
    for method in ("geometric", "rm", "dls"):
        b = robot.solve_batch(goals[:1000], np.zeros((n, 3)), method=method)
        for a in (b.angles, b.corrections, b.sequences, b.error, b.iterations, b.status):
            h.update(a.tobytes())
    paths = robot.solve_batch(goals.reshape(30, 100, 3), np.zeros((n, 3)))
    h.update(paths.angles.tobytes())
    t = robot.solve_trajectory(goals[:500], np.zeros((n, 3)))
    h.update(t.angles.tobytes())
    h.update(t.error.tobytes())
    sys.stdout.write(h.hexdigest())
    """
)


def test_outputs_are_identical_across_thread_counts_and_runs() -> None:
    digests = {}
    for threads in ("1", "2", "3", "2"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        run = subprocess.run(
            [sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True
        )
        digests.setdefault(threads, []).append(run.stdout)
    flat = [d for ds in digests.values() for d in ds]
    assert len(set(flat)) == 1, digests
    assert len(flat[0]) == len(hashlib.sha256().hexdigest())

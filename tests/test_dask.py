"""The scale-out example (examples/dask_batch.py) on dask.distributed worker processes: robots
pickle to the workers, and the chunks solved there, concatenated, are the same bits as one
direct call. The clusters run in child processes under timeouts, so a hang fails the test."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import trunk_kinematics as tk

pytest.importorskip("dask.array")
distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "dask_batch.py"
# Small enough for a few seconds, in uneven chunks (6000 = 8 x 700 + 400).
ARGS = ["--goals", "6000", "--chunk", "700"]


def run_example(*args: str) -> list[str]:
    """The example's output lines; it exits 0 only if every result is identical."""
    done = subprocess.run(
        [sys.executable, str(EXAMPLE), *args],
        capture_output=True,
        text=True,
        timeout=90,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[0].startswith("scheduler tcp://") and lines[0].endswith(", 2 workers")
    checks = lines[1:]
    assert len(checks) == 4, done.stdout
    for line in checks:
        assert line.endswith("identical to the direct call: True"), line
    return lines


def test_robots_pickle_through_distributed_serialization() -> None:
    from distributed.protocol import deserialize, serialize

    rng = np.random.default_rng(1)
    for path in sorted((ROOT / "robots").iterdir()):
        robot = tk.Robot.load(path)
        back = deserialize(*serialize(robot))
        assert isinstance(back, tk.Robot) and back == robot
        a = rng.uniform(-1, 1, (robot.n, 3))
        np.testing.assert_array_equal(back.fk(a).positions, robot.fk(a).positions)


def test_example_on_a_local_cluster_of_worker_processes() -> None:
    run_example(*ARGS)


def test_example_on_a_scheduler_address(tmp_path: Path) -> None:
    """A cluster started as on real machines (`dask scheduler`, `dask worker`), the example
    pointed at the scheduler's address."""
    scheduler_file = tmp_path / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    common = ["--scheduler-file", str(scheduler_file), "--no-dashboard"]
    procs = [
        subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", "0", *common],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
    ]
    try:
        deadline = time.monotonic() + 30
        while not scheduler_file.exists() or not scheduler_file.read_text().strip():
            assert procs[0].poll() is None, "the scheduler exited"
            assert time.monotonic() < deadline, "no scheduler file after 30 s"
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        procs.append(
            subprocess.Popen(
                [*dask, "worker", "--nworkers", "2", "--nthreads", "1", *common],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
                env={**os.environ, "RAYON_NUM_THREADS": "1"},
            )
        )
        lines = run_example(address, "--workers", "2", *ARGS)
        assert lines[0].startswith(f"scheduler {address},")
    finally:
        for proc in reversed(procs):
            # Each was started in a session of its own: the group is it and its children.
            os.killpg(proc.pid, signal.SIGTERM)
        for proc in reversed(procs):
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=15)

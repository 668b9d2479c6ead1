"""Scale-out: solve a large batch of end-effector goals with dask, chunk by chunk.

Each chunk of goals is one `Robot.solve_batch` call (which itself runs in parallel with the GIL
released). Every problem of a batch is independent, so the chunks' results, concatenated, are
the same bits as one direct call on all the goals.

- `solve_with_dask`: a dask array of goals, one `solve_batch` per block, on any dask scheduler
  (threads in this process, or a `distributed.Client`).
- `solve_on_cluster`: `dask.distributed` futures; the robot is pickled to every worker once,
  and every field of the `Trajectory` comes back as numpy arrays. Goals (B, 3) or trajectories
  (B, T, 3), split along B.

    python examples/dask_batch.py                   # starts a LocalCluster of worker processes
    python examples/dask_batch.py tcp://host:8786   # a running cluster's scheduler

Needs `pip install "trunk-kinematics[dask]"` (dask.array and distributed) where it runs, and
the same trunk-kinematics on every worker. Exits with status 1 if a result differs from the
direct call.
"""

from __future__ import annotations

import argparse
import contextlib
import os

import dask.array as da
import numpy as np
import numpy.typing as npt
from distributed import Client, LocalCluster

import trunk_kinematics as tk

# The arrays of a `Trajectory` (which itself does not pickle: workers send these back).
FIELDS = ("angles", "corrections", "sequences", "rolls", "error", "iterations", "status")


def solve_with_dask(
    robot: tk.Robot,
    goals: npt.NDArray[np.float64],
    angles0: npt.NDArray[np.float64],
    chunk: int = 10_000,
    scheduler: str | Client = "threads",
) -> npt.NDArray[np.float64]:
    """Joint angles (B, n, 3) for goals (B, 3), one `solve_batch` per dask chunk.

    `scheduler` is a dask scheduler name ("threads", "synchronous") or a `distributed.Client`.
    """
    n = robot.n
    lazy = da.from_array(goals, chunks=(chunk, 3))

    def block(g: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return robot.solve_batch(g, angles0).angles

    angles = lazy.map_blocks(
        block, dtype=np.float64, chunks=(lazy.chunks[0], (n,), (3,)), new_axis=2
    )
    result: npt.NDArray[np.float64] = angles.compute(scheduler=scheduler)
    return result


def solve_on_cluster(
    client: Client,
    robot: tk.Robot,
    goals: npt.NDArray[np.float64],
    angles0: npt.NDArray[np.float64],
    chunk: int = 10_000,
) -> dict[str, npt.NDArray[np.generic]]:
    """Every field of `robot.solve_batch(goals, angles0)` (see `FIELDS`), solved on the
    cluster's workers: `chunk` problems (or trajectories) of `goals` per task."""
    goals = np.asarray(goals, dtype=np.float64)

    # Nested, so that it is pickled by value: the workers need trunk-kinematics, not this file.
    def solve_chunk(
        g: npt.NDArray[np.float64], robot: tk.Robot, angles0: npt.NDArray[np.float64]
    ) -> dict[str, npt.NDArray[np.generic]]:
        t = robot.solve_batch(g, angles0)
        return {f: np.asarray(getattr(t, f)) for f in FIELDS}

    # The robot is pickled once per worker. Fresh keys (hash=False, pure=False): a call soon
    # after another on the same inputs must not reuse keys whose release is still on its way
    # to the scheduler.
    [on_workers] = client.scatter([robot], broadcast=True, hash=False)
    pieces = [goals[i : i + chunk] for i in range(0, max(len(goals), 1), chunk)]
    futures = client.map(solve_chunk, pieces, robot=on_workers, angles0=angles0, pure=False)
    parts: list[dict[str, npt.NDArray[np.generic]]] = client.gather(futures)
    return {f: np.concatenate([p[f] for p in parts]) for f in FIELDS}


def _identical(a: dict[str, npt.NDArray[np.generic]], t: tk.Trajectory) -> bool:
    return all(np.array_equal(a[f], getattr(t, f)) for f in FIELDS)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "address",
        nargs="?",
        help="a running dask scheduler, e.g. tcp://host:8786 (default: start a LocalCluster)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        help="worker processes of the LocalCluster (default 2); with an address, the workers "
        "to wait for (default 1)",
    )
    parser.add_argument(
        "--goals", type=int, default=50_000, help="end-effector goals (default 50000)"
    )
    parser.add_argument("--chunk", type=int, default=10_000, help="goals per task (default 10000)")
    args = parser.parse_args(argv)

    robot = tk.Robot.paper_six_link(1.0)
    rng = np.random.default_rng(0)
    goals = robot.fk_batch(rng.uniform(-np.pi, np.pi, size=(args.goals, 6, 3)))[:, -1]
    paths = tk.helix(robot.total_length, 200) * rng.uniform(0.9, 1.05, size=(64, 1, 1))
    angles0 = np.zeros((6, 3))
    direct = robot.solve_batch(goals, angles0)
    direct_paths = robot.solve_batch(paths, angles0)

    checks: dict[str, bool] = {}
    threads = solve_with_dask(robot, goals, angles0, args.chunk)
    checks[f"{args.goals} goals, dask.array, threads"] = np.array_equal(threads, direct.angles)

    with contextlib.ExitStack() as stack:
        if args.address is None:
            # One thread per worker process; the package's own thread pool in each worker
            # shares the cores (the results do not depend on its number of threads).
            workers = args.workers or 2
            cores = max(1, (os.cpu_count() or 1) // workers)
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    env={"RAYON_NUM_THREADS": str(cores)},
                )
            )
            client = stack.enter_context(Client(cluster))
        else:
            client = stack.enter_context(Client(args.address, timeout=30))
            client.wait_for_workers(args.workers or 1, timeout=60)
        print(f"scheduler {client.scheduler.address}, {len(client.nthreads())} workers")

        on_cluster = solve_with_dask(robot, goals, angles0, args.chunk, scheduler=client)
        checks[f"{args.goals} goals, dask.array, cluster"] = np.array_equal(
            on_cluster, direct.angles
        )
        fields = solve_on_cluster(client, robot, goals, angles0, args.chunk)
        checks[f"{args.goals} goals, futures, cluster, every field"] = _identical(fields, direct)
        fields = solve_on_cluster(client, robot, paths, angles0, chunk=8)
        checks["64 trajectories of 200 steps, futures, cluster"] = _identical(fields, direct_paths)

    for name, same in checks.items():
        print(f"{name}: identical to the direct call: {same}")
    return 0 if all(checks.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())

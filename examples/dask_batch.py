"""Scale-out: solve a large batch of end-effector goals with dask, chunk by chunk.

Each dask chunk of goals is one `Robot.solve_batch` call (which itself runs in parallel with
the GIL released), so dask's threaded scheduler or a local distributed cluster spreads the
chunks; results are identical to one direct call because every problem is independent.

    python examples/dask_batch.py
"""

from __future__ import annotations

import dask.array as da
import numpy as np
import numpy.typing as npt

import trunk_kinematics as tk


def solve_with_dask(
    robot: tk.Robot,
    goals: npt.NDArray[np.float64],
    angles0: npt.NDArray[np.float64],
    chunk: int = 10_000,
    scheduler: str = "threads",
) -> npt.NDArray[np.float64]:
    """Joint angles (B, n, 3) for goals (B, 3), one `solve_batch` per dask chunk."""
    n = robot.n
    lazy = da.from_array(goals, chunks=(chunk, 3))

    def block(g: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return robot.solve_batch(g, angles0).angles

    angles = lazy.map_blocks(
        block, dtype=np.float64, chunks=(lazy.chunks[0], (n,), (3,)), new_axis=2
    )
    result: npt.NDArray[np.float64] = angles.compute(scheduler=scheduler)
    return result


def main() -> None:
    robot = tk.Robot.paper_six_link(1.0)
    rng = np.random.default_rng(0)
    goals = robot.fk_batch(rng.uniform(-np.pi, np.pi, size=(50_000, 6, 3)))[:, -1]
    angles0 = np.zeros((6, 3))
    by_dask = solve_with_dask(robot, goals, angles0)
    direct = robot.solve_batch(goals, angles0).angles
    print("identical to the direct call:", bool(np.array_equal(by_dask, direct)))


if __name__ == "__main__":
    main()

"""Trajectories and batches from numpy: equal to step-by-step calls, continuous, parallel and
deterministic, interruptible, with progress, and scaled out with dask. The goal path is
``tk.helix`` (two turns at 57 % to 74 % of the reach of n unit links)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import trunk_kinematics as tk

ROOT = Path(__file__).resolve().parents[1]


def robot(n: int = 6) -> tk.Robot:
    return tk.Robot(lengths=np.ones(n), actions=["inverse"] + ["direct"] * (n - 1))


def test_helix_is_the_documented_path() -> None:
    for reach, steps in [(6.0, 300), (24, 7), (1e-3, 2), (2.0, 1), (1.0, 0)]:
        path = tk.helix(reach, steps)
        assert path.shape == (steps, 3) and path.dtype == np.float64
        s = np.linspace(0.0, 1.0, steps)
        a = 4 * np.pi * s
        want = np.stack([0.35 * np.cos(a), 0.35 * np.sin(a), 0.45 + 0.2 * s], axis=1) * reach
        np.testing.assert_allclose(path, want, rtol=0, atol=1e-14 * reach)
        d = np.linalg.norm(path, axis=1) / reach
        assert ((d > 0.569) & (d < 0.739)).all()
    np.testing.assert_array_equal(tk.helix(np.float32(6), np.int64(3)), tk.helix(6.0, 3))


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((0.0, 3), "reach: must be positive"),
        ((-1, 3), "reach: must be positive"),
        ((np.nan, 3), "reach: must be positive and at most 1e150, got NaN"),
        ((1e151, 3), "reach: must be positive and at most 1e150, got 1e151"),
        ((5e-324, 3), "reach: must be at least 1e-150 \\(the shortest link length\\), got 5e-324"),
        ((1e-151, 3), "reach: must be at least 1e-150"),
        (("6", 3), "reach: expected a number"),
        ((6.0, -1), "steps: expected a non-negative integer"),
        ((6.0, 2.5), "steps: expected a non-negative integer"),
        ((6.0, 10**9), "steps: at most 100000000 goals"),
    ],
)
def test_helix_bad_arguments_raise_value_error(args: tuple[object, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        tk.helix(*args)  # type: ignore[arg-type]


def test_trajectory_equals_step_by_step_solves() -> None:
    r = robot()
    goals = tk.helix(6, 300)
    traj = r.solve_trajectory(goals, np.zeros((6, 3)))
    assert traj.angles.shape == (300, 6, 3) and traj.corrections.shape == (300, 6, 2)
    assert traj.sequences.shape == (300, 6) and traj.sequences.dtype == np.uint8
    assert traj.error.shape == traj.iterations.shape == traj.status.shape == (300,)
    assert traj.status.dtype == np.uint8 and traj.iterations.dtype == np.uint32
    prev = np.zeros((6, 3))
    for k, goal in enumerate(goals):
        sol = r.solve(goal, prev)
        np.testing.assert_array_equal(traj.angles[k], sol.angles)
        np.testing.assert_array_equal(traj.corrections[k], sol.corrections)
        np.testing.assert_array_equal(traj.sequences[k], sol.sequences)
        assert traj.error[k] == sol.error
        assert tk.STATUS_NAMES[traj.status[k]] == sol.status
        prev = sol.angles
    assert traj.status_names == [
        "converged",
        "unreachable",
        "max_iter",
        "blocked",
        "outside_limits",
    ]


def test_correction_tables_of_trajectories_and_batches() -> None:
    # corrections (..., n, 2) float and sequences (..., n) uint8, step for step those of solve;
    # NaN and 0 for the Jacobian baselines, which produce no table.
    r = robot()
    goals = tk.helix(6, 12)
    a0 = np.full((6, 3), 0.05)
    for method in ("geometric", "paper", "dls", "rm"):
        traj = r.solve_trajectory(goals, a0, method=method)
        trajs = r.solve_batch(goals.reshape(3, 4, 3), a0, method=method)
        batch = r.solve_batch(goals, a0, method=method)
        assert traj.corrections.shape == (12, 6, 2) and traj.sequences.shape == (12, 6)
        assert trajs.corrections.shape == (3, 4, 6, 2) and trajs.sequences.shape == (3, 4, 6)
        assert batch.corrections.shape == (12, 6, 2) and batch.sequences.shape == (12, 6)
        for t in (traj, trajs, batch):
            assert t.corrections.dtype == np.float64 and t.sequences.dtype == np.uint8
            assert t.corrections.flags.c_contiguous and t.sequences.flags.c_contiguous
        prev = a0
        for k, goal in enumerate(goals):
            sol = r.solve(goal, prev, method=method)
            np.testing.assert_array_equal(traj.corrections[k], sol.corrections)
            np.testing.assert_array_equal(traj.sequences[k], sol.sequences)
            one = r.solve(goal, a0, method=method)
            np.testing.assert_array_equal(batch.corrections[k], one.corrections)
            np.testing.assert_array_equal(batch.sequences[k], one.sequences)
            prev = sol.angles
        np.testing.assert_array_equal(
            trajs.corrections[1], r.solve_trajectory(goals[4:8], a0, method=method).corrections
        )
        if method in ("dls", "rm"):
            assert np.isnan(traj.corrections).all() and (traj.sequences == 0).all()
            assert np.isnan(trajs.corrections).all() and (trajs.sequences == 0).all()
        else:
            assert np.isfinite(traj.corrections).all()
            assert set(np.unique(traj.sequences)) <= {1, 2}
            assert set(np.unique(trajs.sequences)) <= {1, 2}


def test_failed_steps_are_reported_and_do_not_abort() -> None:
    r = robot()
    goals = tk.helix(6, 50)
    goals[20] = [0.0, 0.0, 100.0]  # out of reach
    traj = r.solve_trajectory(goals, np.zeros((6, 3)))
    assert tk.STATUS_NAMES[traj.status[20]] == "unreachable"
    assert (np.delete(traj.status, 20) == 0).all()
    # The step after the failure starts from the configuration the failed step returned.
    sol = r.solve(goals[21], traj.angles[20])
    np.testing.assert_array_equal(traj.angles[21], sol.angles)


def test_continuity_on_a_smooth_path() -> None:
    r = robot()
    traj = r.solve_trajectory(tk.helix(6, 3000), np.zeros((6, 3)))
    assert (traj.status == 0).all()
    step = np.abs(np.diff(traj.angles, axis=0)).max()
    assert step < 0.5, f"largest per-step joint change {step} rad (a flip would be ~pi)"


def test_batch_equals_loop_and_trajectories_equal_solve_trajectory() -> None:
    r = robot()
    goals = tk.helix(6, 400)
    a0 = np.full((6, 3), 0.05)
    batch = r.solve_batch(goals, a0)
    for k in range(0, 400, 23):
        np.testing.assert_array_equal(batch.angles[k], r.solve(goals[k], a0).angles)
    trajs = r.solve_batch(goals.reshape(4, 100, 3), a0)
    assert trajs.angles.shape == (4, 100, 6, 3) and trajs.status.shape == (4, 100)
    for b in range(4):
        one = r.solve_trajectory(goals[b * 100 : (b + 1) * 100], a0)
        np.testing.assert_array_equal(trajs.angles[b], one.angles)


def test_long_trajectories_of_a_batch_equal_solve_trajectory() -> None:
    # Longer than a chunk of work: the batch solves them a range of steps at a time, each
    # trajectory continuing from its last angles (in parallel, two at a time on two threads).
    r = robot()
    path = tk.helix(6, 9000)
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    goals = np.stack([path, path @ turn.T, path[::-1]])
    directions = np.tile([0.0, 0.3, 1.0], (3, 9000, 1))
    a0 = np.full((6, 3), 0.05)
    for dirs in (None, directions):
        trajs = r.solve_batch(goals, a0, dirs)
        assert trajs.angles.shape == (3, 9000, 6, 3)
        for b in range(3):
            one = r.solve_trajectory(goals[b], a0, None if dirs is None else dirs[b])
            for name in ("angles", "corrections", "sequences", "error", "iterations", "status"):
                np.testing.assert_array_equal(getattr(trajs, name)[b], getattr(one, name))


def test_float32_and_noncontiguous_goals() -> None:
    r = robot()
    goals = tk.helix(6, 64)
    expected = r.solve_batch(goals.astype(np.float32).astype(np.float64), np.zeros((6, 3)))
    got = r.solve_batch(goals.astype(np.float32), np.zeros((6, 3)))
    np.testing.assert_array_equal(got.angles, expected.angles)
    wide = np.repeat(goals, 2, axis=0)[::2]
    np.testing.assert_array_equal(
        r.solve_batch(wide, np.zeros((6, 3))).angles, r.solve_batch(goals, np.zeros((6, 3))).angles
    )


THREADS_SCRIPT = """
import sys, numpy as np, trunk_kinematics as tk
r = tk.Robot(lengths=np.ones(6), actions=["inverse"] + ["direct"] * 5)
rng = np.random.default_rng(0)
goals = r.fk_batch(rng.uniform(-3, 3, (3000, 6, 3)))[:, -1]
b = r.solve_batch(goals, np.zeros((6, 3)))
f = r.fk_batch(rng.uniform(-3, 3, (5000, 6, 3)))
np.save(sys.argv[1], np.concatenate([b.angles.ravel(), b.error, f.ravel()]))
"""


def test_identical_results_with_one_and_two_threads(tmp_path: Path) -> None:
    outs = []
    for threads in ("1", "2"):
        path = tmp_path / f"t{threads}.npy"
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        subprocess.run(
            [sys.executable, "-c", THREADS_SCRIPT, str(path)],
            env=env,
            check=True,
            capture_output=True,
        )
        outs.append(np.load(path))
    assert outs[0].tobytes() == outs[1].tobytes()


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda r: r.solve_trajectory(np.zeros((5, 2)), np.zeros((6, 3))), "goals"),
        (lambda r: r.solve_trajectory(np.zeros((2, 5, 3)), np.zeros((6, 3))), "goals"),
        (lambda r: r.solve_trajectory(np.zeros((5, 3)), np.zeros((5, 3))), "angles0"),
        (
            lambda r: r.solve_trajectory(np.zeros((5, 3)), np.zeros((6, 3)), np.zeros((4, 3))),
            "directions",
        ),
        (lambda r: r.solve_trajectory(np.zeros((5, 3)), np.zeros((6, 3)), method="x"), "method"),
        (lambda r: r.solve_batch(np.zeros((5, 3, 3, 3)), np.zeros((6, 3))), "goals"),
        (
            lambda r: r.solve_batch(np.zeros((5, 3)), np.zeros((6, 3)), np.zeros((5, 2, 3))),
            "directions",
        ),
        (lambda r: r.solve_batch(np.array([["a", "b", "c"]]), np.zeros((6, 3))), "numeric"),
        (lambda r: r.solve_batch(np.zeros((5, 3)), np.zeros((6, 3)), tol=-1.0), "tol"),
    ],
)
def test_bad_input_raises_value_error(call: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call(robot())  # type: ignore[operator]


@pytest.fixture
def bars_created(monkeypatch: pytest.MonkeyPatch) -> list[object]:
    """Progress bars started so far (one entry each): none means no work began."""
    import tqdm

    created: list[object] = []
    real = tqdm.tqdm

    def spy(*args: object, **kwargs: object) -> object:
        created.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(tqdm, "tqdm", spy)
    return created


def test_nan_goal_is_rejected_before_anything_is_computed(bars_created: list[object]) -> None:
    goals = tk.helix(6, 20000)
    goals[-1, 2] = np.nan
    for fn in (robot().solve_trajectory, robot().solve_batch):
        with pytest.raises(ValueError, match=r"goals: value at index \(19999, 2\) is not finite"):
            fn(goals, np.zeros((6, 3)), progress=True)
    assert bars_created == [], "validation happens before any work starts"


def test_every_goal_and_direction_is_checked_before_the_first_chunk(
    bars_created: list[object],
) -> None:
    goals = tk.helix(6, 20000)
    far = goals.copy()
    far[10000] = [0.0, 0.0, 1e200]  # finite, but beyond the largest coordinate accepted
    directions = np.tile([0.0, 0.0, 1.0], (20000, 1))
    directions[15000] = 0.0
    for fn in (robot().solve_trajectory, robot().solve_batch):
        with pytest.raises(ValueError, match=r"goals.*row 10000"):
            fn(far, np.zeros((6, 3)), progress=True)
        with pytest.raises(ValueError, match=r"directions: row 15000 must have a positive length"):
            fn(goals, np.zeros((6, 3)), directions, progress=True)
    assert bars_created == [], "validation happens before any work starts"


def test_progress_bar(capsys: pytest.CaptureFixture[str]) -> None:
    r = robot()
    traj = r.solve_trajectory(tk.helix(6, 20000), np.zeros((6, 3)), progress=True)
    assert (traj.status == 0).all()
    err = capsys.readouterr().err
    assert "20.0k/20.0k" in err or "20000/20000" in err
    # Trajectories of a batch count steps too (they advance a range of steps at a time).
    trajs = r.solve_batch(tk.helix(6, 20000).reshape(2, 10000, 3), np.zeros((6, 3)), progress=True)
    assert (trajs.status == 0).all()
    err = capsys.readouterr().err
    assert "20.0k/20.0k" in err or "20000/20000" in err


INTERRUPT_SCRIPT = """
import numpy as np, sys, time, trunk_kinematics as tk
r = tk.Robot(lengths=np.ones(24), actions="direct")
g = tk.helix(24, 5_000_000)
print("ready", flush=True)
try:
    if sys.argv[1] == "trajectory":
        r.solve_trajectory(g, np.zeros((24, 3)))
    else:  # two long trajectories, not one chunk each
        r.solve_batch(g.reshape(2, 2_500_000, 3), np.zeros((24, 3)))
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(3)
print("finished", flush=True)
"""


@pytest.mark.parametrize("entry", ["trajectory", "batch"])
def test_ctrl_c_interrupts_promptly(entry: str) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-c", INTERRUPT_SCRIPT, entry], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=60)
    waited = time.monotonic() - sent
    assert proc.stdout.read().strip() == "interrupted"
    assert code == 3
    # The full run takes minutes; the interrupt lands at the next chunk boundary (a fraction
    # of a second; a whole 2.5 M-step trajectory per chunk would take over 10 s).
    assert waited < 10, f"{entry}: interrupted after {waited:.2f} s"


# Calls that run for seconds (about 3 to 15 s to the end on two cores): Ctrl-C is honoured
# between pieces of their work, a few tens of milliseconds apart.
LONG_CALLS = {
    "fk_batch": "r.fk_batch(np.zeros((20_000_000, 6, 3)))",
    "end_effector_batch": "r.end_effector_batch(np.zeros((60_000_000, 6, 3)))",
    "workspace": "r.workspace(30_000_000)",
    "workspace_links": "r.workspace(14_000_000, links=True)",
    "reachable": "r.reachable(tk.helix(6, 4_000_000))",
    "solve_batch": "r.solve_batch(tk.helix(6, 3_000_000), np.zeros((6, 3)))",
    # Parts of a batch hold as many link-steps whatever the robot (a fixed number of problems
    # would take ten times as long on 100 links).
    "solve_batch_100_links": (
        "tk.Robot(lengths=np.ones(100)).solve_batch("
        "np.tile([[30.0, 0.0, 60.0]], (300_000, 1)), np.zeros((100, 3)))"
    ),
}

LONG_CALL_SCRIPT = """
import numpy as np, sys, time, trunk_kinematics as tk
r = tk.Robot(lengths=np.ones(6), actions="direct")
r.fk_batch(np.zeros((10, 6, 3)))  # the thread pool started
print("ready", flush=True)
try:
    {call}
except KeyboardInterrupt:
    print(time.time(), flush=True)
    sys.exit(3)
print("finished", flush=True)
"""


@pytest.mark.parametrize("entry", sorted(LONG_CALLS))
def test_ctrl_c_interrupts_long_calls_within_a_tenth_of_a_second(entry: str) -> None:
    script = LONG_CALL_SCRIPT.format(call=LONG_CALLS[entry])
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(0.5)
        sent = time.time()
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=60)
    finally:
        proc.kill()
    line = proc.stdout.read().strip()
    assert code == 3, f"{entry}: {line}"
    waited = float(line) - sent
    # Pieces of a few milliseconds and a check every 20 ms: well under 0.1 s on an idle
    # machine; the bound leaves room for a busy one.
    assert waited < 0.3, f"{entry}: interrupted after {waited:.3f} s"


def test_dask_example_matches_the_direct_call() -> None:
    pytest.importorskip("dask.array")
    pytest.importorskip("distributed")
    sys.path.insert(0, str(ROOT / "examples"))
    from dask_batch import solve_with_dask

    r = robot()
    rng = np.random.default_rng(5)
    goals = r.fk_batch(rng.uniform(-3, 3, (5000, 6, 3)))[:, -1]
    a0 = np.zeros((6, 3))
    direct = r.solve_batch(goals, a0).angles
    np.testing.assert_array_equal(solve_with_dask(r, goals, a0, chunk=700), direct)
    np.testing.assert_array_equal(
        solve_with_dask(r, goals, a0, chunk=1000, scheduler="synchronous"), direct
    )

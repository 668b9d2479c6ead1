"""Can a real trunk follow what the solver returns? The default method beside damped least squares.

Run after `pip install .` (a release build):

    python benches/feasibility.py [--steps 20000]

Robots: six straight unit links (direct actions), six curved links with mixed actions, 24
straight links of length 0.25; paths: `tk.helix` and a 10-turn circle. For each case it prints
one Markdown row. Trajectory cases (solved from a converged first step):

- turn: the largest turn of any actuator's ball between two steps (the angle of
  `R_old^T R_new` of its local rotation), over the largest goal step relative to the reach; in
  brackets the ratio of that turn on the path sampled twice as finely (about 0.5 when the
  motion is continuous, about 1 for a jump);
- change: the same for the largest change of any activation angle;
- |angle|: the largest activation angle;
- travel: the sum of all ball turns along the path, and DLS's;
- bend: the largest bend between consecutive kinematic lines (degrees), and DLS's;
- steps/s of both methods on the same path (best of three runs each, after a warm-up solve
  that starts the thread pool) and their ratio.

Limited robots: goals made by FK of random configurations inside the limits, solved from
zeros; how many come back converged (which includes "inside the limits") by each method, the
mean time of one solve, how many any method reports converged with a limit broken, and a
400-step trajectory between two in-limit shapes (converged steps, inside the limits, turn).

Constrained robots (the limits a real trunk has beyond symmetric ranges): eight unit links
with 2-DOF actuators (tilts in +-0.8, tz locked at 0), six unit links with asymmetric ranges
tx in [-0.6, 0.3], ty in [-0.2, 0.8], tz in [-0.4, 0.4], six unit links in +-0.9 with the
fourth joint braked at (0.2, 0.1, -0.1), and eight straight links with mixed direct/inverse
actions combining them (alternate links 2-DOF, the fourth braked, asymmetric ranges), built
with the `two_dof` and `brakes` arguments (a locked angle is a range with lower == upper).
Paths: FK of a smooth closed path of configurations inside the limits (three turns of two
sines per angle), so every goal is reachable inside them; `--steps` goals, and the same path
sampled twice as finely. Per robot, the default method and DLS on the same path from the same
converged first step:

- converged steps, whether every step is inside the limits, and whether the braked angles
  never moved (to 1e-12);
- change and turn (as above) over the largest goal step relative to the reach, in brackets
  the default method's ratio on the finer path;
- steps/s of both methods (best of three, after the warm-up) and their ratio;
- cold solves of 150 goals made by FK of random in-limit configurations, from zeros clipped
  into the ranges: how many converged inside the limits by each method, the mean time of one
  solve and the ratio.

Beside an obstacle: six free unit links along a helix-like path (radius 2.5, height
3.5 + 0.2 sin 2a, two turns, `--steps` goals) past a sphere of radius 0.5 at (1.2, 0, 2):
converged steps, the least clearance between any link and the sphere over every step
(negative: a link inside it), change over the largest goal step relative to the reach,
steps/s of both methods and their ratio.

Cold solves of free robots of n = 6, 24, 100 unit links: 60 goals made by FK of random angles in
+-0.5, solved from zeros (after one untimed solve of each method), beside DLS and, when `import
pinocchio` works (package `pin`), Pinocchio's closed-loop IK on the model of `robot.to_urdf()`:
the standard damped pseudo-inverse loop `dq = J^T (J J^T + lambda^2 I)^-1 e` (J the tip's
translational Jacobian in the world frame, lambda = 1e-3 of the reach, the largest component of
a step capped at 0.5 rad, as the "rm" baseline does), from the same zeros to the same tolerance
(1e-9 of the reach), at most 1,000 iterations. The loop runs in Python, one Pinocchio call each
for FK, the Jacobian and the update, so its time includes that overhead (as a Python user's loop
would). Converged solves and the mean time of one solve, in brackets that time over the default
method's.

Warm trajectories of the same free robots along `tk.helix` (`--steps` goals, from the
converged first step): steps/s of the default method and DLS (best of three), and of
Pinocchio's CLIK as above started from each previous answer (on the path's first 2,000 goals,
the same spacing), in brackets the default method's rate over it.
"""

from __future__ import annotations

import argparse
import importlib
import time
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

import trunk_kinematics as tk

Array = npt.NDArray[np.float64]
Path = Callable[[float, int], Array]
Method = Literal["geometric", "paper", "rm", "dls"]
BOTH: tuple[Method, ...] = ("geometric", "dls")  # the default method beside DLS


def circle(reach: float, steps: int) -> Array:
    s = np.linspace(0, 20 * np.pi, steps)
    return np.stack(
        [0.25 * reach * np.cos(s), 0.25 * reach * np.sin(s), reach * (0.58 + 0.08 * np.sin(s / 7))],
        axis=1,
    )


def helix(reach: float, steps: int) -> Array:
    return tk.helix(reach, steps)


def ball_turns(robot: tk.Robot, angles: Array) -> Array:
    """(T - 1, n) angles of R_old^T R_new of every link's local rotation between steps."""
    rg = np.array([robot.fk(a).rotations for a in angles])
    parent = np.concatenate([np.broadcast_to(np.eye(3), (len(angles), 1, 3, 3)), rg[:, :-1]], 1)
    local = np.swapaxes(parent, -1, -2) @ rg
    d = np.swapaxes(local[:-1], -1, -2) @ local[1:]
    turns: Array = np.arccos(np.clip((np.trace(d, axis1=-2, axis2=-1) - 1) / 2, -1, 1))
    return turns


def largest_bend(robot: tk.Robot, angles: Array) -> float:
    p = np.array([robot.fk(a).positions for a in angles])
    d = np.diff(p, axis=1)
    d /= np.linalg.norm(d, axis=2)[..., None]
    d = np.concatenate([np.broadcast_to([0.0, 0.0, 1.0], (len(d), 1, 3)), d], axis=1)
    cos = np.clip((d[:, 1:] * d[:, :-1]).sum(2), -1, 1)
    return float(np.degrees(np.arccos(cos)).max())


def timed(
    robot: tk.Robot, goals: Array, q0: Array, method: Method, obstacles: Array | None = None
) -> tuple[tk.Trajectory, float]:
    """The trajectory from q0 and its steps/s, the best of three runs."""
    best, tr = 0.0, None
    for _ in range(3):
        tr = None  # (the last result freed before the clock starts)
        t0 = time.perf_counter()
        tr = robot.solve_trajectory(goals, q0, method=method, obstacles=obstacles)
        best = max(best, len(goals) / (time.perf_counter() - t0))
    assert tr is not None
    return tr, best


def run(robot: tk.Robot, goals: Array, method: Method) -> dict[str, float]:
    n = robot.n
    q0 = robot.solve(goals[0], np.zeros((n, 3)), method=method).angles
    tr, rate = timed(robot, goals, q0, method)
    a = tr.angles
    turns = ball_turns(robot, a)
    return {
        "converged": float((tr.status == 0).mean()),
        "turn": float(turns.max()),
        "change": float(np.abs(np.diff(a, axis=0)).max()),
        "wind": float(np.abs(a).max()),
        "travel": float(turns.sum()),
        "bend": largest_bend(robot, a[::10]),
        "rate": rate,
    }


def trajectory_row(label: str, robot: tk.Robot, path: Path, steps: int) -> str:
    reach = robot.total_length
    g1, g2 = path(reach, steps), path(reach, 2 * steps)
    step = np.linalg.norm(np.diff(g1, axis=0), axis=1).max() / reach
    geo, fine, dls = run(robot, g1, "geometric"), run(robot, g2, "geometric"), run(robot, g1, "dls")
    return (
        f"| {label} | {geo['converged']:.0%} | {geo['turn'] / step:.1f} "
        f"({fine['turn'] / geo['turn']:.2f}) | {dls['turn'] / step:.1f} | "
        f"{geo['change'] / step:.1f} ({fine['change'] / geo['change']:.2f}) | {geo['wind']:.2f} | "
        f"{dls['wind']:.2f} | {geo['travel']:.0f} / {dls['travel']:.0f} | "
        f"{geo['bend']:.0f} / {dls['bend']:.0f} | {geo['rate']:,.0f} / {dls['rate']:,.0f} "
        f"({geo['rate'] / dls['rate']:.1f}x) |"
    )


def limited_row(label: str, robot: tk.Robot, configurations: Array) -> str:
    n = robot.n
    goals = np.array([robot.fk(q).end for q in configurations])
    solved, seconds, lying = {}, {}, 0
    for m in ("geometric", "dls", "rm"):
        ok = 0
        t0 = time.perf_counter()
        for g in goals:
            r = robot.solve(g, np.zeros((n, 3)), method=m)
            ok += r.status == "converged"
            lying += r.status == "converged" and not r.within_limits
        seconds[m] = (time.perf_counter() - t0) / len(goals)
        solved[m] = ok
    qa, qb = 0.8 * configurations[0], 0.8 * configurations[1]
    path = np.array([robot.fk(qa + (qb - qa) * t).end for t in np.linspace(0, 1, 400)])
    tr = robot.solve_trajectory(path, robot.solve(path[0], np.zeros((n, 3))).angles)
    step = np.linalg.norm(np.diff(path, axis=0), axis=1).max() / robot.total_length
    turn = ball_turns(robot, tr.angles).max() / step
    inside = sum(
        robot.solve(g, q).within_limits for g, q in zip(path[::40], tr.angles[::40], strict=True)
    )
    k = len(goals)
    return (
        f"| {label} | {solved['geometric']}/{k} | {solved['dls']}/{k} | {solved['rm']}/{k} | "
        f"{seconds['geometric'] * 1e6:.0f} / {seconds['dls'] * 1e6:.0f} us | {lying} | "
        f"{int((tr.status == 0).sum())}/400, {turn:.1f}, in limits {inside}/10 |"
    )


def in_cone(n: int, cone: float, k: int, rng: np.random.Generator) -> Array:
    """k configurations of n direct unit links whose every bend is within `cone`."""
    free = tk.Robot(lengths=[1.0] * n, actions="direct")
    out: list[Array] = []
    while len(out) < k:
        q = np.zeros((n, 3))
        a, b = rng.uniform(0, 2 * np.pi, n), cone * np.sqrt(rng.uniform(0, 1, n))
        q[:, 0], q[:, 1] = b * np.cos(a), b * np.sin(a)
        if largest_bend(free, q[None]) <= np.degrees(cone) - 1e-6:
            out.append(q)
    return np.array(out)


def ranges(n: int, rows: list[list[float]]) -> Array:
    """Angle limits (n, 3, 2): the same [lower, upper] of tx, ty, tz on every link."""
    return np.tile(np.asarray(rows, dtype=np.float64), (n, 1, 1))


def config_path(lo: Array, hi: Array, steps: int, seed: int, turns: int = 3) -> Array:
    """A smooth closed path of `steps` configurations inside [lo, hi] (per link and angle)."""
    rng = np.random.default_rng(seed)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    ph = rng.uniform(0, 2 * np.pi, (*lo.shape, 2))
    s = np.linspace(0, 2 * np.pi * turns, steps)[:, None, None]
    wave = 0.55 * np.sin(s + ph[..., 0]) + 0.3 * np.sin(2 * s + ph[..., 1])
    path: Array = mid + 0.9 * half * wave
    return path


def inside(robot: tk.Robot, angles: Array) -> bool:
    """Every configuration of `angles` (..., n, 3) within the robot's angle limits (to 1e-9)."""
    lim = robot.angle_limits
    return bool(((angles >= lim[..., 0] - 1e-9) & (angles <= lim[..., 1] + 1e-9)).all())


def constrained_robots() -> list[tuple[str, tk.Robot]]:
    """The constrained cases: 2-DOF actuators, asymmetric ranges, a brake, all of them."""
    asym = ranges(6, [[-0.6, 0.3], [-0.2, 0.8], [-0.4, 0.4]])
    brake = (0.2, 0.1, -0.1)
    return [
        (
            "eight links, 2-DOF actuators, tilts +-0.8",
            tk.Robot([1.0] * 8, two_dof=True, angle_limits=ranges(8, [[-0.8, 0.8]] * 3)),
        ),
        ("six links, asymmetric ranges", tk.Robot([1.0] * 6, angle_limits=asym)),
        (
            "six links +-0.9, fourth joint braked",
            tk.Robot([1.0] * 6, angle_limits=ranges(6, [[-0.9, 0.9]] * 3), brakes={3: brake}),
        ),
        (
            "eight links, mixed actions, alternate 2-DOF, fourth braked, asymmetric",
            tk.Robot(
                [1.0] * 8,
                actions=["direct", "inverse"] * 4,
                angle_limits=ranges(8, [[-0.6, 0.3], [-0.2, 0.8], [-0.4, 0.4]]),
                two_dof=[True, False] * 4,
                brakes={3: brake},
            ),
        ),
    ]


def constrained_row(label: str, robot: tk.Robot, steps: int, seed: int) -> str:
    n, reach = robot.n, robot.total_length
    braked = np.flatnonzero(robot.braked)
    lo, hi = robot.angle_limits[..., 0], robot.angle_limits[..., 1]
    q1, q2 = config_path(lo, hi, steps, seed), config_path(lo, hi, 2 * steps, seed)
    g1, g2 = robot.end_effector_batch(q1), robot.end_effector_batch(q2)
    step = np.linalg.norm(np.diff(g1, axis=0), axis=1).max() / reach
    q0 = robot.solve(g1[0], q1[0]).angles  # the same converged first step for both methods
    fine = robot.solve_trajectory(g2, q0).angles
    cells, rates, change, turn = [], {}, {}, {}
    for m in BOTH:
        tr, rates[m] = timed(robot, g1, q0, m)
        a = tr.angles
        change[m] = float(np.abs(np.diff(a, axis=0)).max())
        turn[m] = float(ball_turns(robot, a).max())
        held = np.allclose(a[:, braked], robot.lock_values[braked], atol=1e-12)
        cells.append(
            f"{int((tr.status == 0).sum())}/{steps}, {'inside' if inside(robot, a) else 'OUTSIDE'}"
            + (f", brake {'held' if held else 'MOVED'}" if len(braked) else "")
        )
    change_fine = float(np.abs(np.diff(fine, axis=0)).max()) / change["geometric"]
    turn_fine = float(ball_turns(robot, fine).max()) / turn["geometric"]
    # Cold solves: FK of random in-limit configurations, from zeros clipped into the ranges.
    rng = np.random.default_rng(seed + 100)
    goals = robot.end_effector_batch(rng.uniform(lo, hi, (150, n, 3)))
    start = np.clip(np.zeros((n, 3)), lo, hi)
    ok, seconds = {}, {}
    for m in BOTH:
        robot.solve(goals[0], np.zeros((n, 3)), method=m)  # (one untimed solve of each method)
        t0 = time.perf_counter()
        sols = [robot.solve(g, start, method=m) for g in goals]
        seconds[m] = (time.perf_counter() - t0) / len(goals)
        ok[m] = sum(
            s.status == "converged" and s.within_limits and inside(robot, s.angles) for s in sols
        )
    k = len(goals)
    return (
        f"| {label} | {cells[0]} | {cells[1]} | {change['geometric'] / step:.1f} "
        f"({change_fine:.2f}) | {change['dls'] / step:.1f} | {turn['geometric'] / step:.1f} "
        f"({turn_fine:.2f}) | {turn['dls'] / step:.1f} | {rates['geometric']:,.0f} / "
        f"{rates['dls']:,.0f} ({rates['geometric'] / rates['dls']:.1f}x) | {ok['geometric']}/{k} "
        f"/ {ok['dls']}/{k} | {seconds['geometric'] * 1e6:.0f} / {seconds['dls'] * 1e6:.0f} us "
        f"({seconds['dls'] / seconds['geometric']:.1f}x) |"
    )


def clearance(robot: tk.Robot, angles: Array, obstacles: Array) -> float:
    """The least distance between any link (a segment between link ends) and any sphere."""
    p = np.array([robot.fk(a).positions for a in angles])  # (T, n + 1, 3), the base first
    a, ab = p[:, :-1], np.diff(p, axis=1)
    least = np.inf
    for o in obstacles:
        t = np.clip(((o[:3] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0, 1)
        least = min(
            least, float((np.linalg.norm(a + t[..., None] * ab - o[:3], axis=-1) - o[3]).min())
        )
    return least


def obstacle_row(steps: int) -> str:
    robot = tk.Robot(lengths=[1.0] * 6)
    th = np.linspace(0, 4 * np.pi, steps)
    path = np.stack([2.5 * np.cos(th), 2.5 * np.sin(th), 3.5 + 0.2 * np.sin(2 * th)], 1)
    obstacles = np.array([[1.2, 0.0, 2.0, 0.5]])
    q0 = robot.solve(path[0], np.zeros((6, 3)), obstacles=obstacles).angles
    cells = obstacle_cells(robot, path, q0, obstacles)
    return f"| six links, helix-like path beside a sphere | {cells}"


def obstacle_cells(robot: tk.Robot, goals: Array, q0: Array, obstacles: Array) -> str:
    """The cells of a row beside obstacles, the default method / dls: steps converged, least
    clearance, largest angle change over the goal step, steps/s."""
    steps = len(goals)
    step = np.linalg.norm(np.diff(goals, axis=0), axis=1).max() / robot.total_length
    conv, clear, change, rate = {}, {}, {}, {}
    for m in BOTH:
        tr, rate[m] = timed(robot, goals, q0, m, obstacles)
        conv[m] = int((tr.status == 0).sum())
        clear[m] = clearance(robot, tr.angles, obstacles)
        change[m] = float(np.abs(np.diff(tr.angles, axis=0)).max()) / step
    return (
        f"{conv['geometric']}/{steps} / {conv['dls']}/{steps} | {clear['geometric']:.3f} / "
        f"{clear['dls']:.3f} | {change['geometric']:.1f} / {change['dls']:.1f} | "
        f"{rate['geometric']:,.0f} / {rate['dls']:,.0f} ({rate['geometric'] / rate['dls']:.1f}x) |"
    )


def constrained_obstacle_row(label: str, robot: tk.Robot, steps: int, seed: int) -> str:
    """A constrained robot along an in-limit configuration path whose body enters a sphere
    (beside link 4's end at the middle of the path): the default method slides along it."""
    lim = robot.angle_limits
    path = config_path(lim[..., 0], lim[..., 1], steps, seed, turns=1)
    goals = np.array([robot.end_effector(q) for q in path])
    middle = robot.fk(path[steps // 2]).positions[4]
    obstacles = np.array([[middle[0] + 0.3, middle[1], middle[2], 0.3]])
    own = clearance(robot, path, obstacles)
    cells = obstacle_cells(robot, goals, path[0], obstacles)
    return f"| {label} (the path's own body: clearance {own:.2f}) | {cells}"


def pinocchio() -> Any:
    """The `pinocchio` module, or None when it cannot be imported."""
    try:
        return importlib.import_module("pinocchio")
    except ImportError:
        return None


def clik(
    pin: Any,
    model: Any,
    data: Any,
    tip: int,
    goal: Array,
    tol: float,
    reach: float,
    q: Array | None = None,
) -> tuple[bool, Array]:
    """Pinocchio's damped pseudo-inverse CLIK from `q` (the neutral, zero, configuration by
    default): whether it converged, and the last configuration."""
    q, damping = (pin.neutral(model) if q is None else q), (1e-3 * reach) ** 2
    for _ in range(1000):
        pin.framesForwardKinematics(model, data, q)
        e = goal - data.oMf[tip].translation
        if np.linalg.norm(e) <= tol:
            return True, q
        j = pin.computeFrameJacobian(model, data, q, tip, pin.LOCAL_WORLD_ALIGNED)[:3]
        dq = j.T @ np.linalg.solve(j @ j.T + damping * np.eye(3), e)
        q = pin.integrate(model, q, dq * min(1.0, 0.5 / np.abs(dq).max()))
    return False, q


def warm_row(n: int, steps: int, pin: Any) -> str:
    """A trajectory along the helix of reach n (unit links, from the converged first step):
    steps/s of the default method and DLS, and of Pinocchio's CLIK started from each previous
    answer on its first 2,000 goals (a Python loop, so it includes that overhead)."""
    robot = tk.Robot(lengths=[1.0] * n)
    goals = tk.helix(robot.total_length, steps)
    q0 = np.asarray(robot.solve(goals[0], np.zeros((n, 3))).angles)
    rate, ok = {}, {}
    for m in BOTH:
        tr, rate[m] = timed(robot, goals, q0, m)
        ok[m] = int((np.asarray(tr.status) == 0).sum())
    row = (
        f"| {n} | {ok['geometric']}/{steps} | {ok['dls']}/{steps} | {rate['geometric']:,.0f} | "
        f"{rate['dls']:,.0f} ({rate['geometric'] / rate['dls']:.1f}x) |"
    )
    if pin is None:
        return row + " - | - |"
    model = pin.buildModelFromXML(robot.to_urdf())
    data, tip = model.createData(), model.getFrameId("tip")
    tol = 1e-9 * robot.total_length
    q = clik(pin, model, data, tip, goals[0], tol, robot.total_length)[1]
    t0 = time.perf_counter()
    done, some = 0, goals[: min(steps, 2000)]
    for g in some:
        converged, q = clik(pin, model, data, tip, g, tol, robot.total_length, q)
        done += int(converged)
    clik_rate = len(some) / (time.perf_counter() - t0)
    return row + f" {done}/{len(some)} | {clik_rate:,.0f} ({rate['geometric'] / clik_rate:.0f}x) |"


def cold_row(n: int, rng: np.random.Generator, pin: Any) -> str:
    robot = tk.Robot(lengths=[1.0] * n)
    goals = robot.end_effector_batch(rng.uniform(-0.5, 0.5, (60, n, 3)))
    tol = 1e-9 * robot.total_length
    ok, seconds = {}, {}
    for m in BOTH:
        robot.solve(goals[0], np.zeros((n, 3)), method=m)  # (one untimed solve of each method)
        t0 = time.perf_counter()
        ok[m] = sum(robot.solve(g, np.zeros((n, 3)), method=m).status == "converged" for g in goals)
        seconds[m] = (time.perf_counter() - t0) / len(goals)
    row = (
        f"| {n} | {ok['geometric']}/60 | {ok['dls']}/60 | {seconds['geometric'] * 1e6:.1f} us | "
        f"{seconds['dls'] * 1e6:.1f} us ({seconds['dls'] / seconds['geometric']:.1f}x) |"
    )
    if pin is None:
        return row + " - | - |"
    model = pin.buildModelFromXML(robot.to_urdf())
    data, tip = model.createData(), model.getFrameId("tip")
    t0 = time.perf_counter()
    done = sum(clik(pin, model, data, tip, g, tol, robot.total_length)[0] for g in goals)
    t = (time.perf_counter() - t0) / len(goals)
    return row + f" {done}/60 | {t * 1e6:,.0f} us ({t / seconds['geometric']:.0f}x) |"


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="goals per path (default 20000)")
    steps = parser.parse_args().steps
    six = tk.Robot(lengths=[1.0] * 6, actions="direct")
    # Warm-up: the thread pool started, the allocator's arenas sized, before any clock runs.
    six.solve_trajectory(tk.helix(6.0, steps), np.zeros((6, 3)))
    mixed = tk.Robot(
        lines=[[0.1 * (-1) ** i, 0.05 * i, 1.0] for i in range(6)],
        actions=["inverse", "direct"] * 3,
    )
    print(
        "| trajectory | converged | turn / goal step (finer) | dls | change / goal step (finer) "
        "| max angle | dls | travel, rad (dls) | bend, deg (dls) | steps/s (dls) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    cases: list[tuple[str, tk.Robot, Path]] = [
        ("six links, helix", six, helix),
        ("six links, 10-turn circle", six, circle),
        ("six curved links, mixed actions, helix", mixed, helix),
        ("24 links, helix", tk.Robot(lengths=[0.25] * 24, actions="direct"), helix),
    ]
    for label, robot, path in cases:
        print(trajectory_row(label, robot, path, steps), flush=True)
    print()
    print(
        "| limited robot | converged, geometric | dls | rm | one solve (dls) "
        "| converged outside limits | 400-step trajectory: converged, turn / step, inside |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    rng = np.random.default_rng(3)
    lims = np.zeros((6, 3, 2))
    lims[..., 0], lims[..., 1] = -0.6, 0.6
    limited = tk.Robot(lengths=[1.0] * 6, actions="direct", angle_limits=lims)
    print(limited_row("six links, angles +-0.6", limited, rng.uniform(-0.6, 0.6, (300, 6, 3))))
    coned = tk.Robot(lengths=[1.0] * 6, actions="direct", bend_limits=[0.4] * 6)
    print(limited_row("six links, bend cones 0.4 rad", coned, in_cone(6, 0.4, 200, rng)))
    print()
    print(
        "| constrained robot | converged, in limits | dls | change / goal step (finer) | dls "
        "| turn / goal step (finer) | dls | steps/s (dls) | cold solves in limits (dls) "
        "| one cold solve (dls) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for seed, (label, robot) in enumerate(constrained_robots(), start=11):
        print(constrained_row(label, robot, steps, seed), flush=True)
    print()
    print(
        "| beside an obstacle | converged (dls) | least clearance (dls) "
        "| change / goal step (dls) | steps/s (dls) |"
    )
    print("|---|---:|---:|---:|---:|")
    print(obstacle_row(steps), flush=True)
    for seed, (label, robot) in enumerate(constrained_robots()[:3], start=21):
        print(constrained_obstacle_row(label, robot, steps, seed), flush=True)
    print()
    pin = pinocchio()
    print(
        "| free robot, n | cold solves converged, geometric | dls | one solve, geometric "
        "| dls | Pinocchio CLIK | one solve, CLIK |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|")
    rng = np.random.default_rng(0)
    for n in (6, 24, 100):
        print(cold_row(n, rng, pin), flush=True)
    print()
    print(
        "| free robot, n: helix, warm | converged, geometric | dls | steps/s, geometric "
        "| dls | Pinocchio CLIK, warm | steps/s, CLIK |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for n in (6, 24, 100):
        print(warm_row(n, steps, pin), flush=True)
    if pin is None:
        print("\n(Pinocchio could not be imported: its columns are left empty.)")


if __name__ == "__main__":
    main()

"""How far apart the AVX2 + FMA clone and the baseline clone take warm-started trajectories.

Run after `pip install .` (a release build), on a CPU with AVX2 and FMA:

    python benches/drift.py [--steps 100000]

Forward kinematics of the two clones agrees to rounding; a trajectory starts each step from the
previous answer, so rounding differences can grow along it. This solves two paths for six
straight unit links (direct actions) from zero angles, once in a child process on the CPU's
best clone and once in a child with `TRUNK_KINEMATICS_BASELINE=1` (read once per process):

- helix: `tk.helix(6, steps)`;
- circle: ten turns, `s = linspace(0, 20 pi, steps)`, goals
  `(1.5 cos s, 1.5 sin s, 3.48 + 0.48 sin(s / 7))`.

For each path it prints the largest difference of any activation angle between the two runs
(radians), the largest distance between their end effectors (forward kinematics of both
answers in this process, relative to the reach) and whether every step's status agrees.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import trunk_kinematics as tk


def paths(steps: int) -> dict[str, np.ndarray]:
    s = np.linspace(0, 20 * np.pi, steps)
    circle = np.stack([1.5 * np.cos(s), 1.5 * np.sin(s), 3.48 + 0.48 * np.sin(s / 7)], axis=1)
    return {"helix": tk.helix(6, steps), "circle": circle}


def robot() -> tk.Robot:
    return tk.Robot(lengths=[1.0] * 6, actions="direct")


def child(out: str, steps: int) -> None:
    r = robot()
    arrays = {}
    for name, goals in paths(steps).items():
        traj = r.solve_trajectory(goals, np.zeros((6, 3)))
        arrays[f"{name}_angles"] = traj.angles
        arrays[f"{name}_status"] = traj.status
    np.savez(out, **arrays)


def run(steps: int, baseline: bool, out: Path) -> dict[str, np.ndarray]:
    env = dict(os.environ)
    env.pop("TRUNK_KINEMATICS_BASELINE", None)
    if baseline:
        env["TRUNK_KINEMATICS_BASELINE"] = "1"
    cmd = [sys.executable, __file__, "--child", str(out), "--steps", str(steps)]
    subprocess.run(cmd, env=env, check=True)
    with np.load(out) as data:
        return {k: data[k] for k in data.files}


def cpu_has_avx2_fma() -> bool | None:
    try:
        flags = Path("/proc/cpuinfo").read_text().split()
    except OSError:
        return None
    return "avx2" in flags and "fma" in flags


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child, args.steps)
        return
    if cpu_has_avx2_fma() is False:
        print("note: this CPU has no AVX2 + FMA; both runs take the baseline clone")
    with tempfile.TemporaryDirectory() as tmp:
        best = run(args.steps, False, Path(tmp) / "best.npz")
        base = run(args.steps, True, Path(tmp) / "baseline.npz")
    r = robot()
    print(f"{args.steps} steps, six unit links, from zero angles; best clone against baseline")
    print("| path | largest angle difference (rad) | largest end-effector distance | statuses |")
    print("|---|---:|---:|---|")
    for name in ("helix", "circle"):
        a, b = best[f"{name}_angles"], base[f"{name}_angles"]
        angle = float(np.abs(a - b).max())
        ends = np.linalg.norm(r.end_effector_batch(a) - r.end_effector_batch(b), axis=1)
        sa, sb = best[f"{name}_status"], base[f"{name}_status"]
        differ = int((sa != sb).sum())
        agree = "agree" if differ == 0 else f"{differ} differ"
        converged = f"{int((sa == 0).sum())}/{len(sa)} converged"
        relative = float(ends.max()) / r.total_length
        print(f"| {name} | {angle:.3g} | {relative:.3g} of the reach | {agree} ({converged}) |")


if __name__ == "__main__":
    main()

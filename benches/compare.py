"""Criterion before/after: the bench binaries of two checkouts, run interleaved.

Build both first (``cargo bench -p trunk-kinematics-benches --no-run`` in each checkout), then:

    python benches/compare.py BEFORE_DIR AFTER_DIR [--rounds 2] [--benches fk,correct,...]

Each round runs every bench of both checkouts, in alternating order, with short measurement
times; the table gives the median per case and the ratio after/before. The machine's load
moves both sides alike, so the ratio is the figure to read.
"""

from __future__ import annotations

import argparse
import glob
import os
import re
import statistics
import subprocess

CASES = {
    "fk": r"fk/fk_into/(6|100)$",
    "correct": r"correct/(smallest_into|nearest)/(6|100)$",
    "solve": r"solve/geometric/(6|100)$",
    "trajectory": r"trajectory/(solve_trajectory|solve_batch)/(6|100)$",
}
UNIT = {"ps": 1e-12, "ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def executable(root: str, bench: str) -> str:
    found = [
        p
        for p in glob.glob(f"{root}/target/release/deps/{bench}-*")
        if os.access(p, os.X_OK) and not p.endswith(".d")
    ]
    if not found:
        raise SystemExit(f"{root}: no built bench {bench!r} (cargo bench --no-run there first)")
    return max(found, key=os.path.getmtime)


def run(path: str, pattern: str) -> dict[str, float]:
    args = [path, "--bench", pattern, "--measurement-time", "1", "--warm-up-time", "0.5"]
    out = subprocess.run(args + ["--noplot", "--discard-baseline"], capture_output=True, text=True)
    times: dict[str, float] = {}
    name = None
    for line in out.stdout.split("\n"):
        head = re.match(r"^(\S+/\S+/\d+)", line.strip())
        if head:
            name = head.group(1)
        t = re.search(r"time:\s+\[\S+ \S+ (\S+) (\S+) \S+ \S+\]", line)
        if t and name:
            times[name] = float(t.group(1)) * UNIT[t.group(2)]
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--benches", default=",".join(CASES))
    a = parser.parse_args()
    roots = {"before": a.before, "after": a.after}
    seen: dict[str, dict[str, list[float]]] = {}
    for r in range(a.rounds):
        for bench in a.benches.split(","):
            for side in ("before", "after") if r % 2 == 0 else ("after", "before"):
                for case, t in run(executable(roots[side], bench), CASES[bench]).items():
                    seen.setdefault(case, {}).setdefault(side, []).append(t)
    print(f"{'case':40s} {'before':>12s} {'after':>12s} {'after/before':>12s}")
    for case in sorted(seen):
        b = statistics.median(seen[case].get("before", [float("nan")]))
        t = statistics.median(seen[case].get("after", [float("nan")]))
        print(f"{case:40s} {b * 1e6:10.3f}us {t * 1e6:10.3f}us {t / b:12.3f}")


if __name__ == "__main__":
    main()

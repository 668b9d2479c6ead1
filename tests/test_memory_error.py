"""An input that describes more numbers than memory holds (a cheap view such as
``np.broadcast_to``) raises ``MemoryError`` naming the argument, never aborts the process. Each
call runs in a subprocess, so that an abort fails the test instead of ending the run."""

import subprocess
import sys

import pytest

CALLS = {
    "fk_batch": "r.fk_batch(np.broadcast_to(np.zeros(3), (10**9, 6, 3)))",
    "end_effector_batch": "r.end_effector_batch(np.broadcast_to(np.zeros(3), (10**9, 6, 3)))",
    "solve_batch": "r.solve_batch(np.broadcast_to(np.ones(3), (10**10, 3)), np.zeros((6, 3)))",
    "solve_trajectory": (
        "r.solve_trajectory(np.broadcast_to(np.ones(3), (10**10, 3)), np.zeros((6, 3)))"
    ),
    "reachable": "r.reachable(np.broadcast_to(np.ones(3), (10**10, 3)))",
    "Robot": "tk.Robot(lengths=np.broadcast_to(1.0, (10**10,)))",
}
ARGUMENT = {"fk_batch": "angles", "end_effector_batch": "angles", "Robot": "lengths"}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_a_view_larger_than_memory_is_a_memory_error(name: str) -> None:
    code = f"""
import numpy as np, trunk_kinematics as tk
r = tk.Robot(lengths=[1.0] * 6, actions="direct")
try:
    {CALLS[name]}
except MemoryError as e:
    print("MemoryError:", e)
"""
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith(f"MemoryError: {ARGUMENT.get(name, 'goals')}:"), run.stdout

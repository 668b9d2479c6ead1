"""Kinematics of trunk-like robots with spherical piezo actuators.

The classes come from the compiled core (``trunk_kinematics._core``); see ``Robot``.
``Status`` (an ``IntEnum``) is how a solve ended: ``Solution.status`` is one, and
``Trajectory.status`` holds their codes (``Status(code)``; ``STATUS_NAMES[code]`` is the name).
``helix`` is the smooth goal path of the trajectory tests and benchmarks.
``bends``, ``limit_margins``, ``clearances`` and ``nearest_clearances`` tell how far
configurations are from the robot's limits and from obstacles.
``plot``, ``animate`` and ``plot_workspace`` draw a robot or its workspace with matplotlib
(``pip install trunk-kinematics[plot]``); ``view`` shows it, and its motion, in an interactive
3-D viewer in the browser or Jupyter (``pip install trunk-kinematics[view]``).

>>> import numpy as np, trunk_kinematics as tk
>>> robot = tk.Robot(lengths=[10.0, 15.0], actions=["inverse", "direct"])
>>> robot.fk(np.zeros((2, 3))).end.tolist()
[0.0, 0.0, 25.0]
"""

from trunk_kinematics._core import (
    STATUS_NAMES,
    CurveFit,
    Pose,
    Robot,
    Solution,
    Step,
    Trajectory,
    TrunkKinematicsError,
    __version__,
    bends,
    clearances,
    helix,
    limit_margins,
    nearest_clearances,
)
from trunk_kinematics._status import Status
from trunk_kinematics.plot import animate, plot, plot_workspace
from trunk_kinematics.view import view

__all__ = [
    "STATUS_NAMES",
    "CurveFit",
    "Pose",
    "Robot",
    "Solution",
    "Status",
    "Step",
    "Trajectory",
    "TrunkKinematicsError",
    "__version__",
    "animate",
    "bends",
    "clearances",
    "helix",
    "limit_margins",
    "nearest_clearances",
    "plot",
    "plot_workspace",
    "view",
]

"""Draw the figure of the whole-body page: ``python docs/whole_body_figure.py`` writes
``docs/images/whole-body.png`` (needs ``pip install ".[plot]"``).

Every point drawn comes from the package: ``Robot.follow_the_leader`` along the path of the
page's example, and the link ends of five of its depths by forward kinematics at the depth
(``Robot.positions_at``). The path is drawn with the port (the origin) and the feed axis below
it.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import trunk_kinematics as tk  # noqa: E402

OUT = Path(__file__).with_name("images") / "whole-body.png"


def path() -> np.ndarray:
    """The example's path: out of the port along +z, then a bend and a climbing turn."""
    s = np.linspace(0.0, 3 * np.pi / 2, 1500)
    bend = np.stack([3 * (1 - np.cos(s)), 0.4 * s, 3 * np.sin(s)], axis=1)
    up = np.stack([np.zeros(50), np.zeros(50), np.linspace(0, 1, 50, endpoint=False)], axis=1)
    return np.concatenate([up, bend + [0, 0, 1]])


def main() -> None:
    robot = tk.Robot(lengths=[1.0] * 10)
    samples = path()
    depths = np.linspace(0.0, 10.0, 501)
    traj = robot.follow_the_leader(samples, depths)
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*samples.T, color="0.6", linewidth=6, alpha=0.35, label="path")
    ax.plot([0, 0], [0, 0], [-10, 0], color="0.6", linestyle=":", label="feed axis")
    ax.scatter([0], [0], [0], color="black", s=40, marker="s", label="port")
    colors = plt.get_cmap("viridis")(np.linspace(0, 1, 5))
    for color, k in zip(colors, np.linspace(0, len(depths) - 1, 5).astype(int), strict=True):
        ends = robot.positions_at(traj.angles[k], float(depths[k]))
        ax.plot(*ends.T, "-o", color=color, markersize=3, label=f"depth {depths[k]:.1f}")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.set_box_aspect((1, 1, 1.6))
    ax.view_init(elev=18, azim=-60)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("Follow the leader: ten links through a port at the origin")
    OUT.parent.mkdir(exist_ok=True)
    fig.savefig(OUT, dpi=110, bbox_inches="tight")
    print(f"written to {OUT}")


if __name__ == "__main__":
    main()

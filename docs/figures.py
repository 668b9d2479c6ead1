"""Draw the figure of the conventions page: ``python docs/figures.py`` writes
``docs/images/conventions.png`` (needs ``pip install ".[plot]"``).

Every point drawn comes from the package's own forward kinematics (``Robot.fk``), so the
picture shows what the code computes:

(a) the base frame 0, the link frames at the links' kinematic ends, each link's kinematic line
    ``T_i^pr`` (a straight link along its local z, a curved link's chord);
(b) the three activation angles of one actuator, applied about the parent frame's x, then y,
    then z axis (``A = Rz(tz) Ry(ty) Rx(tx)``, the default order ``xyz``), right-handed;
(c) direct against inverse action for the same angle ``tx``: ``R = A`` turns the link one way,
    ``R = A^T`` the other.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402

import trunk_kinematics as tk  # noqa: E402

OUT = Path(__file__).with_name("images") / "conventions.png"
AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")
LINK = "#2c3e50"
Array = npt.NDArray[np.float64]


def frame(ax: Any, origin: Array, rotation: Array, size: float, name: str) -> None:
    """Draw the frame ``rotation`` (columns x, y, z) at ``origin``, its axes labelled."""
    for k in range(3):
        tip = origin + size * rotation[:, k]
        ax.plot(*np.stack([origin, tip]).T, color=AXIS_COLORS[k], linewidth=2.0)
        ax.text(*(tip + 0.06 * size * rotation[:, k]), f"${'xyz'[k]}_{{{name}}}$", fontsize=10)


def arc(
    ax: Any, center: Array, axis: int, radius: float, label: str, color: str, turn: float = 0.9
) -> None:
    """A right-handed turn about ``axis`` at ``center``: an arc with an arrowhead, labelled
    outside the arc at the angle ``turn * pi`` of its plane."""
    u, v = [(1, 2), (2, 0), (0, 1)][axis]  # the plane of the turn, u then v (right-handed)
    angles = np.linspace(0.2, 1.6 * np.pi, 60)
    points = np.zeros((len(angles), 3)) + center
    points[:, u] += radius * np.cos(angles)
    points[:, v] += radius * np.sin(angles)
    ax.plot(*points.T, color=color, linewidth=1.6)
    end, a = points[-1], angles[-1]
    tangent = np.zeros(3)
    tangent[u], tangent[v] = -np.sin(a), np.cos(a)
    outward = np.zeros(3)
    outward[u], outward[v] = np.cos(a), np.sin(a)
    for side in (-1.0, 1.0):
        barb = end - 0.18 * radius * tangent + side * 0.1 * radius * outward
        ax.plot(*np.stack([end, barb]).T, color=color, linewidth=1.6)
    at = np.zeros(3) + center
    at[u] += 2.4 * radius * np.cos(turn * np.pi)
    at[v] += 2.4 * radius * np.sin(turn * np.pi)
    ax.text(*at, label, color=color, ha="center", va="center")


def equal(ax: Any, low: Array, high: Array, azim: float = -55.0) -> None:
    """Equal scales on a schematic 3-D view: no panes, ticks or grid (the frames are drawn)."""
    center, half = (low + high) / 2.0, float((high - low).max()) / 2.0
    for k, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        setter(center[k] - half, center[k] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0), zoom=1.3)
    ax.view_init(elev=18.0, azim=azim)
    ax.set_axis_off()


def frames_and_lines(ax: Any) -> None:
    """(a) Two links, one straight and one curved, with every frame and kinematic line."""
    robot = tk.Robot(lines=[[0.0, 0.0, 1.0], [0.0, 0.45, 0.8]])
    angles = np.array([[0.1, 0.6, 0.0], [0.9, -0.3, 0.0]])
    pose = robot.fk(angles)
    p = pose.positions
    frame(ax, p[0], np.eye(3), 0.4, "0")
    for i in (1, 2):
        frame(ax, p[i], pose.rotations[i - 1], 0.35, str(i))
    ax.plot(*p[:2].T, color=LINK, linewidth=3.0, label="straight link 1: $T_1^{pr} = (0, 0, r_1)$")
    # Link 2's body bends; its kinematic line is the chord from its start to its end.
    bulge = (p[1] + p[2]) / 2.0 + 0.18 * pose.rotations[1][:, 0]
    s = np.linspace(0.0, 1.0, 30)[:, None]
    body = (1 - s) ** 2 * p[1] + 2 * s * (1 - s) * bulge + s**2 * p[2]
    ax.plot(*body.T, color="tab:gray", linewidth=5.0, alpha=0.5, label="curved link 2 (its body)")
    ax.plot(
        *p[1:].T,
        color=LINK,
        linewidth=2.0,
        linestyle="--",
        label="its kinematic line $T_2^{pr}$ (the chord)",
    )
    ax.plot(*p.T, linestyle="", marker="o", color="black", markersize=5, label="link ends $p_i$")
    ax.set_title("(a) frames and kinematic lines")
    ax.legend(loc="upper left", fontsize="small")
    low, high = p.min(axis=0) - 0.3, p.max(axis=0) + 0.3
    equal(ax, low, high, azim=-60.0)


def activation_angles(ax: Any) -> None:
    """(b) One actuator's three angles about the parent frame's axes, x then y then z."""
    t = np.array([0.5, 0.5, 0.3])
    frame(ax, np.zeros(3), np.eye(3), 0.75, "i-1")
    arc(ax, np.array([0.62, 0.0, 0.0]), 0, 0.14, "$t_x$: 1st", "tab:red")
    arc(ax, np.array([0.0, 0.62, 0.0]), 1, 0.14, "$t_y$: 2nd", "tab:green")
    arc(ax, np.array([0.0, 0.0, 0.45]), 2, 0.22, "$t_z$: 3rd", "tab:blue", 0.5)
    one = tk.Robot(lengths=[1.0])
    start, end = one.fk(np.zeros((1, 3))).positions, one.fk(t[None]).positions
    ax.plot(*start.T, color=LINK, linewidth=1.5, linestyle=":", label="link i at zero angles")
    ax.plot(*end.T, color=LINK, linewidth=3.0, label="link i at $(t_x, t_y, t_z)$")
    frame(ax, end[1], one.fk(t[None]).rotations[0], 0.3, "i")
    ax.set_title("(b) activation angles: $A = R_z(t_z)\\,R_y(t_y)\\,R_x(t_x)$")
    ax.legend(loc="upper left", fontsize="small")
    equal(ax, np.array([-0.3, -0.3, -0.1]), np.array([0.9, 0.9, 1.1]), azim=-30.0)


def actions(ax: Any) -> None:
    """(c) The same angle tx turns a direct and an inverse actuator's link opposite ways."""
    tx = 0.6
    ax.plot([0.0, 0.0], [-0.8, 0.0], color="tab:gray", linewidth=6.0, alpha=0.5)
    ax.text(0.05, -0.45, "link i-1 (parent)", color="dimgray")
    ax.plot([0.0], [0.0], marker="o", color="black", markersize=7)
    ax.plot([0.0, 0.0], [0.0, 1.0], color=LINK, linewidth=1.5, linestyle=":")
    ax.text(0.03, 1.02, "zero angles", color=LINK, fontsize=9)
    for action, color in (("direct", "tab:blue"), ("inverse", "tab:orange")):
        robot = tk.Robot(lengths=[1.0], actions=[action])
        tip = robot.fk(np.array([[tx, 0.0, 0.0]])).positions[1]
        formula = "A(t)" if action == "direct" else "A(t)^T"
        ax.annotate(
            "",
            xy=(tip[1], tip[2]),
            xytext=(0.0, 0.0),
            arrowprops={"arrowstyle": "-|>", "color": color, "linewidth": 3.0},
        )
        ax.plot([], [], color=color, linewidth=3.0, label=f"{action}: $R_i^{{i-1}} = {formula}$")
    # The positive sense of t_x, right-handed about x, which points out of the page.
    a = np.linspace(np.pi / 2 + 0.15, np.pi / 2 + tx, 30)
    ax.plot(0.45 * np.cos(a), 0.45 * np.sin(a), color="tab:red", linewidth=1.5)
    ax.annotate(
        "",
        xy=(0.45 * np.cos(a[-1]), 0.45 * np.sin(a[-1])),
        xytext=(0.45 * np.cos(a[-3]), 0.45 * np.sin(a[-3])),
        arrowprops={"arrowstyle": "-|>", "color": "tab:red"},
    )
    ax.text(-0.16, 0.5, "$+t_x$", color="tab:red")
    ax.plot([0.0], [0.0], marker="$\\odot$", color="tab:red", markersize=14, linestyle="")
    ax.text(
        -0.95,
        -0.78,
        f"$t = (t_x, 0, 0)$, $t_x = {tx}$ rad\n$x$ of frame i-1 points out of the page",
        fontsize=9,
    )
    ax.set_xlim(-1.0, 1.0)
    ax.set_ylim(-0.85, 1.25)
    ax.set_aspect("equal")
    ax.set_xlabel("y of frame i-1")
    ax.set_ylabel("z of frame i-1")
    ax.set_title("(c) direct and inverse action")
    ax.legend(loc="upper left", fontsize="small")


def main() -> None:
    fig = plt.figure(figsize=(15.0, 5.2))
    frames_and_lines(fig.add_subplot(1, 3, 1, projection="3d"))
    activation_angles(fig.add_subplot(1, 3, 2, projection="3d"))
    actions(fig.add_subplot(1, 3, 3))
    fig.tight_layout()
    OUT.parent.mkdir(exist_ok=True)
    fig.savefig(OUT, dpi=100)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()

"""URDF export cross-checked with two independent URDF implementations, Pinocchio and ikpy.

Random robots (direct and inverse actions, all six activation orders, straight and curved
links, tilted end faces) are exported with ``Robot.to_urdf``; for random angles each URDF joint
``j{i}_{x|y|z}`` gets the angle t_x, t_y or t_z of actuator i, found BY NAME (never by
position), and the ``tip`` frame must be ``robot.fk(angles).end`` to 1e-12 relative.
"""

from __future__ import annotations

import io
import itertools
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import trunk_kinematics as tk

ORDERS = ["".join(p) for p in itertools.permutations("xyz")]
AXIS = {"x": 0, "y": 1, "z": 2}
RELATIVE = 1e-12


def _vector(v: np.ndarray) -> str:
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def random_robot(seed: int) -> tk.Robot:
    """A random robot from a TOML description (the constructor takes no end faces)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 7))
    lines = [f'order = "{ORDERS[seed % 6]}"']
    for _ in range(n):
        lines.append("[[links]]")
        if rng.random() < 0.5:
            lines.append(f"length = {float(rng.uniform(0.2, 3.0))!r}")
        else:
            lines.append(f"line = {_vector(rng.uniform(-2.0, 2.0, 3))}")
        lines.append(f'action = "{rng.choice(["direct", "inverse"])}"')
        if rng.random() < 0.5:
            lines.append(f"end_face_rpy = {_vector(rng.uniform(-np.pi, np.pi, 3))}")
    return tk.Robot.from_toml("\n".join(lines) + "\n")


def robots() -> list[tuple[str, tk.Robot]]:
    out = [(f"toml-{seed}", random_robot(seed)) for seed in range(24)]
    rng = np.random.default_rng(99)
    for order in ORDERS:
        out.append(
            (
                f"lines-{order}",
                tk.Robot(
                    lines=rng.uniform(-1.0, 1.0, (4, 3)),
                    actions=["direct", "inverse", "inverse", "direct"],
                    order=order,
                ),
            )
        )
    out.append(("paper", tk.Robot.paper_six_link(1.0)))
    # Locked angles: revolute joints with lower == upper, the same joints as any other.
    shipped = Path(__file__).resolve().parent.parent / "robots"
    out.append(("two-dof", tk.Robot.load(shipped / "two_dof.toml")))
    out.append(("braked", tk.Robot.load(shipped / "braked.toml")))
    out.append(
        (
            "locked-zyx",
            tk.Robot(
                lines=rng.uniform(-1.0, 1.0, (3, 3)),
                actions=["inverse", "direct", "inverse"],
                order="zyx",
                two_dof=[True, False, False],
                locks={1: {"y": 0.4}},
                brakes={2: (0.3, -0.2, 1.1)},
            ),
        )
    )
    return out


ROBOTS = robots()


def angle_sets(robot: tk.Robot, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    sets = [np.zeros((robot.n, 3))]
    sets += [rng.uniform(-np.pi, np.pi, (robot.n, 3)) for _ in range(5)]
    if robot.n == 6:
        sets.append(tk.Robot.table1_angles())
    for angles in sets:  # a locked angle at its value
        angles[robot.locked] = robot.lock_values[robot.locked]
    return sets


def joint_angle(name: str, angles: np.ndarray) -> float:
    """The activation angle that URDF joint ``j{i}_{axis}`` takes."""
    assert name.startswith("j"), name
    index, axis = name[1:].split("_")
    return float(angles[int(index) - 1, AXIS[axis]])


def check(robot: tk.Robot, angles: np.ndarray, tip: np.ndarray) -> None:
    want = robot.fk(angles).end
    scale = max(robot.total_length, 1.0)
    error = float(np.abs(tip - want).max())
    assert error <= RELATIVE * scale, f"tip {tip} != fk end {want} (error {error:.3e})"


@pytest.mark.parametrize(("label", "robot"), ROBOTS, ids=[label for label, _ in ROBOTS])
def test_pinocchio_tip_is_fk_end(label: str, robot: tk.Robot) -> None:
    pin: Any = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin) not installed")
    model = pin.buildModelFromXML(robot.to_urdf(label))
    data = model.createData()
    assert model.nq == 3 * robot.n
    names = list(model.names)[1:]  # names[0] is the universe
    assert sorted(names) == sorted(f"j{i}_{a}" for i in range(1, robot.n + 1) for a in "xyz")
    tip = model.getFrameId("tip")
    for angles in angle_sets(robot, zlib.crc32(label.encode())):
        q = pin.neutral(model)
        for joint_id, name in enumerate(model.names):
            if joint_id == 0:
                continue
            q[model.idx_qs[joint_id]] = joint_angle(name, angles)
        pin.framesForwardKinematics(model, data, q)
        check(robot, angles, np.array(data.oMf[tip].translation))


@pytest.mark.parametrize(("label", "robot"), ROBOTS, ids=[label for label, _ in ROBOTS])
def test_ikpy_tip_is_fk_end(label: str, robot: tk.Robot) -> None:
    chain_module: Any = pytest.importorskip("ikpy.chain", reason="ikpy not installed")
    urdf = robot.to_urdf(label)
    # ikpy's chain: an origin link, then one link per URDF joint from `base` (fixed joints
    # included, here the final `tip_joint`), named after the joint.
    mask = [False] + [True] * (3 * robot.n) + [False]
    chain = chain_module.Chain.from_urdf_file(
        io.StringIO(urdf), base_elements=["base"], active_links_mask=mask, symbolic=False
    )
    assert [link.joint_type for link in chain.links] == ["fixed"] + ["revolute"] * (3 * robot.n) + [
        "fixed"
    ]
    assert chain.links[-1].name == "tip_joint"
    for angles in angle_sets(robot, zlib.crc32(label.encode())):
        joints = [
            joint_angle(link.name, angles) if active else 0.0
            for link, active in zip(chain.links, mask, strict=True)
        ]
        frame = chain.forward_kinematics(joints)
        check(robot, angles, np.asarray(frame[:3, 3], dtype=np.float64))


def test_locked_angles_are_revolute_joints_without_range() -> None:
    import xml.etree.ElementTree as ET

    _, robot = next(r for r in ROBOTS if r[0] == "locked-zyx")
    joints = {j.get("name"): j for j in ET.fromstring(robot.to_urdf("locked")).iter("joint")}
    for i in range(robot.n):
        for a, axis in enumerate("xyz"):
            joint = joints[f"j{i + 1}_{axis}"]
            assert joint.get("type") == "revolute"
            limit = joint.find("limit")
            assert limit is not None
            lower, upper = float(limit.get("lower", "nan")), float(limit.get("upper", "nan"))
            if robot.locked[i, a]:
                assert lower == upper == robot.lock_values[i, a]
            else:
                assert lower < upper


def test_exports_without_a_feed_axis_are_unchanged() -> None:
    """A robot without a feed axis exports byte for byte as before the feed axis was exported:
    the SHA-256 of every URDF and MJCF document of these robots and the shipped robot files,
    recorded in tests/data/exports_without_feed.json."""
    import hashlib
    import json

    here = Path(__file__).resolve().parent
    recorded = json.loads((here / "data" / "exports_without_feed.json").read_text())
    shipped = sorted((here.parent / "robots").glob("*.toml"))
    robots = [*ROBOTS, *((path.stem, tk.Robot.load(path)) for path in shipped)]
    assert set(recorded) == {label for label, _ in robots}
    for label, robot in robots:
        assert robot.feed is None
        texts = {
            "urdf": robot.to_urdf(label),
            "urdf-spherical": robot.to_urdf(label, joints="spherical"),
            "mjcf-ball": robot.to_mjcf("ball", label),
            "mjcf-hinge": robot.to_mjcf("hinge", label),
        }
        digests = {k: hashlib.sha256(v.encode()).hexdigest() for k, v in texts.items()}
        assert digests == recorded[label], label

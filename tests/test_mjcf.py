"""MJCF export checked by MuJoCo itself (``mujoco.mj_kinematics``, no rendering).

Every body ``link{i}`` must sit at the link's start ``p_{i-1}`` with the orientation
``R_{i-1}^0 R_i^{i-1}`` (the robot's frame before the link's end face), and the site ``tip`` at
``p_n`` with ``R_n^0``, to 1e-9 of the reach, for ball and hinge joints, with ``qpos`` from
``Robot.mjcf_qpos``; hinge ranges are the angle limits; a model loads and runs without a
MuJoCo warning. The spherical URDF loads in MuJoCo and the revolute one in Pinocchio, with the
same forward kinematics.
"""

from __future__ import annotations

import itertools
import runpy
import subprocess
import sys
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import pytest

import trunk_kinematics as tk
from trunk_kinematics.cli import main

mujoco: Any = pytest.importorskip("mujoco", reason="MuJoCo (pip install mujoco) not installed")

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ROOT / "robots"
ORDERS = ["".join(p) for p in itertools.permutations("xyz")]
Joints = Literal["ball", "hinge"]
KINDS: list[Joints] = ["ball", "hinge"]
TOLERANCE = 1e-9  # of the reach, for positions; absolute for rotation matrices


def _vector(v: npt.NDArray[np.float64]) -> str:
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def toml_robot(seed: int, n: int, order: str, kinds: str = "mixed") -> tk.Robot:
    """A random robot from a TOML description (the constructor takes no end faces): straight
    links, curved links (a chord) with or without a tilted end face, direct and inverse
    actions, as ``kinds`` says."""
    rng = np.random.default_rng(seed)
    lines = [f'order = "{order}"']
    for _ in range(n):
        lines.append("[[links]]")
        curved = kinds == "curved" or (kinds == "mixed" and rng.random() < 0.5)
        if curved:
            lines.append(f"line = {_vector(rng.uniform(-2.0, 2.0, 3))}")
            if rng.random() < 0.7:
                lines.append(f"end_face_rpy = {_vector(rng.uniform(-np.pi, np.pi, 3))}")
        else:
            lines.append(f"length = {float(rng.uniform(0.2, 3.0))!r}")
        action = "inverse" if kinds == "inverse" else str(rng.choice(["direct", "inverse"]))
        if kinds == "straight":
            action = "direct"
        lines.append(f'action = "{action}"')
    return tk.Robot.from_toml("\n".join(lines) + "\n")


def robots() -> list[tuple[str, tk.Robot]]:
    out: list[tuple[str, tk.Robot]] = []
    for k, order in enumerate(ORDERS):
        for kinds in ["straight", "curved", "inverse", "mixed"]:
            out.append((f"{kinds}-{order}", toml_robot(100 + k, 5, order, kinds)))
    out.append(("paper", tk.Robot.paper_six_link(1.0)))
    out.append(("table2", tk.Robot.load(SHIPPED / "table2.toml")))
    out.append(("two-dof", tk.Robot.load(SHIPPED / "two_dof.toml")))
    out.append(("braked", tk.Robot.load(SHIPPED / "braked.toml")))
    rng = np.random.default_rng(7)
    limits = np.stack([np.full((4, 3), -1.5), np.full((4, 3), 1.5)], axis=-1)
    limits[1, 0] = [-2.5, 0.5]
    limits[2, 2] = [-0.2, 1.2]
    for order in ["xyz", "zyx", "yzx"]:
        out.append(
            (
                f"locked-{order}",
                tk.Robot(
                    lines=rng.uniform(-1.0, 1.0, (4, 3)),
                    actions=["inverse", "direct", "inverse", "direct"],
                    order=order,
                    angle_limits=limits,
                    bend_limits=[1.0, 2.0, 0.5, 3.0],
                    two_dof=[True, False, False, False],
                    locks={1: {"y": 0.4}, 3: {"x": -0.3, "z": 0.2}},
                    brakes={2: (0.3, -0.2, 1.1)},
                ),
            )
        )
    # Ranges open on one side or both (TOML only: the constructor takes finite limits).
    open_ranges = """order = "zxy"
[[links]]
line = [0.3, -0.2, 1.0]
action = "inverse"
angle_limits = [[-inf, 0.5], [-0.7, inf], [-inf, inf]]
[[links]]
length = 2.0
angle_limits = [[-1.0, 1.0], [-inf, inf], [-0.1, 0.1]]
lock = { x = 0.25 }
"""
    out.append(("open-ranges", tk.Robot.from_toml(open_ranges)))
    return out


ROBOTS = robots()
IDS = [label for label, _ in ROBOTS]


def configurations(robot: tk.Robot, count: int, seed: int) -> npt.NDArray[np.float64]:
    """Random angles (count, n, 3) in [-pi, pi], locked angles at their values."""
    rng = np.random.default_rng(seed)
    angles = rng.uniform(-np.pi, np.pi, (count, robot.n, 3))
    angles[:, robot.locked] = robot.lock_values[robot.locked]
    return angles


@pytest.fixture
def no_mujoco_warning() -> Iterator[list[str]]:
    """MuJoCo's warnings (compiler and runtime) collected instead of printed; the test fails if
    any was issued."""
    issued: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(issued.append)
    try:
        yield issued
    finally:
        mujoco.set_mju_user_warning(previous)
    assert issued == [], f"MuJoCo warned: {issued}"


def load(xml: str) -> tuple[Any, Any]:
    model = mujoco.MjModel.from_xml_string(xml)
    return model, mujoco.MjData(model)


def expected_frames(
    robot: tk.Robot, angles: npt.NDArray[np.float64], depth: float | None = None
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The robot's frames the bodies must have: at the link's start, turned by the actuator
    (the frame of the robot before the link's end face); at feed depth ``depth`` if given."""
    pose = robot.fk(angles, depth=depth)
    parents = np.concatenate([np.eye(3)[None], pose.rotations[:-1]])
    return pose.positions[:-1], parents @ pose.local_rotations


def check_kinematics(
    robot: tk.Robot,
    model: Any,
    data: Any,
    angles: npt.NDArray[np.float64],
    kind: Joints,
    depth: float | None = None,
) -> float:
    """Set qpos (at feed depth ``depth`` for a robot with a feed axis), run mj_kinematics,
    compare every body and the tip; returns the largest position error relative to the
    reach."""
    if depth is None:
        data.qpos[:] = robot.mjcf_qpos(angles, kind)
    else:
        data.qpos[:] = robot.mjcf_qpos(angles, kind, depths=depth)
    mujoco.mj_kinematics(model, data)
    ids = [model.body(f"link{i}").id for i in range(1, robot.n + 1)]
    positions, rotations = expected_frames(robot, angles, depth)
    reach = robot.total_length
    body_error = np.abs(data.xpos[ids] - positions).max() / reach
    turn_error = np.abs(data.xmat[ids].reshape(-1, 3, 3) - rotations).max()
    pose = robot.fk(angles, depth=depth)
    tip = data.site("tip")
    tip_error = np.abs(tip.xpos - pose.end).max() / reach
    tip_turn = np.abs(tip.xmat.reshape(3, 3) - pose.rotations[-1]).max()
    assert body_error <= TOLERANCE, f"bodies off by {body_error:.3e} of the reach"
    assert turn_error <= TOLERANCE, f"body orientations off by {turn_error:.3e}"
    assert tip_error <= TOLERANCE, f"tip off by {tip_error:.3e} of the reach"
    assert tip_turn <= TOLERANCE, f"tip orientation off by {tip_turn:.3e}"
    return float(max(body_error, tip_error))


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(("label", "robot"), ROBOTS, ids=IDS)
def test_bodies_and_tip_are_the_robots_frames(
    label: str, robot: tk.Robot, kind: Joints, no_mujoco_warning: list[str]
) -> None:
    model, data = load(robot.to_mjcf(kind, label))
    assert model.nq == robot.mjcf_nq(kind)
    assert model.nbody == robot.n + 1  # the world body and one body a link
    for angles in configurations(robot, 20, zlib.crc32(label.encode())):
        check_kinematics(robot, model, data, angles, kind)


@pytest.mark.parametrize("kind", KINDS)
def test_a_hundred_links_on_a_thousand_configurations(
    kind: Joints, no_mujoco_warning: list[str]
) -> None:
    robot = toml_robot(2024, 100, "yzx")
    assert set(robot.actions) == {"direct", "inverse"}
    model, data = load(robot.to_mjcf(kind))
    worst = max(
        check_kinematics(robot, model, data, angles, kind)
        for angles in configurations(robot, 1000, 5)
    )
    assert worst <= TOLERANCE


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(("label", "robot"), ROBOTS, ids=IDS)
def test_loads_and_runs_without_a_warning(
    label: str, robot: tk.Robot, kind: Joints, no_mujoco_warning: list[str]
) -> None:
    model, data = load(robot.to_mjcf(kind))
    mujoco.mj_forward(model, data)
    for _ in range(10):
        mujoco.mj_step(model, data)
    counts = {mujoco.mjtWarning(k).name: data.warning[k].number for k in range(len(data.warning))}
    assert not any(counts.values()), counts
    assert np.isfinite(data.qpos).all()


def test_a_locked_angle_has_no_joint_and_hinge_ranges_are_the_limits() -> None:
    for label, robot in ROBOTS:
        limits = robot.angle_limits
        for kind in KINDS:
            model = mujoco.MjModel.from_xml_string(robot.to_mjcf(kind))
            names = {model.joint(j).name for j in range(model.njnt)}
            for i in range(robot.n):
                free = [a for k, a in enumerate("xyz") if not robot.locked[i, k]]
                if kind == "ball" and len(free) == 3:
                    joint = model.joint(f"j{i + 1}")
                    assert joint.type[0] == mujoco.mjtJoint.mjJNT_BALL
                    assert joint.limited[0] == 0  # no ball range: see docs/mjcf.md
                    continue
                assert f"j{i + 1}" not in names, label
                for k, axis in enumerate("xyz"):
                    name = f"j{i + 1}_{axis}"
                    if axis not in free:
                        assert name not in names, f"{label}: a locked angle has a joint {name}"
                        continue
                    joint = model.joint(name)
                    assert joint.type[0] == mujoco.mjtJoint.mjJNT_HINGE
                    lo, hi = limits[i, k]
                    if np.isfinite(lo) and np.isfinite(hi):
                        assert joint.limited[0] == 1
                        assert tuple(joint.range) == (lo, hi), f"{label} {name}"
                    elif np.isfinite(lo) or np.isfinite(hi):
                        # One side open: the other bound 4 pi away (any rotation is inside).
                        assert joint.limited[0] == 1
                        assert lo in tuple(joint.range) or hi in tuple(joint.range)
                        assert joint.range[1] - joint.range[0] == pytest.approx(4 * np.pi)
                    else:
                        assert joint.limited[0] == 0
            nq = sum(4 if model.joint(j).type[0] == 1 else 1 for j in range(model.njnt))
            assert nq == model.nq == robot.mjcf_nq(kind)


def test_ball_qpos_is_w_x_y_z() -> None:
    """A turn of 0.5 about z of the first link: qpos (cos 0.25, 0, 0, sin 0.25), and MuJoCo
    turns the body by it (the x, y, z, w order would give another rotation, without error)."""
    robot = tk.Robot([1.0, 1.0])
    angles = np.array([[0.0, 0.0, 0.5], [0.0, 0.0, 0.0]])
    qpos = robot.mjcf_qpos(angles)
    np.testing.assert_allclose(
        qpos, [np.cos(0.25), 0, 0, np.sin(0.25), 1, 0, 0, 0], rtol=0, atol=1e-16
    )
    model, data = load(robot.to_mjcf())
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    np.testing.assert_allclose(data.xquat[1], qpos[:4], rtol=0, atol=1e-15)
    inverse = tk.Robot([1.0, 1.0], actions="inverse")
    np.testing.assert_allclose(inverse.mjcf_qpos(angles)[:4], qpos[:4] * [1, -1, -1, -1])


def test_qpos_of_trajectories_and_bad_input() -> None:
    _, robot = ROBOTS[IDS.index("locked-zyx")]
    angles = configurations(robot, 7, 3)
    for kind in KINDS:
        batch = robot.mjcf_qpos(angles, joints=kind)
        assert batch.shape == (7, robot.mjcf_nq(kind))
        for k in range(7):
            np.testing.assert_array_equal(batch[k], robot.mjcf_qpos(angles[k], kind))
        quaternions = robot.mjcf_qpos(angles[0].tolist(), kind)  # nested lists are arrays
        np.testing.assert_array_equal(quaternions, batch[0])
    bad = angles.copy()
    bad[4, 2, 0] += 0.1  # link 3 is braked
    with pytest.raises(ValueError, match=r"^angles: configuration 4: link 3: tx is locked"):
        robot.mjcf_qpos(bad)
    with pytest.raises(ValueError, match=r"^angles: link 3: tx is locked at 0.3"):
        robot.mjcf_qpos(bad[4], "hinge")
    cases: list[tuple[Any, str]] = [
        (np.zeros((robot.n, 2)), r"^angles: expected shape \(4, 3\) or \(T, 4, 3\)"),
        (np.zeros((0, robot.n, 3)), r"^angles: expected shape"),
        (np.zeros((2, 3, robot.n, 3)), r"^angles: expected shape"),
        ("abc", r"^angles: "),
        (np.full((robot.n, 3), np.nan), r"^angles: value at row 0, column 0 is not finite"),
    ]
    for value, message in cases:
        with pytest.raises(ValueError, match=message):
            robot.mjcf_qpos(value)
    with pytest.raises(ValueError, match=r'^joints: expected "ball" or "hinge", got "free"'):
        robot.mjcf_qpos(angles[0], "free")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^joints: "):
        robot.to_mjcf(3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^name: must not be empty"):
        robot.to_mjcf("ball", " ")
    with pytest.raises(ValueError, match=r'^joints: expected "revolute" or "spherical"'):
        robot.to_urdf("r", "ball")  # type: ignore[arg-type]


def urdf_model(urdf: str) -> tuple[Any, Any]:
    model = mujoco.MjModel.from_xml_string(urdf)
    return model, mujoco.MjData(model)


def qpos_by_name(model: Any, values: dict[str, npt.NDArray[np.float64]]) -> npt.NDArray[np.float64]:
    """A qpos for ``model`` from joint values by name (never by position)."""
    qpos = np.zeros(model.nq)
    for j in range(model.njnt):
        joint = model.joint(j)
        size = 4 if joint.type[0] == mujoco.mjtJoint.mjJNT_BALL else 1
        qpos[joint.qposadr[0] : joint.qposadr[0] + size] = values[joint.name]
    return qpos


def joint_values(robot: tk.Robot, angles: npt.NDArray[np.float64]) -> dict[str, Any]:
    """The MJCF model's (ball) joint values by name, from mjcf_qpos."""
    model = mujoco.MjModel.from_xml_string(robot.to_mjcf("ball"))
    qpos = robot.mjcf_qpos(angles, "ball")
    out = {}
    for j in range(model.njnt):
        joint = model.joint(j)
        size = 4 if joint.type[0] == mujoco.mjtJoint.mjJNT_BALL else 1
        out[joint.name] = qpos[joint.qposadr[0] : joint.qposadr[0] + size]
    return out


def check_urdf_bodies(
    robot: tk.Robot,
    model: Any,
    data: Any,
    angles: npt.NDArray[np.float64],
    depth: float | None = None,
) -> Any:
    """Run mj_kinematics on the spherical URDF's qpos already in ``data`` and compare every
    body ``link{i}`` and the body ``tip`` with the robot's frames (at feed depth ``depth`` if
    given); returns the tip body."""
    mujoco.mj_kinematics(model, data)
    pose = robot.fk(angles, depth=depth)
    positions, rotations = expected_frames(robot, angles, depth)
    reach = robot.total_length
    for i in range(robot.n):
        body = data.body(f"link{i + 1}")
        assert np.abs(body.xpos - positions[i]).max() <= TOLERANCE * reach
        assert np.abs(body.xmat.reshape(3, 3) - rotations[i]).max() <= TOLERANCE
    tip = data.body("tip")
    assert np.abs(tip.xpos - pose.end).max() <= TOLERANCE * reach
    assert np.abs(tip.xmat.reshape(3, 3) - pose.rotations[-1]).max() <= TOLERANCE
    return tip


def pinocchio_q(
    pin: Any, revolute: Any, angles: npt.NDArray[np.float64], feed: float | None = None
) -> Any:
    """Pinocchio's configuration of the revolute URDF: joint ``j{i}_{axis}`` takes ``t_axis``
    of actuator ``i``, the prismatic joint ``feed`` (if any) the base's z, ``feed``."""
    q = pin.neutral(revolute)
    for joint_id, name in enumerate(revolute.names):
        if name == "feed":
            q[revolute.idx_qs[joint_id]] = feed
        elif joint_id:
            index, axis = name[1:].split("_")
            q[revolute.idx_qs[joint_id]] = angles[int(index) - 1, "xyz".index(axis)]
    return q


@pytest.mark.parametrize(("label", "robot"), ROBOTS, ids=IDS)
def test_spherical_urdf_in_mujoco_and_revolute_urdf_in_pinocchio(
    label: str, robot: tk.Robot, no_mujoco_warning: list[str]
) -> None:
    pin: Any = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin) not installed")
    model, data = urdf_model(robot.to_urdf(label, joints="spherical"))
    balls = [model.joint(j).name for j in range(model.njnt) if model.joint(j).type[0] == 1]
    assert balls == [f"j{i + 1}" for i in range(robot.n) if not robot.locked[i].any()]
    revolute = pin.buildModelFromXML(robot.to_urdf(label))
    pdata = revolute.createData()
    tip_frame = revolute.getFrameId("tip")
    reach = robot.total_length
    for angles in configurations(robot, 10, zlib.crc32(label.encode())):
        data.qpos[:] = qpos_by_name(model, joint_values(robot, angles))
        tip = check_urdf_bodies(robot, model, data, angles)
        # Pinocchio on the revolute URDF: joint j{i}_{axis} takes t_axis of actuator i.
        pin.framesForwardKinematics(revolute, pdata, pinocchio_q(pin, revolute, angles))
        placement = pdata.oMf[tip_frame]
        assert np.abs(placement.translation - tip.xpos).max() <= TOLERANCE * reach
        assert np.abs(placement.rotation - tip.xmat.reshape(3, 3)).max() <= TOLERANCE


def with_feed(robot: tk.Robot, travel: tuple[float, float] | None) -> tk.Robot:
    """The robot on a feed axis of travel ``travel`` (None: the whole of [0, L]), through its
    TOML description (the ``feed`` table of robot files)."""
    assert "[feed]" not in robot.to_toml()
    table = "" if travel is None else f"range = [{travel[0]!r}, {travel[1]!r}]\n"
    return tk.Robot.from_toml(robot.to_toml() + "\n[feed]\n" + table)


def random_travel(robot: tk.Robot, seed: int) -> tuple[float, float] | None:
    """A random travel within [0, L] (None, the whole, for some seeds)."""
    if seed % 4 == 0:
        return None
    lo, hi = np.sort(np.random.default_rng(seed).uniform(0.0, robot.total_length, 2))
    return (float(lo), float(hi))


def random_depths(robot: tk.Robot, count: int, seed: int) -> npt.NDArray[np.float64]:
    """Random depths in the robot's travel, its ends included."""
    assert robot.feed is not None
    lo, hi = robot.feed
    depths = np.random.default_rng(seed).uniform(lo, hi, count)
    depths[:2] = [lo, hi]
    return depths


FED = [
    (label, with_feed(robot, random_travel(robot, k)))
    for k, (label, robot) in enumerate(ROBOTS)
    if label.startswith(("mixed", "curved", "paper", "braked", "locked", "open"))
]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(("label", "robot"), FED, ids=[label for label, _ in FED])
def test_a_feed_axis_is_a_slide_joint_carrying_the_base(
    label: str, robot: tk.Robot, kind: Joints, no_mujoco_warning: list[str]
) -> None:
    """Body ``base`` slides along z by joint ``feed``, its qpos depth - L (first in qpos), its
    range the travel mapped so; every body and the tip are ``fk(angles, depth)``'s."""
    assert robot.feed is not None
    lo, hi = robot.feed
    total = robot.total_length
    model, data = load(robot.to_mjcf(kind, label))
    assert model.nbody == robot.n + 2  # the world body, base and one body a link
    assert model.nq == robot.mjcf_nq(kind)
    slide = model.joint("feed")
    assert slide.type[0] == mujoco.mjtJoint.mjJNT_SLIDE
    assert slide.qposadr[0] == 0 and slide.limited[0] == 1
    assert tuple(slide.range) == (lo - total, hi - total)
    np.testing.assert_array_equal(model.jnt_axis[slide.id], [0.0, 0.0, 1.0])
    assert model.body_parentid[model.body("link1").id] == model.body("base").id
    seed = zlib.crc32(label.encode())
    angles = configurations(robot, 20, seed)
    depths = random_depths(robot, 20, seed)
    for a, d in zip(angles, depths, strict=True):
        check_kinematics(robot, model, data, a, kind, float(d))
        assert data.qpos[0] == d - total
        np.testing.assert_array_equal(data.body("base").xpos, [0.0, 0.0, d - total])
    batch = robot.mjcf_qpos(angles, kind, depths=depths)
    assert batch.shape == (20, model.nq)
    for k in range(20):
        np.testing.assert_array_equal(batch[k], robot.mjcf_qpos(angles[k], kind, depths=depths[k]))
    # The slide holds the base at its travel's ends while the model runs.
    mujoco.mj_forward(model, data)
    for _ in range(10):
        mujoco.mj_step(model, data)
    counts = {mujoco.mjtWarning(k).name: data.warning[k].number for k in range(len(data.warning))}
    assert not any(counts.values()), counts


def test_a_feed_axis_without_travel_is_a_fixed_base(no_mujoco_warning: list[str]) -> None:
    """A travel of one depth is no joint (MuJoCo refuses an empty range): ``base`` fixed at
    depth - L, no qpos entry, the depth still checked."""
    robot = with_feed(tk.Robot.paper_six_link(1.0), (2.5, 2.5))
    total = robot.total_length
    plain = tk.Robot.paper_six_link(1.0)
    for kind in KINDS:
        model, data = load(robot.to_mjcf(kind))
        names = {model.joint(j).name for j in range(model.njnt)}
        assert "feed" not in names
        assert model.nq == robot.mjcf_nq(kind) == plain.mjcf_nq(kind)
        np.testing.assert_array_equal(model.body("base").pos, [0.0, 0.0, 2.5 - total])
        for angles in configurations(robot, 5, 11):
            check_kinematics(robot, model, data, angles, kind, 2.5)
            np.testing.assert_array_equal(
                robot.mjcf_qpos(angles, kind, depths=2.5), plain.mjcf_qpos(angles, kind)
            )
        with pytest.raises(ValueError, match=r"^depths: depth is 2.6, outside \[2.5, 2.5\]"):
            robot.mjcf_qpos(angles, kind, depths=2.6)
    urdf = mujoco.MjModel.from_xml_string(robot.to_urdf("fixed", joints="spherical"))
    assert urdf.nq == robot.mjcf_nq("ball")


def test_feed_qpos_needs_depths_and_checks_them() -> None:
    robot = with_feed(toml_robot(3, 4, "zxy"), (0.5, 2.0))
    plain = toml_robot(3, 4, "zxy")
    angles = configurations(robot, 3, 1)
    with pytest.raises(ValueError, match=r"^depths: the robot has a feed axis"):
        robot.mjcf_qpos(angles[0])
    with pytest.raises(ValueError, match=r"^depths: the robot has a feed axis"):
        robot.mjcf_qpos(angles, "hinge")
    with pytest.raises(ValueError, match=r"^depths: the robot has no feed axis"):
        plain.mjcf_qpos(angles[0], depths=1.0)
    cases: list[tuple[Any, Any, str]] = [
        (angles[0], 2.5, r"^depths: depth is 2.5, outside \[0.5, 2\] \(the robot's feed range\)"),
        (angles[0], float("nan"), r"^depths: depth is not finite"),
        (angles[0], "1", r"^depths: expected a number"),
        (angles, [1.0, 1.0], r"^depths: "),
        (angles, [1.0, 0.1, 1.0], r"^depths: depth 1 is 0.1, outside"),
        (angles, [1.0, np.inf, 1.0], r"^depths: "),
    ]
    for a, depths, message in cases:
        with pytest.raises(ValueError, match=message):
            robot.mjcf_qpos(a, depths=depths)
    # Without a feed axis, depths=None is the plain qpos.
    np.testing.assert_array_equal(plain.mjcf_qpos(angles, depths=None), plain.mjcf_qpos(angles))


@pytest.mark.parametrize(("label", "robot"), FED[:6], ids=[label for label, _ in FED[:6]])
def test_feed_axis_in_the_spherical_urdf_and_in_pinocchio(
    label: str, robot: tk.Robot, no_mujoco_warning: list[str]
) -> None:
    """The URDF's prismatic joint ``feed`` (port to base, along z, limits the travel less L)
    in MuJoCo (spherical variant) and Pinocchio (revolute): the tip is ``fk(angles, depth)``'s."""
    pin: Any = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin) not installed")
    assert robot.feed is not None
    total = robot.total_length
    model, data = urdf_model(robot.to_urdf(label, joints="spherical"))
    slide = model.joint("feed")
    assert slide.type[0] == mujoco.mjtJoint.mjJNT_SLIDE
    assert tuple(slide.range) == (robot.feed[0] - total, robot.feed[1] - total)
    revolute = pin.buildModelFromXML(robot.to_urdf(label))
    feed = revolute.getJointId("feed")
    assert revolute.lowerPositionLimit[revolute.idx_qs[feed]] == robot.feed[0] - total
    assert revolute.upperPositionLimit[revolute.idx_qs[feed]] == robot.feed[1] - total
    pdata = revolute.createData()
    tip_frame = revolute.getFrameId("tip")
    reach = robot.total_length
    seed = zlib.crc32(label.encode())
    for angles, depth in zip(
        configurations(robot, 10, seed), random_depths(robot, 10, seed), strict=True
    ):
        values = joint_values(dict(ROBOTS)[label], angles)
        values["feed"] = np.array([depth - total])
        data.qpos[:] = qpos_by_name(model, values)
        check_urdf_bodies(robot, model, data, angles, float(depth))
        pose = robot.fk(angles, depth=float(depth))
        q = pinocchio_q(pin, revolute, angles, feed=depth - total)
        pin.framesForwardKinematics(revolute, pdata, q)
        placement = pdata.oMf[tip_frame]
        assert np.abs(placement.translation - pose.end).max() <= TOLERANCE * reach
        assert np.abs(placement.rotation - pose.rotations[-1]).max() <= TOLERANCE


def test_export_mjcf_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    table1 = SHIPPED / "table1.toml"
    robot = tk.Robot.load(table1)
    assert main(["export-mjcf", "--robot", str(table1)]) == 0
    assert capsys.readouterr().out == robot.to_mjcf("ball", "paper-table1")
    out = tmp_path / "six.xml"
    args = ["export-mjcf", "--robot", str(table1), "--joints", "hinge", "--name", "six"]
    assert main([*args, "-o", str(out)]) == 0
    assert out.read_text() == robot.to_mjcf("hinge", "six")
    assert mujoco.MjModel.from_xml_path(str(out)).njnt == 18
    for bad, message in [
        (["--joints", "free"], "invalid choice: 'free'"),
        (["--name", ""], "name: must not be empty"),
        (["-o", str(tmp_path / "no" / "x.xml")], "x.xml"),
    ]:
        with pytest.raises(SystemExit) if bad[0] == "--joints" else _nothing():
            assert main(["export-mjcf", "--robot", str(table1), *bad]) == 2
        assert message in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["export-mjcf", "--help"])
    assert "--joints {ball,hinge}" in capsys.readouterr().out


class _nothing:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *args: object) -> None:
        return None


def test_replay_example_reaches_its_goals() -> None:
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "mujoco_replay.py"), "--steps", "60"],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    assert "largest deviation of the tip from the goals" in result.stdout


def test_replay_example_functions() -> None:
    example = runpy.run_path(str(ROOT / "examples" / "mujoco_replay.py"))
    robot = tk.Robot.paper_six_link(1.0)
    goals = tk.helix(robot.total_length, 30)
    for kind in KINDS:
        deviations = example["replay"](robot, goals, kind)
        assert deviations.shape == (30,)
        assert deviations.max() <= 1e-9 * robot.total_length

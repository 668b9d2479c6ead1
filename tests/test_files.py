"""Robot files, URDF text, metadata and pickling from Python, and the exception policy for files."""

from __future__ import annotations

import copy
import pickle
from pathlib import Path

import numpy as np
import pytest

import trunk_kinematics as tk

ROBOTS = Path(__file__).resolve().parent.parent / "robots"

CURVED = """
name = "curved"
units = "mm"
order = "zyx"

[[links]]
length = 2.0
action = "inverse"
angle_limits = [[-inf, 1.0], [-1.0, 1.0], [-1.0, inf]]

[[links]]
line = [0.0, 3.0, 4.0]
end_face_rpy = [0.1, -0.2, 0.3]
bend_limit = 1.5
"""


def test_constructor_metadata_and_getters() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0], name="two", units="mm")
    assert (robot.name, robot.units) == ("two", "mm")
    plain = tk.Robot(lengths=[1.0, 2.0])
    assert (plain.name, plain.units) == (None, None)
    assert plain != robot
    assert tk.Robot(lengths=[1.0, 2.0], name=None, units=None) == plain


@pytest.mark.parametrize("kwarg", ["name", "units"])
def test_constructor_metadata_must_be_text(kwarg: str) -> None:
    with pytest.raises(ValueError, match=f"{kwarg}: expected a str, got int"):
        tk.Robot(lengths=[1.0], **{kwarg: 3})  # type: ignore[arg-type]


def test_from_toml_reads_every_field() -> None:
    robot = tk.Robot.from_toml(CURVED)
    assert (robot.name, robot.units, robot.order) == ("curved", "mm", "zyx")
    assert robot.actions == ["inverse", "direct"]
    np.testing.assert_allclose(robot.lengths, [2.0, 5.0])
    assert tk.Robot.from_toml(robot.to_toml()) == robot


def test_json_round_trip_and_its_limit() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0], actions=["inverse", "direct"], order="yxz", name="j")
    text = robot.to_json()
    assert '"name": "j"' in text
    assert tk.Robot.from_json(text) == robot
    with pytest.raises(ValueError, match="JSON cannot hold"):
        tk.Robot.from_toml(CURVED).to_json()


@pytest.mark.parametrize("suffix", [".toml", ".json", ".TOML"])
@pytest.mark.parametrize("as_path", [True, False])
def test_save_and_load_round_trip(tmp_path: Path, suffix: str, as_path: bool) -> None:
    robot = tk.Robot(lines=[[0.0, 1.0, 1.0], [0.0, 0.0, 2.0]], actions="inverse", name="r")
    path = tmp_path / f"robot{suffix}"
    robot.save(path if as_path else str(path))
    assert path.exists()
    assert tk.Robot.load(path if as_path else str(path)) == robot


def test_shipped_robot_files_load() -> None:
    toml = tk.Robot.load(ROBOTS / "table1.toml")
    json = tk.Robot.load(ROBOTS / "table1.json")
    assert toml == json and toml.name == "paper-table1" and toml.units == "m"
    paper = tk.Robot.paper_six_link(1.0)
    angles = tk.Robot.table1_angles()
    np.testing.assert_array_equal(toml.fk(angles).positions, paper.fk(angles).positions)


def test_missing_file_is_file_not_found(tmp_path: Path) -> None:
    missing = tmp_path / "missing.toml"
    with pytest.raises(FileNotFoundError, match="missing.toml: cannot read robot file"):
        tk.Robot.load(missing)


def test_unwritable_file_is_os_error(tmp_path: Path) -> None:
    directory = tmp_path / "robot.toml"
    directory.mkdir()
    with pytest.raises(OSError, match="cannot write robot file") as exc:
        tk.Robot(lengths=[1.0]).save(directory)
    assert not isinstance(exc.value, ValueError)
    with pytest.raises(OSError, match="cannot write robot file"):
        tk.Robot(lengths=[1.0]).save(tmp_path / "no" / "such" / "dir.toml")


def test_non_utf8_file_is_value_error(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    path.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ValueError, match=r"robot.toml: .*line 1, column 1: byte 0xff .*not UTF-8"):
        tk.Robot.load(path)


@pytest.mark.parametrize("name", ["robot.yaml", "robot", "robot.toml.bak"])
def test_unknown_extension_is_value_error(tmp_path: Path, name: str) -> None:
    with pytest.raises(ValueError, match="unknown robot file format"):
        tk.Robot.load(tmp_path / name)
    with pytest.raises(ValueError, match="unknown robot file format"):
        tk.Robot(lengths=[1.0]).save(tmp_path / name)
    assert not (tmp_path / name).exists()


def test_bad_description_is_value_error_naming_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("[[links]]\nlength = -1.0\n")
    with pytest.raises(ValueError, match="bad.toml: link 1"):
        tk.Robot.load(path)
    path.write_text("[[links]]\nlenght = 1.0\n")
    with pytest.raises(ValueError, match=r"(?s)bad.toml: invalid TOML .*line 2.*lenght"):
        tk.Robot.load(path)
    with pytest.raises(ValueError, match="<string>: invalid TOML"):
        tk.Robot.from_toml("links = 3")
    with pytest.raises(ValueError, match="<string>: invalid JSON"):
        tk.Robot.from_json("{")
    with pytest.raises(ValueError, match="a robot needs at least one link"):
        tk.Robot.from_json('{"links": []}')


@pytest.mark.parametrize("bad", [3, None, b"robot.toml", ""])
def test_bad_path_argument_is_value_error(bad: object) -> None:
    with pytest.raises(ValueError, match="path: "):
        tk.Robot.load(bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="path: "):
        tk.Robot(lengths=[1.0]).save(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("method", ["from_toml", "from_json"])
def test_bad_text_argument_is_value_error(method: str) -> None:
    with pytest.raises(ValueError, match="text: expected a str, got bytes"):
        getattr(tk.Robot, method)(b"[[links]]")


def test_to_urdf_names_the_robot_and_rejects_bad_names() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0])
    assert '<robot name="trunk">' in robot.to_urdf()
    assert '<robot name="a&amp;b">' in robot.to_urdf("a&b")
    assert robot.to_urdf().count('type="revolute"') == 6
    for bad in ["", "   "]:
        with pytest.raises(ValueError, match="name: must not be empty"):
            robot.to_urdf(bad)
    with pytest.raises(ValueError, match="name: expected a str"):
        robot.to_urdf(7)  # type: ignore[arg-type]


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_pickle_round_trip_is_exact(protocol: int) -> None:
    robot = tk.Robot.from_toml(CURVED)
    back = pickle.loads(pickle.dumps(robot, protocol=protocol))
    assert isinstance(back, tk.Robot) and back == robot
    angles = np.full((2, 3), 0.3)
    np.testing.assert_array_equal(back.fk(angles).positions, robot.fk(angles).positions)


def test_copy_and_deepcopy() -> None:
    robot = tk.Robot(lengths=[1.0, 2.0], actions=["inverse", "direct"], name="c", units="m")
    assert copy.copy(robot) == robot
    assert copy.deepcopy(robot) == robot

"""The input checks of the Python layer (``tk.plot``, ``tk.animate``, ``tk.view`` and the command
line), one rule each: bad input raises ``ValueError`` naming the argument, with shapes written
as Python tuples, ``(k, 3)``."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from trunk_kinematics._core import Robot

__all__ = [
    "LARGEST",
    "array",
    "finite",
    "goals",
    "obstacles",
    "positive_int",
    "positive_number",
    "robot",
    "shape",
    "title",
]

_Array = npt.NDArray[np.float64]

#: The largest magnitude of a coordinate or radius drawn: scenes are laid out with sums and
#: products of coordinates, which stay finite below this.
LARGEST = 1e150


def shape(dims: tuple[int, ...] | tuple[object, ...]) -> str:
    """A shape as a Python tuple: ``(3,)``, ``(4, 4)``, ``(T, 6, 3)``."""
    return "(" + ", ".join(str(d) for d in dims) + ("," if len(dims) == 1 else "") + ")"


def robot(value: object) -> Robot:
    if not isinstance(value, Robot):
        raise ValueError(f"robot: expected a trunk_kinematics.Robot, got {type(value).__name__}")
    return value


def positive_int(value: object, name: str) -> int:
    """A positive int (a Python or numpy integer, not a bool)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value <= 0:
        raise ValueError(f"{name}: expected a positive integer, got {value!r}")
    return int(value)


def positive_number(
    value: object, name: str, low: float = 0.0, high: float = math.inf, what: str = ""
) -> float:
    """A real number (int or float, not a bool) with ``low < value <= high``."""
    ok = not isinstance(value, bool) and isinstance(value, int | float | np.integer | np.floating)
    number = float(value) if ok else math.nan  # type: ignore[arg-type]
    if not (low < number <= high):
        span = f" from {low:g} to {high:g}" if low > 0.0 or math.isfinite(high) else ""
        raise ValueError(f"{name}: expected a positive number{span}{what}, got {value!r}")
    return number


def title(value: object) -> str | None:
    if value is None or isinstance(value, str):
        return value
    raise ValueError(f"title: expected a str or None, got {type(value).__name__}")


def array(value: object, name: str) -> _Array:
    """``value`` as a float64 array of real numbers (ints, unsigned ints or floats)."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: cannot be read as a numeric array ({err})") from err
    if raw.dtype.kind not in "iuf":
        raise ValueError(f"{name}: expected real numbers, got dtype {raw.dtype}")
    converted: _Array = raw.astype(np.float64)
    return converted


def finite(values: _Array, name: str, what: str = "the value", largest: float = math.inf) -> None:
    """Every value finite (and at most ``largest`` in magnitude), or the first that is not."""
    with np.errstate(invalid="ignore"):
        bad = ~(np.abs(values) <= largest)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        limit = "" if math.isinf(largest) else f" or larger than {largest:g} in magnitude"
        raise ValueError(
            f"{name}: {what} at index {list(where)} is not finite{limit} ({values[where]:g})"
        )


def goals(value: object, steps: int | None = None, name: str = "goals") -> _Array | None:
    """Goals (m, 3): a goal path of any length ``m >= 1`` when ``steps`` is None, else one goal
    per step, ``(steps, 3)``, of which a single goal ``(3,)`` is repeated; or None."""
    if value is None:
        return None
    points = array(value, name)
    if steps is not None and points.shape == (3,):
        points = np.repeat(points[None], steps, axis=0)
    if steps is None:
        ok, want = points.ndim == 2 and points.shape[1] == 3 and len(points) > 0, "(m, 3)"
    else:
        ok, want = points.shape == (steps, 3), f"(3,) or one goal per step, ({steps}, 3)"
    if not ok:
        raise ValueError(f"{name}: expected {want}, got shape {shape(points.shape)}")
    finite(points, name, "the coordinate", LARGEST)
    return points


def obstacles(value: object, name: str = "obstacles") -> _Array:
    """Spheres (k, 4), rows ``(x, y, z, radius)`` (one sphere may be given as ``(4,)``): finite,
    at most ``LARGEST`` in magnitude, every radius positive; ``(0, 4)`` for None."""
    if value is None:
        return np.zeros((0, 4))
    spheres = array(value, name)
    if spheres.shape == (4,):
        spheres = spheres[None]
    if spheres.ndim != 2 or spheres.shape[1] != 4:
        raise ValueError(
            f"{name}: expected (k, 4): x, y, z, radius, got shape {shape(spheres.shape)}"
        )
    finite(spheres, name, "the value", LARGEST)
    bad = np.flatnonzero(~(spheres[:, 3] > 0.0))
    if len(bad):
        k = int(bad[0])
        raise ValueError(
            f"{name}: every radius (column 3) must be positive; obstacle {k} has {spheres[k, 3]:g}"
        )
    return spheres

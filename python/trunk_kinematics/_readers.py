"""The command line's readers of numbers: CSV and .npy files of angles and goals.

Both read in bounded memory, a small multiple of the float64 array they build: a CSV file is
parsed by numpy's C reader straight into the array, or (when that reader refuses the file) line
by line into a growing buffer of doubles; a .npy file's header is read and checked against the
file's size before its data is mapped and converted. Running out of memory is one ``ValueError``
naming the option and the file, like every other refusal.

CSV: one row of numbers per line, separated by commas; blank lines, ``#`` comments and a
byte-order mark are skipped; a field in double quotes (``"1.5"``, as spreadsheets write) is its
number; a first row of names (every field non-numeric) is a header, and only then skipped. Any
other field that is not a number is an error naming the line and column, and a row of another
length than the first is an error: no row is ever dropped silently.
"""

from __future__ import annotations

import array as _buffer
import math
import os
import re
import warnings
from pathlib import Path

import numpy as np
import numpy.typing as npt

from trunk_kinematics._validate import shape

__all__ = ["read_csv", "read_npy", "read_numbers"]

_Array = npt.NDArray[np.float64]
_SEPARATORS = {";": "';'", "\t": "tabs", " ": "spaces"}
# What Python's float() accepts that a CSV number is not (digit separators).
_NOT_CSV = re.compile(r"_")


def _unquoted(cell: str) -> str:
    """A field without its surrounding double quotes (``""`` inside is one quote)."""
    cell = cell.strip()
    if len(cell) >= 2 and cell[0] == '"' and cell[-1] == '"':
        return cell[1:-1].replace('""', '"').strip()
    return cell


def _number(cell: str) -> float | None:
    text = _unquoted(cell)
    if not text or _NOT_CSV.search(text):
        return None
    try:
        return float(text)
    except ValueError:
        return None


def _separated(cell: str) -> str | None:
    """How a field made of several numbers is separated (``';'``, tabs, spaces), or None."""
    text = _unquoted(cell)
    for separator, name in _SEPARATORS.items():
        words = text.split() if separator == " " else text.split(separator)
        if len(words) > 1 and all(_number(w) is not None for w in words if w.strip()):
            return name
    return None


def _is_header(cells: list[str]) -> bool:
    """A header row: every field a name (not empty, not a number, not numbers separated by
    something other than commas)."""
    return all(_unquoted(c) and _number(c) is None and _separated(c) is None for c in cells)


def _cells(line: str) -> list[str] | None:
    """The fields of a line without its comment, or None for a blank line."""
    text = line.split("#", 1)[0].strip()
    return None if not text else text.split(",")


class _Scan:
    """Where the data of a CSV file starts: lines to skip (the comments, blank lines and header
    before the first row) and the header's fields."""

    def __init__(self, path: Path, option: str) -> None:
        self.skip = 0
        self.header: list[str] | None = None
        self.header_line = 0
        with _open(path, option) as file:
            for number, line in enumerate(file, start=1):
                cells = _cells(line)
                if cells is None:
                    continue
                if _is_header(cells):
                    self.header = cells
                    self.header_line = number
                    self.skip = number
                else:
                    self.skip = number - 1
                return


def _open(path: Path, option: str):  # type: ignore[no-untyped-def]
    try:
        return path.open(encoding="utf-8-sig", newline=None)
    except OSError as err:
        raise ValueError(f"{option}: cannot read {path}: {err.strerror or err}") from None


def _slow(path: Path, option: str, scan: _Scan) -> tuple[_buffer.array[float], int]:
    """Every row after the header, line by line, into a buffer of doubles; the error of the
    first bad field or row."""
    values: _buffer.array[float] = _buffer.array("d")
    columns = 0
    where = f"{option}: {path}"
    with _open(path, option) as file:
        try:
            for number, line in enumerate(file, start=1):
                if number <= scan.skip:
                    continue
                cells = _cells(line)
                if cells is None:
                    continue
                row = []
                for column, cell in enumerate(cells, start=1):
                    value = _number(cell)
                    if value is None:
                        how = _separated(cell)
                        hint = f" (fields are separated by commas, not {how})" if how else ""
                        shown = cell.strip()
                        raise ValueError(
                            f"{where}, line {number}, column {column}: not a number: "
                            f"{shown!r}{hint}"
                        )
                    row.append(value)
                if columns == 0:
                    columns = len(row)
                    if scan.header is not None and len(scan.header) != columns:
                        raise ValueError(
                            f"{where}, line {number}: {columns} columns, the header (line "
                            f"{scan.header_line}) has {len(scan.header)}"
                        )
                elif len(row) != columns:
                    raise ValueError(
                        f"{where}, line {number}: {len(row)} columns, the first row has {columns}"
                    )
                values.extend(row)
        except UnicodeDecodeError as err:
            raise ValueError(f"{where}: not a UTF-8 text file ({err})") from None
    return values, columns


def read_csv(path: Path, option: str, what: str) -> _Array:
    """The rows of numbers of a CSV file (see the module's documentation), as (rows, columns)."""
    where = f"{option}: {path}"
    try:
        try:
            scan = _Scan(path, option)
        except UnicodeDecodeError as err:
            raise ValueError(f"{where}: not a UTF-8 text file ({err})") from None
        table: _Array | None = None
        try:
            with _open(path, option) as file, warnings.catch_warnings():
                warnings.simplefilter("ignore")  # "input contained no data": said below
                table = np.loadtxt(
                    file,
                    dtype=np.float64,
                    delimiter=",",
                    comments="#",
                    quotechar='"',
                    skiprows=scan.skip,
                    ndmin=2,
                )
        except (ValueError, UnicodeDecodeError):
            table = None  # the line-by-line reader says why, or reads what numpy would not
        if table is None or (scan.header is not None and table.shape[1] != len(scan.header)):
            values, columns = _slow(path, option, scan)
            if columns == 0:
                table = np.zeros((0, 0))
            else:
                table = np.frombuffer(values, dtype=np.float64).reshape(-1, columns)
    except MemoryError:
        size = os.path.getsize(path)
        raise ValueError(
            f"{where}: not enough memory to read its {what} ({size:,} bytes of text)"
        ) from None
    if table.size == 0:
        header = f" (only the header, line {scan.header_line})" if scan.header else ""
        raise ValueError(f"{where}: no rows of {what}{header}")
    return table


def read_npy(path: Path, option: str, what: str) -> _Array:
    """The numbers of a .npy file as float64; its header checked before any data is read."""
    where = f"{option}: {path}"
    try:
        with path.open("rb") as file:
            try:
                version = np.lib.format.read_magic(file)
            except ValueError:
                raise ValueError(
                    f"{where}: not a numpy .npy file (no .npy header: a text file should be "
                    "named .csv)"
                ) from None
            try:
                if version == (1, 0):
                    dims, _, dtype = np.lib.format.read_array_header_1_0(file)
                elif version == (2, 0):
                    dims, _, dtype = np.lib.format.read_array_header_2_0(file)
                else:
                    dims, _, dtype = np.lib.format._read_array_header(file, version)  # type: ignore[attr-defined]
            except ValueError as err:
                raise ValueError(f"{where}: damaged .npy header ({err})") from None
            start = file.tell()
        size = os.path.getsize(path)
    except OSError as err:
        raise ValueError(f"{option}: cannot read {path}: {err.strerror or err}") from None
    if dtype.kind not in "iuf" or dtype.hasobject:
        raise ValueError(f"{where}: expected numbers, got dtype {dtype}")
    needed = math.prod(dims) * dtype.itemsize
    if needed > size - start:
        raise ValueError(
            f"{where}: truncated or damaged: its header describes {shape(dims)} {dtype} "
            f"({needed:,} bytes), the file holds {size - start:,}"
        )
    try:
        if needed == 0:
            raw = np.load(path, allow_pickle=False)
        else:
            raw = np.load(path, mmap_mode="r", allow_pickle=False)
        values: _Array = np.array(raw, dtype=np.float64)
    except MemoryError:
        raise ValueError(
            f"{where}: not enough memory for its {what} {shape(dims)} ({needed:,} bytes)"
        ) from None
    except (ValueError, OSError) as err:
        raise ValueError(f"{where}: not a readable .npy file ({err})") from None
    return values


def read_numbers(path: Path, option: str, what: str) -> _Array:
    """The numbers of a .csv (rows, see ``read_csv``) or .npy file, as float64."""
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return read_csv(path, option, what)
    if suffix != ".npy":
        raise ValueError(f"{option}: {path}: expected a .npy or .csv file")
    return read_npy(path, option, what)

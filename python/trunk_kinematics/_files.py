"""Files: one way to write a file, used by every writer of the package (``View.save``,
``tk.animate``, the command line's outputs; ``Robot.save`` follows the same protocol in the
core crate).

A temporary file is created exclusively (``O_CREAT | O_EXCL``: never an existing file, never
through a symbolic link) under an unpredictable name in the target's folder, written, flushed
and fsynced, given the permissions of an ordinary new file (``0o666`` less the umask), then
renamed over the target, and the folder is fsynced. On any failure (an exception, a full disk,
Ctrl-C) the temporary is removed and the old file, if any, is left as it was. Concurrent writers
to one path each write their own temporary, and each rename is atomic: the result is one of the
complete files. Errors name the target, never the temporary.

And the command line's checks of its input and output files, made before any work.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import IO

__all__ = [
    "STDOUT",
    "atomic_path",
    "atomic_write",
    "atomic_write_text",
    "check_input",
    "check_output",
    "same_file",
]


def _mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _named(err: OSError, path: Path) -> OSError:
    """``err`` about ``path`` (the target), not about the temporary file."""
    if err.errno is None:
        return OSError(f"cannot write {path}: {err}")
    return type(err)(err.errno, f"cannot write {path}: {err.strerror}")


def _sync_folder(folder: Path) -> None:
    """Flush the folder's entry of a renamed file to disk (where folders can be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A new, empty temporary file beside ``path`` (with its suffix, for writers that choose
    the format by name, such as matplotlib) that replaces ``path`` when the block succeeds; it
    is fsynced first. When the block fails, the temporary is removed and ``path`` is untouched.
    """
    target = Path(path)
    if target.name in ("", ".", ".."):
        raise IsADirectoryError(21, f"cannot write {target}: the path names no file")
    try:
        fd, name = tempfile.mkstemp(
            dir=target.parent, prefix=f".{target.name}.", suffix=target.suffix
        )
    except OSError as err:
        raise _named(err, target) from None
    os.close(fd)
    temporary = Path(name)
    try:
        yield temporary
        try:
            fd = os.open(temporary, os.O_RDWR | getattr(os, "O_NOFOLLOW", 0))
            try:
                os.fsync(fd)
                os.fchmod(fd, _mode())  # mkstemp's 0600 is for the temporary only
            finally:
                os.close(fd)
            os.replace(temporary, target)
        except OSError as err:
            raise _named(err, target) from None
        _sync_folder(target.parent)
    finally:
        with contextlib.suppress(OSError):
            temporary.unlink(missing_ok=True)


def atomic_write(path: str | os.PathLike[str], write: Callable[[IO[bytes]], object]) -> None:
    """Call ``write`` on a binary file that becomes ``path`` only once it is complete (see the
    module's documentation)."""
    target = Path(path)
    with atomic_path(target) as temporary:
        try:
            with temporary.open("r+b") as file:
                write(file)
                file.flush()
        except OSError as err:
            raise _named(err, target) from None


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """``Path(path).write_text(text, encoding="utf-8")``, atomically."""
    atomic_write(path, lambda file: file.write(text.encode("utf-8")))


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """Whether two paths name one existing file (also through a symbolic or hard link)."""
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


# The command line's checks of its files, before any work -----------------------------------

#: The ``-o`` value that means standard output.
STDOUT = "-"


def _expected(suffixes: Sequence[str]) -> str:
    return suffixes[0] if len(suffixes) == 1 else ", ".join(suffixes[:-1]) + f" or {suffixes[-1]}"


def check_input(value: str, option: str, suffixes: Sequence[str] = ()) -> Path:
    """The path of an input file, checked before any work: its extension (when ``suffixes``
    are given), that it exists, is a file and can be opened for reading."""
    path = Path(value)
    if suffixes and path.suffix.lower() not in suffixes:
        raise ValueError(f"{option}: {value}: expected a {_expected(suffixes)} file")
    if not path.exists():
        raise ValueError(f"{option}: no such file: {value}")
    if not path.is_file():
        raise ValueError(f"{option}: not a file: {value}")
    try:
        with path.open("rb"):
            pass
    except OSError as err:
        raise ValueError(f"{option}: cannot read {value}: {err.strerror or err}") from None
    return path


def check_output(
    value: str, option: str, suffixes: Sequence[str] = (), inputs: Sequence[tuple[str, str]] = ()
) -> Path:
    """The path of an output file, checked before any work: its extension (when ``suffixes``
    are given), that its folder exists and is writable, that it is not a folder, and that it is
    none of the ``inputs`` (pairs of option and value; the same file also through a symbolic
    or hard link), which writing it would destroy."""
    path = Path(value)
    if suffixes and path.suffix.lower() not in suffixes:
        raise ValueError(f"{option}: {value}: expected a {_expected(suffixes)} file name")
    folder = path.parent
    if not folder.is_dir():
        raise ValueError(f"{option}: no such folder: {folder} (for {value})")
    if path.is_dir():
        raise ValueError(f"{option}: {value} is a folder")
    for other, source in inputs:
        if source is not None and same_file(path, source):
            raise ValueError(
                f"{option}: {value} is the input of {other} ({source}): writing it would "
                "destroy it; choose another output"
            )
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{option}: folder not writable: {folder} (for {value})")
    return path

"""Files that are complete or absent: every file nlhinf writes goes through :func:`atomic_write`.

The content goes to a temporary name beside the target (``.NAME.PID.partial``),
is flushed and fsynced, and only then renamed over the target; an exception,
a full disk or Ctrl-C part-way removes the temporary file and leaves the
target as it was. A results folder's cleanup finds leftovers of a killed
process by the :data:`PARTIAL` suffix. :func:`replace_all` replaces a set of
files together: every one is staged, and only then are they renamed.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import IO

__all__ = ["PARTIAL", "atomic_write", "atomic_write_text", "replace_all", "write_new_text"]

#: The suffix of a file being written; such a file is never a result.
PARTIAL = ".partial"


def _fsync_dir(folder: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w") -> Iterator[IO]:
    """Open a temporary file for ``path``; on a clean exit it is fsynced and renamed to ``path``.

    Parameters
    ----------
    path : path-like
        The file to write; its folder must exist.
    mode : {"w", "wb"}
        Text or binary.

    Yields
    ------
    file object
        The temporary file, to write the whole content to.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}{PARTIAL}")
    try:
        # never through a link at the temporary name (a results folder's files are never links: journal.py)
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666)
        with os.fdopen(fd, mode) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` with :func:`atomic_write`."""
    with atomic_write(path) as f:
        f.write(text)


def _create_new(path: Path) -> int:
    """A file descriptor of a new file at ``path``, opened for writing: whatever stood there (a stale
    temporary, a link someone planted) is unlinked first, and the file is created exclusively without following
    a link, so nothing is ever written through one."""
    path.unlink(missing_ok=True)
    return os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666)


def write_new_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to a new file at ``path`` (:func:`_create_new`: never through a link)."""
    with os.fdopen(_create_new(Path(path)), "w") as f:
        f.write(text)


def replace_all(files: dict[Path, str]) -> None:
    """Write every ``path: text`` of ``files`` as one set: each text to its temporary file (flushed and
    fsynced) first, then every temporary renamed over its target.

    Nothing is renamed until every file is staged, so an error or Ctrl-C while staging leaves every target as
    it was (the temporary files removed); only the renames, each atomic, remain after the last write.
    """
    staged: list[tuple[Path, Path]] = []
    try:
        for path, text in files.items():
            path = Path(path)
            tmp = path.with_name(f".{path.name}.{os.getpid()}{PARTIAL}")
            staged.append((tmp, path))
            with os.fdopen(_create_new(tmp), "w") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
    except BaseException:
        for tmp, _ in staged:
            tmp.unlink(missing_ok=True)
        raise
    for tmp, path in staged:
        os.replace(tmp, path)
    for folder in {path.parent for _, path in staged}:
        _fsync_dir(folder)

"""What a sweep keeps on disk: typed run results, the append-only journal, the results folder and its lock.

A sweep's results folder holds

* ``runs.jsonl``, the **journal**: one :class:`RunResult` per line, appended
  (flushed and fsynced) by the one process that owns the folder as each run
  finishes, so that a sweep killed at any point keeps every run that finished;
  ``summary.json``, ``summary.csv`` and ``report.md`` are derived from it;
* ``runs/SCENARIO/CONTROLLER-seedNNNN.mcap``, complete recordings only: each is
  written under a unique temporary name and renamed once complete and fsynced;
* ``.nlhinf.lock``, held (``flock``) by the sweep that writes the folder, with
  its pid, so that a second sweep into the same folder fails at once.

Nothing in the folder is opened through a symbolic link (``O_NOFOLLOW``); its marker names the command that
made it (:data:`KINDS`). Every JSON written here is strict: non-finite numbers are ``null``.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import json
import os
import re
import stat
from collections.abc import Iterator
from dataclasses import dataclass
from glob import escape as glob_escape
from pathlib import Path

from ..atomic import PARTIAL
from ..codec import fields_from_plain, fields_to_plain
from ..errors import JournalError, ResultsFolderError
from ..loop.metrics import RunMetrics

__all__ = ["Job", "Journal", "ResultsFolder", "RunResult"]

#: Files at the top of a results folder that a sweep or a robustness profile writes (``--overwrite`` removes
#: these, the figures of the scenarios its journal names, and the recordings under ``runs/``; nothing else).
OUTPUTS = ("runs.jsonl", "nominal.jsonl", "summary.json", "summary.csv", "report.md", "robustness.json", "summary.md")
#: Figures a sweep or a robustness profile writes, by scenario name (``{}``): removed by ``overwrite`` for the
#: scenarios that the folder's journal and summaries name, so that a user's ``fig-errors.png`` survives.
FIGURES = ("{}-errors.png", "{}-ratios.png", "{}-sensitivity.png", "robustness-{}-*.png")
#: A recording's name under ``runs/SCENARIO/`` (:meth:`ResultsFolder.recording`).
RECORDING = re.compile(r"[^/]+-seed[0-9]{4,}\.mcap")
#: The file that marks a folder as one nlhinf created: only such a folder is written into or overwritten.
MARKER = ".nlhinf-results"
#: What made a results folder, the one line its marker holds: a folder of one kind refuses a command of another
#: (an empty marker is an earlier version's, of any kind).
KINDS = {
    "bench": "a bench's results",
    "profile": "a robustness profile",
    "bench-profile": "a bench's robustness profile",
}
#: Names in a results folder that nlhinf opens or writes: none may be a symbolic link (a link nlhinf did not make
#: could send its lock, journal or marker to a user's file, or outside the folder).
OWN_NAMES = (".nlhinf.lock", MARKER, *OUTPUTS, "verdicts.json", "runs", "robustness")


@dataclass(frozen=True)
class Job:
    """One run of a sweep: a controller on the plant of (scenario, seed)."""

    scenario: str
    controller: str
    seed: int


@dataclass
class RunResult:
    """The outcome of one run, as the journal, the summary and the analysis see it.

    Attributes
    ----------
    scenario, controller, seed
        The job.
    status : str
        ``"ok"``, ``"diverged"`` (a result: the loop ran away) or ``"error"``
        (the run raised, or its worker died).
    metrics : RunMetrics or None
        :func:`nlhinf.loop.metrics.compute_metrics` of the run (None on error): every metric per joint, and
        how the run ended; in JSON, :meth:`~nlhinf.loop.metrics.RunMetrics.to_json`'s layout (``{}`` on error).
    wall_s : float
        Wall-clock seconds of the run.
    scenario_hash, code : str
        Content hash of the scenario (:attr:`nlhinf.app.scenario_files.Scenario.content_hash`)
        and of the package (:func:`code_version`) the run was made with;
        ``--resume`` reuses a run only where both match.
    mcap : str or None
        Recording path relative to the results folder, if one was written.
    error, traceback : str
        Why a run failed (status ``"error"``).
    trace : dict or None
        Decimated time and error series of the run (``{"t": [...], "e": [[...]]}``)
        for the report's plots, kept for one seed per scenario.
    messages, mcap_sha256 : int or str, or None
        Messages in the recording (``mcap``) and the SHA-256 of its bytes:
        ``--resume`` reuses a recorded run only if its file still has both.
    """

    scenario: str
    controller: str
    seed: int
    status: str
    metrics: RunMetrics | None = None
    wall_s: float = 0.0
    scenario_hash: str = ""
    code: str = ""
    mcap: str | None = None
    error: str = ""
    traceback: str = ""
    trace: dict | None = None
    messages: int | None = None
    mcap_sha256: str | None = None

    @property
    def job(self) -> Job:
        return Job(self.scenario, self.controller, self.seed)

    @property
    def finished(self) -> bool:
        """A run that produced its metrics (diverged runs included)."""
        return self.status in ("ok", "diverged")

    @property
    def diverged(self) -> bool:
        """A finished run that ran away (:attr:`nlhinf.loop.parts.Tape.diverged`)."""
        return self.status == "diverged"

    def to_json(self) -> dict:
        """The journal's and summary's row (:func:`nlhinf.codec.fields_to_plain`; no metrics are ``{}``)."""
        row = fields_to_plain(self)
        if self.metrics is None:
            row["metrics"] = {}
        return row

    @classmethod
    def from_json(cls, data: dict) -> RunResult:
        """:meth:`to_json`'s row read back, every field checked against its type (fields it does not know left
        out; :func:`nlhinf.codec.fields_from_plain`).

        Raises
        ------
        TypeError
            If a field is not of its type, or the metrics not a metrics record's layout.
        """
        if isinstance(data, dict) and data.get("metrics") == {}:
            data = {**data, "metrics": None}
        return fields_from_plain(data, cls, "run")


class Journal:
    """The append-only ``runs.jsonl`` of a results folder.

    Each line is one :class:`RunResult` with a ``checksum`` field, the SHA-256
    of the row's canonical JSON without it (:func:`row_checksum`): a line that
    was cut short, or edited by hand, fails it and is ignored, so the run is
    redone. Appending first drops a torn last line (a crash or a full disk cut
    it), so that the next row starts a line of its own.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd: int | None = None

    def append(self, result: RunResult) -> None:
        """Append one result and make it durable before returning.

        Raises
        ------
        JournalError
            If the line cannot be written (a full disk, a file size limit): the
            journal is cut back to its last complete line first.
        """
        row = result.to_json()
        row["checksum"] = row_checksum(row)
        data = (json.dumps(row, allow_nan=False) + "\n").encode()
        try:
            if self._fd is None:
                self._fd = open_no_link(self.path, os.O_RDWR | os.O_CREAT | os.O_APPEND)
                self._mend()
            size = os.fstat(self._fd).st_size
            try:
                self._write(data)
                os.fsync(self._fd)
            except OSError:
                with contextlib.suppress(OSError):
                    os.ftruncate(self._fd, size)  # no torn line left behind
                raise
        except OSError as exc:
            raise JournalError(f"cannot write the journal {self.path}: {exc.strerror or exc}") from None

    def _write(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            view = view[os.write(self._fd, view) :]

    def _mend(self) -> None:
        """End the journal at a line boundary: a torn last line is removed, a whole one without its newline
        gets it (a crash can stop a write anywhere)."""
        size = os.fstat(self._fd).st_size
        if size == 0 or os.pread(self._fd, 1, size - 1) == b"\n":
            return
        start = size
        while start > 0:  # back to the byte after the last newline, a block at a time
            block = os.pread(self._fd, min(start, 1 << 16), start - min(start, 1 << 16))
            cut = block.rfind(b"\n")
            if cut >= 0:
                start -= len(block) - cut - 1
                break
            start -= len(block)
        if _parse(os.pread(self._fd, size - start, start)) is not None:
            os.write(self._fd, b"\n")
        else:
            os.ftruncate(self._fd, start)
        os.fsync(self._fd)

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def read(self) -> dict[Job, RunResult]:
        """The last valid result of every job in the journal (a torn or altered line is skipped)."""
        out: dict[Job, RunResult] = {}
        if not _regular(self.path) and not self.path.is_symlink():
            return out
        with os.fdopen(open_no_link(self.path, os.O_RDONLY), "rb") as f:
            for line in f:
                r = _parse(line)
                if r is not None:
                    out[r.job] = r
        return out


def _link_refused(path: Path) -> ResultsFolderError:
    return ResultsFolderError(
        f"{path} is a symbolic link: nlhinf never opens a link in a results folder (remove it, or give another --out)"
    )


def open_no_link(path: Path, flags: int) -> int:
    """``os.open`` that never follows a symbolic link at ``path`` (``O_NOFOLLOW``, even where one appears after
    the folder's check); ResultsFolderError for a link, other OSErrors as they are."""
    try:
        return os.open(path, flags | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise _link_refused(path) from None
        raise


def _regular(path: Path) -> bool:
    """A regular file at ``path`` itself (a link to one is not)."""
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _refuse_links(folder: Path) -> None:
    """Raise ResultsFolderError if a name nlhinf opens in ``folder`` (:data:`OWN_NAMES`, a scenario's folder under
    ``runs/``) is a symbolic link."""
    for name in OWN_NAMES:
        if (folder / name).is_symlink():
            raise _link_refused(folder / name)
    runs = folder / "runs"
    for p in sorted(runs.iterdir()) if runs.is_dir() else ():
        if p.is_symlink():
            raise _link_refused(p)


def made_by(folder: Path) -> str | None:
    """What the folder's marker says made it (:data:`KINDS`; "" for an earlier version's empty marker), or None
    without a marker."""
    try:
        fd = open_no_link(folder / MARKER, os.O_RDONLY | os.O_NONBLOCK)  # a FIFO there would block the open
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise ResultsFolderError(f"cannot read {folder / MARKER}: {exc.strerror}") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ResultsFolderError(f"cannot read {folder / MARKER}: not a regular file")
        return os.read(fd, 64).decode(errors="replace").strip()
    except OSError as exc:  # a folder of that name, say
        raise ResultsFolderError(f"cannot read {folder / MARKER}: {exc.strerror}") from None
    finally:
        os.close(fd)


def _holds_journal(folder: Path) -> bool:
    """Whether ``folder`` holds an nlhinf journal (a row among its first lines passes its checksum): a folder
    that lost its marker but holds one is still nlhinf's."""
    path = folder / "runs.jsonl"
    if not _regular(path):
        return False
    with contextlib.suppress(OSError), os.fdopen(open_no_link(path, os.O_RDONLY), "rb") as f:
        return any(_parse(f.readline(1 << 23)) is not None for _ in range(16))  # a row: kB (with its trace, more)
    return False


def _try_lock(fd: int) -> bool:
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return False
    return True


def _holder(fd: int) -> str:
    return os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"


def _check_free(lock: Path, folder: Path) -> None:
    """Refuse a folder whose lock another live sweep holds (tried and let go at once)."""
    try:
        fd = open_no_link(lock, os.O_RDONLY)
    except OSError:
        return
    try:
        if not _try_lock(fd):
            raise ResultsFolderError(f"results folder {folder} is in use by another sweep (pid {_holder(fd)})")
        fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


def _clear_outputs(folder: Path) -> None:
    """Remove what a sweep or profile wrote at the top of ``folder`` and its recordings (nothing else)."""
    names = _scenario_names(folder)
    for pattern in [p.format(glob_escape(n)) for n in names for p in FIGURES]:
        for png in folder.glob(pattern):
            if png.is_file() and not png.is_symlink():
                png.unlink()
    for name in OUTPUTS:
        p = folder / name
        if p.is_file() or p.is_symlink():
            p.unlink()
    runs = folder / "runs"
    if runs.is_dir() and not runs.is_symlink():
        for sub in [p for p in runs.iterdir() if p.is_dir() and not p.is_symlink()]:
            for f in sub.iterdir():
                if f.is_file() and (RECORDING.fullmatch(f.name) or f.name.endswith(PARTIAL)):
                    f.unlink()
            with contextlib.suppress(OSError):
                sub.rmdir()
        with contextlib.suppress(OSError):
            runs.rmdir()


def _is_ours(folder: Path) -> bool:
    """Whether nlhinf may write into ``folder``: absent or empty, marked (:data:`MARKER`, or the lock of a
    folder an earlier version made), or holding only such folders (``R/robustness`` above its profiles)."""
    if not folder.exists():
        return True
    if folder.is_symlink() or not folder.is_dir():
        return False
    if _regular(folder / MARKER) or _regular(folder / ResultsFolder.LOCK) or _holds_journal(folder):
        return True
    return all(p.is_dir() and not p.is_symlink() and _is_ours(p) for p in folder.iterdir())


def _resolved(folder: Path) -> Path:
    """``folder``, or where it points if it is itself a symbolic link (resolved once: the user named it);
    ResultsFolderError for a link to nothing (nlhinf would create a folder elsewhere than the name says)."""
    if not folder.is_symlink():
        return folder
    target = Path(os.path.realpath(folder))
    if not target.exists():
        raise ResultsFolderError(
            f"output directory {folder} is a symbolic link to {target}, which does not exist: "
            "create that folder or give another --out"
        )
    return target


def _refuse_kind(folder: Path, kind: str) -> None:
    """Raise ResultsFolderError if ``folder``'s marker says another kind of command made it (:data:`KINDS`)."""
    made = made_by(folder)
    if made == "":  # an earlier version's empty marker: what it holds says which command wrote it
        made = (
            "bench" if _regular(folder / "summary.json") else "profile" if _regular(folder / "robustness.json") else ""
        )
        if made == "profile" and kind == "bench-profile":
            made = kind  # a bench's profile holds the same files as a separate one
    if made and made != kind:
        hint = f" (robustness --out {folder / 'robustness'})" if made == "bench" and kind == "profile" else ""
        raise ResultsFolderError(
            f"results folder {folder} holds {KINDS.get(made, repr(made))}, not {KINDS.get(kind, kind)}: "
            f"give it a folder of its own{hint}"
        )


def _scenario_names(folder: Path) -> set[str]:
    """The scenarios a results folder's journal and summaries name (whose figures ``overwrite`` removes)."""
    names = {job.scenario for job in Journal(folder / "runs.jsonl").read()}
    for name, key in (("summary.json", "seeds"), ("robustness.json", "scenario")):
        with contextlib.suppress(OSError, ValueError, TypeError, AttributeError):
            with os.fdopen(open_no_link(folder / name, os.O_RDONLY), "rb") as f:  # never a link's target
                value = json.loads(f.read()).get(key)
            names.update(value if isinstance(value, dict) else [value] if isinstance(value, str) else [])
    return {n for n in names if isinstance(n, str) and n and "/" not in n}


def _nested(folder: Path) -> list[Path]:
    """The results folders under ``folder`` that its overwrite clears: the bench's profiles ``robustness/NAME``
    (a profile made by ``robustness --out`` is left where it is, at ``robustness/`` or in it).

    Raises
    ------
    ResultsFolderError
        If ``runs/`` or ``robustness/`` (or a folder in it) is a symbolic link: an overwrite never follows one.
    """
    found = []
    for name in ("runs", "robustness"):
        p = folder / name
        if p.is_symlink():
            raise ResultsFolderError(f"{p} is a symbolic link: --overwrite does not follow it (remove the link)")
    rob = folder / "robustness"
    # robustness/ itself, if marked, is a profile of its own (robustness --out R/robustness): not the bench's
    for p in sorted(rob.iterdir()) if rob.is_dir() else ():
        if p.is_symlink() and p.is_dir():
            raise ResultsFolderError(f"{p} is a symbolic link: --overwrite does not follow it (remove the link)")
        if p.is_dir() and _is_ours(p) and made_by(p) not in ("bench", "profile"):  # the bench's profiles
            found.append(p)
    return found


def row_checksum(row: dict) -> str:
    """SHA-256 of a journal row's canonical JSON (sorted keys, no spaces), its ``checksum`` field left out."""
    body = {k: v for k, v in row.items() if k != "checksum"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False).encode()).hexdigest()


def _parse(line: bytes) -> RunResult | None:
    """The result a journal line holds, or None if it is torn, not a row, or fails its checksum."""
    try:
        row = json.loads(line)
        if not isinstance(row, dict) or row.get("checksum") != row_checksum(row):
            return None
        return RunResult.from_json(row)  # every field checked against its type, else TypeError
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError, TypeError, KeyError, ValueError):
        return None


class ResultsFolder:
    """A results folder owned by this process for the time of a sweep (module docstring).

    nlhinf writes only into a folder it created: absent or empty, it is
    created and marked (:data:`MARKER`); a non-empty folder without the mark
    is refused, whatever the mode. ``overwrite`` removes only what a sweep or
    a profile writes (:data:`OUTPUTS`, the recordings under ``runs/``, the
    figures of the scenarios the folder names, and the same in the profiles
    under ``robustness/``), after checking that no other sweep holds one of
    those folders; a file of the user's among them stays where it is.

    Parameters
    ----------
    path : path-like
    mode : str
        ``"new"`` (refuse a folder that already holds a sweep), ``"resume"``
        (continue the sweep in it) or ``"overwrite"`` (remove its outputs first).
    kind : str
        What writes the folder (:data:`KINDS`), kept in its marker: a folder
        one kind made refuses another (a profile never resumes into a bench's
        folder), and a bench's overwrite leaves a profile of its own in
        ``robustness/``.

    Raises
    ------
    ResultsFolderError
        If the path is empty, the folder cannot be written, is not nlhinf's
        or another kind's, holds a symbolic link where nlhinf writes
        (:data:`OWN_NAMES`), is locked by another live sweep (or, to
        overwrite, a nested one is), or already holds a sweep and ``mode``
        is ``"new"``.
    """

    LOCK = ".nlhinf.lock"

    def __init__(self, path: str | os.PathLike, mode: str = "new", kind: str = "bench") -> None:
        self.path, self.kind, self._opened = self.check(path, mode, kind=kind), kind, False
        created = not self.path.exists()
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            self._lock = open_no_link(self.path / self.LOCK, os.O_RDWR | os.O_CREAT)
        except OSError as exc:
            if created:  # nothing left behind: a folder it made but cannot write in goes again
                with contextlib.suppress(OSError):
                    self.path.rmdir()
            raise ResultsFolderError(f"cannot write to output directory {self.path}: {exc.strerror}") from None
        if not _try_lock(self._lock):
            holder = _holder(self._lock)
            os.close(self._lock)
            raise ResultsFolderError(f"results folder {self.path} is in use by another sweep (pid {holder})") from None
        self.journal = Journal(self.path / "runs.jsonl")
        #: the nominal-plant runs' journal (``run_sweep(nominal=...)``): apart, since a nominal run's job is
        #: the scenario's own seed 0 (its plant is the variant's); redone on resume, its last row counting
        self.nominal_journal = Journal(self.path / "nominal.jsonl")
        try:
            os.ftruncate(self._lock, 0)
            os.pwrite(self._lock, f"{os.getpid()}\n".encode(), 0)
            self.check(self.path, mode, held=True, kind=kind)  # again, under the lock: ours alone from here on
            self._mark()
            if mode == "overwrite":
                self._clear()
        except OSError as exc:  # a folder that turned read-only, a full disk: one line, the lock let go
            self.release()
            raise ResultsFolderError(f"cannot write to output directory {self.path}: {exc.strerror}") from None
        except BaseException:
            self.release()
            raise
        self._opened = True
        self.remove_partials()

    def _mark(self) -> None:
        """Write the marker with the folder's kind, unless it holds it already (or an earlier version's empty one
        whose kind it now learns)."""
        if made_by(self.path) == self.kind:
            return
        fd = open_no_link(self.path / MARKER, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        try:
            os.write(fd, f"{self.kind}\n".encode())
        finally:
            os.close(fd)

    @classmethod
    def check(cls, path: str | os.PathLike, mode: str = "new", *, held: bool = False, kind: str = "bench") -> Path:
        """Refuse, creating and removing nothing, what the constructor would refuse; the folder's path.

        Called before a sweep's other input is validated, and again by the
        constructor once it holds the folder's lock (``held``). A ``path``
        that is itself a symbolic link is resolved, once, to the folder it
        names (the user gave it); no link inside the folder is followed.
        """
        if not str(path):
            raise ResultsFolderError("the output directory is an empty string: name a folder (--out results)")
        folder = _resolved(Path(path))
        if folder.exists() and not folder.is_dir():
            raise ResultsFolderError(f"output directory {folder} is not a directory")
        if not _is_ours(folder):
            raise ResultsFolderError(
                f"output directory {folder} is not empty and was not made by nlhinf (no {MARKER}, no nlhinf journal): "
                f"give another --out, or, if nlhinf made it and lost its marker, create the empty file "
                f"{folder / MARKER} and rerun with --overwrite (it removes only what nlhinf writes)"
            )
        if folder.is_dir():
            _refuse_links(folder)
            _refuse_kind(folder, kind)
            lock = folder / cls.LOCK
            if _regular(lock) and not held:
                _check_free(lock, folder)
            if mode == "new" and any((folder / name).exists() for name in ("runs.jsonl", "summary.json")):
                raise ResultsFolderError(
                    f"results folder {folder} already holds a sweep: --resume continues it, --overwrite replaces it"
                )
            if mode == "overwrite":
                for nested in _nested(folder):
                    if _regular(nested / cls.LOCK):
                        _check_free(nested / cls.LOCK, nested)
        return folder

    def _clear(self) -> None:
        """Remove the outputs of the folder and of its nested profiles, each one's lock held meanwhile."""
        nested = _nested(self.path)
        locks = []
        try:
            for folder in nested:
                lock = folder / self.LOCK
                if _regular(lock):
                    fd = open_no_link(lock, os.O_RDWR)
                    locks.append(fd)
                    if not _try_lock(fd):
                        raise ResultsFolderError(
                            f"results folder {folder} is in use by another sweep (pid {_holder(fd)})"
                        )
            for folder in reversed(nested):  # the profiles first, then robustness/ itself
                _clear_outputs(folder)
                for name in (self.LOCK, MARKER):
                    (folder / name).unlink(missing_ok=True)
                with contextlib.suppress(OSError):
                    folder.rmdir()  # only if empty: a user's file keeps its folder
            with contextlib.suppress(OSError):
                (self.path / "robustness").rmdir()
            _clear_outputs(self.path)
        finally:
            for fd in locks:
                os.close(fd)

    def remove_partials(self) -> int:
        """Delete the temporary files that dead processes left (we hold the lock: nobody else writes here)."""
        n = 0
        for p in self._walk():
            if p.name.endswith(PARTIAL):
                with contextlib.suppress(OSError):
                    p.unlink()
                    n += 1
        return n

    def _walk(self) -> Iterator[Path]:
        yield from self.path.glob(f"*{PARTIAL}")
        yield from self.path.glob(f".*{PARTIAL}")
        runs = self.path / "runs"
        if runs.is_dir() and not runs.is_symlink():
            yield from runs.rglob(f"*{PARTIAL}")

    def recording(self, job: Job) -> Path:
        """Final path of a job's recording."""
        return self.path / "runs" / job.scenario / f"{job.controller}-seed{job.seed:04d}.mcap"

    def recording_folder(self, scenario: str) -> Path:
        """``runs/SCENARIO``, made where absent; ResultsFolderError if it or ``runs`` is a symbolic link (one
        made since the folder's check: the workers would write their recordings through it)."""
        folder = self.path
        for name in ("runs", scenario):
            folder = folder / name
            if folder.is_symlink():
                raise _link_refused(folder)
            folder.mkdir(exist_ok=True)
        return folder

    def release(self) -> None:
        """Let go of the folder; first remove the temporary files a cut write left (an interrupted figure,
        say), while the lock still keeps every other writer out."""
        self.journal.close()
        self.nominal_journal.close()
        if self._opened and self._lock is not None:
            with contextlib.suppress(OSError):
                self.remove_partials()
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None

    def __enter__(self) -> ResultsFolder:
        return self

    def __exit__(self, *exc) -> None:
        self.release()

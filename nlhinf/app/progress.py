"""A command that works in silence says so: a line on stderr after :data:`FIRST_S` seconds without output there.

:func:`heartbeat` wraps ``sys.stderr`` for the time of a command so that it
knows when anything (a warning, the sweep's progress bar) was last written; a
daemon thread prints ``nlhinf: COMMAND: PHASE (N s)`` once the stream has been
quiet for :data:`FIRST_S` seconds, then after every :data:`EVERY_S` seconds of
quiet. Only a command-line process has one (``main()`` without arguments).
:func:`phase` names what the command is doing (``designing and checking
two_link``). Nothing is printed for a command that ends, or keeps talking, sooner.
"""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from collections.abc import Iterator
from typing import Any

__all__ = ["EVERY_S", "FIRST_S", "heartbeat", "phase", "tick"]

#: Seconds of quiet on stderr before the first line (issue 31: a progress line within two seconds) ...
FIRST_S = 1.5
#: ... and between the later ones: twice the sweep's bar's interval in a log
#: (:data:`nlhinf.sweep.bench.LOG_EVERY_S`), so that a bar that is alive silences it (at 30 s the two alternated).
EVERY_S = 60.0


class _Watched:
    """``sys.stderr`` as it was, noting when it was last written to (everything else passes through)."""

    def __init__(self, stream: Any, command: str) -> None:
        self._stream, self.command, self.phase = stream, command, "working"
        self.started = self.last = time.monotonic()
        self.lines = 0

    def write(self, text: str) -> int:
        self.last = time.monotonic()
        return self._stream.write(text)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


_current: _Watched | None = None


def phase(text: str) -> None:
    """Name what the running command does now (the heartbeat's text); nothing outside :func:`heartbeat`."""
    if _current is not None:
        _current.phase = text


def tick(watched: Any, now: float, wait: float) -> float:
    """One look of the heartbeat at ``now`` (s, the monotonic clock): a line if stderr has been quiet for
    ``wait`` seconds; the quiet the next line waits for (:data:`EVERY_S` once one was printed). A function of
    the times it is given, so that its rule is tested without a clock."""
    if now - watched.last < wait:
        return wait
    with contextlib.suppress(Exception):  # a closed pipe: the command learns it on its own writes
        watched.write(f"nlhinf: {watched.command}: {watched.phase} ({now - watched.started:.0f} s)\n")
        watched.flush()
    watched.lines += 1
    return EVERY_S  # the first line said it is alive; later ones only in a long quiet


def _beat(watched: _Watched, stop: threading.Event) -> None:
    wait = FIRST_S
    while not stop.wait(0.1):
        wait = tick(watched, time.monotonic(), wait)


@contextlib.contextmanager
def heartbeat(command: str, enabled: bool = True) -> Iterator[None]:
    """Watch stderr for the time of the block (module docstring); ``enabled`` False does nothing."""
    global _current
    if not enabled:
        yield
        return
    watched, stop = _Watched(sys.stderr, command), threading.Event()
    thread = threading.Thread(target=_beat, args=(watched, stop), daemon=True, name="nlhinf-heartbeat")
    previous, sys.stderr, _current = sys.stderr, watched, watched
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()
        sys.stderr, _current = previous, None

"""The process's stop request: a Ctrl-C or SIGTERM noted where no raise can lose it.

A signal handler that only raises KeyboardInterrupt can be lost: Python runs
the handler in whatever frame the main thread is executing, and a raise inside
a finaliser (``__del__``, a weakref callback) or a callback called from C is
printed as "ignored" and dropped, so the command runs on. Every handler of the
package therefore calls :func:`request` before it raises, and the places that
start work (the sweep's loop, the design of each scenario) read it.
Imports nothing of the package.
"""

from __future__ import annotations

__all__ = ["check", "clear", "request", "requested"]

_requested = False


def request() -> None:
    """Note that a Ctrl-C or SIGTERM asked this process to stop."""
    global _requested
    _requested = True


def requested() -> bool:
    """Whether a stop was asked for since the last :func:`clear`."""
    return _requested


def clear() -> None:
    """Forget a stop request (the command line's ``main`` does, as it starts and as it ends)."""
    global _requested
    _requested = False


def check() -> None:
    """Raise the KeyboardInterrupt a stop asked for, if one was (the note is then delivered, and forgotten)."""
    if _requested:
        clear()
        raise KeyboardInterrupt

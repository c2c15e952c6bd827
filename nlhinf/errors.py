"""Every error class of nlhinf, in one module that imports nothing of the package.

Each is raised with a one-line message naming the problem; the command line
catches them (:data:`USER_ERRORS`) and prints the line with a non-zero exit.
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "ModelError",
    "ScenarioError",
    "ClaimsError",
    "SynthesisError",
    "DesignError",
    "RuleError",
    "PluginError",
    "ResultsFolderError",
    "JournalError",
    "WorkerDied",
    "SchedulerError",
    "RecordingError",
    "EmptyRecording",
    "BaselineError",
    "USER_ERRORS",
]


class ModelError(ValueError):
    """A robot card or MJCF that does not match what the code expects."""


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message is one line naming the problem."""


class ClaimsError(ScenarioError):
    """A claims file (``benchmarks/claims/paper.toml``) that breaks its header's rules; one line naming the first.

    A kind of :class:`ScenarioError`: the claims are data beside the scenarios, refused as they are.
    """


class SynthesisError(ValueError):
    """A weight set that the synthesis cannot accept; the message names the failed condition."""


class DesignError(ValueError):
    """A controller that cannot be designed for a scenario; the message says why."""


class RuleError(ValueError):
    """No value in a design rule's search range meets its target.

    Attributes
    ----------
    lo, hi : float
        The search range.
    best : float
        The tested value whose margin came closest to the target.
    margin : float
        Its margin (negative: the target is a margin of at least zero).
    """

    def __init__(self, lo: float, hi: float, best: float, margin: float) -> None:
        self.lo, self.hi, self.best, self.margin = lo, hi, best, margin
        super().__init__(
            f"no value in [{lo:g}, {hi:g}] meets the target; the best found is {best:g} (margin {margin:.3g})"
        )


class PluginError(ValueError):
    """A controller given by path, module or entry point that cannot be loaded; the message says why."""


class ResultsFolderError(ValueError):
    """A results folder that cannot be used as asked (in use, already holding a sweep, not writable)."""


class JournalError(ResultsFolderError):
    """The journal cannot be written (the disk is full, say); the message is one line."""


class WorkerDied(RuntimeError):
    """The worker running a job died (killed, segfault, os._exit) before returning its result."""


class SchedulerError(ValueError):
    """A ``--scheduler`` address that is not one, or where no Dask scheduler answers."""


class RecordingError(ValueError):
    """A file that is not an nlhinf MCAP recording, or a results folder without the asked-for runs."""


class EmptyRecording(RecordingError):
    """An nlhinf recording without samples: its run diverged at t = 0 (``meta`` holds its description)."""

    def __init__(self, path: Path, why: str, meta: dict) -> None:
        super().__init__(f"{path} holds no joint states ({why})")
        self.path, self.why, self.meta = path, why, meta


class BaselineError(ValueError):
    """A baseline file that cannot be read or does not have the expected structure."""


#: The errors a user's input or environment causes: one line on stderr, exit status 2.
USER_ERRORS = (
    ModelError,
    ScenarioError,
    ClaimsError,
    SynthesisError,
    DesignError,
    RuleError,
    PluginError,
    ResultsFolderError,
    JournalError,
    SchedulerError,
    RecordingError,
    BaselineError,
)

"""nlhinf: MuJoCo physics-in-the-loop benchmark of nonlinear H-infinity robot controllers.

The controllers are those of Ortega, Vargas, Vivas and Rubio (2005), J. Robotic Systems 22(8).

The Python API in one screen::

    import nlhinf
    scenario = nlhinf.load_scenario("two_link")          # or a path to a TOML file
    design = nlhinf.make_design(scenario)                # the controllers' design: nominal model only
    tape = nlhinf.simulate(scenario=scenario, controller="nlpid", seed=0, design=design)
    metrics = nlhinf.compute_metrics(tape)
    tapes = nlhinf.simulate_batch(scenario=scenario, runs=[("pid", 0), ("nlpid", 0)], design=design)  # lockstep

A new controller subclasses :class:`Controller` (its docstring states the protocol) and is registered
with :func:`register` or loaded by :func:`resolve_controller`: ``docs/architecture.md``, extension points.
"""

# ruff: noqa: E402 (the SIGTERM handler goes in before the API's imports)
import os as _os
import signal as _signal
import sys as _sys


def _early_sigterm(signum, frame) -> None:
    """SIGTERM before the command line's own handler is in place (the imports below take seconds on a loaded
    machine): the same line and status as later (``nlhinf.app.cli.main``); nothing is written yet to lose."""
    _os.write(2, b"nlhinf: interrupted\n")
    _os._exit(130)


def _is_command_line() -> bool:
    """Whether this process is ``python -m nlhinf`` or the ``nlhinf`` script, not a program importing the package."""
    argv = list(getattr(_sys, "orig_argv", ()))  # the interpreter's own: a spawned worker's is its -c line
    if "-m" in argv and argv[argv.index("-m") + 1 :][:1] == ["nlhinf"]:
        return True
    return len(argv) > 1 and _os.path.basename(argv[1]) == "nlhinf"


# first, before the heavy imports: a SIGTERM in the first seconds is then one line and 130, not a silent -15
if _is_command_line() and _signal.getsignal(_signal.SIGTERM) == _signal.SIG_DFL:
    _signal.signal(_signal.SIGTERM, _early_sigterm)

from ._version import __version__
from .app.scenario_files import load_scenario
from .control.controllers import NLPD, NLPID, RNLPID, LinearPID
from .control.design import Design
from .control.protocol import Controller
from .control.registry import CONTROLLERS, register, resolve_controller
from .design.checked import make_design, prepare
from .errors import ScenarioError
from .loop.batch import simulate_batch
from .loop.metrics import compute_metrics
from .loop.parts import Tape
from .loop.sim import simulate
from .model.dynamics import NominalModel
from .model.scenario import Scenario
from .sweep.journal import RunResult

#: The package's layers, lowest first: a module imports only from its own layer and those before it
#: (``tests/test_layers.py`` checks every import against this order and the folders).
LAYERS = ("model", "control", "design", "loop", "sweep", "analysis", "app")

__all__ = [
    "CONTROLLERS",
    "LAYERS",
    "NLPD",
    "NLPID",
    "RNLPID",
    "Controller",
    "Design",
    "LinearPID",
    "NominalModel",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "Tape",
    "compute_metrics",
    "load_scenario",
    "make_design",
    "prepare",
    "register",
    "resolve_controller",
    "simulate",
    "simulate_batch",
    "__version__",
]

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

from ._version import __version__
from .control.controllers import (
    CONTROLLERS,
    NLPD,
    NLPID,
    RNLPID,
    Controller,
    Design,
    LinearPID,
    register,
    resolve_controller,
)
from .design.checked import make_design, prepare
from .errors import ScenarioError
from .io.scenario_files import load_scenario
from .loop.batch import simulate_batch
from .loop.metrics import compute_metrics
from .loop.sim import Tape, simulate
from .model.dynamics import NominalModel
from .model.scenario import Scenario
from .sweep.journal import RunResult

#: The package's layers, lowest first: a module imports only from its own layer and those before it
#: (``tests/test_layers.py`` checks every import against this order and the folders).
LAYERS = ("model", "control", "design", "loop", "sweep", "analysis", "io")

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

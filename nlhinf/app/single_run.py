"""One controller on one perturbed plant as a library call: :func:`run_one` (what ``python -m nlhinf run`` runs).

:class:`RunOptions` holds what the command's options mean; :func:`run_one` designs and checks the scenario
for that controller, checks the seed's boundary layer where the controller has one, runs it
(:func:`nlhinf.loop.sim.simulate`) and returns :class:`SingleRun`: the design, the prediction, the tape and
its metrics, and :meth:`SingleRun.record`, the object ``run --json`` prints. A plugin's bug (it raised, or
returned what the loop refuses, or a non-finite torque from a finite state) is a one-line
:class:`~nlhinf.errors.PluginError` naming the plugin and where it raised. It prints nothing: ``note`` gets the
stability warnings (the command's stderr). In the application layer, beside :mod:`nlhinf.app.pipeline`, whose
warnings it reports; no run folder's hash covers it (:data:`nlhinf.model.data.RUN_FOLDERS`).
"""

from __future__ import annotations

import dataclasses
import inspect
import traceback
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from .._version import __version__
from ..control.controllers import BUILTIN
from ..control.registry import CONTROLLERS, resolve_controller
from ..errors import PluginError
from ..loop.metrics import RunMetrics, compute_metrics
from .pipeline import stability_warnings
from .progress import phase

if TYPE_CHECKING:
    from ..control.controllers import Design
    from ..design.stability import Prediction
    from ..loop.tape import Tape
    from ..model.scenario import Scenario

__all__ = ["RunOptions", "SingleRun", "plugin_failure", "run_one"]


@dataclasses.dataclass(frozen=True)
class RunOptions:
    """What ``run``'s options mean (``python -m nlhinf run --help``).

    Parameters
    ----------
    controller : str
        A registry name, an installed plugin, or a plugin as ``PATH.py:Class`` or ``module:Class`` (loaded and
        registered by :func:`run_one`).
    seed : int
        Seed of the plant's parameter draw (0 .. 2**63 - 1).
    """

    controller: str
    seed: int = 0


@dataclasses.dataclass(frozen=True)
class SingleRun:
    """What :func:`run_one` ran and measured.

    Attributes
    ----------
    scenario : Scenario
        The scenario run.
    controller : str
        The controller's registry name (a plugin spec resolved).
    seed : int
        Seed of the plant's parameter draw.
    design : Design
        The controllers' design for the scenario (its bounds: :attr:`Design.bounds`).
    prediction : Prediction
        The sampled-data prediction of the scenario for this controller.
    tape : Tape
        The run: its samples over time, ``(steps, joints)``, and how it ended (``tape.diverged``).
    metrics : RunMetrics
        :func:`nlhinf.loop.metrics.compute_metrics` of the tape: each metric per joint (its unit the
        metric's: rad, rad/s, N m, s) and how the run ended.
    warnings : tuple of str
        The stability warnings concerning the controller (``nlhinf: warning: ...`` lines), given to ``note``
        before the run.
    """

    scenario: Scenario
    controller: str
    seed: int
    design: Design
    prediction: Prediction
    tape: Tape
    metrics: RunMetrics
    warnings: tuple[str, ...] = ()

    def record(self) -> dict[str, object]:
        """The run's description as ``run --json`` prints it (before :func:`nlhinf.sweep.journal.strict_json`):
        scenario, controller, seed, rate (Hz) and physics step (s), the plant's parameters and factors, the
        weights (each matrix as nested lists, ``gamma`` "inf" when infinite), epsilon, the bounds, the predicted
        spectral radius, the metrics and the package's version."""
        sc = self.scenario
        return {
            "scenario": sc.name,
            "controller": self.controller,
            "seed": self.seed,
            "control_rate_hz": sc.timing.control_rate,
            "physics_timestep_s": sc.timing.physics_timestep,
            "plant_parameters": self.tape.plant_parameters,
            "plant_factors": self.tape.plant_factors,
            "weights": _weights_dict(sc),
            "epsilon": sc.robust.epsilon,
            "bounds": self.design.bounds.as_dict(),
            "predicted_spectral_radius": self.prediction.radius.get(self.controller),
            "metrics": self.metrics.to_json(),
            "version": __version__,
        }


def _weights_dict(scenario: Scenario) -> dict[str, object]:
    """The scenario's weight matrices as nested lists, ``gamma`` as "inf" when infinite (JSON has no inf)."""
    w = scenario.weights
    out: dict[str, object] = {
        k: getattr(w, k).tolist() for k in ("Q1", "Q2", "Q3", "R", "Q12", "Q13", "Q23", "S1", "S2", "S3")
    }
    out["gamma"] = w.gamma if np.isfinite(w.gamma) else "inf"
    return out


def run_one(scenario: Scenario, options: RunOptions, *, note: Callable[[str], object] | None = None) -> SingleRun:
    """Design, check and run ``options.controller`` on the plant of ``(scenario, options.seed)``.

    Parameters
    ----------
    scenario : Scenario
        The scenario to run (its whole duration).
    options : RunOptions
        The controller and the seed.
    note : callable, optional
        Receives each stability warning (a line) before the run starts.

    Returns
    -------
    SingleRun
        The design, the prediction, the tape and its metrics.

    Raises
    ------
    ScenarioError, SynthesisError
        If the scenario cannot be designed for the controller or is refused by its stability policy.
    PluginError
        If the controller is unknown or cannot be loaded, or a plugin raised in its run, returned what the
        loop refuses or a non-finite torque from a finite state.
    """
    from ..design.checked import prepare

    controller = resolve_controller(options.controller)
    phase(f"designing and checking {scenario.name} ({scenario.robot.n} joints)")
    design, prediction = prepare(scenario, (controller,))
    layer = None
    if CONTROLLERS[controller].boundary_layer:
        from ..design.boundary_layer import visited_layer
        from ..model.plant import draw_factors

        plant = draw_factors(scenario.uncertainty.parameters, scenario.uncertainty.fraction, options.seed)
        (verdict,) = visited_layer(scenario, design, [plant], controller=controller)
        layer = {options.seed: verdict}
    warnings = tuple(stability_warnings(scenario, prediction, (controller,), layer))
    for line in warnings if note is not None else ():
        note(line)
    tape = _simulate(scenario, controller, options.seed, design)
    return SingleRun(scenario, controller, options.seed, design, prediction, tape, compute_metrics(tape), warnings)


def _simulate(scenario: Scenario, controller: str, seed: int, design: Design) -> Tape:
    """The run; a plugin's failure is one PluginError line (a built-in's is a bug, raised as it is)."""
    from ..loop.sim import simulate

    phase(f"running {controller} on {scenario.name}, seed {seed} ({scenario.timing.steps} control periods)")
    try:
        tape = simulate(scenario=scenario, controller=controller, seed=seed, design=design)
    except Exception as exc:  # a plugin's bug, filed as a run failure by bench: here one line, as bad input
        if controller in BUILTIN:
            raise
        raise PluginError(plugin_failure(controller, scenario.robot.n, exc)) from None
    if tape.reason == "non-finite torque" and controller not in BUILTIN:
        # the loop checks the state before the command: the state was finite and the NaN is the plugin's
        raise PluginError(
            f"controller {controller} ({_plugin_source(controller)}): compute did not return {scenario.robot.n} "
            f"finite torques (a non-finite torque at t = {tape.diverged_time:g} s, from a finite state)"
        )
    return tape


def _plugin_source(name: str) -> str:
    """Where plugin ``name`` came from: its ``PATH.py:Class`` or entry point, else its module."""
    cls = CONTROLLERS[name]
    return getattr(cls, "_source", cls.__module__)


def plugin_failure(name: str, n: int, exc: Exception) -> str:
    """What went wrong in a run of plugin ``name`` on ``n`` joints: where its own code raised, or what it returned.

    The error text is the one ``bench`` files for the run (``Type: message``); a failure outside the
    plugin's file is the loop refusing what its ``compute`` returned.
    """
    cls = CONTROLLERS[name]
    where = _plugin_source(name)
    try:
        own = inspect.getfile(cls)
    except TypeError:
        own = None
    frames = [f.name for f in traceback.extract_tb(exc.__traceback__) if own is not None and f.filename == own]
    text = f"{type(exc).__name__}: {exc}"
    if frames:
        method = frames[0]
        return f"controller {name} ({where}) raised in {method}: {text}"
    return f"controller {name} ({where}): compute did not return {n} finite torques ({text})"

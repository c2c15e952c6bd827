"""A scenario's stability check as a library call: :func:`check_stability` (what ``python -m nlhinf check`` runs).

:class:`CheckOptions` holds what the command's options mean; :func:`check_stability` designs every controller
of the scenario (at another control rate if asked) without its refuse/warn policy, predicts the sampled loop
(:func:`nlhinf.design.checked.prepare`), reads the physics sanity findings of its nominal model, runs the
boundary-layer check on the plants of a few seeds and the box's vertices (:func:`layer_check`) and, if asked,
the design rules (:func:`design_rules`), and returns :class:`StabilityCheck`, whose :attr:`~StabilityCheck.status`
is 1 where a controller is predicted unstable. It prints nothing. In the analysis layer: it reads the design
layer's predictions and imports nothing above it, and no run's hash covers this folder
(:data:`nlhinf.model.data.RUN_FOLDERS`), so an edit here invalidates no journal or design cache.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from ..control.registry import capable

if TYPE_CHECKING:
    from ..control.design import Design
    from ..design.boundary_layer import LayerVerdict
    from ..design.checked import Rules
    from ..design.sanity import Finding
    from ..design.stability import Prediction
    from ..model.scenario import Scenario

__all__ = [
    "CheckOptions",
    "LayerCheck",
    "RuleReport",
    "StabilityCheck",
    "check_stability",
    "design_rules",
    "layer_check",
]


@dataclasses.dataclass(frozen=True)
class CheckOptions:
    """What ``check``'s options mean (``python -m nlhinf check --help``).

    Parameters
    ----------
    rate : float, optional
        Control rate to check instead of the scenario's (Hz).
    rule : bool
        Also find the design rules' R and epsilon (:func:`design_rules`).
    seeds : int
        The boundary-layer check on the plants of seeds 0..N-1 (0: none).
    vertices : bool
        Also run the boundary-layer check on the vertices of the scenario's box.
    """

    rate: float | None = None
    rule: bool = False
    seeds: int = 4
    vertices: bool = False


@dataclasses.dataclass(frozen=True)
class LayerCheck:
    """The boundary-layer check of one controller (the RNL PID) at the states each run is predicted to visit.

    Attributes
    ----------
    controller : str
        The controller checked.
    seeds : range
        The seeds whose plants were checked.
    verdicts : tuple of LayerVerdict
        One per seed, in order (each with its excess growth per sample, peak error per joint in rad, verdict).
    vertices : dict of str to int, optional
        Over the box's vertices: how many got each verdict; None if the vertices were not checked.
    n_vertices : int
        The number of vertices checked (0 if none).
    """

    controller: str
    seeds: range
    verdicts: tuple[LayerVerdict, ...]
    vertices: dict[str, int] | None = None
    n_vertices: int = 0


@dataclasses.dataclass(frozen=True)
class RuleReport:
    """The design rules at a scenario's rate (:func:`nlhinf.design.checked.rule_values`).

    Attributes
    ----------
    rules : Rules
        The scalar ``w_u`` (``R = w_u^2 I``), the per-joint ``w`` with its scales, and epsilon (None where the
        controller the rule designs for cannot be designed).
    r_below_rule : bool
        The scenario's R (its smallest eigenvalue) is below the scalar rule's ``w_u^2 I`` as the rule writes it
        (six digits); False where no ``w_u`` meets the target.
    """

    rules: Rules
    r_below_rule: bool


@dataclasses.dataclass(frozen=True)
class StabilityCheck:
    """What :func:`check_stability` found.

    Attributes
    ----------
    scenario : Scenario
        The scenario checked, at the rate checked (``scenario.timing.control_rate``, Hz).
    design : Design
        The controllers' design (its bounds: :attr:`Design.bounds`).
    prediction : Prediction
        Per controller: spectral radius, smallest real part, layer radius and relay growth, undesignable ones.
    findings : tuple of Finding
        The physics sanity findings of the nominal model (warnings: they leave the status 0).
    layer : LayerCheck, optional
        The boundary-layer check (None without seeds or vertices, or without such a controller).
    rule : RuleReport, optional
        The design rules (None unless asked).
    """

    scenario: Scenario
    design: Design
    prediction: Prediction
    findings: tuple[Finding, ...] = ()
    layer: LayerCheck | None = None
    rule: RuleReport | None = None

    def verdict(self, controller: str) -> str:
        """``"stable"`` or ``"UNSTABLE"``, and whether the boundary layer chatters or its relay would run away."""
        pred = self.prediction
        text = "UNSTABLE" if controller in pred.unstable() else "stable"
        if controller in pred.chattering():
            text += ", boundary layer chatters"
        elif controller in pred.runaway():
            text += ", relay runs away should the error leave the layer"
        return text

    @property
    def torque_limited(self) -> bool:
        """A finding says the arm cannot be held on its reference (the verdicts assume unlimited torque)."""
        return any(f.kind == "torque_limit" for f in self.findings)

    @property
    def status(self) -> int:
        """The command's exit status: 1 if a controller is predicted unstable, else 0."""
        return 1 if self.prediction.unstable() else 0


def check_stability(scenario: Scenario, options: CheckOptions = CheckOptions()) -> StabilityCheck:  # noqa: B008
    """Design and check every controller of ``scenario`` (module docstring).

    Parameters
    ----------
    scenario : Scenario
        The scenario to check (its stability policy is not applied: an unstable prediction is returned).
    options : CheckOptions
        The rate, the boundary-layer seeds and vertices, the rules.

    Returns
    -------
    StabilityCheck

    Raises
    ------
    ScenarioError, SynthesisError
        If the scenario's weights are not admissible or its check cannot end in reasonable time.
    """
    from ..design.checked import prepare
    from ..design.sanity import sanity_findings

    if options.rate is not None:
        scenario = scenario.replace(timing=dict(control_rate=options.rate))
    design, pred = prepare(scenario, policy=False)
    findings = tuple(sanity_findings(scenario))
    layer = None
    for c in capable("boundary_layer", pred.radius)[:1] if options.seeds or options.vertices else ():
        layer = layer_check(scenario, design, c, range(options.seeds), vertices=options.vertices)
    rule = design_rules(scenario, design, pred) if options.rule else None
    return StabilityCheck(scenario, design, pred, findings, layer, rule)


def layer_check(
    scenario: Scenario, design: Design, controller: str, seeds: range, *, vertices: bool = False
) -> LayerCheck:
    """The boundary-layer check of ``controller`` on the plants of ``seeds`` and (``vertices``) the box's vertices
    (:func:`nlhinf.design.boundary_layer.visited_layer`)."""
    from ..control.bounds import box_vertices
    from ..design.boundary_layer import visited_layer
    from ..model.plant import draw_factors

    plants = [draw_factors(scenario.uncertainty.parameters, scenario.uncertainty.fraction, s) for s in seeds]
    verdicts = tuple(visited_layer(scenario, design, plants, controller=controller) if plants else [])
    if not vertices:
        return LayerCheck(controller, seeds, verdicts)
    box = box_vertices(
        scenario.uncertainty.parameters, scenario.uncertainty.fraction, scenario.uncertainty.bound_vertices
    )
    counts: dict[str, int] = {}
    for v in visited_layer(scenario, design, box, controller=controller):
        counts[v.verdict] = counts.get(v.verdict, 0) + 1
    return LayerCheck(controller, seeds, verdicts, counts, len(box))


def design_rules(scenario: Scenario, design: Design, prediction: Prediction) -> RuleReport:
    """The design rules at the scenario's rate: the scalar w_u, the per-joint R and (where the controller it
    designs for can be designed) epsilon, or the best value found where none meets its target; cached with the
    design (:mod:`nlhinf.design.checked`)."""
    from ..design import checked

    with_epsilon = capable("boundary_layer")[0] not in prediction.undesignable
    rules = checked.rule_values(scenario, design, with_epsilon=with_epsilon)
    wu = rules.scalar.value
    # against the rule's R as written (six digits): 1.1**2 is 1.2100000000000002, and R = 1.21 is the rule's
    below = wu is not None and np.linalg.eigvalsh(scenario.weights.R).min() < float(f"{wu**2:.6g}")
    return RuleReport(rules, bool(below))

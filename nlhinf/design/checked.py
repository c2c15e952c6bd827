"""From a scenario to a checked design: the one place every entry point gets its controllers' design.

* :func:`make_design` synthesises the gains (Sections 3-4) and takes the
  Section 5 bounds from the nominal model only;
* :func:`prepare` adds the sampled-data check (:mod:`nlhinf.design.stability`)
  and applies the scenario's ``stability.action`` (refuse, or warn);
* :func:`min_control_weight` (scalar ``R = w_u^2 I``, or per joint
  ``R = w^2 diag(s)`` with :func:`joint_weight_scales`) and
  :func:`min_boundary_layer` are the design rules at the scenario's rate
  (``docs/design.md``); :func:`rule_values` runs them all.

Designs, checks and rules are cached per scenario content and package code
(:func:`cached`; ``$NLHINF_CACHE``, default ``~/.cache/nlhinf``, ``off``
disables it) as JSON data checked against key and type on every read (:mod:`nlhinf.codec`'s tagged
encoding).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from ..atomic import atomic_write_text
from ..codec import from_data, to_data
from ..control.bounds import compute_bounds
from ..control.controllers import BUILTIN
from ..control.design import Bounds, Design
from ..control.frozen import FrozenTerms, frozen_terms
from ..control.registry import CONTROLLERS, capable, controller_code
from ..control.synthesis import synthesize
from ..errors import RuleError, ScenarioError, SynthesisError
from ..model.data import code_version
from ..model.scenario import Realism, Scenario
from .stability import (
    Prediction,
    frozen_gains,
    frozen_states,
    min_real_part,
    plant_inertia_ratios,
    predict,
    refuse_slow_check,
)

__all__ = [
    "PER_JOINT_EXPONENT",
    "PER_JOINT_SPREAD",
    "joint_weight_scales",
    "make_design",
    "min_boundary_layer",
    "min_control_weight",
    "per_joint_weights",
    "prepare",
    "RuleValue",
    "Rules",
    "rule_context",
    "rule_values",
]


def make_design(scenario: Scenario, *, bounds: Bounds | None = None) -> Design:
    """Synthesise the gains and compute the bounds of ``scenario`` from its nominal model.

    Raises
    ------
    nlhinf.control.synthesis.SynthesisError
        If the weights are not admissible.
    """
    robot = scenario.robot
    nominal = scenario.nominal_model()
    rob = scenario.robust
    if bounds is None:
        bounds = Bounds(**rob.bounds) if rob.bounds is not None else compute_bounds(scenario, nominal)
    model = nominal.model
    home = model.key_qpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, robot.home)].copy()
    return Design(
        period=scenario.timing.period,
        nlpid=synthesize(scenario.weights),
        nlpd=synthesize(scenario.weights.without_integral()),
        home=home,
        bounds=bounds,
        epsilon=rob.epsilon,
        Phi=rob.Phi,
        phi=rob.phi,
        layer_scale=rob.layer_scale,
        coriolis_in_integral=scenario.controller.coriolis_in_integral,
        robot=robot.name,
    )


def _round_up(x: float, digits: int = 2) -> float:
    if x <= 0:
        return x
    e = math.floor(math.log10(x)) - digits + 1
    return math.ceil(x / 10**e - 1e-9) * 10**e


def _bisect_log(margin, lo: float, hi: float, iters: int = 30, ok=None, settle: bool = False) -> float:
    """Smallest value in [lo, hi] (log scale) with ``margin(value) >= 0``, assuming monotonicity.

    ``ok(value)``, if given, answers ``margin(value) >= 0`` more cheaply. With ``settle`` (for a caller that
    rounds the result up with :func:`_round_up`) the bisection stops once every value still in the bracket
    rounds up to the same number: the rounded result is then the one the full ``iters`` steps give.

    Raises
    ------
    RuleError
        If even ``hi`` misses the target; the best of a few log-spaced values over the range is reported.
    """
    if ok is None:

        def ok(value: float) -> bool:
            return margin(value) >= 0.0  # False for NaN

    top = margin(hi)
    if not top >= 0.0:
        # a monotone margin should peak at hi, but say what the range offers: 9 values, one per 2 decades at most
        tried = [(v, margin(v)) for v in np.geomspace(lo, hi, 9)[:-1]] + [(hi, top)]
        best, m = max(tried, key=lambda vm: vm[1] if np.isfinite(vm[1]) else -np.inf)
        raise RuleError(lo, hi, float(best), float(m))
    if ok(lo):
        return lo
    for _ in range(iters):
        if settle and _settled(lo, hi):
            break
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def _settled(lo: float, hi: float) -> bool:
    """Whether every value in (lo, hi] rounds up to the same two digits (same decade, same ceiling)."""
    if not 0 < lo < hi or math.floor(math.log10(lo)) != math.floor(math.log10(hi)):
        return False
    return _round_up(math.nextafter(lo, math.inf)) == _round_up(hi)


#: Spread of the nominal inertia's diagonal (largest over smallest) above which ``import-robot`` writes the
#: per-joint R: a scalar R then leaves the heavy joints' fast modes this many times below the light ones'.
PER_JOINT_SPREAD = 10.0

#: Exponent p of the per-joint rule's shape ``s_i = (m_min / m_i)^p``: chosen by runs of the shipped arms
#: (``docs/design.md``, The per-joint control weight).
PER_JOINT_EXPONENT = 0.5


def joint_weight_scales(scenario: Scenario, exponent: float = PER_JOINT_EXPONENT) -> np.ndarray:
    """The per-joint rule's shape ``s`` of ``R = w^2 diag(s)``, shape (n,), two significant digits.

    With diagonal weights the frozen loop of joint i has one fast real mode at ``-1 / (R_ii M_ii)``
    (``docs/design.md``, The per-joint control weight), and sampling bounds it by about ``1/Ts``: the
    lightest joint decides a scalar R, the heavy joints get soft gains. ``s_i = (m_min / m_i)^p``, with
    ``m_i`` the smallest nominal ``M_ii`` over the checked states, stiffens the heavy joints: ``p = 1``
    puts every joint's fast mode where the lightest joint's is (Jacobi scaling of M), ``p = 0`` is the
    scalar rule; for equal ``m_i`` it is all ones, the scalar rule, at any ``p``.
    """
    M = scenario.nominal_model().inertias(frozen_states(scenario)[1])
    m = np.diagonal(M, axis1=1, axis2=2).min(axis=0)
    return np.array([float(f"{x:.2g}") for x in (m.min() / m) ** exponent])


def per_joint_weights(w: float, scales: np.ndarray) -> list[float]:
    """The per-joint rule's diagonal of ``R = w^2 diag(scales)``, shape (n,), as ``check --rule`` prints it
    and a scenario file takes it: six significant digits."""
    return [float(f"{w**2 * s:.6g}") for s in scales]  # w**2 as check --rule prints it


def rule_context(scenario: Scenario, bounds: Bounds) -> tuple[np.ndarray, FrozenTerms]:
    """The plants' inertia ratios and the nominal terms at the checked states (:func:`predict`'s), which
    every step of the rules shares: neither depends on the weights or epsilon."""
    nominal = scenario.nominal_model()
    _, q, qd = frozen_states(scenario)
    terms = frozen_terms(nominal, make_design(scenario, bounds=bounds), q, qd)
    return plant_inertia_ratios(scenario, nominal, q), terms


def min_control_weight(
    scenario: Scenario, bounds: Bounds, scales: np.ndarray | None = None, *, context: tuple | None = None
) -> float:
    """Design rule for the control weight at the scenario's rate (:mod:`nlhinf.design.stability`).

    Parameters
    ----------
    bounds : Bounds
        The scenario's bounds (they do not depend on the weights).
    scales : ndarray, shape (n,), optional
        ``R = w^2 diag(scales)``; default all ones (``R = w_u^2 I``, the scalar rule). The per-joint rule
        passes :func:`joint_weight_scales`.
    context : tuple, optional
        :func:`rule_context` of the scenario, to share between rules.

    Returns
    -------
    float
        ``w`` (``w_u`` for the scalar rule), rounded up to two significant digits.
    """
    ratios, terms = context or rule_context(scenario, bounds)
    linear = tuple(c for c, cls in CONTROLLERS.items() if not cls.boundary_layer)
    n = scenario.robot.n
    shape = np.eye(n) if scales is None else np.diag(np.asarray(scales, dtype=float))

    def margin(wu: float, below: float | None = None) -> float:  # the target: no mode flips sign, min Re >= 0
        sc = replace(scenario, weights=replace(scenario.weights, R=wu**2 * shape))
        design = make_design(sc, bounds=bounds)
        worst = np.inf
        for c in linear:
            gains = _linear_gains(CONTROLLERS[c], design, sc, terms)
            if gains is None:
                continue
            worst = min(worst, min_real_part(gains, ratios, design.period, sc.realism.delay, below=below))
            if below is not None and worst < below:
                break
        return worst

    return _round_up(_bisect_log(margin, 1e-4, 10.0, iters=16, ok=lambda wu: margin(wu, 0.0) >= 0.0, settle=True))


def _linear_gains(cls, design: Design, scenario: Scenario, terms: FrozenTerms) -> np.ndarray | None:
    """A linear-law controller's frozen gains at the checked states (as :func:`predict` freezes them)."""
    try:
        if cls.undesignable(design) is not None:
            return None
        return frozen_gains(cls, design, scenario.nominal_model(), terms)
    except Exception:
        if cls.name in BUILTIN:
            raise
        return None  # a plugin's bug: predict leaves it out too


def min_boundary_layer(scenario: Scenario, design: Design, *, context: tuple | None = None) -> float:
    """Design rule for the RNL PID's ``epsilon`` at the scenario's rate, rounded up to two digits."""
    ratios, terms = context or rule_context(scenario, design.bounds)
    layered = CONTROLLERS[capable("boundary_layer")[0]]  # the RNL PID
    delay = scenario.realism.delay

    def margin(eps: float, below: float | None = None) -> float:
        trial = replace(design, epsilon=eps)
        return min_real_part(layered.layer_gain(trial, terms), ratios, design.period, delay, below=below)

    return _round_up(_bisect_log(margin, 1e-8, 1e8, iters=16, ok=lambda eps: margin(eps, 0.0) >= 0.0, settle=True))


@dataclass(frozen=True)
class RuleValue:
    """One rule's outcome: ``value`` (None where nothing in ``[lo, hi]`` meets the target) or the best value
    found and its margin (the smallest real part of the sampled modes)."""

    value: float | None
    lo: float
    hi: float
    best: float
    margin: float


@dataclass(frozen=True)
class Rules:
    """The rules of :func:`rule_values`: ``scalar`` (``R = w^2 I``), ``per_joint`` (``R = w^2 diag(scales)``)
    and ``epsilon`` (None where the RNL PID cannot be designed)."""

    scalar: RuleValue
    per_joint: RuleValue
    scales: np.ndarray
    epsilon: RuleValue | None


def _outcome(rule: Callable[[], float]) -> RuleValue:
    try:
        return RuleValue(rule(), float("nan"), float("nan"), float("nan"), float("nan"))
    except RuleError as exc:
        return RuleValue(None, exc.lo, exc.hi, exc.best, exc.margin)


def rule_values(scenario: Scenario, design: Design, *, with_epsilon: bool = True) -> Rules:
    """The scalar and per-joint control weights and (``with_epsilon``) epsilon for this scenario's weights,
    cached with its design (:func:`cached`, the key :func:`design_key`)."""

    def compute() -> Rules:
        context = rule_context(scenario, design.bounds)
        scales = joint_weight_scales(scenario)
        scalar = _outcome(lambda: min_control_weight(scenario, design.bounds, context=context))
        per_joint = _outcome(lambda: min_control_weight(scenario, design.bounds, scales, context=context))
        eps = _outcome(lambda: min_boundary_layer(scenario, design, context=context)) if with_epsilon else None
        return Rules(scalar, per_joint, scales, eps)

    key = f"{design_key(scenario)}-{_controllers()}-{int(with_epsilon)}"
    return cached("rule", key, compute, Rules)


def _cache_dir() -> Path | None:
    where = os.environ.get("NLHINF_CACHE", "")
    if where.lower() in ("off", "0", "no", "false"):
        return None
    return Path(where) if where else Path.home() / ".cache" / "nlhinf"


#: Version of the cache entries' format (``{"schema", "kind", "key", "value"}``, JSON): other versions are recomputed.
CACHE_SCHEMA = 1


def cached(kind: str, key: str, compute: Callable[[], Any], expect: Any) -> Any:
    """``compute()``, kept under ``kind/key`` in the cache folder (module docstring).

    An entry is JSON data, never code (:func:`to_data`): it is used only if it
    parses, holds this schema version, ``kind`` and ``key``, and decodes to a
    value of the type ``expect`` (a type hint such as ``tuple[Design,
    Prediction]``); anything else (a truncated, tampered or foreign file, a
    pickle) is recomputed and replaced.
    """
    folder = _cache_dir()
    path = None if folder is None else folder / kind / f"{key}.json"
    if path is not None and path.is_file():
        try:
            entry = json.loads(path.read_bytes())
            if entry["schema"] == CACHE_SCHEMA and entry["kind"] == kind and entry["key"] == key:
                return from_data(entry["value"], expect)
        except Exception:  # anything but a good entry: recompute it
            pass
    value = compute()
    if path is not None:
        text = json.dumps({"schema": CACHE_SCHEMA, "kind": kind, "key": key, "value": to_data(value)}, allow_nan=False)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(path, text)
        except OSError as exc:  # a read-only home: no cache, same results; said once, in one line
            _cache_unwritable(path.parent, exc)
    return value


_unwritable: set[Path] = set()


def _cache_unwritable(folder: Path, exc: OSError) -> None:
    """Warn once per folder and process that the cache cannot be written: the command goes on without it."""
    if folder not in _unwritable:
        _unwritable.add(folder)
        print(
            f"nlhinf: warning: cannot write the design cache {folder} ({exc.strerror or exc}): designs are "
            "recomputed each time (NLHINF_CACHE moves the cache, NLHINF_CACHE=off turns it off)",
            file=sys.stderr,
        )


def _controllers() -> str:
    """Digest of the registered controllers, each as its source is (a plugin's by its digest): the predictions
    and rules cover them."""
    return hashlib.sha256(",".join(controller_code(c, c) for c in CONTROLLERS).encode()).hexdigest()[:8]


def design_key(scenario: Scenario) -> str:
    """Cache key of a scenario's design and check: its content and the package's code.

    What neither reads is left out, so that the levels of a robustness axis
    share one entry: the sensing and actuation realism but the delay (the
    check's map carries the delay line), the plants' draw (deviation scale,
    fixed factors) and the refuse/warn policy (applied after the cache).
    """
    plain = scenario.replace(
        realism=Realism(delay=scenario.realism.delay),
        uncertainty=dict(deviation_scale=1.0, fixed_factors=()),
        stability=dict(action="refuse"),
    )
    return f"{plain.content_hash}-{code_version()}"


def prepare(
    scenario: Scenario, controllers: tuple[str, ...] | None = None, *, policy: bool = True
) -> tuple[Design, Prediction]:
    """Design the controllers of ``scenario`` and check its sampled loop.

    Parameters
    ----------
    scenario : Scenario
    controllers : tuple of str, optional
        The controllers about to run (default: all registered).
    policy : bool
        Apply the scenario's refuse/warn policy and refuse undesignable
        controllers (False: only design and predict, as ``check`` does).

    Raises
    ------
    nlhinf.app.scenario_files.ScenarioError
        If the weights are not admissible, if one of ``controllers`` cannot be
        designed (:attr:`Prediction.undesignable`), or if one is predicted
        unstable and the scenario's ``stability.action`` is ``"refuse"``.
        With ``"warn"`` the prediction is returned for the caller to report.
    """

    refuse_slow_check(scenario)  # before the design: a check that cannot end is refused with its estimate

    def compute() -> tuple[Design, Prediction]:
        try:
            design = make_design(scenario)
        except SynthesisError as exc:
            raise ScenarioError(f"scenario {scenario.name}: weights not admissible: {exc}") from None
        return design, predict(scenario, design, controllers=tuple(c for c in CONTROLLERS))

    design, prediction = cached(
        "design", f"{design_key(scenario)}-{_controllers()}", compute, tuple[Design, Prediction]
    )
    if not policy:
        return design, prediction
    for c in controllers or ():
        if c in prediction.undesignable:
            raise ScenarioError(f"scenario {scenario.name}: {c} cannot be designed: {prediction.undesignable[c]}")
    bad = [c for c in prediction.unstable() if controllers is None or c in controllers]
    if bad and scenario.stability.action == "refuse":
        c = bad[0]
        raise ScenarioError(
            f"scenario {scenario.name}: the {scenario.timing.control_rate:g} Hz sampled loop of {c} "
            f"is predicted unstable ({prediction.why_unstable(c)})"
        )
    return design, prediction

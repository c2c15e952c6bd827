"""Scenario files: everything a run depends on, as data (TOML).

A scenario names the robot, the reference, the disturbances, the design
weights, the robust-term parameters, the randomisation of the plant, the
sampling rates and the divergence limit. Shipped scenarios live in
``benchmarks/scenarios/NAME.toml`` and are addressed by ``NAME``; any other
TOML file is addressed by its path. :func:`load_scenario` validates the whole
file and raises :class:`ScenarioError` with a one-line message naming the
first problem it finds.

Matrix-valued fields (weights, ``Phi``) accept a number (that multiple of the
identity), a list of n numbers (a diagonal matrix) or a list of n lists (a full
matrix).
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ModelError, ScenarioError, SynthesisError
from ..model.data import SCENARIO_DIR, toml_file
from ..model.plant import INTEGRATORS, Payload
from ..model.robots import Robot, finite_float, load_robot, number_text, short_repr
from ..model.scenario import (
    BOUND_NAMES,
    LAYER_VARIABLES,
    MAX_AXIS_LEVELS,
    MAX_BOUND_CONFIGURATIONS,
    MAX_BOUND_DIRECTIONS,
    MAX_BOUND_VERTICES,
    MAX_CONTROL_RATE,
    MAX_SUBSTEPS,
    NAME_PATTERN,
    PHI_VELOCITIES,
    WEIGHT_RANGE,
    Bench,
    ControllerOptions,
    Disturbance,
    Limits,
    Nominal,
    Realism,
    Robust,
    RobustnessPlan,
    Scenario,
    Stability,
    Timing,
    Uncertainty,
    check_timing,
    realism_field,
    validate,
)
from ..model.trajectories import TRAJECTORIES, Reference
from ..model.weights import Weights

__all__ = ["available_scenarios", "load_scenario"]


def available_scenarios() -> list[str]:
    """Names of the shipped scenarios."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def resolve(name_or_path: str | Path) -> Path:
    """The file of a shipped scenario name or of a path to a TOML file."""
    path, is_path = toml_file(name_or_path, SCENARIO_DIR)
    if path.is_file():
        return path
    if is_path:
        raise ScenarioError(f"scenario file {name_or_path} not found")
    raise ScenarioError(f"unknown scenario {str(name_or_path)!r} (available: {', '.join(available_scenarios())})")


class _Table:
    """Typed, strict access to one TOML table; every key must be consumed."""

    def __init__(self, data: Any, where: str) -> None:
        if not isinstance(data, dict):
            raise ScenarioError(f"{where} must be a table")
        self.data, self.where, self.used = data, where, set()

    def _get(self, key: str, default: Any) -> Any:
        self.used.add(key)
        if key not in self.data:
            if default is _REQUIRED:
                raise ScenarioError(f"{self.where} lacks the field {key!r}")
            return default
        return self.data[key]

    def number(
        self,
        key: str,
        default: Any = None,
        *,
        positive: bool = False,
        nonneg: bool = False,
        lo: float | None = None,
        hi: float | None = None,
    ) -> float:
        """A finite number (not a boolean or a string), optionally > 0, >= 0, or within [lo, hi]."""
        value = self._get(key, _REQUIRED if default is None else default)
        where = f"{self.where}.{key}"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{where} must be a number, not {short_repr(value)}")
        if finite_float(value) is None:  # inf, nan, or an integer beyond any float (TOML allows any length)
            raise ScenarioError(f"{where} must be a finite number, not {short_repr(value)}")
        value = float(value)
        if positive and not value > 0:
            raise ScenarioError(f"{where} must be positive, not {number_text(value)}")
        if nonneg and value < 0:
            raise ScenarioError(f"{where} must not be negative, not {number_text(value)}")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            bound = (
                f"within [{lo:g}, {hi:g}]"
                if lo is not None and hi is not None
                else f"at least {lo:g}"
                if lo is not None
                else f"at most {hi:g}"
            )
            raise ScenarioError(f"{where} must be {bound}, not {number_text(value)}")
        return value

    def integer(self, key: str, default: Any = None, *, minimum: int = 1, maximum: int | None = None) -> int:
        value = self._get(key, _REQUIRED if default is None else default)
        where = f"{self.where}.{key}"
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise ScenarioError(f"{where} must be an integer >= {minimum}, not {short_repr(value)}")
        if maximum is not None and value > maximum:
            raise ScenarioError(f"{where} must be at most {maximum}, not {short_repr(value)}")
        return value

    def string(self, key: str, default: Any = None, *, choices: tuple[str, ...] | None = None) -> str:
        value = self._get(key, _REQUIRED if default is None else default)
        if not isinstance(value, str):
            raise ScenarioError(f"{self.where}.{key} must be a string, not {short_repr(value)}")
        if choices is not None and value not in choices:
            raise ScenarioError(f"{self.where}.{key} must be one of {', '.join(choices)}, not {short_repr(value)}")
        return value

    def boolean(self, key: str, default: bool) -> bool:
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise ScenarioError(f"{self.where}.{key} must be true or false, not {short_repr(value)}")
        return value

    def table(self, key: str, *, required: bool = True) -> _Table:
        value = self._get(key, _REQUIRED if required else {})
        return _Table(value, f"{self.where}.{key}" if self.where != "scenario" else key)

    def matrix(self, key: str, n: int, default: Any = None, *, positive: bool = False) -> np.ndarray | None:
        value = self._get(key, _REQUIRED if default is None else default)
        if value is _ABSENT:
            return None
        where = f"{self.where}.{key}"
        shape_error = ScenarioError(f"{where} must be a number, a list of {n} numbers or an {n}x{n} matrix")
        if not _numeric(value):  # booleans and strings would convert silently
            raise shape_error
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError, OverflowError):  # ragged, or an integer beyond any float
            raise shape_error from None
        if arr.ndim == 0:
            with np.errstate(invalid="ignore"):  # inf * I: nan off the diagonal, refused just below
                arr = arr * np.eye(n)
        elif arr.ndim == 1 and arr.shape == (n,):
            arr = np.diag(arr)
        if arr.shape != (n, n):
            raise ScenarioError(f"{where} must be a number, a list of {n} numbers or an {n}x{n} matrix")
        if not np.all(np.isfinite(arr)) or np.abs(arr).max() > WEIGHT_RANGE[1]:
            raise ScenarioError(f"{where} must be finite, with entries of at most {WEIGHT_RANGE[1]:g}")
        if positive:
            if not np.array_equal(arr, arr.T):  # a weight or Phi is a quadratic form's matrix
                raise ScenarioError(f"{where} must be a symmetric matrix")
            eig = np.linalg.eigvalsh(arr)
            if not eig.min() > 0:
                raise ScenarioError(f"{where} must be positive (definite), got {short_repr(value)}")
            if eig.min() < WEIGHT_RANGE[0] * eig.max() or eig.min() < WEIGHT_RANGE[0]:
                raise ScenarioError(
                    f"{where} is too close to singular (eigenvalues must be at least {WEIGHT_RANGE[0]:g}, "
                    f"and {WEIGHT_RANGE[0]:g} of the largest)"
                )
        return arr

    def finish(self) -> None:
        extra = sorted(set(self.data) - self.used)
        if extra:
            raise ScenarioError(f"{self.where} has unknown field {extra[0]!r}")


_REQUIRED = object()
_ABSENT = object()


def _flat_numbers(value: Any) -> bool:
    """A list of finite numbers (no nested lists, booleans or strings)."""
    return isinstance(value, list) and all(finite_float(v) is not None for v in value)


def _numeric(value: Any) -> bool:
    """A number, or a (nested) list of numbers; never a boolean or a string."""
    if isinstance(value, bool):
        return False
    if isinstance(value, (int, float)):
        return True
    return isinstance(value, list) and bool(value) and all(_numeric(v) for v in value)


def _joint_index(robot: Robot, name: Any, where: str) -> int:
    if not isinstance(name, str) or name not in robot.joints:
        raise ScenarioError(f"{where}: robot {robot.name} has no joint {name!r}")
    return robot.joints.index(name)


def _parameter_list(robot: Robot, names: Any, where: str) -> list[str]:
    if names == "all":
        return list(robot.parameters)
    if not isinstance(names, list) or not all(isinstance(p, str) for p in names):
        raise ScenarioError(f'{where} must be "all" or a list of parameter names ([] for the exact nominal plant)')
    if len(set(names)) != len(names):
        raise ScenarioError(f"{where} names a parameter twice")
    for pname in names:
        if pname not in robot.parameters:
            raise ScenarioError(f"{where}: robot {robot.name} has no parameter {pname!r}")
    return list(names)


def _read_toml(path: Path) -> dict:
    try:
        with path.open("rb") as f:
            return tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"scenario {path.name} is not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"scenario {path.name} is not UTF-8 text") from None
    except RecursionError:  # tomllib recurses once per nested array or inline table
        raise ScenarioError(f"scenario {path.name} is nested too deeply to read") from None
    except OSError as exc:
        raise ScenarioError(f"cannot read scenario {path}: {exc.strerror}") from None


def _merge(base: dict, over: dict) -> dict:
    """``over`` laid over ``base``: tables merge key by key, anything else (arrays included) replaces."""
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


def read_scenario_data(path: Path, _seen: tuple[Path, ...] = ()) -> dict:
    """The TOML data of a scenario file with its ``base`` (if any) merged in.

    A file with ``base = "NAME"`` (a shipped scenario, or a path relative to
    the file) holds only what differs from that scenario: its tables are laid
    over the base's key by key, arrays (such as ``[[disturbances]]``) replace
    the base's whole. ``name`` and ``description`` are never inherited. Used
    for ablations, where each file changes one ingredient of its base.
    """
    data = _read_toml(path)
    if "base_changes" in data:  # the loader's own record of what a derived file changes, not a user field
        raise ScenarioError(f"scenario {path.name} has unknown field 'base_changes'")
    if "base" not in data:
        return data
    ref = data.pop("base")
    if not isinstance(ref, str):
        raise ScenarioError(f"scenario {path.name}: base must be a scenario name or path, not {short_repr(ref)}")
    _, is_path = toml_file(ref, SCENARIO_DIR)
    base_path = resolve(path.parent / ref if is_path else ref)  # a path is relative to the file that says it
    if base_path.resolve() in _seen or base_path.resolve() == path.resolve():
        raise ScenarioError(f"scenario {path.name}: its base chain loops back through {base_path.name}")
    base = read_scenario_data(base_path, (*_seen, path.resolve()))
    base = {k: v for k, v in base.items() if k not in ("name", "description")}
    merged = _merge(base, data)
    merged["base"] = base_path.stem if base_path.parent == SCENARIO_DIR else str(base_path)
    merged["base_changes"] = sorted(k for k in data if k not in ("name", "description"))
    return merged


def _realism(rt: _Table) -> Realism:
    """``[realism]``: sensing and actuation effects, each within a range a real arm could have."""
    r = Realism(**{f.name: realism_field(rt, f) for f in dataclasses.fields(Realism)})  # each field's schema
    rt.finish()
    if r.velocity == "true" and r.velocity_cutoff:
        raise ScenarioError('realism.velocity_cutoff filters the difference: set realism.velocity = "difference"')
    return r


def _robustness(rt: _Table) -> RobustnessPlan:
    """``[robustness]``: ``seeds`` and one list of levels per axis (each axis and level is checked against
    the scenario once it is built: :func:`nlhinf.analysis.robustness.check_axis`)."""
    seeds = rt.integer("seeds", 8, minimum=1, maximum=10_000)
    axes = []
    for key in [k for k in rt.data if k != "seeds"]:
        levels = rt._get(key, None)
        if not (_flat_numbers(levels) and 0 < len(levels) <= MAX_AXIS_LEVELS):
            raise ScenarioError(f"robustness.{key} must be a list of 1 to {MAX_AXIS_LEVELS} numbers")
        axes.append((key, tuple(float(v) for v in levels)))
    rt.finish()
    return RobustnessPlan(axes=tuple(axes), seeds=seeds)


def _robust(rt: _Table, n: int) -> Robust:
    epsilon = rt.number("epsilon", positive=True)
    Phi = rt.matrix("Phi", 3 * n, 1.0, positive=True)
    phi = rt.string("phi", "qd", choices=PHI_VELOCITIES)
    layer = rt.string("layer", "BtdPsi", choices=tuple(LAYER_VARIABLES))
    raw = rt._get("bounds", "computed")
    bounds = None
    if raw != "computed":
        if not isinstance(raw, dict):
            raise ScenarioError('robust.bounds must be "computed" or a table of the Section 5 constants')
        bt = _Table(raw, "robust.bounds")
        bounds = {k: bt.number(k, 0.0 if k == "gamma_d" else None, nonneg=True) for k in BOUND_NAMES}
        bt.finish()
        if not bounds["alpha"] < 1:
            raise ScenarioError(
                f"robust.bounds.alpha must be below 1 (hypothesis 2), not {number_text(bounds['alpha'])}"
            )
    rt.finish()
    return Robust(epsilon=epsilon, Phi=Phi, bounds=bounds, phi=phi, layer=layer)


def _robot(top: _Table, path: Path) -> Robot:
    """The scenario's robot: a shipped or installed name, or a card's path relative to the file."""
    try:
        ref = top.string("robot")
        if (ref.endswith(".toml") or "/" in ref) and not Path(ref).is_absolute():
            ref = str(path.parent / ref)  # a card's path is relative to the scenario file
        return load_robot(ref)
    except ModelError as exc:
        raise ScenarioError(str(exc)) from None


def _reference(ref_t: _Table, robot: Robot) -> Reference:
    """``[reference]``: a registered trajectory kind and its finite numeric arguments."""
    kind = ref_t.string("kind", choices=tuple(TRAJECTORIES))
    cls = TRAJECTORIES[kind]
    kwargs = {k: v for k, v in ref_t.data.items() if k != "kind"}
    ref_t.used.update(kwargs)
    for k, v in kwargs.items():
        if finite_float(v) is None and not (_flat_numbers(v) and v):  # ragged or nested lists, huge integers too
            raise ScenarioError(
                f"reference.{k} must be a finite number or a list of finite numbers, not {short_repr(v)}"
            )
    try:
        kwargs = {k: tuple(float(x) for x in v) if isinstance(v, list) else float(v) for k, v in kwargs.items()}
        reference = cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"reference ({kind}): {exc}") from None
    if reference.n != robot.n:
        raise ScenarioError(f"reference has {reference.n} joints, robot {robot.name} has {robot.n}")
    ref_t.finish()
    return reference


def _timing(top: _Table) -> Timing:
    """``duration``, ``control_rate``, ``physics_substeps`` and ``integrator``, within the run-size limits."""
    control_rate = top.number("control_rate", positive=True, hi=MAX_CONTROL_RATE)
    duration = top.number("duration", positive=True)
    substeps = top.integer("physics_substeps", 1, maximum=MAX_SUBSTEPS)
    integrator = top.string("integrator", "rk4", choices=tuple(INTEGRATORS))
    timing = Timing(duration=duration, control_rate=control_rate, physics_substeps=substeps, integrator=integrator)
    check_timing(timing)  # the run's size: what a variant of the scenario is held to too
    return timing


def _disturbances(top: _Table, robot: Robot, duration: float) -> tuple[Disturbance, ...]:
    """``[[disturbances]]``: step torques on named joints, starting within the run."""
    disturbances = []
    dist_list = top._get("disturbances", [])
    if not isinstance(dist_list, list):
        raise ScenarioError("disturbances must be an array of tables ([[disturbances]])")
    for i, raw in enumerate(dist_list):
        dt = _Table(raw, f"disturbances[{i}]")
        dt.string("kind", choices=("step_torque",))
        joint = _joint_index(robot, dt._get("joint", _REQUIRED), f"disturbances[{i}]")
        torque = dt.number("torque", lo=-robot.runaway_torque, hi=robot.runaway_torque)
        start = dt.number("start", nonneg=True)
        if start >= duration:
            raise ScenarioError(
                f"disturbances[{i}].start = {start:g} s is not within the run (duration {duration:g} s)"
            )
        disturbances.append(Disturbance(joint, torque, start))
        dt.finish()

    return tuple(disturbances)


def _payload(top: _Table, robot: Robot, duration: float) -> Payload | None:
    """``[payload]``: a mass picked up during the run by one of the card's massless carriers."""
    payload = None
    if "payload" in top.data:
        pt = top.table("payload")
        body = pt.string("body", "payload")
        if body not in robot.payload_carriers:
            carriers = ", ".join(robot.payload_carriers) or "none"
            raise ScenarioError(
                f"payload.body must be a massless payload carrier of robot {robot.name} (its card lists: "
                f"{carriers}), not {body!r}"
            )
        offset = pt._get("offset", [0.0, 0.0, 0.0])
        if not (_flat_numbers(offset) and len(offset) == 3 and all(abs(float(v)) <= 10.0 for v in offset)):
            raise ScenarioError("payload.offset must be a list of three finite numbers within 10 m")
        payload = Payload(
            body=body,
            mass=pt.number("mass", nonneg=True, hi=1e4),
            time=pt.number("time", nonneg=True),
            offset=tuple(float(v) for v in offset),
            size=pt.number("size", 0.1, positive=True, hi=10.0),
        )
        if payload.time >= duration:
            raise ScenarioError(f"payload.time = {payload.time:g} s is not within the run (duration {duration:g} s)")
        pt.finish()

    return payload


def _weights(top: _Table, n: int) -> Weights:
    """``[weights]``: the blocks of W'W (matrices as a number, n numbers or n x n)."""
    wt = top.table("weights")
    try:
        weights = Weights(
            Q1=wt.matrix("Q1", n, positive=True),
            Q2=wt.matrix("Q2", n, positive=True),
            Q3=wt.matrix("Q3", n, positive=True),
            R=wt.matrix("R", n, positive=True),
            **{k: wt.matrix(k, n, _ABSENT) for k in ("Q12", "Q13", "Q23", "S1", "S2", "S3")},
            gamma=wt.number("gamma", positive=True, hi=1e12) if "gamma" in wt.data else float("inf"),
        )
    except SynthesisError as exc:
        raise ScenarioError(f"weights: {exc}") from None
    wt.finish()

    return weights


def _uncertainty(top: _Table, robot: Robot) -> Uncertainty:
    """``[uncertainty]``: the plant's randomisation and the box the bounds are computed over."""
    ut = top.table("uncertainty")
    # Beyond +-50 % a mass or a length could approach zero: no physical plant, no meaningful bound.
    fraction = ut.number("fraction", lo=0.0, hi=0.5)
    names = _parameter_list(robot, ut._get("parameters", "all"), "uncertainty.parameters")
    bound_names = _parameter_list(robot, ut._get("bound_parameters", names), "uncertainty.bound_parameters")
    bound_configurations = ut.integer("bound_configurations", 41, minimum=2, maximum=MAX_BOUND_CONFIGURATIONS)
    bound_vertices = ut.integer("bound_vertices", 256, maximum=MAX_BOUND_VERTICES)
    bound_directions = ut.integer("bound_directions", 64, minimum=2, maximum=MAX_BOUND_DIRECTIONS)
    ut.finish()
    return Uncertainty(
        fraction=fraction,
        parameters=tuple(names),
        bound_parameters=tuple(bound_names),
        bound_configurations=bound_configurations,
        bound_vertices=bound_vertices,
        bound_directions=bound_directions,
    )


def _limits(lt: _Table, robot: Robot) -> Limits:
    """``[limits]``: the tracking error (rad) and commanded torque (N m) that end a run as diverged."""
    max_error = lt.number("max_error", 3.0, positive=True)
    max_torque = lt.number("max_torque", robot.runaway_torque, positive=True)
    lt.finish()
    return Limits(max_error=max_error, max_torque=max_torque)


def _switches(top: _Table) -> tuple[Stability, Nominal, ControllerOptions]:
    """``[stability] action``, ``[nominal] viscous_friction`` and ``[controller] coriolis_in_integral``."""
    st = top.table("stability", required=False)
    action = st.string("action", "refuse", choices=("refuse", "warn"))
    st.finish()
    nt = top.table("nominal", required=False)
    viscous = nt.boolean("viscous_friction", True)
    nt.finish()
    ct = top.table("controller", required=False)
    coriolis_in_integral = ct.boolean("coriolis_in_integral", True)
    ct.finish()
    return Stability(action), Nominal(viscous), ControllerOptions(coriolis_in_integral)


def _bench(bt: _Table) -> Bench:
    """``[bench]``: the seeds a sweep runs by default and the controllers it is limited to."""
    seeds = bt.integer("seeds", 0, minimum=1, maximum=100_000) if "seeds" in bt.data else None
    controllers = bt._get("controllers", None)
    if controllers is not None:
        if not (isinstance(controllers, list) and controllers and all(isinstance(c, str) for c in controllers)):
            raise ScenarioError("bench.controllers must be a non-empty list of controller names")
        controllers = tuple(controllers)
    bt.finish()
    return Bench(seeds=seeds, controllers=controllers)


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Read and validate a scenario.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped scenario name (``two_link``) or a path to a TOML file.

    Raises
    ------
    ScenarioError
        For any malformed, incomplete or inconsistent field.
    """
    path = resolve(name_or_path)
    data = read_scenario_data(path)
    top = _Table(data, "scenario")
    name = top.string("name", path.stem)
    if not NAME_PATTERN.fullmatch(name):  # match with "$" lets "name\n" through, and it names folders
        raise ScenarioError(f"scenario name {name!r} must be 1-100 letters, digits, '_' or '-' (it names folders)")
    robot = _robot(top, path)
    timing = _timing(top)
    stability, nominal, controller = _switches(top)
    scenario = Scenario(
        name=name,
        description=top.string("description", ""),
        path=path,
        robot=robot,
        timing=timing,
        reference=_reference(top.table("reference"), robot),
        disturbances=_disturbances(top, robot, timing.duration),
        payload=_payload(top, robot, timing.duration),
        weights=_weights(top, robot.n),
        robust=_robust(top.table("robust"), robot.n),
        uncertainty=_uncertainty(top, robot),
        limits=_limits(top.table("limits", required=False), robot),
        stability=stability,
        nominal=nominal,
        controller=controller,
        realism=_realism(top.table("realism", required=False)),
        bench=_bench(top.table("bench", required=False)),
        robustness=_robustness(top.table("robustness", required=False)),
        base=top.string("base", "") or None,
        base_changes=tuple(top._get("base_changes", [])),
    )
    top.finish()
    validate(scenario)  # the checks every built scenario must pass, an axis variant's included
    if scenario.robustness.axes:
        from ..analysis.robustness import check_axis

        for axis, levels in scenario.robustness.axes:
            check_axis(axis, levels, scenario, where=f"robustness.{axis}")
    return scenario

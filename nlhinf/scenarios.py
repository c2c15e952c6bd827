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

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from .robots import ModelError, Robot, load_robot
from .synthesis import SynthesisError, Weights
from .trajectories import TRAJECTORIES, Reference

__all__ = [
    "SCENARIO_DIR",
    "Disturbance",
    "Payload",
    "Robust",
    "Scenario",
    "ScenarioError",
    "available_scenarios",
    "load_scenario",
]

SCENARIO_DIR = Path(__file__).resolve().parent.parent / "benchmarks" / "scenarios"
INTEGRATORS = {
    "euler": "mjINT_EULER",
    "rk4": "mjINT_RK4",
    "implicit": "mjINT_IMPLICIT",
    "implicitfast": "mjINT_IMPLICITFAST",
}


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message is one line naming the problem."""


@dataclass(frozen=True)
class Disturbance:
    """A step torque on one joint, unknown to the controllers.

    Attributes
    ----------
    joint : int
        Joint index.
    torque : float
        N m, from ``start`` on.
    start : float
        s.
    """

    joint: int
    torque: float
    start: float


@dataclass(frozen=True)
class Payload:
    """A payload picked up at the flange during the run, unknown to the controllers.

    At ``time`` the carrier body ``body`` (massless in the MJCF) takes the
    payload's mass, centre of mass ``offset`` (m, in the body's frame) and the
    inertia of a uniform cube of edge ``size`` (m); see :mod:`nlhinf.sim`.
    """

    body: str
    mass: float
    time: float
    offset: tuple[float, float, float]
    size: float


#: Scenario tables that only some controllers read (each controller lists those it reads in ``reads``).
CONTROLLER_TABLES = frozenset({"robust", "controller"})
#: The Section 5 constants a scenario may give explicitly (``[robust.bounds]``), in
#: :class:`nlhinf.bounds.Bounds` order; ``gamma_d`` may be left out (0).
BOUND_NAMES = ("Q_max", "alpha", "M_bar", "gamma_v", "gamma_d", "gamma_g")
#: ``[robust] phi``: the velocity s in ``phi = gamma_v ||s||^2 + gamma_d ||s|| + gamma_g``.
PHI_VELOCITIES = ("qd", "ed")
#: ``[robust] layer``: the vector w whose norm the boundary layer epsilon measures, as a multiple of B'Px.
LAYER_VARIABLES = {"BtPx": 1.0, "BtdPsi": 2.0}


@dataclass(frozen=True)
class Robust:
    """The RNL PID's robust term (Section 5): boundary layer, Lyapunov weight and bounds.

    Attributes
    ----------
    epsilon : float
        Boundary-layer thickness of eqs. (25)/(30), in units of ``||w||`` (see ``layer``).
    Phi : ndarray, shape (3n, 3n)
        Right-hand side of the Lyapunov equation for P(t).
    bounds : dict of str to float, or None
        The Section 5 constants used as given (:data:`BOUND_NAMES`), or None:
        computed by :func:`nlhinf.bounds.compute_bounds` over the box.
    phi : str
        ``"qd"``: ``phi = gamma_v ||qd||^2 + gamma_d ||qd|| + gamma_g`` (a bound
        on ||Delta N|| whatever the reference does); ``"ed"``: the same with the
        velocity error, as Section 6 prints it.
    layer : str
        ``"BtPx"``: ``w = B'Px``, the normalisation of eq. (25);
        ``"BtdPsi"``: ``w = B' dPsi/dx = 2 B'Px``, eq. (30) read literally with
        ``Psi = x'Px``, which halves the layer for the same epsilon and doubles
        the linear branch's gain ``(xi / epsilon) w``.
    """

    epsilon: float
    Phi: np.ndarray
    bounds: dict[str, float] | None = None
    phi: str = "qd"
    layer: str = "BtdPsi"

    @property
    def layer_scale(self) -> float:
        """w as a multiple of B'Px (1 or 2)."""
        return LAYER_VARIABLES[self.layer]


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (see the shipped files for every field's meaning)."""

    name: str
    description: str
    path: Path
    robot: Robot
    duration: float
    control_rate: float
    physics_substeps: int
    integrator: str
    reference: Reference
    disturbances: tuple[Disturbance, ...]
    payload: Payload | None
    weights: Weights
    robust: Robust
    fraction: float
    randomised: tuple[str, ...]
    bound_parameters: tuple[str, ...]
    bound_configurations: int
    bound_vertices: int
    bound_directions: int
    max_error: float
    max_torque: float
    stability_action: str
    viscous_friction_known: bool
    coriolis_in_integral: bool = True
    bench_seeds: int | None = None
    bench_controllers: tuple[str, ...] | None = None
    base: str | None = None
    base_changes: tuple[str, ...] = ()

    def runs_as_base(self, reads: frozenset[str]) -> bool:
        """Whether a controller that reads the ``reads`` tables (beyond the shared ones) runs here as in the base.

        Every controller reads every table but ``robust`` and ``controller``
        (:data:`CONTROLLER_TABLES`); ``bench`` changes no run. A derived
        scenario that changes only tables a controller does not read gives
        that controller's runs bit for bit.
        """
        if self.base is None:
            return False
        changed = set(self.base_changes) - {"bench"}
        return changed <= CONTROLLER_TABLES - reads

    @property
    def period(self) -> float:
        """Control period Ts, s."""
        return 1.0 / self.control_rate

    @property
    def physics_timestep(self) -> float:
        """MuJoCo integration step, s (the control period divided by the substeps)."""
        return self.period / self.physics_substeps

    @property
    def steps(self) -> int:
        """Number of control periods in a run."""
        return int(round(self.duration * self.control_rate))

    def apply_options(self, spec: mujoco.MjSpec) -> None:
        """Set the physics step and integrator of a plant spec."""
        spec.option.timestep = self.physics_timestep
        spec.option.integrator = getattr(mujoco.mjtIntegrator, INTEGRATORS[self.integrator])


def available_scenarios() -> list[str]:
    """Names of the shipped scenarios."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def resolve(name_or_path: str | Path) -> Path:
    """The file of a shipped scenario name or of a path to a TOML file."""
    text = str(name_or_path)
    if text.endswith(".toml") or "/" in text:
        path = Path(text)
        if not path.is_file():
            raise ScenarioError(f"scenario file {text} not found")
        return path
    path = SCENARIO_DIR / f"{text}.toml"
    if not path.is_file():
        raise ScenarioError(f"unknown scenario {text!r} (available: {', '.join(available_scenarios())})")
    return path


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

    def number(self, key: str, default: Any = None, *, positive: bool = False, nonneg: bool = False) -> float:
        value = self._get(key, _REQUIRED if default is None else default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{self.where}.{key} must be a number, not {value!r}")
        value = float(value)
        if math.isnan(value):
            raise ScenarioError(f"{self.where}.{key} is not a number")
        if positive and not value > 0:
            raise ScenarioError(f"{self.where}.{key} must be positive, not {value:g}")
        if nonneg and value < 0:
            raise ScenarioError(f"{self.where}.{key} must not be negative, not {value:g}")
        return value

    def integer(self, key: str, default: Any = None, *, minimum: int = 1) -> int:
        value = self._get(key, _REQUIRED if default is None else default)
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise ScenarioError(f"{self.where}.{key} must be an integer >= {minimum}, not {value!r}")
        return value

    def string(self, key: str, default: Any = None, *, choices: tuple[str, ...] | None = None) -> str:
        value = self._get(key, _REQUIRED if default is None else default)
        if not isinstance(value, str):
            raise ScenarioError(f"{self.where}.{key} must be a string, not {value!r}")
        if choices is not None and value not in choices:
            raise ScenarioError(f"{self.where}.{key} must be one of {', '.join(choices)}, not {value!r}")
        return value

    def boolean(self, key: str, default: bool) -> bool:
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise ScenarioError(f"{self.where}.{key} must be true or false, not {value!r}")
        return value

    def table(self, key: str, *, required: bool = True) -> _Table:
        value = self._get(key, _REQUIRED if required else {})
        return _Table(value, f"{self.where}.{key}" if self.where != "scenario" else key)

    def matrix(self, key: str, n: int, default: Any = None, *, positive: bool = False) -> np.ndarray | None:
        value = self._get(key, _REQUIRED if default is None else default)
        if value is _ABSENT:
            return None
        where = f"{self.where}.{key}"
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise ScenarioError(f"{where} must be a number, a list of {n} numbers or an {n}x{n} matrix") from None
        if arr.ndim == 0:
            arr = arr * np.eye(n)
        elif arr.ndim == 1 and arr.shape == (n,):
            arr = np.diag(arr)
        if arr.shape != (n, n):
            raise ScenarioError(f"{where} must be a number, a list of {n} numbers or an {n}x{n} matrix")
        if not np.all(np.isfinite(arr)):
            raise ScenarioError(f"{where} is not finite")
        if positive and not np.all(np.linalg.eigvalsh(0.5 * (arr + arr.T)) > 0):
            raise ScenarioError(f"{where} must be positive (definite), got {value!r}")
        return arr

    def finish(self) -> None:
        extra = sorted(set(self.data) - self.used)
        if extra:
            raise ScenarioError(f"{self.where} has unknown field {extra[0]!r}")


_REQUIRED = object()
_ABSENT = object()


def _joint_index(robot: Robot, name: Any, where: str) -> int:
    if name not in robot.joints:
        raise ScenarioError(f"{where}: robot {robot.name} has no joint {name!r}")
    return robot.joints.index(name)


def _parameter_list(robot: Robot, names: Any, where: str) -> list[str]:
    if names == "all":
        return list(robot.parameters)
    if not isinstance(names, list):
        raise ScenarioError(f'{where} must be "all" or a list of parameter names ([] for the exact nominal plant)')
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
    if "base" not in data:
        return data
    ref = data.pop("base")
    if not isinstance(ref, str):
        raise ScenarioError(f"scenario {path.name}: base must be a scenario name or path, not {ref!r}")
    base_path = resolve(path.parent / ref if ref.endswith(".toml") else ref)
    if base_path.resolve() in _seen or base_path.resolve() == path.resolve():
        raise ScenarioError(f"scenario {path.name}: its base chain loops back through {base_path.name}")
    base = read_scenario_data(base_path, (*_seen, path.resolve()))
    base = {k: v for k, v in base.items() if k not in ("name", "description")}
    merged = _merge(base, data)
    merged["base"] = base_path.stem if base_path.parent == SCENARIO_DIR else str(base_path)
    merged["base_changes"] = sorted(k for k in data if k not in ("name", "description"))
    return merged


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
            raise ScenarioError(f"robust.bounds.alpha must be below 1 (hypothesis 2), not {bounds['alpha']:g}")
    rt.finish()
    return Robust(epsilon=epsilon, Phi=Phi, bounds=bounds, phi=phi, layer=layer)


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
    try:
        robot = load_robot(top.string("robot"))
    except ModelError as exc:
        raise ScenarioError(str(exc)) from None
    n = robot.n

    ref_t = top.table("reference")
    kind = ref_t.string("kind", choices=tuple(TRAJECTORIES))
    cls = TRAJECTORIES[kind]
    kwargs = {k: v for k, v in ref_t.data.items() if k != "kind"}
    ref_t.used.update(kwargs)
    try:
        kwargs = {k: tuple(float(x) for x in v) if isinstance(v, list) else float(v) for k, v in kwargs.items()}
        reference = cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"reference ({kind}): {exc}") from None
    if reference.n != n:
        raise ScenarioError(f"reference has {reference.n} joints, robot {robot.name} has {n}")
    ref_t.finish()

    disturbances = []
    dist_list = top._get("disturbances", [])
    if not isinstance(dist_list, list):
        raise ScenarioError("disturbances must be an array of tables ([[disturbances]])")
    for i, raw in enumerate(dist_list):
        dt = _Table(raw, f"disturbances[{i}]")
        dt.string("kind", choices=("step_torque",))
        joint = _joint_index(robot, dt._get("joint", _REQUIRED), f"disturbances[{i}]")
        disturbances.append(Disturbance(joint, dt.number("torque"), dt.number("start", nonneg=True)))
        dt.finish()

    payload = None
    if "payload" in top.data:
        pt = top.table("payload")
        body = pt.string("body", "payload")
        if robot.spec().body(body) is None:
            raise ScenarioError(f"payload.body: robot {robot.name} has no body {body!r}")
        offset = pt._get("offset", [0.0, 0.0, 0.0])
        if not (isinstance(offset, list) and len(offset) == 3 and all(isinstance(v, (int, float)) for v in offset)):
            raise ScenarioError("payload.offset must be a list of three numbers (m)")
        payload = Payload(
            body=body,
            mass=pt.number("mass", nonneg=True),
            time=pt.number("time", nonneg=True),
            offset=tuple(float(v) for v in offset),
            size=pt.number("size", 0.1, positive=True),
        )
        pt.finish()

    wt = top.table("weights")
    try:
        weights = Weights(
            Q1=wt.matrix("Q1", n, positive=True),
            Q2=wt.matrix("Q2", n, positive=True),
            Q3=wt.matrix("Q3", n, positive=True),
            R=wt.matrix("R", n, positive=True),
            **{k: wt.matrix(k, n, _ABSENT) for k in ("Q12", "Q13", "Q23", "S1", "S2", "S3")},
            gamma=wt.number("gamma", float("inf"), positive=True),
        )
    except SynthesisError as exc:
        raise ScenarioError(f"weights: {exc}") from None
    wt.finish()

    robust = _robust(top.table("robust"), n)

    ut = top.table("uncertainty")
    fraction = ut.number("fraction", positive=True)
    if fraction >= 1:
        raise ScenarioError(f"uncertainty.fraction must be below 1, not {fraction:g}")
    names = _parameter_list(robot, ut._get("parameters", "all"), "uncertainty.parameters")
    bound_names = _parameter_list(robot, ut._get("bound_parameters", names), "uncertainty.bound_parameters")
    bound_configurations = ut.integer("bound_configurations", 41, minimum=2)
    bound_vertices = ut.integer("bound_vertices", 256)
    bound_directions = ut.integer("bound_directions", 64, minimum=2)
    ut.finish()

    control_rate = top.number("control_rate", positive=True)
    duration = top.number("duration", positive=True)
    lt = top.table("limits", required=False)
    max_error = lt.number("max_error", 3.0, positive=True)
    max_torque = lt.number("max_torque", robot.runaway_torque, positive=True)
    lt.finish()
    st = top.table("stability", required=False)
    action = st.string("action", "refuse", choices=("refuse", "warn"))
    st.finish()
    nt = top.table("nominal", required=False)
    viscous = nt.boolean("viscous_friction", True)
    nt.finish()
    ct = top.table("controller", required=False)
    coriolis_in_integral = ct.boolean("coriolis_in_integral", True)
    ct.finish()
    bt = top.table("bench", required=False)
    bench_seeds = bt.integer("seeds", 0, minimum=1) if "seeds" in bt.data else None
    bench_controllers = bt._get("controllers", None)
    if bench_controllers is not None:
        if not (
            isinstance(bench_controllers, list)
            and bench_controllers
            and all(isinstance(c, str) for c in bench_controllers)
        ):
            raise ScenarioError("bench.controllers must be a non-empty list of controller names")
        bench_controllers = tuple(bench_controllers)
    bt.finish()
    changes = top._get("base_changes", [])

    scenario = Scenario(
        name=top.string("name", path.stem),
        description=top.string("description", ""),
        path=path,
        robot=robot,
        duration=duration,
        control_rate=control_rate,
        physics_substeps=top.integer("physics_substeps", 1),
        integrator=top.string("integrator", "rk4", choices=tuple(INTEGRATORS)),
        reference=reference,
        disturbances=tuple(disturbances),
        payload=payload,
        weights=weights,
        robust=robust,
        fraction=fraction,
        randomised=tuple(names),
        bound_parameters=tuple(bound_names),
        bound_configurations=bound_configurations,
        bound_vertices=bound_vertices,
        bound_directions=bound_directions,
        max_error=max_error,
        max_torque=max_torque,
        stability_action=action,
        viscous_friction_known=viscous,
        coriolis_in_integral=coriolis_in_integral,
        bench_seeds=bench_seeds,
        bench_controllers=bench_controllers,
        base=top.string("base", "") or None,
        base_changes=tuple(changes),
    )
    top.finish()
    if scenario.steps < 1:
        raise ScenarioError("duration is shorter than one control period")
    return scenario

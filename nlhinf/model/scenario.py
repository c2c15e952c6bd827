"""What a scenario is: the typed, validated description of a run (no parsing here).

A :class:`Scenario` names the robot, the reference, the disturbances, the
design weights, the robust term (:class:`Robust`), the randomisation of the
plant, the sampling rates and the divergence limits. It sits at the bottom of
the package beside the model, so that every layer may read it; reading and
validating TOML files into it is :mod:`nlhinf.app.scenario_files`, at the top.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from ..errors import ScenarioError
from .dynamics import NominalModel
from .plant import Payload, PhysicsOptions, Plant, build_plant, draw_factors
from .robots import Robot, number_text
from .trajectories import Reference
from .weights import Weights

__all__ = [
    "BOUND_NAMES",
    "CONTROLLER_TABLES",
    "Disturbance",
    "LAYER_VARIABLES",
    "PHI_VELOCITIES",
    "Robust",
    "Bench",
    "ControllerOptions",
    "Limits",
    "Nominal",
    "RobustnessPlan",
    "Realism",
    "REALISM_AXES",
    "REALISM_AXIS_TITLES",
    "REALISM_DESCENDING",
    "REALISM_PLAIN",
    "REALISM_POSITIVE",
    "REALISM_RANGES",
    "knob",
    "realism_field",
    "Scenario",
    "Stability",
    "Timing",
    "Uncertainty",
]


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


#: Practical limits, refused before any work starts (a run's tape holds ~10 arrays of steps x n floats).
MAX_STEPS = 5_000_000  # control periods per run
MAX_PHYSICS_STEPS = 50_000_000  # physics steps per run
MAX_SUBSTEPS = 1000
MAX_BOUND_CONFIGURATIONS = 10_000
MAX_BOUND_VERTICES = 65_536
MAX_BOUND_DIRECTIONS = 10_000
#: Weight matrices: entries at most 1e12 in magnitude, eigenvalues at least 1e-12 (and 1e-12 of the largest).
WEIGHT_RANGE = (1e-12, 1e12)
#: A scenario's name names folders and files: letters, digits, '_' and '-'.
NAME_PATTERN = re.compile(r"^[A-Za-z0-9_-]{1,100}$")
#: Scenario tables that only some controllers read (each controller lists those it reads in ``reads``).
CONTROLLER_TABLES = frozenset({"robust", "controller"})
#: The Section 5 constants a scenario may give explicitly (``[robust.bounds]``), in
#: :class:`nlhinf.control.bounds.Bounds` order; ``gamma_d`` may be left out (0).
BOUND_NAMES = ("Q_max", "alpha", "M_bar", "gamma_v", "gamma_d", "gamma_g")
#: ``[robust] phi``: the velocity s in ``phi = gamma_v ||s||^2 + gamma_d ||s|| + gamma_g``.
PHI_VELOCITIES = ("qd", "ed")
#: ``[robust] layer``: the vector w whose norm the boundary layer epsilon measures, as a multiple of B'Px.
LAYER_VARIABLES = {"BtPx": 1.0, "BtdPsi": 2.0}


#: ``[realism] velocity``: where the controller's joint velocity comes from.
VELOCITY_SOURCES = ("true", "difference")
#: Where an encoder sits (:attr:`Realism.encoder_side`).
ENCODER_SIDES = ("motor", "joint")
#: How an encoder turns a position into counts (:attr:`Realism.encoder_rounding`).
ENCODER_ROUNDINGS = ("nearest", "floor")


def knob(
    default: float | str,
    *,
    hi: float | None = None,
    positive: bool = False,
    choices: tuple[str, ...] = (),
    axis: str | None = None,
    title: str | None = None,
    descending: bool = False,
) -> Any:
    """A :class:`Realism` field and its schema: its default, the top of its range (numbers, from 0 up) or its
    choices (strings), whether it must be above 0, and the robustness axis that varies it (its name, its
    table's title with the unit, and whether a smaller level departs further)."""
    meta = {"hi": hi, "positive": positive, "choices": choices, "axis": axis, "title": title, "descending": descending}
    return dataclasses.field(default=default, metadata=meta)


@dataclass(frozen=True)
class Realism:
    """What stands between the plant and the controller on a real arm; every field off by default.

    All random sequences are drawn from the run's seed, each knob on a stream of
    its own, separate from the plant's draw: every controller on a seed meets the
    same noise, and turning one knob on leaves the other's samples unchanged.

    Attributes
    ----------
    position_noise : float
        rad, standard deviation of white Gaussian noise on each measured joint position.
    encoder_counts : int
        Counts per revolution of an encoder quantising the measured position (0: none).
    encoder_side : str
        ``"motor"``: the encoder turns with the motor, so a joint's resolution is
        ``2 pi / (counts N)`` with the card's gear ratio N (:attr:`nlhinf.model.robots.Robot.gear_ratios`;
        the same as ``"joint"`` on a direct drive); ``"joint"``: ``2 pi / counts``.
    encoder_rounding : str
        ``"nearest"``: the reading is the nearest multiple of the step (ties to even), within half a
        step of the position; ``"floor"``: the multiple at or below it (toward -inf), within one step,
        as an incremental encoder reads the count of the lines it has passed. The counts are
        multiples of the step from q = 0.
    velocity : str
        ``"true"``: the plant's joint velocity; ``"difference"``: the finite difference of the
        measured positions over one period, low-passed at ``velocity_cutoff``.
    velocity_cutoff : float
        Hz, cut-off of the first-order filter on the difference (0: unfiltered).
    delay : int
        Control periods between a measurement and the torque computed from it reaching the
        motors (the delay line starts full of the first command, as if the loop had run at rest).
    torque_noise : float
        N m, standard deviation of white Gaussian noise on each applied torque.
    actuator_lag : float
        s, time constant of a first-order lag from the command to the motor torque (0: none); the
        plant gets the lag's exact average over each period (its response to the held command).
    torque_limit_scale : float
        Factor on the actuators' torque limits (their ``ctrlrange``; 1: as the model).
        Unlimited actuators stay unlimited.
    """

    # Each knob's schema, once (:func:`knob`): the file's parser, :func:`validate`, the robustness axes and
    # their table read it here. A new knob is its line here and its effect in nlhinf.loop.parts.Sensing.
    position_noise: float = knob(0.0, hi=0.1, axis="noise", title="position noise σ (rad)")
    encoder_counts: int = knob(0, hi=10**9, axis="encoder", title="encoder (counts/rev)", descending=True)
    encoder_side: str = knob("motor", choices=ENCODER_SIDES)
    encoder_rounding: str = knob("nearest", choices=ENCODER_ROUNDINGS)
    velocity: str = knob("true", choices=VELOCITY_SOURCES)
    velocity_cutoff: float = knob(0.0, hi=1e6, axis="velocity_cutoff", title="velocity filter (Hz)", descending=True)
    delay: int = knob(0, hi=1000, axis="delay", title="delay (periods)")
    torque_noise: float = knob(0.0, hi=1e4, axis="torque_noise", title="torque noise σ (N m)")
    actuator_lag: float = knob(0.0, hi=10.0, axis="lag", title="actuator lag (s)")
    torque_limit_scale: float = knob(
        1.0, hi=100.0, positive=True, axis="torque_limit", title="torque limits (× model)", descending=True
    )

    @property
    def active(self) -> bool:
        """Whether anything departs from ideal sensing and actuation."""
        return self != Realism()


_KNOBS = dataclasses.fields(Realism)
#: ``[realism]``: the range of each numeric field (inclusive, from 0; a ``positive`` one must also be above 0),
#: what a real arm could have. The parser and :func:`validate` both hold a scenario to them.
REALISM_RANGES = {f.name: (type(f.default)(0), f.metadata["hi"]) for f in _KNOBS if f.metadata["hi"] is not None}
#: The realism fields that must be above zero, not only at or above it.
REALISM_POSITIVE = frozenset(f.name for f in _KNOBS if f.metadata["positive"])
#: The realism axes of a robustness profile: axis name -> :class:`Realism` field.
REALISM_AXES = {f.metadata["axis"]: f.name for f in _KNOBS if f.metadata["axis"]}
#: How a profile's table names each realism axis, with its unit.
REALISM_AXIS_TITLES = {f.metadata["axis"]: f.metadata["title"] for f in _KNOBS if f.metadata["axis"]}
#: The realism axes along which a smaller level is the larger departure (0 being plain for the encoder and
#: the velocity filter: no encoder, the true velocity).
REALISM_DESCENDING = frozenset(f.metadata["axis"] for f in _KNOBS if f.metadata["descending"])
#: Each realism axis's plain level: its field's default.
REALISM_PLAIN = {f.metadata["axis"]: float(f.default) for f in _KNOBS if f.metadata["axis"]}
#: Hz, the largest control rate (a period of 0.1 us).
MAX_CONTROL_RATE = 1e7
#: Levels of one robustness axis at most (each level is a sweep of every controller over the profile's seeds).
MAX_AXIS_LEVELS = 50


def realism_field(table, f: dataclasses.Field) -> Any:
    """The value of :class:`Realism` field ``f`` read from a scenario file's ``[realism]`` ``table`` (the
    parser's table of :mod:`nlhinf.app.scenario_files`: its ``string``, ``integer`` and ``number`` readers), held
    to the field's schema (:func:`knob`)."""
    m, default = f.metadata, f.default
    if isinstance(default, str):
        return table.string(f.name, default, choices=m["choices"])
    if type(default) is int:
        return table.integer(f.name, default, minimum=0, maximum=m["hi"])
    if m["positive"]:
        return table.number(f.name, default, positive=True, hi=m["hi"])
    return table.number(f.name, default, nonneg=True, hi=m["hi"])


def check_timing(timing: Timing) -> None:
    """Raise ScenarioError unless a run of ``timing`` has at least one control period and fits the run-size
    limits (:data:`MAX_STEPS`, :data:`MAX_PHYSICS_STEPS`)."""
    rate, duration, substeps = timing.control_rate, timing.duration, timing.physics_substeps
    if not (np.isfinite(rate) and 0 < rate <= MAX_CONTROL_RATE):
        raise ScenarioError(f"control_rate must be within (0, {MAX_CONTROL_RATE:g}] Hz, not {number_text(rate)}")
    if not (np.isfinite(duration) and duration > 0):
        raise ScenarioError(f"duration must be a positive number of seconds, not {number_text(duration)}")
    if not (isinstance(substeps, int) and 1 <= substeps <= MAX_SUBSTEPS):
        raise ScenarioError(f"physics_substeps must be an integer within [1, {MAX_SUBSTEPS}], not {substeps!r}")
    steps = duration * rate
    if steps > MAX_STEPS or steps * substeps > MAX_PHYSICS_STEPS:
        raise ScenarioError(
            f"duration x control_rate = {steps:.3g} control periods ({steps * substeps:.3g} physics steps) is too "
            f"long for one run (at most {MAX_STEPS:g} and {MAX_PHYSICS_STEPS:g})"
        )
    if timing.steps < 1:
        raise ScenarioError(
            f"duration is shorter than one control period ({duration:g} s at {rate:g} Hz: no sample to run)"
        )


def validate(scenario: Scenario) -> None:
    """Raise ScenarioError (one line) unless a built scenario's values are within the limits a scenario file's
    are held to: the run's size, the realism ranges, a deviation that leaves every parameter positive, a
    reference that is finite over the run.

    The parser checks each field as it reads it and then calls this; anything else that builds a scenario
    (a robustness axis's variant, :func:`nlhinf.analysis.robustness.variant`) calls it too, so that no way round the
    file's checks exists. Events within the run are the parser's alone: no variant moves them, and a test's
    shortened copy (``replace(timing=...)``) may leave a disturbance past its end, where it never acts.
    """
    check_timing(scenario.timing)
    r = scenario.realism
    for name, (lo, hi) in REALISM_RANGES.items():
        value = getattr(r, name)
        if not (lo <= value <= hi) or (name in REALISM_POSITIVE and not value > 0):
            raise ScenarioError(f"realism.{name} must be within [{lo:g}, {hi:g}], not {number_text(value)}")
    if r.velocity == "true" and r.velocity_cutoff:
        raise ScenarioError('realism.velocity_cutoff filters the difference: set realism.velocity = "difference"')
    u = scenario.uncertainty
    if not (0 <= u.fraction <= 0.5 and 0 <= u.deviation_scale * u.fraction < 1):
        raise ScenarioError(
            f"the plants' deviation ({u.deviation_scale:g} times the +-{u.fraction:.0%} draw) leaves no "
            "parameter positive"
        )
    for name, factor in u.fixed_factors:
        if not 0 < factor < 2:
            raise ScenarioError(f"the factor {number_text(factor)} on parameter {name} is not within (0, 2)")
    _check_reference(scenario.reference, scenario.timing)


#: Reference samples :func:`_check_reference` reads at most (evenly over the run; a long run is sampled, not read).
REFERENCE_CHECKS = 4097


def _check_reference(reference: Reference, timing: Timing) -> None:
    """Raise ScenarioError unless ``reference`` gives finite q_r, qd_r and qdd_r over the run: its times are
    checked positive where it is built, and the least positive pass that check yet overflow (a quintic of
    1e-300 s has 1 / T^2 = inf), which would start the run from a NaN command."""
    t = np.linspace(0.0, timing.steps * timing.period, min(timing.steps + 1, REFERENCE_CHECKS))
    with np.errstate(all="ignore"):  # the overflow is what is reported, not warned about
        bad = ~np.logical_and.reduce([np.isfinite(x).all(axis=1) for x in reference.sample(t)])
    if bad.any():
        raise ScenarioError(
            f"reference ({reference.kind}) is not finite at t = {t[bad.argmax()]:g} s: a time or blend this "
            "small overflows floating point"
        )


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
        computed by :func:`nlhinf.control.bounds.compute_bounds` over the box.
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
class Timing:
    """How long a run lasts and how it is sampled and integrated (the scenario's top-level keys).

    Attributes
    ----------
    duration : float
        s, simulated time of a run.
    control_rate : float
        Hz, the controller's sampling rate (the torque is held between samples).
    physics_substeps : int
        MuJoCo steps per control period.
    integrator : str
        MuJoCo integrator name (:data:`nlhinf.model.plant.INTEGRATORS`).
    """

    duration: float
    control_rate: float
    physics_substeps: int = 1
    integrator: str = "rk4"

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

    @property
    def physics(self) -> PhysicsOptions:
        """The plant's physics step and integrator."""
        return PhysicsOptions(self.physics_timestep, self.integrator)


@dataclass(frozen=True)
class Uncertainty:
    """How the plants depart from the nominal model, and the box the Section 5 bounds cover (``[uncertainty]``).

    Attributes
    ----------
    fraction : float
        Every randomised parameter is drawn within ``+-fraction`` of nominal.
    parameters : tuple of str
        The randomised parameters (names of :meth:`nlhinf.model.robots.Robot.parameters`).
    bound_parameters : tuple of str
        The parameters the RNL PID's bounds are computed over (a subset, or all of ``parameters``).
    bound_configurations : int
        Points along the reference at which the bounds are evaluated.
    bound_vertices : int
        Box vertices sampled per configuration (all of them when fewer).
    bound_directions : int
        Unit velocity directions for the velocity bound.
    fixed_factors : tuple of (str, float)
        (parameter, factor) pairs applied on top of the seed's draw (a one-at-a-time robustness axis).
    deviation_scale : float
        The plants' deviations from nominal as a multiple of the seed's draw, ``1 + s (f - 1)``;
        the design still assumes the ``+-fraction`` box (a robustness axis; 1: the plain scenario).
    """

    fraction: float
    parameters: tuple[str, ...]
    bound_parameters: tuple[str, ...]
    bound_configurations: int = 41
    bound_vertices: int = 256
    bound_directions: int = 64
    fixed_factors: tuple[tuple[str, float], ...] = ()
    deviation_scale: float = 1.0

    def factors(self, seed: int) -> dict[str, float]:
        """The plant's parameter factors for ``seed``: its draw, then the fixed factors on top."""
        factors = draw_factors(self.parameters, self.fraction, seed)
        if self.deviation_scale != 1.0:
            factors = {k: 1.0 + self.deviation_scale * (f - 1.0) for k, f in factors.items()}
        factors.update(self.fixed_factors)
        return factors


@dataclass(frozen=True)
class Limits:
    """What ends a run as diverged (``[limits]``).

    Attributes
    ----------
    max_error : float
        rad, the largest joint tracking error.
    max_torque : float
        N m, the largest commanded joint torque.
    """

    max_error: float
    max_torque: float


@dataclass(frozen=True)
class Stability:
    """What a sweep does when the sampled-data check predicts an unstable loop (``[stability]``).

    Attributes
    ----------
    action : str
        ``"refuse"``: stop with the verdict before any run; ``"warn"``: run anyway.
    """

    action: str = "refuse"


@dataclass(frozen=True)
class Nominal:
    """What the controllers' nominal model knows (``[nominal]``).

    Attributes
    ----------
    viscous_friction : bool
        Whether the controllers' N includes the card's nominal viscous joint damping
        (the plant always has it).
    """

    viscous_friction: bool = True


@dataclass(frozen=True)
class ControllerOptions:
    """Options of the paper's controllers (``[controller]``).

    Attributes
    ----------
    coriolis_in_integral : bool
        Whether K_I keeps its ``Mhat^-1 Chat T3`` part (eq. 19 does); False is an ablation
        that removes the Coriolis coupling of the integral channel only.
    """

    coriolis_in_integral: bool = True


@dataclass(frozen=True)
class Bench:
    """What a sweep of this scenario runs when the command line does not say (``[bench]``).

    Attributes
    ----------
    seeds : int or None
        Seeds 0 .. seeds-1 (None: the sweep's default).
    controllers : tuple of str, or None
        The controllers a sweep is limited to (None: all).
    """

    seeds: int | None = None
    controllers: tuple[str, ...] | None = None


@dataclass(frozen=True)
class RobustnessPlan:
    """The robustness profile ``make bench`` runs for this scenario (``[robustness]``).

    Attributes
    ----------
    axes : tuple of (str, tuple of float)
        (axis, levels) pairs, one knob at a time.
    seeds : int
        Seeds 0 .. seeds-1 at every level.
    """

    axes: tuple[tuple[str, tuple[float, ...]], ...] = ()
    seeds: int = 8


#: Fields of a scenario that change no run (left out of its content hash).
_NOT_HASHED = frozenset({"name", "description", "path", "base", "base_changes", "bench", "robustness"})


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: one typed group per table of its file (see the shipped files for each field).

    Attributes
    ----------
    name, description : str
        The scenario's name (it names folders and files) and a line about it.
    path : Path
        The file it was read from.
    robot : Robot
        The arm and its card.
    timing : Timing
        Duration, control rate, physics substeps and integrator.
    reference : Reference
        The joint trajectory to track.
    disturbances : tuple of Disturbance
        Step torques unknown to the controllers.
    payload : Payload or None
        A mass picked up during the run.
    weights : Weights
        The H-infinity performance weights.
    robust : Robust
        The RNL PID's robust term.
    uncertainty : Uncertainty
        The plants' randomisation and the bounds' box.
    limits : Limits
        What ends a run as diverged.
    stability : Stability
        What to do with a predicted-unstable loop.
    nominal : Nominal
        What the nominal model knows.
    controller : ControllerOptions
        Options of the paper's controllers.
    realism : Realism
        Sensing and actuation between plant and controller.
    bench : Bench
        A sweep's default seeds and controllers.
    robustness : RobustnessPlan
        The robustness profile of ``make bench``.
    base : str or None
        The scenario this one derives from (``base = ...``), and ``base_changes`` the tables it changes.
    """

    name: str
    description: str
    path: Path
    robot: Robot
    timing: Timing
    reference: Reference
    disturbances: tuple[Disturbance, ...]
    payload: Payload | None
    weights: Weights
    robust: Robust
    uncertainty: Uncertainty
    limits: Limits
    stability: Stability = Stability()
    nominal: Nominal = Nominal()
    controller: ControllerOptions = ControllerOptions()
    realism: Realism = Realism()
    bench: Bench = Bench()
    robustness: RobustnessPlan = RobustnessPlan()
    base: str | None = None
    base_changes: tuple[str, ...] = ()

    def replace(self, **changes: Any) -> Scenario:
        """A copy with ``changes``; a group (``timing``, ``limits``, ...) may be given as a mapping of its fields.

        ``scenario.replace(timing={"duration": 2.0}, name="short")`` changes the
        duration and keeps the rest of the timing, as ``dataclasses.replace`` on
        each level would.
        """
        for key, value in changes.items():
            if isinstance(value, Mapping):
                current = getattr(self, key)
                if not dataclasses.is_dataclass(current):
                    raise TypeError(f"Scenario.{key} is not a group of fields: give its new value, not a mapping")
                changes[key] = dataclasses.replace(current, **value)
        return dataclasses.replace(self, **changes)

    @functools.cached_property
    def content_hash(self) -> str:
        """Hash of everything a run of this scenario depends on: its fields (those of its whole ``base``
        chain, as read), the robot card's file and the compiled nominal model.

        The model is hashed compiled (:func:`model_digest`), so that every file the MJCF pulls in (its
        ``<include>`` files, meshes, textures) is covered, wherever it lives. Name, description, file
        path, derivation and the bench and robustness tables are left out (renaming a file does not
        change its runs); ``--resume`` reuses a run only for an equal hash. Computed once per scenario
        object (it compiles the model): a scenario is read again when its files change.
        """
        h = hashlib.sha256()
        for f in dataclasses.fields(self):
            if f.name not in _NOT_HASHED:
                h.update(f.name.encode())
                _hash_value(h, getattr(self, f.name))
        h.update(model_digest(self.robot).encode())
        return h.hexdigest()[:16]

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

    def factors(self, seed: int) -> dict[str, float]:
        """The plant's parameter factors for ``seed`` (:meth:`Uncertainty.factors`)."""
        return self.uncertainty.factors(seed)

    def nominal_model(self) -> NominalModel:
        """The controllers' nominal model: the robot's card, with viscous friction as ``[nominal]`` says."""
        return NominalModel.from_robot(self.robot, viscous_friction=self.nominal.viscous_friction)

    def plant(self, seed: int) -> Plant:
        """The perturbed plant of ``(scenario, seed)``: the same for every controller."""
        return build_plant(self.robot, self.factors(seed), self.timing.physics)

    def plant_from_factors(self, factors: Mapping[str, float]) -> Plant:
        """The plant with the randomised parameters scaled by ``factors`` (a box vertex, say)."""
        return build_plant(self.robot, factors, self.timing.physics)


def model_digest(robot: Robot) -> str:
    """Hash of the robot's compiled nominal model (the MJCF with the card's overrides) and of its card file.

    The compiled model's binary form (MuJoCo's MJB) holds every number the
    compiler read from the MJCF and every file it pulls in (``<include>``,
    meshes, height fields, textures), and no path, so it changes exactly when
    what the plant is built from changes. The card's bytes are added for what
    only the card says (the parsed card is in the scenario's fields too).
    (Within one process MuJoCo caches an asset file by its path and time of
    change: a file rewritten within the same time stamp reads as before.)
    """
    model = robot.spec().compile()
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    h = hashlib.sha256(buffer.tobytes())
    if robot.card_path is not None and robot.card_path.is_file():
        h.update(robot.card_path.read_bytes())
    return h.hexdigest()


def _hash_value(h, value: Any) -> None:
    """Feed ``value`` to the hash ``h`` exactly (floats and arrays by their bits)."""
    if isinstance(value, np.ndarray):
        h.update(str(value.shape).encode())
        h.update(np.ascontiguousarray(value, dtype=float).tobytes())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        h.update(type(value).__name__.encode())
        for f in dataclasses.fields(value):
            h.update(f.name.encode())
            _hash_value(h, getattr(value, f.name))
    elif isinstance(value, dict):
        for k in sorted(value, key=str):
            h.update(str(k).encode())
            _hash_value(h, value[k])
    elif isinstance(value, (list, tuple)):
        h.update(f"[{len(value)}".encode())
        for v in value:
            _hash_value(h, v)
    elif isinstance(value, float):
        h.update(value.hex().encode())
    elif isinstance(value, Path):  # where a file lives does not change what it holds (hashed separately)
        h.update(value.name.encode())
    else:
        h.update(repr(value).encode())

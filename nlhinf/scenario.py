"""What a scenario is: the typed, validated description of a run (no parsing here).

A :class:`Scenario` names the robot, the reference, the disturbances, the
design weights, the robust term (:class:`Robust`), the randomisation of the
plant, the sampling rates and the divergence limits. It sits at the bottom of
the package beside the model, so that every layer may read it; reading and
validating TOML files into it is :mod:`nlhinf.scenarios`, at the top.
"""

from __future__ import annotations

import dataclasses
import hashlib
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .plant import Payload, PhysicsOptions, Plant, build_plant, draw_factors
from .robots import Robot
from .trajectories import Reference
from .weights import Weights

__all__ = [
    "BOUND_NAMES",
    "CONTROLLER_TABLES",
    "Disturbance",
    "LAYER_VARIABLES",
    "PHI_VELOCITIES",
    "Payload",
    "Robust",
    "Scenario",
    "ScenarioError",
]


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
#: :class:`nlhinf.bounds.Bounds` order; ``gamma_d`` may be left out (0).
BOUND_NAMES = ("Q_max", "alpha", "M_bar", "gamma_v", "gamma_d", "gamma_g")
#: ``[robust] phi``: the velocity s in ``phi = gamma_v ||s||^2 + gamma_d ||s|| + gamma_g``.
PHI_VELOCITIES = ("qd", "ed")
#: ``[robust] layer``: the vector w whose norm the boundary layer epsilon measures, as a multiple of B'Px.
LAYER_VARIABLES = {"BtPx": 1.0, "BtdPsi": 2.0}


#: ``[realism] velocity``: where the controller's joint velocity comes from.
VELOCITY_SOURCES = ("true", "difference")
#: Where an encoder sits (:attr:`Realism.encoder_side`).
ENCODER_SIDES = ("motor", "joint")


@dataclass(frozen=True)
class Realism:
    """What stands between the plant and the controller on a real arm; every field off by default.

    All random sequences are drawn from the run's seed (a stream separate from
    the plant's draw), so every controller on a seed meets the same noise.

    Attributes
    ----------
    position_noise : float
        rad, standard deviation of white Gaussian noise on each measured joint position.
    encoder_counts : int
        Counts per revolution of an encoder quantising the measured position (0: none).
    encoder_side : str
        ``"motor"``: the encoder turns with the motor, so a joint's resolution is
        ``2 pi / (counts N)`` with the card's gear ratio N (:attr:`nlhinf.robots.Robot.gear_ratios`;
        the same as ``"joint"`` on a direct drive); ``"joint"``: ``2 pi / counts``.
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
        s, time constant of a first-order lag from the command to the motor torque (0: none),
        discretised exactly over a period.
    torque_limit_scale : float
        Factor on the actuators' torque limits (their ``ctrlrange``; 1: as the model).
        Unlimited actuators stay unlimited.
    """

    position_noise: float = 0.0
    encoder_counts: int = 0
    encoder_side: str = "motor"
    velocity: str = "true"
    velocity_cutoff: float = 0.0
    delay: int = 0
    torque_noise: float = 0.0
    actuator_lag: float = 0.0
    torque_limit_scale: float = 1.0

    @property
    def active(self) -> bool:
        """Whether anything departs from ideal sensing and actuation."""
        return self != Realism()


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
    realism: Realism = Realism()
    #: (parameter, factor) pairs applied on top of the seed's draw (a one-at-a-time robustness axis)
    fixed_factors: tuple[tuple[str, float], ...] = ()
    #: the plants' deviations from nominal as a multiple of the seed's draw, ``1 + s (f - 1)``: the
    #: design still assumes the ±fraction box (a robustness axis; 1: the plain scenario)
    deviation_scale: float = 1.0
    bench_seeds: int | None = None
    bench_controllers: tuple[str, ...] | None = None
    #: the robustness profile ``make bench`` runs for this scenario: (axis, levels) pairs and seeds
    #: (``[robustness]``; :mod:`nlhinf.robustness`)
    robustness: tuple[tuple[str, tuple[float, ...]], ...] = ()
    robustness_seeds: int = 8
    base: str | None = None
    base_changes: tuple[str, ...] = ()

    @property
    def content_hash(self) -> str:
        """Hash of everything a run of this scenario depends on: its fields, the robot card and the MJCF file.

        Name, description and file path are left out (renaming a file does not
        change its runs); ``--resume`` reuses a run only for an equal hash.
        """
        h = hashlib.sha256()
        skip = {
            "name",
            "description",
            "path",
            "base",
            "base_changes",
            "bench_seeds",
            "bench_controllers",
            "robustness",
            "robustness_seeds",
        }
        for f in dataclasses.fields(self):
            if f.name not in skip:
                h.update(f.name.encode())
                _hash_value(h, getattr(self, f.name))
        h.update(self.robot.mjcf_path.read_bytes())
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

    def factors(self, seed: int) -> dict[str, float]:
        """The plant's parameter factors for ``seed``: its draw, then the fixed factors on top."""
        factors = draw_factors(self.randomised, self.fraction, seed)
        if self.deviation_scale != 1.0:
            factors = {k: 1.0 + self.deviation_scale * (f - 1.0) for k, f in factors.items()}
        factors.update(self.fixed_factors)
        return factors

    def plant(self, seed: int) -> Plant:
        """The perturbed plant of ``(scenario, seed)``: the same for every controller."""
        return build_plant(self.robot, self.factors(seed), self.physics)

    def plant_from_factors(self, factors: Mapping[str, float]) -> Plant:
        """The plant with the randomised parameters scaled by ``factors`` (a box vertex, say)."""
        return build_plant(self.robot, factors, self.physics)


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

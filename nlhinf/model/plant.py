"""The perturbed plant: a separately compiled MuJoCo model with drawn parameters.

Each randomised parameter is scaled by an independent factor drawn uniformly
from ``[1 - fraction, 1 + fraction]`` with ``numpy.random.default_rng(seed)``,
in the order of the robot card, and applied to a fresh spec with
:meth:`nlhinf.model.robots.Robot.perturb` (``mujoco.MjSpec``). The same seed always
gives the same plant, whichever controller drives it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .robots import Robot

__all__ = [
    "INTEGRATORS",
    "Payload",
    "PhysicsOptions",
    "Plant",
    "build_plant",
    "compile_perturbed",
    "draw_factors",
    "torque_limits",
]

INTEGRATORS = {
    "euler": "mjINT_EULER",
    "rk4": "mjINT_RK4",
    "implicit": "mjINT_IMPLICIT",
    "implicitfast": "mjINT_IMPLICITFAST",
}


@dataclass(frozen=True)
class PhysicsOptions:
    """MuJoCo's step (s) and integrator (a key of :data:`INTEGRATORS`) for a plant."""

    timestep: float
    integrator: str = "rk4"

    def apply(self, spec: mujoco.MjSpec) -> None:
        spec.option.timestep = self.timestep
        spec.option.integrator = getattr(mujoco.mjtIntegrator, INTEGRATORS[self.integrator])


@dataclass(frozen=True)
class Payload:
    """A payload picked up at the flange during the run, unknown to the controllers.

    At ``time`` the carrier body ``body`` (massless in the MJCF) takes the
    payload's mass, centre of mass ``offset`` (m, in the body's frame) and the
    inertia of a uniform cube of edge ``size`` (m); see :mod:`nlhinf.loop.batch`.
    """

    body: str
    mass: float
    time: float
    offset: tuple[float, float, float]
    size: float


def torque_limits(model: mujoco.MjModel, actuators: list[int], scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The joints' torque limits as the loop applies them: the motors' ``ctrlrange`` times ``scale``.

    The loop clips the joint torque to these and then divides it by the gear (:mod:`nlhinf.loop.batch`),
    so ``ctrlrange`` is read as N m at the joint (every shipped motor has gear 1).

    Parameters
    ----------
    model : mujoco.MjModel
        The compiled model (nominal or plant).
    actuators : list of int
        Actuator ids, card order (n of them).
    scale : float
        :attr:`nlhinf.model.scenario.Realism.torque_limit_scale`.

    Returns
    -------
    lo, hi : ndarray, shape (n,)
        N m; -inf and inf where the motor is unlimited.
    """
    limited = model.actuator_ctrllimited[actuators]
    lo = np.where(limited, model.actuator_ctrlrange[actuators, 0], -np.inf) * scale
    hi = np.where(limited, model.actuator_ctrlrange[actuators, 1], np.inf) * scale
    return lo, hi


def draw_factors(names: tuple[str, ...], fraction: float, seed: int) -> dict[str, float]:
    """Independent uniform factors in ``[1 - fraction, 1 + fraction]`` for ``names``, reproducible per seed."""
    rng = np.random.default_rng(seed)
    draws = rng.uniform(-fraction, fraction, size=len(names))
    return {name: 1.0 + float(x) for name, x in zip(names, draws)}


def _perturbed_spec(robot: Robot, factors: Mapping[str, float], options: PhysicsOptions | None) -> mujoco.MjSpec:
    spec = robot.spec()
    robot.perturb(spec, factors)
    if options is not None:
        options.apply(spec)
    return spec


def compile_perturbed(
    robot: Robot, factors: Mapping[str, float], options: PhysicsOptions | None = None
) -> mujoco.MjModel:
    """Compile the robot's spec with its parameters scaled by ``factors``."""
    return _perturbed_spec(robot, factors, options).compile()


@dataclass
class Plant:
    """The simulated robot of one run.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        The perturbed plant; never seen by a controller.
    factors : dict of str to float
        Drawn scale factor of each randomised parameter.
    parameters : dict of str to float or list of float
        Resulting plant value of every card parameter, by name (units on the
        card; a list for a vector such as a centre of mass).
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    factors: dict[str, float]
    parameters: dict[str, float | list[float]]
    # (body id, mass, ipos, inertia) of the payload carrier before attach_payload
    _carrier: tuple | None = field(default=None, repr=False)

    def attach_payload(self, payload: Payload) -> None:
        """Give the payload's carrier body the payload's mass, centre of mass and inertia.

        The payload is a uniform cube (inertia ``m s^2 / 6`` about each axis)
        rigidly fixed to the flange, so this is the physics of picking it up
        at rest relative to the flange. ``mj_setConst`` then re-derives the
        model's constants (subtree masses, constraint scalings) from the new
        inertia; it runs on a scratch ``MjData`` so the simulation state is
        untouched. :meth:`detach_payload` restores the carrier.
        """
        m = self.model
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, payload.body)
        if self._carrier is None:
            self._carrier = (b, m.body_mass[b].copy(), m.body_ipos[b].copy(), m.body_inertia[b].copy())
        m.body_mass[b] = payload.mass
        m.body_ipos[b] = payload.offset
        m.body_inertia[b] = payload.mass * payload.size**2 / 6.0
        mujoco.mj_setConst(m, mujoco.MjData(m))

    def detach_payload(self) -> None:
        """Undo :meth:`attach_payload` (no-op if nothing is attached)."""
        if self._carrier is not None:
            b, mass, ipos, inertia = self._carrier
            m = self.model
            m.body_mass[b], m.body_ipos[b], m.body_inertia[b] = mass, ipos, inertia
            mujoco.mj_setConst(m, mujoco.MjData(m))
            self._carrier = None


def build_plant(robot: Robot, factors: Mapping[str, float], options: PhysicsOptions | None = None) -> Plant:
    """The plant with the robot's parameters scaled by ``factors`` (a seed's draw, or a box vertex), at home.

    :meth:`nlhinf.model.scenario.Scenario.plant` gives the plant of a (scenario, seed).
    """
    factors = dict(factors)
    spec = _perturbed_spec(robot, factors, options)
    model = spec.compile()
    values = {p.name: p.targets[0].get(spec) for p in robot.parameters.values()}
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, robot.home))
    return Plant(model, data, factors, values)

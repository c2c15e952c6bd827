"""Physics sanity of a scenario's nominal model: what no controller can fix, found before any run.

:func:`sanity_findings` gives two kinds of :class:`Finding` (the rules and their thresholds:
``docs/design.md``, *Physics sanity*):

* ``"torque_limit"``: a joint's torque limit is below the gravity torque its reference needs, so
  the arm cannot be held on the reference whatever the controller does;
* ``"armature"``: a joint's armature is more than half its inertia at home, so the configuration
  dependent inertia the model-based controllers know is the smaller part of it and they hardly differ
  from a constant-gain loop.

Both read the nominal model (the card's MJCF), never a perturbed plant. ``python -m nlhinf check``
prints them; the robot import calls :func:`sanity_findings` on the starter scenario it writes.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..model.dynamics import RigidBodyDynamics
from ..model.plant import Plant, torque_limits
from ..model.scenario import Scenario

__all__ = ["ARMATURE_SHARE", "GRAVITY_SAMPLES", "Finding", "gravity_on_reference", "sanity_findings"]

#: Samples of the reference, evenly spaced over the run's duration (ends included), at which G(q) is taken.
GRAVITY_SAMPLES = 200
#: A joint is armature-dominated when its armature is strictly more than this share of M_ii(q_home).
ARMATURE_SHARE = 0.5


@dataclass(frozen=True)
class Finding:
    """One physics sanity finding on a scenario's nominal model.

    Attributes
    ----------
    kind : str
        ``"torque_limit"`` or ``"armature"``.
    joint : str
        The joint's name (card order).
    message : str
        One line for a reader.
    value : float
        ``"torque_limit"``: |G_i| in N m at the worst sample; ``"armature"``: the armature, kg m^2.
    bound : float
        What ``value`` is held to: the torque limit it crosses, N m; ``ARMATURE_SHARE * M_ii``, kg m^2.
    time : float or None
        s, the reference's time of the worst sample (None for ``"armature"``).
    """

    kind: str
    joint: str
    message: str
    value: float
    bound: float
    time: float | None = None


def sanity_findings(scenario: Scenario) -> list[Finding]:
    """Every physics sanity finding of ``scenario``'s nominal model: torque limits first, then armatures.

    Empty when the arm can be held on its reference and no joint's armature dominates its inertia.
    A finding is a warning: the scenario stays runnable.
    """
    return _torque_findings(scenario) + _armature_findings(scenario)


def _dynamics(scenario: Scenario, model: mujoco.MjModel) -> RigidBodyDynamics:
    # no viscous friction: at zero velocity it adds nothing, and G alone is wanted
    return RigidBodyDynamics(scenario.robot, model, viscous_friction=False)


def _gravity(dyn: RigidBodyDynamics, qs: np.ndarray) -> np.ndarray:
    """G(q) at each configuration of ``qs`` (k, n), shape (k, n), N m: MuJoCo's bias at zero velocity.

    One MuJoCo evaluation per configuration (MuJoCo takes one state per call); the rest is vectorised.
    """
    zero = np.zeros(dyn.n)
    out = np.empty((len(qs), dyn.n))
    for i, q in enumerate(qs):
        dyn.update(q, zero)
        dyn.gravity(out[i])
    return out


def gravity_on_reference(scenario: Scenario, samples: int = GRAVITY_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """The nominal gravity torque along the reference, with the payload from its pickup on.

    Parameters
    ----------
    scenario : Scenario
    samples : int
        Reference samples, evenly spaced over ``[0, duration]``.

    Returns
    -------
    t : ndarray, shape (k,)
        s, the sample times: ``samples`` of them, then again those at or after the payload's pickup
        (with the payload attached to its carrier) when the scenario has one.
    G : ndarray, shape (k, n)
        N m, G(q_r(t)) of the nominal model.
    """
    t = np.linspace(0.0, scenario.timing.duration, samples)
    q_r = scenario.reference.sample(t)[0]
    model = scenario.robot.spec().compile()
    G = _gravity(_dynamics(scenario, model), q_r)
    payload = scenario.payload
    if payload is None:
        return t, G
    after = t >= payload.time
    Plant(model, mujoco.MjData(model), {}, {}).attach_payload(payload)  # the nominal model, with the payload
    return np.concatenate([t, t[after]]), np.concatenate([G, _gravity(_dynamics(scenario, model), q_r[after])])


def _torque_findings(scenario: Scenario) -> list[Finding]:
    """Joints whose gravity torque on the reference lies strictly outside their torque limits."""
    robot = scenario.robot
    model = robot.spec().compile()
    act = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in robot.actuators]
    lo, hi = torque_limits(model, act, scenario.realism.torque_limit_scale)
    if not (np.isfinite(lo).any() or np.isfinite(hi).any()):
        return []  # no limited motor: nothing to find, and no reference to sample
    t, G = gravity_on_reference(scenario)
    # holding the arm at q takes tau = G(q): a finding where G leaves [lo, hi] (strictly) at some sample
    excess = np.maximum(G - hi, lo - G)  # (k, n), N m beyond the nearer limit; inf - inf cannot occur
    worst = excess.argmax(axis=0)
    findings = []
    for i in np.flatnonzero(excess[worst, np.arange(robot.n)] > 0):
        g = G[worst[i], i]
        limit = abs(hi[i] if g > hi[i] else lo[i])  # the limit it leaves: above hi, else below lo
        findings.append(_torque_finding(robot.joints[i], abs(g), limit, float(t[worst[i]])))
    return findings


def _torque_finding(joint: str, need: float, limit: float, time: float) -> Finding:
    message = (
        f"joint {joint!r} needs {need:.3g} N m against gravity on its reference (at t = {time:.3g} s), "
        f"its torque limit is {limit:.3g} N m: it cannot hold the arm"
    )
    return Finding("torque_limit", joint, message, need, limit, time)


def _armature_findings(scenario: Scenario) -> list[Finding]:
    """Joints whose armature is strictly more than :data:`ARMATURE_SHARE` of M_ii at home."""
    robot = scenario.robot
    model = robot.spec().compile()
    home = model.key(robot.home).qpos
    dyn = _dynamics(scenario, model)
    dyn.update(home, np.zeros(robot.n))
    inertia = np.diag(dyn.M).copy()  # kg m^2, the armature included (mj_fullM adds it)
    armature = model.dof_armature[: robot.n]
    bound = ARMATURE_SHARE * inertia
    return [_armature_finding(robot.joints[i], armature[i], inertia[i]) for i in np.flatnonzero(armature > bound)]


def _armature_finding(joint: str, armature: float, inertia: float) -> Finding:
    message = (
        f"joint {joint!r}: armature {armature:.3g} kg m^2 is {armature / inertia:.0%} of its inertia "
        f"{inertia:.3g} kg m^2 at home (the links' {inertia - armature:.3g}): the model-based controllers "
        "hardly differ from a constant-gain loop there"
    )
    return Finding("armature", joint, message, float(armature), float(ARMATURE_SHARE * inertia))

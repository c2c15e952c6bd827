"""The loop's parts, what the lockstep loop (:mod:`nlhinf.loop.batch`) is made of for every run.

Every control period Ts the controller reads the plant's joint state
(``qpos``/``qvel`` of the card's joints at the sampling instant) and the
reference sample, and returns a torque held constant (zero-order hold) while
MuJoCo integrates ``physics_substeps`` steps of ``Ts / physics_substeps``.
Disturbance torques act on the plant (``qfrc_applied``) from their start; the
controller never sees them. Here: the sensing and actuation realism
(:class:`Sensing`), the plant's actuation (:class:`Actuation`), the events
(:func:`scheduled_events`), the reasons a run ends (``docs/runner.md``, *When a
run ends*) and the run's record, the :class:`Tape`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..model.plant import torque_limits
from ..model.scenario import Realism, Scenario

__all__ = [
    "BAD_WARNINGS",
    "Actuation",
    "Sensing",
    "Tape",
    "error_reason",
    "scheduled_events",
    "state_joint",
    "torque_joint",
    "torque_reason",
    "warning_joint",
]


#: SeedSequence spawn keys of the realism knobs' streams (under the run's ``[seed, 0x5EED]``).
_POSITION_STREAM: tuple[int, ...] = ()
_TORQUE_STREAM = (1,)


def _stream(seed: int, key: tuple[int, ...]) -> np.random.Generator:
    """The random stream of one realism knob of the run ``seed``, independent of the others and of the plant's."""
    return np.random.default_rng(np.random.SeedSequence([seed, 0x5EED], spawn_key=key))


class Sensing:
    """Sensing and actuation of b runs (:class:`nlhinf.model.scenario.Realism`), with their seeded noise drawn up front.

    Rows are runs of the lockstep loop (:mod:`nlhinf.loop.batch`), with the same operations on every row.
    """

    def __init__(self, r: Realism, seeds: list[int], N: int, n: int, Ts: float, gear_ratios: tuple[float, ...]) -> None:
        self.r, self.Ts = r, Ts
        # Each run and each knob a stream of its own, none the plant's: turning one knob on leaves every
        # other knob's samples as they were. Position noise keeps the stream it always had (the shipped
        # profiles' numbers stand); torque noise is a child stream of it (SeedSequence spawn key 1).
        pos = [_stream(seed, _POSITION_STREAM) for seed in seeds]
        tau = [_stream(seed, _TORQUE_STREAM) for seed in seeds]
        self.pos_noise = np.stack([g.normal(0.0, r.position_noise, (N, n)) for g in pos]) if r.position_noise else None
        self.tau_noise = np.stack([g.normal(0.0, r.torque_noise, (N, n)) for g in tau]) if r.torque_noise else None
        # the quantum at the joint, per joint: a motor-side encoder's counts divided by the gear ratio
        turns = np.asarray(gear_ratios) if r.encoder_side == "motor" else np.ones(n)
        self.step = 2 * np.pi / (r.encoder_counts * turns) if r.encoder_counts else None
        self._count = np.floor if r.encoder_rounding == "floor" else np.round
        # the velocity filter, exact for its input held over a period: y += a (u - y), a = 1 - exp(-2 pi f_c Ts)
        self.a_vel = 1.0 - math.exp(-2 * math.pi * r.velocity_cutoff * Ts) if r.velocity_cutoff else 1.0
        # The actuator lag: over a period with the command u held, the motor's torque m(t) = u + (m_k - u)
        # exp(-(t - t_k) / T). The plant gets its exact period average, u + (m_k - u) c with
        # c = (T / Ts)(1 - exp(-Ts / T)), and the state moves on to m_{k+1} = u + (m_k - u) exp(-Ts / T).
        # (Holding m_{k+1} over the period, as a discrete lag would, runs half a period ahead of the motor.)
        T = r.actuator_lag
        self.e_lag = math.exp(-Ts / T) if T else 0.0
        self.c_lag = -math.expm1(-Ts / T) * (T / Ts) if T else 0.0
        self.q_meas, self.qd_meas = np.zeros((len(seeds), n)), np.zeros((len(seeds), n))
        self._q_prev: np.ndarray | None = None
        self._motor: np.ndarray | None = None

    def measure(self, k: int, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The measured ``q, qd`` of sample k, shape (b, n), from the true ones."""
        qm = self.q_meas
        qm[:] = q
        if self.pos_noise is not None:
            qm += self.pos_noise[:, k]
        if self.step is not None:
            np.multiply(self._count(qm / self.step), self.step, out=qm)
        if self.r.velocity == "true":
            self.qd_meas[:] = qd
        elif self._q_prev is None:
            self.qd_meas[:] = 0.0  # the arm starts at rest
        else:
            self.qd_meas += self.a_vel * ((qm - self._q_prev) / self.Ts - self.qd_meas)
        self._q_prev = qm.copy()
        return qm, self.qd_meas

    def actuate(self, k: int, tau: np.ndarray) -> np.ndarray:
        """The motors' torques of sample k (before the torque limits), shape (b, n), from the commands so far,
        ``tau`` (b, N, n): the delay line passes the command of sample ``max(0, k - delay)``."""
        u = tau[:, max(0, k - self.r.delay)]
        if not self.r.actuator_lag:
            out = u.copy()
        else:
            if self._motor is None:
                self._motor = u.copy()  # the motors start at the first command, as if at rest under it
            gap = self._motor - u
            out = u + self.c_lag * gap  # the period average (see __init__)
            self._motor = u + self.e_lag * gap
        if self.tau_noise is not None:
            out += self.tau_noise[:, k]
        return out


# MuJoCo's instability warnings. BADCTRL matters as much as the state ones: MuJoCo 4 silently zeroes a
# control above 1e10 in magnitude and goes on, so a runaway would otherwise coast on with zero torque.
BAD_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)


def error_reason(max_error: float) -> str:
    """Why a run whose tracking error passed the limit ended (the tape's ``reason``)."""
    return f"tracking error above limits.max_error = {max_error:g} rad"


#: Where a MuJoCo instability warning points: "... in QACC at DOF 1. ...", "... in CTRL at ACTUATOR 0 ...".
_WARNING_AT = re.compile(r" at (DOF|ACTUATOR) ([0-9]+)")


def warning_joint(message: str, actuators: list[int]) -> int | None:
    """The joint (card index) that a MuJoCo instability warning names, or None if it names none.

    The card's joints are the model's dofs in order, and ``actuators`` its motors' ids in card order.
    """
    at = _WARNING_AT.search(message)
    if at is None:
        return None
    i = int(at.group(2))
    if at.group(1) == "ACTUATOR":
        return actuators.index(i) if i in actuators else None
    return i if i < len(actuators) else None


def state_joint(q: np.ndarray, qd: np.ndarray, q_r: np.ndarray) -> int:
    """The joint that ends a run on its state ``q, qd`` (n,) against the reference ``q_r`` (n,): the first
    non-finite one, else the one of the largest tracking error."""
    bad = np.flatnonzero(~np.isfinite(q) | ~np.isfinite(qd))
    return int(bad[0]) if len(bad) else int(np.abs(q - q_r).argmax())


def torque_joint(tau: np.ndarray) -> int:
    """The joint that ends a run on its command ``tau`` (n,): the first non-finite one, else the largest."""
    bad = np.flatnonzero(~np.isfinite(tau))
    return int(bad[0]) if len(bad) else int(np.abs(tau).argmax())


def torque_reason(peak: float, max_torque: float) -> str:
    """Why a run whose command ``peak`` (N m, or non-finite) failed the limit ended."""
    if not math.isfinite(peak):
        return "non-finite torque"
    return f"commanded torque {peak:.3g} N m above limits.max_torque = {max_torque:g} N m"


@dataclass
class Tape:
    """Time series of one run, sampled at the control instants ``t_k = k Ts``.

    Arrays have ``N`` rows (the number of control periods run; fewer than the
    scenario's if the run diverged) and ``n`` columns (joints, card order).

    Attributes
    ----------
    t : (N,) s
    q, qd : (N, n) rad, rad/s -- the plant's joint state at t_k (the true state)
    q_meas, qd_meas : (N, n) rad, rad/s, or None -- what the controller read at t_k (the state through the
        sensing realism: noise, encoder, velocity filter); None without realism, where it reads the true state
    q_r, qd_r, qdd_r : (N, n) rad, rad/s, rad/s^2 -- reference at t_k
    tau : (N, n) N m -- commanded torque, held over [t_k, t_k + Ts)
    tau_applied : (N, n) N m -- torque after the actuators' ctrlrange
    tau_motor : (N, n) N m -- the motors' torque before the limits (the command, unless realism delays,
        lags or perturbs it)
    tau_dist : (N, n) N m -- disturbance torque at t_k
    robust : (N,) rad/s^2 -- ||Delta v|| of the RNL PID (0 for the others)
    disturbance_start : float or None -- s, the first disturbance or payload pickup
    diverged_joint : int or None -- the joint (card index) whose error, command or MuJoCo warning ended a
        diverged run (:func:`state_joint`, :func:`torque_joint`, :func:`warning_joint`); None if it ran to the
        end, or if MuJoCo's warning named no joint
    """

    scenario: str
    controller: str
    seed: int
    control_rate: float
    joint_names: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_r: np.ndarray
    qd_r: np.ndarray
    qdd_r: np.ndarray
    tau: np.ndarray
    tau_applied: np.ndarray
    tau_motor: np.ndarray
    tau_dist: np.ndarray
    robust: np.ndarray
    diverged: bool
    diverged_time: float | None
    reason: str
    plant_parameters: dict[str, float | list[float]]
    plant_factors: dict[str, float]
    disturbance_start: float | None = field(default=None)
    q_meas: np.ndarray | None = field(default=None)
    qd_meas: np.ndarray | None = field(default=None)
    diverged_joint: int | None = field(default=None)

    @property
    def e(self) -> np.ndarray:
        """Tracking error ``q - q_r``, (N, n), rad."""
        return self.q - self.q_r

    @property
    def ed(self) -> np.ndarray:
        """Velocity error ``qd - qd_r``, (N, n), rad/s."""
        return self.qd - self.qd_r


@dataclass
class Actuation:
    """Where the joints and motors of a plant model are, and their torque limits (after the realism factor)."""

    q: np.ndarray  # views of qpos and qvel on the joints, (n,)
    qd: np.ndarray
    act: list[int]  # actuator ids, card order
    lo: np.ndarray  # N m at the joint, -inf / inf where unlimited
    hi: np.ndarray
    gear: np.ndarray

    @classmethod
    def of(cls, scenario: Scenario, m: mujoco.MjModel, d: mujoco.MjData) -> Actuation:
        robot, n = scenario.robot, scenario.robot.n
        qadr = m.jnt_qposadr[[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in robot.joints]]
        if not np.array_equal(qadr, np.arange(n)) or m.nv != n:
            raise ValueError(f"robot {robot.name}: joints must be the model's first {n} dofs, in order")
        act = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in robot.actuators]
        lo, hi = torque_limits(m, act, scenario.realism.torque_limit_scale)
        return cls(d.qpos[:n], d.qvel[:n], act, lo, hi, m.actuator_gear[act, 0])


def scheduled_events(scenario: Scenario) -> list[tuple[float, int, float]]:
    """(time, joint, torque) of the step torques and, as joint -1, the payload pickup, in time order."""
    events = sorted((dist.start, dist.joint, dist.torque) for dist in scenario.disturbances)
    if scenario.payload is not None:
        events = sorted([*events, (scenario.payload.time, -1, 0.0)])
    return events

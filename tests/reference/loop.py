"""The sampled-data loop of one run, period by period (the oracle's; see tests/reference/__init__.py).

Per control period: read the plant's joint state, end the run if it is
non-finite or off by more than ``limits.max_error``, pass it through the
sensing realism, compute the command, end the run if it is non-finite or
above ``limits.max_torque``, pass it through the actuation realism and the
torque limits, hold it over ``physics_substeps`` ``mj_step`` calls applying
the disturbance steps and the payload pickup due before each step, and end
the run on a MuJoCo warning.
"""

from __future__ import annotations

import mujoco
import numpy as np

from nlhinf.control.controllers import CONTROLLERS, Design
from nlhinf.loop.sim import (
    BAD_WARNINGS,
    Actuation,
    Sensing,
    Tape,
    error_reason,
    scheduled_events,
    torque_reason,
    warning_joint,
)
from nlhinf.model.scenario import Scenario

from .controllers import BUILTIN, ReferenceLaw

SERIES = ("t", "q", "qd", "q_r", "qd_r", "qdd_r", "tau", "tau_applied", "tau_motor", "tau_dist", "robust")


def simulate(*, scenario: Scenario, controller: str, seed: int, design: Design) -> Tape:
    """One run of ``controller`` (a built-in: its reference law; a plugin: its own class) on seed's plant."""
    robot = scenario.robot
    plant = scenario.plant(seed)
    m, d = plant.model, plant.data
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, robot.home))
    nominal = scenario.nominal_model()
    law = ReferenceLaw if controller in BUILTIN else None
    ctrl = law(controller, nominal, design) if law else CONTROLLERS[controller](nominal, design)
    N, n, Ts = scenario.timing.steps, robot.n, scenario.timing.period
    t = np.arange(N) * Ts
    q_r, qd_r, qdd_r = scenario.reference.sample(t)
    real = Sensing(scenario.realism, [seed], N, n, Ts, robot.gear_ratios) if scenario.realism.active else None
    events = scheduled_events(scenario)
    pending = list(events)  # (time, joint, torque), in time order; joint -1: the payload pickup
    z = np.zeros((N, n))
    tape = Tape(
        scenario=scenario.name, controller=controller, seed=seed, control_rate=scenario.timing.control_rate,
        joint_names=robot.joints, t=t, q=z.copy(), qd=z.copy(), q_r=q_r, qd_r=qd_r, qdd_r=qdd_r, tau=z.copy(),
        tau_applied=z.copy(), tau_motor=z.copy(), tau_dist=z.copy(), robust=np.zeros(N), diverged=False,
        diverged_time=None, reason="", plant_parameters=dict(plant.parameters), plant_factors=dict(plant.factors),
        disturbance_start=events[0][0] if events else None,
        q_meas=None if real is None else z.copy(), qd_meas=None if real is None else z.copy(),
    )  # fmt: skip
    io = Actuation.of(scenario, m, d)
    plant.detach_payload()
    messages: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(messages.append)
    try:
        k, reason, joint = N, "", None
        for k in range(N):
            reason = _period(scenario, plant, ctrl, io, real, pending, tape, k, messages)
            if reason:
                k += reason[0]
                reason, joint = reason[1], reason[2]
                break
        else:
            k = N
    finally:
        mujoco.set_mju_user_warning(previous)
        plant.detach_payload()
    if reason:
        tape.diverged, tape.diverged_time, tape.reason, tape.diverged_joint = True, float(k * Ts), reason, joint
    for name in SERIES:
        setattr(tape, name, getattr(tape, name)[:k])
    if real is not None:
        tape.q_meas, tape.qd_meas = tape.q_meas[:k], tape.qd_meas[:k]
    return tape


def _period(scenario, plant, ctrl, io, real, pending, tape, k, messages):
    """Control period k; None, or (samples past k that count, reason, joint) if the run ends in it."""
    limits, d = scenario.limits, plant.data
    tape.q[k], tape.qd[k] = io.q, io.qd
    q, qd = tape.q[k], tape.qd[k]
    if not (np.isfinite(q).all() and np.isfinite(qd).all()):
        return 0, "non-finite state", min(j for j in range(len(q)) if not np.isfinite([q[j], qd[j]]).all())
    if np.abs(q - tape.q_r[k]).max() > limits.max_error:
        return 0, error_reason(limits.max_error), int(np.argmax(np.abs(q - tape.q_r[k])))
    if real is not None:
        q_m, qd_m = real.measure(k, q[None], qd[None])
        q, qd = q_m[0].copy(), qd_m[0].copy()
        tape.q_meas[k], tape.qd_meas[k] = q, qd
    u = np.array(ctrl.compute(q, qd, tape.q_r[k], tape.qd_r[k], tape.qdd_r[k]), dtype=float)
    peak = float(np.abs(u).max())
    if not peak <= limits.max_torque:  # also true for NaN
        bad = [j for j in range(len(u)) if not np.isfinite(u[j])]
        return 0, torque_reason(peak, limits.max_torque), bad[0] if bad else int(np.argmax(np.abs(u)))
    tape.tau[k] = u
    tape.tau_motor[k] = u if real is None else real.actuate(k, tape.tau[None])[0]
    tape.tau_applied[k] = np.clip(tape.tau_motor[k], io.lo, io.hi)
    tape.robust[k] = ctrl.robust_norm
    d.ctrl[io.act] = tape.tau_applied[k] / io.gear
    h = plant.model.opt.timestep
    for s in range(scenario.timing.physics_substeps):
        while pending and d.time >= pending[0][0] - 0.5 * h:  # an event acts from the first step at its time
            _, joint, torque = pending.pop(0)
            if joint < 0:
                plant.attach_payload(scenario.payload)
            else:
                d.qfrc_applied[joint] += torque
        if s == 0:
            tape.tau_dist[k] = d.qfrc_applied[: len(io.q)]
        mujoco.mj_step(plant.model, d)
    warned = [d.warning[w].number for w in BAD_WARNINGS]
    if any(warned):
        # a bad control is this sample's command; a bad state is the end of its period
        why = "MuJoCo: " + (messages[-1] if messages else "unstable simulation")
        return (0 if warned[-1] else 1), why, warning_joint(why, io.act)
    return None

"""nlhinf.loop.metrics on tapes whose answers are known by construction."""

import dataclasses

import numpy as np
import pytest

from nlhinf.loop.metrics import STEADY_WINDOW, compute_metrics
from nlhinf.loop.sim import Tape


def known_tape(**changes):
    """A 1 kHz, 2-joint, 2 s tape: e = 0.01 on joint 0 before 1 s, 0.002 after; joint 1 a ramp."""
    N = 2000
    t = np.arange(N) * 1e-3
    e0 = np.where(t < 1.0, 0.01, 0.002)
    e1 = t * 1e-3
    q_r = np.zeros((N, 2))
    tau = np.ones((N, 2))
    tau[::4, 0] = 3.0  # every fourth command on joint 0 is 3 N m, the others 1 N m
    applied = tau.copy()
    applied[10:60, 0] = 2.5  # 50 commands clipped on joint 0
    base = dict(
        scenario="s",
        controller="pid",
        seed=0,
        control_rate=1000.0,
        joint_names=("a", "b"),
        t=t,
        q=np.stack([e0, e1], axis=1),
        qd=np.zeros((N, 2)),
        q_r=q_r,
        qd_r=np.zeros((N, 2)),
        qdd_r=np.zeros((N, 2)),
        tau=tau,
        tau_applied=applied,
        tau_motor=tau,
        tau_dist=np.zeros((N, 2)),
        robust=np.zeros(N),
        diverged=False,
        diverged_time=None,
        reason="",
        plant_parameters={},
        plant_factors={},
        disturbance_start=1.0,
    )
    return Tape(**{**base, **changes})


def test_metrics_equal_their_definitions_on_a_known_tape():
    m = compute_metrics(known_tape()).values
    assert m["peak_error"] == {"a": 0.01, "b": pytest.approx(1.999e-3, rel=1e-12)}
    # after the first disturbance (1 s) joint 0's error is 0.002, not the 0.01 of before
    assert m["peak_error_after_disturbance"]["a"] == 0.002
    assert m["rms_error"]["a"] == pytest.approx(np.sqrt((0.01**2 + 0.002**2) / 2), rel=1e-12)
    # the last 0.5 s: joint 1's ramp averages to its value at 1.75 s (samples 1500..1999)
    assert m["steady_state_error"]["b"] == pytest.approx(np.mean(np.arange(1500, 2000) * 1e-6), rel=1e-12)
    assert STEADY_WINDOW == 0.5
    assert m["peak_torque"] == {"a": 3.0, "b": 1.0}
    # 500 rises and 500 falls of 2 N m (the last sample is a 1, 1999 % 4 != 0)
    assert m["torque_variation"]["a"] == pytest.approx(2.0 * 999, rel=1e-12) and m["torque_variation"]["b"] == 0.0
    # saturation counts the clipped commands (50 of 2000), whatever the command's size
    assert m["saturation"] == {"a": 50 / 2000, "b": 0.0}
    # the integral of a positive error peaks at its end: 1000 ms of 0.01 and 1000 of 0.002 (rad s);
    # joint 1's ramp t 1e-3 integrates to 1e-6 sum_k k = 1e-6 * 1999 * 2000 / 2 samples, times Ts
    assert m["peak_integral_error"]["a"] == pytest.approx(1.0 * 0.01 + 1.0 * 0.002, rel=1e-12)
    assert m["peak_integral_error"]["b"] == pytest.approx(1e-6 * 1999 * 2000 / 2 * 1e-3, rel=1e-12)


def test_a_tape_without_disturbances_has_no_after_disturbance_peak():
    m = compute_metrics(dataclasses.replace(known_tape(), disturbance_start=None))
    assert m.values["peak_error_after_disturbance"] == {"a": None, "b": None}  # NaN, as JSON writes it
    assert np.isnan(m.array("peak_error_after_disturbance", ["a", "b"])).all()

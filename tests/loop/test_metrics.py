"""nlhinf.loop.metrics on tapes whose answers are known by construction."""

import dataclasses
import warnings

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


#: The metrics of the tracking error: each of |e| (or e squared), so an error and its mirror give the same.
ERROR_METRICS = ("peak_error", "peak_error_after_disturbance", "rms_error", "steady_state_error",
                 "peak_integral_error")  # fmt: skip


def test_the_error_metrics_of_a_mirrored_error_are_the_same():
    """A run below its reference reads as far off as one above it (fresh set 5, l3: a steady-state error
    that averaged the signed e gave 0 for an error swinging about zero). Joint 0 swings +-0.002 rad in the
    steady window, sample by sample; the mirrored tape (q -> -q, e -> -e) gives every error metric the same."""
    tape = known_tape()
    tape.q[1500:, 0] = np.where(np.arange(500) % 2 == 0, 0.002, -0.002)
    mirrored = dataclasses.replace(tape, q=-tape.q)
    m, mm = compute_metrics(tape).values, compute_metrics(mirrored).values
    assert m["steady_state_error"]["a"] == pytest.approx(0.002, rel=1e-12)  # mean |e|, not the mean e of 0
    assert mm["steady_state_error"]["b"] == pytest.approx(np.mean(np.arange(1500, 2000) * 1e-6), rel=1e-12)
    for name in ERROR_METRICS:
        assert mm[name] == pytest.approx(m[name], rel=1e-12), name


def test_a_tape_without_disturbances_has_no_after_disturbance_peak():
    m = compute_metrics(dataclasses.replace(known_tape(), disturbance_start=None))
    assert m.values["peak_error_after_disturbance"] == {"a": None, "b": None}  # NaN, as JSON writes it
    assert np.isnan(m.array("peak_error_after_disturbance", ["a", "b"])).all()


@pytest.mark.parametrize(
    "start, peak", [(np.nextafter(1.0, 0.0), 0.005), (1.0, 0.005), (np.nextafter(1.0, 2.0), 0.002)]
)
def test_the_peak_after_a_disturbance_counts_the_sample_at_its_start(start, peak):
    """peak_error_after_disturbance takes the samples with t >= the first disturbance's start: with 0.005 rad
    at the sample of 1 s (sample 1000), a start at exactly 1 s counts it, one float later leaves it out (the
    0.002 after it), one float earlier counts it as well (and not sample 999's 0.01 a millisecond before)."""
    tape = known_tape(disturbance_start=float(start))
    tape.q[1000, 0] = 0.005
    assert tape.t[1000] == 1.0
    assert compute_metrics(tape).values["peak_error_after_disturbance"]["a"] == peak


def _first(tape, k, **changes):
    """The tape's first k samples (every per-sample array cut), with ``changes``."""
    arrays = {f.name: getattr(tape, f.name) for f in dataclasses.fields(tape)}
    cut = {name: value[:k] for name, value in arrays.items() if isinstance(value, np.ndarray)}
    return dataclasses.replace(tape, **{**cut, **changes})


@pytest.mark.parametrize("rate, error", [(np.nextafter(1.0, 0.0), None), (1.0, 0.01), (np.nextafter(1.0, 2.0), 0.01)])
def test_the_steady_window_counts_a_sample_on_its_edge(rate, error):
    """steady_state_error takes the samples with t >= t_end - 0.5 s + half a period: a run of one sample at
    1 Hz puts the edge on that sample (0 - 0.5 + 0.5 = 0 s), which counts (its 0.01 rad); at one float above
    1 Hz the edge lies just below it (the same mean), at one float below just above it: no sample, NaN."""
    tape = _first(known_tape(), 1, control_rate=float(rate))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the mean of no sample
        got = compute_metrics(tape).array("steady_state_error", ["a"])[0]
    assert np.isnan(got) if error is None else got == error


def test_the_torque_variation_of_a_tape_of_one_sample_is_undefined():
    """torque_variation needs two samples (len(t) > 1): one sample gives NaN, not a variation of 0; two give
    the one step, |1 - 3| = 2 N m on joint a."""
    two, one = _first(known_tape(), 2), _first(known_tape(), 1)
    assert compute_metrics(two).values["torque_variation"] == {"a": 2.0, "b": 0.0}
    assert compute_metrics(one).values["torque_variation"] == {"a": None, "b": None}  # NaN, as JSON writes it

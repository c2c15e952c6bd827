"""The realism and bound conventions of docs/robustness.md, each pinned by value (issue 30, item 7).

The velocity filter is the step-invariant discretisation of a first-order low-pass applied to the backward
difference of the measured positions; torque noise is added after the delay line and the actuator lag, drawn
from a stream of its own; ``compute_bounds``' Q_max is the largest ||qdd_r|| at the control instants, a
sample of the supremum a little below the quintic's closed form.
"""

import math

import numpy as np
import pytest

from nlhinf.loop.sim import Sensing
from nlhinf.model.scenario import Realism

TS = 1e-3


def test_the_velocity_filter_is_step_invariant_on_the_backward_difference():
    """A ramp of slope 1 rad/s read at 1 kHz through the 50 Hz filter: 0 at the first sample (the arm starts
    at rest), then y_k = y_{k-1} + a (1 - y_{k-1}) with a = 1 - exp(-2 pi 50 Ts) = 0.26955..., not the
    forward- or backward-Euler filter's."""
    s = Sensing(Realism(velocity="difference", velocity_cutoff=50.0), [0], 10, 1, TS, (1.0,))
    read = [float(s.measure(k, np.array([[k * TS]]), np.zeros((1, 1)))[1][0, 0]) for k in range(4)]
    a = 1 - math.exp(-2 * math.pi * 50 * TS)
    assert a == pytest.approx(0.2695973, abs=1e-7)
    assert read == pytest.approx([0.0, a, a + a * (1 - a), 1 - (1 - a) ** 3], rel=1e-12)
    assert read[1] == pytest.approx(0.2695973, abs=1e-7)
    w = 2 * math.pi * 50 * TS
    forward, backward = w, w / (1 + w)  # the Euler discretisations' gains: 0.314 and 0.239
    assert abs(read[1] - forward) > 0.04 and abs(read[1] - backward) > 0.03  # another discretisation would show


def test_torque_noise_is_added_after_the_delay_and_the_lag_on_a_stream_of_its_own():
    """With a one-period delay and a 5 ms lag the motors' torque of sample k is the lag's period average of
    the command of sample k - 1, plus that sample's torque noise; the noise is the run's spawn key (1,) stream,
    and turning it on leaves the position noise as it was."""
    lag, sigma = 5e-3, 0.3
    realism = Realism(delay=1, actuator_lag=lag, torque_noise=sigma, position_noise=1e-3)
    s = Sensing(realism, [7], 4, 2, TS, (1.0, 1.0))
    tau = np.array([[[1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0]]])
    out = [s.actuate(k, tau)[0] for k in range(3)]
    noise = np.random.default_rng(np.random.SeedSequence([7, 0x5EED], spawn_key=(1,))).normal(0.0, sigma, (4, 2))
    assert noise[0] == pytest.approx([-0.1619042, -0.2912359], abs=1e-7)
    c, e = -math.expm1(-TS / lag) * lag / TS, math.exp(-TS / lag)
    motor = np.array([1.0, 2.0])  # the lag starts at the first command; the delay line passes u[max(0, k - 1)]
    for k, u in enumerate(tau[0, [0, 0, 1]]):
        expected = u + c * (motor - u) + noise[k]
        motor = u + e * (motor - u)
        assert out[k] == pytest.approx(expected, rel=1e-12)
    plain = Sensing(Realism(position_noise=1e-3), [7], 4, 2, TS, (1.0, 1.0))
    assert np.array_equal(plain.pos_noise, s.pos_noise)  # the position noise's stream is untouched


def test_torque_noise_without_a_lag_leaves_the_command_tape_as_it_is():
    """Without a lag the motors' torque of sample k is the command of sample k - delay plus sample k's noise,
    and the commands themselves stay as the controller wrote them (fresh set 6, L1: the motors' torque taken
    as a view of the command tape wrote each sample's noise into the commands, which the tape records as
    ``tau`` and the delay line reads again: every tested noise ran with a lag, whose path copies)."""
    sigma = 0.3
    s = Sensing(Realism(delay=1, torque_noise=sigma), [7], 4, 2, TS, (1.0, 1.0))
    tau = np.array([[[1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0]]])
    written = tau.copy()
    out = [s.actuate(k, tau)[0].copy() for k in range(4)]
    noise = np.random.default_rng(np.random.SeedSequence([7, 0x5EED], spawn_key=(1,))).normal(0.0, sigma, (4, 2))
    assert np.array_equal(tau, written)
    for k in range(4):
        assert out[k] == pytest.approx(tau[0, max(0, k - 1)] + noise[k], rel=1e-12)


def test_q_max_is_sampled_at_the_control_instants_a_little_below_the_closed_form():
    """The quintic rest-to-rest move of pi/4 on both joints in T = 2 s peaks at ||qdd|| = sqrt(2) (pi/4)
    10/(sqrt(3) T^2) = 1.6031873 rad/s^2; compute_bounds samples it at 1 kHz on two_link (8.8e-7 below) and at
    50 kHz on two_link_paper (6.8e-10 below)."""
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.control.bounds import compute_bounds

    closed = math.sqrt(2) * (math.pi / 4) * 10 / (math.sqrt(3) * 2.0**2)
    assert closed == pytest.approx(1.6031872877, abs=1e-10)
    for name, below in (("two_link", 8.849e-7), ("two_link_paper", 6.83e-10)):
        sc = load_scenario(name)
        sampled = compute_bounds(sc, sc.nominal_model()).Q_max
        assert closed - sampled == pytest.approx(below, rel=1e-3), name

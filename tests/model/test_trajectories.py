"""nlhinf.model.trajectories: the quintic of Section 6 and the smoothed trapezoidal wave of Section 7."""

import numpy as np
import pytest

from nlhinf.model.trajectories import Quintic, SmoothedTrapezoid

DT = 1e-5


def finite_difference_consistency(ref, t):
    q, qd, qdd = ref.sample(t)
    # central differences of smooth pieces: error ~ DT^2 |q'''| / 6 (and one sample at each breakpoint)
    dq = np.gradient(q, DT, axis=0)[1:-1]
    dqd = np.gradient(qd, DT, axis=0)[1:-1]
    return np.abs(dq - qd[1:-1]).max(), np.abs(dqd - qdd[1:-1]).max(), q, qd, qdd


def test_quintic_boundary_values_and_peak_acceleration():
    ref = Quintic(start=(0.0, 0.0), goal=(np.pi / 4, np.pi / 4), duration=2.0)
    q, qd, qdd = ref.sample(np.array([0.0, 1.0, 2.0, 3.0]))
    np.testing.assert_allclose(q[0], 0.0)
    np.testing.assert_allclose(q[1], np.pi / 8, rtol=1e-15)
    np.testing.assert_allclose(q[2:], np.pi / 4, rtol=1e-15)
    np.testing.assert_array_equal(qd[[0, 2, 3]], 0.0)
    np.testing.assert_array_equal(qdd[[0, 2, 3]], 0.0)
    # peak velocity 15 d / (8 T) at mid-move
    assert qd[1, 0] == pytest.approx(15 * (np.pi / 4) / 16, rel=1e-14)
    e1, e2, *_ = finite_difference_consistency(ref, np.arange(0.0, 2.0, DT))
    assert e1 < 1e-8 and e2 < 1e-7


@pytest.fixture
def wave():
    return SmoothedTrapezoid(start=(0.1, -0.5), amplitude=(1.2, -0.6), move_time=(1.5, 1.0), hold_time=0.5, blend=0.25)


def test_smoothed_trapezoid_derivatives_are_consistent_and_acceleration_continuous(wave):
    t = np.arange(0.0, 8.0, DT)
    e1, e2, q, qd, qdd = finite_difference_consistency(wave, t)
    assert e1 < 1e-7 and e2 < 1e-4
    # continuous acceleration: no jump larger than the steepest jerk allows in one step
    jerk = np.abs(np.diff(qdd, axis=0)).max(axis=0) / DT
    A, Tm, f = np.array([1.2, 0.6]), np.array([1.5, 1.0]), 0.25
    a0 = 2 / (f * (1 - f))
    expected_jerk = A * a0 * np.pi / f / Tm**3  # max of d/dt [a0 sin^2(pi tau / f)] A / Tm^2
    np.testing.assert_allclose(jerk, expected_jerk, rtol=1e-3)


def test_smoothed_trapezoid_levels_velocity_and_period(wave):
    Tm, Th = np.array([1.5, 1.0]), 0.5
    P = 2 * (Tm + Th)
    q, qd, qdd = wave.sample(np.array([0.0, 1.5, 1.75, 1.0 + 0.25]))
    np.testing.assert_allclose(q[0], [0.1, -0.5])
    assert q[1, 0] == pytest.approx(1.3, abs=1e-15)  # top of joint 1 after its move
    assert q[3, 1] == pytest.approx(-1.1, abs=1e-15)  # joint 2 moved by -0.6 in 1 s
    # cruise velocity A / (Tm (1 - f))
    _, qd_mid, _ = wave.sample(np.array([0.75]))
    assert qd_mid[0, 0] == pytest.approx(1.2 / (1.5 * 0.75), rel=1e-14)
    t = np.linspace(0, 4, 401)
    for j in range(2):
        a = wave.sample(t)[0][:, j]
        b = wave.sample(t + P[j])[0][:, j]
        np.testing.assert_allclose(a, b, atol=1e-12)


def test_bad_trapezoid_parameters_are_refused():
    with pytest.raises(ValueError, match="blend"):
        SmoothedTrapezoid(start=(0.0,), amplitude=1.0, move_time=1.0, hold_time=0.0, blend=0.7)
    with pytest.raises(ValueError, match="move_time"):
        SmoothedTrapezoid(start=(0.0,), amplitude=1.0, move_time=0.0, hold_time=0.0)


def test_a_blend_of_one_half_is_the_largest_taken_and_is_all_ramp():
    """blend is in (0, 0.5]: 0.5 itself is taken (the move is two sin^2 ramps and no cruise), one float above
    refused, one float below taken. At blend 0.5, a0 = 2 / (f (1 - f)) = 8: over a 1 s move of 1 rad the
    acceleration peaks at 8 rad/s^2 a quarter in, the velocity at a0 f / 2 = 2 rad/s half-way, where q = 0.5
    (a quarter in, q = a0 / 2 (u^2 / 2 - 2 / w^2) with w = 2 pi / f: 1/8 - 1 / (2 pi^2)).
    The closed form is a few flops per sample, so 1e-12 absolute holds it (round-off is ~1e-15 here)."""
    half = SmoothedTrapezoid(start=(0.0,), amplitude=1.0, move_time=1.0, hold_time=0.5, blend=0.5)
    q, qd, qdd = half.sample(np.array([0.25, 0.5, 1.0]))
    np.testing.assert_allclose(q[:, 0], [0.125 - 0.5 / np.pi**2, 0.5, 1.0], atol=1e-12)
    np.testing.assert_allclose(qd[:, 0], [1.0, 2.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(qdd[:, 0], [8.0, 0.0, 0.0], atol=1e-12)
    SmoothedTrapezoid(start=(0.0,), amplitude=1.0, move_time=1.0, hold_time=0.5, blend=np.nextafter(0.5, 0.0))
    with pytest.raises(ValueError, match=r"blend must be in \(0, 0.5\]"):
        SmoothedTrapezoid(start=(0.0,), amplitude=1.0, move_time=1.0, hold_time=0.5, blend=np.nextafter(0.5, 1.0))


TINY = np.nextafter(0.0, 1.0)


@pytest.mark.parametrize("duration, ok", [(-TINY, False), (0.0, False), (TINY, True)])
def test_a_quintic_needs_a_positive_duration(duration, ok):
    """Quintic's rule, duration > 0: 0 and one float below are refused, the least positive float is a move."""
    if ok:
        assert Quintic((0.0,), (1.0,), duration).duration == duration
    else:
        with pytest.raises(ValueError, match="reference duration must be positive"):
            Quintic((0.0,), (1.0,), duration)


@pytest.mark.parametrize("blend, ok", [(-TINY, False), (0.0, False), (TINY, True)])
def test_a_trapezoids_blend_must_be_above_zero(blend, ok):
    """SmoothedTrapezoid's rule 0 < blend <= 0.5 at its lower end: a blend of 0 (no ramp: an infinite
    acceleration) and one float below are refused, the least positive float is taken."""
    if ok:
        assert SmoothedTrapezoid((0.0,), 1.0, 1.0, 0.5, blend=blend).blend == blend
    else:
        with pytest.raises(ValueError, match=r"reference blend must be in \(0, 0.5\]"):
            SmoothedTrapezoid((0.0,), 1.0, 1.0, 0.5, blend=blend)


@pytest.mark.parametrize("delay", [0.5, 1.25])
def test_a_delayed_trapezoid_rests_at_its_start_until_the_delay_and_then_is_the_undelayed_wave(wave, delay):
    """``delay`` (s) is an initial rest: until t = delay the reference is at ``start`` with no velocity or
    acceleration, and from then on it is the undelayed wave shifted by the delay, sample for sample (the
    shipped scenarios all have delay 0, so only this test reaches the shift)."""
    import dataclasses

    late = dataclasses.replace(wave, delay=delay)
    before = np.linspace(0.0, delay, 7, endpoint=False)
    q, qd, qdd = late.sample(before)
    np.testing.assert_array_equal(q, np.broadcast_to([0.1, -0.5], q.shape))
    np.testing.assert_array_equal(qd, 0.0)
    np.testing.assert_array_equal(qdd, 0.0)
    t = np.linspace(0.0, 6.0, 601)
    # (t + delay) - delay is t to within one rounding: the same wave to 1e-12 rad, and visibly not the wave
    # started early, which leads by 2 delay
    for a, b in zip(late.sample(t + delay), wave.sample(t)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    early = wave.sample(t + 2 * delay)[0]
    assert np.abs(late.sample(t + delay)[0] - early).max() > 0.1

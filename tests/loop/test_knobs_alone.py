"""nlhinf.loop: each realism knob alone, every other at its neutral default, changes what it says and nothing else.

A 30 ms ``pid`` run of ``two_link`` on seed 0 with one knob on is set beside the plain run. A sensing knob
(position noise, encoder, differenced velocity) changes only what the controller reads: the motors get its
commands as written. An actuation knob (delay, torque noise, lag, torque limits) changes only what the motors
give the plant: the controller reads the true state. Neither moves the plant's draw, and both runs start from
the same state, so the first command differs only where the controller reads differently. A knob that only
qualifies another (the encoder's side and rounding without counts, the velocity filter's cut-off without the
difference) changes nothing, or is refused; and the 2-link's motors are unlimited, so a torque limit scale
alone changes nothing there (the RM-10's limits scale, checked on its model).
"""

import math

import numpy as np
import pytest

from nlhinf.errors import ScenarioError
from nlhinf.loop.sim import simulate
from nlhinf.model.plant import torque_limits
from nlhinf.model.robots import load_robot
from nlhinf.model.scenario import Realism, validate

TS, SEED = 1e-3, 0


@pytest.fixture(scope="module")
def short(two_link):
    return two_link.replace(timing=dict(duration=0.03))


@pytest.fixture(scope="module")
def plain(short, two_link_design):
    return simulate(scenario=short, controller="pid", seed=SEED, design=two_link_design)


def _alone(short, design, **knob):
    sc = short.replace(realism=knob)
    validate(sc)  # every knob's level is one a file may write
    assert sc.factors(SEED) == short.factors(SEED)  # realism never moves the plant's draw
    return simulate(scenario=sc, controller="pid", seed=SEED, design=design)


def _reads_the_truth(tape):
    return tape.q_meas is None or (np.array_equal(tape.q_meas, tape.q) and np.array_equal(tape.qd_meas, tape.qd))


def _stream(key, sigma, shape):
    """The run's noise stream of ``key`` (position: (), torque: (1,); docs/robustness.md)."""
    return np.random.default_rng(np.random.SeedSequence([SEED, 0x5EED], spawn_key=key)).normal(0.0, sigma, shape)


@pytest.mark.parametrize(
    "knob",
    [dict(position_noise=1e-3), dict(encoder_counts=4096), dict(velocity="difference")],
    ids=lambda k: next(iter(k)),
)
def test_a_sensing_knob_alone_changes_what_the_controller_reads_and_not_the_motors(short, two_link_design, plain,
                                                                                  knob):  # fmt: skip
    """The plant starts at home in both runs (q[0] equal bit for bit); the controller's reading of it is the
    knob's: q + the position stream's draw (to 1e-15 rad, one rounding of q + n), the nearest multiple of
    2 pi / 4096 (gear 1 on the 2-link, so motor side is joint side: within half a step), or the true position
    with the backward difference over Ts for the velocity (0 at the first sample: the arm starts at rest,
    to 1e-12 relative). The motors give the plant the commands exactly as written (no delay, lag, noise or
    limit): tau_motor == tau_applied == tau, bit for bit."""
    tape = _alone(short, two_link_design, **knob)
    np.testing.assert_array_equal(tape.q[0], plain.q[0])
    np.testing.assert_array_equal(tape.tau_motor, tape.tau)
    np.testing.assert_array_equal(tape.tau_applied, tape.tau)
    if "position_noise" in knob:
        np.testing.assert_allclose(tape.q_meas - tape.q, _stream((), 1e-3, tape.q.shape), rtol=0, atol=1e-15)
        np.testing.assert_array_equal(tape.qd_meas, tape.qd)
    elif "encoder_counts" in knob:
        step = 2 * math.pi / 4096
        np.testing.assert_array_equal(tape.q_meas, np.round(tape.q / step) * step)
        assert np.abs(tape.q_meas - tape.q).max() <= step / 2 and np.abs(tape.q_meas - tape.q).max() > step / 10
        np.testing.assert_array_equal(tape.qd_meas, tape.qd)
    else:
        np.testing.assert_array_equal(tape.q_meas, tape.q)
        np.testing.assert_array_equal(tape.qd_meas[0], [0.0, 0.0])
        np.testing.assert_allclose(tape.qd_meas[1:], np.diff(tape.q, axis=0) / TS, rtol=1e-12, atol=1e-15)
    assert not np.array_equal(tape.tau, plain.tau)  # what it reads, it acts on


@pytest.mark.parametrize(
    "knob", [dict(delay=3), dict(torque_noise=0.3), dict(actuator_lag=5e-3)], ids=lambda k: next(iter(k))
)
def test_an_actuation_knob_alone_changes_what_the_motors_give_and_not_what_is_read(short, two_link_design, plain,
                                                                                   knob):  # fmt: skip
    """The controller reads the true state, so its first command is the plain run's, bit for bit. Then: the
    delay line starts full of that command and passes tau[k - 3] (exactly), so the plant's first step is the
    plain run's and q[1] is too, the runs parting from q[2] on; torque noise adds the (1,) stream's draw to
    each command (to 1e-12 N m); a 5 ms lag starts at the first command (its period average of a held command
    is that command: q[1] is the plain run's) and then gives u + (m - u)(T/Ts)(1 - e^(-Ts/T)) with the motor
    moving on to u + (m - u) e^(-Ts/T) (to 1e-12 relative)."""
    tape = _alone(short, two_link_design, **knob)
    assert _reads_the_truth(tape)
    np.testing.assert_array_equal(tape.tau[0], plain.tau[0])
    np.testing.assert_array_equal(tape.tau_applied, tape.tau_motor)  # unlimited motors
    if "delay" in knob:
        np.testing.assert_array_equal(tape.tau_motor, tape.tau[np.maximum(np.arange(len(tape.t)) - 3, 0)])
        np.testing.assert_array_equal(tape.q[:2], plain.q[:2])
        assert not np.array_equal(tape.q[2], plain.q[2])
    elif "torque_noise" in knob:
        np.testing.assert_allclose(tape.tau_motor - tape.tau, _stream((1,), 0.3, tape.tau.shape), rtol=0, atol=1e-12)
        assert not np.array_equal(tape.q[1], plain.q[1])
    else:
        T = 5e-3
        c, e = -math.expm1(-TS / T) * T / TS, math.exp(-TS / T)
        motor, want = tape.tau[0], []
        for u in tape.tau:
            want.append(u + c * (motor - u))
            motor = u + e * (motor - u)
        np.testing.assert_allclose(tape.tau_motor, want, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(tape.q[:2], plain.q[:2])
        assert not np.array_equal(tape.q[2], plain.q[2])


@pytest.mark.parametrize(
    "knob", [dict(encoder_side="joint"), dict(encoder_rounding="floor"), dict(torque_limit_scale=0.5)],
    ids=lambda k: next(iter(k)),
)  # fmt: skip
def test_a_knob_that_qualifies_another_or_an_absent_limit_changes_nothing_alone(short, two_link_design, plain, knob):
    """Without encoder counts the side and rounding have no encoder to act on; the 2-link's motors have no
    ctrlrange (ctrllimited false), which a scale leaves unlimited: the run is the plain one, bit for bit."""
    tape = _alone(short, two_link_design, **knob)
    assert Realism(**knob).active and _reads_the_truth(tape)
    for name in ("q", "qd", "tau", "tau_motor", "tau_applied"):
        np.testing.assert_array_equal(getattr(tape, name), getattr(plain, name), err_msg=name)


def test_the_velocity_cutoff_alone_is_refused_and_the_torque_limit_scale_scales_a_limited_arm(short):
    """A cut-off filters the differenced velocity: with the true velocity it is refused in one line, 0 (its
    neutral level) is not; on the RM-10 (limited motors) a scale of 0.5 halves each limit exactly (a product by
    a power of two) and the 2-link's stay infinite."""
    with pytest.raises(ScenarioError) as info:
        validate(short.replace(realism=dict(velocity_cutoff=math.nextafter(0.0, 1.0))))
    assert str(info.value) == 'realism.velocity_cutoff filters the difference: set realism.velocity = "difference"'
    validate(short.replace(realism=dict(velocity_cutoff=0.0)))
    rm10 = load_robot("rm10")
    model = rm10.spec().compile()
    ids = [model.actuator(a).id for a in rm10.actuators]
    lo, hi = torque_limits(model, ids, 0.5)
    np.testing.assert_array_equal(hi, 0.5 * model.actuator_ctrlrange[ids, 1])
    np.testing.assert_array_equal(lo, 0.5 * model.actuator_ctrlrange[ids, 0])
    assert hi.tolist() == [500.0, 1000.0, 350.0, 100.0, 90.0, 40.0]  # mjcf/rm10.xml's ctrlrange, halved
    two = short.robot.spec().compile()
    assert np.all(np.isinf(torque_limits(two, [0, 1], 0.5)[1]))

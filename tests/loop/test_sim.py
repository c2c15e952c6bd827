"""nlhinf.loop.sim and nlhinf.control.controllers in closed loop: tracking, disturbance rejection, the loop itself."""

import dataclasses

import numpy as np
import pytest

from nlhinf.control.controllers import CONTROLLERS
from nlhinf.design.checked import make_design
from nlhinf.loop.metrics import compute_metrics
from nlhinf.loop.sim import simulate
from nlhinf.model.dynamics import NominalModel


def nominal_plant(scenario, **changes):
    """The scenario with the plant equal to the nominal model (nothing randomised)."""
    return scenario.replace(**changes, uncertainty=dict(parameters=()))


def weights(scenario, integral=True):
    w = scenario.weights
    w1, w2, w3, wu = (float(np.sqrt(b[0, 0])) for b in (w.Q1, w.Q2, w.Q3, w.R))
    return w1, w2, (w3 if integral else 0.0), wu


@pytest.mark.parametrize("controller", list(CONTROLLERS))
def test_every_controller_tracks_the_quintic_on_the_nominal_plant(two_link, two_link_design, controller):
    sc = nominal_plant(two_link, disturbances=(), timing=dict(duration=3.0))
    tape = simulate(scenario=sc, controller=controller, seed=0, design=two_link_design)
    assert not tape.diverged
    # With a perfect model the only error source is the zero-order hold: the held
    # acceleration command lags the reference's by Ts/2 * |jerk| on average over a
    # period (60 d / T^3 at most for the quintic). The loop's bandwidth (~1/wu^2 =
    # 120 per s) is far above the quintic's (1/T), so the error tracks that slowly
    # varying lag quasi-statically, e = lag / K_P, with K_P >= a / (wu^2 lambda_max(M))
    # along the path: no overshoot factor. The RNL PID's boundary layer adds gain on
    # top of K_P, so the same bound holds for it (loosely: its error is far smaller).
    w1, w2, w3, wu = weights(sc, integral=controller != "nlpd")
    a = np.sqrt(w2**2 + 2 * w1 * w3) / w1
    nominal = NominalModel.from_robot(sc.robot)
    lam = 0.0
    for q in tape.q_r[::100]:
        nominal.update(q, np.zeros(2))
        lam = max(lam, np.linalg.eigvalsh(nominal.M).max())
    jerk = 60 * (np.pi / 4) / 2.0**3
    bound = 0.5 * sc.timing.period * jerk / (a / (wu**2 * lam))
    peak = np.abs(tape.e).max()
    assert peak < bound, (peak, bound)
    if controller != "rnlpid":  # the bound is tight where K_P is the only gain: within 40 % of the peak
        assert peak > 0.6 * bound, (peak, bound)


@pytest.fixture(scope="module")
def nominal_nlpd(two_link, two_link_design):
    """The NL PD on the nominal plant, the whole 5 s with both steps: two tests read it."""
    return simulate(scenario=nominal_plant(two_link), controller="nlpd", seed=0, design=two_link_design)


def test_nl_pd_keeps_the_predicted_steady_state_error_under_step_torques(two_link, nominal_nlpd):
    sc = nominal_plant(two_link)
    tape = nominal_nlpd
    # At rest C = 0, so M K_P = (w2/w1) / wu^2 I and M edd = -M K_P e + tau_d
    # settles at e = wu^2 w1 / w2 tau_d; the slowest mode (s + w2/w1) has
    # decayed to e^-7.5 of its start 3.75 s after the last step.
    w1, w2, _, wu = weights(sc)
    expected = wu**2 * w1 / w2 * np.array([7.0, 2.0])
    np.testing.assert_allclose(tape.e[-1], expected, rtol=1e-2)
    ss = compute_metrics(tape).values["steady_state_error"]
    assert ss["shoulder"] == pytest.approx(expected[0], rel=1e-2)


def test_nl_pid_drives_the_steady_state_error_to_zero(two_link, two_link_design, nominal_nlpd):
    sc = nominal_plant(two_link)
    pd = nominal_nlpd
    pid = simulate(scenario=sc, controller="nlpid", seed=0, design=two_link_design)
    # integral action: its slowest poles, roots of s^2 + a s + w3/w1 (Re = -1.73),
    # leave e^-6.5 of the offset 3.75 s after the last step
    assert np.abs(pid.e[-500:]).max() < 1e-2 * np.abs(pd.e[-1]).min()


def test_rnl_pid_drives_the_steady_state_error_to_zero(two_link, two_link_design):
    sc = nominal_plant(two_link, timing=dict(duration=10.0))
    tape = simulate(scenario=sc, controller="rnlpid", seed=0, design=two_link_design)
    e5, e10 = np.abs(tape.e[5000]), np.abs(tape.e[-1])
    # the robust term's high gain inside its boundary layer slows the integral
    # mode (time constant ~2 s) but it still converges: a bias would not decay
    assert np.all(e10 < e5 / 3)
    assert e10.max() < 1e-2 * 2.9e-2  # NL PD's offset on joint 1, test above


@pytest.mark.parametrize("controller", ["nlpid", "rnlpid"])
def test_same_seed_gives_bit_identical_tapes(two_link, two_link_design, controller):
    sc = two_link.replace(timing=dict(duration=1.5))
    a = simulate(scenario=sc, controller=controller, seed=11, design=two_link_design)
    b = simulate(scenario=sc, controller=controller, seed=11, design=two_link_design)
    for field in ("q", "qd", "tau", "tau_dist", "robust"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert a.plant_parameters == b.plant_parameters


def test_design_is_deterministic(two_link, two_link_design):
    again = make_design(two_link)
    assert again.bounds == two_link_design.bounds
    assert np.array_equal(again.nlpid.T, two_link_design.nlpid.T)


def test_results_converge_as_the_physics_step_shrinks(two_link, two_link_design):
    tapes = [
        simulate(
            scenario=two_link.replace(timing=dict(physics_substeps=s, duration=2.5)),
            controller="nlpid",
            seed=2,
            design=two_link_design,
        )
        for s in (1, 2, 4, 8)
    ]
    diffs = [np.abs(a.q - b.q).max() for a, b in zip(tapes, tapes[1:])]
    # RK4: the change from halving the step shrinks (by ~2^4) and ends at rounding level
    assert diffs[0] > diffs[1] > diffs[2] or diffs[2] < 1e-13
    assert diffs[1] < diffs[0] / 8
    assert diffs[2] < 1e-11


def test_disturbance_appears_at_its_start_time_on_its_joint(two_link, two_link_design):
    tape = simulate(
        scenario=two_link.replace(timing=dict(duration=1.5)), controller="pid", seed=0, design=two_link_design
    )
    k_e, k_s = int(0.75 * 1000), int(1.25 * 1000)
    np.testing.assert_array_equal(tape.tau_dist[k_e - 1], [0.0, 0.0])
    np.testing.assert_array_equal(tape.tau_dist[k_e], [0.0, 2.0])
    np.testing.assert_array_equal(tape.tau_dist[k_s], [7.0, 2.0])


def test_divergence_ends_the_run_cleanly(paper, two_link_design):
    sc = paper.replace(timing=dict(control_rate=1000.0, physics_substeps=4))
    design = make_design(sc)
    tape = simulate(scenario=sc, controller="nlpid", seed=0, design=design)
    assert tape.diverged and tape.diverged_time is not None
    assert 0 < tape.diverged_time < 0.1
    assert len(tape.t) == pytest.approx(tape.diverged_time * 1000, abs=1)
    m = compute_metrics(tape)
    assert m.diverged is True and m.diverged_reason
    assert m.diverged_joint in sc.robot.joints and tape.diverged_joint is not None
    assert np.isfinite(tape.q).all()


class _Runaway(CONTROLLERS["pid"]):
    """A controller whose divergence time is known: it commands ``torque(k)`` on joint 1 at sample k."""

    name = "runaway"
    torque = staticmethod(lambda k: 2.0**k)

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        k = getattr(self, "_k", 0)
        self._k = k + 1
        tau = np.zeros(self.n)
        tau[0] = self.torque(k)
        return tau


@pytest.mark.parametrize(
    "torque, max_torque, k_div, cause",
    [
        # doubling from 1 N m: 2^14 = 16384 is the first command above the 2-link's 1e4 N m
        (lambda k: 2.0**k, 1e4, 14, "above limits.max_torque = 10000"),
        # a spike of 2e10 N m at sample 20 with no torque limit: MuJoCo flags it (BADCTRL, > 1e10)
        # rather than silently zeroing it
        (lambda k: 2e10 if k == 20 else 0.0, 1e30, 20, "CTRL"),
        (lambda k: float("nan") if k == 20 else 0.0, 1e4, 20, "non-finite torque"),
    ],
)
def test_a_runaway_is_caught_at_the_sample_where_it_happens(
    two_link, two_link_design, monkeypatch, torque, max_torque, k_div, cause
):
    monkeypatch.setitem(CONTROLLERS, "runaway", type("R", (_Runaway,), {"torque": staticmethod(torque)}))
    sc = two_link.replace(limits=dict(max_torque=max_torque, max_error=1e30), timing=dict(duration=0.1))
    tape = simulate(scenario=sc, controller="runaway", seed=0, design=two_link_design)
    assert tape.diverged and cause in tape.reason, tape.reason
    assert tape.diverged_joint == 0  # the command on joint 0 ended it (for CTRL: MuJoCo's "at ACTUATOR 0")
    assert len(tape.t) == k_div and tape.diverged_time == pytest.approx(k_div * sc.timing.period, rel=1e-12)
    # every recorded command is the controller's, up to the one before the runaway
    np.testing.assert_array_equal(tape.tau[:, 0], [torque(k) for k in range(k_div)])


@pytest.mark.parametrize("batch", [1, 2, 9], ids=["alone", "small_path", "numpy_path"])
@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["positive", "negative"])
def test_a_command_ends_the_run_only_past_max_torque_at_either_sign(
    two_link, two_link_design, monkeypatch, sign, batch
):
    """|tau| <= max_torque is allowed: a ramp of k N m (either sign) under max_torque = 14 N m commands 14 at
    sample 14 and is ended at 15; one ulp below 14 it is ended at 14. Alone, the check's few-numbers path
    (Python's max and min) decides; beside runs that spike to 100 N m at sample 14, the per-run check does
    (two runs: the few-numbers path sends it there, nine: numpy's)."""
    from nlhinf.loop.batch import simulate_batch

    monkeypatch.setitem(CONTROLLERS, "runaway", type("R", (_Runaway,), {"torque": staticmethod(lambda k: sign * k)}))
    spike = staticmethod(lambda k: 100.0 if k >= 14 else 0.0)
    monkeypatch.setitem(CONTROLLERS, "spike", type("S", (_Runaway,), {"name": "spike", "torque": spike}))
    for limit, k_div in ((14.0, 15), (float(np.nextafter(14.0, 0.0)), 14)):
        sc = two_link.replace(limits=dict(max_torque=limit, max_error=1e30), timing=dict(duration=0.05))
        runs = [("runaway", 0)] + [("spike", s) for s in range(1, batch)]
        tapes = simulate_batch(scenario=sc, runs=runs, design=two_link_design)
        assert all(len(t.t) == 14 and t.diverged for t in tapes[1:])  # the spikes end at 14 whatever the limit
        tape = tapes[0]
        assert tape.diverged and "above limits.max_torque" in tape.reason, tape.reason
        assert len(tape.t) == k_div and tape.diverged_joint == 0, (limit, len(tape.t))
        np.testing.assert_array_equal(tape.tau[:, 0], sign * np.arange(k_div))


def _with_realism(scenario, **fields):
    from nlhinf.model.scenario import Realism

    return dataclasses.replace(scenario, realism=Realism(**fields))


def test_realism_off_reproduces_the_plain_run_bit_for_bit(two_link, two_link_design):
    sc = two_link.replace(timing=dict(duration=1.3))
    plain = simulate(scenario=sc, controller="nlpid", seed=2, design=two_link_design)
    zero = simulate(
        scenario=_with_realism(sc, delay=0, position_noise=0.0), controller="nlpid", seed=2, design=two_link_design
    )
    np.testing.assert_array_equal(plain.q, zero.q)
    np.testing.assert_array_equal(plain.tau, zero.tau)


def test_a_delay_of_d_periods_applies_each_command_d_periods_late(two_link, two_link_design):
    sc = _with_realism(two_link.replace(timing=dict(duration=0.5)), delay=3)
    tape = simulate(scenario=sc, controller="pid", seed=0, design=two_link_design)
    np.testing.assert_array_equal(tape.tau_motor[3:], tape.tau[:-3])
    np.testing.assert_array_equal(tape.tau_motor[:3], np.repeat(tape.tau[:1], 3, axis=0))  # starts full


def test_sensing_models_measure_what_they_say():
    from nlhinf.loop.sim import Sensing
    from nlhinf.model.scenario import Realism

    Ts, N = 1e-3, 20000
    q = np.sin(np.linspace(0, 3, N))[:, None] * np.array([1.0, -0.5])
    # noise: paired (the same for every controller on a seed), of the stated spread
    a, b = (Sensing(Realism(position_noise=1e-3), seeds=[4], N=N, n=2, Ts=Ts, gear_ratios=(1.0, 1.0)) for _ in range(2))
    np.testing.assert_array_equal(a.pos_noise, b.pos_noise)
    assert np.std(a.pos_noise) == pytest.approx(1e-3, rel=0.02)
    # an encoder of 4096 counts per revolution: every reading is a multiple of its step, within half a step
    # (on the motor shaft of gears 1 and 100, the second joint's step is 100 times finer; on the joint side not)
    for side, ratios in (("motor", (1.0, 100.0)), ("joint", (1.0, 1.0))):
        enc = Sensing(Realism(encoder_counts=4096, encoder_side=side), seeds=[0], N=N, n=2, Ts=Ts, gear_ratios=(1, 100))
        step = 2 * np.pi / (4096 * np.array(ratios))
        for k in range(0, N, 997):
            qm, _ = enc.measure(k, q[k], np.zeros(2))
            np.testing.assert_allclose(qm / step, np.round(qm / step), atol=1e-9)
            assert np.all(np.abs(qm - q[k]) <= step / 2 + 1e-15)
    # velocity as the unfiltered difference of the measured positions
    diff = Sensing(Realism(velocity="difference"), seeds=[0], N=N, n=2, Ts=Ts, gear_ratios=(1.0, 1.0))
    diff.measure(0, q[0], np.zeros(2))
    _, qd = diff.measure(1, q[1], np.zeros(2))
    np.testing.assert_allclose(qd[0], (q[1] - q[0]) / Ts, rtol=1e-12)  # one run: row 0


def test_the_encoder_rounds_to_the_nearest_count_or_floors_to_the_count_below(tmp_path):
    """encoder_rounding = "nearest" (the default): within half a step; "floor" (an incremental encoder's count of
    the lines passed): the multiple of the step at or below the position, also for negative angles. A scenario
    file sets it, and a value that is neither is refused."""
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.errors import ScenarioError
    from nlhinf.loop.sim import Sensing
    from nlhinf.model.scenario import Realism

    step = 2 * np.pi / 1000
    q = np.array([2.3 * step, -2.3 * step, 2.7 * step, -2.7 * step])
    want = {"nearest": [2, -2, 3, -3], "floor": [2, -3, 2, -3]}
    for rounding, counts in want.items():
        enc = Sensing(
            Realism(encoder_counts=1000, encoder_side="joint", encoder_rounding=rounding),
            seeds=[0], N=1, n=4, Ts=1e-3, gear_ratios=(1.0,) * 4,
        )  # fmt: skip
        qm, _ = enc.measure(0, q, np.zeros(4))
        np.testing.assert_array_equal(qm[0], np.array(counts) * step)
    path = tmp_path / "floor.toml"
    path.write_text('base = "two_link"\nname = "floor"\n[realism]\nencoder_counts = 4096\nencoder_rounding = "floor"\n')
    assert load_scenario(path).realism.encoder_rounding == "floor"
    assert load_scenario("two_link").realism.encoder_rounding == "nearest"
    path.write_text('base = "two_link"\nname = "floor"\n[realism]\nencoder_rounding = "down"\n')
    with pytest.raises(ScenarioError, match="encoder_rounding"):
        load_scenario(path)


def test_an_actuator_lag_gives_the_plant_the_exact_period_average_of_a_first_order_lag():
    """A unit step commanded at t = Ts (sample 1) through a lag of time constant T: the continuous motor torque
    is m(t) = 1 - exp(-(t - Ts) / T), and over period k (from k Ts) the plant gets its average,
    1 - (T / Ts)(exp(-(k - 1) Ts / T) - exp(-k Ts / T)); so the impulse delivered up to any period's end is the
    lag's integral, t' - T (1 - exp(-t' / T)) with t' the time since the step. (Holding the end-of-period value
    over the period, a discrete lag, is half a period ahead: 0.049 instead of 0.025 in period 1.)"""
    from nlhinf.loop.sim import Sensing
    from nlhinf.model.scenario import Realism

    Ts, T = 1e-3, 0.02
    lag = Sensing(Realism(actuator_lag=T), seeds=[0], N=100, n=1, Ts=Ts, gear_ratios=(1.0,))
    commands = np.ones((1, 100, 1))  # the history of commands: at rest, then a unit step
    commands[0, 0] = 0.0
    assert lag.actuate(0, commands)[0, 0] == 0.0  # the motor starts at the first command
    k = np.arange(1, 60)
    out = np.array([lag.actuate(i, commands)[0, 0] for i in k])
    np.testing.assert_allclose(out, 1 - (T / Ts) * (np.exp(-(k - 1) * Ts / T) - np.exp(-k * Ts / T)), rtol=1e-12)
    since = k * Ts
    np.testing.assert_allclose(np.cumsum(out) * Ts, since - T * (1 - np.exp(-since / T)), rtol=1e-12)


def test_turning_torque_noise_on_leaves_the_position_noise_unchanged_bit_for_bit(two_link, two_link_design):
    """Each knob its own stream: the position noise with torque noise on is the one without, and the torque
    noise with position noise on is the one without; in a run (single and batched loops alike) the controller
    reads q + the position-noise stream's own draw, whatever the torque noise."""
    from nlhinf.loop.batch import simulate_batch
    from nlhinf.loop.sim import Sensing
    from nlhinf.model.scenario import Realism

    N, n = 300, 2
    make = lambda **kw: Sensing(Realism(**kw), seeds=[3, 4], N=N, n=n, Ts=1e-3, gear_ratios=(1.0, 1.0))  # noqa: E731
    pos, both, tau = make(position_noise=1e-3), make(position_noise=1e-3, torque_noise=0.5), make(torque_noise=0.5)
    np.testing.assert_array_equal(pos.pos_noise, both.pos_noise)
    np.testing.assert_array_equal(tau.tau_noise, both.tau_noise)
    assert not np.array_equal(both.pos_noise / 1e-3, both.tau_noise / 0.5)  # not one stream, scaled
    # the position noise is the run's stream [seed, 0x5EED] (the one it always had): the shipped profiles keep it
    own = np.random.default_rng([4, 0x5EED]).normal(0.0, 1e-3, (N, n))
    np.testing.assert_array_equal(pos.pos_noise[1], own)
    sc = two_link.replace(timing=dict(duration=0.3))
    for torque_noise in (0.0, 0.5):
        noisy = _with_realism(sc, position_noise=1e-3, torque_noise=torque_noise)
        single = simulate(scenario=noisy, controller="pid", seed=4, design=two_link_design)
        batched = simulate_batch(scenario=noisy, runs=[("pid", 3), ("pid", 4)], design=two_link_design)[1]
        for tape in (single, batched):
            np.testing.assert_array_equal(tape.q_meas, tape.q + own)


def test_a_ramp_through_the_velocity_filter_reads_v_one_minus_exp_2pi_fc_k_T():
    """The differenced position of a ramp q = v t is v from the second sample on; through the first-order filter
    y_k = y_(k-1) + a (v - y_(k-1)), a = 1 - exp(-2 pi f_c T), from y_0 = 0 (the arm starts at rest), it reads
    v (1 - exp(-2 pi f_c k T)): the cut-off is in Hz (taken as rad/s, the exponent would lack its 2 pi)."""
    from nlhinf.loop.sim import Sensing
    from nlhinf.model.scenario import Realism

    T, fc, v = 1e-3, 20.0, 0.7
    filt = Sensing(Realism(velocity="difference", velocity_cutoff=fc), seeds=[0], N=200, n=1, Ts=T, gear_ratios=(1,))
    k = np.arange(200)
    got = np.array([filt.measure(i, np.array([v * i * T]), np.zeros(1))[1][0, 0] for i in k])
    np.testing.assert_allclose(got, v * (1 - np.exp(-2 * np.pi * fc * k * T)), rtol=0, atol=1e-12)


def test_torque_limits_scale_with_the_realism_factor(rm10_rule, rm10_design):
    """A fifth of the RM-10's limits: every applied torque within a fifth of its ctrlrange, and clipped to
    it where the command exceeds it. The session's RM-10 design (the suite's design cache: the 6-DOF box's
    bounds are computed once per run); the loop check's prediction is not what this test is about."""
    sc = rm10_rule.replace(timing=dict(duration=1.0), stability=dict(action="warn"))
    design = rm10_design
    limits = np.array([1000, 2000, 700, 200, 180, 80.0])  # mjcf/rm10.xml ctrlrange
    half = simulate(scenario=_with_realism(sc, torque_limit_scale=0.2), controller="pid", seed=0, design=design)
    assert np.all(np.abs(half.tau_applied) <= 0.2 * limits + 1e-12)
    over = np.abs(half.tau_motor) > 0.2 * limits
    assert over.any()
    np.testing.assert_array_equal(np.abs(half.tau_applied[over]), np.broadcast_to(0.2 * limits, over.shape)[over])


def test_the_gear_ratios_come_from_the_card():
    from nlhinf.model.robots import load_robot

    assert load_robot("rm10").gear_ratios == (120.0, 120.0, 100.0, 80.0, 80.0, 60.0)
    assert load_robot("two_link").gear_ratios == (1.0, 1.0)


@pytest.mark.parametrize("name", ["two_link", "rm10"])
def test_the_cards_sensors_measure_what_the_loop_reads_and_why_it_reads_the_state(name):
    """The card's joint sensors (position, velocity) measure qpos and qvel of its joints, to the bit, once
    MuJoCo has run its forward pass at the current state; after mj_step, sensordata is the pass made
    *before* the integration, one physics step old. The loop reads the state itself: the sensors' values at
    the sampling instant, without a second forward pass per period."""
    import mujoco

    from nlhinf.app.scenario_files import load_scenario

    sc = load_scenario(name)
    plant = sc.plant(0)
    m, d, robot = plant.model, plant.data, sc.robot
    ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, s) for s in robot.position_sensors + robot.velocity_sensors]
    assert min(ids) >= 0
    adr = m.sensor_adr[ids]
    d.ctrl[:] = 0.5 * m.actuator_ctrlrange[:, 1] if m.actuator_ctrllimited.any() else 5.0
    for _ in range(3):
        mujoco.mj_step(m, d)
    n = robot.n
    state = np.concatenate([d.qpos[:n], d.qvel[:n]])
    assert not np.array_equal(d.sensordata[adr], state)  # one step old
    mujoco.mj_forward(m, d)
    np.testing.assert_array_equal(d.sensordata[adr], state)


def test_the_joint_a_mujoco_warning_names():
    from nlhinf.loop.sim import warning_joint

    assert warning_joint("MuJoCo: Nan, Inf or huge value in QACC at DOF 1. The simulation is unstable.", [0, 1]) == 1
    assert warning_joint("MuJoCo: Nan, Inf or huge value in CTRL at ACTUATOR 3", [2, 3]) == 1  # card order
    assert warning_joint("MuJoCo: unstable simulation", [0, 1]) is None
    assert warning_joint("MuJoCo: ... at DOF 7", [0, 1]) is None  # not one of the card's joints


def test_the_loop_refuses_a_design_of_another_rate_or_robot(two_link, two_link_design, rm10_rule):
    """Issue 32: once made, the design owns the control rate. A design of 1 kHz on the same scenario at 500 Hz
    would integrate e at 1 ms while the loop samples at 2 ms (silently other numbers); one of the 2-link on the
    RM-10 has the wrong shapes. Both are one-line DesignErrors before any step; a shorter run of the same
    scenario, or a design made by hand (no robot named) of the right size and rate, runs."""
    from nlhinf.errors import DesignError

    slower = two_link.replace(timing=dict(control_rate=500.0, duration=0.05))
    with pytest.raises(DesignError, match=r"^scenario two_link: the design is for 1000 Hz, not the scenario's 500 Hz$"):
        simulate(scenario=slower, controller="pid", seed=0, design=two_link_design)
    with pytest.raises(DesignError, match=r"the design is for robot two_link, not rm10$"):
        simulate(scenario=rm10_rule, controller="pid", seed=0, design=two_link_design)
    anonymous = dataclasses.replace(two_link_design, robot="")
    with pytest.raises(DesignError, match=r"the design is for robot of 2 joints, not rm10$"):
        simulate(scenario=rm10_rule, controller="pid", seed=0, design=anonymous)
    short = two_link.replace(timing=dict(duration=0.05))
    for design in (two_link_design, anonymous):
        assert len(simulate(scenario=short, controller="pid", seed=0, design=design).t) == 50
    # one period more or less is another rate: the check is exact (Design.period is the scenario's own float)
    near = two_link.replace(timing=dict(control_rate=float(np.nextafter(1000.0, 2000.0)), duration=0.05))
    assert two_link_design.belongs_to(near) is not None and two_link_design.belongs_to(short) is None

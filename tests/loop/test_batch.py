"""The core (nlhinf.loop.batch with the stacked laws) against the oracle (tests/reference), and batch independence.

The oracle is a plain single-run loop with the paper's equations
(``tests/reference``): K(q, qd) formed in full, ``tau = M (qdd_r - K x) + N``,
P from SciPy's Lyapunov solver. The core computes the same laws in another
arrangement (K never formed, one C w product, the 2-link's Lyapunov equation
as a reduced linear system, products stacked over runs), so the two agree up
to rounding, not bit for bit. Per step they differ by ~1e-16 relative in the
torque, ~1e-14 in P (which the RNL PID's xi and direction carry into Delta
v); a contracting loop keeps the difference at some hundreds to thousands of
ulps over a run: measured at most 4e-15 relative for the linear PID, NL PD and
NL PID and 3e-12 for the RNL PID on 3 s of two_link and 0.4 s of rm10_rule. A
loop that amplifies perturbations amplifies rounding as much: the RM-10's RNL
PID under a two-period delay chatters, its command growing tenfold in 40 ms,
and the two agree to 1e-10 there. :data:`RTOL`, 1e-8 relative to each series'
scale, is 100x above the worst seen; a wrong law or loop moves the series by
far more (a period of delay, a flipped sign, a dropped term: 1e-4 and up).
The ends of the runs (sample and reason) must be the same exactly.

Within the core a run's numbers are the same bit for bit whichever runs share
its batch, a batch of one (``simulate``, its plant on ``mj_step``) included.

Each run here is simulated once per loop: the shared cases are module fixtures.
"""

import dataclasses

import numpy as np
import pytest

from nlhinf.control.controllers import CONTROLLERS, resolve_controller
from nlhinf.design.checked import make_design
from nlhinf.loop.batch import _rollout_exact, _schedule, simulate_batch
from nlhinf.loop.metrics import compute_metrics
from nlhinf.loop.sim import Actuation, simulate
from nlhinf.model.scenario import Disturbance

from ..control.test_plugins import SLOTINE_LI
from ..reference.loop import simulate as reference

FOUR = ("pid", "nlpd", "nlpid", "rnlpid")
SERIES = ("q", "qd", "tau", "tau_applied", "tau_motor", "tau_dist", "robust")
#: Relative agreement of the core with the oracle (module docstring).
RTOL = 1e-8


def _assert_close(a, b, rtol=RTOL):
    """Two tapes of one run: same length and ending, series and metrics within rtol (relative to each's scale)."""
    assert (len(a.t), a.reason, a.diverged_time, a.diverged_joint) == (
        len(b.t),
        b.reason,
        b.diverged_time,
        b.diverged_joint,
    ), (a.controller, a.seed)
    assert (a.plant_parameters, a.plant_factors) == (b.plant_parameters, b.plant_factors), (a.controller, a.seed)
    assert (a.q_meas is None) == (b.q_meas is None)
    for name in SERIES + (() if a.q_meas is None else ("q_meas", "qd_meas")):
        x, y = getattr(a, name), getattr(b, name)
        scale = max(np.abs(x).max(initial=0.0), 1e-300)
        assert np.abs(x - y).max(initial=0.0) <= rtol * scale, (a.controller, a.seed, name)
    ma, mb = compute_metrics(a), compute_metrics(b)
    assert ma.values.keys() == mb.values.keys() and ma.values["peak_error"].keys() == mb.values["peak_error"].keys()
    for key in ma.values:
        v, w = ma.array(key, a.joint_names), mb.array(key, a.joint_names)
        both_nan = np.isnan(v) & np.isnan(w)
        assert (both_nan | (np.abs(v - w) <= rtol * np.abs(v))).all(), (a.controller, key)
    assert (ma.diverged, ma.diverged_time, ma.diverged_reason, ma.diverged_joint) == (
        mb.diverged,
        mb.diverged_time,
        mb.diverged_reason,
        mb.diverged_joint,
    )


def _assert_equal(a, b):
    for name in (*SERIES, "t"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), (a.controller, a.seed, name)
    for name in ("q_meas", "qd_meas"):  # None without realism
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None and y is None) or np.array_equal(x, y), (a.controller, a.seed, name)
    assert (a.reason, a.diverged_time, a.diverged_joint) == (b.reason, b.diverged_time, b.diverged_joint)
    assert (a.plant_parameters, a.plant_factors) == (b.plant_parameters, b.plant_factors), (a.controller, a.seed)


def _against_reference(sc, design, runs, oracle=None):
    """The core's tapes of ``runs`` (one batch), each checked against the oracle's run; the core's tapes.

    ``oracle``, a dict, receives the oracle's tapes by run (for a test that checks them further)."""
    tapes = simulate_batch(scenario=sc, runs=runs, design=design)
    for (c, s), tape in zip(runs, tapes):
        want = reference(scenario=sc, controller=c, seed=s, design=design)
        _assert_close(want, tape)
        if oracle is not None:
            oracle[(c, s)] = want
    return tapes


@pytest.fixture(scope="module")
def two_link_short(two_link):
    """two_link for 2 s: both disturbance steps (0.75 s and 1.25 s) and the settling after them."""
    return two_link.replace(timing=dict(duration=2.0))


@pytest.fixture(scope="module")
def two_link_batch(two_link_short, two_link_design):
    """Three seeds, the four controllers: the core's tapes by run."""
    runs = [(c, s) for s in range(3) for c in FOUR]
    return dict(zip(runs, simulate_batch(scenario=two_link_short, runs=runs, design=two_link_design)))


@pytest.fixture(scope="module")
def rm10_payload(rm10_rule):
    """rm10_rule for 0.6 s with its payload picked up at 0.3 s, while the arm moves (as at 5 s in the scenario)."""
    return rm10_rule.replace(payload=dataclasses.replace(rm10_rule.payload, time=0.3), timing=dict(duration=0.6))


@pytest.fixture(scope="module")
def rm10_batch(rm10_payload, rm10_design):
    """The four controllers on seed 0: the core's tapes by run."""
    runs = [(c, 0) for c in FOUR]
    return dict(zip(runs, simulate_batch(scenario=rm10_payload, runs=runs, design=rm10_design)))


def test_the_two_link_core_gives_the_reference_loops_numbers(two_link_short, two_link_design, two_link_batch):
    """The plants step in mujoco.rollout (constraint-free); both disturbance steps."""
    sc = two_link_short
    p = sc.plant(0)
    assert _rollout_exact(p.model, Actuation.of(sc, p.model, p.data))
    for (c, s), tape in two_link_batch.items():
        _assert_close(reference(scenario=sc, controller=c, seed=s, design=two_link_design), tape)


def test_the_rm10_core_gives_the_reference_loops_numbers_across_the_payload_pickup(
    rm10_payload, rm10_design, rm10_batch
):
    """The geared RM-10 has joint friction (constraints): its plants step with mj_step; the payload at 0.3 s."""
    p = rm10_payload.plant(0)
    assert not _rollout_exact(p.model, Actuation.of(rm10_payload, p.model, p.data))
    for (c, s), tape in rm10_batch.items():
        _assert_close(reference(scenario=rm10_payload, controller=c, seed=s, design=rm10_design), tape)
    # the payload did something: the same run without it is the same to the bit up to the pickup's sample
    # (the command at 0.3 s is computed before the step that picks it up) and the shoulder's torque differs after
    pid = rm10_batch[("pid", 0)]
    bare = simulate(scenario=rm10_payload.replace(payload=None), controller="pid", seed=0, design=rm10_design)
    assert np.array_equal(pid.tau[:301], bare.tau[:301])
    assert np.abs(pid.tau[400:, 1] - bare.tau[400:, 1]).mean() > 10.0


def test_the_core_without_the_integrals_coriolis_part_gives_the_reference_loops_numbers(two_link_short):
    """``[controller] coriolis_in_integral = false`` (the rm10_rule_no_cint ablation) drops C T3 int e alone:
    the NL PID and RNL PID of that design equal the oracle, which keeps C T1 ed and C T2 e; and the ablation
    acts, its torques differing from the full law's once the integral has grown."""
    from nlhinf.design.checked import make_design

    ablated = two_link_short.replace(controller=dict(coriolis_in_integral=False))
    design = make_design(ablated)
    runs = [("nlpid", 0), ("rnlpid", 1)]
    tapes = _against_reference(ablated, design, runs)
    full = simulate_batch(scenario=two_link_short, runs=runs, design=make_design(two_link_short))
    for cut, whole in zip(tapes, full):
        assert np.abs(cut.tau - whole.tau).max() > 1e-6 * np.abs(whole.tau).max()


def test_a_runs_numbers_do_not_depend_on_the_runs_it_is_batched_with(
    two_link_short, two_link_design, two_link_batch, rm10_payload, rm10_design, rm10_batch
):
    """Bit for bit: the whole batch, a run alone (simulate: a batch of one, its plant on mj_step where the
    batch used mujoco.rollout), and a subset in another order, two at a time."""
    cases = ((two_link_short, two_link_design, two_link_batch), (rm10_payload, rm10_design, rm10_batch))
    for sc, design, whole in cases:
        runs = list(whole)
        for c, s in (runs[0], runs[-1]):
            _assert_equal(whole[(c, s)], simulate(scenario=sc, controller=c, seed=s, design=design))
        subset = runs[::-3]
        for run, tape in zip(subset, simulate_batch(scenario=sc, runs=subset, design=design, size=2)):
            _assert_equal(whole[run], tape)


def test_simulate_on_a_given_plant_resets_it_and_gives_the_runs_numbers(
    two_link_short, two_link_design, two_link_batch
):
    """A plant passed in, moved away from home, is reset first."""
    sc = two_link_short
    plant = sc.plant(1)
    plant.data.qpos[:] += 0.3
    tape = simulate(scenario=sc, controller="nlpid", seed=1, design=two_link_design, plant=plant)
    _assert_equal(two_link_batch[("nlpid", 1)], tape)


@pytest.mark.parametrize(
    "limit, fragment",
    [({"max_error": 0.004}, "tracking error above"), ({"max_torque": 70.0}, "commanded torque")],
)
def test_runs_that_end_leave_the_batch_with_the_reference_sample_and_reason(
    two_link_short, two_link_design, two_link_batch, limit, fragment
):
    """Limits that stop some runs and not others: each ends where and why its oracle run does; the rest go on.

    The runs that go on are those of the batch without the limit to the bit (which the oracle gives, the first
    test of this file), and they never reach the limit, so their oracle runs would not end either: only the runs
    that end are run again in the oracle (up to their end, a fraction of the 2 s)."""
    sc = two_link_short.replace(limits=limit)
    runs = list(two_link_batch)
    tapes = simulate_batch(scenario=sc, runs=runs, design=two_link_design)
    for (c, s), tape in zip(runs, tapes):
        if tape.diverged:
            _assert_close(reference(scenario=sc, controller=c, seed=s, design=two_link_design), tape)
        else:
            _assert_equal(two_link_batch[(c, s)], tape)
            assert np.abs(tape.e).max() <= sc.limits.max_error and np.abs(tape.tau).max() <= sc.limits.max_torque
    ended = [t for t in tapes if t.diverged]
    assert 0 < len(ended) < len(tapes) and all(fragment in t.reason for t in ended)


@pytest.mark.parametrize("name, start", [("two_link", 0.1), ("rm10_rule", 0.1), ("two_link", 0.0)])
def test_a_mujoco_warning_ends_the_run_with_the_reference_message(
    name, start, two_link, two_link_design, rm10_rule, rm10_design
):
    """A 1e12 N m step makes qacc huge: MuJoCo warns and resets the plant. The rollout path sees the reset
    in the plant's time and replays the period for MuJoCo's message; the mj_step path reads it directly.
    From t = 0 with one substep a reset would end period 0 at its own end time: that period steps plant by
    plant (found by review: the batch had ended the run one sample late)."""
    base, design = (two_link, two_link_design) if name == "two_link" else (rm10_rule, rm10_design)
    sc = base.replace(disturbances=(Disturbance(0, 1e12, start),), payload=None, timing=dict(duration=0.2))
    for tape in _against_reference(sc, design, [("pid", 0), ("nlpid", 1)]):
        assert tape.reason.startswith("MuJoCo: ") and len(tape.t) == round(start * 1000) + 1


def test_events_inside_a_period_step_those_plants_one_by_one(two_link, two_link_design):
    """Four substeps and disturbance steps that fall on the second and fourth of them (rollout cannot hold a
    torque that changes inside its call): the oracle's numbers."""
    # 0.25 s: both steps (0.10025 s, 0.20075 s) and 49 periods after the second, in which the plants are back
    # in the rollout with the states the plant-by-plant periods left them
    sc = two_link.replace(
        disturbances=(Disturbance(0, 5.0, 0.10025), Disturbance(1, -3.0, 0.20075)),
        timing=dict(duration=0.25, physics_substeps=4),
    )
    for tape in _against_reference(sc, two_link_design, [(c, s) for s in range(2) for c in FOUR]):
        assert tape.tau_dist[101, 0] == 5.0 and tape.tau_dist[100, 0] == 0.0


def test_two_steps_on_one_joint_add_up_from_the_second_ones_start(two_link, two_link_design):
    """Step torques are summed per joint: +5 N m from 0.05 s and -2 N m from 0.1 s on the shoulder make 5 N m
    over [0.05, 0.1) and 3 N m from 0.1 s on (the samples at each start and one before it), the elbow none;
    the loop's runs are the oracle's. 5 - 2 = 3 in binary, so the recorded torques are compared exactly."""
    sc = two_link.replace(
        disturbances=(Disturbance(0, 5.0, 0.05), Disturbance(0, -2.0, 0.1)), payload=None, timing=dict(duration=0.15)
    )
    for tape in _against_reference(sc, two_link_design, [("pid", 0), ("nlpid", 1)]):
        assert tape.tau_dist[[49, 50, 99, 100, 149], 0].tolist() == [0.0, 5.0, 5.0, 3.0, 3.0]
        assert not tape.tau_dist[:, 1].any()


def test_a_plugin_without_a_stacked_form_runs_per_run_in_the_batch_to_the_bit(two_link, two_link_design):
    """Slotine-Li through the per-run adapter, beside a stacked built-in: its runs are its own class in the
    oracle's loop to the bit (the same compute; the loops' other operations are exact copies)."""
    saved = dict(CONTROLLERS)
    try:
        name = resolve_controller(SLOTINE_LI)
        sc = two_link.replace(timing=dict(duration=1.0))
        runs = [(name, 0), ("nlpid", 0), (name, 1)]
        oracle = {}  # the oracle's tapes, each run once
        tapes = _against_reference(sc, two_link_design, runs, oracle)
        for (c, s), tape in zip(runs, tapes):
            if c == name:
                _assert_equal(oracle[(c, s)], tape)
    finally:
        CONTROLLERS.clear()
        CONTROLLERS.update(saved)


@pytest.mark.parametrize(
    "realism",
    [
        # the sensing realism with the torque limits halved (once a case of its own, 16 more oracle runs): the
        # limits clip the motor torque, which without actuation realism is the command itself, so the clip of
        # the plain command is what this case checks, whatever the sensing fed the law. The 2-link's motors
        # have no torque limit (ctrllimited off) to scale: its leg checks that the scale leaves an unlimited
        # motor unlimited; the RM-10's saturate (asserted below)
        {
            "position_noise": 1e-4, "encoder_counts": 4096, "velocity": "difference", "velocity_cutoff": 50.0,
            "torque_limit_scale": 0.5,
        },
        {"delay": 2, "actuator_lag": 0.003, "torque_noise": 0.5},
    ],
)  # fmt: skip
def test_sensing_and_actuation_realism_is_stacked_run_by_run(
    two_link, two_link_design, rm10_rule, rm10_design, realism
):
    """Noise (each run its own seeded stream), encoder steps, the velocity filter, the delay line, the motor lag
    and the torque limits: every run as the oracle gives it."""
    for base, design, duration in ((two_link, two_link_design, 1.5), (rm10_rule, rm10_design, 0.3)):
        sc = base.replace(realism=dataclasses.replace(base.realism, **realism), timing=dict(duration=duration))
        tapes = _against_reference(sc, design, [(c, s) for s in range(2) for c in FOUR])
        if "torque_limit_scale" in realism and base is rm10_rule:  # the halved limits act: samples saturate
            assert all(np.any(t.tau_applied != t.tau_motor) for t in tapes)


def test_each_batched_tape_carries_its_own_plants_parameters_and_factors(two_link, two_link_batch):
    """Three seeds in one batch: each tape's plant_parameters and plant_factors (what the MCAP metadata and the
    /tf geometry are written from) are those of its own seed's plant, and the seeds' plants differ (so the
    first run's plant on every tape would fail)."""
    tapes = [two_link_batch[run] for run in (("pid", 0), ("nlpd", 1), ("pid", 2))]
    for s, tape in enumerate(tapes):
        plant = two_link.plant(s)
        assert tape.plant_parameters == dict(plant.parameters), s
        assert tape.plant_factors == dict(plant.factors), s
    assert len({tuple(t.plant_factors.values()) for t in tapes}) == 3


def test_the_batched_rnl_pid_with_phi_ed_gives_the_reference_numbers(two_link):
    """phi = "ed": the bound's velocity is the velocity error, not qd; the robust term is active, so a batched
    xi from e instead of ed fails."""
    sc = two_link.replace(robust=dataclasses.replace(two_link.robust, phi="ed"), timing=dict(duration=1.0))
    design = make_design(sc)
    assert design.phi == "ed"
    for tape in _against_reference(sc, design, [("rnlpid", 0), ("rnlpid", 1)]):
        assert np.abs(tape.robust).max() > 0.1  # the robust term acts: xi matters


def test_the_batched_computed_torque_with_a_non_scalar_t1_gives_the_reference_numbers(two_link):
    """Q1 = diag(0.25, 1) makes T1 = diag(0.0455, 0.091), not a multiple of I: the NL PD and NL PID take the
    M T1^-1 M^-1 path (no scalar shortcut)."""
    weights = dataclasses.replace(two_link.weights, Q1=np.diag([0.25, 1.0]))
    sc = two_link.replace(weights=weights, timing=dict(duration=1.0))
    design = make_design(sc)
    T1 = design.nlpd.T1
    assert not np.array_equal(T1, T1[0, 0] * np.eye(2))
    _against_reference(sc, design, [(c, s) for s in range(2) for c in ("nlpd", "nlpid")])


@pytest.mark.parametrize("batch", [1, 9], ids=["small_path", "numpy_path"])
def test_a_negative_error_ends_the_run_exactly_past_max_error_on_either_path(two_link, two_link_design, batch):
    """|e| <= max_error is the rule at both signs: the NL PD's elbow error on seed 0 runs negative (-1.04e-4 rad
    at 8 ms) while its shoulder error stays below 1e-4 until 13 ms. With max_error set to that |e| exactly the
    run goes on past 8 ms (the limit is inclusive) and ends at 9 ms; one ulp below it, it ends at 8 ms, on the
    elbow (a run that ends at sample k keeps samples 0 to k - 1 on its tape). A batch of one takes the
    few-numbers path (Python's max and min), nine runs numpy's reductions."""
    sc = two_link.replace(timing=dict(duration=0.03))
    free = simulate(scenario=sc, controller="nlpd", seed=0, design=two_link_design)
    edge = -float(free.e[8, 1])
    assert edge > 1e-4 > float(np.abs(free.e[:13, 0]).max())  # the elbow's negative error decides, not the shoulder's
    runs = [("nlpd", 0)] + [("pid", s) for s in range(1, batch)]
    for limit, ended in ((edge, 9), (np.nextafter(edge, 0.0), 8)):
        tape = simulate_batch(scenario=sc.replace(limits=dict(max_error=limit)), runs=runs, design=two_link_design)[0]
        assert tape.diverged and len(tape.t) == ended, (limit, len(tape.t))
        assert tape.diverged_time == pytest.approx(ended * 1e-3, abs=1e-15) and tape.diverged_joint == 1
        assert "tracking error above" in tape.reason
        np.testing.assert_array_equal(tape.q, free.q[:ended])  # the same run up to its end


#: Closed-loop agreement of the compiled kernels with the numpy path, relative to each series' scale: the paths
#: differ by ~1e-15 per period (tests/control/test_controllers.py holds 1e-12 per period); a contracting loop keeps it
#: there (seen at most 5e-12, the RM-10's RNL PID), a chattering one amplifies it as it does any rounding (the
#: 7-joint arm's RNL PID under a two-period delay: 3e-8 in 0.3 s, so that case runs with a one-period delay).
KERNEL_RTOL = 1e-10


@pytest.mark.parametrize(
    "case, duration, delay", [("two_link", 1.0, 2), ("paper", 1.0, 2), ("rm10_rule", 0.3, 2), ("arm_xarm7", 0.3, 1)]
)
def test_the_compiled_kernels_run_as_the_numpy_path_with_noise_and_a_delay(case, duration, delay, request, monkeypatch):
    """Two seeds of every designable built-in law in one batch, position noise and a delay on, on either path
    (NLHINF_KERNELS's switch): each run ends at the same sample for the same reason (two_link_paper's all
    diverge), its series within KERNEL_RTOL; and replayed on the numpy run's measured states, each period's
    torque and robust norm within 1e-12 of the numpy law's."""
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.control.controllers import ComputedTorque

    sc = load_scenario("arm_xarm7") if case == "arm_xarm7" else request.getfixturevalue(case)
    design = request.getfixturevalue("rm10_design") if case == "rm10_rule" else make_design(sc)
    noisy = dataclasses.replace(sc.realism, position_noise=1e-4, delay=delay)
    sc = sc.replace(realism=noisy, timing=dict(duration=duration))
    laws = [c for c in FOUR if CONTROLLERS[c].undesignable(design) is None]
    runs = [(c, s) for s in range(2) for c in laws]
    tapes = {}
    for path in ("numpy", "numba"):
        monkeypatch.setattr(ComputedTorque, "kernels", path)
        tapes[path] = simulate_batch(scenario=sc, runs=runs, design=design)
    assert case != "paper" or all(t.diverged for t in tapes["numpy"])
    for (c, s), a, b in zip(runs, tapes["numpy"], tapes["numba"]):
        assert (len(a.t), a.reason, a.diverged_time, a.diverged_joint) == (
            len(b.t), b.reason, b.diverged_time, b.diverged_joint,
        ), (c, s)  # fmt: skip
        for name in (*SERIES, "q_meas", "qd_meas"):
            x, y = getattr(a, name), getattr(b, name)
            assert np.abs(x - y).max() <= KERNEL_RTOL * max(np.abs(x).max(), 1e-300), (c, s, name)
    for c in laws:
        _replay(CONTROLLERS[c], sc, design, tapes["numpy"][runs.index((c, 0))], monkeypatch)


def _replay(cls, sc, design, tape, monkeypatch):
    """The law on either path fed the tape's measured states and reference, period by period: the torques and
    robust norms within 1e-12 of the numpy path's (relative to the run's largest)."""
    laws = {}
    for path in ("numpy", "numba"):
        monkeypatch.setattr(cls, "kernels", path)
        laws[path] = cls(sc.nominal_model(), design, 1)
    taus, norms = {p: [] for p in laws}, {p: [] for p in laws}
    for k in range(len(tape.t)):
        row = (tape.q_meas[k : k + 1], tape.qd_meas[k : k + 1], tape.q_r[k : k + 1], tape.qd_r[k : k + 1])
        for path, law in laws.items():
            taus[path].append(law.compute(*row, tape.qdd_r[k : k + 1])[0].copy())
            norms[path].append(law.robust_norm[0])
    for got in (taus, norms):
        want, fast = np.array(got["numpy"]), np.array(got["numba"])
        np.testing.assert_allclose(fast, want, rtol=0, atol=1e-12 * max(np.abs(want).max(), 1e-300), err_msg=cls.name)


def test_a_size_of_zero_or_of_all_the_runs_is_one_batch_and_takes_the_given_plants(two_link, two_link_design):
    """simulate_batch splits only for 0 < size < len(runs): a size of 0 and of exactly the three runs (and of
    four) advance them as one batch, so plants given for the runs are taken (and give the batch's numbers); a
    size of 1 or 2 splits the batch and is refused with plants."""
    sc = two_link.replace(timing=dict(duration=0.02))
    runs = [("pid", 0), ("nlpd", 1), ("nlpid", 2)]
    whole = simulate_batch(scenario=sc, runs=runs, design=two_link_design)
    for size in (0, 3, 4):
        plants = [sc.plant(s) for _, s in runs]
        for given in (None, plants):
            tapes = simulate_batch(scenario=sc, runs=runs, design=two_link_design, size=size, plants=given)
            for a, b in zip(whole, tapes, strict=True):
                _assert_equal(a, b)
    with pytest.raises(ValueError, match="plants are given for one batch: leave size out"):
        simulate_batch(scenario=sc, runs=runs, design=two_link_design, size=2, plants=plants)


def test_an_event_applies_at_the_first_step_whose_time_reaches_half_a_step_before_it(two_link):
    """_schedule's rule ``t >= t_event - h / 2`` (the reference loop's) at its edge: with four substeps of
    h = 0.25 ms, a step torque at the 42nd step's time plus h / 2 (so that t_event - h / 2 is that time
    exactly) applies at that step, period 10's third substep; one float later it waits for the fourth, one
    float earlier it stays at the third."""
    sc = two_link.replace(payload=None, timing=dict(duration=0.02, physics_substeps=4))
    h = sc.timing.physics_timestep
    t = 0.0
    for _ in range(42):  # the plants' time after 42 steps, summed as MuJoCo and _schedule do
        t += h
    edge = t + 0.5 * h
    assert edge - 0.5 * h == t and np.nextafter(edge, 1.0) - 0.5 * h > t
    for start, substep in ((np.nextafter(edge, 0.0), 2), (edge, 2), (np.nextafter(edge, 1.0), 3)):
        at, _, events = _schedule(sc.replace(disturbances=(Disturbance(0, 5.0, float(start)),)), 0.0, h)
        assert at == {(10, substep): [(start, 0, 5.0)]} and events == [(start, 0, 5.0)], start

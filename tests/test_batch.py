"""nlhinf.loop.batch: the lockstep batched loop gives the single-run loop's numbers, whatever the batch.

The stacked controllers do the single-run controllers' floating-point
operations row by row, so a batched run equals its single run bit for bit,
with one exception: the 2-link's RNL PID solves its 6 x 6 Lyapunov equation
as one reduced linear system per state
(:func:`nlhinf.control.controllers.solve_error_lyapunov_stack`) where the single run
uses a Schur decomposition. The two solvers differ by
rounding, ~1e-14 relative in P; the loop is stable (contracting), so the
difference stays at a few hundred ulps over a run, and the speed issue's
bound, 1e-12 relative, is asserted there on every series and every metric.
Within the batched loop a run's numbers are the same bit for bit whichever
runs share its batch.
"""

import dataclasses

import numpy as np
import pytest

from nlhinf.control.controllers import _REDUCED_MAX, CONTROLLERS, resolve_controller
from nlhinf.design.checked import make_design
from nlhinf.loop.batch import _rollout_exact, simulate_batch
from nlhinf.loop.metrics import compute_metrics
from nlhinf.loop.sim import Actuation, simulate
from nlhinf.model.scenario import Disturbance

from .test_plugins import SLOTINE_LI

FOUR = ("pid", "nlpd", "nlpid", "rnlpid")
SERIES = ("q", "qd", "tau", "tau_applied", "tau_motor", "tau_dist", "robust")


def _assert_close(a, b, rtol=1e-12):
    """Two tapes of one run: same length and ending, series and metrics within rtol (relative to each's scale)."""
    assert (len(a.t), a.reason, a.diverged_time) == (len(b.t), b.reason, b.diverged_time)
    assert (a.plant_parameters, a.plant_factors) == (b.plant_parameters, b.plant_factors), (a.controller, a.seed)
    assert (a.q_meas is None) == (b.q_meas is None)
    for name in SERIES + (() if a.q_meas is None else ("q_meas", "qd_meas")):
        x, y = getattr(a, name), getattr(b, name)
        scale = max(np.abs(x).max(initial=0.0), 1e-300)
        assert np.abs(x - y).max(initial=0.0) <= rtol * scale, (a.controller, a.seed, name)
    ma, mb = compute_metrics(a), compute_metrics(b)
    for key, value in ma.items():
        if isinstance(value, dict):
            for joint, v in value.items():
                w = mb[key][joint]
                assert (np.isnan(v) and np.isnan(w)) or abs(v - w) <= rtol * abs(v), (a.controller, key, joint)
        else:
            assert value == mb[key], key


def _assert_equal(a, b):
    for name in (*SERIES, "t"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), (a.controller, a.seed, name)
    for name in ("q_meas", "qd_meas"):  # None without realism
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None and y is None) or np.array_equal(x, y), (a.controller, a.seed, name)
    assert (a.reason, a.diverged_time) == (b.reason, b.diverged_time)
    assert (a.plant_parameters, a.plant_factors) == (b.plant_parameters, b.plant_factors), (a.controller, a.seed)


def _assert_same(single, batched):
    """Bit for bit, but for the RNL PID on a robot whose Lyapunov equation the batch solves as a linear system."""
    if single.controller == "rnlpid" and len(single.joint_names) <= _REDUCED_MAX:
        _assert_close(single, batched)
    else:
        _assert_equal(single, batched)


def test_the_two_link_batch_gives_the_single_runs_numbers(two_link, two_link_design):
    """5 s with both disturbance steps, three seeds, the four controllers: the plants step in mujoco.rollout."""
    runs = [(c, s) for s in range(3) for c in FOUR]
    p = two_link.plant(0)
    assert _rollout_exact(p.model, Actuation.of(two_link, p.model, p.data))
    for (c, s), tape in zip(runs, simulate_batch(scenario=two_link, runs=runs, design=two_link_design)):
        _assert_same(simulate(scenario=two_link, controller=c, seed=s, design=two_link_design), tape)


def test_the_rm10_batch_gives_the_single_runs_numbers_across_the_payload_pickup(rm10_rule, rm10_design):
    """The geared RM-10 has joint friction (constraints): its plants step with mj_step; the payload at 5 s.
    Its RNL PID solves the 18 x 18 Lyapunov equation per run as the single run does: bit for bit too."""
    sc = rm10_rule.replace(timing=dict(duration=5.3))
    p = sc.plant(0)
    assert not _rollout_exact(p.model, Actuation.of(sc, p.model, p.data))
    runs = [(c, 0) for c in FOUR]
    tapes = simulate_batch(scenario=sc, runs=runs, design=rm10_design)
    for (c, s), tape in zip(runs, tapes):
        _assert_same(simulate(scenario=sc, controller=c, seed=s, design=rm10_design), tape)
    # the payload did something: the shoulder's torque steps up after the pickup
    pid = tapes[0]
    before, after = np.abs(pid.tau[4900:5000, 1]).mean(), np.abs(pid.tau[5200:5300, 1]).mean()
    assert abs(after - before) > 10.0


def test_a_runs_numbers_do_not_depend_on_the_runs_it_is_batched_with(two_link, two_link_design, rm10_rule, rm10_design):
    """Bit for bit: the whole batch, each run alone, a subset in another order, and a second time."""
    for sc, design in (
        (two_link.replace(timing=dict(duration=1.0)), two_link_design),
        (rm10_rule.replace(timing=dict(duration=0.3)), rm10_design),
    ):
        runs = [(c, s) for c in FOUR for s in range(3)]
        whole = dict(zip(runs, simulate_batch(scenario=sc, runs=runs, design=design)))
        for run in (runs[0], runs[-1], runs[5]):
            _assert_equal(whole[run], simulate_batch(scenario=sc, runs=[run], design=design)[0])
        subset = runs[::-3]
        for run, tape in zip(subset, simulate_batch(scenario=sc, runs=subset, design=design, size=2)):
            _assert_equal(whole[run], tape)
        again = simulate_batch(scenario=sc, runs=runs, design=design)
        for run, tape in zip(runs, again):
            _assert_equal(whole[run], tape)


@pytest.mark.parametrize(
    "limit, fragment",
    [({"max_error": 0.004}, "tracking error above"), ({"max_torque": 70.0}, "commanded torque")],
)
def test_runs_that_end_leave_the_batch_with_the_single_runs_sample_and_reason(
    two_link, two_link_design, limit, fragment
):
    """Limits that stop some runs and not others: each ends where and why its single run does; the rest go on."""
    sc = two_link.replace(limits=limit, timing=dict(duration=2.0))
    runs = [(c, s) for s in range(3) for c in FOUR]
    tapes = simulate_batch(scenario=sc, runs=runs, design=two_link_design)
    ended = [t for t in tapes if t.diverged]
    assert 0 < len(ended) < len(tapes) and all(fragment in t.reason for t in ended)
    for (c, s), tape in zip(runs, tapes):
        _assert_same(simulate(scenario=sc, controller=c, seed=s, design=two_link_design), tape)


@pytest.mark.parametrize("name, start", [("two_link", 0.1), ("rm10_rule", 0.1), ("two_link", 0.0)])
def test_a_mujoco_warning_ends_the_run_with_the_single_runs_message(name, start, two_link, rm10_rule):
    """A 1e12 N m step makes qacc huge: MuJoCo warns and resets the plant. The rollout path sees the reset
    in the plant's time and replays the period for MuJoCo's message; the mj_step path reads it directly.
    From t = 0 with one substep a reset would end period 0 at its own end time: that period steps plant by
    plant (found by review: the batch had ended the run one sample late)."""
    base = two_link if name == "two_link" else rm10_rule
    sc = base.replace(disturbances=(Disturbance(0, 1e12, start),), payload=None, timing=dict(duration=0.2))
    design = make_design(sc)
    runs = [("pid", 0), ("nlpid", 1)]
    tapes = simulate_batch(scenario=sc, runs=runs, design=design)
    for (c, s), tape in zip(runs, tapes):
        single = simulate(scenario=sc, controller=c, seed=s, design=design)
        assert single.reason.startswith("MuJoCo: ") and len(single.t) == round(start * 1000) + 1
        _assert_same(single, tape)


def test_events_inside_a_period_step_those_plants_one_by_one(two_link, two_link_design):
    """Four substeps and disturbance steps that fall on the second and fourth of them (rollout cannot hold a
    torque that changes inside its call): the same numbers as the single runs."""
    sc = two_link.replace(
        disturbances=(Disturbance(0, 5.0, 0.10025), Disturbance(1, -3.0, 0.20075)),
        timing=dict(duration=0.4, physics_substeps=4),
    )
    runs = [(c, s) for s in range(2) for c in FOUR]
    for (c, s), tape in zip(runs, simulate_batch(scenario=sc, runs=runs, design=two_link_design)):
        single = simulate(scenario=sc, controller=c, seed=s, design=two_link_design)
        _assert_same(single, tape)
        assert tape.tau_dist[101, 0] == 5.0 and tape.tau_dist[100, 0] == 0.0


def test_a_plugin_without_a_stacked_form_runs_per_run_in_the_batch_to_the_bit(two_link, two_link_design):
    """Slotine-Li through the per-run adapter: its own compute per run, beside a stacked built-in."""
    saved = dict(CONTROLLERS)
    try:
        name = resolve_controller(SLOTINE_LI)
        sc = two_link.replace(timing=dict(duration=1.0))
        runs = [(name, 0), ("nlpid", 0), (name, 1)]
        tapes = simulate_batch(scenario=sc, runs=runs, design=two_link_design)
        for (c, s), tape in zip(runs, tapes):
            single = simulate(scenario=sc, controller=c, seed=s, design=two_link_design)
            _assert_same(single, tape)
    finally:
        CONTROLLERS.clear()
        CONTROLLERS.update(saved)


@pytest.mark.parametrize(
    "realism",
    [
        {"position_noise": 1e-4, "encoder_counts": 4096, "velocity": "difference", "velocity_cutoff": 50.0},
        {"delay": 2, "actuator_lag": 0.003, "torque_noise": 0.5},
        {"torque_limit_scale": 0.5},
    ],
)
def test_sensing_and_actuation_realism_is_stacked_run_by_run(
    two_link, two_link_design, rm10_rule, rm10_design, realism
):
    """Noise (each run its own seeded stream), encoder steps, the velocity filter, the delay line, the motor lag
    and the torque limits: every run as its single run gives it."""
    for base, design, duration in ((two_link, two_link_design, 1.5), (rm10_rule, rm10_design, 0.3)):
        sc = base.replace(realism=dataclasses.replace(base.realism, **realism), timing=dict(duration=duration))
        runs = [(c, s) for s in range(2) for c in FOUR]
        for (c, s), tape in zip(runs, simulate_batch(scenario=sc, runs=runs, design=design)):
            single = simulate(scenario=sc, controller=c, seed=s, design=design)
            _assert_same(single, tape)


def test_each_batched_tape_carries_its_own_plants_parameters_and_factors(two_link, two_link_design):
    """Three seeds in one batch: each tape's plant_parameters and plant_factors (what the MCAP metadata and the
    /tf geometry are written from) are those of its own seed's plant, as its single run gives them, and the
    seeds' plants differ (so the first run's plant on every tape would fail)."""
    sc = two_link.replace(timing=dict(duration=0.05))
    runs = [("pid", 0), ("nlpd", 1), ("pid", 2)]
    tapes = simulate_batch(scenario=sc, runs=runs, design=two_link_design)
    for (c, s), tape in zip(runs, tapes):
        single = simulate(scenario=sc, controller=c, seed=s, design=two_link_design)
        plant = sc.plant(s)
        assert tape.plant_parameters == single.plant_parameters == dict(plant.parameters), s
        assert tape.plant_factors == single.plant_factors == dict(plant.factors), s
    assert len({tuple(t.plant_factors.values()) for t in tapes}) == 3


def test_the_batched_rnl_pid_with_phi_ed_gives_the_single_runs_numbers(two_link):
    """phi = "ed": the bound's velocity is the velocity error, not qd. Batched = single within the RNL PID's
    1e-12 relative (module docstring); the robust term is active, so a batched xi from e instead of ed fails."""
    sc = two_link.replace(robust=dataclasses.replace(two_link.robust, phi="ed"), timing=dict(duration=1.0))
    design = make_design(sc)
    assert design.phi == "ed"
    runs = [("rnlpid", 0), ("rnlpid", 1)]
    for (c, s), tape in zip(runs, simulate_batch(scenario=sc, runs=runs, design=design)):
        single = simulate(scenario=sc, controller=c, seed=s, design=design)
        assert np.abs(single.robust).max() > 0.1  # the robust term acts: xi matters
        _assert_close(single, tape)


def test_the_batched_computed_torque_with_a_non_scalar_T1_gives_the_single_runs_numbers(two_link):
    """Q1 = diag(0.25, 1) makes T1 = diag(0.0455, 0.091), not a multiple of I: the NL PD and NL PID take the
    M T1^-1 M^-1 path (no scalar shortcut); batched = single bit for bit."""
    weights = dataclasses.replace(two_link.weights, Q1=np.diag([0.25, 1.0]))
    sc = two_link.replace(weights=weights, timing=dict(duration=1.0))
    design = make_design(sc)
    T1 = design.nlpd.T1
    assert not np.array_equal(T1, T1[0, 0] * np.eye(2))
    runs = [(c, s) for s in range(2) for c in ("nlpd", "nlpid")]
    for (c, s), tape in zip(runs, simulate_batch(scenario=sc, runs=runs, design=design)):
        _assert_equal(simulate(scenario=sc, controller=c, seed=s, design=design), tape)

"""Every built-in controller on every shipped scenario, on a short window from t = 0: what physics allows.

One test per scenario runs the four controllers in one batch (:func:`nlhinf.loop.batch.simulate_batch`, the loop
behind the README's numbers) on the first 100 control periods at 1 kHz (0.1 s) and the first 1000 at 50 kHz
(0.02 s): long enough for a sampled loop that the design check calls unstable to show it (a mode growing by 1.5x
per sample grows 1e17-fold in 100 samples; the diverging RNL PIDs of the paper's ablations leave within 10), short
enough that a scenario costs a fraction of a second. The design uses a small sample of the scenario's bound box
(3 configurations x 4 vertices instead of 41 x 256): the checks below hold for whichever design the runs use, and
the shipped boxes' designs cost seconds each.

What is asserted, and why it must hold:

- the arm starts at rest on the reference (e = 0 and de/dt = 0 at t = 0, to the bit): the home keyframe is the
  reference's start and every reference starts at rest;
- what the design check predicts: a run diverges only where the check says it may (the sampled loop's spectral
  radius, the chattering layer's relay growth, and for the RNL PID the seed's boundary-layer verdict);
- every recorded sample of a run that did not diverge is finite;
- the applied torque is within the card's actuator limits (ctrlrange times the realism's torque_limit_scale), and a
  run that did not diverge never commanded more than limits.max_torque (a command above it ends the run);
- Newton's bound on the tracking error, joint by joint: from rest on the reference, |e(t)| <= t^2 / 2 sup |e''|,
  where the plant's acceleration is M^-1 times the net joint torque (applied + disturbance + passive - bias) plus
  at most M^-1 times the Coulomb friction, and the reference's is known (:func:`newton_bound`): the window allows
  no more error than that. It is tight where nothing has acted yet (at the first sample the error is half the
  bound, the factor 2 of the margin); a wrong initial state, a shifted reference or torque applied other than
  recorded breaks it.
"""

import mujoco
import numpy as np
import pytest

from nlhinf.app.scenario_files import available_scenarios, load_scenario
from nlhinf.control.controllers import BUILTIN
from nlhinf.design.boundary_layer import visited_layer
from nlhinf.design.checked import prepare
from nlhinf.loop.batch import simulate_batch
from nlhinf.model.plant import draw_factors

SEED = 3
#: Control periods of the window: 100 at 1 kHz (0.1 s), capped at 0.02 s at higher rates (1000 periods at 50 kHz).
PERIODS, MAX_WINDOW = 100, 0.02


def windowed(name: str):
    """The shipped scenario ``name`` cut to its window, with a small bound box; its design and prediction."""
    sc = load_scenario(name)
    window = min(0.1, max(PERIODS / sc.timing.control_rate, MAX_WINDOW))
    short = sc.replace(
        timing=dict(duration=window),
        uncertainty=dict(bound_configurations=3, bound_vertices=4),
        disturbances=tuple(d for d in sc.disturbances if d.start < window),  # those later are outside the run
    )
    design, prediction = prepare(short, policy=False)  # policy=False: a predicted-unstable one runs too
    return short, design, prediction


def predicted_to_diverge_possibly(scenario, design, prediction, controller: str) -> bool:
    """Whether the design check leaves the run open to divergence: predicted unstable, or (RNL PID) a boundary
    layer whose seed's verdict is not "stable" (diverges or marginal: too close to the edge to tell)."""
    if controller in prediction.unstable():
        return True
    if controller != "rnlpid":
        return False
    plant = draw_factors(scenario.uncertainty.parameters, scenario.uncertainty.fraction, SEED)
    (verdict,) = visited_layer(scenario, design, [plant])
    return verdict.verdict != "stable"


def newton_bound(scenario, tape) -> np.ndarray:
    """Per joint, t_k^2 / 2 times the largest error acceleration the plant's dynamics allow up to t_k: (N, n) rad.

    From rest on the reference, e(t) = int_0^t (t - s) e''(s) ds, so |e_j(t)| <= t^2 / 2 sup_{s <= t} |e_j''(s)|,
    and e'' = qdd - qdd_r. On the true (perturbed) plant at the recorded state, M qdd = tau_applied + tau_dist +
    qfrc_passive - qfrc_bias + f, with f the Coulomb friction, a constraint force of at most frictionloss per
    joint: |qdd_j| <= |M^-1 (applied + ...)|_j + (|M^-1| frictionloss)_j. The factor 2 covers the state's change
    within a period, which the samples do not see (the torque is held; M and the bias forces move by well under
    a percent in one period).
    """
    plant = scenario.plant(tape.seed)
    m, d = plant.model, plant.data
    n, N = scenario.robot.n, len(tape.t)
    M = np.zeros((m.nv, m.nv))
    Ms, passive_minus_bias = np.empty((N, n, n)), np.empty((N, n))
    for k in range(N):  # MuJoCo's M and forces at each recorded state; the algebra below on all samples at once
        d.qpos[:n], d.qvel[:n] = tape.q[k], tape.qd[k]
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, M)
        Ms[k] = M[:n, :n]
        passive_minus_bias[k] = d.qfrc_passive[:n] - d.qfrc_bias[:n]
    inverse = np.linalg.inv(Ms)
    net = tape.tau_applied + tape.tau_dist + passive_minus_bias
    qdd = np.abs(np.einsum("kij,kj->ki", inverse, net)) + np.abs(inverse) @ m.dof_frictionloss[:n]
    accel = qdd + np.abs(tape.qdd_r)
    return 2.0 * 0.5 * tape.t[:, None] ** 2 * np.maximum.accumulate(accel, axis=0)


@pytest.mark.parametrize("name", available_scenarios())
def test_every_controller_on_every_scenario_does_what_physics_and_the_design_check_allow(name):
    scenario, design, prediction = windowed(name)
    controllers = [c for c in BUILTIN if c not in prediction.undesignable]  # those refused at design time
    assert set(BUILTIN) - set(controllers) == set(prediction.undesignable)
    tapes = simulate_batch(scenario=scenario, runs=[(c, SEED) for c in controllers], design=design)
    # the card's actuator limits at the joints, in card order (as the loop applies them: ctrlrange x realism)
    m = scenario.plant(SEED).model
    act = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in scenario.robot.actuators]
    limited = m.actuator_ctrllimited[act].astype(bool)
    scale = scenario.realism.torque_limit_scale
    lo = np.where(limited, m.actuator_ctrlrange[act, 0], -np.inf) * scale
    hi = np.where(limited, m.actuator_ctrlrange[act, 1], np.inf) * scale
    for c, tape in zip(controllers, tapes):
        assert tape.t[0] == 0.0 and np.all(tape.e[0] == 0.0) and np.all(tape.ed[0] == 0.0), c
        if tape.diverged:
            assert predicted_to_diverge_possibly(scenario, design, prediction, c), f"{c}: {tape.reason}"
            continue
        assert len(tape.t) == round(scenario.timing.duration * scenario.timing.control_rate), c
        for field in ("q", "qd", "tau", "tau_applied", "robust"):
            assert np.isfinite(getattr(tape, field)).all(), (c, field)
        assert np.all((lo <= tape.tau_applied) & (tape.tau_applied <= hi)), c
        assert np.abs(tape.tau).max() <= scenario.limits.max_torque, c
        bound = newton_bound(scenario, tape)
        assert np.all(np.abs(tape.e) <= bound + 1e-12), (c, (np.abs(tape.e) - bound).max())

"""The identities the loop's cheaper per-period path rests on, each checked by value (issues 21 and 22).

The loop and the stacked laws take shortcuts that change no bit of a run:
MuJoCo's ``mj_fwdVelocity`` gives the bias force of ``mj_comVel`` then
``mj_rne(flg_acc = 0)`` in one call; the stacked model's views of a batch
smaller than its size are made once and reused; the reduced Lyapunov solve
keeps its buffers from call to call; a torque limit of +-inf and a gear of 1
are identities of the applied torque, so the loop skips them. Each test
asserts the bits (``np.array_equal``), not a tolerance: the runs' numbers
are the product, and a shortcut that moved one ulp would move them.
"""

import numpy as np
import pytest

from nlhinf.control.controllers import RNLPID, error_chain, frozen_terms, solve_error_lyapunov_stack
from nlhinf.loop.sim import Actuation, simulate

mujoco = pytest.importorskip("mujoco")


@pytest.mark.parametrize("name", ["two_link", "rm10_rule"])
def test_fwd_velocity_gives_the_bias_force_of_comvel_and_rne_bit_for_bit(name, request):
    sc = request.getfixturevalue(name)
    sd = sc.nominal_model().stacked(3)
    m, d = sd.model, sd.data
    rng = np.random.default_rng(7)
    rne = np.zeros(m.nv)
    for _ in range(200):  # configurations over every turn, speeds from 1e-3 to 1e2 rad/s
        d.qpos[:] = rng.uniform(-np.pi, np.pi, m.nq)
        d.qvel[:] = rng.uniform(-1.0, 1.0, m.nv) * 10.0 ** rng.uniform(-3, 2)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_crb(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, rne)
        mujoco.mj_fwdVelocity(m, d)
        assert np.array_equal(d.qfrc_bias, rne)


def test_a_stacked_model_gives_each_batch_size_the_single_models_rows_bit_for_bit(two_link):
    """Batches of 4, 2 and 4 states again through one model of 4 copies (the views of b < size are made once
    and kept): each row is RigidBodyDynamics.update, coriolis_product and coriolis_matrix of that state."""
    single = two_link.nominal_model()
    sd = single.stacked(4)
    rng = np.random.default_rng(3)
    for b in (4, 2, 4, 2):
        q, qd, w = rng.uniform(-2, 2, (b, 2)), rng.uniform(-5, 5, (b, 2)), rng.uniform(-1, 1, (b, 2))
        M, N, Cw, C = np.zeros((b, 2, 2)), np.zeros((b, 2)), np.zeros((b, 2)), np.zeros((b, 2, 2))
        sd.evaluate(q, qd, M, N, w=w, Cw=Cw)
        M2, N2 = np.zeros((b, 2, 2)), np.zeros((b, 2))
        sd.evaluate(q, qd, M2, N2, C=C)
        for i in range(b):
            single.update(q[i], qd[i])
            assert np.array_equal(M[i], single.M) and np.array_equal(M2[i], single.M)
            assert np.array_equal(N[i], single.N) and np.array_equal(N2[i], single.N)
            assert np.array_equal(Cw[i], single.coriolis_product(w[i], np.zeros(2)))
            assert np.array_equal(C[i], single.coriolis_matrix())


def test_the_reduced_lyapunov_solve_reuses_its_buffers_and_each_state_is_solved_alone(two_link, two_link_design):
    """P of a stack is each state's P of a stack of one, to the bit, and a solve between two others leaves no
    trace in them; each P solves Abar' P + P Abar + Phi = 0 to rounding (1e-10 of ||Phi||, the system's
    condition number at these gains being some 1e3)."""
    design = two_link_design
    rng = np.random.default_rng(5)
    q, qd = rng.uniform(-1, 1, (3, 2)), rng.uniform(-3, 3, (3, 2))
    K = RNLPID.frozen_gain(design, frozen_terms(two_link.nominal_model(), design, q, qd))
    Phi = np.asarray(design.Phi, dtype=float)
    first = solve_error_lyapunov_stack(K, Phi)
    other = solve_error_lyapunov_stack(K[::-1].copy(), Phi)
    again = solve_error_lyapunov_stack(K, Phi)
    assert np.array_equal(first, again) and np.array_equal(other, first[::-1])
    for i in range(3):
        assert np.array_equal(solve_error_lyapunov_stack(K[i : i + 1], Phi)[0], first[i])
        Abar = error_chain(2)
        Abar[:2] = -K[i]
        residual = Abar.T @ first[i] + first[i] @ Abar + Phi
        assert np.abs(residual).max() <= 1e-10 * np.abs(Phi).max()


def test_the_applied_torque_is_the_clip_of_the_motors_torque_bit_for_bit(
    two_link, two_link_design, rm10_rule, rm10_design
):
    """The 2-link's motors are unlimited with unit gears (the loop copies the command); the RM-10's have
    finite ctrlranges, here scaled to a tenth, which its PID's rise from home (about 1 kN m on the
    shoulder in the first 50 ms) passes: those samples are clipped, the others pass unchanged."""
    tape = simulate(
        scenario=two_link.replace(timing=dict(duration=0.2)), controller="pid", seed=1, design=two_link_design
    )
    assert np.array_equal(tape.tau_applied, tape.tau)
    sc = rm10_rule.replace(timing=dict(duration=0.05), realism=dict(torque_limit_scale=0.1))
    p = sc.plant(0)
    act = Actuation.of(sc, p.model, p.data)
    tape = simulate(scenario=sc, controller="pid", seed=0, design=rm10_design)
    assert np.array_equal(tape.tau_applied, np.minimum(np.maximum(tape.tau_motor, act.lo), act.hi))
    assert (tape.tau_applied != tape.tau_motor).any() and np.isfinite(act.lo).all()

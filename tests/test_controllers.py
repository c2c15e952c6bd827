"""nlhinf.control.controllers: the pieces of the control laws that the closed-loop tests do not pin down alone."""

import numpy as np
import pytest
import scipy.linalg as sla

from nlhinf.control.controllers import solve_error_lyapunov_stack, solve_lyapunov


@pytest.mark.parametrize("n", [2, 6])
def test_the_hand_written_lyapunov_solve_equals_scipys(n):
    """The RNL PID solves Abar' P + P Abar + Phi = 0 every step with LAPACK directly; SciPy is the reference."""
    rng = np.random.default_rng(n)
    A = rng.normal(size=(3 * n, 3 * n)) - 3 * n * np.eye(3 * n)  # Hurwitz
    Phi = np.eye(3 * n) + 0.1 * (lambda m: m @ m.T)(rng.normal(size=(3 * n, 3 * n)))
    P = solve_lyapunov(A, Phi)
    ref = sla.solve_continuous_lyapunov(A.T, -Phi)
    np.testing.assert_allclose(P, ref, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(A.T @ P + P @ A + Phi, 0.0, atol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_the_stacked_error_lyapunov_solve_equals_the_single_one(n):
    """For the batched loop: per state, P within 1e-12 of solve_lyapunov on the error loop's Abar (up to three
    joints as the reduced linear system; the RM-10's 18 x 18 by the same Schur method: to the bit), its
    residual at rounding, and the same P whatever the stack."""
    rng = np.random.default_rng(10 + n)
    m, b = 3 * n, 5
    gains = np.concatenate([30 * np.eye(n), 300 * np.eye(n), 1000 * np.eye(n)], axis=1)
    K = gains * (1 + 0.2 * rng.normal(size=(b, n, m)))  # stable error loops, full (coupled) gains
    Phi = np.eye(m) + 0.1 * (lambda r: r @ r.T)(rng.normal(size=(m, m)))
    P = solve_error_lyapunov_stack(K, Phi)
    for i in range(b):
        A = np.zeros((m, m))
        A[:n], A[n : 2 * n, :n], A[2 * n :, n : 2 * n] = -K[i], np.eye(n), np.eye(n)
        assert np.linalg.eigvals(A).real.max() < 0  # a stable loop: the equation has one solution
        ref = solve_lyapunov(A, Phi)
        np.testing.assert_allclose(P[i], ref, rtol=0, atol=1e-12 * np.abs(ref).max())
        np.testing.assert_allclose(A.T @ P[i] + P[i] @ A + Phi, 0.0, atol=1e-12 * np.abs(P[i]).max() * m)
        np.testing.assert_allclose(P[i], P[i].T, rtol=0, atol=1e-13 * np.abs(ref).max())
        if n == 6:
            assert np.array_equal(P[i], ref)
    assert np.array_equal(solve_error_lyapunov_stack(K[3:4], Phi)[0], P[3])
    assert np.array_equal(solve_error_lyapunov_stack(K[::-1], Phi)[::-1], P)


def test_the_integral_enters_the_torque_one_period_late(two_link, two_link_design):
    """tau_k uses int e up to k - 1 (forward Euler kept by the controller): tau_0 has no integral action."""
    from nlhinf.control.controllers import LinearPID
    from nlhinf.model.dynamics import NominalModel

    ctrl = LinearPID(NominalModel.from_robot(two_link.robot), two_link_design)
    model = NominalModel.from_robot(two_link.robot)
    q, qd = np.array([0.1, -0.2]), np.array([0.3, 0.05])
    q_r, qd_r, qdd_r = np.array([0.12, -0.15]), np.array([0.2, 0.0]), np.array([0.5, -0.1])
    e, ed = q - q_r, qd - qd_r
    K = ctrl.K
    n, Ts = 2, two_link_design.period
    model.update(q, qd)
    for z in (np.zeros(n), Ts * e, 2 * Ts * e):
        x = np.concatenate([ed, e, z])
        want = model.M @ (qdd_r - K @ x) + model.N
        np.testing.assert_allclose(ctrl.compute(q, qd, q_r, qd_r, qdd_r), want, rtol=1e-13, atol=1e-12)

"""nlhinf.controllers: the pieces of the control laws that the closed-loop tests do not pin down alone."""

import numpy as np
import pytest
import scipy.linalg as sla

from nlhinf.controllers import solve_lyapunov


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

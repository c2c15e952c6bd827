"""The Lyapunov solvers of the RNL PID's P, eq. (28): ``Abar' P + P Abar + Phi = 0``.

:func:`solve_lyapunov` is one Bartels-Stewart solve through LAPACK (scipy's
``solve_continuous_lyapunov`` without its input validation);
:func:`solve_error_lyapunov_stack` solves a stack of the closed error loops
``Abar = A - B K`` of :func:`error_chain`, with the reduced linear system of
the error state's structure up to three joints (its docstring says how) and
the Schur method above.
"""

from __future__ import annotations

import threading

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack

__all__ = [
    "REDUCED_MAX",
    "error_chain",
    "reduced_system",
    "reduced_unknowns",
    "solve_error_lyapunov_stack",
    "solve_lyapunov",
]


def _no_sort(wr: float, wi: float) -> None:
    return None


def solve_lyapunov(Abar: np.ndarray, Phi: np.ndarray) -> np.ndarray:
    """P with ``Abar' P + P Abar + Phi = 0`` (Bartels-Stewart with LAPACK's dgees and dtrsyl).

    Equivalent to ``scipy.linalg.solve_continuous_lyapunov(Abar.T, -Phi)``
    without its input validation, which costs more than the solve itself at
    the RNL PID's sizes (3n = 6 or 18) and runs every control step.
    """
    t, _, _, _, z, _, info = lapack.dgees(_no_sort, Abar, compute_v=1, sort_t=0)
    if info != 0:
        return sla.solve_continuous_lyapunov(Abar.T, -Phi)
    y, scale, info = lapack.dtrsyl(t, t, z.T @ Phi @ z, trana="T", tranb="N", isgn=1)
    if info < 0:
        return sla.solve_continuous_lyapunov(Abar.T, -Phi)
    return (z @ y @ z.T) * (-1.0 / scale)


def error_chain(n: int) -> np.ndarray:
    """A of the error state x = (e_dot, e, int e) with the feedback left out, shape (3n, 3n): the closed
    loop is ``Abar = A - B K`` with ``B = [I, 0, 0]'``, i.e. A with its first n rows set to -K."""
    A = np.zeros((3 * n, 3 * n))
    A[n : 2 * n, :n] = A[2 * n :, n : 2 * n] = np.eye(n)
    return A


#: Most joints for which :func:`solve_error_lyapunov_stack` solves the reduced linear system (above: Schur).
REDUCED_MAX = 3
_REDUCED_MAX = REDUCED_MAX

_REDUCED_MAPS: dict[int, tuple[np.ndarray, np.ndarray, int]] = {}
_REDUCED_RHS: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


def reduced_unknowns(n: int) -> int:
    """The unknowns of :func:`solve_error_lyapunov_stack`'s reduced system for ``n`` joints, (5n^2 + n)/2, up to
    :data:`REDUCED_MAX` joints; 0 above, where each state is solved by the Schur method instead. The one rule
    the numpy path, the RNL PID's kernel buffers and its kernels' choice of method read."""
    return (5 * n * n + n) // 2 if n <= _REDUCED_MAX else 0


def _error_blocks(u: np.ndarray, K: np.ndarray, Phi: np.ndarray, n: int) -> np.ndarray:
    """P (3n, 3n) from the reduced unknowns u = (upper triangle of P11, P12, P13) and K (module-level note
    in :func:`solve_error_lyapunov_stack`): P22, P23, P33 by the (1,2), (1,3), (2,3) block equations."""
    iu = np.triu_indices(n)
    k = len(iu[0])
    P11 = np.zeros((n, n))
    P11[iu] = u[:k]
    P11[iu[1], iu[0]] = u[:k]
    P12, P13 = u[k : k + n * n].reshape(n, n), u[k + n * n :].reshape(n, n)
    K1, K2, K3 = K[:, :n], K[:, n : 2 * n], K[:, 2 * n :]
    P22 = -Phi[:n, n : 2 * n] + K1.T @ P12 + P11 @ K2 - P13
    P23 = -Phi[:n, 2 * n :] + K1.T @ P13 + P11 @ K3
    P33 = -Phi[n : 2 * n, 2 * n :] + K2.T @ P13 + P12.T @ K3
    return np.block([[P11, P12, P13], [P12.T, P22, P23], [P13.T, P23.T, P33]])


def _error_residual(u: np.ndarray, K: np.ndarray, Phi: np.ndarray, n: int) -> np.ndarray:
    """The (5n^2 + n)/2 equations left for u: the upper triangles of the (1,1), (2,2), (3,3) blocks of
    ``Abar' P + P Abar + Phi`` and the antisymmetric parts of P22 and P33."""
    P = _error_blocks(u, K, Phi, n)
    Abar = error_chain(n)
    Abar[:n] = -K
    R = Abar.T @ P + P @ Abar + Phi
    iu, su = np.triu_indices(n), np.triu_indices(n, 1)
    blocks = [R[i * n : (i + 1) * n, i * n : (i + 1) * n][iu] for i in range(3)]
    return np.concatenate([*blocks, (P - P.T)[n : 2 * n, n : 2 * n][su], (P - P.T)[2 * n :, 2 * n :][su]])


def _reduced_map(n: int, Phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    """For n joints and Phi: G with ``L = [1, vec K] @ G`` the reduced system, its right-hand side, H and p0
    with ``vec P = p0 + ([1, vec K] @ H) u``, and the number r of unknowns.

    Both are affine in u with coefficients affine in K, so they are read off unit vectors with Phi = 0
    (integer coefficients, exact; G and H depend on n only) and the constant part with u = 0, K = 0
    (the right-hand side and p0, per Phi)."""
    r, nk, m = (5 * n * n + n) // 2, 3 * n * n, 3 * n
    Z = np.zeros((n, 3 * n))
    if n not in _REDUCED_MAPS:
        zero = np.zeros((m, m))
        G, H = np.zeros((1 + nk, r, r)), np.zeros((1 + nk, m * m, r))
        for j in range(r):
            e = np.zeros(r)
            e[j] = 1.0
            G[0, :, j] = _error_residual(e, Z, zero, n)
            H[0, :, j] = _error_blocks(e, Z, zero, n).ravel()
            for k in range(nk):
                Kk = np.zeros(nk)
                Kk[k] = 1.0
                Kk = Kk.reshape(n, 3 * n)
                G[1 + k, :, j] = _error_residual(e, Kk, zero, n) - G[0, :, j]
                H[1 + k, :, j] = _error_blocks(e, Kk, zero, n).ravel() - H[0, :, j]
        _REDUCED_MAPS[n] = (G.reshape(1 + nk, r * r), H.reshape(1 + nk, m * m * r), r)
    key = (n, Phi.tobytes())
    if key not in _REDUCED_RHS:
        if len(_REDUCED_RHS) > 64:  # a sweep has a handful of Phi; an open-ended caller does not fill memory
            _REDUCED_RHS.clear()
        _REDUCED_RHS[key] = (-_error_residual(np.zeros(r), Z, Phi, n), _error_blocks(np.zeros(r), Z, Phi, n).ravel())
    G, H, r = _REDUCED_MAPS[n]
    rhs, p0 = _REDUCED_RHS[key]
    return G, rhs, H, p0, r


def reduced_system(n: int, Phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The reduced system of :func:`solve_error_lyapunov_stack` as its nonzeros, for a compiled solve:
    ``L[idx // r, idx % r] += [1, vec K][c] value`` over the columns (c, idx) of ``index`` (2, nnz) and
    ``values`` (nnz,) gives L (r, r), and ``L u = rhs`` (r,) the unknowns (G's integer coefficients, exact)."""
    G, rhs, _, _, _ = _reduced_map(n, Phi)
    c, idx = np.nonzero(G)
    return np.stack([c, idx]).astype(np.int64), np.ascontiguousarray(G[c, idx]), np.ascontiguousarray(rhs)


def solve_error_lyapunov_stack(K: np.ndarray, Phi: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """P_i with ``Abar_i' P_i + P_i Abar_i + Phi = 0`` for the RNL PID's closed error loop of each K_i.

    ``Abar = [[-K1, -K2, -K3], [I, 0, 0], [0, I, 0]]`` on x = (e_dot, e, int e), K of shape (b, n, 3n);
    returns P, shape (b, 3n, 3n).

    The structure leaves fewer unknowns than the m(m+1)/2 of a symmetric P.
    The (1,2), (1,3) and (2,3) block equations give P22, P23 and P33 from
    P11, P12 and P13:

        P22 = K1' P12 + P11 K2 - P13 - Phi12,  P23 = K1' P13 + P11 K3 - Phi13,
        P33 = K2' P13 + P21 K3 - Phi23,

    so (5n^2 + n)/2 unknowns remain (11 for the 2-link against 21), fixed by
    the (1,1), (2,2), (3,3) blocks and the symmetry of P22 and P33: one LU
    solve per state, for the whole stack at once (numpy's batched ``solve``),
    with the system and the back-substitution each one stacked product with K.
    The products are stacked ``(b, 1, k) @ (k, l)``, one per state: a
    ``(b, k) @ (k, l)`` product would be blocked by BLAS by its size, and a
    state's P would depend on the stack it is solved in. It agrees with
    :func:`solve_lyapunov` to about 1e-14 relative (the test holds 1e-12). Above
    :data:`_REDUCED_MAX` joints the system's cost overtakes the Schur method
    (the RM-10's 93 unknowns), so each state is solved with :func:`solve_lyapunov`.
    """
    b, n = K.shape[0], K.shape[1]
    m = 3 * n
    if out is None:
        out = np.empty((b, m, m))
    if not reduced_unknowns(n):
        Abar = error_chain(n)
        for i in range(b):
            Abar[:n] = -K[i]
            out[i] = solve_lyapunov(Abar, Phi)
        return out
    G, H, p0, work = _reduced_work(n, Phi, b)
    coeff, L, L3, rhs, HU, HU3, PU, PU2 = work
    coeff[:, 0, 1:] = K.reshape(b, -1)
    np.matmul(coeff, G, out=L)
    u = np.linalg.solve(L3, rhs)
    np.matmul(coeff, H, out=HU)
    np.matmul(HU3, u, out=PU)
    if out.flags.c_contiguous:
        np.add(PU2, p0, out=out.reshape(b, m * m))
    else:
        out[:] = (PU2 + p0).reshape(b, m, m)
    return out


#: The reduced solve's buffers per (n, Phi, b) (:func:`_reduced_work`), one set per thread (a threaded
#: scheduler may solve two stacks at once).
_REDUCED_WORK = threading.local()


def _reduced_work(n: int, Phi: np.ndarray, b: int) -> tuple:
    """G, H, p0 of :func:`_reduced_map` and the buffers of a stack of b states, made once: the coefficients
    ``[1, vec K]`` (b, 1, 1 + 3n^2), the system (b, 1, r^2) and its (b, r, r) view, the right-hand side
    (b, r, 1), ``[1, vec K] @ H`` (b, 1, 9n^2 r) and its (b, 9n^2, r) view, and its product with u
    (b, 9n^2, 1) with its (b, 9n^2) view. The products are :func:`solve_error_lyapunov_stack`'s, into them."""
    key = (n, b, Phi.tobytes())
    cache = getattr(_REDUCED_WORK, "cache", None)
    if cache is None:
        cache = _REDUCED_WORK.cache = {}
    work = cache.get(key)
    if work is None:
        G, rhs, H, p0, r = _reduced_map(n, Phi)
        mm = 9 * n * n
        if len(cache) > 64:  # as _REDUCED_RHS: a handful of (Phi, b) in a sweep
            cache.clear()
        coeff = np.empty((b, 1, 1 + 3 * n * n))
        coeff[:, 0, 0] = 1.0
        L, HU, PU = np.empty((b, 1, r * r)), np.empty((b, 1, mm * r)), np.empty((b, mm, 1))
        buffers = (coeff, L, L.reshape(b, r, r), np.ascontiguousarray(np.broadcast_to(rhs, (b, r))[..., None]))
        work = cache[key] = (G, H, p0, (*buffers, HU, HU.reshape(b, mm, r), PU, PU[:, :, 0]))
    return work

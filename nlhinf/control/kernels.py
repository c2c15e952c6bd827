"""Compiled per-period kernels of the built-in laws (numba): the arithmetic after the nominal model's MuJoCo calls.

Each kernel takes a batch's rows, shape (b, n) (the reference rows (1, n)), and
does for each row in turn what :mod:`nlhinf.control.controllers` does with
numpy: the error state x = (ed, e, int e) (b, 3n), the torque (b, n), N m, and
the integral's forward Euler step. Row by row with no matrix-matrix product, so
a run's numbers do not depend on its batch; they equal the numpy path's to
rounding (~1e-15 relative per period; tests/control/test_controllers.py, tests/loop/test_batch.py). The RNL PID's
kernels form K (b, n, 3n), P (b, 3n, 3n) of eq. (28) (the reduced linear
system up to :data:`~nlhinf.control.lyapunov.REDUCED_MAX` joints, LAPACK's
Schur method above, as :mod:`nlhinf.control.lyapunov`), ||K|| (Jacobi
rotations on K K'), xi of eq. (23) and Delta v. Buffers are the caller's (made
once; ``scratch`` a flat float64 array sliced here), so a period allocates
nothing. ``@njit(cache=True)``: compiled once per machine beside the sources.
"""

from __future__ import annotations

import llvmlite.binding as llb
import numpy as np
from numba import njit, types
from numba.extending import get_cython_function_address

__all__ = [
    "DGEES_WORK",
    "computed_torque_post",
    "computed_torque_pre",
    "linear_pid",
    "lyapunov_rows",
    "rnl_gains",
    "rnl_torque",
    "scratch_size",
]

# LAPACK from compiled code: scipy's own dgees and dtrsyl (the numpy path's), bound by symbol name rather
# than by address, so the cached machine code links to this process's scipy (an address would be stale).
_VP = types.voidptr
for _name in ("dgees", "dtrsyl"):
    llb.add_symbol(f"nlhinf_{_name}", get_cython_function_address("scipy.linalg.cython_lapack", _name))
_dgees = types.ExternalFunction("nlhinf_dgees", types.void(*([_VP] * 15)))
_dtrsyl = types.ExternalFunction("nlhinf_dtrsyl", types.void(*([_VP] * 13)))

#: dgees' workspace per element of the 3n x 3n matrix's side: 3m, the size scipy's wrapper gives it
#: (the same unblocked path below 75, so the same Schur form as the numpy path's)
DGEES_WORK = 3


def scratch_size(n: int, r: int) -> int:
    """Length of the RNL PID's flat scratch for n joints and r reduced unknowns (0 above the reduced range)."""
    m = 3 * n
    return 2 * n * n + n * m + r * r + r + 5 * m * m + (DGEES_WORK + 2) * m


@njit(cache=True)
def _error_state(q, qd, q_r, qd_r, x, i):
    """Row i of x's first two blocks, ed and e (the integral block is the state)."""
    n = q.shape[1]
    for j in range(n):
        x[i, j] = qd[i, j] - qd_r[0, j]
        x[i, n + j] = q[i, j] - q_r[0, j]


@njit(cache=True)
def _integrate(x, Ts, i):
    """Forward Euler of int e at the control rate, after the torque (as the numpy path: int += Ts e)."""
    n = x.shape[1] // 3
    for j in range(n):
        x[i, 2 * n + j] += Ts * x[i, n + j]


@njit(cache=True)
def _mv(a, v, out):
    """out = a v, the sum in column order (a (m, k), v (k,))."""
    for r in range(a.shape[0]):
        s = 0.0
        for c in range(a.shape[1]):
            s += a[r, c] * v[c]
        out[r] = s


@njit(cache=True)
def _lu(a, piv):
    """LU of a (k, k) in place with partial pivoting (LAPACK's dgetf2); False where a pivot is zero."""
    k = a.shape[0]
    for c in range(k):
        p, big = c, abs(a[c, c])
        for r in range(c + 1, k):
            if abs(a[r, c]) > big:
                p, big = r, abs(a[r, c])
        piv[c] = p
        if big == 0.0:
            return False
        if p != c:
            for j in range(k):
                a[c, j], a[p, j] = a[p, j], a[c, j]
        inv = 1.0 / a[c, c]
        for r in range(c + 1, k):
            a[r, c] *= inv
            f = a[r, c]
            for j in range(c + 1, k):
                a[r, j] -= f * a[c, j]
    return True


@njit(cache=True)
def _lu_solve(a, piv, B):
    """B (k, l) := a^-1 B with the factors of :func:`_lu`."""
    k, l = B.shape
    for c in range(k):
        p = piv[c]
        if p != c:
            for j in range(l):
                B[c, j], B[p, j] = B[p, j], B[c, j]
    for c in range(k):
        for r in range(c + 1, k):
            f = a[r, c]
            for j in range(l):
                B[r, j] -= f * B[c, j]
    for c in range(k - 1, -1, -1):
        for j in range(l):
            B[c, j] /= a[c, c]
        for r in range(c):
            f = a[r, c]
            for j in range(l):
                B[r, j] -= f * B[c, j]


@njit(cache=True)
def computed_torque_pre(q, qd, q_r, qd_r, x, T, w):
    """The NL PD's and NL PID's part before the nominal model: x's ed and e blocks, and w = T x (b, n)."""
    for i in range(q.shape[0]):
        _error_state(q, qd, q_r, qd_r, x, i)
        _mv(T, x[i], w[i])


@njit(cache=True)
def computed_torque_post(M, N, Cw, x, qdd_r, K0, H, T1_inv, rho, Ts, lu, piv, y, tau):
    """tau = M (qdd_r - K0 x) - M T1^-1 M^-1 (C T x + H x) + N row by row (``rho > 0``: T1 = rho I, the
    correction (C T x + H x) / rho), then the integral step. ``lu`` (n, n), ``piv`` (n,), ``y`` (n, 3) scratch."""
    n = M.shape[1]
    for i in range(M.shape[0]):
        xi = x[i]
        _mv(K0, xi, y[:, 1])
        _mv(H, xi, y[:, 0])
        for r in range(n):
            y[r, 1] = qdd_r[0, r] - y[r, 1]  # v
            y[r, 0] += Cw[i, r]  # C T x + H x
        if rho > 0.0:
            for r in range(n):
                y[r, 0] /= rho
        else:
            _correction(M[i], T1_inv, lu, piv, y)
        _mv(M[i], y[:, 1], tau[i])
        for r in range(n):
            tau[i, r] = (tau[i, r] - y[r, 0]) + N[i, r]
        _integrate(x, Ts, i)


@njit(cache=True)
def _correction(M, T1_inv, lu, piv, y):
    """y[:, 0] := M T1^-1 M^-1 y[:, 0] (a T1 other than rho I); y[:, 1] kept, y[:, 2] scratch."""
    lu[:, :] = M
    _lu(lu, piv)
    _lu_solve(lu, piv, y[:, 0:1])
    _mv(T1_inv, y[:, 0], y[:, 2])
    _mv(M, y[:, 2], y[:, 0])


@njit(cache=True)
def linear_pid(q, qd, q_r, qd_r, qdd_r, x, K, M, N, Ts, v, tau):
    """The linear PID's period after the nominal model: x, tau = M (qdd_r - K x) + N row by row, the integral;
    ``v`` (b, n) holds qdd_r - K x."""
    n = q.shape[1]
    for i in range(q.shape[0]):
        _error_state(q, qd, q_r, qd_r, x, i)
        _mv(K, x[i], v[i])
        for r in range(n):
            v[i, r] = qdd_r[0, r] - v[i, r]
        _mv(M[i], v[i], tau[i])
        for r in range(n):
            tau[i, r] += N[i, r]
        _integrate(x, Ts, i)


@njit(cache=True)
def _gains(M, C, T, K0, H, T1_inv, lu, piv, A, K):
    """K = K0 + T1^-1 M^-1 (C T + H) of one state (:meth:`~nlhinf.control.synthesis.Synthesis.gains`)."""
    n, m = T.shape
    for r in range(n):
        for c in range(m):
            s = 0.0
            for j in range(n):
                s += C[r, j] * T[j, c]
            A[r, c] = s + H[r, c]
    lu[:, :] = M
    _lu(lu, piv)
    _lu_solve(lu, piv, A)
    for r in range(n):
        for c in range(m):
            s = 0.0
            for j in range(n):
                s += T1_inv[r, j] * A[j, c]
            K[r, c] = K0[r, c] + s


@njit(cache=True)
def _largest_eigenvalue(g):
    """The largest eigenvalue of the symmetric g (k, k), destroyed: cyclic Jacobi rotations until the
    off-diagonal part is below rounding of the diagonal (exact to rounding, as LAPACK's eigvalsh)."""
    k = g.shape[0]
    for _ in range(100):
        off, diag = 0.0, 0.0
        for p in range(k):
            diag += g[p, p] * g[p, p]
            for q in range(p + 1, k):
                off += g[p, q] * g[p, q]
        if off <= 1e-36 * diag:
            break
        for p in range(k - 1):
            for q in range(p + 1, k):
                if g[p, q] != 0.0:
                    _rotate(g, p, q)
    top = g[0, 0]
    for p in range(1, k):
        top = max(top, g[p, p])
    return top


@njit(cache=True)
def _rotate(g, p, q):
    """The Jacobi rotation that zeroes g[p, q] (Golub and Van Loan, Algorithm 8.5.1)."""
    theta = (g[q, q] - g[p, p]) / (2.0 * g[p, q])
    if abs(theta) > 1e150:  # theta^2 would overflow; t = 1 / (2 theta) to rounding
        t = 0.5 / theta
    else:
        t = 1.0 / (abs(theta) + np.sqrt(theta * theta + 1.0))
        if theta < 0.0:
            t = -t
    c = 1.0 / np.sqrt(t * t + 1.0)
    s = t * c
    for j in range(g.shape[0]):
        gp, gq = g[j, p], g[j, q]
        g[j, p], g[j, q] = c * gp - s * gq, s * gp + c * gq
    for j in range(g.shape[0]):
        gp, gq = g[p, j], g[q, j]
        g[p, j], g[q, j] = c * gp - s * gq, s * gp + c * gq


@njit(cache=True)
def _gain_norm(K, g):
    """||K||_2 = sqrt of the largest eigenvalue of K K' (n, n) (the numpy path's gain_norm), g scratch."""
    n, m = K.shape
    for r in range(n):
        for c in range(n):
            s = 0.0
            for j in range(m):
                s += K[r, j] * K[c, j]
            g[r, c] = s
    return np.sqrt(_largest_eigenvalue(g))


@njit(cache=True)
def _dot(a, b):
    s = 0.0
    for j in range(a.shape[0]):
        s += a[j] * b[j]
    return s


@njit(cache=True)
def _reduced_lyapunov(K, Phi, gidx, gval, rhs, L, u, piv, P):
    """P (3n, 3n) of one K by the reduced linear system (:func:`~nlhinf.control.lyapunov.reduced_system`'s
    G as nonzeros: ``L[idx] += [1, vec K][c] value``); False where the system is singular."""
    n = K.shape[0]
    r = rhs.shape[0]
    L[:, :] = 0.0
    m = K.shape[1]
    for t in range(gval.shape[0]):
        c, idx = gidx[0, t], gidx[1, t]
        f = 1.0 if c == 0 else K[(c - 1) // m, (c - 1) % m]
        L[idx // r, idx % r] += f * gval[t]
    u[:, 0] = rhs
    if not _lu(L, piv):
        return False
    _lu_solve(L, piv, u)
    _error_blocks(u[:, 0], K, Phi, n, P)
    return True


@njit(cache=True)
def _error_blocks(u, K, Phi, n, P):
    """P from u = (upper triangle of P11, P12, P13): P22, P23, P33 by the (1,2), (1,3), (2,3) block
    equations (:func:`~nlhinf.control.lyapunov.solve_error_lyapunov_stack`'s docstring)."""
    k = 0
    for a in range(n):
        for b in range(a, n):
            P[a, b] = P[b, a] = u[k]
            k += 1
    for a in range(n):
        for b in range(n):
            P[a, n + b] = P[n + b, a] = u[k + a * n + b]
            P[a, 2 * n + b] = P[2 * n + b, a] = u[k + n * n + a * n + b]
    for a in range(n):
        for b in range(n):
            s22, s23, s33 = 0.0, 0.0, 0.0
            for j in range(n):  # K1' P12 + P11 K2, K1' P13 + P11 K3, K2' P13 + P21 K3
                s22 += K[j, a] * P[j, n + b] + P[a, j] * K[j, n + b]
                s23 += K[j, a] * P[j, 2 * n + b] + P[a, j] * K[j, 2 * n + b]
                s33 += K[j, n + a] * P[j, 2 * n + b] + P[n + a, j] * K[j, 2 * n + b]
            P[n + a, n + b] = (-Phi[a, n + b] + s22) - P[a, 2 * n + b]
            P[n + a, 2 * n + b] = -Phi[a, 2 * n + b] + s23
            P[2 * n + a, 2 * n + b] = -Phi[n + a, 2 * n + b] + s33
    for a in range(n):
        for b in range(n):
            P[2 * n + b, n + a] = P[n + a, 2 * n + b]


@njit(cache=True)
def _mul(a, b, out):
    """out = a b (k, k), each entry summed in k's order as a dot product, the rows contiguous (vectorised)."""
    m = a.shape[0]
    out[:, :] = 0.0
    for i in range(m):
        for k in range(m):
            f = a[i, k]
            for j in range(m):
                out[i, j] += f * b[k, j]


@njit(cache=True)
def _schur_lyapunov(K, Phi, a, z, Zc, F, Y, wr, wi, work, iwork, chars, P):
    """P (3n, 3n) of one K by Bartels-Stewart with LAPACK's dgees and dtrsyl
    (:func:`~nlhinf.control.lyapunov.solve_lyapunov`); False where LAPACK fails.

    The buffers are C-ordered and LAPACK reads columns, so a[j, i] holds Abar[i, j]: z and t come back
    transposed, z[j, i] = Z[i, j]."""
    n, m = K.shape[0], 3 * K.shape[0]
    a[:, :] = 0.0
    for i in range(n):
        for j in range(m):
            a[j, i] = -K[i, j]
        a[i, n + i] = a[n + i, 2 * n + i] = 1.0  # Abar[n + i, i], Abar[2n + i, n + i]
    iwork[0], iwork[1], iwork[2], iwork[3], iwork[4] = m, 0, work.shape[0], 0, 1
    # jobvs 'V', sort 'N' (select is not referenced then), n, a, lda, sdim, wr, wi, vs, ldvs, work, lwork,
    # bwork (not referenced unsorted), info
    _dgees(chars[0:].ctypes, chars[1:].ctypes, chars.ctypes, iwork[0:].ctypes, a.ctypes, iwork[0:].ctypes,
           iwork[1:].ctypes, wr.ctypes, wi.ctypes, z.ctypes, iwork[0:].ctypes, work.ctypes, iwork[2:].ctypes,
           iwork[5:].ctypes, iwork[3:].ctypes)  # fmt: skip
    if iwork[3] != 0:
        return False
    for i in range(m):  # Zc = Z, C-ordered (z holds Z'): the products below run along contiguous rows
        for j in range(m):
            Zc[i, j] = z[j, i]
    _mul(z, Phi, Y)  # Z' Phi (z is Z')
    _mul(Y, Zc, F)  # F = Z' Phi Z
    # trana 'T', tranb 'N', isgn 1, m, n, A = t, lda, B = t, ldb, C = F, ldc, scale, info: t' Y + Y t = scale F;
    # the equation is its own transpose, so F and Y C-ordered (LAPACK reads their transposes) solve it as well
    _dtrsyl(chars[2:].ctypes, chars[1:].ctypes, iwork[4:].ctypes, iwork[0:].ctypes, iwork[0:].ctypes, a.ctypes,
            iwork[0:].ctypes, a.ctypes, iwork[0:].ctypes, F.ctypes, iwork[0:].ctypes, wr.ctypes,
            iwork[3:].ctypes)  # fmt: skip
    if iwork[3] < 0:
        return False
    _mul(Zc, F, Y)  # Z y
    _mul(Y, z, P)  # (Z y) Z'
    scale = -1.0 / wr[0]
    for i in range(m):
        for j in range(m):
            P[i, j] *= scale
    return True


@njit(cache=True)
def _views(scratch, n, r):
    """The flat scratch as the buffers of one row (:func:`scratch_size`): LU (n, n), C T + H (n, 3n), K K'
    (n, n), the reduced system (r, r) and its unknowns (r, 1), Abar, Z', F, Y, Z (3n, 3n), wr, wi, dgees' work."""
    m = 3 * n
    o1 = n * n
    o2 = o1 + n * m
    o3 = o2 + n * n
    o4 = o3 + r * r
    o5 = o4 + r
    o6, o7, o8, o9, o9z = o5 + m * m, o5 + 2 * m * m, o5 + 3 * m * m, o5 + 4 * m * m, o5 + 5 * m * m
    o10, o11 = o9z + m, o9z + 2 * m
    return (
        scratch[:o1].reshape(n, n),
        scratch[o1:o2].reshape(n, m),
        scratch[o2:o3].reshape(n, n),
        scratch[o3:o4].reshape(r, r),
        scratch[o4:o5].reshape(r, 1),
        scratch[o5:o6].reshape(m, m),
        scratch[o6:o7].reshape(m, m),
        scratch[o7:o8].reshape(m, m),
        scratch[o8:o9].reshape(m, m),
        scratch[o9:o9z].reshape(m, m),
        scratch[o9z:o10],
        scratch[o10:o11],
        scratch[o11 : o11 + DGEES_WORK * m],
    )


@njit(cache=True)
def lyapunov_rows(K, Phi, gidx, gval, rhs, scratch, iwork, chars, P, failed):
    """P[i] of eq. (28) for each gain K[i] (b, n, 3n): the reduced system where ``rhs`` has unknowns (up to
    REDUCED_MAX joints), else the Schur method; ``failed[i]`` 1 where the solve failed (P[i] unset)."""
    n = K.shape[1]
    r = rhs.shape[0]
    lu, A, g, L, u, a, z, F, Y, Zc, wr, wi, work = _views(scratch, n, r)
    bad = 0
    for i in range(K.shape[0]):
        if r > 0:
            ok = _reduced_lyapunov(K[i], Phi, gidx, gval, rhs, L, u, iwork, P[i])
        else:
            ok = _schur_lyapunov(K[i], Phi, a, z, Zc, F, Y, wr, wi, work, iwork, chars, P[i])
        failed[i] = 0 if ok else 1
        bad += failed[i]
    return bad


@njit(cache=True)
def rnl_gains(q, qd, q_r, qd_r, x, M, C, syn, K, scratch, iwork):
    """The RNL PID's part before its Lyapunov solve: x's ed and e blocks and K[i] (b, n, 3n) of each state;
    ``syn`` (n, 10n) is [T | K0 | H | T1^-1]."""
    n = q.shape[1]
    m = 3 * n
    T, K0, H, T1_inv = syn[:, :m], syn[:, m : 2 * m], syn[:, 2 * m : 3 * m], syn[:, 3 * m :]
    lu, A = _views(scratch, n, 0)[:2]
    for i in range(q.shape[0]):
        _error_state(q, qd, q_r, qd_r, x, i)
        _gains(M[i], C[i], T, K0, H, T1_inv, lu, iwork, A, K[i])


@njit(cache=True)
def rnl_torque(qd, qdd_r, x, M, N, K, P, consts, scratch, w, dv, robust_norm, tau):
    """The RNL PID's torque from K and P: w = c B'P x, xi of eq. (23), Delta v, tau = M (qdd_r - K x + Delta v)
    + N row by row, then the integral step. ``consts``: Ts, c, epsilon, 1 / (1 - alpha), alpha, Q_max, M_bar,
    gamma_v, gamma_d, gamma_g, 1.0 where phi is of qd (else of ed)."""
    n = qd.shape[1]
    Ts, c, eps, xi_den, alpha, Q_max = consts[0], consts[1], consts[2], consts[3], consts[4], consts[5]
    M_bar, g_v, g_d, g_g, of_qd = consts[6], consts[7], consts[8], consts[9], consts[10]
    g = scratch[: n * n].reshape(n, n)
    for i in range(qd.shape[0]):
        xi_row = x[i]
        _mv(P[i, :n, :], xi_row, w[i])
        for j in range(n):
            w[i, j] *= c
        s = np.sqrt(_dot(qd[i], qd[i])) if of_qd > 0.0 else np.sqrt(_dot(xi_row[:n], xi_row[:n]))
        phi = g_v * (s * s) + g_d * s + g_g
        xi = xi_den * (alpha * Q_max + alpha * _gain_norm(K[i], g) * np.sqrt(_dot(xi_row, xi_row)) + M_bar * phi)
        wn = np.sqrt(_dot(w[i], w[i]))
        scale = -xi / (wn if wn >= eps else eps)
        for j in range(n):
            dv[i, j] = w[i, j] * scale
        robust_norm[i] = np.sqrt(_dot(dv[i], dv[i]))
        _mv(K[i], xi_row, tau[i])  # K x, then v = (qdd_r - K x) + Delta v into w's row (w is read no more)
        for j in range(n):
            w[i, j] = (qdd_r[0, j] - tau[i, j]) + dv[i, j]
        _mv(M[i], w[i], tau[i])
        for j in range(n):
            tau[i, j] += N[i, j]
        _integrate(x, Ts, i)

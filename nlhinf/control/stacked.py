"""Controllers for a batch of runs: the batched loop's side of the controller protocol.

A :class:`StackedController` holds ``b`` runs of one controller (one design,
one nominal model, ``b`` integral states) and computes their torques in one
call, from the stacked measurements of shape (b, n). The built-ins compute
with stacked numpy arrays and a stacked nominal model
(:class:`nlhinf.model.dynamics.StackedDynamics`: one MuJoCo call per function for
all b runs), so everything but the RM-10 RNL PID's Lyapunov solve is one
operation for all b runs. Each row does the floating-point operations of the
single-run controllers of :mod:`nlhinf.control.controllers`, so they give the same
numbers bit for bit; the 2-link RNL PID alone solves its Lyapunov equations
as one batched linear system
(:func:`nlhinf.control.controllers.solve_error_lyapunov_stack`), within 1e-12
relative (``tests/test_batch.py``).

:func:`stack` is the one entry: it returns a built-in's stacked form, a
plugin's own (a classmethod ``stacked(nominal, design, size)`` on its
class), or :class:`PerRun`, which drives ``size`` ordinary instances one
after the other, so every controller runs in the batched loop.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..model.dynamics import NominalModel
from .controllers import (
    CONTROLLERS,
    NLPD,
    NLPID,
    RNLPID,
    ComputedTorque,
    Controller,
    Design,
    LinearPID,
)

__all__ = ["PerRun", "StackedController", "stack"]


class StackedController:
    """``size`` runs of one controller, advanced together.

    Attributes
    ----------
    size : int
        The number of runs it holds (rows of every call).
    robust_norm : ndarray, shape (size,)
        The per-run scalar of :attr:`nlhinf.control.controllers.Controller.robust_norm` for the last call.
    """

    def __init__(self, size: int) -> None:
        self.size = size
        self.robust_norm = np.zeros(size)

    def compute(
        self, q: np.ndarray, qd: np.ndarray, q_r: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray
    ) -> np.ndarray:
        """Torques, shape (size, n), N m, for measured ``q, qd`` of shape (size, n) and the reference, (n,)."""
        raise NotImplementedError

    def keep(self, mask: np.ndarray) -> None:
        """Drop the runs where ``mask`` (shape (size,), bool) is False (they ended); the rest keep their state."""
        raise NotImplementedError


class PerRun(StackedController):
    """Any :class:`~nlhinf.control.controllers.Controller`, as ``size`` instances called in turn."""

    def __init__(self, cls: type[Controller], nominal: Callable[[], NominalModel], design: Design, size: int) -> None:
        super().__init__(size)
        self.runs = [cls(nominal(), design) for _ in range(size)]
        self._tau: np.ndarray | None = None

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        if self._tau is None or len(self._tau) != self.size:
            self._tau = np.zeros((self.size, q.shape[1]))
        for i, c in enumerate(self.runs):
            self._tau[i] = c.compute(q[i], qd[i], q_r, qd_r, qdd_r)
            self.robust_norm[i] = c.robust_norm
        return self._tau

    def keep(self, mask):
        self.runs = [c for c, k in zip(self.runs, mask) if k]
        self.size = len(self.runs)
        self.robust_norm = self.robust_norm[mask]


def _rows(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``a @ x_i`` for every row ``x_i`` of x: shape (b, m) from a (m, k) or (b, m, k) and x (b, k).

    A stacked product, one matrix-vector product per row, and not ``x @ a.T``:
    BLAS blocks a matrix-matrix product by its size, so a row's result would
    depend on how many runs share the batch. Row by row it does not, and a
    run's numbers are the same bit for bit whichever runs it is batched with.
    """
    return np.matmul(a, x[:, :, None])[:, :, 0]


def _norms(x: np.ndarray) -> np.ndarray:
    """The 2-norm of each row of x (b, k), shape (b,), as ``np.linalg.norm`` of the row gives it (a dot
    product; ``norm(x, axis=1)`` sums the squares in another order)."""
    return np.sqrt(np.matmul(x[:, None, :], x[:, :, None])[:, 0, 0])


class _ComputedTorque(StackedController):
    """The stacked form of :class:`~nlhinf.control.controllers.ComputedTorque` (and of the NL PD and NL PID)."""

    def __init__(self, single: ComputedTorque, size: int) -> None:
        super().__init__(size)
        self.one, self.n = single, single.n
        self.model = single.model.stacked(size)
        self.period = single.design.period
        self._alloc(size)

    def _alloc(self, size: int) -> None:
        n = self.n
        self.x = np.zeros((size, 3 * n))
        self.M = np.zeros((size, n, n))
        self.N = np.zeros((size, n))
        self._y = np.zeros((size, n))

    def keep(self, mask):
        x = self.x[mask]
        self.size = len(x)
        self._alloc(self.size)
        self.x[:] = x
        self.robust_norm = self.robust_norm[mask]

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        n, x = self.n, self.x
        np.subtract(qd, qd_r, out=x[:, :n])
        np.subtract(q, q_r, out=x[:, n : 2 * n])
        tau = self._torque(q, qd, qdd_r)
        x[:, 2 * n :] += self.period * x[:, n : 2 * n]
        return tau

    def _torque(self, q, qd, qdd_r):
        """tau = M (qdd_r - K0 x) - M T1^-1 M^-1 (C T x + H x) + N, row by row."""
        one, x, M = self.one, self.x, self.M
        self.model.evaluate(q, qd, M, self.N, w=_rows(one.T, x), Cw=self._y)
        tau = _rows(M, qdd_r - _rows(one.K0, x))
        self._y += _rows(one.H, x)
        if one.rho is not None:
            self._y /= one.rho
        else:
            self._y = _rows(M, _rows(one.T1_inv, np.linalg.solve(M, self._y[:, :, None])[:, :, 0]))
        tau -= self._y
        tau += self.N
        return tau


class _LinearPID(_ComputedTorque):
    def _torque(self, q, qd, qdd_r):
        M = self.M
        self.model.evaluate(q, qd, M, self.N)
        tau = _rows(M, qdd_r - _rows(self.one.K, self.x))
        tau += self.N
        return tau


class _RNLPID(_ComputedTorque):
    """The RNL PID for b runs: K(q, qd), P and xi per run as in :class:`~nlhinf.control.controllers.RNLPID`."""

    def _alloc(self, size: int) -> None:
        super()._alloc(size)
        n = self.n
        self.C = np.zeros((size, n, n))
        self.P = np.zeros((size, 3 * n, 3 * n))

    def _torque(self, q, qd, qdd_r):
        one, x, M, n = self.one, self.x, self.M, self.n
        design = one.design
        self.model.evaluate(q, qd, M, self.N, C=self.C)
        K = one.synthesis.gains(M, self.C, one.T)  # its products broadcast over the stack, row by row
        RNLPID.lyapunov(design, K, out=self.P)
        w = design.layer_scale * _rows(self.P[:, :n, :], x)
        xi = self._xi(x, qd, K)
        wn = _norms(w)
        scale = -xi / np.where(wn >= design.epsilon, wn, design.epsilon)
        dv = w * scale[:, None]
        self.robust_norm[:] = _norms(dv)
        v = qdd_r - _rows(K, x)
        v += dv
        tau = _rows(M, v)
        tau += self.N
        return tau

    def _xi(self, x: np.ndarray, qd: np.ndarray, K: np.ndarray) -> np.ndarray:
        """xi(x, t) of eq. (23) for each run, shape (b,), as :meth:`nlhinf.control.controllers.RNLPID._xi`."""
        design = self.one.design
        s = _norms(qd if design.phi == "qd" else x[:, : self.n])
        return RNLPID.xi(design, s, RNLPID.gain_norm(K), _norms(x))


_BUILTIN = {LinearPID: _LinearPID, NLPD: _ComputedTorque, NLPID: _ComputedTorque, RNLPID: _RNLPID}


def stack(name: str, nominal: Callable[[], NominalModel], design: Design, size: int) -> StackedController:
    """``size`` runs of controller ``name`` (a key of :data:`~nlhinf.control.controllers.CONTROLLERS`), stacked.

    Parameters
    ----------
    name : str
    nominal : callable
        Returns a new :class:`~nlhinf.model.dynamics.NominalModel` of the scenario
        (the controller's own model; a stacked built-in needs one, the
        per-run adapter one per run).
    design : Design
    size : int

    Raises
    ------
    nlhinf.control.controllers.DesignError
        As the single-run constructor does.
    """
    cls = CONTROLLERS[name]
    form = _BUILTIN.get(cls)
    if form is not None:
        return form(cls(nominal(), design), size)
    own = getattr(cls, "stacked", None)
    if callable(own):
        return own(nominal, design, size)
    return PerRun(cls, nominal, design, size)

"""The built-in control laws, once, for a batch of runs: the loop's side of the controller protocol.

A :class:`StackedController` holds ``b`` runs of one controller (one design,
one nominal model, ``b`` integral states) and computes their torques in one
call from the stacked measurements, shape (b, n). The built-ins' laws are here
and nowhere else (:class:`StackedComputedTorque`, :class:`StackedLinearPID`,
:class:`StackedRNLPID`); a per-run built-in is a batch of one, a row. They use
a stacked nominal model (:class:`nlhinf.model.dynamics.StackedDynamics`) and
stack every product row by row, so a run's numbers do not depend on the runs
it is batched with (``docs/runner.md``); ``tests/test_batch.py`` checks them
against the paper's equations in ``tests/reference``.

:func:`stack` is the one entry: a class's stacked form (a classmethod
``stacked(nominal, design, size)``: the built-ins', or a plugin's own), or
:class:`PerRun`, which drives ``size`` ordinary instances one after the other.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import DesignError
from ..model.dynamics import NominalModel
from .controllers import ComputedTorque
from .design import Design, coriolis_T
from .protocol import Controller
from .registry import CONTROLLERS
from .synthesis import Synthesis

__all__ = ["PerRun", "StackedComputedTorque", "StackedController", "StackedLinearPID", "StackedRNLPID", "stack"]


class StackedController:
    """``size`` runs of one controller, advanced together.

    Attributes
    ----------
    size : int
        The number of runs it holds (rows of every call).
    robust_norm : ndarray, shape (size,)
        The per-run scalar of :attr:`nlhinf.control.protocol.Controller.robust_norm` for the last call.
    """

    #: whether :attr:`robust_norm` may be other than zero (the loop records it only then)
    robust: bool = True
    #: whether :meth:`compute` takes the reference as rows of shape (1, n) as well as (n,): the loop then
    #: passes rows (numpy's same-shape fast path for a batch of one: broadcasting costs about a ufunc call)
    reference_rows: bool = False

    def __init__(self, size: int) -> None:
        self.size = size
        self.robust_norm = np.zeros(size)

    def compute(
        self, q: np.ndarray, qd: np.ndarray, q_r: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray
    ) -> np.ndarray:
        """Torques, shape (size, n), N m, for measured ``q, qd`` of shape (size, n) and the reference, (n,), or
        (1, n) rows where :attr:`reference_rows` is set."""
        raise NotImplementedError

    def keep(self, mask: np.ndarray) -> None:
        """Drop the runs where ``mask`` (shape (size,), bool) is False (they ended); the rest keep their state."""
        raise NotImplementedError


class PerRun(StackedController):
    """Any :class:`~nlhinf.control.protocol.Controller`, as ``size`` instances called in turn."""

    def __init__(self, cls: type[Controller], nominal: Callable[[], NominalModel], design: Design, size: int) -> None:
        super().__init__(size)
        self.runs = [cls(nominal(), design) for _ in range(size)]
        self._tau: np.ndarray | None = None

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        if self._tau is None or len(self._tau) != self.size:
            self._tau = np.zeros((self.size, q.shape[1]))
        for i, c in enumerate(self.runs):
            tau = c.compute(q[i], qd[i], q_r, qd_r, qdd_r)
            if tau is None:  # numpy would store it as NaN, and the run would seem to diverge
                raise TypeError(f"{type(c).__name__}.compute returned None")
            self._tau[i] = tau
            self.robust_norm[i] = c.robust_norm
        return self._tau

    def keep(self, mask):
        self.runs = [c for c, k in zip(self.runs, mask) if k]
        self.size = len(self.runs)
        self.robust_norm = self.robust_norm[mask]


def _rows(a: np.ndarray, x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``a @ x_i`` for every row ``x_i`` of x: shape (b, m) from a (m, k) or (b, m, k) and x (b, k), into
    ``out`` (b, m) if given.

    A stacked product, one matrix-vector product per row, and not ``x @ a.T``:
    BLAS blocks a matrix-matrix product by its size, so a row's result would
    depend on how many runs share the batch. Row by row it does not, and a
    run's numbers are the same bit for bit whichever runs it is batched with.
    """
    if out is None:
        return np.matmul(a, x[:, :, None])[:, :, 0]
    np.matmul(a, x[:, :, None], out=out[:, :, None])
    return out


def _norms(x: np.ndarray) -> np.ndarray:
    """The 2-norm of each row of x (b, k), shape (b,), as ``np.linalg.norm`` of the row gives it (a dot
    product; ``norm(x, axis=1)`` sums the squares in another order)."""
    return np.sqrt(np.matmul(x[:, None, :], x[:, :, None])[:, 0, 0])


class StackedComputedTorque(StackedController):
    """The computed-torque law of the NL PD and NL PID for ``size`` runs, ``tau = Mhat v + Nhat`` row by row.

    ``v = qdd_r - K(q, qd) x`` with K never formed as a matrix:
    ``tau = M (qdd_r - K0 x) - M T1^-1 M^-1 (C T x + H x) + N``, where
    ``K = K0 + T1^-1 M^-1 (C T + H)`` (:meth:`nlhinf.control.synthesis.Synthesis.gains`),
    so one C w product replaces the full C. The integral of e is forward Euler
    at the control rate, after the torque (the sample used at step k sums e up
    to k - 1).

    Parameters
    ----------
    law : type
        The registered class (:class:`nlhinf.control.controllers.ComputedTorque` or a subclass):
        which synthesis of the design it uses, and why it may be undesignable.
    model : NominalModel
        The controller's nominal model (its stacked copies are compiled from it).
    design : Design
    size : int
    """

    robust = False  # no robust term: the RNL PID's subclass has one
    reference_rows = True  # every use broadcasts it over the runs

    def __init__(self, law: type[ComputedTorque], model: NominalModel, design: Design, size: int) -> None:
        reason = law.undesignable(design)
        if reason is not None:
            raise DesignError(f"{law.name}: {reason}")
        super().__init__(size)
        n = model.n
        self.law = law  # a subclass's own gain functions (RNLPID.xi, ...) are the ones that run
        syn: Synthesis = getattr(design, law.synthesis_attr)
        self.n, self.design, self.period, self.synthesis = n, design, design.period, syn
        self.T, self.K0, self.H, self.T1_inv = coriolis_T(syn, design), syn.K0, syn.H, syn.T1_inv
        rho = syn.T1[0, 0]
        #: rho where T1 = rho I (the diagonal case: M T1^-1 M^-1 = I / rho, no solve), else None
        self.rho = float(rho) if np.array_equal(syn.T1, rho * np.eye(n)) else None
        self.model = model.stacked(size)
        self._alloc(size)

    def _alloc(self, size: int) -> None:
        n = self.n
        self.x = np.zeros((size, 3 * n))
        self.M = np.zeros((size, n, n))
        self.N = np.zeros((size, n))
        self._y = np.zeros((size, n))
        self._v, self._w, self._tau = np.zeros((size, n)), np.zeros((size, n)), np.zeros((size, n))
        # views made once (each costs about a small ufunc call): x's three blocks, the buffers as columns
        self._xd, self._xe, self._xint = self.x[:, :n], self.x[:, n : 2 * n], self.x[:, 2 * n :]
        self._x3, self._v3, self._tau3 = self.x[:, :, None], self._v[:, :, None], self._tau[:, :, None]
        self._w3 = self._w[:, :, None]
        self._step = np.zeros((size, n))  # the integral's increment, period * e
        # the scalars the law multiplies by, as arrays of the buffers' shape: numpy converts a Python float at
        # every call, and same-shape operands take its fast path (the products are the same to the bit)
        self._Ts = np.full((size, n), self.period)
        self._layer = np.full((size, n), self.design.layer_scale)

    def keep(self, mask):
        x = self.x[mask]
        self.size = len(x)
        self._alloc(self.size)
        self.x[:] = x
        self.robust_norm = self.robust_norm[mask]

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        np.subtract(qd, qd_r, out=self._xd)
        np.subtract(q, q_r, out=self._xe)
        tau = self._torque(q, qd, qdd_r)
        np.add(self._xint, np.multiply(self._Ts, self._xe, out=self._step), out=self._xint)
        return tau

    def _torque(self, q, qd, qdd_r):
        """tau = M (qdd_r - K0 x) - M T1^-1 M^-1 (C T x + H x) + N, row by row."""
        x3, M, v, tau = self._x3, self.M, self._v, self._tau
        np.matmul(self.T, x3, out=self._w3)  # _rows(T, x, w), on the views made once
        self.model.evaluate(q, qd, M, self.N, w=self._w, Cw=self._y)
        np.matmul(self.K0, x3, out=self._v3)
        np.subtract(qdd_r, v, out=v)
        np.matmul(M, self._v3, out=self._tau3)
        np.matmul(self.H, x3, out=self._w3)
        self._y += self._w
        if self.rho is not None:
            self._y /= self.rho
        else:
            self._y = _rows(M, _rows(self.T1_inv, np.linalg.solve(M, self._y[:, :, None])[:, :, 0]))
        tau -= self._y
        tau += self.N
        return tau


class StackedLinearPID(StackedComputedTorque):
    """The linear PID for ``size`` runs: ``tau = Mhat (qdd_r - K x) + Nhat`` with the constant
    K of :meth:`nlhinf.control.controllers.LinearPID.home_gain`."""

    def __init__(self, law: type[ComputedTorque], model: NominalModel, design: Design, size: int) -> None:
        super().__init__(law, model, design, size)
        model.update(design.home, np.zeros(self.n))
        self.K = law.home_gain(design, model.M.copy())

    def _torque(self, q, qd, qdd_r):
        v, tau = self._v, self._tau
        self.model.evaluate(q, qd, self.M, self.N)
        np.matmul(self.K, self._x3, out=self._v3)  # _rows(K, x), on the views made once
        np.subtract(qdd_r, v, out=v)
        np.matmul(self.M, self._v3, out=self._tau3)  # _rows(M, v)
        np.add(tau, self.N, out=tau)
        return tau


class StackedRNLPID(StackedComputedTorque):
    """The RNL PID for ``size`` runs: the NL PID plus Delta v of Section 5.2
    (:class:`nlhinf.control.controllers.RNLPID` states the law), K(q, qd), P and xi per run."""

    robust = True

    def _alloc(self, size: int) -> None:
        super()._alloc(size)
        n = self.n
        self.C = np.zeros((size, n, n))
        self.P = np.zeros((size, 3 * n, 3 * n))
        # the buffers of the robust term and the views of them its products take, made once
        self._BtP = self.P[:, :n, :]  # B'P, (size, n, 3n)
        self._dv = np.zeros((size, n))
        self._dv3, self._kx3 = self._dv[:, :, None], np.zeros((size, n, 1))
        self._kx = self._kx3[:, :, 0]
        self._row, self._col = self.x[:, None, :], self._x3  # x as (size, 1, 3n) and (size, 3n, 1)
        self._dot = np.zeros((size, 1, 1))  # a row's dot product
        self._sq = self._dot[:, 0, 0]

    def _norm(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """:func:`_norms` of the rows whose views as (b, 1, k) and (b, k, 1) are ``row`` and ``col``, into a
        new (b,) array."""
        np.matmul(row, col, out=self._dot)
        return np.sqrt(self._sq)

    def _torque(self, q, qd, qdd_r):
        M, design, w, w3, dv = self.M, self.design, self._w, self._w3, self._dv
        self.model.evaluate(q, qd, M, self.N, C=self.C)
        K = self.synthesis.gains(M, self.C, self.T)  # its products broadcast over the stack, row by row
        self.law.lyapunov(design, K, out=self.P)
        np.matmul(self._BtP, self._x3, out=w3)  # _rows(P[:, :n, :], x)
        np.multiply(self._layer, w, out=w)  # layer_scale w
        xi = self._xi(qd, K)
        wn = self._norm(w[:, None, :], w3)
        scale = -xi / np.where(wn >= design.epsilon, wn, design.epsilon)
        np.multiply(w, scale[:, None], out=dv)
        self.robust_norm[:] = self._norm(dv[:, None, :], self._dv3)
        np.matmul(K, self._x3, out=self._kx3)  # _rows(K, x)
        v = self._v
        np.subtract(qdd_r, self._kx, out=v)
        v += dv
        np.matmul(M, self._v3, out=self._tau3)  # _rows(M, v)
        tau = self._tau
        tau += self.N
        return tau

    def _xi(self, qd: np.ndarray, K: np.ndarray):
        """xi(x, t) of eq. (23) for each run, shape (b,) (a float for one run: the same operations on one
        number, without numpy's per-call cost)."""
        design, x = self.design, self.x
        s = _norms(qd if design.phi == "qd" else x[:, : self.n])
        K_norm, x_norm = self.law.gain_norm(K), self._norm(self._row, self._col)
        if self.size == 1:
            s, K_norm, x_norm = float(s[0]), float(K_norm[0]), float(x_norm[0])
        return self.law.xi(design, s, K_norm, x_norm)


def stack(name: str, nominal: Callable[[], NominalModel], design: Design, size: int) -> StackedController:
    """``size`` runs of controller ``name`` (a key of :data:`~nlhinf.control.registry.CONTROLLERS`), stacked.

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
    nlhinf.errors.DesignError
        As the single-run constructor does.
    """
    cls = CONTROLLERS[name]
    if _fast(cls):
        return cls.stacked(nominal, design, size)
    return PerRun(cls, nominal, design, size)


def _owner(cls: type, attr: str) -> type:
    return next(k for k in cls.__mro__ if attr in vars(k))


def _fast(cls: type) -> bool:
    """Whether ``cls.stacked`` is the stacked form of the ``compute`` that ``cls`` runs: it is defined on the
    class that defines that ``compute`` or below it (a subclass of a built-in that overrides ``compute``
    without its own ``stacked`` runs per run)."""
    if not callable(getattr(cls, "stacked", None)):
        return False
    return issubclass(_owner(cls, "stacked"), _owner(cls, "compute"))

"""The four controllers of the paper, eqs. (19)-(30), registered under their names.

All four share the computed-torque structure ``tau = Mhat(q) v + Nhat(q, qd)``,
``v = qdd_r - K x (+ Delta v)``, on the error state ``x = [ed, e, int e]`` (eq. 10) and
the nominal model's Mhat and Nhat (:class:`~nlhinf.model.dynamics.NominalModel`, never
the plant): :class:`LinearPID` (K frozen at the home configuration with C = 0),
:class:`NLPD` (eq. 19 with w3 = 0, ref. 11), :class:`NLPID` (eq. 19, K(q, qd)) and
:class:`RNLPID` (the NL PID plus the saturation-function term of Section 5.2). Each law is
one class: its gains, pure functions of the nominal model's terms
(:func:`~nlhinf.control.frozen.frozen_terms`), as classmethods, and its per-period arithmetic
over (runs, joints) (a :class:`~nlhinf.control.stacked.StackedController`; a per-run
controller is a batch of one, whose :meth:`ComputedTorque.compute` takes one state).

The protocol is :class:`~nlhinf.control.protocol.Controller`, the registry
:mod:`nlhinf.control.registry`, the design :mod:`nlhinf.control.design`, the
solvers :mod:`nlhinf.control.lyapunov`; their names are importable from here as
before (``docs/architecture.md``, extension points).
"""

from __future__ import annotations

import inspect
import os
from typing import ClassVar

import numpy as np

from ..errors import DesignError
from ..model.dynamics import NominalModel
from .design import Bounds, Design, alpha_holds, coriolis_T
from .frozen import FrozenTerms, frozen_terms
from .lyapunov import error_chain as error_chain
from .lyapunov import reduced_system, reduced_unknowns, solve_error_lyapunov_stack
from .lyapunov import solve_lyapunov as solve_lyapunov
from .protocol import LAYER_CONTRACT as LAYER_CONTRACT
from .protocol import Controller
from .registry import CONTROLLERS as CONTROLLERS
from .registry import ENTRY_POINTS as ENTRY_POINTS
from .registry import capable as capable
from .registry import controller_code as controller_code
from .registry import load_entry_points as load_entry_points
from .registry import plugin_sources as plugin_sources
from .registry import register
from .registry import resolve_controller as resolve_controller
from .registry import source_digest as source_digest
from .stacked import StackedController
from .synthesis import Synthesis

# Imported ``X as X``: the names this module held before its topics moved out, importable from here as they
# were (re-exported, outside ``__all__``, which names what is defined here).
__all__ = ["BUILTIN", "KERNELS", "NLPD", "NLPID", "RNLPID", "ComputedTorque", "LinearPID", "xi_bound"]

#: The controllers of the paper; every other entry of :data:`CONTROLLERS` is a plugin.
BUILTIN = ("pid", "nlpd", "nlpid", "rnlpid")


#: The per-period path of the built-in laws: "numba", the compiled kernels of :mod:`nlhinf.control.kernels`
#: (the default), or "numpy", the reference path they are tested against; ``NLHINF_KERNELS`` chooses it.
KERNELS = os.environ.get("NLHINF_KERNELS", "numba")


def _kernels(path: str):
    """The kernels module for ``path`` ("numba"), or None (the numpy path); imported on first use, so a
    process that builds no law (``--help``, the report) does not import numba."""
    if path == "numpy":
        return None
    if path != "numba":
        raise ValueError(f"NLHINF_KERNELS must be 'numba' or 'numpy', not {path!r}")
    from . import kernels

    return kernels


#: The methods whose arithmetic the kernels do: a subclass (or a patch) that replaces one of them runs the numpy
#: path, so that its replacement acts (a plugin's doubled xi, a fault injected by a test)
_KERNEL_HOOKS = ("_torque", "_xi", "xi", "gain_norm", "lyapunov", "_norm")


def _hooks(cls: type) -> tuple:
    return tuple(inspect.getattr_static(cls, name, None) for name in _KERNEL_HOOKS)


def xi_bound(b: Bounds, xi_den: float, s, K_norm, x_norm):
    """xi of eq. (23), ``(alpha Q_max + alpha ||K|| ||x|| + M_bar phi) / (1 - alpha)`` with
    ``phi = gamma_v s^2 + gamma_d s + gamma_g``; floats, or arrays of one value per run (the stacked RNL PID).

    ``xi_den`` is ``1 / (1 - alpha)``; ``s`` the velocity norm of ``phi``.
    """
    phi = b.gamma_v * (s * s) + b.gamma_d * s + b.gamma_g  # s * s: a float s**2 is pow(), at times an ulp off
    return xi_den * (b.alpha * b.Q_max + b.alpha * K_norm * x_norm + b.M_bar * phi)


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


class ComputedTorque(Controller, StackedController):
    """Computed torque with an external PID for ``size`` runs, ``tau = Mhat v + Nhat`` row by row; subclasses
    choose K and Delta v.

    ``v = qdd_r - K(q, qd) x`` with K never formed as a matrix:
    ``tau = M (qdd_r - K0 x) - M T1^-1 M^-1 (C T x + H x) + N``, where
    ``K = K0 + T1^-1 M^-1 (C T + H)`` (:meth:`nlhinf.control.synthesis.Synthesis.gains`),
    so one C w product replaces the full C. The integral of e is forward Euler
    at the control rate, after the torque (the sample used at step k sums e up
    to k - 1). The class is the law and the controller at once: the loop's
    :class:`~nlhinf.control.stacked.StackedController` over rows (size, n), and
    the per-run :class:`~nlhinf.control.protocol.Controller` as a batch of one
    (:meth:`compute` of one state, shape (n,), is its one row). The gains the
    design freezes are pure functions of the nominal model's terms (:meth:`frozen_gain`).

    Parameters
    ----------
    model : NominalModel
        The controller's own nominal model (its stacked copies are compiled from it).
    design : Design
    size : int
        The number of runs (rows of every call); 1 for the per-run controller.

    Raises
    ------
    nlhinf.errors.DesignError
        Where :meth:`undesignable` gives a reason.
    """

    synthesis_attr: ClassVar[str] = "nlpid"
    #: the per-period path, "numba" or "numpy" (:data:`KERNELS`), read when a law is built
    kernels: ClassVar[str] = KERNELS
    robust = False  # no robust term: the RNL PID has one
    reference_rows = True  # every use broadcasts it over the runs

    @classmethod
    def undesignable(cls, design: Design) -> str | None:
        """Why this controller cannot be built from ``design``, or None if it can."""
        return None

    @classmethod
    def stacked(cls, nominal, design: Design, size: int):
        """The law for ``size`` runs: an instance of ``size`` rows; ``nominal`` returns the controller's own
        :class:`~nlhinf.model.dynamics.NominalModel`."""
        return cls(nominal(), design, size)

    def __init__(self, model: NominalModel, design: Design, size: int = 1) -> None:
        reason = self.undesignable(design)
        if reason is not None:
            raise DesignError(f"{self.name}: {reason}")
        Controller.__init__(self, model, design)
        StackedController.__init__(self, size)
        n = model.n
        syn: Synthesis = getattr(design, self.synthesis_attr)
        self.period, self.synthesis = design.period, syn
        self.T, self.K0, self.H, self.T1_inv = coriolis_T(syn, design), syn.K0, syn.H, syn.T1_inv
        rho = syn.T1[0, 0]
        #: rho where T1 = rho I (the diagonal case: M T1^-1 M^-1 = I / rho, no solve), else None
        self.rho = float(rho) if np.array_equal(syn.T1, rho * np.eye(n)) else None
        #: the stacked nominal model of the rows (:class:`~nlhinf.model.dynamics.StackedDynamics`)
        self.dynamics = model.stacked(size)
        #: the compiled kernels (:mod:`nlhinf.control.kernels`), or None on the numpy path (chosen, or a hook of
        #: the law replaced: :data:`_KERNEL_HOOKS`)
        self.compiled = _kernels(self.kernels) if self._hooks_are_built_in() else None
        # the kernels' operands, contiguous once (a view would make numba compile another layout)
        self._T, self._K0, self._H = (np.ascontiguousarray(a, dtype=float) for a in (self.T, self.K0, self.H))
        self._T1_inv = np.ascontiguousarray(self.T1_inv, dtype=float)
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
        # the kernels' scratch of one row: the LU of M (n, n), its pivots, (correction, v, product) (n, 3)
        self._lu, self._piv, self._ybuf = np.zeros((n, n)), np.zeros(n + 1, dtype=np.int32), np.zeros((n, 3))

    def _hooks_are_built_in(self) -> bool:
        """Whether every method of :data:`_KERNEL_HOOKS` is the built-in law's this class derives from, as
        the module defined it (not overridden by a subclass, not patched)."""
        base = next((k for k in type(self).__mro__ if k in _BUILT_IN_HOOKS), None)
        return base is not None and _hooks(type(self)) == _BUILT_IN_HOOKS[base]

    def keep(self, mask):
        x = self.x[mask]
        self.size = len(x)
        self._alloc(self.size)
        self.x[:] = x
        self.robust_norm = self.robust_norm[mask]

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        """Torques, shape (size, n), N m, for measured ``q, qd`` of shape (size, n) and the reference, (n,) or
        (1, n) rows; or, for a batch of one, the torque (n,) of one state ``q, qd`` of shape (n,) (the per-run
        controller's call, :class:`~nlhinf.control.protocol.Controller`)."""
        if q.ndim == 1:  # this class's rows, not an override's: a subclass's compute calling super() runs once
            return ComputedTorque.compute(self, q[None], qd[None], q_r, qd_r, qdd_r)[0]
        if self.compiled is not None:
            if q_r.ndim == 1:  # the kernels read the reference as rows (1, n)
                q_r, qd_r, qdd_r = q_r[None], qd_r[None], qdd_r[None]
            return self._compiled(q, qd, q_r, qd_r, qdd_r)
        np.subtract(qd, qd_r, out=self._xd)
        np.subtract(q, q_r, out=self._xe)
        tau = self._torque(q, qd, qdd_r)
        np.add(self._xint, np.multiply(self._Ts, self._xe, out=self._step), out=self._xint)
        return tau

    def _compiled(self, q, qd, q_r, qd_r, qdd_r):
        """:meth:`compute` by the kernels (:func:`~nlhinf.control.kernels.computed_torque_pre` and ``_post``),
        the nominal model between them; the integral step included."""
        k = self.compiled
        k.computed_torque_pre(q, qd, q_r, qd_r, self.x, self._T, self._w)
        self.dynamics.evaluate(q, qd, self.M, self.N, w=self._w, Cw=self._y)
        rho = -1.0 if self.rho is None else self.rho
        k.computed_torque_post(
            self.M, self.N, self._y, self.x, qdd_r, self._K0, self._H, self._T1_inv, rho, self.period,
            self._lu, self._piv, self._ybuf, self._tau,
        )  # fmt: skip
        return self._tau

    def _torque(self, q, qd, qdd_r):
        """tau = M (qdd_r - K0 x) - M T1^-1 M^-1 (C T x + H x) + N, row by row."""
        x3, M, v, tau = self._x3, self.M, self._v, self._tau
        np.matmul(self.T, x3, out=self._w3)  # _rows(T, x, w), on the views made once
        self.dynamics.evaluate(q, qd, M, self.N, w=self._w, Cw=self._y)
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

    def linear_gain(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Feedback gain of ``v = qdd_r - K_eff x`` near ``x = 0`` at the state ``(q, qd)``, shape (n, 3n)
        (:meth:`frozen_gain` at that one state)."""
        return self.frozen_gain(self.design, frozen_terms(self.model, self.design, q[None], qd[None]))[0]

    @classmethod
    def frozen_gain(cls, design: Design, terms: FrozenTerms) -> np.ndarray:
        """K(q, qd) of eq. (19) at every state of ``terms``, shape (b, n, 3n) (products broadcast over the
        states, each state's the single state's to the bit)."""
        syn: Synthesis = getattr(design, cls.synthesis_attr)
        return syn.gains(terms.M, terms.C, coriolis_T(syn, design))


@register
class LinearPID(ComputedTorque):
    """Computed torque with a linear PID of constant gains.

    K is the NL PID's K(q, qd) evaluated once on the nominal model at the home
    configuration with zero velocity, so C = 0: the same design weights with
    the state dependence removed.
    """

    name = "pid"
    label = "linear PID"
    colour = "#7f7f7f"
    baseline = True

    def __init__(self, model: NominalModel, design: Design, size: int = 1) -> None:
        super().__init__(model, design, size)
        model.update(design.home, np.zeros(self.n))
        #: the constant K, shape (n, 3n) (:meth:`home_gain`)
        self.K = self.home_gain(design, model.M.copy())
        self._Kc = np.ascontiguousarray(self.K)

    def _compiled(self, q, qd, q_r, qd_r, qdd_r):
        self.dynamics.evaluate(q, qd, self.M, self.N)
        self.compiled.linear_pid(
            q, qd, q_r, qd_r, qdd_r, self.x, self._Kc, self.M, self.N, self.period, self._v, self._tau
        )
        return self._tau

    def _torque(self, q, qd, qdd_r):
        v, tau = self._v, self._tau
        self.dynamics.evaluate(q, qd, self.M, self.N)
        np.matmul(self.K, self._x3, out=self._v3)  # _rows(K, x), on the views made once
        np.subtract(qdd_r, v, out=v)
        np.matmul(self.M, self._v3, out=self._tau3)  # _rows(M, v)
        np.add(tau, self.N, out=tau)
        return tau

    @classmethod
    def home_gain(cls, design: Design, M_home: np.ndarray) -> np.ndarray:
        """The constant K, shape (n, 3n): the NL PID's K at the nominal inertia ``M_home`` (n, n) of the home
        configuration, with C = 0."""
        n = M_home.shape[0]
        return getattr(design, cls.synthesis_attr).gains(M_home, np.zeros((n, n)))

    @classmethod
    def frozen_gain(cls, design: Design, terms: FrozenTerms) -> np.ndarray:
        """The constant K at every state of ``terms``, shape (b, n, 3n) (a read-only broadcast)."""
        K = cls.home_gain(design, terms.M_home)
        return np.broadcast_to(K, (len(terms.M), *K.shape))

    def linear_gain(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return self.K


@register
class NLPD(ComputedTorque):
    """NL PD of Feng and Postlethwaite (ref. 11): eq. (19) with w3 = 0."""

    name = "nlpd"
    label = "NL PD"
    colour = "#d62728"
    synthesis_attr = "nlpd"


@register
class NLPID(ComputedTorque):
    """NL PID: eq. (19) with the state-dependent gains of Section 4."""

    name = "nlpid"
    label = "NL PID"
    colour = "#1f77b4"
    extends = "nlpd"
    reads = frozenset({"controller"})


@register
class RNLPID(ComputedTorque):
    """RNL PID: NL PID plus the robust term Delta v of Section 5.2.

    ``v = qdd_r - K(q, qd) x + Delta v`` (26) with, at every control step,
    ``Abar = A - B K(q, qd)`` (28), P solving ``Abar' P + P Abar + Phi = 0``,
    ``Psi = x' P x``, ``xi`` from eq. (23) with
    ``phi = gamma_v ||s||^2 + gamma_d ||s|| + gamma_g`` (s = qd or ed, the
    design's ``phi``; see :mod:`nlhinf.control.bounds` for why qd is the bound), and,
    with ``w = c B'Px`` (c = ``layer_scale``: 1 for eq. (25), 2 for
    ``B' dPsi/dx`` of eq. (30)),

        Delta v = -xi w / ||w||   if ||w|| >= epsilon,
        Delta v = -xi w / epsilon otherwise.

    Eq. (30) as printed normalises the first branch by ``||dPsi/dx||`` and
    drops ``B'`` in the second; both are typos against eq. (25) and the proof
    that follows it (Delta v must be opposite to ``B' dPsi/dx`` with modulus
    xi), so both branches use w here. The direction of Delta v is the same
    for either c; c only sets where the linear branch begins and its gain.
    """

    name = "rnlpid"
    label = "RNL PID"
    colour = "#2ca02c"
    robust = True  # the loop records its robust_norm
    robust_term = True
    boundary_layer = True
    # its Lyapunov solve and gain norm per period: two to three times the NL PID's batched period
    # (benchmarks/speed.py)
    period_cost = 2.5
    extends = "nlpid"
    reads = frozenset({"controller", "robust"})

    @classmethod
    def undesignable(cls, design: Design) -> str | None:
        a = design.bounds.alpha
        if not alpha_holds(a):
            drivers = ", ".join(f"{name} ({value:.3g})" for name, value in design.bounds.alpha_drivers)
            return (
                f"alpha = sup ||M^-1 Mhat - I|| = {a:.4g} >= 1 over the uncertainty box: hypothesis 2 of "
                "Section 5.1 fails and xi of eq. (23) is unbounded (narrow uncertainty.bound_parameters"
                + (f"; alpha with one parameter off nominal at a time: {drivers}" if drivers else "")
                + ")"
            )
        return None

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
        # the kernels' K of each row, the scratch of one row, the integers LAPACK and the LU take
        r = reduced_unknowns(n)
        self._K = np.zeros((size, n, 3 * n))
        self._scratch = np.zeros(self.compiled.scratch_size(n, r) if self.compiled is not None else 0)
        self._iwork, self._failed = np.zeros(6 + 3 * n + r, dtype=np.int32), np.zeros(size, dtype=np.int32)

    def __init__(self, model: NominalModel, design: Design, size: int = 1) -> None:
        super().__init__(model, design, size)
        n, b = self.n, design.bounds
        Phi = np.ascontiguousarray(design.Phi, dtype=float)
        #: the kernels' constants: [T | K0 | H | T1^-1], Phi, the reduced system's nonzeros (up to REDUCED_MAX
        #: joints; none above: the Schur method), LAPACK's flags, the scalars of the robust term
        self._syn = np.ascontiguousarray(np.hstack([self._T, self._K0, self._H, self._T1_inv]))
        self._Phi = Phi
        if reduced_unknowns(n):
            self._gidx, self._gval, self._rhs = reduced_system(n, Phi)
        else:
            self._gidx, self._gval, self._rhs = np.zeros((2, 0), dtype=np.int64), np.zeros(0), np.zeros(0)
        self._chars = np.frombuffer(b"VNT", dtype=np.uint8).copy()
        self._consts = np.array(
            [self.period, design.layer_scale, design.epsilon, 1.0 / (1.0 - b.alpha), b.alpha, b.Q_max, b.M_bar,
             b.gamma_v, b.gamma_d, b.gamma_g, 1.0 if design.phi == "qd" else 0.0]
        )  # fmt: skip

    def _compiled(self, q, qd, q_r, qd_r, qdd_r):
        k, M, K, P = self.compiled, self.M, self._K, self.P
        self.dynamics.evaluate(q, qd, M, self.N, C=self.C)
        k.rnl_gains(q, qd, q_r, qd_r, self.x, M, self.C, self._syn, K, self._scratch, self._iwork)
        if k.lyapunov_rows(K, self._Phi, self._gidx, self._gval, self._rhs, self._scratch, self._iwork,
                           self._chars, P, self._failed):  # fmt: skip
            rows = np.flatnonzero(self._failed)  # LAPACK failed, or a singular system: the numpy path's solve and error
            P[rows] = self.lyapunov(self.design, K[rows])
        k.rnl_torque(qd, qdd_r, self.x, M, self.N, K, P, self._consts, self._scratch, self._w, self._dv,
                     self.robust_norm, self._tau)  # fmt: skip
        return self._tau

    def _norm(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """:func:`_norms` of the rows whose views as (b, 1, k) and (b, k, 1) are ``row`` and ``col``, into a
        new (b,) array."""
        np.matmul(row, col, out=self._dot)
        return np.sqrt(self._sq)

    def _torque(self, q, qd, qdd_r):
        M, design, w, w3, dv = self.M, self.design, self._w, self._w3, self._dv
        self.dynamics.evaluate(q, qd, M, self.N, C=self.C)
        K = self.synthesis.gains(M, self.C, self.T)  # its products broadcast over the stack, row by row
        self.lyapunov(design, K, out=self.P)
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
        K_norm, x_norm = self.gain_norm(K), self._norm(self._row, self._col)
        if self.size == 1:
            s, K_norm, x_norm = float(s[0]), float(K_norm[0]), float(x_norm[0])
        return self.xi(design, s, K_norm, x_norm)

    @classmethod
    def lyapunov(cls, design: Design, K: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """P of ``Abar' P + P Abar + Phi = 0`` (28) for each gain K (b, n, 3n), shape (b, 3n, 3n)
        (:func:`solve_error_lyapunov_stack`)."""
        return solve_error_lyapunov_stack(K, np.asarray(design.Phi, dtype=float), out=out)

    @staticmethod
    def gain_norm(K: np.ndarray) -> np.ndarray:
        """||K_i||_2 of each gain K (b, n, 3n), shape (b,), from the n x n Gram matrices (cheaper than an SVD)."""
        return np.sqrt(np.linalg.eigvalsh(np.matmul(K, K.transpose(0, 2, 1)))[:, -1])

    @classmethod
    def xi(cls, design: Design, s, K_norm, x_norm):
        """xi of eq. (23) (:func:`xi_bound`) with the design's bounds; floats or arrays of one value per state."""
        return xi_bound(design.bounds, 1.0 / (1.0 - design.bounds.alpha), s, K_norm, x_norm)

    @classmethod
    def layer_gain(cls, design: Design, terms: FrozenTerms) -> np.ndarray:
        """K plus the gain ``(xi / epsilon) c B'P`` of the linear branch at x = 0, at every state of ``terms``,
        shape (b, n, 3n) (the boundary layer the stability check freezes)."""
        n = terms.M.shape[-1]
        K = cls.frozen_gain(design, terms)
        P = cls.lyapunov(design, K)
        s = np.sqrt(np.einsum("bi,bi->b", terms.qd, terms.qd)) if design.phi == "qd" else np.zeros(len(K))
        xi0 = cls.xi(design, s, cls.gain_norm(K), 0.0)
        return K + ((xi0 / design.epsilon) * design.layer_scale)[:, None, None] * P[:, :n, :]

    @classmethod
    def relay_growth(cls, design: Design, terms: FrozenTerms) -> np.ndarray:
        """Per-sample growth of the robust term when it chatters as a relay, at every state of ``terms``,
        shape (b,).

        Outside the boundary layer ``||Delta v|| = xi``, and a held Delta v moves
        ed by about ``Ts xi`` in one period; eq. (23) feeds ``||x||`` back into
        xi with the gain ``alpha ||K|| / (1 - alpha)``. The relay's amplitude
        therefore grows from sample to sample by about ``Ts alpha ||K|| /
        (1 - alpha)`` (times ``||M^-1 Mhat||`` on the plant): at or above one it
        runs away, whatever epsilon.
        """
        b = design.bounds
        return design.period * b.alpha * cls.gain_norm(cls.frozen_gain(design, terms)) * (1.0 / (1.0 - b.alpha))


#: The kernel hooks of each built-in law as this module defines them (:meth:`ComputedTorque._hooks_are_built_in`).
_BUILT_IN_HOOKS = {cls: _hooks(cls) for cls in (LinearPID, NLPD, NLPID, RNLPID)}

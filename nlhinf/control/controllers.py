"""The four controllers of the paper, eqs. (19)-(30), registered under their names.

All four share the computed-torque structure ``tau = Mhat(q) v + Nhat(q, qd)``,
``v = qdd_r - K x (+ Delta v)``, on the error state ``x = [ed, e, int e]`` (eq. 10) and
the nominal model's Mhat and Nhat (:class:`~nlhinf.model.dynamics.NominalModel`, never
the plant): :class:`LinearPID` (K frozen at the home configuration with C = 0),
:class:`NLPD` (eq. 19 with w3 = 0, ref. 11), :class:`NLPID` (eq. 19, K(q, qd)) and
:class:`RNLPID` (the NL PID plus the saturation-function term of Section 5.2). Their gains
are pure functions of the nominal model's terms (:func:`~nlhinf.control.frozen.frozen_terms`),
classmethods on the classes; their laws run in stacked form (:mod:`nlhinf.control.stacked`).

The protocol is :class:`~nlhinf.control.protocol.Controller`, the registry
:mod:`nlhinf.control.registry`, the design :mod:`nlhinf.control.design`, the
solvers :mod:`nlhinf.control.lyapunov`; their names are importable from here as
before (``docs/architecture.md``, extension points).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from ..model.dynamics import NominalModel
from .design import Bounds, Design, coriolis_T
from .frozen import FrozenTerms, frozen_terms
from .lyapunov import error_chain as error_chain
from .lyapunov import solve_error_lyapunov_stack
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
from .synthesis import Synthesis

# Imported ``X as X``: the names this module held before its topics moved out, importable from here as they
# were (re-exported, outside ``__all__``, which names what is defined here).
__all__ = ["BUILTIN", "NLPD", "NLPID", "RNLPID", "ComputedTorque", "LinearPID", "xi_bound"]

#: The controllers of the paper; every other entry of :data:`CONTROLLERS` is a plugin.
BUILTIN = ("pid", "nlpd", "nlpid", "rnlpid")


def xi_bound(b: Bounds, xi_den: float, s, K_norm, x_norm):
    """xi of eq. (23), ``(alpha Q_max + alpha ||K|| ||x|| + M_bar phi) / (1 - alpha)`` with
    ``phi = gamma_v s^2 + gamma_d s + gamma_g``; floats, or arrays of one value per run (the stacked RNL PID).

    ``xi_den`` is ``1 / (1 - alpha)``; ``s`` the velocity norm of ``phi``.
    """
    phi = b.gamma_v * (s * s) + b.gamma_d * s + b.gamma_g  # s * s: a float s**2 is pow(), at times an ulp off
    return xi_den * (b.alpha * b.Q_max + b.alpha * K_norm * x_norm + b.M_bar * phi)


class ComputedTorque(Controller):
    """Computed torque with an external PID, ``tau = Mhat v + Nhat``; subclasses choose K and Delta v.

    The law itself exists once, for a batch of runs: :meth:`stacked` returns it
    (:mod:`nlhinf.control.stacked`), and a per-run instance is a batch of one,
    its :meth:`compute` one row. The gains the design freezes are pure
    functions of the nominal model's terms (:meth:`frozen_gain`).
    """

    synthesis_attr: ClassVar[str] = "nlpid"

    @classmethod
    def undesignable(cls, design: Design) -> str | None:
        """Why this controller cannot be built from ``design``, or None if it can."""
        return None

    @classmethod
    def stacked(cls, nominal, design: Design, size: int):
        """The law for ``size`` runs (:class:`nlhinf.control.stacked.StackedComputedTorque`); ``nominal``
        returns the controller's own :class:`~nlhinf.model.dynamics.NominalModel`."""
        from .stacked import StackedComputedTorque  # the stacked module builds on this one

        return StackedComputedTorque(cls, nominal(), design, size)

    def __init__(self, model: NominalModel, design: Design) -> None:
        super().__init__(model, design)
        self.row = self.stacked(lambda: model, design, 1)  # raises DesignError if undesignable
        self.synthesis: Synthesis = self.row.synthesis
        self.robust_norm = 0.0

    def compute(
        self, q: np.ndarray, qd: np.ndarray, q_r: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray
    ) -> np.ndarray:
        """Torque for the measured ``q, qd`` and the reference at this sample, each shape (n,): one row."""
        tau = self.row.compute(q[None], qd[None], q_r, qd_r, qdd_r)[0]
        self.robust_norm = float(self.row.robust_norm[0])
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

    @classmethod
    def stacked(cls, nominal, design: Design, size: int):
        """The law for ``size`` runs (:class:`nlhinf.control.stacked.StackedLinearPID`)."""
        from .stacked import StackedLinearPID

        return StackedLinearPID(cls, nominal(), design, size)

    def __init__(self, model: NominalModel, design: Design) -> None:
        super().__init__(model, design)
        self.K = self.row.K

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
        if not a < 1:
            drivers = ", ".join(f"{name} ({value:.3g})" for name, value in design.bounds.alpha_drivers)
            return (
                f"alpha = sup ||M^-1 Mhat - I|| = {a:.4g} >= 1 over the uncertainty box: hypothesis 2 of "
                "Section 5.1 fails and xi of eq. (23) is unbounded (narrow uncertainty.bound_parameters"
                + (f"; alpha with one parameter off nominal at a time: {drivers}" if drivers else "")
                + ")"
            )
        return None

    @classmethod
    def stacked(cls, nominal, design: Design, size: int):
        """The law for ``size`` runs (:class:`nlhinf.control.stacked.StackedRNLPID`)."""
        from .stacked import StackedRNLPID

        return StackedRNLPID(cls, nominal(), design, size)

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

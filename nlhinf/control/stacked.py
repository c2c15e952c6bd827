"""The loop's side of the controller protocol: a controller for a batch of runs.

A :class:`StackedController` holds ``b`` runs of one controller (one design,
one nominal model, ``b`` integral states) and computes their torques in one
call from the stacked measurements, shape (b, n). The built-in laws are such
classes themselves (:mod:`nlhinf.control.controllers`: each law one class,
its rows stacked row by row, so a run's numbers do not depend on the runs it
is batched with, ``docs/runner.md``).

:func:`stack` is the one entry: a class's stacked form (a classmethod
``stacked(nominal, design, size)``: the built-ins', or a plugin's own), or
:class:`PerRun`, which drives ``size`` ordinary instances one after the other.
The names ``StackedComputedTorque``, ``StackedLinearPID`` and ``StackedRNLPID``
of the two-class layout remain as deprecated factories.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..model.dynamics import NominalModel
from .design import Design
from .protocol import Controller
from .registry import CONTROLLERS

__all__ = ["PerRun", "StackedController", "stack"]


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
            self.robust_norm[i : i + 1] = c.robust_norm  # a float, or a built-in's row (1,)
        return self._tau

    def keep(self, mask):
        self.runs = [c for c, k in zip(self.runs, mask) if k]
        self.size = len(self.runs)
        self.robust_norm = self.robust_norm[mask]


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


#: The stacked classes of the two-class layout, now the registered laws themselves (deprecated names).
_DEPRECATED = {"StackedComputedTorque": "ComputedTorque", "StackedLinearPID": "LinearPID", "StackedRNLPID": "RNLPID"}


def __getattr__(name: str):
    """``StackedLinearPID(law, model, design, size)`` and its siblings, as ``law(model, design, size)``, with a
    DeprecationWarning: the registered class is the stacked law."""
    if name not in _DEPRECATED:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import warnings

    def factory(law: type, model: NominalModel, design: Design, size: int) -> StackedController:
        warnings.warn(
            f"nlhinf.control.stacked.{name} is deprecated: the registered class is the stacked law, "
            f"use {law.__name__}(model, design, size) (nlhinf.control.controllers.{_DEPRECATED[name]})",
            DeprecationWarning,
            stacklevel=2,
        )
        return law(model, design, size)

    return factory

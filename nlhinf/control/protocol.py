"""The controller protocol: :class:`Controller`, which every controller, built-in or plugin, subclasses.

Its docstring is the protocol (what a controller is given and must do, and
what a class with a boundary layer to check provides, :data:`LAYER_CONTRACT`);
:func:`nlhinf.control.registry.register` files a subclass under its name.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from ..model.dynamics import NominalModel
from .design import Design
from .frozen import FrozenTerms

__all__ = ["LAYER_CONTRACT", "Controller"]

#: What a class with ``boundary_layer = True`` provides for the checks of its layer (:class:`Controller`).
LAYER_CONTRACT = ("frozen_gain", "lyapunov", "gain_norm", "xi", "layer_gain", "relay_growth")


class Controller:
    """A controller of the benchmark: the protocol that built-ins and plugins follow.

    **The controller protocol** (what every controller, built-in or plugin, is given and must do):

    * ``Controller(model, design)``: ``model`` is the controller's *own*
      :class:`~nlhinf.model.dynamics.NominalModel`, compiled from the nominal MJCF
      (``model.update(q, qd)`` then ``model.M``, ``model.N``,
      ``model.coriolis_product(w, out)``, ``model.gravity()``); ``design`` is
      the :class:`~nlhinf.control.design.Design` of the scenario (control period, the Section 3
      syntheses, bounds, home configuration). Nothing else: a controller never
      sees the simulated plant (its MjModel/MjData), the drawn parameters, the
      disturbances or the payload.
    * ``compute(q, qd, q_r, qd_r, qdd_r) -> tau``, once per control period:
      the measured joint positions (rad) and velocities (rad/s) and the
      reference's position, velocity and acceleration at this sample, each
      shape (n,); it returns the joint torques, shape (n,), N m, held over the
      period (a buffer the next call may overwrite). It keeps its own state
      (an integral, say) and should not allocate per step.
    * class attributes ``name`` (the registry and command-line name: letters,
      digits, ``_``, ``-``) and ``label`` (for tables); optionally ``reads``
      (the scenario tables of :data:`nlhinf.model.scenario.CONTROLLER_TABLES` it
      depends on), ``robust_norm`` (a scalar, recorded on ``/robust_term`` when
      the class sets ``robust_term = True``), ``colour`` (of its lines in the
      plots) and the classmethod ``undesignable(design)`` (why it cannot run, or
      None). The other capabilities below (``boundary_layer``, ``extends``,
      ``baseline``) place the paper's controllers in its comparisons; a plugin
      leaves them at their defaults unless it takes such a place.
    * For the sampled-data check (:mod:`nlhinf.design.stability`), optionally:
      ``linear_gain(q, qd)`` on an instance, or the classmethod
      ``frozen_gain(design, terms)`` giving it at every state of a
      :class:`~nlhinf.control.frozen.FrozenTerms` at once (the built-ins' way, no instance).
    * **A boundary layer to check** (``boundary_layer = True``): the class's
      robust term has the saturation form of :class:`~nlhinf.control.controllers.RNLPID`, ``Delta v =
      -xi w / max(||w||, epsilon)`` with ``w = c B'P x`` (c, epsilon: the
      design's ``layer_scale``, ``epsilon``), and the class provides the
      classmethods of :data:`LAYER_CONTRACT` (:func:`~nlhinf.control.registry.register` refuses a class
      that lacks one, naming it), pure functions of the design and the nominal
      model's terms: ``frozen_gain(design, terms)``, K at every state of a
      :class:`~nlhinf.control.frozen.FrozenTerms`, shape (b, n, 3n); ``lyapunov(design, K,
      out=None)``, P for each K, shape (b, 3n, 3n) (into ``out`` if given),
      whose first n rows are the layer's ``B'P``; ``gain_norm(K)``, the
      ``||K||`` its xi reads, shape (b,); ``xi(design, s, K_norm, x_norm)``,
      the relay magnitude ``||Delta v||`` outside the layer, rad/s^2, for the
      velocity norm ``s`` (rad/s) that the design's ``phi`` names, ``||K||``
      and ``||x||``, floats or arrays of one value per state (eq. 23 for the
      RNL PID); ``layer_gain(design, terms)``, K plus the linear branch's gain
      ``(xi / epsilon) c B'P`` at x = 0, shape (b, n, 3n); and
      ``relay_growth(design, terms)``, the relay's growth per sample on the
      nominal model, shape (b,). :mod:`nlhinf.design.stability` freezes
      ``layer_gain`` and ``relay_growth``; :mod:`nlhinf.design.boundary_layer`
      marches its reduced model with the other four. They must be the law the
      class runs: a subclass of :class:`~nlhinf.control.controllers.RNLPID` that overrides ``xi`` runs,
      and is checked, with its own.
    * In the lockstep loop (:mod:`nlhinf.loop.batch`, a single run being a batch
      of one) every controller runs as ``size`` instances called in turn
      (:class:`nlhinf.control.stacked.PerRun`); a classmethod
      ``stacked(nominal, design, size)`` returning a
      :class:`nlhinf.control.stacked.StackedController` (all runs in one call, shape
      (size, n)) makes it faster. Each built-in is such a class itself
      (:class:`~nlhinf.control.controllers.ComputedTorque`, one class per law); a subclass of a built-in
      that overrides ``compute`` runs per run unless it gives its own ``stacked``.
    * The arrays ``compute`` receives are the loop's buffers, valid for that
      call: a controller copies what it keeps and never writes into them.

    A plugin is such a subclass in a file (``--controller PATH.py:Class``), a
    module (``package.module:Class``) or an installed package's
    ``nlhinf.controllers`` entry point; :func:`~nlhinf.control.registry.resolve_controller` loads it.
    ``benchmarks/controllers/slotine_li.py`` is a worked example.

    The four built-ins share :class:`~nlhinf.control.controllers.ComputedTorque`.

    Attributes
    ----------
    name : str
        The registry and command-line name (class attribute).
    label : str
        The name in tables, plot legends and the report (default ``name``, set by
        :func:`~nlhinf.control.registry.register`; not inherited from a registered parent class).
    reads : frozenset of str
        The scenario tables of :data:`nlhinf.model.scenario.CONTROLLER_TABLES` this controller reads.
    robust_norm : float
        ||Delta v||, rad/s^2 (or any scalar) of the last step; recorded where ``robust_term`` is set.
    colour : str or None
        Colour of this controller's lines in every plot and the viewer (a matplotlib colour such as
        ``"#1f77b4"``); None leaves it to the plot (matplotlib's colour cycle, or grey). Not inherited.
    robust_term : bool
        Whether ``robust_norm`` is a robust term: the recording of each run
        (:mod:`nlhinf.sweep.recording`) gets a ``/robust_term`` channel with its value at every
        recorded step. Default False (the channel is left out).
    boundary_layer : bool
        Whether the per-seed boundary-layer check of :mod:`nlhinf.design.boundary_layer` predicts
        this controller's runs, with the class's own gain functions (the contract above): the sweep
        and ``nlhinf run`` compute it, the report's ablation tables and the robustness profile compare
        its verdicts with these runs. Inherited; a subclass whose robust term is not of the
        saturation form sets it False.
    extends : str or None
        The registry name of the controller this one adds a term to in the paper (the NL PID adds
        the integral channel to the NL PD, the RNL PID the robust term to the NL PID), or None: the
        report's paired ratio ``name / extends`` (:func:`nlhinf.analysis.compare.ratio_pairs`), and
        for the ``boundary_layer`` controller the ablation tables' comparison. Not inherited.
    baseline : bool
        Whether this is the paper's baseline (the linear PID): every controller that ``extends``
        another is also compared with it, ``name / baseline``. Not inherited.
    period_cost : float
        Roughly what one control period of a batched run costs, relative to the computed-torque laws'
        (1). The sweep hands its costliest batches out first by it, so that its workers finish
        together; it never changes a number. Inherited.
    """

    name: ClassVar[str]
    label: ClassVar[str]
    reads: ClassVar[frozenset[str]] = frozenset()
    robust_norm: float = 0.0
    colour: ClassVar[str | None] = None
    robust_term: ClassVar[bool] = False
    boundary_layer: ClassVar[bool] = False
    extends: ClassVar[str | None] = None
    baseline: ClassVar[bool] = False
    period_cost: ClassVar[float] = 1.0

    @classmethod
    def undesignable(cls, design: Design) -> str | None:
        """Why this controller cannot be built from ``design``, or None if it can."""
        return None

    def __init__(self, model: NominalModel, design: Design) -> None:
        self.model, self.design, self.n = model, design, model.n

    def compute(
        self, q: np.ndarray, qd: np.ndarray, q_r: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray
    ) -> np.ndarray:
        """Torque, shape (n,), N m, for the measured state and the reference at this sample."""
        raise NotImplementedError

    def linear_gain(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray | None:
        """Feedback gain K_eff of ``v = qdd_r - K_eff x`` near the reference at ``(q, qd)``, shape (n, 3n).

        ``x = [ed, e, int e]``. The sampled-data check (:mod:`nlhinf.design.stability`)
        uses it with the gains frozen at that state, for a controller whose
        :meth:`frozen_gain` is None (a plugin); a controller that is not of
        this computed-torque form returns None and is not checked.
        """
        return None

    @classmethod
    def frozen_gain(cls, design: Design, terms: FrozenTerms) -> np.ndarray | None:
        """K_eff of :meth:`linear_gain` at every state of ``terms``, shape (b, n, 3n), as a pure function of the
        nominal model's terms and the design (no instance), or None: the check then asks an instance's
        :meth:`linear_gain` state by state. The built-ins give theirs; a plugin may."""
        return None

"""Sampled-data stability of the error dynamics at the scenario's control rate.

Sampled with a zero-order hold, the loop closes on ``v_k = qdd_r - K_eff x_k``
held for Ts. With the gains frozen at a state of the reference and the plant's
inertia M in place of the nominal Mhat (``E = M^-1 Mhat``), the exact one-period
map of the error state ``x = [ed, e, int e]`` is

    x_{k+1} = (F - G E K_eff) x_k,
    F = [[I, 0, 0], [Ts I, I, 0], [0, Ts I, I]],   G = [Ts I; Ts^2/2 I; 0].

:func:`predict` takes its spectral radius for every controller over frozen
states along the reference and the vertices of the parameter box: stable where
the worst radius is below one. The design rules of :mod:`nlhinf.design.checked`
ask more (no eigenvalue with a negative real part). A boundary layer too thin
for the rate chatters as a relay, whose growth per sample decides between
bounded chatter and divergence. The derivation is in ``docs/design.md``.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..control.bounds import box_vertices
from ..control.controllers import BUILTIN
from ..control.design import Design
from ..control.frozen import FrozenTerms, frozen_terms
from ..control.lyapunov import error_chain
from ..control.registry import CONTROLLERS
from ..errors import ScenarioError
from ..model.dynamics import NominalModel
from ..model.perturbed import PLANT_MEMO as PLANT_MEMO  # moved to model/perturbed.py; importable here as before
from ..model.perturbed import DigestMemo, factors_digest, perturbed_dynamics, robot_digest
from ..model.scenario import Scenario

__all__ = [
    "EXCESS_TOL",
    "MAX_CHECK_SECONDS",
    "RATIO_MEMO",
    "LayerPrediction",
    "LoopPrediction",
    "Prediction",
    "frozen_gains",
    "frozen_states",
    "hold_matrices",
    "min_real_part",
    "plant_inertia_ratios",
    "predict",
    "predict_seeds",
    "check_seconds",
    "refuse_slow_check",
    "zoh_error_map",
]


#: Relative growth per period above the continuous frozen loop's that counts as a sampling instability.
EXCESS_TOL = 1e-3


def zoh_error_map(K: np.ndarray, E: np.ndarray, Ts: float) -> np.ndarray:
    """One-period map of the error state under a zero-order hold.

    Parameters
    ----------
    K : ndarray, shape (n, 3n)
        Frozen feedback gain, ``v = qdd_r - K x``.
    E : ndarray, shape (n, n)
        ``M^-1 Mhat``: plant inertia inverse times the nominal inertia.
    Ts : float
        Control period, s.

    Returns
    -------
    ndarray, shape (3n, 3n)
    """
    F, G = hold_matrices(E.shape[0], Ts)
    return F - G @ (E @ K)


def hold_matrices(n: int, Ts: float) -> tuple[np.ndarray, np.ndarray]:
    """F (3n, 3n) and G (3n, n) of the error state's map over one period of a held acceleration a:
    ``x_{k+1} = F x_k + G a_k`` (so ``F - G E K`` under the feedback ``a = -E K x``)."""
    eye = np.eye(n)
    F = np.eye(3 * n)
    F[n : 2 * n, :n] = Ts * eye
    F[2 * n :, n : 2 * n] = Ts * eye
    G = np.vstack([Ts * eye, 0.5 * Ts**2 * eye, np.zeros((n, n))])
    return F, G


@dataclass(frozen=True)
class LayerPrediction:
    """A boundary-layer controller's (the RNL PID's) sampled map with the layer's linear gain added.

    Attributes
    ----------
    radius, min_real, excess : float
        As :class:`LoopPrediction`'s, of that map. At or above one the robust term chatters as a relay
        instead of acting linearly.
    relay_growth : float
        The worst per-sample growth of that relay's amplitude
        (:meth:`nlhinf.control.controllers.RNLPID.relay_growth` times ``||M^-1 Mhat||``). A chattering layer
        with growth below one is bounded chatter (a warning); at or above one the run is predicted to diverge.
    """

    radius: float
    min_real: float
    excess: float
    relay_growth: float


@dataclass(frozen=True)
class LoopPrediction:
    """One controller's predicted sampled loop over the box and the reference.

    Attributes
    ----------
    radius : float
        Worst spectral radius of ``F - G E K`` with the controller's feedback gain K.
    min_real : float
        Smallest real part of those eigenvalues; negative means a mode that
        flips sign from one sample to the next (the loop over-corrects within
        a period), which the design rules exclude.
    excess : float
        Largest growth per period that sampling adds to the frozen
        continuous-time loop (1 where it adds none). A frozen time-varying loop
        can have slowly growing modes (radius a hair above 1) that are no
        sampling effect and that its H-infinity storage function rules out;
        the loop is predicted unstable only where the radius is at least 1
        *and* sampling is the cause (excess above ``1 + EXCESS_TOL``).
    worst_time : float
        Reference time (s) of the frozen state where ``radius`` is worst.
    layer : LayerPrediction or None
        For a controller with a boundary layer (RNL PID), its map with the layer's gain.
    """

    radius: float
    min_real: float
    excess: float
    worst_time: float
    layer: LayerPrediction | None = None


@dataclass(frozen=True)
class Prediction:
    """The predicted sampled loop of each controller of a scenario: a record per controller.

    Attributes
    ----------
    loops : dict of str to LoopPrediction
        By controller, for those of the computed-torque form that can be designed.
    control_rate : float
        Hz.
    undesignable : dict of str to str
        Controllers that cannot be built for this scenario, with the reason (they have no loop).

    The per-controller views (``radius``, ``min_real``, ``excess``, ``worst_time``, and ``layer_radius``,
    ``layer_min_real``, ``layer_excess``, ``relay_growth`` for those with a layer) are read from ``loops``.
    """

    loops: dict[str, LoopPrediction]
    control_rate: float
    undesignable: dict[str, str] = field(default_factory=dict)

    radius = property(lambda self: self._view("radius"))
    min_real = property(lambda self: self._view("min_real"))
    excess = property(lambda self: self._view("excess"))
    worst_time = property(lambda self: self._view("worst_time"))
    layer_radius = property(lambda self: self._view("radius", layer=True))
    layer_min_real = property(lambda self: self._view("min_real", layer=True))
    layer_excess = property(lambda self: self._view("excess", layer=True))
    relay_growth = property(lambda self: self._view("relay_growth", layer=True))

    def _view(self, name: str, layer: bool = False) -> dict[str, float]:
        """Field ``name`` of each controller's loop (``layer``: of its boundary layer, for those with one)."""
        if layer:
            return {c: getattr(p.layer, name) for c, p in self.loops.items() if p.layer is not None}
        return {c: getattr(p, name) for c, p in self.loops.items()}

    def unstable(self) -> list[str]:
        """Controllers whose sampled loop is predicted unstable.

        Either the linear loop (``radius >= 1``), or a boundary layer that
        chatters with a relay whose amplitude grows every sample.
        """
        return [
            c
            for c, r in self.radius.items()
            if (not r < 1.0 and not self.excess[c] < 1.0 + EXCESS_TOL)
            or (c in self.chattering() and not self.relay_growth[c] < 1.0)
        ]

    def why_unstable(self, controller: str) -> str:
        """One phrase saying why ``controller`` is in :meth:`unstable`."""
        c = controller
        if self.radius[c] < 1.0 or self.excess[c] < 1.0 + EXCESS_TOL:
            return (
                f"its boundary layer chatters and the relay grows {self.relay_growth[c]:.3g}x per sample; "
                "raise robust.epsilon"
            )
        return f"spectral radius {self.radius[c]:.3g}; raise control_rate or the control weight R"

    def runaway(self) -> list[str]:
        """Controllers whose robust term, once the error leaves its boundary layer, grows without bound."""
        return [c for c, g in self.relay_growth.items() if not g < 1.0]

    def chattering(self) -> list[str]:
        """Controllers whose boundary layer is predicted to chatter at this rate."""
        return [c for c, r in self.layer_radius.items() if not r < 1.0 and not self.layer_excess[c] < 1.0 + EXCESS_TOL]


def frozen_states(scenario: Scenario) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    tc = np.linspace(0.0, scenario.timing.duration, scenario.uncertainty.bound_configurations)
    q, qd, _ = scenario.reference.sample(tc)
    return tc, q, qd


#: :func:`plant_inertia_ratios` by robot digest, plants, checked states and nominal inertia.
RATIO_MEMO = DigestMemo(16)


def plant_inertia_ratios(
    scenario: Scenario, nominal: NominalModel, q: np.ndarray, plants: Iterable[Mapping[str, float]] | None = None
) -> np.ndarray:
    """E = M^-1 Mhat for every plant and frozen configuration, shape (V, P, n, n).

    ``plants`` are parameter factors, one dict per plant; by default the
    vertices of the scenario's box. Memoised per process by the robot's
    content, the plants, ``q`` and Mhat (:data:`RATIO_MEMO`, :data:`PLANT_MEMO`);
    a caller gets its own copy.
    """
    robot = scenario.robot
    Mh = nominal.inertias(q)
    if plants is None:
        plants = box_vertices(
            scenario.uncertainty.parameters, scenario.uncertainty.fraction, scenario.uncertainty.bound_vertices
        )
    plants = [dict(f) for f in plants]
    digest = robot_digest(robot)
    h = hashlib.sha256(digest.encode())
    for f in plants:
        h.update(factors_digest(digest, f).encode())
    for a in (np.asarray(q, dtype=float), Mh):
        h.update(str(a.shape).encode() + a.tobytes())

    def compute() -> np.ndarray:
        out = []
        for factors in plants:
            out.append(np.linalg.solve(perturbed_dynamics(robot, factors, digest=digest).inertias(q), Mh))
        return np.array(out)

    return RATIO_MEMO.get(h.hexdigest(), compute).copy()


def predict_seeds(
    scenario: Scenario, design: Design, seeds: Iterable[int], *, controllers: tuple[str, ...] | None = None
) -> dict[int, Prediction]:
    """:func:`predict` for each seed's own plant instead of the box's vertices.

    The box-wide check is a worst case (a loop it calls stable is stable for
    every plant of the box); this one says which of the drawn plants the
    frozen sampled-data map calls unstable, to set beside their runs.
    """
    nominal = scenario.nominal_model()
    q = frozen_states(scenario)[1]
    return {
        s: predict(
            scenario,
            design,
            controllers=controllers,
            ratios=plant_inertia_ratios(scenario, nominal, q, [scenario.factors(s)]),
        )
        for s in seeds
    }


def _continuous_map(K: np.ndarray, E: np.ndarray) -> np.ndarray:
    """Frozen continuous-time error dynamics ``xdot = (A - B E K) x``, shape (..., 3n, 3n)."""
    n = E.shape[-1]
    A = error_chain(n)
    out = np.broadcast_to(A, (*np.broadcast_shapes(E.shape[:-2], K.shape[:-2]), 3 * n, 3 * n)).copy()
    out[..., :n, :] -= E @ K
    return out


def _delayed(maps_F: np.ndarray, GE: np.ndarray, gains: np.ndarray, delay: int) -> np.ndarray:
    """The one-period map with the command applied ``delay`` periods late, on ``[x_k, w_{k-1}, ..., w_{k-d}]``.

    ``w_k = K x_k`` is the feedback part of the command computed at sample k;
    the plant moves under ``w_{k-d}``: ``x_{k+1} = F x_k - G E w_{k-d}``.
    Shapes: ``maps_F`` (3n, 3n), ``GE`` (..., 3n, n), ``gains`` (..., n, 3n).
    """
    m, n = maps_F.shape[0], gains.shape[-2]
    size = m + delay * n
    shape = np.broadcast_shapes(GE.shape[:-2], gains.shape[:-2])
    out = np.zeros((*shape, size, size))
    out[..., :m, :m] = maps_F
    out[..., :m, m + (delay - 1) * n :] = -GE  # the oldest command acts
    out[..., m : m + n, :m] = gains  # the newest command enters the line
    for i in range(1, delay):  # and the line shifts
        out[..., m + i * n : m + (i + 1) * n, m + (i - 1) * n : m + i * n] = np.eye(n)
    return out


def _distinct_states(gains: np.ndarray | None, ratios: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The frozen states with bit-equal gains (if given) and inertia ratios grouped: the index of each
    group's first state, ascending, and each state's group.

    Equal inputs give equal maps and eigenvalues, so the states a reference rests at (its holds, its end)
    are analysed once; the first of a group stands for it where a state's index is reported.
    """
    groups: dict[bytes, int] = {}
    first, group = [], np.empty(ratios.shape[1], dtype=int)
    for p in range(ratios.shape[1]):
        key = ratios[:, p].tobytes() + (b"" if gains is None else gains[p].tobytes())
        if key not in groups:
            groups[key] = len(first)
            first.append(p)
        group[p] = groups[key]
    return np.array(first, dtype=int), group


def _sampled_maps(gains: np.ndarray, ratios: np.ndarray, Ts: float, delay: int) -> tuple[np.ndarray, np.ndarray]:
    """The one-period maps (V, P, m, m) and the frozen continuous loops (V, P, 3n, 3n) or, without integral
    feedback (``K_I = 0``, the NL PD), their ``[ed, e]`` blocks (:func:`_worst_eigenvalues`)."""
    n = ratios.shape[-1]
    F, G = hold_matrices(n, Ts)
    if delay:  # the delay is a sampling effect: compare with the undelayed continuous loop
        maps = _delayed(F, G @ ratios, gains[None], delay)  # (V, P, 3n + d n, 3n + d n)
    else:
        maps = F - G @ (ratios @ gains[None])  # (V, P, 3n, 3n)
    cont = _continuous_map(gains[None], ratios)
    if not np.any(gains[:, :, 2 * n :]) and not delay:
        maps = maps[..., : 2 * n, : 2 * n]
        cont = cont[..., : 2 * n, : 2 * n]
    return maps, cont


def _eigvals(maps: np.ndarray) -> np.ndarray:
    """Eigenvalues of each matrix, NaN for a matrix with a non-finite entry (which LAPACK refuses)."""
    finite = np.isfinite(maps).all(axis=(-2, -1))
    if finite.all():
        return np.linalg.eigvals(maps)
    out = np.full(maps.shape[:-1], np.nan, dtype=complex)
    out[finite] = np.linalg.eigvals(maps[finite])
    return out


#: Operations per second of the check's eigenvalue solves (about 10 s^3 for a map of size s), as measured low on
#: a loaded 2-core machine: what :func:`check_seconds` assumes.
EIG_RATE = 1e9
#: Seconds of eigenvalue work the sampled-data check of one scenario (or robustness level) may be estimated at:
#: above it (a delay of hundreds of periods on the whole box) it is refused with the figure before any work.
MAX_CHECK_SECONDS = 600.0
#: Bytes of one-period maps the check holds at once (it walks the box's vertices in chunks of at most this).
CHECK_CHUNK_BYTES = 256 * 2**20


def check_seconds(scenario: Scenario, plants: int = 0) -> tuple[float, int, int]:
    """Estimated seconds of the sampled-data check of ``scenario`` (the box's vertices and ``plants`` seeds' own
    plants, each at every frozen state, for every registered controller), the number of maps and their size."""
    u, n = scenario.uncertainty, scenario.robot.n
    maps = (len(box_vertices(u.parameters, u.fraction, u.bound_vertices)) + plants) * u.bound_configurations
    size = (3 + scenario.realism.delay) * n
    return maps * len(CONTROLLERS) * 10.0 * size**3 / EIG_RATE, maps, size


def refuse_slow_check(scenario: Scenario, plants: int = 0) -> None:
    """Raise ScenarioError (one line, with the estimate) if :func:`check_seconds` is above :data:`MAX_CHECK_SECONDS`."""
    seconds, maps, size = check_seconds(scenario, plants)
    if seconds > MAX_CHECK_SECONDS:
        raise ScenarioError(
            f"the sampled-data check would solve {maps} eigenvalue problems of size {size} per controller "
            f"(delay {scenario.realism.delay}: (3 + delay) x {scenario.robot.n} joints), about {seconds:.3g} s at "
            f"{EIG_RATE:.0e} operations/s, above the {MAX_CHECK_SECONDS:g} s cap: give a smaller delay, or fewer "
            "uncertainty.bound_configurations or bound_vertices"
        )


def _worst_eigenvalues(
    gains: np.ndarray, ratios: np.ndarray, Ts: float, delay: int = 0
) -> tuple[float, float, float, int]:
    """Sampled-data eigenvalue summary over vertices and frozen states.

    Returns ``(radius, min_real, excess, p)``: the largest spectral radius of
    the one-period map, the smallest real part of its eigenvalues, the largest
    growth the sampling adds to the frozen continuous loop,
    ``radius / max(1, exp(Ts abscissa))`` taken map by map (``abscissa`` the
    largest real part of the continuous frozen eigenvalues), and the
    frozen-state index of the largest excess. Without integral feedback
    (``K_I = 0``, the NL PD) the integral coordinate is an open-loop sum that
    does not act on the loop; its eigenvalue 1 is left out by analysing the
    ``[ed, e]`` block alone.
    """
    keep = _distinct_states(gains, ratios)[0]
    n, rhos, conts, low = ratios.shape[-1], [], [], np.inf
    size = (3 + delay) * n
    step = max(1, CHECK_CHUNK_BYTES // (8 * size * size * len(keep)))  # vertices per chunk: bounded memory
    for v in range(0, ratios.shape[0], step):  # each matrix's eigenvalues are its own: the same in any chunk
        maps, cont = _sampled_maps(gains[keep], ratios[v : v + step, keep], Ts, delay)
        with np.errstate(all="ignore"):
            eig = _eigvals(maps)
            rhos.append(np.abs(eig).max(axis=-1))
        low = min(low, float(np.nan_to_num(eig.real, nan=-np.inf).min()))
        conts.append(cont)
    rho = np.concatenate(rhos)
    rho = np.where(np.isfinite(rho), rho, np.inf)
    excess, p = _largest_excess(rho, np.concatenate(conts), Ts)
    return float(rho.max()), low, excess, int(keep[p])


def _largest_excess(rho: np.ndarray, cont: np.ndarray, Ts: float, chunk: int = 64) -> tuple[float, int]:
    """The largest ``rho / max(1, exp(Ts abscissa))`` over the maps (V, P) and the first state index with it.

    A map's excess is at most its radius, so the continuous loops' eigenvalues are computed only for the maps
    whose radius reaches the largest excess found so far, largest radius first: the same maximum and index as
    taking every map's, at a fraction of the eigenvalue problems (most often one chunk).
    """
    flat = rho.reshape(-1)
    order = np.argsort(-flat, kind="stable")
    conts = cont.reshape(-1, *cont.shape[-2:])
    best, at = -np.inf, []
    for start in range(0, flat.size, chunk):
        idx = order[start : start + chunk]
        idx = idx[flat[idx] >= best]
        if idx.size == 0:
            break
        with np.errstate(all="ignore"):
            abscissa = _eigvals(conts[idx]).real.max(axis=-1)
            ex = flat[idx] / np.maximum(1.0, np.exp(Ts * np.nan_to_num(abscissa, nan=np.inf)))
        ex = np.where(np.isfinite(ex), ex, np.inf)
        if ex.max() > best:
            best, at = float(ex.max()), []
        at.extend(int(i) for i in idx[ex == best])
    return best, min(i % rho.shape[1] for i in at)


def min_real_part(
    gains: np.ndarray, ratios: np.ndarray, Ts: float, delay: int = 0, *, below: float | None = None
) -> float:
    """Smallest real part of the one-period maps' eigenvalues: ``min_real`` of :func:`predict`, bit for bit.

    Parameters
    ----------
    gains : ndarray, shape (P, n, 3n)
        Frozen feedback gains at the checked states.
    ratios : ndarray, shape (V, P, n, n)
        :func:`plant_inertia_ratios` at those states.
    Ts : float
        Control period, s.
    delay : int
        Periods of command delay.
    below : float, optional
        Stop at the first vertex whose maps have a real part below this and return that value (any one below
        it): all a yes/no question such as a bisection's needs, without the other vertices' eigenvalues.
    """
    keep = _distinct_states(gains, ratios)[0]
    gains, ratios = gains[keep], ratios[:, keep]
    worst = np.inf
    for v in range(ratios.shape[0]):
        maps, _ = _sampled_maps(gains, ratios[v : v + 1], Ts, delay)
        with np.errstate(all="ignore"):
            worst = min(worst, float(np.nan_to_num(_eigvals(maps).real, nan=-np.inf).min()))
        if below is not None and worst < below:
            break
    return worst


def frozen_gains(cls: type, design: Design, nominal: NominalModel, terms: FrozenTerms) -> np.ndarray | None:
    """The controller's frozen gains at the checked states, shape (T, n, 3n), or None (no computed-torque form).

    A built-in's are a pure function of the nominal terms
    (:meth:`nlhinf.control.protocol.Controller.frozen_gain`); a controller without one (a plugin) is
    asked state by state through an instance's ``linear_gain``.
    """
    gains = cls.frozen_gain(design, terms)
    if gains is not None:
        return gains
    ctrl = cls(nominal, design)
    if ctrl.linear_gain(terms.q[0], terms.qd[0]) is None:
        return None
    return np.array([ctrl.linear_gain(qi, qdi) for qi, qdi in zip(terms.q, terms.qd)])


def predict(
    scenario: Scenario,
    design: Design,
    *,
    controllers: tuple[str, ...] | None = None,
    ratios: np.ndarray | None = None,
    terms: FrozenTerms | None = None,
) -> Prediction:
    """Predict, for each controller, whether the sampled loop of ``scenario`` is stable.

    Parameters
    ----------
    scenario : Scenario
    design : Design
        The design to check (its period is the sampling period).
    controllers : tuple of str, optional
        Default: every registered controller.
    ratios : ndarray, optional
        Precomputed :func:`plant_inertia_ratios` (to reuse across designs).
    terms : FrozenTerms, optional
        Precomputed :func:`~nlhinf.control.frozen.frozen_terms` at :func:`frozen_states` (they depend on
        the design's home only: to reuse across designs of one scenario).
    """
    nominal = scenario.nominal_model()
    tc, q, qd = frozen_states(scenario)
    if ratios is None:
        ratios = plant_inertia_ratios(scenario, nominal, q)
    if terms is None:
        terms = frozen_terms(nominal, design, q, qd)  # the nominal model at every checked state, once
    loops: dict[str, LoopPrediction] = {}
    keep, group = _distinct_states(None, ratios)
    e_norm = np.linalg.norm(ratios[:, keep], ord=2, axis=(-2, -1)).max(axis=0)[group]  # (P,)
    undesignable = {}
    seen: dict[bytes, tuple[float, float, float, int]] = {}  # controllers with the same gains (RNL PID, NL PID)

    def summary(gains: np.ndarray) -> tuple[float, float, float, int]:
        key = str(gains.shape).encode() + gains.tobytes()
        if key not in seen:
            seen[key] = _worst_eigenvalues(gains, ratios, design.period, scenario.realism.delay)
        return seen[key]

    for name in controllers or tuple(CONTROLLERS):
        cls = CONTROLLERS[name]
        try:
            reason = cls.undesignable(design)
            gains = None if reason is not None else frozen_gains(cls, design, nominal, terms)
        except Exception:
            if name in BUILTIN:
                raise
            # a plugin's bug: left without a prediction, its runs fail with the same error and are filed as
            # failures, so that the other controllers of a sweep still run
            continue
        if reason is not None:
            undesignable[name] = reason
            continue
        if gains is None:  # not of the computed-torque form: nothing to freeze
            continue
        radius, min_real, excess, p = summary(gains)
        layer_gain, relay_growth = getattr(cls, "layer_gain", None), getattr(cls, "relay_growth", None)
        layer = None
        if layer_gain is not None and relay_growth is not None:
            relay = float(np.max(relay_growth(design, terms) * e_norm))
            layer = LayerPrediction(*summary(layer_gain(design, terms))[:3], relay)
        loops[name] = LoopPrediction(radius, min_real, excess, float(tc[p]), layer)
    return Prediction(loops, 1.0 / design.period, undesignable)

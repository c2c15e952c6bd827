"""A controller's boundary layer at the states a run visits: does its linear branch survive sampling?

Inside its layer the RNL PID's robust term is a linear feedback ``-(xi(x) / epsilon) c B'P x``
added to the NL PID's K, and eq. (23) makes xi grow with the error the run
carries, so the sampled map ``F - G E (K + (xi / epsilon) c B'P)`` must be
judged at that error, not at x = 0 (:func:`nlhinf.design.stability.predict`).
:func:`visited_layer` predicts the error from a reduced model of the run on
each given plant (no MuJoCo stepping, no controller loop), with the gain, P,
xi and relay growth of the checked controller's class (the contract of a
``boundary_layer`` class: :class:`nlhinf.control.protocol.Controller`). A
plant is **stable** if the map is stable throughout and the term never leaves
its layer; else the term chatters as a relay whose growth per sample says
**diverges** (at least one) or **chatters**. The derivation is in
``docs/design.md``.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..control.controllers import BUILTIN
from ..control.design import Design
from ..control.frozen import frozen_terms
from ..control.lyapunov import error_chain
from ..control.registry import CONTROLLERS, capable, controller_code
from ..errors import PluginError
from ..model.dynamics import RigidBodyDynamics
from ..model.scenario import Scenario
from .stability import hold_matrices

__all__ = ["LayerVerdict", "layer_law", "predicted_layer", "visited_layer"]

#: Grid points of the reduced model per run (more near nothing: events are added to the grid).
GRID = 400
#: Relative band on the layer's gain within which a verdict is called marginal (:func:`visited_layer`):
#: the reduced model's xi agrees with the simulation's to a few per cent (tests/design/test_boundary_layer.py).
MARGIN = 0.05


@dataclass(frozen=True)
class LayerVerdict:
    """The reduced model's prediction for a boundary-layer controller (the RNL PID) on one plant.

    Attributes
    ----------
    verdict : str
        ``"stable"``, ``"chatters"``, ``"diverges"`` (module docstring) or
        ``"marginal"`` (within :data:`MARGIN` of the edge).
    excess : float
        Largest growth per period that sampling adds to the frozen loop with
        the layer's gain at the visited xi.
    growth : float
        Largest accumulated growth of that loop's fastest mode over the run,
        ``exp(max_window sum (h / Ts) log excess)``: how far a deviation from
        the equilibrium is amplified while the layer is beyond its limit.
    worst_time : float
        s, grid time of that largest excess.
    xi_max : float
        rad/s^2, largest visited xi.
    layer_max : float
        Largest ``||w|| / epsilon`` (at or above one: the term leaves its layer).
    relay_growth : float
        Per-sample growth of the relay, should the term leave its layer.
    peak_error : ndarray, shape (n,)
        rad, the reduced model's peak |e| per joint (a check on the model itself).
    """

    verdict: str
    excess: float
    growth: float
    worst_time: float
    xi_max: float
    layer_max: float
    relay_growth: float
    peak_error: np.ndarray


def _grid(scenario: Scenario) -> np.ndarray:
    """Coarse grid over the run, refined geometrically after each event (start, disturbances, payload).

    At an event the velocity error jumps to a new equilibrium and relaxes as
    e and z catch up; the refinement (1, 2, 4, ... periods after it) keeps that
    transient, and the time the layer spends beyond its limit, resolved.
    """
    events = [0.0, *(d.start for d in scenario.disturbances)]
    if scenario.payload is not None:
        events.append(scenario.payload.time)
    after = scenario.timing.period * 2.0 ** np.arange(0, 40)
    refined = [e + after for e in events]
    t = np.concatenate([np.linspace(0.0, scenario.timing.duration, GRID + 1), events, *refined])
    return np.unique(t[(t >= 0.0) & (t <= scenario.timing.duration)])


def _plant_terms(scenario: Scenario, factors: Mapping[str, float], t, q, qd):
    """M (T, n, n), N (T, n) and Coulomb friction (n,) of one plant along the reference (payload included)."""
    plant = scenario.plant_from_factors(factors)
    dyn = RigidBodyDynamics(scenario.robot, plant.model, viscous_friction=True)
    n = scenario.robot.n
    M, N = np.empty((len(t), n, n)), np.empty((len(t), n))
    attached = False
    for i in range(len(t)):
        if scenario.payload is not None and t[i] >= scenario.payload.time and not attached:
            plant.attach_payload(scenario.payload)
            attached = True
        dyn.update(q[i], qd[i])
        M[i], N[i] = dyn.M, dyn.N
    return M, N, plant.model.dof_frictionloss.copy()


@dataclass(frozen=True)
class _Setup:
    """What the reduced model needs along the grid, shared by every gain scale (T grid points, P plants)."""

    law: type  # the checked controller's class: its xi (:meth:`nlhinf.control.controllers.RNLPID.xi`)
    t: np.ndarray  # (T,) s
    qd: np.ndarray  # (T, n) rad/s, reference velocity
    K: np.ndarray  # (T, n, 3n) the controller's frozen gain at the reference state
    BP: np.ndarray  # (T, n, 3n) B'P of its Lyapunov solution there
    K_norm: np.ndarray  # (T,) ||K|| as its xi law reads it
    E: np.ndarray  # (P, T, n, n) M^-1 Mhat
    eta: np.ndarray  # (P, T, n) rad/s^2, unmodelled acceleration on the reference
    relay: np.ndarray  # (P,) per-sample relay growth


def layer_law(controller: str | None = None) -> type:
    """The registered class whose boundary layer is checked: ``controller``'s, or the first that has one.

    Raises
    ------
    PluginError
        If ``controller`` is not registered or sets no ``boundary_layer``.
    """
    name = controller if controller is not None else next(iter(capable("boundary_layer")), None)
    if name is None:
        raise PluginError("no registered controller has a boundary layer to check (boundary_layer = True)")
    cls = CONTROLLERS.get(name)
    if cls is None or not cls.boundary_layer:
        raise PluginError(f"controller {name!r} has no boundary layer to check (boundary_layer = True)")
    return cls


def _disturbance_torques(scenario: Scenario, t: np.ndarray) -> np.ndarray:
    """The scenario's step disturbances at the grid times ``t`` (T, n), N m: each from its start on (a grid
    point within 1e-12 s below it counts, as the start's own rounding)."""
    tau_d = np.zeros((len(t), scenario.robot.n))
    for d in scenario.disturbances:
        tau_d[t >= d.start - 1e-12, d.joint] += d.torque
    return tau_d


def _setup(scenario: Scenario, design: Design, plants: Sequence[Mapping[str, float]], law: type) -> _Setup:
    robot = scenario.robot
    n = robot.n
    t = _grid(scenario)
    q, qd, qdd = scenario.reference.sample(t)
    tau_d = _disturbance_torques(scenario, t)
    # the nominal model at every grid point in one call, and the controller's own gains from it (no instance)
    terms = frozen_terms(scenario.nominal_model(), design, q, qd)
    Mh, Nh = terms.M, terms.N
    K = law.frozen_gain(design, terms)
    BP = law.lyapunov(design, K)[:, :n]
    plant_terms = [_plant_terms(scenario, f, t, q, qd) for f in plants]
    M = np.stack([m for m, _, _ in plant_terms])
    N = np.stack([v for _, v, _ in plant_terms])
    fc = np.stack([f for _, _, f in plant_terms])
    Minv = np.linalg.inv(M)
    E = Minv @ Mh[None]
    unmodelled = Nh[None] - N + tau_d[None] - fc[:, None, :] * np.sign(qd)[None]  # (P, T, n), N m
    eta = np.einsum("ptij,tj->pti", E - np.eye(n), qdd) + np.einsum("ptij,ptj->pti", Minv, unmodelled)
    # the relay's growth per sample on the nominal model, times how much the plant amplifies a held Delta v
    relay = np.max(law.relay_growth(design, terms)) * np.linalg.norm(E, 2, axis=(-2, -1)).max(axis=1)
    return _Setup(law, t, qd, K, BP, law.gain_norm(K), E, eta, relay)


@dataclass(frozen=True)
class _XiLaw:
    """The checked controller's xi(x) at one grid point (eq. 23 for the RNL PID): its ``xi`` classmethod
    with the velocity of the design's ``phi`` (the reference's, or the state's ed) and ``||K||`` there."""

    law: type
    design: Design
    K_norm: float
    qd_norm: float

    def __call__(self, x: np.ndarray, n: int) -> np.ndarray:
        s = self.qd_norm if self.design.phi == "qd" else _row_norms(x[:, :n])
        return self.law.xi(self.design, s, self.K_norm, _row_norms(x))


def _row_norms(x: np.ndarray) -> np.ndarray:
    """``np.linalg.norm(x, axis=1)`` of a real x, by the same operations, without its checks (a hot loop)."""
    return np.sqrt(np.add.reduce(x * x, axis=1))


def _fixed_point(
    EK0: np.ndarray, EBP: np.ndarray, eta: np.ndarray, e: np.ndarray, z: np.ndarray, xi_law: _XiLaw, iterations: int
) -> tuple[np.ndarray, np.ndarray]:
    """xi (P,) and x = [ed, e, z] (P, 3n) with ed at its fast equilibrium and xi = xi_law(x).

    ``E K' = EK0 + xi EBP`` (the layer's gain per unit xi in EBP). g(xi) =
    xi_law(x(xi)) - xi falls as xi rises (more layer gain, less ed), so the
    fixed point is bracketed by doubling and then narrowed (:func:`_narrow`)
    to two adjacent floats, at most ``iterations`` steps.
    """
    P, n = e.shape

    def state(xi: np.ndarray) -> np.ndarray:
        EK = EK0 + xi[:, None, None] * EBP
        rhs = eta - np.einsum("pij,pj->pi", EK[:, :, n : 2 * n], e) - np.einsum("pij,pj->pi", EK[:, :, 2 * n :], z)
        ed = np.linalg.solve(EK[:, :, :n], rhs[..., None])[..., 0]
        return np.concatenate([ed, e, z], axis=1)

    def g(xi: np.ndarray) -> np.ndarray:  # > 0: the fixed point lies above xi
        return xi_law(state(xi), n) - xi

    lo = xi_law(np.concatenate([np.zeros((P, n)), e, z], axis=1), n)
    hi, g_hi = lo.copy(), g(lo)
    g_lo = g_hi.copy()
    for _ in range(200):
        up = g_hi > 0
        if not up.any():
            break
        hi = np.where(up, 2.0 * hi, hi)
        g_hi = np.where(up, g(hi), g_hi)
    hi = _narrow(g, lo, hi, g_lo, g_hi, iterations)
    return hi, state(hi)


def _narrow(
    g: Callable[[np.ndarray], np.ndarray],
    lo: np.ndarray,
    hi: np.ndarray,
    g_lo: np.ndarray,
    g_hi: np.ndarray,
    steps: int,
) -> np.ndarray:
    """Each row's bracket of a falling g (g(lo) > 0 >= g(hi), shapes (P,)) narrowed to two adjacent floats
    or for ``steps`` steps; returns its upper end, the first float where g <= 0, as bisection finds it
    wherever the sign of g is monotone over the floats.

    The steps are ITP's (Oliveira and Takahashi, ACM TOMS 47, 2021): regula
    falsi, truncated towards the midpoint so that both ends move, projected
    so that no row takes more than one step beyond bisection's. The g of the
    layer's fixed point is nearly linear, so a handful of steps do what
    bisection does in some fifty.
    """
    width = hi - lo
    ulp = np.spacing(hi)
    with np.errstate(all="ignore"):
        # steps bisection would take to adjacent floats, plus one (ITP's n0)
        n_max = np.ceil(np.log2(np.maximum(width, ulp) / ulp)) + 1.0
        kappa = 0.2 / np.where(width > 0, width, 1.0)
        stay, last = np.zeros_like(lo), np.zeros(lo.shape, dtype=bool)
        for j in range(steps):
            mid = 0.5 * (lo + hi)
            done = (mid == lo) | (mid == hi)
            if done.all():
                break  # adjacent floats everywhere
            w = hi - lo
            falsi = (hi * g_lo - lo * g_hi) / (g_lo - g_hi)
            sigma = np.sign(mid - falsi)
            # near the root g's rounding leaves falsi a few ulps off: a step that grows while one end
            # stays put carries the estimate across it, so that both ends close in
            delta = np.maximum(kappa * w * w, ulp * 2.0**stay)
            x = np.where(delta <= np.abs(mid - falsi), falsi + sigma * delta, mid)
            r = 0.5 * ulp * 2.0 ** (n_max - j) - 0.5 * w
            x = np.where(np.abs(x - mid) <= r, x, mid - sigma * r)
            x = np.where((x > lo) & (x < hi), x, mid)  # a non-finite falsi or a rounding onto an end: bisect
            g_x = g(x)
            up = (g_x > 0) & ~done
            down = ~up & ~done
            stay = np.where(up == last, stay + 1.0, 0.0)
            last = up
            # Illinois: the end that stays put has its g halved, so that the next secant moves it
            kept = stay > 0
            g_lo = np.where(kept & down, 0.5 * g_lo, g_lo)
            g_hi = np.where(kept & up, 0.5 * g_hi, g_hi)
            lo, g_lo = np.where(up, x, lo), np.where(up, g_x, g_lo)
            hi, g_hi = np.where(down, x, hi), np.where(down, g_x, g_hi)
    return hi


def _reduced_run(
    setup: _Setup, design: Design, gain_scales: Sequence[float], iterations: int
) -> list[list[LayerVerdict]]:
    """March the reduced model with the layer's gain scaled by each of ``gain_scales`` (1: as designed).

    The scales march side by side as ``len(gain_scales) * P`` plants: every
    step is per row (batched solves, eigenvalues, norms), so each scale's rows
    are those of a march of its own, with a third of the Python-level steps.
    """
    s = setup
    P, T, n = s.eta.shape
    S = len(gain_scales)
    R = S * P
    Ts = design.period
    cs = [design.layer_scale * g / design.epsilon for g in gain_scales]
    (F, G), A = hold_matrices(n, Ts), error_chain(n)
    e, z = np.zeros((R, n)), np.zeros((R, n))
    excess, worst = np.zeros(R), np.zeros(R)
    log_growth, log_growth_max = np.zeros(R), np.zeros(R)
    xi_max, layer_max, peak = np.zeros(R), np.zeros(R), np.zeros((R, n))
    for i in range(T):
        EK0 = np.tile(s.E[:, i] @ s.K[i], (S, 1, 1))  # (R, n, 3n)
        EBP_unit = s.E[:, i] @ s.BP[i]
        EBP = np.concatenate([c * EBP_unit for c in cs])
        xi_law = _XiLaw(s.law, design, float(s.K_norm[i]), float(np.linalg.norm(s.qd[i])))
        xi, x = _fixed_point(EK0, EBP, np.tile(s.eta[:, i], (S, 1)), e, z, xi_law, iterations)
        ex = _excess(EK0 + xi[:, None, None] * EBP, F, G, A, Ts)
        worse = ex > excess
        excess, worst = np.where(worse, ex, excess), np.where(worse, s.t[i], worst)
        xi_max = np.maximum(xi_max, xi)
        layer_max = np.maximum(layer_max, design.layer_scale * np.linalg.norm(x @ s.BP[i].T, axis=1) / design.epsilon)
        peak = np.maximum(peak, np.abs(e))
        if i + 1 < T:
            h = s.t[i + 1] - s.t[i]
            # running log-growth of the fast mode (a Lindley recursion: a stable stretch damps it again)
            log_growth = np.maximum(0.0, log_growth + (h / Ts) * np.log(np.maximum(ex, 1e-300)))
            log_growth_max = np.maximum(log_growth_max, log_growth)
            z = z + h * e
            e = e + h * x[:, :n]
    with np.errstate(over="ignore"):
        growth = np.exp(log_growth_max)
    relay = np.tile(s.relay, S)
    rows = [slice(k * P, (k + 1) * P) for k in range(S)]
    return [_verdicts(*(a[r] for a in (relay, excess, growth, worst, xi_max, layer_max, peak))) for r in rows]


def _excess(EK: np.ndarray, F: np.ndarray, G: np.ndarray, A: np.ndarray, Ts: float) -> np.ndarray:
    """Per plant, the sampled loop's spectral radius under the gains EK (P, n, 3n) beyond what the continuous
    loop's own growth over a period allows, shape (P,) (inf where it cannot be computed)."""
    P, n = EK.shape[0], EK.shape[1]
    maps = F[None] - G[None] @ EK
    cont = A[None] - np.concatenate([EK, np.zeros((P, 2 * n, 3 * n))], axis=1)
    with np.errstate(all="ignore"):
        rho = np.abs(np.linalg.eigvals(maps)).max(axis=1)
        abscissa = np.linalg.eigvals(cont).real.max(axis=1)
        ex = rho / np.maximum(1.0, np.exp(Ts * abscissa))
    return np.where(np.isfinite(ex), ex, np.inf)


def _verdicts(relay, excess, growth, worst, xi_max, layer_max, peak) -> list[LayerVerdict]:
    """One verdict per plant from the march's per-plant extremes."""
    out = []
    for p in range(len(relay)):
        # The term leaves its layer if the visited state is outside it, or if the layer's sampled
        # loop amplifies a deviation from the equilibrium beyond the distance to the layer's edge.
        if layer_max[p] < 1.0 and growth[p] * layer_max[p] < 1.0:
            verdict = "stable"
        else:
            verdict = "diverges" if relay[p] >= 1.0 else "chatters"
        out.append(
            LayerVerdict(
                verdict,
                float(excess[p]),
                float(growth[p]),
                float(worst[p]),
                float(xi_max[p]),
                float(layer_max[p]),
                float(relay[p]),
                peak[p].copy(),
            )
        )
    return out


def predicted_layer(
    scenario: Scenario, design: Design, seeds: Sequence[int], controller: str | None = None
) -> dict[int, LayerVerdict]:
    """:func:`visited_layer` on the plants of ``seeds``, by seed; cached like the design (a plugin's entry
    also by its name and source digest)."""
    import json

    from ..codec import to_data
    from .checked import cached, design_key

    name = layer_law(controller).name
    plants = [scenario.factors(s) for s in seeds]
    # the plants by their factors: design_key leaves out how they were drawn; the design by its fields' bits
    data = to_data((design, tuple(seeds), [sorted(p.items()) for p in plants]))
    key = hashlib.sha256(json.dumps(data, allow_nan=False).encode()).hexdigest()[:16]
    tag = design_key(scenario) if name in BUILTIN else f"{controller_code(design_key(scenario), name)}-{name}"
    verdicts = cached(
        "layer", f"{tag}-{key}", lambda: visited_layer(scenario, design, plants, controller=name), list[LayerVerdict]
    )
    return dict(zip(seeds, verdicts))


def visited_layer(
    scenario: Scenario,
    design: Design,
    plants: Sequence[Mapping[str, float]],
    *,
    band: float = MARGIN,
    iterations: int = 60,
    controller: str | None = None,
) -> list[LayerVerdict]:
    """Predict the outcome of a ``boundary_layer`` controller (the RNL PID) on each plant of ``plants``.

    Parameters
    ----------
    scenario : Scenario
    design : Design
    plants : sequence of mapping
        Parameter factors of each plant (as :func:`nlhinf.model.plant.draw_factors`
        gives for a seed, or a box vertex).
    band : float
        The reduced model is also run with the layer's gain scaled by
        ``1 -+ band``; where the verdict differs between the two, the plant
        is called ``"marginal"``: it sits within that fraction of the edge,
        closer than the reduced model can tell.
    iterations : int
        Most narrowing steps of the xi fixed point (it stops where every bracket is two adjacent floats).
    controller : str, optional
        Registry name of the controller whose layer is checked, with its own
        ``frozen_gain``, ``lyapunov``, ``gain_norm``, ``xi`` and ``relay_growth``;
        default the first registered one with ``boundary_layer`` (the RNL PID).

    Returns
    -------
    list of LayerVerdict, one per plant, in order.

    Raises
    ------
    PluginError
        If ``controller`` has no boundary layer to check.
    """
    law = layer_law(controller)
    if not plants:
        return []
    setup = _setup(scenario, design, plants, law)
    if not band:
        return _reduced_run(setup, design, (1.0,), iterations)[0]
    nominal, weaker, stronger = _reduced_run(setup, design, (1.0, 1.0 - band, 1.0 + band), iterations)
    return [
        v if w.verdict == s.verdict else replace(v, verdict="marginal") for v, w, s in zip(nominal, weaker, stronger)
    ]

"""The controller protocol, the registry and the four controllers of the paper, eqs. (19)-(30).

All four share the computed-torque structure ``tau = Mhat(q) v + Nhat(q, qd)``,
``v = qdd_r - K x (+ Delta v)``, on the error state ``x = [ed, e, int e]`` (eq. 10) and
the nominal model's Mhat and Nhat (:class:`~nlhinf.model.dynamics.NominalModel`, never
the plant): :class:`LinearPID` (K frozen at the home configuration with C = 0),
:class:`NLPD` (eq. 19 with w3 = 0, ref. 11), :class:`NLPID` (eq. 19, K(q, qd)) and
:class:`RNLPID` (the NL PID plus the saturation-function term of Section 5.2). Their gains
are pure functions of the nominal model's terms (:func:`frozen_terms`), classmethods on
the classes; their laws run in stacked form (:mod:`nlhinf.control.stacked`).

A controller is a subclass of :class:`Controller` (its docstring is the protocol, and
what a class with a boundary layer to check provides) registered under its ``name`` by
:func:`register`; :func:`resolve_controller` loads a plugin, and the command line reads
its choices from :data:`CONTROLLERS` (``docs/architecture.md``, extension points).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import re
import sys
import threading
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack

from ..errors import PluginError
from ..model.dynamics import NominalModel
from .synthesis import Synthesis

__all__ = [
    "BUILTIN",
    "CONTROLLERS",
    "Bounds",
    "ComputedTorque",
    "Controller",
    "Design",
    "FrozenTerms",
    "LAYER_CONTRACT",
    "capable",
    "controller_code",
    "coriolis_T",
    "frozen_terms",
    "register",
    "resolve_controller",
    "source_digest",
    "solve_lyapunov",
    "error_chain",
    "solve_error_lyapunov_stack",
]

CONTROLLERS: dict[str, type[Controller]] = {}


#: The controllers of the paper; every other entry of :data:`CONTROLLERS` is a plugin.
BUILTIN = ("pid", "nlpd", "nlpid", "rnlpid")
#: Entry-point group through which installed packages add controllers (``name = "module:Class"``).
ENTRY_POINTS = "nlhinf.controllers"
#: What a class with ``boundary_layer = True`` provides for the checks of its layer (:class:`Controller`).
LAYER_CONTRACT = ("frozen_gain", "lyapunov", "gain_norm", "xi", "layer_gain", "relay_growth")
_NAME = re.compile(r"\A[A-Za-z][A-Za-z0-9_-]{0,40}\Z")  # \Z: "$" would let a trailing newline through (K4)


def register(cls: type[Controller]) -> type[Controller]:
    """Class decorator adding a controller to :data:`CONTROLLERS` under ``cls.name``."""
    name = getattr(cls, "name", None)
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise PluginError(f"{cls!r} is not a subclass of nlhinf.Controller")
    if not isinstance(name, str) or not _NAME.match(name):
        raise PluginError(f"controller class {cls.__name__} needs a name of letters, digits, '_' or '-'")
    if getattr(cls, "boundary_layer", False):  # the checks of its layer call these on the class (Controller)
        missing = [f for f in LAYER_CONTRACT if not callable(getattr(cls, f, None)) or _owner(cls, f) is Controller]
        if missing:
            raise PluginError(
                f"controller class {cls.__name__} sets boundary_layer = True but lacks the classmethods "
                f"{', '.join(missing)} that the boundary-layer check calls (see nlhinf.Controller)"
            )
    # How a controller is named and drawn, and its place in the paper's comparisons, belong to the controller:
    # a subclass of a registered one (a built-in) is another controller and inherits none of them (its
    # behaviour, robust_term and boundary_layer included, it does inherit).
    if not isinstance(getattr(cls, "label", None), str) or not _own(cls, "label"):
        cls.label = name
    for attr in ("colour", "extends", "baseline"):
        if not _own(cls, attr):
            setattr(cls, attr, getattr(Controller, attr))
    known = CONTROLLERS.get(name)
    # The same class loaded twice (one file as a path and as a module) may register again; any other class of
    # the same name, the built-ins' included, is refused: it would file its runs under the other's name.
    if known is not None and known is not cls and _where(known) != _where(cls):
        raise PluginError(
            f"two controllers are named {name!r}: {_where(known)[1]} in {_where(known)[0]} "
            f"and {_where(cls)[1]} in {_where(cls)[0]}"
        )
    if not cls.__module__.startswith(f"{__package__}."):  # the package's own source is in its code version
        cls._digest = source_digest(cls)
    CONTROLLERS[name] = cls
    return cls


def _owner(cls: type, attr: str) -> type | None:
    """The class of ``cls``'s MRO that defines ``attr`` (None if none does)."""
    return next((k for k in cls.__mro__ if attr in vars(k)), None)


def _own(cls: type, attr: str) -> bool:
    """Whether ``cls`` or a base of it that is neither registered nor :class:`Controller` defines ``attr``."""
    for klass in cls.__mro__:
        if attr in vars(klass):
            return klass is cls or not (klass is Controller or CONTROLLERS.get(getattr(klass, "name", None)) is klass)
    return False


def _source_file(cls: type) -> Path | None:
    path = getattr(sys.modules.get(cls.__module__), "__file__", None)
    return Path(path).resolve() if path else None


def _where(cls: type) -> tuple[str, str]:
    """(source file or module, qualified name) of a class: what tells two controller classes apart."""
    path = _source_file(cls)
    return (str(path) if path is not None else cls.__module__), cls.__qualname__


def source_digest(cls: type) -> str:
    """Hash of the source file of a controller class's module (its runs' code key, with the package's).

    Taken when the class registers, so it is the source that runs. Only the module that defines the
    class is covered: a plugin spread over several files is rerun for a change to that one.
    """
    path = _source_file(cls)
    try:
        data = path.read_bytes() if path is not None else cls.__module__.encode()
    except OSError:
        data = cls.__module__.encode()
    return hashlib.sha256(data).hexdigest()[:16]


def controller_code(code: str, name: str) -> str:
    """The code key of a run of controller ``name``: the package's ``code``, and a plugin's source digest."""
    digest = getattr(CONTROLLERS.get(name), "_digest", None)
    return code if digest is None else f"{code}+{digest}"


def _load_class(module_spec: str, attr: str) -> type:
    if module_spec.endswith(".py"):
        path = Path(module_spec)
        if not path.is_file():
            raise PluginError(f"controller file {module_spec} not found")
        key = "nlhinf_plugin_" + hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:12]
        module = sys.modules.get(key)
        if module is None:
            spec = importlib.util.spec_from_file_location(key, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[key] = module
            try:
                spec.loader.exec_module(module)
            except Exception as exc:
                del sys.modules[key]
                raise PluginError(f"controller file {module_spec} does not load: {type(exc).__name__}: {exc}") from None
    else:
        try:
            module = importlib.import_module(module_spec)
        except ImportError as exc:
            raise PluginError(f"controller module {module_spec} cannot be imported: {exc}") from None
    cls = getattr(module, attr, None)
    if cls is None:
        raise PluginError(f"{module_spec} has no {attr!r}")
    return cls


def load_entry_points() -> None:
    """Register the controllers that installed packages declare in the ``nlhinf.controllers`` entry points."""
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINTS):
        if ep.name in CONTROLLERS:
            continue
        try:
            cls = ep.load()
        except Exception as exc:
            raise PluginError(
                f"entry point {ep.name} = {ep.value} does not load: {type(exc).__name__}: {exc}"
            ) from None
        register(cls)._source = ep.value


def resolve_controller(spec: str) -> str:
    """The registry name of a controller given as a name, ``PATH.py:Class``, ``package.module:Class`` or an
    installed entry point, registering it on first use.

    Raises
    ------
    PluginError
        If nothing of that name is known or the class cannot be loaded.
    """
    if spec in CONTROLLERS:
        return spec
    if ":" in spec:
        module_spec, _, attr = spec.rpartition(":")
        cls = register(_load_class(module_spec, attr))
        cls._source = spec
        return cls.name
    load_entry_points()
    if spec in CONTROLLERS:
        return spec
    raise PluginError(
        f"unknown controller {spec!r} (available: {', '.join(CONTROLLERS)}; or PATH.py:Class, module:Class)"
    )


def capable(capability: str, names=None) -> tuple[str, ...]:
    """The registered controllers (of ``names``, default all) whose class sets ``capability``, in registry order.

    ``capability`` is one of the boolean class attributes of :class:`Controller` (``robust_term``,
    ``boundary_layer``, ``baseline``); the built-ins come first, in :data:`BUILTIN`'s order.
    """
    chosen = CONTROLLERS if names is None else set(names)
    return tuple(c for c, cls in CONTROLLERS.items() if c in chosen and getattr(cls, capability, False))


def plugin_sources(names) -> tuple[str, ...]:
    """How to load again, in another process, the plugins among ``names`` (their ``PATH:Class`` specs)."""
    return tuple(CONTROLLERS[n]._source for n in names if n not in BUILTIN and hasattr(CONTROLLERS[n], "_source"))


@dataclass(frozen=True)
class Bounds:
    """Numerical bounds of Section 5 (units: rad/s^2, -, 1/(kg m^2), kg m^2, N m s, N m)."""

    Q_max: float
    alpha: float
    M_bar: float
    gamma_v: float
    gamma_d: float
    gamma_g: float
    #: Where alpha >= 1: the parameters that drive it, (name, alpha with it alone off nominal), largest first
    #: (:func:`nlhinf.control.bounds.alpha_drivers`).
    alpha_drivers: tuple[tuple[str, float], ...] = ()

    def as_dict(self) -> dict[str, float]:
        return {k: v for k, v in asdict(self).items() if k != "alpha_drivers"}


@dataclass(frozen=True)
class Design:
    """What the controllers are designed from: weights, bounds, rate. No plant data.

    Attributes
    ----------
    period : float
        Control period Ts, s.
    nlpid, nlpd : Synthesis
        Section 3 synthesis with and without the integral channel.
    home : ndarray, shape (n,)
        Home configuration, rad (where the linear PID's gains are frozen).
    bounds : Bounds
        Section 5 bounds for the RNL PID (computed over the box, or as given).
    epsilon : float
        Boundary layer of eqs. (25)/(30), in units of ``||w||``, ``w = layer_scale B'Px``.
    Phi : ndarray, shape (3n, 3n)
        Right-hand side of the Lyapunov equation for P(t).
    phi : str
        ``"qd"`` or ``"ed"``: the velocity in ``phi = gamma_v ||s||^2 + gamma_d ||s|| + gamma_g``.
    layer_scale : float
        1 (``w = B'Px``, eq. 25) or 2 (``w = B' dPsi/dx``, eq. 30 read literally).
    coriolis_in_integral : bool
        Whether K_I keeps its ``Mhat^-1 Chat T3`` part (eq. 19 does); False is
        an ablation that removes the Coriolis coupling of the integral channel only.
    """

    period: float
    nlpid: Synthesis
    nlpd: Synthesis
    home: np.ndarray
    bounds: Bounds
    epsilon: float
    Phi: np.ndarray
    phi: str = "qd"
    layer_scale: float = 2.0
    coriolis_in_integral: bool = True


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
_REDUCED_MAX = 3
_REDUCED_MAPS: dict[int, tuple[np.ndarray, np.ndarray, int]] = {}
_REDUCED_RHS: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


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
    if n > _REDUCED_MAX:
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


def xi_bound(b: Bounds, xi_den: float, s, K_norm, x_norm):
    """xi of eq. (23), ``(alpha Q_max + alpha ||K|| ||x|| + M_bar phi) / (1 - alpha)`` with
    ``phi = gamma_v s^2 + gamma_d s + gamma_g``; floats, or arrays of one value per run (the stacked RNL PID).

    ``xi_den`` is ``1 / (1 - alpha)``; ``s`` the velocity norm of ``phi``.
    """
    phi = b.gamma_v * (s * s) + b.gamma_d * s + b.gamma_g  # s * s: a float s**2 is pow(), at times an ulp off
    return xi_den * (b.alpha * b.Q_max + b.alpha * K_norm * x_norm + b.M_bar * phi)


@dataclass(frozen=True)
class FrozenTerms:
    """The nominal model at b states where the design freezes the gains: what every built-in's gain reads.

    Attributes
    ----------
    q, qd : ndarray, shape (b, n)
        rad, rad/s, the states.
    M : ndarray, shape (b, n, n)
        Nominal inertia M(q), kg m^2.
    C : ndarray, shape (b, n, n)
        Nominal Christoffel matrix C(q, qd), N m s.
    N : ndarray, shape (b, n)
        Nominal ``N(q, qd)``, N m.
    M_home : ndarray, shape (n, n)
        Nominal inertia at the design's home configuration (where the linear PID's gains are frozen), kg m^2.
    """

    q: np.ndarray
    qd: np.ndarray
    M: np.ndarray
    C: np.ndarray
    N: np.ndarray
    M_home: np.ndarray


def frozen_terms(nominal: NominalModel, design: Design, q: np.ndarray, qd: np.ndarray) -> FrozenTerms:
    """:class:`FrozenTerms` of ``nominal`` at the states ``q, qd`` (b, n), each evaluated as a controller's
    model does at a control step (:meth:`~nlhinf.model.dynamics.RigidBodyDynamics.update`, then
    :meth:`~nlhinf.model.dynamics.RigidBodyDynamics.coriolis_matrix`)."""
    q, qd = np.atleast_2d(q), np.atleast_2d(qd)
    b, n = q.shape
    M, C, N = np.empty((b, n, n)), np.empty((b, n, n)), np.empty((b, n))
    for i in range(b):  # design time, not the per-period path: the single model, state by state
        nominal.update(q[i], qd[i])
        M[i], N[i] = nominal.M, nominal.N
        nominal.coriolis_matrix(C[i])
    nominal.update(design.home, np.zeros(n))
    return FrozenTerms(q, qd, M, C, N, nominal.M.copy())


def coriolis_T(synthesis: Synthesis, design: Design) -> np.ndarray:
    """The T that the nominal C multiplies in eq. (19), shape (n, 3n): ``T``, or ``[T1 T2 0]`` for the
    ablation without ``C T3 int e`` (``design.coriolis_in_integral`` False)."""
    T = synthesis.T.copy()
    if not design.coriolis_in_integral:
        T[:, 2 * T.shape[0] :] = 0.0
    return T


class Controller:
    """A controller of the benchmark: the protocol that built-ins and plugins follow.

    **The controller protocol** (what every controller, built-in or plugin, is given and must do):

    * ``Controller(model, design)``: ``model`` is the controller's *own*
      :class:`~nlhinf.model.dynamics.NominalModel`, compiled from the nominal MJCF
      (``model.update(q, qd)`` then ``model.M``, ``model.N``,
      ``model.coriolis_product(w, out)``, ``model.gravity()``); ``design`` is
      the :class:`Design` of the scenario (control period, the Section 3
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
      :class:`FrozenTerms` at once (the built-ins' way, no instance).
    * **A boundary layer to check** (``boundary_layer = True``): the class's
      robust term has the saturation form of :class:`RNLPID`, ``Delta v =
      -xi w / max(||w||, epsilon)`` with ``w = c B'P x`` (c, epsilon: the
      design's ``layer_scale``, ``epsilon``), and the class provides the
      classmethods of :data:`LAYER_CONTRACT` (:func:`register` refuses a class
      that lacks one, naming it), pure functions of the design and the nominal
      model's terms: ``frozen_gain(design, terms)``, K at every state of a
      :class:`FrozenTerms`, shape (b, n, 3n); ``lyapunov(design, K,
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
      class runs: a subclass of :class:`RNLPID` that overrides ``xi`` runs,
      and is checked, with its own.
    * In the lockstep loop (:mod:`nlhinf.loop.batch`, a single run being a batch
      of one) every controller runs as ``size`` instances called in turn
      (:class:`nlhinf.control.stacked.PerRun`); a classmethod
      ``stacked(nominal, design, size)`` returning a
      :class:`nlhinf.control.stacked.StackedController` (all runs in one call, shape
      (size, n)) makes it faster. The built-ins' laws exist only in that form
      (:mod:`nlhinf.control.stacked`); a subclass of a built-in that overrides
      ``compute`` runs per run unless it gives its own ``stacked``.
    * The arrays ``compute`` receives are the loop's buffers, valid for that
      call: a controller copies what it keeps and never writes into them.

    A plugin is such a subclass in a file (``--controller PATH.py:Class``), a
    module (``package.module:Class``) or an installed package's
    ``nlhinf.controllers`` entry point; :func:`resolve_controller` loads it.
    ``benchmarks/controllers/slotine_li.py`` is a worked example.

    The four built-ins share :class:`ComputedTorque`.

    Attributes
    ----------
    name : str
        The registry and command-line name (class attribute).
    label : str
        The name in tables, plot legends and the report (default ``name``, set by :func:`register`;
        not inherited from a registered parent class).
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

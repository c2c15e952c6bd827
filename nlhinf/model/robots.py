"""Robot registry: the MJCF model of each robot and the card describing it.

A robot is a pair of files under ``mjcf/``: ``NAME.xml`` (the MJCF model) and
``NAME.toml`` (its card: the joint, actuator and sensor names the code looks up,
and the physical parameters the benchmark may perturb, each mapped to the
MjSpec fields it scales). Adding a robot means adding those two files; nothing
in the package names a robot.

Perturbations are applied with :class:`mujoco.MjSpec` (MuJoCo's model-editing
API), never by editing XML text, and the nominal model is always compiled from
an untouched spec, so the controller's model and the simulated plant are
distinct compiled models.
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ModelError
from .data import MJCF_DIR, toml_file

__all__ = [
    "Parameter",
    "Robot",
    "Target",
    "available_robots",
    "finite_float",
    "load_robot",
    "number_text",
    "short_repr",
]


_TARGET_RE = re.compile(
    r"(?P<kind>body|geom|site|joint|actuator):(?P<name>[\w.*-]+)\.(?P<attr>\w+)(\[(?P<index>\d{1,6})\])?"
)
#: Every key a card may hold (any other is a typo that would be silently ignored) and a parameter's keys.
CARD_KEYS = (
    "mjcf", "joints", "actuators", "position_sensors", "velocity_sensors", "home", "flange", "runaway_torque",
    "payload_carriers", "gear_ratios", "set", "parameters",
)  # fmt: skip
PARAMETER_KEYS = ("targets", "unit")
#: A body's inertial fields: the compiler reads them only from an explicit ``<inertial>``.
_INERTIAL = ("mass", "ipos", "iquat", "inertia", "fullinertia")
_LISTS = {"body": "bodies", "geom": "geoms", "site": "sites", "joint": "joints", "actuator": "actuators"}


@dataclass(frozen=True)
class Target:
    """One MjSpec field (or one component of an array field) that a parameter scales."""

    kind: str
    name: str
    attribute: str
    index: int | None

    @classmethod
    def parse(cls, text: str) -> Target:
        m = _TARGET_RE.fullmatch(text) if isinstance(text, str) else None
        if m is None:
            raise ModelError(f"malformed parameter target {short_repr(text)} (expected kind:name.attribute[index])")
        index = m.group("index")
        return cls(m.group("kind"), m.group("name"), m.group("attr"), None if index is None else int(index))

    def element(self, spec: mujoco.MjSpec):
        el = getattr(spec, self.kind)(self.name)  # MjSpec.body(name), .geom(name), ...
        if el is None:
            raise ModelError(f"{self.kind} {self.name!r} not found in the MJCF")
        if not hasattr(el, self.attribute):
            raise ModelError(f"{self.kind} {self.name!r} has no attribute {self.attribute!r}")
        return el

    def elements(self, spec: mujoco.MjSpec) -> list:
        """The element, or every element of the kind when the name is ``*``."""
        if self.name == "*":
            return [el for el in getattr(spec, _LISTS[self.kind]) if el.name]
        return [self.element(spec)]

    def assign(self, spec: mujoco.MjSpec, value: float | bool) -> None:
        """Set the field (every element's, for ``*``) to ``value``."""
        for el in self.elements(spec):
            if not hasattr(el, self.attribute):
                raise ModelError(f"{self.kind} {el.name!r} has no attribute {self.attribute!r}")
            current = getattr(el, self.attribute)
            if isinstance(value, bool) or np.isscalar(current):
                setattr(el, self.attribute, value)
            else:
                arr = np.array(current, dtype=float)
                if self.index is None:
                    arr[:] = value
                else:
                    arr[self.index] = value
                setattr(el, self.attribute, arr)

    def get(self, spec: mujoco.MjSpec) -> float | list[float]:
        """The field's value: a number, or a list for a whole vector field (e.g. a centre of mass)."""
        value = np.asarray(getattr(self.element(spec), self.attribute), dtype=float)
        if self.index is not None:
            return float(value[self.index])
        return float(value) if value.size == 1 else [float(v) for v in value.reshape(-1)]

    def label(self, el) -> str:
        """``kind 'name' field attribute[index]`` for messages."""
        index = "" if self.index is None else f"[{self.index}]"
        return f"{self.kind} {el.name!r} field {self.attribute}{index}"

    def check(self, spec: mujoco.MjSpec, *, scaled: bool) -> None:
        """Raise ModelError (one line naming the element and field) unless the target is a field that the
        compiled model reads, on every element it names, with its index in range; a ``scaled`` target (a
        parameter's) must also be a finite number that is not zero, since scaling a zero changes nothing."""
        for el in self.elements(spec):
            if not hasattr(el, self.attribute):
                raise ModelError(f"{self.kind} {el.name!r} has no attribute {self.attribute!r}")
            try:
                value = np.asarray(getattr(el, self.attribute), dtype=float)
            except (TypeError, ValueError):
                raise ModelError(f"{self.label(el)} is not a number") from None
            if self.index is not None and value.ndim == 0:
                raise ModelError(f"{self.label(el)}: {self.attribute} is a number, not a vector (drop the index)")
            if self.index is not None and self.index >= value.size:
                raise ModelError(f"{self.label(el)}: index out of range ({self.attribute} has {value.size} entries)")
            unused = _unused(spec, self.kind, el, self.attribute, self.index)
            if unused:
                raise ModelError(f"{self.label(el)} is not used by the model: {unused}")
            part = value.reshape(-1) if self.index is None else value.reshape(-1)[self.index : self.index + 1]
            if scaled and not np.all(np.isfinite(part)):
                raise ModelError(f"{self.label(el)} is not set in the MJCF: scaling it changes nothing")
            if scaled and not np.any(part != 0):
                raise ModelError(f"{self.label(el)} is zero: scaling it changes nothing")

    def scale(self, spec: mujoco.MjSpec, factor: float) -> None:
        el = self.element(spec)
        value = getattr(el, self.attribute)
        if np.isscalar(value):
            setattr(el, self.attribute, float(value) * factor)
            return
        arr = np.array(value, dtype=float)
        if self.index is None:
            arr *= factor
        else:
            arr[self.index] *= factor
        setattr(el, self.attribute, arr)


def _unused(spec: mujoco.MjSpec, kind: str, el, attribute: str, index: int | None) -> str | None:
    """Why the compiler ignores ``el.attribute[index]`` (None when it reads it): a body's inertial fields
    without an explicit ``<inertial>``, the inertia form the body is not written in (``diaginertia`` is
    ``inertia``, ``fullinertia`` its own field), a geom's placement or length under ``fromto``."""
    if kind == "body" and attribute in _INERTIAL:
        if not el.explicitinertial:
            return "the body has no <inertial> (its inertia comes from its geoms)"
        if spec.compiler.inertiafromgeom == mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_TRUE:
            return "the compiler computes every inertia from the geoms (inertiafromgeom)"
        full = not math.isnan(el.fullinertia[0])
        if attribute == "fullinertia" and not full:
            return "the body's inertia is written as diaginertia (target 'inertia')"
        if attribute in ("inertia", "iquat") and full:
            return "the body's inertia is written as fullinertia (target 'fullinertia')"
    if kind == "geom":
        fromto = not math.isnan(el.fromto[0])
        if attribute == "fromto" and not fromto:
            return "the geom has no fromto"
        if attribute in ("pos", "quat") and fromto:
            return "the geom is placed by its fromto"
        used = {
            mujoco.mjtGeom.mjGEOM_SPHERE: {0},
            mujoco.mjtGeom.mjGEOM_CAPSULE: {0} if fromto else {0, 1},
            mujoco.mjtGeom.mjGEOM_CYLINDER: {0} if fromto else {0, 1},
        }.get(el.type, {0, 1, 2})
        if attribute == "size" and index is not None and index not in used:
            return f"a {el.type.name.removeprefix('mjGEOM_').lower()} geom reads size{sorted(used)}"
    return None


@dataclass(frozen=True)
class Parameter:
    """A physical plant parameter; every target scales by the same factor."""

    name: str
    targets: tuple[Target, ...]
    unit: str


@dataclass(frozen=True)
class Robot:
    """A robot model and its card (see module docstring).

    Attributes
    ----------
    name : str
        Registry name (the file stem under ``mjcf/``).
    mjcf_path : Path
        The MJCF file.
    joints, actuators, position_sensors, velocity_sensors : tuple of str
        MJCF names, in joint order; ``n = len(joints)``. The loop reads the
        state the sensors measure directly (:mod:`nlhinf.loop.parts`); the sensors
        are the model's statement of what is measured, and a test holds them
        to it.
    home : str
        Name of the home keyframe.
    flange : str
        Name of the last body (where a payload attaches).
    parameters : dict of str to Parameter
        The perturbable parameters, in card order.
    runaway_torque : float
        N m: a commanded torque above this on any joint ends a run as diverged
        (the scenario's default ``limits.max_torque``), far above anything the
        arm needs and far below MuJoCo's 1e10 control limit.
    payload_carriers : tuple of str
        Massless bodies of the MJCF that a scenario's payload may be given to
        (checked massless when the card loads).
    gear_ratios : tuple of float
        Motor turns per joint turn (card ``gear_ratios``; all one on a direct
        drive). The MJCF already works at the joint (reflected inertia as
        armature, limits at the joint); the ratio matters where a sensor sits
        on the motor shaft (:attr:`nlhinf.model.scenario.Realism.encoder_side`).
    overrides : tuple of (Target, value)
        Fields the card sets on the MJCF before anything else (a variant of
        a shared model, e.g. the gearless RM-10); they apply to the nominal
        model and the plant alike.
    """

    name: str
    mjcf_path: Path
    joints: tuple[str, ...]
    actuators: tuple[str, ...]
    position_sensors: tuple[str, ...]
    velocity_sensors: tuple[str, ...]
    home: str
    flange: str
    parameters: dict[str, Parameter]
    runaway_torque: float = 1e6
    payload_carriers: tuple[str, ...] = ()
    gear_ratios: tuple[float, ...] = ()
    card_path: Path | None = None
    overrides: tuple[tuple[Target, float | bool], ...] = ()

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    def spec(self) -> mujoco.MjSpec:
        """A fresh spec of the nominal model (the MJCF with the card's overrides)."""
        try:
            spec = mujoco.MjSpec.from_file(str(self.mjcf_path))
        except ValueError as exc:  # a missing file, or not MJCF: MuJoCo's multi-line parser message
            first = " ".join(str(exc).split())
            raise ModelError(f"robot {self.name}: {self.mjcf_path} is not a readable MJCF model: {first}") from None
        for target, value in self.overrides:
            target.assign(spec, value)
        return spec

    def nominal_parameters(self) -> dict[str, float | list[float]]:
        """Nominal value of every parameter (its first target's value), by name."""
        spec = self.spec()
        return {p.name: p.targets[0].get(spec) for p in self.parameters.values()}

    def perturb(self, spec: mujoco.MjSpec, factors: Mapping[str, float]) -> None:
        """Scale the named parameters of ``spec`` in place by ``factors`` (dimensionless)."""
        for name, factor in factors.items():
            if name not in self.parameters:
                raise ModelError(f"robot {self.name} has no parameter {name!r}")
            for target in self.parameters[name].targets:
                target.scale(spec, factor)

    def check(self, model: mujoco.MjModel) -> None:
        """Raise ModelError unless every name on the card exists in ``model``."""
        for kind, names in (
            (mujoco.mjtObj.mjOBJ_JOINT, self.joints),
            (mujoco.mjtObj.mjOBJ_ACTUATOR, self.actuators),
            (mujoco.mjtObj.mjOBJ_SENSOR, self.position_sensors + self.velocity_sensors),
            (mujoco.mjtObj.mjOBJ_BODY, (self.flange,)),
            (mujoco.mjtObj.mjOBJ_KEY, (self.home,)),
        ):
            for name in names:
                if mujoco.mj_name2id(model, kind, name) < 0:
                    label = kind.name.removeprefix("mjOBJ_").lower()
                    raise ModelError(f"robot {self.name}: {label} {name!r} not found in {self.mjcf_path.name}")
        _check_contract(self, model)
        spec = self.spec()
        for p in self.parameters.values():
            for t in p.targets:
                try:
                    t.check(spec, scaled=True)
                except ModelError as exc:
                    raise ModelError(f"robot {self.name}: parameter {p.name}: {exc}") from None
        for name in self.payload_carriers:
            b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            if b < 0 or model.body_mass[b] != 0.0:
                raise ModelError(f"robot {self.name}: payload carrier {name!r} is not a massless body of the MJCF")


def _check_contract(robot: Robot, model: mujoco.MjModel) -> None:
    """Raise ModelError (one line) unless the model is what the controllers drive (mjcf/README.md): the
    card's joints are every degree of freedom, hinges in MuJoCo's order; actuator i a torque motor on joint i;
    sensor i the ``jointpos`` / ``jointvel`` of joint i; contacts disabled."""
    where = f"robot {robot.name}: {robot.mjcf_path.name}"
    if model.nq != robot.n or model.nv != robot.n:
        raise ModelError(f"{where} has {model.nv} degrees of freedom, the card {robot.n} joints (list every hinge)")
    obj = mujoco.mjtObj
    for i, name in enumerate(robot.joints):
        j = mujoco.mj_name2id(model, obj.mjOBJ_JOINT, name)
        if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
            raise ModelError(f"{where}: joint {name!r} is not a hinge")
        if j != i:
            raise ModelError(f"{where}: joint {name!r} is hinge number {j}, card position {i} (list them in order)")
        a = mujoco.mj_name2id(model, obj.mjOBJ_ACTUATOR, robot.actuators[i])
        motor = (
            model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
            and model.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_NONE
            and model.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
            and model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE
        )
        if not motor or model.actuator_trnid[a, 0] != j:
            raise ModelError(f"{where}: actuator {robot.actuators[i]!r} is not a <motor> on joint {name!r}")
        for sensors, kind in ((robot.position_sensors, "jointpos"), (robot.velocity_sensors, "jointvel")):
            s = mujoco.mj_name2id(model, obj.mjOBJ_SENSOR, sensors[i])
            expected = getattr(mujoco.mjtSensor, f"mjSENS_{kind.upper()}")
            if model.sensor_type[s] != expected or model.sensor_objid[s] != j:
                raise ModelError(f"{where}: sensor {sensors[i]!r} is not the {kind} of joint {name!r}")
    colliding = [g for g in range(model.ngeom) if model.geom_contype[g] or model.geom_conaffinity[g]]
    if colliding and not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT:
        g = mujoco.mj_id2name(model, obj.mjOBJ_GEOM, colliding[0]) or f"number {colliding[0]}"
        raise ModelError(f'{where}: geom {g} can collide: disable contacts (<flag contact="disable"/>)')


#: Entry-point group through which installed packages add robots: ``name = "module:function"``, the
#: function returning the path of the robot's card (whose ``mjcf`` is relative to it).
ENTRY_POINTS = "nlhinf.model.robots"


def _installed_cards() -> dict[str, Path]:
    from importlib.metadata import entry_points

    out = {}
    for ep in entry_points(group=ENTRY_POINTS):
        try:
            out[ep.name] = Path(ep.load()())
        except Exception as exc:
            raise ModelError(f"robot entry point {ep.name} = {ep.value} does not load: {exc}") from None
    return out


def available_robots() -> list[str]:
    """Names of the robots shipped under ``mjcf/`` and of those installed packages declare."""
    return sorted({p.stem for p in MJCF_DIR.glob("*.toml")} | set(_installed_cards()))


def _card_path(name: str) -> Path:
    path, is_path = toml_file(name, MJCF_DIR)
    if is_path and not path.is_file():
        raise ModelError(f"robot card {name} not found")
    if path.is_file():
        return path
    installed = _installed_cards().get(name)
    if installed is not None and installed.is_file():
        return installed
    raise ModelError(f"unknown robot {name!r} (available: {', '.join(available_robots())}; or a card's path)")


def finite_float(value: object) -> float | None:
    """``value`` as a finite float, or None for a boolean, a non-number or one beyond a float (a TOML
    integer may have any number of digits)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        out = float(value)
    except OverflowError:
        return None
    return out if math.isfinite(out) else None


def number_text(value: float) -> str:
    """``value`` as ``:g`` writes it, unless that rounds it onto another number: then its shortest exact form.

    A message that refuses one float past a bound must not print the bound (``at most 10000, not 10000``):
    10000.000000000002 is written out, 0.2 and 1e+07 stay as ``:g`` has them; an integer is written whole."""
    if isinstance(value, int):
        return str(value)
    text = f"{value:g}"
    return text if float(text) == value else repr(float(value))


def short_repr(value: object) -> str:
    """``repr(value)``, cut short: a message stays one readable line whatever was typed."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _strings(card: dict, key: str, where: str, default: tuple[str, ...] | None = None) -> tuple[str, ...]:
    """The card's list of non-empty strings ``key`` (required unless a default is given)."""
    if key not in card and default is not None:
        return default
    value = card.get(key)
    if not (isinstance(value, list) and all(isinstance(v, str) and v for v in value)):
        raise ModelError(f"robot card {where}: {key} must be a list of names, not {short_repr(value)}")
    return tuple(value)


def _string(card: dict, key: str, where: str) -> str:
    value = card.get(key)
    if not (isinstance(value, str) and value):
        raise ModelError(f"robot card {where}: {key} must be a name, not {short_repr(value)}")
    return value


def _read_card(card_path: Path) -> dict:
    """The card's TOML data, every key a known one."""
    try:
        with card_path.open("rb") as f:
            card = tomllib.load(f)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ModelError(f"robot card {card_path.name} is not valid UTF-8 TOML: {exc}") from None
    except RecursionError:
        raise ModelError(f"robot card {card_path.name} is nested too deeply to read") from None
    except OSError as exc:
        raise ModelError(f"cannot read robot card {card_path}: {exc.strerror}") from None
    for key in card:
        if key not in CARD_KEYS:
            raise ModelError(f"robot card {card_path.name} has unknown field {key!r}")
    for key in CARD_KEYS[:8]:  # the rest have defaults
        if key not in card:
            raise ModelError(f"robot card {card_path.name} lacks the field {key!r}")
    return card


def _parameters(card: dict, where: str) -> dict[str, Parameter]:
    """``[parameters]``: ``NAME = { targets = [...], unit = "..." }`` each."""
    table = card.get("parameters", {})
    if not isinstance(table, dict):
        raise ModelError(f"robot card {where}: parameters must be a table")
    params = {}
    for pname, p in table.items():
        if not isinstance(p, dict):
            raise ModelError(
                f"robot card {where}: parameters.{pname} must be a table {{ targets = [...], unit = ... }}"
            )
        extra = sorted(set(p) - set(PARAMETER_KEYS))
        if extra:
            raise ModelError(f"robot card {where}: parameters.{pname} has unknown field {extra[0]!r}")
        targets, unit = p.get("targets"), p.get("unit", "")
        if not (isinstance(targets, list) and targets) or not isinstance(unit, str):
            raise ModelError(f"robot card {where}: parameters.{pname} needs a non-empty list of targets and a unit")
        try:
            params[pname] = Parameter(pname, tuple(Target.parse(t) for t in targets), unit)
        except ModelError as exc:
            raise ModelError(f"robot card {where}: parameters.{pname}: {exc}") from None
    _check_overlap(params, where)
    return params


def _check_overlap(params: dict[str, Parameter], where: str) -> None:
    """Raise ModelError if a target names every element (``*``, for ``[set]`` only) or if two targets scale
    the same component (its factor would apply twice, or be the product of two parameters' draws)."""
    seen: dict[tuple[str, str, str], list[tuple[str, int | None]]] = {}
    for p in params.values():
        for t in p.targets:
            if t.name == "*":
                raise ModelError(f"robot card {where}: parameters.{p.name}: a target names one element, not '*'")
            field = (t.kind, t.name, t.attribute)
            clash = [(q, i) for q, i in seen.get(field, ()) if i is None or t.index is None or i == t.index]
            if clash:
                raise ModelError(
                    f"robot card {where}: {t.kind} {t.name!r} field {t.attribute} is scaled twice "
                    f"(parameters {clash[0][0]} and {p.name})"
                )
            seen.setdefault(field, []).append((p.name, t.index))


def _overrides(card: dict, where: str) -> tuple[tuple[Target, float | bool], ...]:
    """``[set]``: ``"kind:name.attribute" = value`` (a finite number or a boolean) each."""
    table = card.get("set", {})
    if not isinstance(table, dict):
        raise ModelError(f"robot card {where}: set must be a table")
    out = []
    for key, value in table.items():
        if not isinstance(value, bool) and finite_float(value) is None:
            raise ModelError(
                f"robot card {where}: set.{key} must be a finite number or true/false, not {short_repr(value)}"
            )
        try:
            out.append((Target.parse(key), value if isinstance(value, bool) else finite_float(value)))
        except ModelError as exc:
            raise ModelError(f"robot card {where}: set: {exc}") from None
    return tuple(out)


def _apply_overrides(robot: Robot) -> None:
    """Raise ModelError unless every ``[set]`` target exists and takes its value (``robot.spec()`` applies them)."""
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    for target, value in robot.overrides:
        target.check(spec, scaled=False)
        try:
            target.assign(spec, value)
        except (TypeError, ValueError, IndexError):
            raise ModelError(
                f"robot {robot.name}: set {target.kind}:{target.name}.{target.attribute} = {short_repr(value)} "
                "does not fit the field"
            ) from None


@cache
def load_robot(name: str) -> Robot:
    """Load a robot card: a shipped name, an installed entry point's name, or the path of a card file.

    Every key is checked (an unknown one is an error, not ignored), every target must be a field the
    compiled model reads with a value that scaling changes (:meth:`Target.check`).

    Raises
    ------
    ModelError
        Unknown robot, or a card that is incomplete, malformed or names missing or unused elements.
    """
    card_path = _card_path(name)
    where = card_path.name
    card = _read_card(card_path)
    mjcf = _string(card, "mjcf", where)
    joints = _strings(card, "joints", where)
    runaway = finite_float(card.get("runaway_torque"))
    if runaway is None or not runaway > 0:
        raise ModelError(
            f"robot card {where}: runaway_torque must be a positive number (N m), not "
            f"{short_repr(card.get('runaway_torque'))}"
        )
    robot = Robot(
        name=card_path.stem if card_path.parent != MJCF_DIR else name,
        mjcf_path=card_path.parent / mjcf,
        joints=joints,
        actuators=_strings(card, "actuators", where),
        position_sensors=_strings(card, "position_sensors", where),
        velocity_sensors=_strings(card, "velocity_sensors", where),
        home=_string(card, "home", where),
        flange=_string(card, "flange", where),
        parameters=_parameters(card, where),
        runaway_torque=runaway,
        payload_carriers=_strings(card, "payload_carriers", where, ()),
        overrides=_overrides(card, where),
        card_path=card_path.resolve(),
    )
    if not robot.mjcf_path.is_file():
        raise ModelError(f"robot card {where}: mjcf file {robot.mjcf_path} not found")
    lengths = {len(robot.joints), len(robot.actuators), len(robot.position_sensors), len(robot.velocity_sensors)}
    if len(lengths) != 1 or not robot.joints:
        raise ModelError(f"robot card {where}: joints, actuators and sensors differ in number (or are empty)")
    ratios = card.get("gear_ratios", [1.0] * robot.n)
    if not (isinstance(ratios, list) and len(ratios) == robot.n and all((finite_float(r) or 0) >= 1 for r in ratios)):
        raise ModelError(f"robot card {where}: gear_ratios must be {robot.n} finite numbers >= 1")
    robot = dataclasses.replace(robot, gear_ratios=tuple(float(r) for r in ratios))
    robot.spec()  # a readable MJCF, before the overrides are tried on it
    _apply_overrides(robot)
    try:
        model = robot.spec().compile()
    except ValueError as exc:
        raise ModelError(
            f"robot {robot.name}: {robot.mjcf_path.name} does not compile: {' '.join(str(exc).split())}"
        ) from None
    robot.check(model)
    return robot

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

from .data import MJCF_DIR, toml_file

__all__ = [
    "MJCF_DIR",
    "ModelError",
    "Parameter",
    "Robot",
    "Target",
    "available_robots",
    "load_robot",
]


_TARGET_RE = re.compile(
    r"^(?P<kind>body|geom|site|joint|actuator):(?P<name>[\w.*-]+)\.(?P<attr>\w+)(\[(?P<index>\d+)\])?$"
)
_LISTS = {"body": "bodies", "geom": "geoms", "site": "sites", "joint": "joints", "actuator": "actuators"}


class ModelError(ValueError):
    """A robot card or MJCF that does not match what the code expects."""


@dataclass(frozen=True)
class Target:
    """One MjSpec field (or one component of an array field) that a parameter scales."""

    kind: str
    name: str
    attribute: str
    index: int | None

    @classmethod
    def parse(cls, text: str) -> Target:
        m = _TARGET_RE.match(text)
        if m is None:
            raise ModelError(f"malformed parameter target {text!r} (expected kind:name.attribute[index])")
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
        state the sensors measure directly (:mod:`nlhinf.sim`); the sensors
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
        on the motor shaft (:attr:`nlhinf.scenario.Realism.encoder_side`).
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
        spec = mujoco.MjSpec.from_file(str(self.mjcf_path))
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
        spec = self.spec()
        for p in self.parameters.values():
            for t in p.targets:
                t.element(spec)
        for name in self.payload_carriers:
            b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            if b < 0 or model.body_mass[b] != 0.0:
                raise ModelError(f"robot {self.name}: payload carrier {name!r} is not a massless body of the MJCF")


#: Entry-point group through which installed packages add robots: ``name = "module:function"``, the
#: function returning the path of the robot's card (whose ``mjcf`` is relative to it).
ENTRY_POINTS = "nlhinf.robots"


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


@cache
def load_robot(name: str) -> Robot:
    """Load a robot card: a shipped name, an installed entry point's name, or the path of a card file.

    Raises
    ------
    ModelError
        Unknown robot, or a card that is incomplete or names missing elements.
    """
    card_path = _card_path(name)
    try:
        with card_path.open("rb") as f:
            card = tomllib.load(f)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ModelError(f"robot card {card_path.name} is not valid UTF-8 TOML: {exc}") from None
    try:
        params = {
            pname: Parameter(pname, tuple(Target.parse(t) for t in p["targets"]), str(p.get("unit", "")))
            for pname, p in card.get("parameters", {}).items()
        }
        robot = Robot(
            name=card_path.stem if card_path.parent != MJCF_DIR else name,
            mjcf_path=card_path.parent / card["mjcf"],
            joints=tuple(card["joints"]),
            actuators=tuple(card["actuators"]),
            position_sensors=tuple(card["position_sensors"]),
            velocity_sensors=tuple(card["velocity_sensors"]),
            home=card["home"],
            flange=card["flange"],
            parameters=params,
            runaway_torque=float(card["runaway_torque"]),
            payload_carriers=tuple(card.get("payload_carriers", ())),
            gear_ratios=tuple(card.get("gear_ratios", [1.0] * len(card["joints"]))),
            overrides=tuple((Target.parse(k), v) for k, v in card.get("set", {}).items()),
            card_path=card_path.resolve(),
        )
    except KeyError as exc:
        raise ModelError(f"robot card {card_path.name} lacks the field {exc.args[0]!r}") from None
    lengths = {len(robot.joints), len(robot.actuators), len(robot.position_sensors), len(robot.velocity_sensors)}
    if len(lengths) != 1:
        raise ModelError(f"robot card {card_path.name}: joints, actuators and sensors differ in number")
    ratios = robot.gear_ratios
    if len(ratios) != robot.n or not all(
        isinstance(r, (int, float)) and not isinstance(r, bool) and math.isfinite(r) and r >= 1 for r in ratios
    ):
        raise ModelError(f"robot card {card_path.name}: gear_ratios must be {robot.n} finite numbers >= 1")
    robot = dataclasses.replace(robot, gear_ratios=tuple(float(r) for r in ratios))
    robot.check(robot.spec().compile())
    return robot

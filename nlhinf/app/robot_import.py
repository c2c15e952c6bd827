"""``nlhinf import-robot``: a serial arm (URDF, MJCF, Menagerie, example-robot-data) as a robot of this suite.

:func:`import_robot` writes ``NAME.xml`` (the MJCF of ``mjcf/README.md``'s contract), ``NAME.toml`` (its card)
and ``scenarios/NAME.toml`` (a starter scenario). The model is written here, not by ``MjSpec.to_xml`` (six
significant digits; a URDF ``effort`` into ``actuatorfrcrange``). Inertial numbers are the source's text or
the compiled doubles; fixed and locked joints become welded bodies, meshes massless capsules. An MJCF's
actuators become torque motors limited by what MuJoCo applies to the joint (``forcerange`` x gear, a motor's
``ctrlrange`` x gain x gear, ``actuatorfrcrange``; a servo's ``ctrlrange`` is a set point); tendons and
equalities inside what the import welds are dropped. Sources: :mod:`nlhinf.app.robot_sources`. What the
controllers cannot handle is refused in one line naming the element and the fix
(:class:`~nlhinf.errors.ModelError`); ``mjcf/README.md`` ("nlhinf import-robot") gives every rule.

The three files are one set, installed whole or not at all: built and checked in a private temporary folder,
then renamed over their targets. An existing robot is replaced only with ``overwrite``, a shipped one never;
nothing is written through a symbolic link; an ``flock`` on ``DIR/.NAME.import.lock`` keeps a second import
of the name out. :func:`write_rule_weights` writes the per-joint rule's R into a scenario file.
"""

from __future__ import annotations

import contextlib
import fcntl
import math
import os
import re
import secrets
import stat
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import PARTIAL, atomic_write_text
from ..errors import ModelError
from .robot_sources import resolve

__all__ = [
    "ImportResult",
    "import_robot",
    "parse_lock",
    "parse_torque_limits",
    "read_mjcf",
    "read_urdf",
    "rule_design",
    "write_rule_weights",
]

#: Where a URDF joint's torque limit comes from (a card whose every limit is this says nothing more of them).
_URDF_EFFORT = "the URDF's limit effort"
#: Characters a name may keep: the card's targets and TOML bare keys take these.
_NAME_BAD = re.compile(r"[^A-Za-z0-9_-]")
#: A number as a URDF writes it (and MuJoCo reads it back as the same double).
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
#: Element nesting at which MuJoCo's XML reader (tinyxml2, MuJoCo 3.x) stops: XML_ELEMENT_DEPTH_EXCEEDED.
_XML_DEPTH_LIMIT = 500
#: The most bodies the written MJCF nests: below ``<mujoco>`` and ``<worldbody>``, the deepest body holds
#: its ``<inertial>``, or at the flange the payload carrier and its ``<inertial>`` (the 500th is refused).
_MAX_BODY_DEPTH = _XML_DEPTH_LIMIT - 5


@dataclass
class _Inertial:
    """A link's ``<inertial>`` as the source writes it (strings, copied to the output unchanged)."""

    mass: str
    xyz: list[str]
    rpy: list[str]
    inertia: dict[str, str]  # ixx iyy izz ixy ixz iyz
    quat: list[str] | None = None  # an MJCF source's principal frame (then rpy is zero and the products too)


@dataclass
class _Joint:
    """A URDF joint, its numbers as the source writes them."""

    name: str
    type: str
    parent: str
    child: str
    xyz: list[str]
    rpy: list[str]
    axis: list[str]
    lower: str | None = None
    upper: str | None = None
    effort: str | None = None
    velocity: str | None = None  # a URDF's limit velocity (rad/s): --bench keeps its moves below it
    damping: str | None = None
    friction: str | None = None
    mimic: bool = False
    lock: float | None = None  # welded at this angle (rad) or offset (m)
    quat: list[str] | None = None  # an MJCF source's body orientation (then rpy is zero)
    anchor: list[str] | None = None  # an MJCF source's joint position in the body frame
    armature: str | None = None
    home: float | None = None  # an MJCF source's "home" keyframe angle (rad)
    effort_from: str = _URDF_EFFORT  # where the torque limit comes from (the card says it)
    servos: list[str] = field(default_factory=list)  # an MJCF source's servo actuators, replaced by a motor


@dataclass
class _Tree:
    """A URDF's kinematic tree: links by name, the joint into each child link, the children of each link."""

    name: str
    root: str
    inertials: dict[str, _Inertial | None]
    joint_into: dict[str, _Joint]
    children: dict[str, list[_Joint]] = field(default_factory=dict)
    couplings: list[tuple[str, set[str]]] = field(default_factory=list)  # an MJCF's tendons and equalities
    notes: list[str] = field(default_factory=list)  # what the reader dropped that the user must hear


@dataclass(frozen=True)
class ImportResult:
    """What :func:`import_robot` wrote: the three paths and the moving joints in card order."""

    mjcf: Path
    card: Path
    scenario: Path
    joints: tuple[str, ...]
    flange: str
    notes: tuple[str, ...] = ()  # what the user must hear (no torque limit, servos replaced), one line each
    velocity_limits: tuple[float | None, ...] = ()  # rad/s per joint in card order, None where the source has none


def _floats(text: str | None, n: int, default: str, where: str) -> list[str]:
    tokens = (text if text is not None else default).split()
    if len(tokens) != n:
        raise ModelError(f"{where} must hold {n} numbers, not {text!r}")
    for t in tokens:  # copied as text: the XML number syntax only (float() also reads "1_0" and other digits)
        if not _NUMBER.fullmatch(t) or not math.isfinite(float(t)):
            raise ModelError(f"{where} holds {t!r}, not a finite number")
    return tokens


def _number(el: ET.Element | None, attr: str, where: str) -> str | None:
    if el is None or el.get(attr) is None:
        return None
    return _floats(el.get(attr), 1, "", f"{where} {attr}")[0]


def _inertial(link: ET.Element) -> _Inertial | None:
    el = link.find("inertial")
    if el is None:
        return None
    where = f"link {link.get('name')!r} inertial"
    origin = el.find("origin")
    mass = _number(el.find("mass"), "value", where)
    tensor = el.find("inertia")
    if mass is None or tensor is None:
        raise ModelError(f"{where} lacks its mass or inertia")
    inertia = {k: _number(tensor, k, where) or "0" for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    xyz = _floats(None if origin is None else origin.get("xyz"), 3, "0 0 0", f"{where} origin xyz")
    rpy = _floats(None if origin is None else origin.get("rpy"), 3, "0 0 0", f"{where} origin rpy")
    return _Inertial(mass, xyz, rpy, inertia)


def _joint(el: ET.Element) -> _Joint:
    name, kind = el.get("name", ""), el.get("type", "")
    where = f"joint {name!r}"
    if kind in ("floating", "planar"):
        raise ModelError(f"{where} is {kind}: the controllers drive a fixed-base chain of hinges only")
    if kind not in ("revolute", "continuous", "prismatic", "fixed"):
        raise ModelError(f"{where} has unknown type {kind!r}")
    parent, child, origin = el.find("parent"), el.find("child"), el.find("origin")
    if parent is None or child is None:
        raise ModelError(f"{where} lacks its parent or child link")
    limit, dyn = el.find("limit"), el.find("dynamics")
    return _Joint(
        name=name,
        type=kind,
        parent=parent.get("link", ""),
        child=child.get("link", ""),
        xyz=_floats(None if origin is None else origin.get("xyz"), 3, "0 0 0", f"{where} origin xyz"),
        rpy=_floats(None if origin is None else origin.get("rpy"), 3, "0 0 0", f"{where} origin rpy"),
        axis=_floats(None if el.find("axis") is None else el.find("axis").get("xyz"), 3, "1 0 0", f"{where} axis"),
        lower=_number(limit, "lower", where) if kind == "revolute" else None,
        upper=_number(limit, "upper", where) if kind == "revolute" else None,
        effort=_number(limit, "effort", where),
        velocity=_number(limit, "velocity", where),
        damping=_number(dyn, "damping", where),
        friction=_number(dyn, "friction", where),
        mimic=el.find("mimic") is not None,
    )


def read_urdf(path: Path) -> _Tree:
    """The kinematic tree of a URDF file; ModelError (one line) if it is not one serial-arm tree can hold.

    Raises
    ------
    ModelError
        Unreadable XML, a floating or planar joint, a link that is the child of two joints (a closed chain),
        a joint naming a missing link, or more than one root link.
    """
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ModelError(f"{path} is not a readable URDF: {exc}") from None
    if root.tag != "robot":
        raise ModelError(f"{path} is not a URDF (its root element is <{root.tag}>, not <robot>)")
    _no_duplicates(root, "link")
    _no_duplicates(root, "joint")
    links = {el.get("name", ""): el for el in root.findall("link")}
    tree = _Tree(root.get("name", path.stem), "", {n: _inertial(el) for n, el in links.items()}, {})
    for el in root.findall("joint"):
        j = _joint(el)
        for end in (j.parent, j.child):
            if end not in links:
                raise ModelError(f"joint {j.name!r} names link {end!r}, which the URDF does not have")
        if j.child in tree.joint_into:
            raise ModelError(
                f"link {j.child!r} is the child of joints {tree.joint_into[j.child].name!r} and {j.name!r}: "
                "a closed chain, which the controllers cannot handle"
            )
        tree.joint_into[j.child] = j
        tree.children.setdefault(j.parent, []).append(j)
    roots = [n for n in links if n not in tree.joint_into]
    if len(roots) != 1:
        raise ModelError(f"the URDF has {len(roots)} root links ({', '.join(roots[:4])}): a serial arm has one")
    tree.root = roots[0]
    _check_connected(tree)
    return tree


def _no_duplicates(root: ET.Element, tag: str) -> None:
    """Refuse two ``<link>`` (or ``<joint>``) elements of one name: a dict of them would keep the last one."""
    seen: set[str] = set()
    for el in root.findall(tag):
        name = el.get("name", "")
        if name in seen:
            raise ModelError(f"the URDF has two {tag}s named {name!r}: each {tag} needs its own name")
        seen.add(name)


def _check_connected(tree: _Tree) -> None:
    """Refuse a link the root does not reach: joints in a cycle (A -> B -> A) beside the chain have no root
    link of their own, and a walk up from one of them would circle forever."""
    reached, stack = {tree.root}, [tree.root]
    while stack:
        for j in tree.children.get(stack.pop(), []):
            if j.child not in reached:
                reached.add(j.child)
                stack.append(j.child)
    lost = [n for n in tree.inertials if n not in reached]
    if lost:
        raise ModelError(
            f"link {lost[0]!r} is not connected to the root link {tree.root!r}: its joints form a cycle "
            f"({', '.join(lost[:4])}{', ...' if len(lost) > 4 else ''}), which the controllers cannot handle"
        )


def parse_lock(text: str) -> tuple[str, float]:
    """``JOINT=VALUE`` (rad, or m for a prismatic joint) of ``--lock``."""
    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not sep or not name or not math.isfinite(number):
        raise ModelError(f"--lock {text!r}: give JOINT=VALUE, VALUE a finite number (rad)")
    return name, number


def _moving_below(tree: _Tree, link: str) -> list[str]:
    """The free (not fixed, not locked) joints of the subtree below ``link``."""
    out, stack = [], list(reversed(tree.children.get(link, [])))
    while stack:  # depth first with a list, not recursion: a chain may be deeper than Python's stack
        j = stack.pop()
        if j.type != "fixed" and j.lock is None:
            out.append(j.name)
        stack += reversed(tree.children.get(j.child, []))
    return out


def _chain(tree: _Tree, tip: str | None) -> tuple[list[str], str]:
    """The links from the root to the flange, and the flange (``tip``, or where the chain ends: past its last
    free joint, along the welded links while they do not branch)."""
    if tip is not None:
        if tip not in tree.inertials:
            raise ModelError(f"--tip {tip!r}: the source has no such link")
        path = _chain_to(tree, tip)
        return path, tip
    path = [tree.root]
    while True:
        kids = tree.children.get(path[-1], [])
        moving = [j for j in kids if (j.type != "fixed" and j.lock is None) or _moving_below(tree, j.child)]
        if len(moving) > 1:
            names = ", ".join(j.child for j in moving)
            raise ModelError(
                f"the chain branches at link {path[-1]!r} into moving links {names}: give --tip {path[-1]} "
                "to end the arm there (what hangs below is welded, a gripper's fingers), or --base "
                f"{path[-1]} --tip LINK for one branch (an arm on a torso or a mobile base)"
            )
        if moving:
            path.append(moving[0].child)
        elif len(kids) == 1:  # a welded tool or flange link at the end
            path.append(kids[0].child)
        else:
            return path, path[-1]


def _weld_off_chain(tree: _Tree, path: list[str], flange: str) -> None:
    """Lock every joint below the flange (at 0 or its lower limit); refuse a free joint off the chain."""
    on = set(path)
    stack = [flange]
    while stack:  # below the flange: a tool's fingers become part of the flange's load
        for j in tree.children.get(stack.pop(), []):
            if j.type != "fixed" and j.lock is None:
                j.lock = _rest(j)
            stack.append(j.child)
    for child, j in tree.joint_into.items():
        if j.type == "fixed" or j.lock is not None or child in on or _below(tree, child, flange):
            continue
        raise ModelError(f"joint {j.name!r} is off the chain to {flange!r}: lock it with --lock {j.name}=VALUE")
    for link in path[1:]:
        j = tree.joint_into[link]
        if j.lock is None and j.type == "prismatic":
            raise ModelError(f"joint {j.name!r} is prismatic: the controllers drive hinges only (--lock it)")
        if j.lock is None and j.mimic:
            raise ModelError(f"joint {j.name!r} mimics another joint (a coupling the controllers cannot handle)")


def _rigid_root(tree: _Tree, link: str) -> str:
    """The link that ``link`` is welded to: up through fixed and locked joints to the first moving one's child."""
    while link != tree.root and (tree.joint_into[link].type == "fixed" or tree.joint_into[link].lock is not None):
        link = tree.joint_into[link].parent
    return link


def _drop_couplings(tree: _Tree) -> list[str]:
    """Drop the source's tendons and equalities that tie bodies of one rigid group (a gripper's linkage once
    its fingers are welded below the flange: the constraint then holds by construction); refuse the rest.

    Returns
    -------
    list of str
        The dropped couplings, as the card names them.
    """
    dropped = []
    for what, bodies in tree.couplings:
        groups = {_rigid_root(tree, b) if b in tree.inertials else tree.root for b in bodies}
        if len(groups) > 1:
            raise ModelError(
                f"{what} ties moving links together (a closed chain or a coupled drive), which the controllers "
                "cannot handle: give --tip LINK above it or --lock JOINT=VALUE on its joints (or a variant of the "
                "model without it)"
            )
        dropped.append(what)
    return dropped


def _below(tree: _Tree, link: str, ancestor: str) -> bool:
    while link != tree.root:
        link = tree.joint_into[link].parent
        if link == ancestor:
            return True
    return False


def _rest(j: _Joint) -> float:
    """0, or the nearest limit when 0 is outside the joint's range."""
    lo = float(j.lower) if j.lower is not None else -math.inf
    hi = float(j.upper) if j.upper is not None else math.inf
    return min(max(0.0, lo), hi) if lo <= hi else 0.0


def _quat_rpy(rpy: list[float]) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw (R = Rz(y) Ry(p) Rx(r)) as a unit quaternion (w, x, y, z)."""
    r, p, y = (0.5 * a for a in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ])  # fmt: skip


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ])  # fmt: skip


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``v`` rotated by the unit quaternion ``q`` (w, x, y, z)."""
    w, u = q[0], q[1:]
    return v + 2 * w * np.cross(u, v) + 2 * np.cross(u, np.cross(u, v))


def _fmt(values) -> str:
    """Numbers as the shortest text that reads back to the same double."""
    return " ".join(repr(float(v)) for v in values)


def _frame(j: _Joint) -> str:
    """The child body's placement attributes: the joint origin, and a locked joint's displacement."""
    attrs = f' pos="{" ".join(j.xyz)}"'
    rpy = [float(v) for v in j.rpy]
    if j.quat is not None:
        rpy = [float(v) for v in j.quat[1:]]  # "rotated" unless the identity
        if j.lock is None or j.lock == 0.0:
            return attrs + (f' quat="{" ".join(j.quat)}"' if any(rpy) else "")
    elif j.lock is None or j.lock == 0.0:
        return attrs + (f' euler="{" ".join(j.rpy)}"' if any(rpy) else "")
    pos, q = _placement(j, j.lock)  # a locked joint's displacement: along its axis, or about it through its pos
    return f' pos="{_fmt(pos)}" quat="{_fmt(q)}"'


def _placement(j: _Joint, at: float) -> tuple[np.ndarray, np.ndarray]:
    """The child frame of ``j`` in its parent's, with the joint at ``at`` (rad, or m): (pos (3,), quat (4,))."""
    pos = np.array([float(v) for v in j.xyz])
    q = np.array([float(v) for v in j.quat]) if j.quat is not None else _quat_rpy([float(v) for v in j.rpy])
    if j.type == "fixed" or at == 0.0:
        return pos, q
    axis = np.array([float(v) for v in j.axis])
    axis /= np.linalg.norm(axis)
    if j.type == "prismatic":
        return pos + _rotate(q, at * axis), q
    turn = np.array([math.cos(0.5 * at), *(math.sin(0.5 * at) * axis)])
    anchor = np.array([float(v) for v in j.anchor]) if j.anchor is not None else np.zeros(3)
    return pos + _rotate(q, anchor - _rotate(turn, anchor)), _quat_mul(q, turn)


def _reroot(tree: _Tree, base: str) -> list[str]:
    """Make ``base`` the fixed root (``--base``): its place in the world is the source's with every joint above
    it at rest (its lock, else 0 or the nearest limit); what does not hang below it is dropped, since it does
    not move once the base is fixed.

    Returns
    -------
    list of str
        The joints above the base, welded (for the card's note).
    """
    if base not in tree.inertials:
        raise ModelError(f"--base {base!r}: the source has no such link")
    path = _chain_to(tree, base)
    pos, quat = np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0])
    for link in path[1:]:
        j = tree.joint_into[link]
        p, q = _placement(j, j.lock if j.lock is not None else _rest(j))  # a fixed joint ignores it
        pos, quat = pos + _rotate(quat, p), _quat_mul(quat, q)
    keep = {base} | {link for link in tree.inertials if link != base and _below(tree, link, base)}
    welded = [tree.joint_into[link].name for link in path[1:] if tree.joint_into[link].type != "fixed"]
    for j in tree.children.get(base, []):
        p, q = _placement(j, 0.0)
        j.xyz, j.quat, j.rpy = _r(pos + _rotate(quat, p)), _r(_quat_mul(quat, q)), ["0", "0", "0"]
    tree.inertials = {k: (v if k != base else None) for k, v in tree.inertials.items() if k in keep}
    tree.joint_into = {k: v for k, v in tree.joint_into.items() if k in keep and k != base}
    tree.children = {k: v for k, v in tree.children.items() if k in keep}
    tree.root = base
    return welded


def _drop_beside(tree: _Tree, path: list[str]) -> list[str]:
    """Drop what hangs on the base beside the chain (``--base``: the head, the other arm; fixed with the base,
    they cannot move the chain). Returns the moving joints dropped."""
    dropped, stack = [], [j for j in tree.children.get(tree.root, []) if j.child not in path]
    tree.children[tree.root] = [j for j in tree.children.get(tree.root, []) if j.child in path]
    while stack:
        j = stack.pop()
        dropped += [j.name] if j.type != "fixed" else []
        stack += tree.children.pop(j.child, [])
        del tree.joint_into[j.child], tree.inertials[j.child]
    return dropped


def _name(text: str) -> str:
    """A source name as an MJCF and card name (letters, digits, ``_`` and ``-``)."""
    return _NAME_BAD.sub("_", text) or "_"


def _inertial_xml(inr: _Inertial) -> str:
    """``<inertial>`` with the source's numbers as written: ``diaginertia`` when the products are zero.

    A full tensor in a rotated frame is the one case computed (MuJoCo takes ``fullinertia`` in the body frame
    only): R I R^T, written to the last bit of the double.
    """
    t = inr.inertia
    rpy = [float(v) for v in inr.rpy]
    head = f'<inertial pos="{" ".join(inr.xyz)}" mass="{inr.mass}"'
    if inr.quat is not None:
        return f'{head} quat="{" ".join(inr.quat)}" diaginertia="{t["ixx"]} {t["iyy"]} {t["izz"]}"/>'
    if all(float(t[k]) == 0 for k in ("ixy", "ixz", "iyz")):
        euler = f' euler="{" ".join(inr.rpy)}"' if any(rpy) else ""
        return f'{head}{euler} diaginertia="{t["ixx"]} {t["iyy"]} {t["izz"]}"/>'
    if not any(rpy):
        return f'{head} fullinertia="{" ".join(t[k] for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"))}"/>'
    f = {k: float(v) for k, v in t.items()}
    tensor = np.array([[f["ixx"], f["ixy"], f["ixz"]], [f["ixy"], f["iyy"], f["iyz"]], [f["ixz"], f["iyz"], f["izz"]]])
    w, x, y, z = _quat_rpy(rpy)
    rot = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip
    m = rot @ tensor @ rot.T
    return f'{head} fullinertia="{_fmt([m[0, 0], m[1, 1], m[2, 2], m[0, 1], m[0, 2], m[1, 2]])}"/>'


@dataclass
class _Emitted:
    """What the MJCF writer found on its way down the chain, for the card and the scenario."""

    lines: list[str] = field(default_factory=list)
    joints: list[_Joint] = field(default_factory=list)
    bodies: list[tuple[str, _Inertial]] = field(default_factory=list)
    names: set[str] = field(default_factory=set)


def _unique(out: _Emitted, name: str, what: str) -> str:
    if name in out.names:
        raise ModelError(f"{what} {name!r} clashes with another element's name once written to MJCF")
    out.names.add(name)
    return name


def _joint_xml(j: _Joint, name: str) -> str:
    attrs = f'name="{name}" axis="{" ".join(j.axis)}"'
    if j.anchor is not None and any(float(v) for v in j.anchor):
        attrs += f' pos="{" ".join(j.anchor)}"'
    if j.armature is not None and float(j.armature) != 0:
        attrs += f' armature="{j.armature}"'
    if j.type == "revolute" and j.lower is not None and j.upper is not None and float(j.lower) < float(j.upper):
        attrs += f' range="{j.lower} {j.upper}"'
    if j.damping is not None and float(j.damping) != 0:
        attrs += f' damping="{j.damping}"'
    if j.friction is not None and float(j.friction) != 0:
        attrs += f' frictionloss="{j.friction}"'
    return f"<joint {attrs}/>"


def _drawn(tree: _Tree, link: str, radius: float, pad: str) -> list[str]:
    """Massless capsules from the link's origin to each child's joint origin (what ``view`` draws)."""
    out = []
    for j in tree.children.get(link, []):
        end = [float(v) for v in j.xyz]
        if math.hypot(*end) > 1e-6:
            out.append(f'{pad}<geom class="visual" fromto="0 0 0 {_fmt(end)}" size="{radius:.3g}"/>')
    return out


def _emit(tree: _Tree, link: str, flange: str, radius: float, out: _Emitted, depth: int) -> None:
    """Write the body of ``link`` (and its subtree) into ``out.lines``.

    Depth first with a list of pending bodies, not recursion: a chain deeper than Python's recursion limit is
    refused by :data:`_MAX_BODY_DEPTH` in one line, not by a RecursionError.
    """
    stack: list[tuple[str, int, bool]] = [(link, depth, False)]
    while stack:
        node, level, closing = stack.pop()
        if closing:
            _close_body(node == flange, radius, out, "  " * level)
            continue
        _open_body(tree, node, radius, out, "  " * level)
        stack.append((node, level, True))
        stack += [(j.child, level + 1, False) for j in reversed(tree.children.get(node, []))]


def _open_body(tree: _Tree, link: str, radius: float, out: _Emitted, pad: str) -> None:
    """The ``<body>`` line of ``link`` and what it holds before its children: joint, inertial, capsules."""
    j = tree.joint_into[link]
    name = _unique(out, _name(link), "link")
    out.lines.append(f'{pad}<body name="{name}"{_frame(j)}>')
    if j.type in ("revolute", "continuous") and j.lock is None:
        out.lines.append(f"{pad}  {_joint_xml(j, _unique(out, _name(j.name), 'joint'))}")
        out.lines.append(f'{pad}  <geom class="visual" type="sphere" size="{1.4 * radius:.3g}" material="joint"/>')
        out.joints.append(j)
    inr = tree.inertials[link]
    if inr is not None:
        out.lines.append(f"{pad}  {_inertial_xml(inr)}")
        out.bodies.append((name, inr))
    out.lines += _drawn(tree, link, radius, pad + "  ")


def _close_body(flange: bool, radius: float, out: _Emitted, pad: str) -> None:
    """What follows a body's children: at the flange its site and payload carrier; then ``</body>``."""
    if flange:
        out.lines.append(f'{pad}  <site name="flange" size="{radius:.3g}"/>')
        out.lines.append(f"{pad}  <!-- Payload carrier: massless until a scenario's payload is picked up. -->")
        out.lines.append(f'{pad}  <body name="{_unique(out, "payload", "link")}">')
        out.lines.append(f'{pad}    <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>')
        out.lines.append(f"{pad}  </body>")
    out.lines.append(f"{pad}</body>")


def _body_depth(tree: _Tree) -> int:
    """The most bodies nested in one another below the root (the longest path from it, in links)."""
    deepest, stack = 0, [(tree.root, 0)]
    while stack:
        link, level = stack.pop()
        deepest = max(deepest, level)
        stack += [(j.child, level + 1) for j in tree.children.get(link, [])]
    return deepest


def _reach(tree: _Tree, path: list[str]) -> float:
    """Sum of the joint offsets along the chain (m): the arm's scale, for the drawn capsules."""
    return sum(math.hypot(*(float(v) for v in tree.joint_into[link].xyz)) for link in path[1:])


def _home(joints: list[_Joint]) -> list[float]:
    """Each joint at 0, kept a tenth of its range inside its limits (rad): a rest pose off the joint limits,
    whose constraint forces the controllers do not know; an MJCF source's ``home`` keyframe where it has one."""
    out = []
    for j in joints:
        if j.home is not None:  # the source's own rest pose
            out.append(j.home)
            continue
        if j.type != "revolute" or j.lower is None or j.upper is None or not float(j.lower) < float(j.upper):
            out.append(0.0)
            continue
        lo, hi = float(j.lower), float(j.upper)
        margin = 0.1 * (hi - lo)
        out.append(float(f"{min(max(0.0, lo + margin), hi - margin):.6g}"))
    return out


def _mjcf_text(tree: _Tree, flange: str, source: str, out: _Emitted) -> str:
    """The whole MJCF document (``out`` collects the joints and inertial bodies, in MuJoCo's order)."""
    depth = _body_depth(tree)
    if depth > _MAX_BODY_DEPTH:
        raise ModelError(
            f"{source} nests {depth} bodies in one another: MuJoCo's XML reader stops at {_XML_DEPTH_LIMIT} "
            f"nested elements, which hold at most {_MAX_BODY_DEPTH} bodies in the written model"
        )
    radius = max(0.005, 0.03 * _reach(tree, _chain_to(tree, flange)))
    for j in tree.children.get(tree.root, []):
        _emit(tree, j.child, flange, radius, out, 2)
    if not out.joints:
        raise ModelError(f"{source} has no revolute or continuous joint left to drive")
    names = [_name(j.name) for j in out.joints]
    motors = []
    for j, n in zip(out.joints, names):
        effort = float(j.effort) if j.effort is not None else 0.0
        limit = f'ctrllimited="true" ctrlrange="-{j.effort} {j.effort}"' if effort > 0 else 'ctrllimited="false"'
        motors.append(f'    <motor name="{n}" joint="{n}" gear="1" {limit}/>')
    sensors = [f'    <jointpos name="{n}_pos" joint="{n}"/>' for n in names]
    sensors += [f'    <jointvel name="{n}_vel" joint="{n}"/>' for n in names]
    sensors.append('    <framepos name="flange_pos" objtype="site" objname="flange"/>')
    base = _drawn(tree, tree.root, radius, "    ")
    return "\n".join([
        "<!--",
        f"  {_comment(tree.name)}: imported by `nlhinf import-robot` from {source}.",
        "  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules",
        "  are drawn between joint origins (massless, no contacts). The card beside this file lists what the",
        "  benchmark perturbs; mjcf/README.md states the contract.",
        "-->",
        f'<mujoco model="{_name(tree.name)}">',
        '  <compiler angle="radian" eulerseq="XYZ" autolimits="true" inertiafromgeom="false"/>',
        "  <!-- timestep and integrator are overridden from the scenario file -->",
        '  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81">',
        '    <flag contact="disable"/>',
        "  </option>",
        "  <default>",
        '    <default class="visual">',
        '      <geom type="capsule" contype="0" conaffinity="0" group="2" density="0" material="link"/>',
        "    </default>",
        "  </default>",
        "  <asset>",
        '    <material name="link" rgba="0.55 0.6 0.68 1"/>',
        '    <material name="joint" rgba="0.15 0.15 0.15 1"/>',
        "  </asset>",
        "  <worldbody>",
        '    <light name="key" pos="1 -2 3" dir="-0.3 0.6 -0.8" directional="true"/>',
        *base,
        *out.lines,
        "  </worldbody>",
        "  <actuator>", *motors, "  </actuator>",
        "  <sensor>", *sensors, "  </sensor>",
        "  <keyframe>",
        f'    <key name="home" qpos="{_fmt(_home(out.joints))}"/>',
        "  </keyframe>",
        "</mujoco>",
        "",
    ])  # fmt: skip


def _chain_to(tree: _Tree, link: str) -> list[str]:
    path = [link]
    while path[-1] != tree.root:
        path.append(tree.joint_into[path[-1]].parent)
    return path[::-1]


def _parameters(out: _Emitted) -> list[tuple[str, str, str]]:
    """The card's perturbable parameters (name, target, unit): each link's mass, centre of mass (where not at
    the body origin) and inertia, each joint's damping and friction where non-zero."""
    params = []
    for body, inr in out.bodies:
        full = "fullinertia" if any(float(inr.inertia[k]) != 0 for k in ("ixy", "ixz", "iyz")) else "inertia"
        if float(inr.mass) != 0:
            params.append((f"m_{body}", f"body:{body}.mass", "kg"))
        if any(float(v) != 0 for v in inr.xyz):
            params.append((f"c_{body}", f"body:{body}.ipos", "m"))
        if any(float(inr.inertia[k]) != 0 for k in ("ixx", "iyy", "izz")):
            params.append((f"I_{body}", f"body:{body}.{full}", "kg m^2"))
    for j in out.joints:
        n = _name(j.name)
        if j.damping is not None and float(j.damping) != 0:
            params.append((f"b_{n}", f"joint:{n}.damping[0]", "N m s/rad"))
        if j.friction is not None and float(j.friction) != 0:
            params.append((f"fc_{n}", f"joint:{n}.frictionloss", "N m"))
        if j.armature is not None and float(j.armature) != 0:
            params.append((f"Jr_{n}", f"joint:{n}.armature", "kg m^2"))
    return params


def _runaway(out: _Emitted) -> tuple[float, str]:
    efforts = [float(j.effort) for j in out.joints if j.effort is not None and float(j.effort) > 0]
    if not efforts:
        return 1e6, "no effort limit in the source: 1e6 N m, far above what an arm of this size needs"
    top = max(efforts)
    return float(f"{500 * top:.3g}"), f"500 times the largest effort limit ({top:g} N m)"


def _unlimited(out: _Emitted) -> list[str]:
    """The moving joints whose source gives no torque limit."""
    return [_name(j.name) for j in out.joints if j.effort is None]


def _servo_kinds(out: _Emitted) -> list[str]:
    """The kinds of servo the source drove the moving joints with (replaced by torque motors)."""
    return sorted({k for j in out.joints for k in j.servos})


def _limit_comment(out: _Emitted) -> list[str]:
    """The card's account of its torque limits: each joint's value and source, and the servos replaced."""
    each = ", ".join(
        f"{_name(j.name)} {float(j.effort):g}" if j.effort is not None else f"{_name(j.name)} none" for j in out.joints
    )
    if all(j.effort is not None and j.effort_from == _URDF_EFFORT and not j.servos for j in out.joints):
        return []  # every limit is the URDF's effort, as the motors say: nothing to add
    lines = [f"# Torque limits (N m; the motors' ctrlrange in the MJCF): {each}."]
    sources = sorted({j.effort_from for j in out.joints if j.effort is not None})
    if sources:
        lines.append(f"# From {', '.join(sources)}.")
    missing = _unlimited(out)
    if missing:
        lines.append(f"# No torque limit in the source for {', '.join(missing)}: unlimited (--torque-limits sets one).")
    servos = _servo_kinds(out)
    if servos:
        lines.append(
            f"# The source's {' and '.join(servos)} servos are replaced by torque motors (gear 1), their gains "
            "dropped: the controllers under test write the joint torque."
        )
    return lines


def import_notes(out: _Emitted, notes_in: list[str] = ()) -> list[str]:
    """What the user must hear at import, one line each: what the chain's welds dropped (``notes_in``),
    joints without a torque limit, servos replaced."""
    notes = list(notes_in)
    missing = _unlimited(out)
    if missing:
        notes.append(
            f"no torque limit in the source for {', '.join(missing)}: they run unlimited; give "
            f"--torque-limits N,N,... (N m, {len(out.joints)} values in joint order) for the maker's"
        )
    servos = _servo_kinds(out)
    if servos:
        notes.append(f"the source's {' and '.join(servos)} servos are replaced by torque motors, their gains dropped")
    return notes


def _dropped_note(dropped: list[str]) -> list[str]:
    if not dropped:
        return []
    return [f"{', '.join(dropped)} dropped: each ties bodies the import welds into one, so it holds"]


def _above_note(welded: list[str]) -> list[str]:
    if not welded:
        return []
    shown = ", ".join(welded[:6]) + (", ..." if len(welded) > 6 else "")
    return [f"--base: {len(welded)} joints above the base or beside the chain welded or dropped ({shown})"]


def parse_torque_limits(text: str) -> list[float]:
    """``--torque-limits``: comma-separated torque limits (N m), one per moving joint in chain order."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if not values or not all(math.isfinite(v) and v > 0 for v in values):
        raise ModelError(f"--torque-limits {text!r}: give N,N,... (N m), each a finite number above 0")
    return values


def _set_torque_limits(tree: _Tree, path: list[str], limits: list[float] | None) -> None:
    """Give the chain's moving joints the limits of ``--torque-limits`` (in chain order)."""
    if limits is None:
        return
    moving = [tree.joint_into[link] for link in path[1:]]
    moving = [j for j in moving if j.type in ("revolute", "continuous") and j.lock is None]
    if len(limits) != len(moving):
        names = ", ".join(_name(j.name) for j in moving)
        raise ModelError(f"--torque-limits gives {len(limits)} values for {len(moving)} moving joints ({names})")
    for j, value in zip(moving, limits):
        j.effort, j.effort_from = repr(value), "--torque-limits"


def _card_text(name: str, source: str, flange: str, out: _Emitted) -> str:
    names = [_name(j.name) for j in out.joints]
    runaway, why = _runaway(out)
    q = ", ".join(f'"{n}"' for n in names)
    lines = [
        f"# Robot card for {name}.xml, imported by `nlhinf import-robot` from {source}.",
        "#",
        "# Parameters: each link's mass, centre of mass (where it is not at the body origin) and inertia (the",
        "# tensor scaled whole, which keeps it physical), each joint's damping and Coulomb friction where the",
        "# source gives them. mjcf/README.md documents every key and the target syntax kind:name.attribute[index].",
        f'mjcf = "{name}.xml"',
        f"joints = [{q}]",
        f"actuators = [{q}]",
        f"position_sensors = [{', '.join(f'{chr(34)}{n}_pos{chr(34)}' for n in names)}]",
        f"velocity_sensors = [{', '.join(f'{chr(34)}{n}_vel{chr(34)}' for n in names)}]",
        'home = "home"',
        *_limit_comment(out),
        f"# A commanded torque above this (N m, any joint) ends a run as diverged: {why}.",
        f"runaway_torque = {runaway!r}",
        f'flange = "{flange}"',
        "# Massless bodies that a scenario's payload may be given to (the flange's carrier).",
        'payload_carriers = ["payload"]',
        "",
        "[parameters]",
    ]
    lines += [f'{p} = {{ targets = ["{t}"], unit = "{u}" }}' for p, t, u in _parameters(out)]
    return "\n".join(lines) + "\n"


def _goal(j: _Joint, home: float, amplitude: float = 0.3) -> float:
    """``home`` moved by ``amplitude`` (rad) in a direction that stays a tenth of the range inside the limits
    (home if neither does)."""
    lo = float(j.lower) if j.lower is not None else -math.inf
    hi = float(j.upper) if j.upper is not None else math.inf
    margin = 0.1 * (hi - lo) if math.isfinite(hi - lo) else 0.0
    if home + amplitude <= hi - margin:
        return home + amplitude
    return home - amplitude if home - amplitude >= lo + margin else home


def _bound_sets(out: _Emitted) -> list[list[str]]:
    """The RNL PID's candidate bound sets, widest first: the masses and inertias (as the 2-link's), the masses."""
    params = _parameters(out)
    return [
        [p for p, t, _ in params if t.endswith((".mass", ".inertia", ".fullinertia"))],
        [p for p, t, _ in params if t.endswith(".mass")],
    ]


def _bound_choice(path: Path, sets: list[list[str]]) -> tuple[list[str], str]:
    """The widest of ``sets`` over which the hypothesis alpha < 1 holds for the scenario at ``path`` (else the
    first), and the comment that says so."""
    from ..control.bounds import compute_bounds
    from ..control.design import alpha_holds
    from .scenario_files import load_scenario

    scenario = load_scenario(path)
    alphas = []
    for names, what in zip(sets, ("masses and inertias", "masses")):
        sc = scenario.replace(uncertainty=dict(bound_parameters=tuple(names)))
        alpha = compute_bounds(sc, sc.nominal_model()).alpha
        alphas.append(f"{alpha:.3g} over the {what}")
        if alpha_holds(alpha):
            return names, f"the widest set with alpha < 1 (alpha = {'; '.join(alphas)})"
    return sets[0], f"alpha >= 1 on each set tried ({'; '.join(alphas)}): the RNL PID is not designable"


def _scenario_text(
    name: str, out: _Emitted, R: float | list[float], epsilon: float, note: str, bounds: tuple[list[str], str] | None
) -> str:
    home = _home(out.joints)
    goal = [float(f"{_goal(j, h):.6g}") for j, h in zip(out.joints, home)]
    masses, why = bounds or (
        _bound_sets(out)[0],
        "over the masses and inertias (as the 2-link scenario): over the whole box the hypothesis alpha < 1 "
        "often fails",
    )
    r = repr(R) if isinstance(R, float) else "[" + ", ".join(repr(v) for v in R) + "]"
    return "\n".join([
        f"# Starter scenario for the robot {name} (written by `nlhinf import-robot`): every joint moves 0.3 rad",
        "# from home along a quintic, the plant's parameters within +-20 %. Edit freely: the reference, the",
        "# disturbances, a [payload] on the carrier body 'payload', the weights.",
        f'name = "{name}"',
        f'description = "{name}: starter scenario of import-robot, quintic 0.3 rad moves of every joint"',
        f'robot = "../{name}.toml"',
        "duration = 3.0             # s",
        "control_rate = 1000.0      # Hz",
        "physics_substeps = 2       # RK4 steps per control period (python -m nlhinf converge finds the cheapest)",
        'integrator = "rk4"',
        "",
        "[reference]",
        'kind = "quintic"',
        f"start = [{', '.join(repr(v) for v in home)}]   # the home keyframe, rad",
        f"goal = [{', '.join(repr(v) for v in goal)}]",
        "duration = 2.0",
        "",
        f"[weights]                  # Table II's Q weights; {note}",
        "Q1 = 0.25",
        "Q2 = 1.0",
        "Q3 = 4.0",
        f"R = {r}",
        "",
        "[robust]",
        f"epsilon = {epsilon!r}",
        "Phi = 1.0",
        "",
        "[uncertainty]",
        "fraction = 0.2",
        'parameters = "all"',
        f"# The RNL PID's bounds: {why}.",
        f"bound_parameters = [{', '.join(f'{chr(34)}{m}{chr(34)}' for m in masses)}]",
        "",
        "[limits]",
        "max_error = 1.0            # rad",
        "",
        "[stability]",
        'action = "warn"            # a loop predicted unstable runs, with a warning',
        "",
        "[nominal]",
        "viscous_friction = true",
        "",
    ])  # fmt: skip


def _source_tree(source: str, menagerie: str | None = None) -> tuple[_Tree, str]:
    """The tree of ``source`` (a URDF or MJCF path, ``erd:NAME``, ``menagerie:NAME``) and how the files name it."""
    found = resolve(source, menagerie)
    if _source_kind(found.path) == "mjcf":
        return read_mjcf(found.path), found.label
    return read_urdf(found.path), found.label


def _source_kind(path: Path) -> str:
    """``"mjcf"`` where the file's XML root element is ``<mujoco>``, else ``"urdf"`` (:func:`read_urdf` names
    another root); a missing, unreadable or irregular file is refused in its own line.

    Only a regular file is opened: :func:`os.stat` first, since opening a FIFO would block.
    """
    shown = _printable(str(path))
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise ModelError(f"{shown}: no such file (give a URDF or MJCF file, or erd:NAME)") from None
    except OSError as exc:
        raise ModelError(f"{shown} cannot be read: {exc.strerror or exc}") from None
    _check_regular(mode, shown)
    return "mjcf" if _root_tag(path, shown) == "mujoco" else "urdf"


def _check_regular(mode: int, shown: str) -> None:
    if stat.S_ISDIR(mode):
        raise ModelError(f"{shown} is a folder: give a URDF or MJCF file")
    if not stat.S_ISREG(mode):
        raise ModelError(f"{shown} is not a regular file (a FIFO, socket or device): give a URDF or MJCF file")


def _root_tag(path: Path, shown: str) -> str:
    """The tag of the file's first element, however far into the file it starts."""
    try:  # O_NONBLOCK: a FIFO swapped in since the stat must not block the open either
        f = os.fdopen(os.open(path, os.O_RDONLY | os.O_NONBLOCK), "rb")
    except OSError as exc:
        raise ModelError(f"{shown} cannot be read: {exc.strerror or exc}") from None
    with f:
        _check_regular(os.fstat(f.fileno()).st_mode, shown)
        try:
            for _, el in ET.iterparse(f, events=("start",)):
                return el.tag
        except ET.ParseError as exc:
            raise ModelError(f"{shown} is not readable XML (give a URDF or MJCF file): {exc}") from None
        except OSError as exc:
            raise ModelError(f"{shown} cannot be read: {exc.strerror or exc}") from None
    raise ModelError(f"{shown} holds no XML element (give a URDF or MJCF file)")  # not reached: expat raises first


def _printable(text: str) -> str:
    """``text`` on one line: each unprintable character (a newline, a tab, a control or undecodable byte) as its
    Python escape, so that a file name cannot end a comment or a message and start a line of its own."""
    return "".join(c if c.isprintable() else ascii(c)[1:-1] for c in text)


def _comment(text: str) -> str:
    """``text`` fit for a TOML or XML comment: :func:`_printable`, and no ``--`` (which ends an XML comment)."""
    return _printable(text).replace("--", "-\\x2d")


def import_robot(
    source: str,
    name: str,
    out: Path,
    *,
    tip: str | None = None,
    locks: dict[str, float] | None = None,
    rule: bool = True,
    overwrite: bool = False,
    torque_limits: list[float] | None = None,
    menagerie: str | None = None,
    base: str | None = None,
) -> ImportResult:
    """Convert ``source`` into ``out/NAME.xml``, ``out/NAME.toml`` and ``out/scenarios/NAME.toml``.

    The three files are installed as one set or not at all: they are built and checked (the card loaded
    against the contract, the design rule run, the scenario loaded) in a private temporary folder, then
    written beside their targets under temporary names and renamed over them. A refusal, a full disk or
    Ctrl-C part-way leaves the folder as it was, byte for byte; an exclusive lock
    (``out/.NAME.import.lock``) keeps a second import of the name out while one runs.

    Parameters
    ----------
    source : str
        A URDF or MJCF file, ``erd:NAME`` (any URDF of example-robot-data) or ``menagerie:NAME[/MODEL]`` (a model
        of MuJoCo Menagerie): :mod:`nlhinf.app.robot_sources`.
    name : str
        The robot's name (letters, digits, ``_``, ``-``): the files' stem and the scenario's name.
    out : Path
        Folder to write into (created if missing).
    tip : str, optional
        The flange link; default: the end of the chain. Joints below it are welded at 0.
    locks : dict of str to float, optional
        Joints welded at the given angle (rad; m for a prismatic joint).
    torque_limits : list of float, optional
        The moving joints' torque limits (N m), in chain order, in place of the source's.
    menagerie : str, optional
        A checkout of MuJoCo Menagerie for ``menagerie:`` sources (default ``MENAGERIE_ROOT``, else the package).
    base : str, optional
        The link fixed to the world (an arm on a humanoid or a mobile base); default the source's root. The
        joints above it are welded at rest and what does not hang below it is dropped.
    rule : bool
        Take the scenario's R and epsilon from the 1 kHz design rule (seconds of CPU); else Section 7's
        R = 0.4^2 I and epsilon = 1.
    overwrite : bool
        Replace the robot's files where one of them exists (else refused). A robot shipped in the package's
        own mjcf folder is never replaced, and no file is written through a symbolic link.

    Raises
    ------
    ModelError
        One line naming what the controllers cannot handle, a name that is not a file name, a target that
        exists (without ``overwrite``) or may not be replaced, another import of the name running, or an
        output folder that cannot be written.
    """
    try:
        chain = dict(tip=tip, locks=dict(locks or {}), base=base, torque_limits=torque_limits)
        return _import(source, name, Path(out), chain, rule, overwrite, menagerie)
    except ModelError as exc:  # one line, whatever a file or link name held
        raise ModelError(_printable(str(exc))) from None


def _import(
    source: str, name: str, out: Path, chain: dict, rule: bool, overwrite: bool, menagerie: str | None
) -> ImportResult:
    """:func:`import_robot`, its options checked before anything is read or written (``chain``: the keywords
    of :func:`_weld`)."""
    _check_options(name, chain["tip"], chain["locks"])
    _refuse_shipped(out, name)
    targets = (out / f"{name}.xml", out / f"{name}.toml", out / "scenarios" / f"{name}.toml")
    with _import_lock(out, name):
        tree, label = _source_tree(source, menagerie)
        flange, notes = _weld(tree, **chain)
        emitted = _Emitted()
        mjcf = _mjcf_text(tree, flange, _comment(label), emitted)
        card = _card_text(name, _comment(label), _name(flange), emitted)
        _check_targets(targets, name, overwrite)  # after the source's own refusals, before the rule's seconds
        scenario = _staged_scenario(name, mjcf, card, emitted, rule)
        _install(dict(zip(targets, (mjcf, card, scenario))), out)
    if overwrite:
        from ..model.robots import load_robot

        load_robot.cache_clear()  # a card loaded before under the same path would be the replaced one
    joints = tuple(_name(j.name) for j in emitted.joints)
    notes = tuple(import_notes(emitted, notes))
    speeds = tuple(
        float(j.velocity) if j.velocity is not None and float(j.velocity) > 0 else None for j in emitted.joints
    )
    return ImportResult(*targets, joints=joints, flange=_name(flange), notes=notes, velocity_limits=speeds)


def _check_options(name: str, tip: str | None, locks: dict[str, float]) -> None:
    """Refuse a robot name that is not a plain file stem, and a --tip or --lock name no source could hold."""
    if not re.fullmatch(r"[A-Za-z0-9_-]{1,100}", name):
        raise ModelError(f"--name {name!r} must be 1-100 letters, digits, '_' or '-' (it names files)")
    for option, text in [("--tip", tip), *(("--lock", joint) for joint in locks)]:
        if text is not None and not (0 < len(text) <= 1000 and text.isprintable()):
            raise ModelError(f"{option} {text!r}: a link or joint name is 1-1000 printable characters")


def _refuse_shipped(out: Path, name: str) -> None:
    """Refuse to write a robot the package ships into the package's own mjcf folder, ``overwrite`` or not."""
    from ..model.data import MJCF_DIR

    try:
        ours = out.is_dir() and os.path.samefile(out, MJCF_DIR)
    except OSError:
        ours = False
    files = (*MJCF_DIR.glob("*.toml"), *MJCF_DIR.glob("*.xml"), *MJCF_DIR.glob("scenarios/*.toml"))
    if ours and name.casefold() in {p.stem.casefold() for p in files}:
        raise ModelError(
            f"{name} is a robot shipped in {MJCF_DIR}, which import-robot never replaces: pick another --name or --out"
        )


def _check_targets(targets: tuple[Path, ...], name: str, overwrite: bool) -> None:
    """Refuse a target that is a symbolic link or not a file, and an existing one unless ``overwrite``."""
    for path in (targets[2].parent, *targets):
        if path.is_symlink():
            raise ModelError(f"{path} is a symbolic link: import-robot never writes through one (remove it)")
    for path in targets:
        if path.exists() and not path.is_file():
            raise ModelError(f"{path} exists and is not a regular file")
        if path.exists() and not overwrite:
            raise ModelError(f"{path} exists: give --overwrite to replace robot {name}'s files, or another --name")


def _weld(
    tree: _Tree, tip: str | None, locks: dict[str, float], base: str | None, torque_limits: list[float] | None
) -> tuple[str, list[str]]:
    """Weld the ``locks`` and every joint off the chain to the flange (from ``base``, where given), give the
    chain ``torque_limits``; the flange, and the notes of what was welded or dropped on the way."""
    for joint, value in locks.items():
        j = next((j for j in tree.joint_into.values() if j.name == joint), None)
        if j is None or j.type == "fixed":
            raise ModelError(f"--lock {joint}: the source has no moving joint of that name")
        j.lock = value
    above = _reroot(tree, base) if base is not None else []
    path, flange = _chain(tree, tip)
    if base is not None:
        above += _drop_beside(tree, path)
    _weld_off_chain(tree, path, flange)
    _set_torque_limits(tree, path, torque_limits)
    return flange, tree.notes + _above_note(above) + _dropped_note(_drop_couplings(tree))


def _staged_scenario(name: str, mjcf: str, card: str, out: _Emitted, rule: bool) -> str:
    """The starter scenario's text, the MJCF and card checked with it in a private temporary folder (nothing
    of the target folder is touched until all three have passed)."""
    try:
        with tempfile.TemporaryDirectory(prefix="nlhinf-import-", ignore_cleanup_errors=True) as tmp:
            try:
                return _checked(Path(tmp), name, mjcf, card, out, rule)
            except ModelError as exc:  # name the file, not the temporary folder that is gone after this
                raise ModelError(str(exc).replace(f"{tmp}{os.sep}", "")) from None
    except OSError as exc:
        raise ModelError(f"cannot check the import in {tempfile.gettempdir()}: {exc.strerror or exc}") from None


def _checked(folder: Path, name: str, mjcf: str, card: str, out: _Emitted, rule: bool) -> str:
    """Write the MJCF and card into ``folder``, load the card against the contract, and return the starter
    scenario's text (R and epsilon from the design rule, run on the files in ``folder``), which loads."""
    from ..model.robots import load_robot
    from .scenario_files import load_scenario

    (folder / "scenarios").mkdir()
    _write_new(folder / f"{name}.xml", mjcf)
    _write_new(folder / f"{name}.toml", card)
    load_robot.__wrapped__(str(folder / f"{name}.toml"))  # uncached: a folder of its own each time
    path = folder / "scenarios" / f"{name}.toml"
    text = _ruled_scenario(path, name, out) if rule else _scenario_text(name, out, 0.16, 1.0, _NO_RULE, None)
    path.write_text(text, encoding="utf-8")
    try:
        load_scenario(path)  # what `run` and `compare` will read
    except ValueError as exc:  # ScenarioError and the like: a bug of this module, told in one line
        raise ModelError(f"the starter scenario of {name} does not load: {exc}") from None
    return text


#: The [weights] comment of a scenario without the rule.
_NO_RULE = "Section 7's R = 0.4^2 I (import-robot --no-rule)"


def _ruled_scenario(path: Path, name: str, out: _Emitted) -> str:
    """The starter scenario with the RNL PID's widest designable bound set and the 1 kHz rule's R and epsilon:
    the rule reads a scenario file, so each step first writes ``path`` (in the temporary folder)."""
    path.write_text(_scenario_text(name, out, 1.0, 1.0, _NO_RULE, None), encoding="utf-8")  # what the rule starts from
    bounds = _bound_choice(path, _bound_sets(out))
    path.write_text(_scenario_text(name, out, 1.0, 1.0, _NO_RULE, bounds), encoding="utf-8")
    R, epsilon = rule_design(path)
    return _scenario_text(name, out, R, epsilon, "R and epsilon from the 1 kHz sampled-data rule at import", bounds)


@contextlib.contextmanager
def _import_lock(out: Path, name: str) -> Iterator[None]:
    """Hold ``out/.NAME.import.lock`` while the import runs, creating ``out`` and ``out/scenarios`` where
    missing; on a failure the folders it created are removed again (where empty)."""
    made = _make_folders(out)
    lock = out / f".{name}.import.lock"
    try:
        fd = _lock(lock, name, out)
        try:
            yield
        finally:
            lock.unlink(missing_ok=True)  # while still held: the next import creates and locks a new file
            os.close(fd)
    except BaseException:
        for folder in reversed(made):
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise


def _make_folders(out: Path) -> list[Path]:
    """Create ``out/scenarios`` and the folders above it that are missing; those created, outermost first."""
    missing, p = [], out / "scenarios"
    while not os.path.lexists(p):
        missing.append(p)
        p = p.parent
    if not p.is_dir():
        raise ModelError(
            f"--out {out}: {p} is a file, not a folder" if p.exists() else f"--out {out}: {p} is not a folder"
        )
    made: list[Path] = []
    for folder in reversed(missing):
        try:
            folder.mkdir()
        except OSError as exc:
            for done in reversed(made):
                with contextlib.suppress(OSError):
                    done.rmdir()
            raise ModelError(f"--out {out}: cannot create {folder}: {exc.strerror or exc}") from None
        made.append(folder)
    return made


def _lock(path: Path, name: str, out: Path) -> int:
    """A descriptor of ``path`` (created, never through a link) holding an exclusive ``flock``, which the kernel
    lets go when a killed import's process ends; ModelError if another import holds it."""
    busy = f"another import of {name} into {out} is running"
    for _ in range(3):  # the holder may remove the file between our open and our flock: lock the new one
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            raise ModelError(f"--out {out}: cannot create the lock {path.name}: {exc.strerror or exc}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise ModelError(f"{busy} (pid {holder})") from None
        if os.path.lexists(path) and os.path.samestat(os.fstat(fd), os.lstat(path)):
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            return fd
        os.close(fd)
    raise ModelError(busy)


def _install(files: dict[Path, str], out: Path) -> None:
    """Write each text beside its target under a temporary name, then rename them over the targets; on any
    failure the temporary files are removed and the targets left as they were."""
    staged: dict[Path, Path] = {}
    try:
        for target, text in files.items():
            staged[target] = _write_new(_partial(target), text)
        _swap_in(staged)
    except OSError as exc:
        raise ModelError(f"cannot write into {out}: {exc.strerror or exc}") from None
    finally:
        for tmp in staged.values():
            tmp.unlink(missing_ok=True)  # a temporary file not renamed


def _partial(target: Path) -> Path:
    """A temporary name beside ``target``, which :mod:`nlhinf.atomic`'s suffix marks as never a result."""
    return target.with_name(f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}{PARTIAL}")


def _write_new(path: Path, text: str | bytes) -> Path:
    """Create ``path`` (never an existing file, never through a link) holding ``text`` (UTF-8), fsynced."""
    data = text.encode() if isinstance(text, str) else text
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
    except BaseException:
        path.unlink(missing_ok=True)
        raise
    return path


def _swap_in(staged: dict[Path, Path]) -> None:
    """Rename each staged file over its target; if a rename fails, undo the earlier ones (each replaced file
    kept meanwhile under a temporary name)."""
    kept: dict[Path, Path | None] = {}
    try:
        for target, tmp in staged.items():
            kept[target] = _keep(target)
            os.replace(tmp, target)  # replaces a link planted since the check, never writes through it
    except BaseException:
        for target in reversed([t for t in kept if not staged[t].exists()]):  # the ones renamed
            if kept[target] is None:
                target.unlink(missing_ok=True)
            else:
                os.replace(kept[target], target)
        raise
    finally:
        for old in kept.values():
            if old is not None:
                old.unlink(missing_ok=True)


def _keep(target: Path) -> Path | None:
    """A second name for the file at ``target`` (a hard link, else a copy), or None where there is none."""
    if not target.exists():
        return None
    old = _partial(target)
    try:
        os.link(target, old, follow_symlinks=False)
    except OSError:  # a file system without hard links
        _write_new(old, target.read_bytes())
    return old


def rule_design(path: Path) -> tuple[float | list[float], float]:
    """The 1 kHz design rule's R and epsilon for the scenario at ``path``: ``w_u^2`` for every joint, or, where
    the nominal inertia's diagonal spreads more than ``PER_JOINT_SPREAD``, the per-joint ``w^2 s_i``.

    Where no w_u in the rule's range meets its target, the best one found; where the RNL PID cannot be designed
    (its hypothesis alpha < 1 fails), epsilon = 1 (the comparison reports it undesignable).
    """
    from ..control.registry import CONTROLLERS, capable
    from ..design.checked import (
        PER_JOINT_SPREAD,
        joint_weight_scales,
        make_design,
        min_boundary_layer,
        min_control_weight,
        per_joint_weights,
    )
    from ..errors import RuleError
    from .scenario_files import load_scenario

    scenario = load_scenario(path)
    design = make_design(scenario)
    scales = joint_weight_scales(scenario)
    per_joint = bool(joint_weight_scales(scenario, 1.0).min() * PER_JOINT_SPREAD < 1.0)  # the inertias' spread
    try:
        wu = min_control_weight(scenario, design.bounds, scales if per_joint else None)
    except RuleError as exc:
        wu = exc.best
    R = per_joint_weights(wu, scales) if per_joint else float(f"{wu * wu:.6g}")
    scenario = scenario.replace(weights=dict(R=np.diag(R) if per_joint else R * np.eye(scenario.robot.n)))
    design = make_design(scenario, bounds=design.bounds)
    layered = capable("boundary_layer")  # the controller whose epsilon the rule picks (the RNL PID)
    if not layered or CONTROLLERS[layered[0]].undesignable(design) is not None:
        return R, 1.0
    try:
        epsilon = min_boundary_layer(scenario, design)
    except RuleError as exc:
        epsilon = exc.best
    return R, float(epsilon)


def write_rule_weights(path: Path) -> list[float]:
    """Write the per-joint 1 kHz rule's R into the scenario file at ``path``: the ``R = ...`` line of its
    ``[weights]`` table becomes the list ``python -m nlhinf check PATH --rule`` prints, ``w^2 s_i`` to six
    significant digits (:func:`nlhinf.design.checked.per_joint_weights`); every other byte is kept.

    The rule does not read the file's own R (it bisects w over ``R = w^2 diag(s)``), so writing it is a
    fixed point: the rewritten file's rule is the R it holds.

    Returns
    -------
    list of float
        The R written, shape (n,).

    Raises
    ------
    ModelError
        If the file has no ``R = ...`` line in ``[weights]``, or no w in the rule's range meets its target.
    """
    from ..design.checked import joint_weight_scales, make_design, min_control_weight, per_joint_weights
    from ..errors import RuleError
    from .scenario_files import load_scenario

    path = Path(path)
    scenario = load_scenario(path)
    scales = joint_weight_scales(scenario)
    try:
        w = min_control_weight(scenario, make_design(scenario).bounds, scales)
    except RuleError as exc:
        raise ModelError(f"{path}: no per-joint w meets the rule's target ({exc})") from None
    R = per_joint_weights(w, scales)
    text = path.read_text()
    weights = re.search(r"^\[weights\][^\n]*\n(?:(?!\[)[^\n]*\n)*", text, flags=re.M)
    line = re.search(r"^R = [^#\n]*?(?=\s*(#|$))", weights.group(0), flags=re.M) if weights else None
    if line is None:
        raise ModelError(f"{path}: no 'R = ...' line in its [weights] table to rewrite")
    at = weights.start() + line.start()
    new = "R = [" + ", ".join(repr(r) for r in R) + "]"
    atomic_write_text(path, text[:at] + new + text[at + len(line.group(0)) :])
    return R


def _r(values) -> list[str]:
    return [repr(float(v)) for v in np.atleast_1d(values)]


def _mjcf_refusals(model) -> None:
    """One line for what a MJCF source holds that no lock or tip can take away: a free or ball joint, a body
    with several joints. Slide joints and couplings (tendons, equalities) are kept for the chain to decide."""
    for j in range(model.njnt):
        word = _MJCF_JOINTS.get(int(model.jnt_type[j]))
        if word is not None:
            raise ModelError(f"joint {_mj_name(model, 'joint', j)!r} is a {word} joint: the controllers drive hinges")
    for b in range(1, model.nbody):
        if model.body_jntnum[b] > 1:
            raise ModelError(
                f"body {_mj_name(model, 'body', b)!r} has {model.body_jntnum[b]} joints: give each its body"
            )


_MJCF_JOINTS = {0: "free", 1: "ball"}  # mjtJoint: the ones refused (a slide is a prismatic joint, lockable)


def _tendon_bodies(model, t: int) -> set[int]:
    """The bodies a tendon's path touches (its joints', sites' and wrapping geoms' bodies)."""
    import mujoco

    owner = {  # keyed by int: numpy's integers do not hash as MuJoCo's enums
        int(mujoco.mjtWrap.mjWRAP_JOINT): model.jnt_bodyid,
        int(mujoco.mjtWrap.mjWRAP_SITE): model.site_bodyid,
        int(mujoco.mjtWrap.mjWRAP_SPHERE): model.geom_bodyid,
        int(mujoco.mjtWrap.mjWRAP_CYLINDER): model.geom_bodyid,
    }
    kinds = [int(model.wrap_type[w]) for w in range(model.tendon_adr[t], model.tendon_adr[t] + model.tendon_num[t])]
    objs = model.wrap_objid[model.tendon_adr[t] : model.tendon_adr[t] + model.tendon_num[t]]
    return {int(owner[k][o]) for k, o in zip(kinds, objs) if k in owner}


def _equality_bodies(model, e: int) -> set[int]:
    """The bodies an equality constraint ties together (its joints', tendons', sites' or own bodies)."""
    import mujoco

    ids = (int(model.eq_obj1id[e]), int(model.eq_obj2id[e]))
    kind = int(model.eq_type[e])  # an int: numpy's integers are not found among MuJoCo's enums by `in`
    if kind == mujoco.mjtEq.mjEQ_JOINT:
        return {int(model.jnt_bodyid[i]) for i in ids if i >= 0}
    if kind == mujoco.mjtEq.mjEQ_TENDON:
        return set().union(*(_tendon_bodies(model, i) for i in ids if i >= 0))
    if kind in (int(mujoco.mjtEq.mjEQ_CONNECT), int(mujoco.mjtEq.mjEQ_WELD)):
        on_site = int(model.eq_objtype[e]) == mujoco.mjtObj.mjOBJ_SITE
        return {int(model.site_bodyid[i]) if on_site else i for i in ids if i >= 0} | ({0} if -1 in ids else set())
    return {-1}  # a flex constraint: never inside one rigid group


def _couplings(model, names: list[str]) -> list[tuple[str, set[str]]]:
    """Each tendon and equality of the source as (how a message names it, the bodies it couples)."""
    out = []
    for t in range(model.ntendon):
        out.append((f"tendon {_mj_name(model, 'tendon', t)!r}", {names[b] for b in _tendon_bodies(model, t)}))
    for e in range(model.neq):
        bodies = {names[b] if b >= 0 else "<flex>" for b in _equality_bodies(model, e)}
        out.append((f"equality {_mj_name(model, 'equality', e)!r}", bodies))
    return out


def _mj_name(model, kind: str, i: int) -> str:
    import mujoco

    obj = getattr(mujoco.mjtObj, f"mjOBJ_{kind.upper()}")
    return mujoco.mj_id2name(model, obj, i) or f"{kind}{i}"


def _servo(model, a: int) -> str | None:
    """What kind of servo actuator ``a`` is (``"position"``, ``"velocity"``, ...), or None for a torque motor.

    A motor is MuJoCo's ``<motor>``: fixed gain, no bias, no activation dynamics, so that its force is
    ``gain * ctrl``; anything else closes a loop of its own (a ``<position>``'s ``kp (ctrl - q) - kv qdot``),
    which the import replaces by a torque motor, since the controllers under test write the torque.
    """
    import mujoco

    gain, bias, dyn = (
        int(v) for v in (model.actuator_gaintype[a], model.actuator_biastype[a], model.actuator_dyntype[a])
    )
    if gain == mujoco.mjtGain.mjGAIN_FIXED and bias == mujoco.mjtBias.mjBIAS_NONE and dyn == mujoco.mjtDyn.mjDYN_NONE:
        return None
    if gain == mujoco.mjtGain.mjGAIN_FIXED and bias == mujoco.mjtBias.mjBIAS_AFFINE:
        kp, kv = model.actuator_gainprm[a, 0], -model.actuator_biasprm[a, 2]
        if model.actuator_biasprm[a, 1] == -kp and kp != 0:
            return "intvelocity" if dyn == mujoco.mjtDyn.mjDYN_INTEGRATOR else "position"
        if model.actuator_biasprm[a, 1] == 0 and model.actuator_gainprm[a, 0] == kv and kv != 0:
            return "velocity"
    return "general"


def _drive(model, j: int) -> tuple[str | None, str, list[str]]:
    """The joint's torque limit (N m, as text) and where it comes from, as MuJoCo applies it to the joint, and
    the kinds of the servo actuators on it (which the import replaces by a torque motor).

    The joint torque of an actuator is ``gear * force``; its force is clamped to ``forcerange``, and a motor's
    force is ``gain * ctrl`` with ``ctrl`` clamped to ``ctrlrange``, so a motor's ``ctrlrange * gain * gear``
    bounds it too. A servo's ``ctrlrange`` is a set point (an angle, a speed), not a torque, and bounds
    nothing. ``actuatorfrcrange`` clamps the sum of the actuators on the joint. The tightest of these holds;
    an asymmetric range gives its smaller side (the controllers' limit is symmetric).
    """
    bounds: list[tuple[float, str]] = []
    servos: list[str] = []
    for a in np.flatnonzero((model.actuator_trnid[:, 0] == j) & (model.actuator_trntype == 0)):
        scale, servo = abs(float(model.actuator_gear[a, 0])), _servo(model, int(a))
        servos += [servo] if servo is not None else []
        if model.actuator_forcelimited[a]:
            bounds.append((scale * float(np.abs(model.actuator_forcerange[a]).min()), "the actuator's forcerange"))
        if servo is None and model.actuator_ctrllimited[a]:
            gain = abs(float(model.actuator_gainprm[a, 0]))
            bounds.append((scale * gain * float(np.abs(model.actuator_ctrlrange[a]).min()), "the motor's ctrlrange"))
    if model.jnt_actfrclimited[j]:
        bounds.append((float(np.abs(model.jnt_actfrcrange[j]).min()), "the joint's actuatorfrcrange"))
    bounds = [b for b in bounds if b[0] > 0]
    if not bounds:
        return None, "none in the source", servos
    limit, where = min(bounds)
    return repr(limit), where, servos


def read_mjcf(path: Path) -> _Tree:
    """The kinematic tree of an MJCF file, every number the compiled model's double (written back exactly).

    Frames, inertias (principal, as MuJoCo compiles them: a geom-derived inertia is kept), joint axes,
    ranges, damping, friction and armature come from the compiled model; the geoms are dropped, and so are
    massless welded leaf bodies (a payload carrier: the import adds its own at the flange).

    Raises
    ------
    ModelError
        An MJCF that does not compile, a free or ball joint, or a body with two joints (slide joints, tendons
        and equalities are the chain's to decide: :func:`_weld_off_chain`, :func:`_drop_couplings`).
    """
    import mujoco

    try:
        spec = mujoco.MjSpec.from_file(str(path))
        model = spec.compile()
    except ValueError as exc:
        raise ModelError(f"{path} is not a compilable MJCF: {' '.join(str(exc).split())}") from None
    _mjcf_refusals(model)
    names = ["world"] + [_mj_name(model, "body", b) for b in range(1, model.nbody)]
    tree = _Tree(spec.modelname or path.stem, "world", {"world": None}, {})
    parents = set(model.body_parentid[1:].tolist())
    home = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    for b in range(1, model.nbody):
        if model.body_mass[b] == 0 and model.body_jntnum[b] == 0 and b not in parents:
            continue  # an empty welded leaf (a payload carrier of the source): the import adds its own
        inr = _Inertial(_r(model.body_mass[b])[0], _r(model.body_ipos[b]), ["0", "0", "0"], {}, _r(model.body_iquat[b]))
        inr.inertia = dict(zip(("ixx", "iyy", "izz"), _r(model.body_inertia[b])), ixy="0", ixz="0", iyz="0")
        tree.inertials[names[b]] = inr if model.body_mass[b] > 0 else None
        joint = _Joint(
            name=f"{names[b]}_weld", type="fixed", parent=names[model.body_parentid[b]], child=names[b],
            xyz=_r(model.body_pos[b]), rpy=["0", "0", "0"], axis=["1", "0", "0"], quat=_r(model.body_quat[b]),
        )  # fmt: skip
        if model.body_jntnum[b] == 1:
            j = model.body_jntadr[b]
            dof = model.jnt_dofadr[j]
            joint.name, joint.axis, joint.anchor = (
                _mj_name(model, "joint", j),
                _r(model.jnt_axis[j]),
                _r(model.jnt_pos[j]),
            )
            joint.type = "revolute" if model.jnt_limited[j] else "continuous"
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE:
                joint.type = "prismatic"
            if model.jnt_limited[j]:
                joint.lower, joint.upper = _r(model.jnt_range[j])
            joint.damping, joint.friction = _r(model.dof_damping[dof])[0], _r(model.dof_frictionloss[dof])[0]
            joint.armature = _r(model.dof_armature[dof])[0]
            joint.effort, joint.effort_from, joint.servos = _drive(model, j)
            if home >= 0:
                joint.home = float(model.key_qpos[home, model.jnt_qposadr[j]])
        tree.joint_into[names[b]] = joint
        tree.children.setdefault(joint.parent, []).append(joint)
    tree.couplings = _couplings(model, names)
    if np.any(model.body_gravcomp[1:] != 0):
        tree.notes.append(
            "the source's gravcomp (gravity cancelled as a passive force) is dropped: the controllers under test "
            "compensate gravity themselves"
        )
    return tree

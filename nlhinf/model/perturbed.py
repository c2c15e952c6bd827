"""A perturbed plant's rigid-body dynamics, built in one place and memoised by content.

The design checks and the Section 5 bounds evaluate M(q) (and the friction)
of the plants at a box's vertices, scenario after scenario; each is compiled
once per process (:data:`PLANT_MEMO`), keyed by the robot's compiled model
and card and the factors' bits, never by object identity. The dynamics is
stateless between calls (each call sets the state it reads), so one object
serves every caller in turn.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from collections.abc import Callable, Mapping
from typing import Any

from .dynamics import RigidBodyDynamics
from .plant import compile_perturbed
from .robots import Robot
from .scenario import model_digest

__all__ = ["PLANT_MEMO", "DigestMemo", "factors_digest", "perturbed_dynamics", "robot_digest"]


class DigestMemo:
    """A per-process least-recently-used memo keyed by a content digest (never by object identity).

    Parameters
    ----------
    size : int
        Most entries kept; the least recently used one is dropped beyond it.
    """

    def __init__(self, size: int) -> None:
        self.size = size
        self._entries: OrderedDict[str, Any] = OrderedDict()

    def get(self, key: str, compute: Callable[[], Any]) -> Any:
        """The entry under ``key``, ``compute()`` (kept) if there is none."""
        if key in self._entries:
            self._entries.move_to_end(key)
            return self._entries[key]
        value = compute()
        self._entries[key] = value
        while len(self._entries) > self.size:
            self._entries.popitem(last=False)
        return value

    def keys(self) -> list[str]:
        """The keys held, least recently used first."""
        return list(self._entries)

    def clear(self) -> None:
        """Drop every entry."""
        self._entries.clear()


#: The compiled plants of :func:`perturbed_dynamics`, by robot digest, factors and friction: a box's vertices
#: are compiled once per process, whatever the duration, rate or weights of the scenarios checked on it
#: (one box's worth: a plant of a six-joint arm holds about half a megabyte).
PLANT_MEMO = DigestMemo(256)


def robot_digest(robot: Robot) -> str:
    """The robot's compiled model and card (:func:`~nlhinf.model.scenario.model_digest`) and its parameters'
    targets (what ``perturb`` scales, also for a card built in memory)."""
    return hashlib.sha256(f"{model_digest(robot)} {robot.parameters!r}".encode()).hexdigest()


def factors_digest(robot: str, factors: Mapping[str, float]) -> str:
    """A plant's key: the robot's digest (:func:`robot_digest`) and the factors, each by its bits."""
    items = ",".join(f"{k}={float(v).hex()}" for k, v in sorted(factors.items()))
    return hashlib.sha256(f"{robot} {items}".encode()).hexdigest()


def perturbed_dynamics(
    robot: Robot, factors: Mapping[str, float], *, viscous_friction: bool = True, digest: str | None = None
) -> RigidBodyDynamics:
    """The rigid-body dynamics of ``robot``'s plant with its parameters scaled by ``factors`` (memoised).

    ``digest`` is :func:`robot_digest` of ``robot`` where the caller has it (it compiles the model).
    """
    key = factors_digest(robot_digest(robot) if digest is None else digest, factors)
    if not viscous_friction:  # the default's keys are those of the memo before it knew the flag
        key += "-no-viscous"
    return PLANT_MEMO.get(
        key, lambda: RigidBodyDynamics(robot, compile_perturbed(robot, factors), viscous_friction=viscous_friction)
    )

"""The perturbed plant: a separately compiled MuJoCo model with drawn parameters.

Each randomised parameter is scaled by an independent factor drawn uniformly
from ``[1 - fraction, 1 + fraction]`` with ``numpy.random.default_rng(seed)``,
in the order of the robot card, and applied to a fresh spec with
:meth:`nlhinf.robots.Robot.perturb` (``mujoco.MjSpec``). The same seed always
gives the same plant, whichever controller drives it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from .robots import Robot
from .scenarios import Scenario

__all__ = ["Plant", "build_plant", "compile_perturbed", "draw_factors"]


def draw_factors(names: tuple[str, ...], fraction: float, seed: int) -> dict[str, float]:
    """Independent uniform factors in ``[1 - fraction, 1 + fraction]`` for ``names``, reproducible per seed."""
    rng = np.random.default_rng(seed)
    draws = rng.uniform(-fraction, fraction, size=len(names))
    return {name: 1.0 + float(x) for name, x in zip(names, draws)}


def _perturbed_spec(robot: Robot, factors: Mapping[str, float], scenario: Scenario | None) -> mujoco.MjSpec:
    spec = robot.spec()
    robot.perturb(spec, factors)
    if scenario is not None:
        scenario.apply_options(spec)
    return spec


def compile_perturbed(robot: Robot, factors: Mapping[str, float], scenario: Scenario | None = None) -> mujoco.MjModel:
    """Compile the robot's spec with its parameters scaled by ``factors``."""
    return _perturbed_spec(robot, factors, scenario).compile()


@dataclass
class Plant:
    """The simulated robot of one run.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        The perturbed plant; never seen by a controller.
    factors : dict of str to float
        Drawn scale factor of each randomised parameter.
    parameters : dict of str to float
        Resulting plant value of every card parameter, by name (units on the card).
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    factors: dict[str, float]
    parameters: dict[str, float]


def build_plant(scenario: Scenario, seed: int) -> Plant:
    """Draw the plant of ``(scenario, seed)`` and compile it with the scenario's physics options."""
    robot = scenario.robot
    factors = draw_factors(scenario.randomised, scenario.fraction, seed)
    spec = _perturbed_spec(robot, factors, scenario)
    model = spec.compile()
    values = {p.name: p.targets[0].get(spec) for p in robot.parameters.values()}
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, robot.home))
    return Plant(model, data, factors, values)

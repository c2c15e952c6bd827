"""``import-robot --bench``: from an imported arm's starter scenario to a bench scenario like the shipped
``arm_*`` ones (every joint moving inside its limits, step torques, the rated payload, the 1 kHz rule's R).

The reference is a smoothed trapezoid from the home pose: each joint moves by up to 0.8 rad towards the side
of its range with more room, kept a tenth of the range inside the limits, in 1.5 s moves with 0.5 s holds
(peak speed amplitude / (move_time (1 - blend)) = 0.71 rad/s at 0.8 rad, below every shipped arm's velocity
limit). Two step torques at a tenth of the torque limits of the second and fourth joints (unknown to the
controllers) push at 1 s and 2 s; the payload (``--payload KG``) is picked up at 3 s, 5 cm beyond the flange.
The source's friction and damping stay in the plant (the card's parameters); R and epsilon are the 1 kHz
sampled-data rule's on this scenario.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import mujoco
import numpy as np

from ..atomic import atomic_write_text
from ..errors import ModelError
from ..model.plant import torque_limits

__all__ = ["bench_amplitudes", "write_bench_scenario"]

#: The largest move of a joint (rad) and the share of its range kept clear of each limit.
MAX_AMPLITUDE, MARGIN = 0.8, 0.1


def bench_amplitudes(home: np.ndarray, ranges: np.ndarray, limited: np.ndarray) -> np.ndarray:
    """Each joint's move (rad, signed): up to ``MAX_AMPLITUDE`` towards the side with more room, ending at
    least ``MARGIN`` of the range inside the limits.

    Parameters
    ----------
    home : (n,) array
        The start pose (rad).
    ranges : (n, 2) array
        The joints' [lower, upper] limits (rad); read only where ``limited``.
    limited : (n,) bool array
        Whether each joint has limits (an unlimited joint moves by ``MAX_AMPLITUDE``).
    """
    margin = MARGIN * (ranges[:, 1] - ranges[:, 0])
    up = np.where(limited, ranges[:, 1] - margin - home, MAX_AMPLITUDE)
    down = np.where(limited, home - ranges[:, 0] - margin, 0.0)
    room = np.maximum(np.maximum(up, down), 0.0)
    size = np.minimum(MAX_AMPLITUDE, room)
    return np.round(np.where(up >= down, size, -size), 3)


def _list(values) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def _disturbances(joints: tuple[str, ...], limits: np.ndarray) -> list[str]:
    """Step torques at a tenth of the second and fourth joints' limits (N m, two significant digits)."""
    lines = []
    for index, start in ((1, 1), (3, 2)):
        if index >= len(joints) or not np.isfinite(limits[index]):
            continue
        torque = float(f"{0.1 * limits[index]:.2g}")
        lines += [
            "",
            "[[disturbances]]           # step torque, unknown to the controllers: a tenth of the joint's limit",
            'kind = "step_torque"',
            f'joint = "{joints[index]}"',
            f"torque = {torque!r}           # N m",
            f"start = {start}                  # s",
        ]
    return lines


def _text(starter: dict, name: str, robot: str, amplitude, limits, joints, payload: float | None) -> str:
    home = starter["reference"]["start"]
    lines = [
        f"# Bench scenario of {robot} (written by `nlhinf import-robot --bench` from its starter scenario).",
        f'name = "{name}"',
        f'description = "{name}: every joint moves, step torques at a tenth of the limits'
        + (f', a {payload:g} kg payload"' if payload else '"'),
        f'robot = "{starter["robot"]}"',
        "duration = 6.0             # s",
        "control_rate = 1000.0      # Hz",
        f"physics_substeps = {starter.get('physics_substeps', 2)}       # RK4 steps per period (nlhinf converge)",
        'integrator = "rk4"',
        "",
        "[reference]                # every joint: rests at home, moves by amplitude, holds, returns, holds",
        'kind = "smoothed_trapezoid"',
        f"start = {_list(home)}   # the home keyframe, rad",
        f"amplitude = {_list(amplitude)}   # rad",
        "move_time = 1.5            # s per move",
        "hold_time = 0.5            # s at each end",
        "blend = 0.25               # fraction of a move spent accelerating (and decelerating)",
        *_disturbances(joints, limits),
    ]
    if payload:
        lines += [
            "",
            "[payload]                  # picked up at the tool while the arm moves; unknown to the controllers",
            'body = "payload"           # the massless carrier at the flange (import-robot)',
            f"mass = {payload!r}              # kg",
            "time = 3.0                 # s",
            "offset = [0.0, 0.0, 0.05]  # m, centre of mass from the flange",
            "size = 0.08                # m, edge of the uniform cube",
        ]
    return "\n".join(lines + _design(starter))


def _design(starter: dict) -> list[str]:
    """The weights, robust term, uncertainty and the rest, after the reference, disturbances and payload."""
    w, unc = starter["weights"], starter["uncertainty"]
    return [
        "",
        "[weights]                  # Table II's Q weights; R and epsilon: the 1 kHz rule on this scenario",
        f"Q1 = {w['Q1']!r}",
        f"Q2 = {w['Q2']!r}",
        f"Q3 = {w['Q3']!r}",
        f"R = {_list(w['R']) if np.ndim(w['R']) else repr(float(w['R']))}",
        "",
        "[robust]",
        f"epsilon = {float(starter['robust']['epsilon'])!r}",
        f"Phi = {starter['robust']['Phi']!r}",
        "",
        "[uncertainty]",
        f"fraction = {unc['fraction']!r}",
        f'parameters = "{unc["parameters"]}"',
        "bound_parameters = [" + ", ".join(f'"{p}"' for p in unc["bound_parameters"]) + "]",
        "",
        "[limits]",
        "max_error = 1.0            # rad",
        "",
        "[stability]",
        'action = "warn"',
        "",
        "[nominal]",
        "viscous_friction = true",
        "",
        "[bench]",
        "seeds = 16",
        "",
    ]


def write_bench_scenario(starter: Path, out: Path, name: str, payload: float | None = None) -> Path:
    """Write the bench scenario ``out`` (named ``name``) from the starter scenario at ``starter``.

    Parameters
    ----------
    starter : Path
        An imported arm's starter scenario (``scenarios/NAME.toml`` of ``import-robot``).
    out : Path
        The file to write (atomically; refused if it exists).
    name : str
        The scenario's name.
    payload : float, optional
        The payload (kg) picked up at 3 s; none if not given.

    Returns
    -------
    Path
        ``out``.
    """
    from .robot_import import rule_design
    from .scenario_files import load_scenario

    if payload is not None and not (math.isfinite(payload) and payload > 0):
        raise ModelError(f"--payload {payload!r}: give a mass in kg above 0")
    if out.exists() or out.is_symlink():
        raise ModelError(f"{out} exists: remove it or give another --name")
    data = tomllib.loads(starter.read_text())
    scenario = load_scenario(starter)
    model = scenario.robot.spec().compile()
    home = np.array(data["reference"]["start"], dtype=float)
    amplitude = bench_amplitudes(home, model.jnt_range, model.jnt_limited.astype(bool))
    actuators = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in scenario.robot.actuators]
    limits = torque_limits(model, actuators)[1]  # as the loop reads the motors, in card order
    text = _text(data, name, scenario.robot.name, amplitude, limits, scenario.robot.joints, payload)
    draft = out.with_name(f".{out.name}.draft")
    try:
        draft.write_text(text)
        R, epsilon = rule_design(draft)
        data["weights"]["R"], data["robust"]["epsilon"] = R, epsilon
        text = _text(data, name, scenario.robot.name, amplitude, limits, scenario.robot.joints, payload)
    finally:
        draft.unlink(missing_ok=True)
    atomic_write_text(out, text)
    return out

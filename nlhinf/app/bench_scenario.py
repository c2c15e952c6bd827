"""``import-robot --bench``: from an imported arm's starter scenario to a bench scenario like the shipped
``arm_*`` ones (every joint moving inside its limits, step torques, the rated payload, the 1 kHz rule's R).

The reference is a smoothed trapezoid from the home pose: each joint moves by up to 0.8 rad towards the side
of its range with more room, kept a tenth of the range inside the limits, in 1.5 s moves with 0.5 s holds
(peak speed amplitude / (move_time (1 - blend)) = 0.71 rad/s at 0.8 rad), longer where a URDF's velocity
limit asks for it (:func:`move_time`; the run then lasts at least one cycle out and back). Two step torques on the
second and fourth joints (unknown to the controllers) push at 1 s and 2 s, each at a tenth of its joint's
limit or at what deflects the nominal loop by ``STEP_DEFLECTION``, whichever is smaller
(:func:`step_torques`); the payload (``--payload KG``) is picked up at 3 s, 5 cm beyond the flange.
The source's friction and damping stay in the plant (the card's parameters); R and epsilon are the 1 kHz
sampled-data rule's on this scenario.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import mujoco
import numpy as np

from ..atomic import atomic_write_text, write_new_text
from ..errors import ModelError
from ..model.plant import torque_limits

__all__ = ["bench_amplitudes", "loop_compliance", "move_time", "payload_cap", "step_torques", "write_bench_scenario"]

#: The largest move of a joint (rad) and the share of its range kept clear of each limit.
MAX_AMPLITUDE, MARGIN = 0.8, 0.1
#: A step torque's share of its joint's limit, and the largest static deflection (rad) it may cause under the
#: nominal loop's proportional stiffness: a twentieth of the bench's ``limits.max_error`` of 1 rad. A tenth of
#: the limit alone pushed the Kinova Gen3's and the KUKA iiwa's soft 1 kHz loops past 1 rad on every run.
STEP_SHARE, STEP_DEFLECTION = 0.1, 0.05
#: A move's duration (s) unless a velocity limit asks for longer, its blend, and the share of a joint's velocity
#: limit its peak speed may reach.
MOVE_TIME, BLEND, VELOCITY_SHARE = 1.5, 0.25, 0.9
#: The payload's centre of mass from the flange's carrier (m) and its cube's edge (m).
PAYLOAD_OFFSET, PAYLOAD_SIZE = (0.0, 0.0, 0.05), 0.08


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
    size = np.floor(size * 1000 + 1e-9) / 1000  # down to the mm-radian: the end stays MARGIN inside
    return np.where(up >= down, size, -size)


def loop_compliance(scenario) -> np.ndarray:
    """Each joint's static compliance under the linear PID's proportional stiffness at home, rad per N m.

    A constant torque ``d`` on joint j deflects the nominal computed-torque loop by ``(M K_P)^-1 d e_j`` before
    the integral removes it (M the nominal inertia at home, K_P the linear PID's proportional block); entry j
    is the largest joint deflection per N m on joint j, shape (n,).
    """
    from ..control.controllers import NLPID, LinearPID
    from ..control.synthesis import synthesize

    nominal = scenario.nominal_model()
    M = nominal.inertias(_home(nominal.model, scenario.robot)[None])[0]
    n = len(M)
    K = synthesize(scenario.weights).gains(M, np.zeros((n, n)))
    assert LinearPID.synthesis_attr == NLPID.synthesis_attr  # its K: the NL PID's at home with C = 0
    return np.abs(np.linalg.inv(M @ K[:, n : 2 * n])).max(axis=0)


def move_time(amplitude: np.ndarray, velocity_limits) -> float:
    """The move's duration (s): ``MOVE_TIME``, or longer (rounded up to 0.1 s) where a joint's peak speed
    ``|a| / (T (1 - BLEND))`` would pass ``VELOCITY_SHARE`` of its velocity limit.

    Parameters
    ----------
    amplitude : (n,) array
        The moves (rad).
    velocity_limits : sequence of float or None
        Each joint's velocity limit (rad/s), None (or an empty sequence) where the source gives none.
    """
    need = [
        abs(float(a)) / (VELOCITY_SHARE * v * (1 - BLEND))
        for a, v in zip(amplitude, velocity_limits or (), strict=False)
        if v is not None
    ]
    longest = max(need, default=0.0)
    return MOVE_TIME if longest <= MOVE_TIME else math.ceil(longest * 10 - 1e-9) / 10


def _home(model: mujoco.MjModel, robot) -> np.ndarray:
    """The robot's home keyframe in ``model`` (rad), a copy."""
    return model.key_qpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, robot.home)].copy()


def payload_cap(scenario, compliance: np.ndarray) -> float:
    """The heaviest payload (kg) whose weight at home deflects the nominal loop by ``STEP_DEFLECTION``.

    The payload's gravity torque is linear in its mass: one kilogram on the carrier ``payload`` at
    ``PAYLOAD_OFFSET`` gives the joint torques g1 (N m per kg, MuJoCo's bias at rest with and without it), and
    the deflection per kilogram is taken joint by joint as ``compliance * |g1|`` (an upper bound of each joint's
    share). Infinite where the weight loads no joint.
    """
    model = scenario.robot.spec().compile()  # a copy of its own: the carrier is loaded below
    data = mujoco.MjData(model)
    data.qpos[:] = _home(model, scenario.robot)
    mujoco.mj_forward(model, data)
    unloaded = data.qfrc_bias.copy()
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "payload")
    if body < 0:
        return math.inf
    model.body_mass[body], model.body_ipos[body] = 1.0, PAYLOAD_OFFSET
    model.body_inertia[body] = PAYLOAD_SIZE**2 / 6.0
    mujoco.mj_setConst(model, mujoco.MjData(model))  # as Plant.attach_payload: re-derives the frame flags too
    mujoco.mj_forward(model, data)
    per_kg = np.abs(data.qfrc_bias - unloaded)[: len(compliance)]
    worst = float(np.max(compliance * per_kg))
    return STEP_DEFLECTION / worst if worst > 0 else math.inf


def step_torques(limits: np.ndarray, compliance: np.ndarray) -> np.ndarray:
    """The step torque of each joint, N m: ``STEP_SHARE`` of its limit or ``STEP_DEFLECTION / compliance``,
    whichever is smaller, rounded down to two significant digits (so neither bound is ever exceeded).

    Parameters
    ----------
    limits : (n,) array
        The torque limits (N m; infinite where a joint has none).
    compliance : (n,) array
        :func:`loop_compliance` (rad per N m).
    """
    return _two_digits_down(np.minimum(STEP_SHARE * limits, STEP_DEFLECTION / compliance))


def _two_digits_down(x):
    """``x`` (> 0) rounded down to two significant digits, elementwise; infinities pass through."""

    def one(v: float) -> float:
        if not math.isfinite(v):
            return v
        scale = 10.0 ** (math.floor(math.log10(v)) - 1)
        return float(f"{math.floor(v / scale * (1 + 1e-12)) * scale:.2g}")

    return one(float(x)) if np.ndim(x) == 0 else np.array([one(float(v)) for v in x])


def _list(values) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def _disturbances(joints: tuple[str, ...], torques: np.ndarray | None) -> list[str]:
    """Step torques on the second and fourth joints (:func:`step_torques`, N m); none before they are sized."""
    lines = []
    for index, start in ((1, 1), (3, 2)):
        if torques is None or index >= len(joints):
            continue
        lines += [
            "",
            "[[disturbances]]           # step torque, unknown to the controllers (import-robot --bench's rule:",
            'kind = "step_torque"       # a tenth of the limit or a 0.05 rad deflection, whichever is smaller)',
            f'joint = "{joints[index]}"',
            f"torque = {float(torques[index])!r}           # N m",
            f"start = {start}                  # s",
        ]
    return lines


def _text(starter: dict, name: str, robot: str, motion: tuple, torques, joints, payload: tuple | None) -> str:
    amplitude, duration = motion  # the moves (rad) and their duration (s, move_time)
    home = starter["reference"]["start"]
    lines = [
        f"# Bench scenario of {robot} (written by `nlhinf import-robot --bench` from its starter scenario).",
        f'name = "{name}"',
        f'description = "{name}: every joint moves, step torques sized by the loop and the limits'
        + (f', a {payload[0]:g} kg payload"' if payload else '"'),
        f'robot = "{starter["robot"]}"',
        f"duration = {float(max(6.0, math.ceil(2 * (duration + 0.5))))!r}             # s",
        "control_rate = 1000.0      # Hz",
        f"physics_substeps = {starter.get('physics_substeps', 2)}       # RK4 steps per period (nlhinf converge)",
        'integrator = "rk4"',
        "",
        "[reference]                # every joint: rests at home, moves by amplitude, holds, returns, holds",
        'kind = "smoothed_trapezoid"',
        f"start = {_list(home)}   # the home keyframe, rad",
        f"amplitude = {_list(amplitude)}   # rad",
        f"move_time = {duration!r}            # s per move"
        + ("" if duration == MOVE_TIME else ", stretched: each joint peaks below 90 % of its velocity limit"),
        "hold_time = 0.5            # s at each end",
        f"blend = {BLEND!r}               # fraction of a move spent accelerating (and decelerating)",
        *_disturbances(joints, torques),
    ]
    if payload:
        mass, rated = payload
        why = "the rated mass" if mass == rated else f"capped from {rated:g} kg: a 0.05 rad deflection at home"
        lines += [
            "",
            "[payload]                  # picked up at the tool while the arm moves; unknown to the controllers",
            'body = "payload"           # the massless carrier at the flange (import-robot)',
            f"mass = {mass!r}              # kg, {why}",
            "time = 3.0                 # s",
            f"offset = {_list(PAYLOAD_OFFSET)}  # m, centre of mass from the flange",
            f"size = {PAYLOAD_SIZE!r}                # m, edge of the uniform cube",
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


def write_bench_scenario(starter: Path, out: Path, name: str, payload: float | None = None, velocity_limits=()) -> Path:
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
        The rated payload (kg) picked up at 3 s, capped by :func:`payload_cap`; none if not given.
    velocity_limits : sequence of float or None, optional
        Each joint's velocity limit (rad/s; :attr:`ImportResult.velocity_limits`): :func:`move_time`.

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
    motion = (amplitude, move_time(amplitude, velocity_limits))
    actuators = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in scenario.robot.actuators]
    limits = torque_limits(model, actuators)[1]  # as the loop reads the motors, in card order
    draft, joints = out.with_name(f".{out.name}.draft"), scenario.robot.joints
    try:
        # R and epsilon depend on the moves (the states the rule checks), the step torques and the payload's
        # cap on R: two drafts
        write_new_text(draft, _text(data, name, scenario.robot.name, motion, None, joints, None))
        R, epsilon = rule_design(draft)
        data["weights"]["R"], data["robust"]["epsilon"] = R, epsilon
        write_new_text(draft, _text(data, name, scenario.robot.name, motion, None, joints, None))
        sized = load_scenario(draft)
        compliance = loop_compliance(sized)
        torques = step_torques(limits, compliance)
        load = None if payload is None else (min(payload, _two_digits_down(payload_cap(sized, compliance))), payload)
        text = _text(data, name, scenario.robot.name, motion, torques, joints, load)
    finally:
        draft.unlink(missing_ok=True)
    atomic_write_text(out, text)
    return out

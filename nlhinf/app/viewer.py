"""Rerun view of recordings: the arm in 3-D and the controllers side by side.

:func:`~nlhinf.sweep.recording.read_recording` (beside its writer) reads one run's MCAP file;
:func:`log_recordings` logs one or more runs of the same (scenario, seed) to
a Rerun recording stream with a blueprint that puts the comparison first:

* ``/world/CONTROLLER/BODY`` and ``/world/reference/BODY`` -- the plant's bodies
  from the MJCF's visual geoms, posed by MuJoCo's forward kinematics of the
  recorded (or reference) joint positions at :data:`POSE_RATE`;
* ``/error/JOINT/CONTROLLER``, ``/position/JOINT/...``, ``/torque/JOINT/...`` --
  per-joint series, one fixed colour per controller
  (:data:`nlhinf.analysis.plots.COLOURS`), torques with their limits;
* ``/events`` (disturbances, the payload pickup) and ``/metadata`` (the run
  description), all on the timeline ``sim_time`` (simulation time).
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ..analysis.plots import COLOURS
from ..errors import ModelError, RecordingError
from ..model.robots import Robot, load_robot
from ..sweep.recording import Recording as Recording  # the reader lives beside its writer
from ..sweep.recording import body_poses
from ..sweep.recording import read_recording as read_recording
from ..table import Table

__all__ = [
    "FIELD_OF_VIEW",
    "LIMIT_NAME",
    "POSE_RATE",
    "ROW_SHARES",
    "Framing",
    "camera_framing",
    "check_recordings",
    "find_runs",
    "log_recordings",
]

#: Rate at which 3-D poses are logged for display, Hz (plots keep every sample).
POSE_RATE = 100.0
_GHOST = (200, 200, 200, 80)
#: The legend name of both torque-limit lines of a tau panel.
LIMIT_NAME = "torque limit"
#: Heights of the view's rows: the 3-D arm, then the error, q and tau panels (each row as tall as the error's).
ROW_SHARES = (3, 2, 2, 2)
#: rad: the narrowest vertical field of view the 3-D camera is framed for (Rerun's default eye is wider).
FIELD_OF_VIEW = np.radians(45.0)
#: Where the eye sits seen from the arm (a unit vector, world frame): in front (-y, where the planar 2-link
#: is seen face on), a little to the side and above, so that a spatial arm's links do not hide each other.
_EYE_DIRECTION = np.array([0.45, -1.0, 0.35]) / np.linalg.norm([0.45, -1.0, 0.35])


#: A scenario's name as a results folder files it (``runs/NAME/``): no path separators, no dots.
_SCENARIO_NAME = re.compile(r"[A-Za-z0-9_-]{1,100}")


def find_runs(results: str | os.PathLike, scenario: str, seed: int) -> list[Path]:
    """The recordings of every controller for (scenario, seed) in a results folder.

    Raises
    ------
    RecordingError
        If ``scenario`` is not a scenario's name (1-100 letters, digits, ``_`` or ``-``: never a path that
        leads out of the folder), or if the folder holds no recording of it for ``seed``.
    """
    if not isinstance(scenario, str) or not _SCENARIO_NAME.fullmatch(scenario):
        raise RecordingError(f"--scenario {scenario!r} is not a scenario name (1-100 letters, digits, _ or -)")
    runs = (Path(results) / "runs").resolve()
    folder = (runs / scenario).resolve()
    if folder.parent != runs:  # a link inside runs/ that leads elsewhere
        raise RecordingError(f"results folder {results}: runs/{scenario} leads outside its runs/ folder")
    if not folder.is_dir():
        raise RecordingError(f"results folder {results} has no recordings of scenario {scenario!r}")
    paths = sorted(folder.glob(f"*-seed{seed:04d}.mcap"))
    if not paths:
        raise RecordingError(f"results folder {results} has no recordings of {scenario} with seed {seed}")
    return paths


def _plant_model(meta: dict) -> mujoco.MjModel:
    from ..model.plant import compile_perturbed

    robot = _recorded_robot(meta)
    try:
        return compile_perturbed(robot, meta.get("plant_factors", {}))
    except (ValueError, OSError) as exc:  # its MJCF, or a file it includes, is gone or changed since the run
        why = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        raise RecordingError(
            f"the recording's robot {robot.name} ({robot.mjcf_path}) does not compile: {why}"
        ) from None


def _recorded_robot(meta: dict) -> Robot:
    """The robot a recording was made with: the card file it names, where that file is still there (a user's
    card may share a shipped robot's name, and the name would draw the shipped one); else the robot of its
    name, if that robot has the recorded joints.

    Raises
    ------
    RecordingError
        The card does not load, or neither the card nor a robot of the recorded name and joints is found.
    """
    card = meta.get("robot_card")
    if isinstance(card, str) and Path(card).is_file():
        return _card_robot(card)
    try:
        robot = load_robot(meta["robot"])
    except (KeyError, ModelError) as exc:
        if isinstance(card, str):
            return _card_robot(card)  # gone: its own line says so
        raise RecordingError(f"recording names no known robot ({exc})") from None
    joints = meta.get("joint_names")
    if isinstance(card, str) and isinstance(joints, list) and tuple(joints) != robot.joints:
        raise RecordingError(
            f"the recording's robot card {card} is gone, and robot {robot.name} has other joints "
            f"({', '.join(robot.joints)}, the recording {', '.join(map(str, joints))})"
        )
    return robot


def _card_robot(card: str) -> Robot:
    """:func:`load_robot` of a recording's card path, its failure a one-line RecordingError."""
    try:
        return load_robot(card)
    except (ModelError, ValueError, OSError) as exc:  # MuJoCo's XML errors are ValueErrors
        why = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        raise RecordingError(f"the recording's robot card {card} does not load: {why}") from None


@dataclass(frozen=True)
class Framing:
    """The 3-D camera of :func:`log_recordings`: a ball that holds the arm in every pose, and the eye on it.

    ``target`` (3,) m is the anchor of the first moving joint, ``radius`` m bounds the distance from it of
    every body origin and every drawn geom in any joint configuration, and ``position`` (3,) m is the eye,
    that far back from ``target`` (in front, to the side, above) where the ball fits a cone of
    :data:`FIELD_OF_VIEW`: at ``radius / sin(FIELD_OF_VIEW / 2)``.
    """

    target: np.ndarray
    radius: float
    position: np.ndarray


def _geom_extent(model: mujoco.MjModel, g: int) -> float:
    """m: the farthest a point of geom ``g`` lies from its centre (capsule, cylinder, sphere, box, other)."""
    size, kind = model.geom_size[g], model.geom_type[g]
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return float(size[0] + size[1])
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return float(size[0])
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return float(np.hypot(size[0], size[1]))
    return float(np.linalg.norm(size))  # a box's corner; any other kind bounded the same way


def camera_framing(model: mujoco.MjModel) -> Framing:
    """The camera that frames the whole arm at its reach (every pose of every joint), for any serial arm.

    A bound, not a fit: a body's distance from the first joint's anchor is at most its parent's plus its
    offset (a hinge's anchor offset a moves the child's origin by up to 2 |a|), so by the triangle
    inequality the ball holds every configuration, not only the poses of one run.
    """
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # qpos0: the fixed bodies' places
    moving = {int(b) for b in model.jnt_bodyid}
    target = data.xanchor[0].copy() if model.njnt else np.zeros(3)
    reach = np.zeros(model.nbody)
    for b in range(1, model.nbody):
        if not _moves_above(model, b, moving):
            reach[b] = np.linalg.norm(data.xpos[b] - target)  # welded to the world: where it is
            continue
        joints = range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b])
        offset = sum(2.0 * np.linalg.norm(model.jnt_pos[j]) for j in joints)
        reach[b] = reach[model.body_parentid[b]] + np.linalg.norm(model.body_pos[b]) + offset
    radius = 0.0
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        if b:
            radius = max(radius, reach[b] + np.linalg.norm(model.geom_pos[g]) + _geom_extent(model, g))
    radius = max(radius, float(reach.max()), 1e-3)
    distance = radius / np.sin(FIELD_OF_VIEW / 2)
    return Framing(target, float(radius), target + distance * _EYE_DIRECTION)


def _moves_above(model: mujoco.MjModel, b: int, moving: set[int]) -> bool:
    """Whether body ``b`` or one of its ancestors carries a joint (so that ``b`` moves with the arm)."""
    while b > 0:
        if b in moving:
            return True
        b = int(model.body_parentid[b])
    return False


def _hex(colour: str, alpha: int = 255) -> tuple[int, int, int, int]:
    c = colour.lstrip("#")
    return (int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16), alpha)


def _log_geoms(rr, model: mujoco.MjModel, root: str, colour) -> None:
    """Static visual geoms of every body under ``root/BODY`` (capsules, cylinders, spheres, boxes)."""
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        body = "world" if b == 0 else model.body(b).name
        if b == 0:
            continue
        path = f"{root}/{body}/{model.geom(g).name or f'geom{g}'}"
        size = model.geom_size[g]
        quat = model.geom_quat[g][[1, 2, 3, 0]]
        rr.log(path, rr.Transform3D(translation=model.geom_pos[g], quaternion=quat), static=True)
        kind = model.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            shape = rr.Capsules3D(
                lengths=[2 * size[1]], radii=[size[0]], translations=[[0, 0, -size[1]]], colors=[colour]
            )
        elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
            shape = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[colour])
        elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            shape = rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=[colour], fill_mode="solid")
        elif kind == mujoco.mjtGeom.mjGEOM_BOX:
            shape = rr.Boxes3D(half_sizes=[size], colors=[colour], fill_mode="solid")
        else:
            continue
        rr.log(path, shape, static=True)


def check_recordings(recordings: list[Recording]) -> mujoco.MjModel:
    """The plant model that :func:`log_recordings` draws, after checking that the recordings overlay one plant.

    Raises
    ------
    RecordingError
        If they were made from different scenario contents (their ``scenario_hash`` differs: the same name
        and seed can be another plant, reference or disturbance), or if the robot no longer compiles.
    """
    hashes: dict[str, Path] = {}
    for r in recordings:
        h = r.meta.get("scenario_hash")
        if isinstance(h, str):  # a recording without one (older nlhinf) cannot be compared
            hashes.setdefault(h, r.path)
    if len(hashes) > 1:
        (a, pa), (b, pb) = list(hashes.items())[:2]
        raise RecordingError(
            f"recordings made from different scenario contents cannot be overlaid: scenario_hash {a} "
            f"({pa.name}) and {b} ({pb.name})"
        )
    return _plant_model(max(recordings, key=lambda r: len(r.t)).meta)


def log_recordings(recordings: list[Recording], *, rr_stream=None, model: mujoco.MjModel | None = None):
    """Log recordings of one (scenario, seed) to a new Rerun recording stream and return it.

    ``model`` is :func:`check_recordings` of ``recordings``, if already computed.
    """
    import rerun as rr

    # the longest recording carries the reference and the events: a diverged run stops early
    first = max(recordings, key=lambda r: len(r.t))
    joints = list(first.meta.get("joint_names") or [f"joint{i}" for i in range(first.q.shape[1])])
    stream = rr_stream or rr.RecordingStream(
        "nlhinf", recording_id=f"{first.meta.get('scenario')}-{first.meta.get('seed')}"
    )
    with stream:
        rr.log("/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)  # MuJoCo's convention
        model = check_recordings(recordings) if model is None else model
        _log_arms(rr, model, first, recordings)
        _log_series(rr, model, first, recordings, joints)
        _log_events(rr, first, recordings)
        rr.log("/metadata", rr.TextDocument(_describe(recordings), media_type="text/markdown"), static=True)
        stream.send_blueprint(_blueprint(joints, camera_framing(model)))
    return stream


def _log_arms(rr, model, first: Recording, recordings: list[Recording]) -> None:
    """The arm of each run, and the reference's as a grey ghost, posed at POSE_RATE in the 3-D view."""
    names = [model.body(i).name for i in range(1, model.nbody)]
    stride = max(1, int(round(1.0 / (POSE_RATE * max(first.t[1] - first.t[0], 1e-9))))) if len(first.t) > 1 else 1
    ghosts = [("reference", first.t, first.q_r, _GHOST)] + [
        (r.controller, r.t, r.q, _hex(COLOURS.get(r.controller, "#444444"))) for r in recordings
    ]
    for label, t_run, q, colour in ghosts:
        root = f"/world/{label}"
        _log_geoms(rr, model, root, colour)
        idx = np.arange(0, len(t_run), stride)
        times = rr.TimeColumn("sim_time", duration=t_run[idx])
        pos, quat = body_poses(model, q[idx])
        quat = quat[..., [1, 2, 3, 0]]  # Rerun wants x, y, z, w
        for b, body in enumerate(names):
            rr.send_columns(
                f"{root}/{body}",
                indexes=[times],
                columns=rr.Transform3D.columns(translation=pos[:, b], quaternion=quat[:, b]),
            )


def _log_series(rr, model, first: Recording, recordings: list[Recording], joints: list[str]) -> None:
    """Per joint: each run's error, position and torque, the reference position and the torque limits."""
    for r in recordings:
        c = r.controller
        colour = _hex(COLOURS.get(c, "#444444"))
        t = rr.TimeColumn("sim_time", duration=r.t)
        label = f"{c} (diverged at {r.diverged_time:.4g} s)" if r.diverged else c
        for j, joint in enumerate(joints):
            for group, values in (("error", r.e[:, j]), ("position", r.q[:, j]), ("torque", r.tau[:, j])):
                path = f"/{group}/{joint}/{c}"
                rr.log(path, rr.SeriesLines(colors=[colour], names=[label]), static=True)
                rr.send_columns(path, indexes=[t], columns=rr.Scalars.columns(scalars=values))
    t0 = rr.TimeColumn("sim_time", duration=first.t)
    for j, joint in enumerate(joints):
        path = f"/position/{joint}/reference"
        rr.log(path, rr.SeriesLines(colors=[_GHOST[:3]], names=["reference"]), static=True)
        rr.send_columns(path, indexes=[t0], columns=rr.Scalars.columns(scalars=first.q_r[:, j]))
    act_limited = model.actuator_ctrllimited.astype(bool)
    for j, joint in enumerate(joints):
        if j < model.nu and act_limited[j]:
            lo, hi = model.actuator_ctrlrange[j]
            for name, value in (("limit+", hi), ("limit-", lo)):
                path = f"/torque/{joint}/{name}"
                # one legend name for both lines: a legend entry fewer, so the four controllers' fit the panel
                rr.log(path, rr.SeriesLines(colors=[(0, 0, 0)], names=[LIMIT_NAME], widths=[0.5]), static=True)
                rr.send_columns(
                    path,
                    indexes=[rr.TimeColumn("sim_time", duration=first.t[[0, -1]])],
                    columns=rr.Scalars.columns(scalars=[value, value]),
                )


def _log_events(rr, first: Recording, recordings: list[Recording]) -> None:
    """Disturbance steps, divergences and the payload pickup as events on the timeline."""
    d = first.tau_dist
    steps = np.flatnonzero(np.any(np.diff(d, axis=0) != 0, axis=1)) + 1
    for k in steps:
        rr.set_time("sim_time", duration=float(first.t[k]))
        rr.log("/events", rr.TextLog(f"disturbance torque now {np.round(d[k], 3).tolist()} N m", level="INFO"))
    for r in recordings:
        if r.diverged:
            rr.set_time("sim_time", duration=float(r.diverged_time))
            rr.log("/events", rr.TextLog(f"{r.controller} diverged: {r.meta.get('diverged_reason')}", level="ERROR"))
    payload = first.meta.get("payload")
    if payload:
        rr.set_time("sim_time", duration=float(payload["time"]))
        rr.log("/events", rr.TextLog(f"payload of {payload['mass']} kg picked up", level="WARN"))


def _blueprint(joints: list[str], framing: Framing):
    """The layout: the arms in 3-D beside the run's description and events, then error, position, torque.

    The q and tau panels list one legend entry more than the error panel (the reference, the torque limit),
    and a legend longer than its panel is cut at the bottom, where the RNL PID (last by name) sits: so those
    rows are as tall as the error row. The camera is ``framing``'s, around the arm's whole reach.
    """
    import rerun.blueprint as rrb

    eye = rrb.EyeControls3D(position=framing.position, look_target=framing.target, eye_up=[0.0, 0.0, 1.0])
    return rrb.Blueprint(
        rrb.Vertical(
            rrb.Horizontal(
                rrb.Spatial3DView(origin="/world", name="arm (reference ghost in grey)", eye_controls=eye),
                rrb.Vertical(rrb.TextDocumentView(origin="/metadata", name="run"), rrb.TextLogView(origin="/events")),
                column_shares=[3, 1],
            ),
            rrb.Horizontal(*[rrb.TimeSeriesView(origin=f"/error/{j}", name=f"error {j} (rad)") for j in joints]),
            rrb.Horizontal(*[rrb.TimeSeriesView(origin=f"/position/{j}", name=f"q {j} (rad)") for j in joints]),
            rrb.Horizontal(*[rrb.TimeSeriesView(origin=f"/torque/{j}", name=f"tau {j} (N m)") for j in joints]),
            row_shares=list(ROW_SHARES),
        ),
        collapse_panels=True,
    )


def _describe(recordings: list[Recording]) -> str:
    m = recordings[0].meta
    lines = [
        f"## {m.get('scenario')} — seed {m.get('seed')}",
        "",
        f"controllers: {', '.join(r.controller for r in recordings)}; control rate {m.get('control_rate_hz')} Hz",
        "",
        *(
            f"**{r.controller} diverged** at t = {r.diverged_time:.4g} s: {r.meta.get('diverged_reason')}"
            for r in recordings
            if r.diverged
        ),
        "",
    ]
    factors = m.get("plant_factors", {})
    rows = tuple((k, str(v), f"{factors.get(k, 1.0):.4f}") for k, v in m.get("plant_parameters", {}).items())
    lines.append(Table(("plant parameter", "value", "factor"), rows).markdown())
    lines += ["", "weights: " + json.dumps({k: v for k, v in m.get("weights", {}).items() if any(map(any, v))})]
    lines += ["", f"epsilon = {m.get('epsilon')}; bounds: {json.dumps(m.get('bounds'))}"]
    lines += ["", f"nlhinf {m.get('version')} at {m.get('git_revision')}"]
    return "\n".join(lines)

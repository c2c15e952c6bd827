"""MCAP recordings of runs, with ROS 2 message definitions (``mcap-ros2-support``).

One file per run, zstd-compressed chunks, readable by the ``mcap`` library,
Rerun (``rerun run.mcap`` or ``rerun mcap convert``), Foxglove and ROS 2
tools. Every control sample (at most 1 kHz: see ``max_rate``) is a message,
stamped with the simulation time (ns from the start of the run):

==================  ==========================  =======================================
topic               type                        content
==================  ==========================  =======================================
/joint_states       sensor_msgs/msg/JointState  measured q, qd; effort = commanded tau
/reference          sensor_msgs/msg/JointState  q_r, qd_r
/tracking_error     sensor_msgs/msg/JointState  position = e = q - q_r, velocity = ed
/disturbance        sensor_msgs/msg/JointState  effort = disturbance torques
/robust_term        std_msgs/msg/Float64        ||Delta v|| (RNL PID only)
/tf                 tf2_msgs/msg/TFMessage      link poses (world frame), every ``tf_every`` samples
==================  ==========================  =======================================

A metadata record ``nlhinf`` holds the run description (scenario,
controller, seed, drawn plant parameters, weights, linear PID gains, bounds,
package version and git revision), each value a JSON string.

The file is written under a unique temporary name, fsynced and renamed when
complete; if writing fails part-way, the temporary file is deleted before the
error propagates, so a file under its final name is always complete.
"""

from __future__ import annotations

import json
import os
import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from mcap_ros2.writer import Writer

from .journal import strict_json
from .plant import compile_perturbed
from .robots import Robot
from .sim import Tape

__all__ = ["METADATA_NAME", "TOPICS", "git_revision", "write_mcap"]

METADATA_NAME = "nlhinf"
TOPICS = ("/joint_states", "/reference", "/tracking_error", "/disturbance", "/robust_term", "/tf")

_SEP = "=" * 80 + "\n"
_TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
_HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
JOINT_STATE = (
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n"
    + _SEP
    + _HEADER
    + _SEP
    + _TIME
)
FLOAT64 = "float64 data\n"
TF_MESSAGE = (
    "geometry_msgs/TransformStamped[] transforms\n"
    + _SEP
    + "MSG: geometry_msgs/TransformStamped\nstd_msgs/Header header\nstring child_frame_id\n"
    "geometry_msgs/Transform transform\n"
    + _SEP
    + _HEADER
    + _SEP
    + _TIME
    + _SEP
    + "MSG: geometry_msgs/Transform\ngeometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n"
    + _SEP
    + "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
    + _SEP
    + "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
)


def git_revision() -> str:
    """The repository's HEAD revision, with ``-dirty`` when tracked files differ from it; ``unknown`` outside git."""
    here = Path(__file__).parent

    def git(*args: str) -> subprocess.CompletedProcess | None:
        try:
            return subprocess.run(["git", *args], capture_output=True, text=True, timeout=5, cwd=here)
        except (OSError, subprocess.SubprocessError):
            return None

    head = git("rev-parse", "HEAD")
    if head is None or head.returncode != 0:
        return "unknown"
    status = git("status", "--porcelain", "--untracked-files=no")
    dirty = status is None or status.returncode != 0 or bool(status.stdout.strip())
    return head.stdout.strip() + ("-dirty" if dirty else "")


def _stamp(ns: int) -> dict[str, Any]:
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def body_poses(model: mujoco.MjModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions (N, B, 3) and quaternions (N, B, 4; MuJoCo's w, x, y, z) of bodies 1..B along ``q`` (N, n)."""
    data = mujoco.MjData(model)
    pos = np.empty((len(q), model.nbody - 1, 3))
    quat = np.empty((len(q), model.nbody - 1, 4))
    for k, qk in enumerate(q):
        data.qpos[: len(qk)] = qk
        mujoco.mj_kinematics(model, data)
        pos[k] = data.xpos[1:]
        quat[k] = data.xquat[1:]
    return pos, quat


def link_poses(robot: Robot, factors: Mapping[str, float], q: np.ndarray) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Body names and :func:`body_poses` along ``q`` on the plant's geometry (the robot scaled by ``factors``)."""
    model = compile_perturbed(robot, factors)
    pos, quat = body_poses(model, q)
    return [model.body(i).name for i in range(1, model.nbody)], pos, quat


def _joint_state(header: dict, names: list[str], pos=(), vel=(), eff=()) -> dict[str, Any]:
    return {
        "header": header,
        "name": names,
        "position": list(map(float, pos)),
        "velocity": list(map(float, vel)),
        "effort": list(map(float, eff)),
    }


def write_mcap(
    path: str | os.PathLike,
    tape: Tape,
    robot: Robot,
    metadata: Mapping[str, Any],
    *,
    tf_every: int = 10,
    max_rate: float = 1000.0,
) -> Path:
    """Write ``tape`` to ``path`` (see module docstring); returns the path.

    Parameters
    ----------
    path : path-like
        Destination ``.mcap`` file; its folder must exist.
    tape : Tape
    robot : Robot
        The tape's robot (for the link poses).
    metadata : mapping
        Run description; values are stored as JSON strings.
    tf_every : int
        Link poses are written every ``tf_every`` recorded samples (0: none).
    max_rate : float
        Highest rate written, Hz: a faster controller's samples are strided
        down to it (the 50 kHz scenario records every 50th sample, i.e. 1 kHz).
        Metrics are always computed from every sample of the tape, not from
        the file.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
    joints = list(tape.joint_names)
    stride = max(1, int(round(tape.control_rate / max_rate)))
    stamps = np.round(tape.t * 1e9).astype(np.int64)
    with tmp.open("wb") as f:
        writer = Writer(f)
        try:
            js = writer.register_msgdef("sensor_msgs/msg/JointState", JOINT_STATE)
            fl = writer.register_msgdef("std_msgs/msg/Float64", FLOAT64)
            tfm = writer.register_msgdef("tf2_msgs/msg/TFMessage", TF_MESSAGE)
            e, ed = tape.e, tape.ed
            robust = tape.controller == "rnlpid"
            for k in range(0, len(stamps), stride):
                ns = int(stamps[k])
                header = {"stamp": _stamp(ns), "frame_id": "world"}
                messages = [
                    ("/joint_states", _joint_state(header, joints, tape.q[k], tape.qd[k], tape.tau[k])),
                    ("/reference", _joint_state(header, joints, tape.q_r[k], tape.qd_r[k])),
                    ("/tracking_error", _joint_state(header, joints, e[k], ed[k])),
                    ("/disturbance", _joint_state(header, joints, eff=tape.tau_dist[k])),
                ]
                for topic, msg in messages:
                    writer.write_message(topic, js, msg, log_time=ns, publish_time=ns, sequence=k)
                if robust:
                    msg = {"data": float(tape.robust[k])}
                    writer.write_message("/robust_term", fl, msg, log_time=ns, publish_time=ns, sequence=k)
            if tf_every and len(tape.t):
                idx = np.arange(0, len(tape.t), tf_every * stride)
                names, pos, quat = link_poses(robot, tape.plant_factors, tape.q[idx])
                for i, k in enumerate(idx.tolist()):
                    ns = int(stamps[k])
                    transforms = [
                        {
                            "header": {"stamp": _stamp(ns), "frame_id": "world"},
                            "child_frame_id": name,
                            "transform": {
                                "translation": dict(zip("xyz", pos[i, b].tolist())),
                                "rotation": dict(zip("wxyz", quat[i, b].tolist())),
                            },
                        }
                        for b, name in enumerate(names)
                    ]
                    writer.write_message("/tf", tfm, {"transforms": transforms}, log_time=ns, publish_time=ns)
            meta = {k: json.dumps(strict_json(v), allow_nan=False) for k, v in metadata.items()}
            meta["status"] = json.dumps("complete")
            writer.add_metadata(METADATA_NAME, meta)
            writer.finish()
            f.flush()
            os.fsync(f.fileno())
        except BaseException:
            # a recording is complete or absent: nothing cut short gets the final name
            f.close()
            tmp.unlink(missing_ok=True)
            raise
    os.replace(tmp, path)
    return path

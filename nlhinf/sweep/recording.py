"""MCAP recordings of runs, with ROS 2 message definitions (``mcap-ros2-support``).

One file per run, zstd-compressed chunks, readable by the ``mcap`` library,
Rerun (``rerun run.mcap`` or ``rerun mcap convert``), Foxglove and ROS 2
tools. Every control sample (at most 1 kHz: see ``max_rate``) is a message,
stamped with the simulation time (ns from the start of the run):

======================  ==========================  =======================================
topic                   type                        content
======================  ==========================  =======================================
/joint_states           sensor_msgs/msg/JointState  the plant's (true) q, qd; effort = commanded tau
/joint_states_measured  sensor_msgs/msg/JointState  q, qd as the controller read them (through the
                                                    sensing realism); only when realism is on
/reference              sensor_msgs/msg/JointState  q_r, qd_r
/tracking_error         sensor_msgs/msg/JointState  position = e = q - q_r, velocity = ed
/disturbance            sensor_msgs/msg/JointState  effort = disturbance torques
/robust_term            std_msgs/msg/Float64        ||Delta v||: controllers with a robust term only
/tf                     tf2_msgs/msg/TFMessage      link poses (world frame), every ``tf_every`` samples
======================  ==========================  =======================================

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
import struct
import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from mcap.well_known import SchemaEncoding
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from .._version import __version__
from ..atomic import atomic_write
from ..control.controllers import CONTROLLERS
from ..loop.sim import Tape
from ..model.plant import compile_perturbed
from ..model.robots import Robot
from .journal import strict_json

__all__ = ["METADATA_NAME", "TOPICS", "git_revision", "write_mcap"]

METADATA_NAME = "nlhinf"
TOPICS = (
    "/joint_states",
    "/joint_states_measured",
    "/reference",
    "/tracking_error",
    "/disturbance",
    "/robust_term",
    "/tf",
)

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


class _CDRLayout:
    """A ROS 2 message whose every instance on a topic has the same byte layout: a CDR template plus slots.

    Little-endian CDR (encapsulation ``00 01 00 00``), aligned from the end of
    the encapsulation header as ROS 2 serialises. Strings and sequence lengths
    are fixed by the template; the slots are where each message's stamp and
    doubles go, so a topic's messages are encoded as one numpy array instead of
    one Python object each (the generic encoder costs more than a run).
    """

    def __init__(self) -> None:
        self.buf = bytearray()
        self.stamps: list[int] = []
        self.slots: dict[str, tuple[int, int]] = {}  # name -> (offset, count of float64)

    def _align(self, a: int) -> None:
        self.buf += b"\0" * ((-len(self.buf)) % a)

    def u32(self, value: int) -> None:
        self._align(4)
        self.buf += struct.pack("<I", value)

    def string(self, text: str) -> None:
        data = text.encode() + b"\0"
        self.u32(len(data))
        self.buf += data

    def stamp(self) -> None:
        self._align(4)
        self.stamps.append(len(self.buf))
        self.buf += b"\0" * 8

    def doubles(self, name: str, count: int, *, sequence: bool) -> None:
        if sequence:
            self.u32(count)
        if count:
            self._align(8)
        self.slots[name] = (len(self.buf), count)
        self.buf += b"\0" * (8 * count)

    def encode(self, stamps: np.ndarray | None, values: Mapping[str, np.ndarray]) -> np.ndarray:
        """Every message at once: ``(M, 4 + len)`` bytes for M stamps (ns) and ``values[slot]`` of shape (M, count)."""
        m = len(next(iter(values.values()))) if stamps is None else len(stamps)
        body = np.tile(np.frombuffer(bytes(self.buf), dtype=np.uint8), (m, 1))
        if stamps is not None:
            sec = (stamps // 1_000_000_000).astype("<i4").view(np.uint8).reshape(m, 4)
            nsec = (stamps % 1_000_000_000).astype("<u4").view(np.uint8).reshape(m, 4)
            for off in self.stamps:
                body[:, off : off + 4] = sec
                body[:, off + 4 : off + 8] = nsec
        for name, (off, count) in self.slots.items():
            if count:
                data = np.ascontiguousarray(values[name], dtype="<f8").reshape(m, count)
                body[:, off : off + 8 * count] = data.view(np.uint8).reshape(m, 8 * count)
        header = np.tile(np.frombuffer(b"\x00\x01\x00\x00", dtype=np.uint8), (m, 1))
        return np.concatenate([header, body], axis=1)


def _joint_state_layout(joints: list[str], npos: int, nvel: int, neff: int) -> _CDRLayout:
    c = _CDRLayout()
    c.stamp()  # header.stamp
    c.string("world")  # header.frame_id
    c.u32(len(joints))
    for name in joints:
        c.string(name)
    c.doubles("position", npos, sequence=True)
    c.doubles("velocity", nvel, sequence=True)
    c.doubles("effort", neff, sequence=True)
    return c


def _float64_layout() -> _CDRLayout:
    c = _CDRLayout()
    c.doubles("data", 1, sequence=False)
    return c


def _tf_layout(bodies: list[str]) -> _CDRLayout:
    c = _CDRLayout()
    c.u32(len(bodies))
    for b, name in enumerate(bodies):
        c.stamp()
        c.string("world")
        c.string(name)
        c.doubles(f"pose{b}", 7, sequence=False)  # translation x, y, z; rotation x, y, z, w
    return c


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
    stride = max(1, int(round(tape.control_rate / max_rate)))
    rows = np.arange(0, len(tape.t), stride)
    stamps = np.round(tape.t * 1e9).astype(np.int64)[rows]
    # a recording is complete or absent: nothing cut short gets the final name
    with atomic_write(path, "wb") as f:
        writer = McapWriter(f, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library=f"nlhinf {__version__}")
        encoded = _encode_series(writer, tape, rows, stamps)
        # messages in time order, the topics of one sample together (as a live recorder writes them)
        for i, k in enumerate(rows.tolist()):
            ns = int(stamps[i])
            for channel, records in encoded.values():
                writer.add_message(channel, log_time=ns, data=records[i].tobytes(), publish_time=ns, sequence=k)
        if tf_every and len(tape.t):
            _write_poses(writer, tape, robot, np.arange(0, len(tape.t), tf_every * stride))
        meta = {k: json.dumps(strict_json(v), allow_nan=False) for k, v in metadata.items()}
        meta["status"] = json.dumps("complete")
        writer.add_metadata(METADATA_NAME, meta)
        writer.finish()
    return path


def _encode_series(writer: McapWriter, tape: Tape, rows: np.ndarray, stamps: np.ndarray) -> dict:
    """Register the per-sample topics and CDR-encode every recorded sample of each at once:
    topic -> (channel id, records (one per sample))."""
    js = writer.register_schema("sensor_msgs/msg/JointState", SchemaEncoding.ROS2, JOINT_STATE.encode())
    joints = list(tape.joint_names)
    n = len(joints)
    series = [  # (topic, position, velocity, effort): every message of a topic has the same layout
        ("/joint_states", tape.q, tape.qd, tape.tau),
        ("/reference", tape.q_r, tape.qd_r, None),
        ("/tracking_error", tape.e, tape.ed, None),
        ("/disturbance", None, None, tape.tau_dist),
    ]
    if tape.q_meas is not None:  # with sensing realism the controller reads another state than the plant's
        series.insert(1, ("/joint_states_measured", tape.q_meas, tape.qd_meas, None))
    encoded = {}
    for topic, pos, vel, eff in series:
        layout = _joint_state_layout(joints, *(n if a is not None else 0 for a in (pos, vel, eff)))
        values = {k: a[rows] for k, a in (("position", pos), ("velocity", vel), ("effort", eff)) if a is not None}
        encoded[topic] = (writer.register_channel(topic, "cdr", js), layout.encode(stamps, values))
    # the controller's class says whether its robust_norm means something (a plugin's as well as the RNL PID's)
    if getattr(CONTROLLERS.get(tape.controller), "robust_term", False):
        fl = writer.register_schema("std_msgs/msg/Float64", SchemaEncoding.ROS2, FLOAT64.encode())
        encoded["/robust_term"] = (
            writer.register_channel("/robust_term", "cdr", fl),
            _float64_layout().encode(None, {"data": tape.robust[rows, None]}),
        )
    return encoded


def _write_poses(writer: McapWriter, tape: Tape, robot: Robot, idx: np.ndarray) -> None:
    """The links' world poses at the samples ``idx``, as ``/tf`` messages (tf2_msgs/TFMessage)."""
    tfm = writer.register_schema("tf2_msgs/msg/TFMessage", SchemaEncoding.ROS2, TF_MESSAGE.encode())
    names, pos, quat = link_poses(robot, tape.plant_factors, tape.q[idx])
    layout = _tf_layout(names)
    tf_stamps = np.round(tape.t[idx] * 1e9).astype(np.int64)
    # geometry_msgs/Quaternion is x, y, z, w; MuJoCo's is w, x, y, z
    pose = np.concatenate([pos, quat[..., [1, 2, 3, 0]]], axis=2)  # (T, B, 7)
    records = layout.encode(tf_stamps, {f"pose{b}": pose[:, b] for b in range(len(names))})
    channel = writer.register_channel("/tf", "cdr", tfm)
    for i, ns in enumerate(tf_stamps.tolist()):
        writer.add_message(channel, log_time=ns, data=records[i].tobytes(), publish_time=ns)

"""MCAP recordings of runs, with ROS 2 message definitions (``mcap-ros2-support``).

:func:`write_mcap` writes one file per run, in zstd-compressed chunks by default
(:data:`COMPRESSIONS`), readable by the ``mcap`` library, rosbags, Rerun, Foxglove
and ROS 2 tools. Every recorded control sample (at most ``max_rate``) is a message
on each of :data:`TOPICS`, stamped with the simulation time, in time order; a
metadata record :data:`METADATA_NAME` describes the run. The format, topic by
topic (types, fields, which topics a run has), is specified in ``docs/runner.md``
(the recording format). The chunks, indexes and summary are laid out as
``mcap``'s own writer lays them out, but built from whole arrays: a few numpy
operations per topic instead of Python calls per message. A file is written
under a temporary name, fsynced and renamed when complete, and deleted if
writing fails part-way: a file under its final name is always complete.
:func:`read_recording`, the reader, reads one back as a :class:`Recording`.
"""

from __future__ import annotations

import json
import os
import struct
import subprocess
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import mujoco
import numpy as np
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.well_known import SchemaEncoding

from .._version import __version__
from ..atomic import atomic_write
from ..codec import strict_json
from ..control.registry import CONTROLLERS
from ..errors import EmptyRecording, RecordingError
from ..loop.parts import Tape
from ..model.plant import compile_perturbed
from ..model.robots import Robot

__all__ = [
    "COMPRESSIONS",
    "DEFAULT_COMPRESSION",
    "METADATA_NAME",
    "TOPICS",
    "Recording",
    "git_revision",
    "read_recording",
    "write_mcap",
]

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
    # the views once: MjData makes a new array object at each attribute access, most of a pose's cost
    qpos, xpos, xquat, n = data.qpos[: q.shape[1]], data.xpos[1:], data.xquat[1:], len(q)
    for k in range(n):
        qpos[:] = q[k]
        mujoco.mj_kinematics(model, data)
        pos[k] = xpos
        quat[k] = xquat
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

    def columns(self, at: int, stamped: bool) -> list[tuple[int, Any, str]]:
        """The slots as fields of a record whose message body starts at byte ``at``: (offset, format, source),
        source ``"sec"`` or ``"nsec"`` for a stamp's halves (when ``stamped``), else the slot's name."""
        out = []
        for off in self.stamps if stamped else ():
            out += [(at + off, "<i4", "sec"), (at + off + 4, "<u4", "nsec")]
        return out + [(at + off, ("<f8", (n,)), name) for name, (off, n) in self.slots.items() if n]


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


#: The chunk compressions offered, as MCAP names them ("none": uncompressed chunks).
COMPRESSIONS = ("zstd", "lz4", "none")
#: The default, by measurement (``benchmarks/recording_cost.py --compare``): zstd at level 1 is within 1 % of
#: level 3's size (the mcap writer's level) at half its compression time; lz4 and zstd's negative levels save
#: a few tenths of a microsecond per period more, for files 8 to 20 % larger.
DEFAULT_COMPRESSION = "zstd"
ZSTD_LEVEL = 1
#: Uncompressed bytes after which a chunk is closed (the mcap writer's rule and default).
CHUNK_SIZE = 1024 * 1024
_MAGIC = b"\x89MCAP0\r\n"


class _McapFile:
    """An indexed, chunked MCAP file written from whole arrays of message records.

    It lays out what ``mcap.writer.Writer`` writes for the same calls (schemas
    and channels registered first, messages added in file order, then one
    metadata record; the chunk indexes, message indexes, statistics and
    summary offsets of ``IndexType.ALL``), byte for byte at the same
    compression level, but builds the chunks and their message indexes with
    numpy instead of a few Python calls per message.
    """

    def __init__(self, compression: str) -> None:
        self.compression = compression
        self.chunk_size = CHUNK_SIZE
        self.registered: list[Schema | Channel] = []  # in call order: the first chunk opens with them
        self.schemas: list[Schema] = []
        self.channels: list[Channel] = []

    def schema(self, name: str, text: str) -> int:
        schema = Schema(id=len(self.schemas) + 1, name=name, encoding=SchemaEncoding.ROS2, data=text.encode())
        self.schemas.append(schema)
        self.registered.append(schema)
        return schema.id

    def channel(self, topic: str, schema_id: int) -> int:
        channel = Channel(
            id=len(self.channels) + 1, topic=topic, message_encoding="cdr", schema_id=schema_id, metadata={}
        )
        self.channels.append(channel)
        self.registered.append(channel)
        return channel.id

    def _compress(self, data: bytes) -> tuple[str, bytes]:
        if self.compression == "zstd":
            return "zstd", zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(data)
        if self.compression == "lz4":
            import lz4.frame  # only where chosen

            return "lz4", lz4.frame.compress(data)
        return "", data

    def _bounds(self, stream: _Stream, prefix: int) -> list[tuple[int, int, bool]]:
        """Messages [a, b) of each chunk, and whether it is full: closed after the first message that takes it
        past ``chunk_size`` (the first chunk counts the ``prefix`` bytes of the schemas and channels)."""
        ends = prefix + np.cumsum(stream.size)
        bounds, a, base = [], 0, 0
        while a < len(ends):
            b = min(int(np.searchsorted(ends, base + self.chunk_size, side="right")) + 1, len(ends))
            bounds.append((a, b, int(ends[b - 1]) - base > self.chunk_size))
            a, base = b, int(ends[b - 1])
        return bounds

    def _chunk(self, out: _Output, stream: _Stream, starts: np.ndarray, a: int, b: int, prefix: bytes) -> ChunkIndex:
        """Write messages [a, b) as a chunk (``prefix``: records before them) and their message indexes."""
        lo, hi = int(starts[a]), int(starts[b - 1] + stream.size[b - 1])
        data = prefix + stream.data[lo:hi].tobytes()
        compression, packed = self._compress(data)
        log = stream.log_time[a:b]
        chunk = Chunk(
            compression=compression,
            data=packed,
            message_end_time=int(log.max()),
            message_start_time=int(log.min()),
            uncompressed_crc=zlib.crc32(data),
            uncompressed_size=len(data),
        )
        start = out.offset
        out.record(chunk)
        index = ChunkIndex(
            message_start_time=chunk.message_start_time,
            message_end_time=chunk.message_end_time,
            chunk_start_offset=start,
            chunk_length=out.offset - start,
            message_index_offsets={},
            message_index_length=0,
            compression=compression,
            compressed_size=len(packed),
            uncompressed_size=len(data),
        )
        channel, offset, first = stream.channel[a:b], starts[a:b] - lo + len(prefix), out.offset
        held = [
            (mine[0], c, mine) for c in range(1, len(self.channels) + 1) if len(mine := np.flatnonzero(channel == c))
        ]
        for _, c, mine in sorted(held):  # each channel's index, in the order the chunk first holds them
            entries = np.empty((len(mine), 2), dtype="<u8")
            entries[:, 0], entries[:, 1] = log[mine], offset[mine]
            index.message_index_offsets[c] = out.offset
            head = struct.pack("<BQHI", Opcode.MESSAGE_INDEX, 6 + entries.nbytes, c, entries.nbytes)
            out.write(head + entries.tobytes())
        index.message_index_length = out.offset - first
        return index

    def write(self, f: IO[bytes], stream: _Stream, metadata: Mapping[str, Mapping[str, str]]) -> None:
        """The whole file: header, chunks of ``stream``, one metadata record per item of ``metadata``, summary."""
        out = _Output(f)
        out.write(_MAGIC)
        out.record(Header(profile="ros2", library=f"nlhinf {__version__}"))
        builder = RecordBuilder()
        for record in self.registered:
            record.write(builder)
        prefix = builder.end()
        starts = np.cumsum(stream.size) - stream.size
        bounds = self._bounds(stream, len(prefix))
        chunks, meta_index = [], []
        for i, (a, b, full) in enumerate(bounds):
            if full:  # a chunk not full is still open when the metadata comes, and written after it
                chunks.append(self._chunk(out, stream, starts, a, b, prefix if i == 0 else b""))
        for name, data in metadata.items():
            start = out.offset
            out.record(Metadata(name=name, metadata=dict(data)))
            meta_index.append(MetadataIndex(offset=start, length=out.offset - start, name=name))
        if bounds and not bounds[-1][2]:
            a, b, _ = bounds[-1]
            chunks.append(self._chunk(out, stream, starts, a, b, prefix if len(bounds) == 1 else b""))
        out.record(DataEnd(data_section_crc=0))
        self._summary(out, stream, chunks, meta_index)

    def _summary(self, out: _Output, stream: _Stream, chunks: list[ChunkIndex], meta: list[MetadataIndex]) -> None:
        """Schemas, channels, statistics and indexes again at the end, their offsets, the footer, the magic."""
        ids, seen = np.unique(stream.channel, return_index=True)
        counts = np.bincount(stream.channel, minlength=len(self.channels) + 1) if len(stream.channel) else []
        stats = Statistics(
            attachment_count=0,
            channel_count=len(self.channels),
            channel_message_counts={c: int(counts[c]) for c in ids[np.argsort(seen)].tolist()},
            chunk_count=len(chunks),
            message_count=len(stream.channel),
            message_end_time=int(stream.log_time.max()) if len(stream.log_time) else 0,
            message_start_time=int(stream.log_time.min()) if len(stream.log_time) else 0,
            metadata_count=len(meta),
            schema_count=len(self.schemas),
        )
        start, builder, offsets = out.offset, RecordBuilder(), []
        groups = [
            (Opcode.SCHEMA, self.schemas),
            (Opcode.CHANNEL, self.channels),
            (Opcode.STATISTICS, [stats]),
            (Opcode.CHUNK_INDEX, chunks),
            (Opcode.ATTACHMENT_INDEX, []),
            (Opcode.METADATA_INDEX, meta),
        ]
        for opcode, records in groups:
            group = builder.count
            for record in records:
                record.write(builder)
            offsets.append(
                SummaryOffset(group_opcode=opcode, group_start=start + group, group_length=builder.count - group)
            )
        offset_start = start + builder.count
        for record in offsets:
            record.write(builder)
        summary = builder.end()
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, start, offset_start), zlib.crc32(summary))
        out.write(summary)
        out.record(Footer(summary_start=start, summary_offset_start=offset_start, summary_crc=crc))
        out.write(_MAGIC)


class _Output:
    """A binary file and the offset written so far (the file object's ``tell`` is not needed)."""

    def __init__(self, f: IO[bytes]) -> None:
        self.f, self.offset = f, 0

    def write(self, data: bytes) -> None:
        self.f.write(data)
        self.offset += len(data)

    def record(self, record: McapRecord) -> None:
        builder = RecordBuilder()
        record.write(builder)
        self.write(builder.end())


def write_mcap(
    path: str | os.PathLike,
    tape: Tape,
    robot: Robot,
    metadata: Mapping[str, Any],
    *,
    tf_every: int = 10,
    max_rate: float = 1000.0,
    compression: str = DEFAULT_COMPRESSION,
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
    compression : {"zstd", "lz4", "none"}
        The chunks' compression (:data:`COMPRESSIONS`); the messages are the
        same whichever is chosen.
    """
    if compression not in COMPRESSIONS:
        raise ValueError(f"compression must be one of {', '.join(COMPRESSIONS)}, not {compression!r}")
    path = Path(path)
    # the least stride that brings the rate to max_rate or below (the nearest wrote 1.4 kHz unstrided)
    stride = max(1, int(np.ceil(tape.control_rate / max_rate)))
    rows = np.arange(0, len(tape.t), stride)
    stamps = np.round(tape.t * 1e9).astype(np.int64)[rows]
    mcap = _McapFile(compression)
    series = _encode_series(mcap, tape, stride, stamps)
    poses = None
    if tf_every and len(tape.t):
        poses = _encode_poses(mcap, tape, robot, np.arange(0, len(tape.t), tf_every * stride))
    # messages in time order, the topics of one sample together (as a live recorder writes them),
    # a sample's link poses after its joint states
    stream = _interleave([series, poses] if poses is not None else [series], tf_every)
    meta = {k: json.dumps(strict_json(v), allow_nan=False) for k, v in metadata.items()}
    meta["status"] = json.dumps("complete")
    # a recording is complete or absent: nothing cut short gets the final name
    with atomic_write(path, "wb") as f:
        mcap.write(f, stream, {METADATA_NAME: meta})
    return path


def _encode_series(mcap: _McapFile, tape: Tape, stride: int, stamps: np.ndarray) -> _Messages:
    """Register the per-sample topics and encode the message of every ``stride``-th sample on each at once."""
    js = mcap.schema("sensor_msgs/msg/JointState", JOINT_STATE)
    take = slice(0, len(tape.t), stride)  # the recorded rows as views: no copies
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
    parts = []
    for topic, pos, vel, eff in series:
        layout = _joint_state_layout(joints, *(n if a is not None else 0 for a in (pos, vel, eff)))
        values = {k: a[take] for k, a in (("position", pos), ("velocity", vel), ("effort", eff)) if a is not None}
        parts.append((mcap.channel(topic, js), layout, values, True))
    # the controller's class says whether its robust_norm means something (a plugin's as well as the RNL PID's)
    if getattr(CONTROLLERS.get(tape.controller), "robust_term", False):
        fl = mcap.schema("std_msgs/msg/Float64", FLOAT64)
        parts.append((mcap.channel("/robust_term", fl), _float64_layout(), {"data": tape.robust[take, None]}, False))
    return _message_block(stamps, parts, sequence=np.arange(0, len(tape.t), stride))


def _encode_poses(mcap: _McapFile, tape: Tape, robot: Robot, idx: np.ndarray) -> _Messages:
    """The links' world poses at the samples ``idx``, as ``/tf`` messages (tf2_msgs/TFMessage)."""
    tfm = mcap.schema("tf2_msgs/msg/TFMessage", TF_MESSAGE)
    names, pos, quat = link_poses(robot, tape.plant_factors, tape.q[idx])
    tf_stamps = np.round(tape.t[idx] * 1e9).astype(np.int64)
    # geometry_msgs/Quaternion is x, y, z, w; MuJoCo's is w, x, y, z
    pose = np.concatenate([pos, quat[..., [1, 2, 3, 0]]], axis=2)  # (T, B, 7)
    values = {f"pose{b}": pose[:, b] for b in range(len(names))}
    return _message_block(tf_stamps, [(mcap.channel("/tf", tfm), _tf_layout(names), values, True)], sequence=None)


#: The CDR encapsulation header of every message: little-endian plain CDR.
_CDR_LE = b"\x00\x01\x00\x00"
#: An MCAP Message record's fields before its data (opcode, record length, channel, sequence, log and
#: publish time), packed as the format lays them out: 31 bytes.
_MESSAGE_HEAD = np.dtype(
    [("opcode", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"), ("log", "<u8"), ("publish", "<u8")]
)


@dataclass
class _Messages:
    """The Message records of k channels at M instants: row i holds instant i's records in channel order."""

    records: np.ndarray  # (M, W) uint8, W = sum of sizes
    channels: np.ndarray  # (k,) channel ids
    sizes: np.ndarray  # (k,) bytes of one record of each channel
    log_time: np.ndarray  # (M,) ns


def _message_block(stamps: np.ndarray, parts: list, sequence: np.ndarray | None) -> _Messages:
    """Message records of ``parts`` (channel, layout, values, stamped) at ``stamps`` (M,) ns, all at once.

    ``stamped``: the layout's header stamps are the log time; ``sequence``: (M,) or None (0). One row of
    every constant byte (record headers, encapsulation, strings, lengths), copied to all M rows, then each
    varying field written as a column of a structured view of the rows: a few numpy copies per topic.
    """
    m = len(stamps)
    template, fields, values = bytearray(), [], {}
    values["sec"] = stamps // 1_000_000_000
    values["nsec"] = stamps % 1_000_000_000
    sizes, channels = [], []
    for j, (channel, layout, data, stamped) in enumerate(parts):
        col = len(template)
        size = _MESSAGE_HEAD.itemsize + 4 + len(layout.buf)
        template += struct.pack("<BQHIQQ", Opcode.MESSAGE, size - 9, channel, 0, 0, 0) + _CDR_LE + layout.buf
        fields += [(f"{j}/log", col + 15, "<u8"), (f"{j}/publish", col + 23, "<u8")]
        values[f"{j}/log"] = values[f"{j}/publish"] = stamps
        if sequence is not None:
            fields.append((f"{j}/sequence", col + 11, "<u4"))
            values[f"{j}/sequence"] = sequence
        for off, fmt, source in layout.columns(col + _MESSAGE_HEAD.itemsize + 4, stamped):
            fields.append((f"{j}/{off}", off, fmt))
            values[f"{j}/{off}"] = values[source] if source in ("sec", "nsec") else data[source]
        sizes.append(size)
        channels.append(channel)
    names, offsets, formats = zip(*fields) if fields else ((), (), ())
    dtype = np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": len(template)})
    rows = np.empty(m, dtype=dtype)
    records = rows.view(np.uint8).reshape(m, len(template))
    records[:] = np.frombuffer(bytes(template), dtype=np.uint8)
    for name in names:
        rows[name] = values[name]
    return _Messages(records, np.array(channels, dtype=np.int64), np.array(sizes, dtype=np.int64), stamps)


def _weave(a: np.ndarray, b: np.ndarray, every: int) -> np.ndarray:
    """Rows of ``a`` (M, X) with row j of ``b`` (ceil(M / every), Y) after row ``j * every`` of ``a``, flattened."""
    m = len(a)
    full = m // every
    woven = np.zeros(0, dtype=a.dtype)
    if full:
        head = a[: full * every].reshape(full, every, -1)
        woven = np.concatenate([head[:, 0], b[:full], head[:, 1:].reshape(full, -1)], axis=1).ravel()
    if m > full * every:  # a last, shorter block
        rest = a[full * every :]
        woven = np.concatenate([woven, rest[0], b[full], rest[1:].ravel()])
    return woven


@dataclass
class _Stream:
    """Every message record of a file in file order (``data``), and each message's channel, log time and size."""

    data: np.ndarray  # (B,) uint8
    channel: np.ndarray  # (K,)
    log_time: np.ndarray  # (K,) ns
    size: np.ndarray  # (K,) bytes


def _interleave(blocks: list[_Messages], every: int) -> _Stream:
    """One block per sample, or a second (the poses) after every ``every``-th sample of the first."""
    a = blocks[0]
    m, k = len(a.log_time), len(a.channels)
    cols = (np.tile(a.channels, (m, 1)), np.repeat(a.log_time[:, None], k, axis=1), np.tile(a.sizes, (m, 1)))
    if len(blocks) == 1:
        return _Stream(a.records.ravel(), *(c.ravel() for c in cols))
    b = blocks[1]
    t = len(b.log_time)
    other = (np.tile(b.channels, (t, 1)), b.log_time[:, None], np.tile(b.sizes, (t, 1)))
    return _Stream(_weave(a.records, b.records, every), *(_weave(x, y, every) for x, y in zip(cols, other)))


@dataclass
class Recording:
    """One run read back from its MCAP file (arrays (N,) or (N, n))."""

    path: Path
    meta: dict
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    q_r: np.ndarray
    e: np.ndarray
    tau_dist: np.ndarray

    @property
    def controller(self) -> str:
        return self.meta["controller"]

    @property
    def diverged(self) -> bool:
        return bool(self.meta.get("diverged"))

    @property
    def diverged_time(self) -> float:
        """s: the end of the recording for a diverged run (where it was stopped)."""
        t = self.meta.get("diverged_time")
        return float(t) if isinstance(t, (int, float)) else float(self.t[-1]) if len(self.t) else 0.0


def read_recording(path: str | os.PathLike) -> Recording:
    """Read an nlhinf MCAP recording.

    Raises
    ------
    RecordingError
        If the file is missing, is not MCAP, or was not written by nlhinf.
    """
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    path = Path(path)
    series: dict[str, list] = {"/joint_states": [], "/reference": [], "/tracking_error": [], "/disturbance": []}
    try:
        with path.open("rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            meta_raw = {m.name: m.metadata for m in reader.iter_metadata()}
            if "nlhinf" not in meta_raw:
                raise RecordingError(f"{path} is an MCAP file but not an nlhinf recording (no 'nlhinf' metadata)")
            for _, channel, message, decoded in reader.iter_decoded_messages(topics=list(series)):
                series[channel.topic].append((message.log_time, decoded))
    except FileNotFoundError:
        raise RecordingError(f"recording {path} not found") from None
    except IsADirectoryError:
        raise RecordingError(f"{path} is a directory: give a scenario and a seed to view a results folder") from None
    except PermissionError:
        raise RecordingError(f"recording {path} cannot be read (permission denied)") from None
    except RecordingError:
        raise
    except Exception as exc:  # a truncated or foreign file can fail anywhere in the reader and its decoders
        raise RecordingError(f"{path} is not a readable MCAP file ({type(exc).__name__})") from None
    try:
        meta = {k: json.loads(v) for k, v in meta_raw["nlhinf"].items()}
    except (json.JSONDecodeError, TypeError):
        raise RecordingError(f"{path}: its 'nlhinf' metadata is not JSON") from None
    for key, kind in (("controller", str), ("robot", str), ("joint_names", list)):
        if not isinstance(meta.get(key), kind):
            raise RecordingError(f"{path}: its 'nlhinf' metadata lacks a valid {key!r}")
    js = series["/joint_states"]
    if not js:
        if meta.get("diverged"):
            why = f"its run diverged at t = {meta.get('diverged_time', 0.0)} s: {meta.get('diverged_reason')}"
            raise EmptyRecording(path, why, meta)
        raise RecordingError(f"{path} holds no joint states")
    lengths = {len(series[t]) for t in ("/joint_states", "/reference", "/tracking_error", "/disturbance")}
    if len(lengths) != 1:
        raise RecordingError(f"{path}: its topics hold different numbers of samples {sorted(lengths)}")

    def arr(topic, field):
        return np.array([getattr(m, field) for _, m in series[topic]], dtype=float)

    return Recording(
        path=path,
        meta=meta,
        t=np.array([ns for ns, _ in js], dtype=float) * 1e-9,
        q=arr("/joint_states", "position"),
        qd=arr("/joint_states", "velocity"),
        tau=arr("/joint_states", "effort"),
        q_r=arr("/reference", "position"),
        e=arr("/tracking_error", "position"),
        tau_dist=arr("/disturbance", "effort"),
    )

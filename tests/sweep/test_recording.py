"""nlhinf.sweep.recording: MCAP files read back exactly, Rerun converts them, failures leave valid files."""

import dataclasses
import hashlib
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from nlhinf.loop.metrics import compute_metrics
from nlhinf.loop.sim import simulate
from nlhinf.sweep import recording
from nlhinf.sweep.recording import METADATA_NAME, write_mcap


@pytest.fixture(scope="module")
def tape(two_link, two_link_design):
    sc = two_link.replace(timing=dict(duration=1.0))
    return simulate(scenario=sc, controller="rnlpid", seed=2, design=two_link_design)


@pytest.fixture(scope="module")
def mcap_file(tape, two_link, tmp_path_factory):
    path = tmp_path_factory.mktemp("rec") / "run.mcap"
    write_mcap(
        path, tape, two_link.robot, {"scenario": "two_link", "seed": 2, "plant_parameters": tape.plant_parameters}
    )
    return path


#: The rerun CLI installed with rerun-sdk, beside this interpreter.
RERUN = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")


def rrd_rows(rrd: Path) -> dict[str, int]:
    """Rows per entity of the scalar, transform and text-log columns of an .rrd, from ``rerun rrd print``."""
    printed = subprocess.run([RERUN, "rrd", "print", str(rrd)], check=True, capture_output=True, text=True).stdout
    rows: dict[str, int] = {}
    for m in re.finditer(r"with (\d+) rows .* - (\S+) - data columns: \[([^\]]*)\]", printed):
        if any(c in m.group(3) for c in ("Scalars:scalars", "Transform3D:translation", "TextLog:text")):
            rows[m.group(2)] = rows.get(m.group(2), 0) + int(m.group(1))
    return rows


def read_all(path):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        out = {}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((schema.name, message.log_time, decoded))
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    return out, meta


def test_samples_read_back_exactly_at_1khz_with_schemas_and_metadata(mcap_file, tape):
    msgs, meta = read_all(mcap_file)
    n = len(tape.t)
    assert n == 1000
    for topic, schema in [
        ("/joint_states", "sensor_msgs/msg/JointState"),
        ("/reference", "sensor_msgs/msg/JointState"),
        ("/tracking_error", "sensor_msgs/msg/JointState"),
        ("/disturbance", "sensor_msgs/msg/JointState"),
        ("/robust_term", "std_msgs/msg/Float64"),
    ]:
        assert len(msgs[topic]) == n, topic
        assert {m[0] for m in msgs[topic]} == {schema}
        stamps = np.array([m[1] for m in msgs[topic]])
        np.testing.assert_array_equal(np.diff(stamps), 1_000_000)  # 1 kHz, ns
    js = msgs["/joint_states"]
    np.testing.assert_array_equal([m[2].position for m in js], tape.q)
    np.testing.assert_array_equal([m[2].velocity for m in js], tape.qd)
    np.testing.assert_array_equal([m[2].effort for m in js], tape.tau)
    assert list(js[0][2].name) == ["shoulder", "elbow"]
    np.testing.assert_array_equal([m[2].position for m in msgs["/tracking_error"]], tape.e)
    np.testing.assert_array_equal([m[2].data for m in msgs["/robust_term"]], tape.robust)
    assert len(msgs["/tf"]) == n // 10
    assert meta[METADATA_NAME]["status"] == '"complete"'
    assert json.loads(meta[METADATA_NAME]["plant_parameters"]) == tape.plant_parameters


def test_each_stamp_is_its_samples_time_to_the_nearest_nanosecond(tape, two_link, tmp_path):
    """At 300 Hz a sample's time is no whole number of nanoseconds (k 3333333.33 ns): each message's log time is
    the nearest one, never a truncation a nanosecond early (fresh set 6, S3: the 1 kHz and 50 kHz recordings'
    times fall on whole nanoseconds, where a cut and a rounding agree)."""
    t = np.arange(len(tape.t)) / 300.0
    slow = dataclasses.replace(tape, t=t, control_rate=300.0)
    write_mcap(tmp_path / "run.mcap", slow, two_link.robot, {"scenario": "two_link", "seed": 2})
    msgs, _ = read_all(tmp_path / "run.mcap")
    stamps = np.array([log_time for _, log_time, _ in msgs["/joint_states"]])
    assert len(stamps) == len(t)
    np.testing.assert_array_equal(stamps, np.round(t * 1e9).astype(np.int64))
    assert np.abs(stamps - t * 1e9).max() <= 0.5 and (stamps > t * 1e9).any()  # some rounded up: not a cut


def test_summary_numbers_match_the_mcap_contents(mcap_file, tape):
    msgs, _ = read_all(mcap_file)
    e = np.array([m[2].position for m in msgs["/tracking_error"]])
    m = compute_metrics(tape)
    assert m.values["peak_error"]["shoulder"] == np.abs(e[:, 0]).max()
    assert m.values["rms_error"]["elbow"] == pytest.approx(np.sqrt(np.mean(e[:, 1] ** 2)), rel=1e-15)


def test_tf_poses_follow_forward_kinematics(mcap_file, tape):
    msgs, _ = read_all(mcap_file)
    tf = msgs["/tf"][3][2]
    q = tape.q[30]
    tip = {t.child_frame_id: t.transform.translation for t in tf.transforms}["link2"]
    l1 = tape.plant_parameters["l1"]
    # link 2's origin is at l1 along link 1, which is rotated by q1 about -y
    assert tip.x == pytest.approx(l1 * np.cos(q[0]), abs=1e-12)
    assert tip.z == pytest.approx(l1 * np.sin(q[0]), abs=1e-12)


def test_a_failure_part_way_leaves_no_file_under_the_final_name(tape, two_link, tmp_path, monkeypatch):
    def failing(*args, **kwargs):  # after the joint-state messages, before the link poses
        raise RuntimeError("disk full (simulated)")

    monkeypatch.setattr(recording, "link_poses", failing)
    path = tmp_path / "broken.mcap"
    with pytest.raises(RuntimeError, match="disk full"):
        write_mcap(path, tape, two_link.robot, {"seed": 2})
    # complete or absent: a cut-off recording keeps neither its final name nor its temporary file
    assert list(tmp_path.iterdir()) == []


def test_rerun_converts_the_recording_to_per_joint_scalar_series(mcap_file, tmp_path):
    assert RERUN, "the rerun CLI comes with rerun-sdk"
    rrd = tmp_path / "run.rrd"
    subprocess.run([RERUN, "mcap", "convert", str(mcap_file), "-o", str(rrd)], check=True, capture_output=True)
    subprocess.run([RERUN, "rrd", "verify", str(rrd)], check=True, capture_output=True)
    rows = rrd_rows(rrd)
    for entity in (
        "/joint_states/position",
        "/joint_states/velocity",
        "/joint_states/effort",
        "/reference/position",
        "/reference/velocity",
        "/tracking_error/position",
        "/tracking_error/velocity",
    ):
        assert rows.get(entity) == 1000, (entity, rows)


def test_every_topic_carries_the_tape_and_every_header_stamp_is_its_log_time(mcap_file, tape):
    msgs, _ = read_all(mcap_file)
    checks = {
        "/joint_states": (tape.q, tape.qd, tape.tau),
        "/reference": (tape.q_r, tape.qd_r, None),
        "/tracking_error": (tape.e, tape.ed, None),
        "/disturbance": (None, None, tape.tau_dist),
    }
    for topic, (pos, vel, eff) in checks.items():
        decoded = [m[2] for m in msgs[topic]]
        for field, want in (("position", pos), ("velocity", vel), ("effort", eff)):
            got = np.array([getattr(d, field) for d in decoded])
            if want is None:
                assert got.size == 0, (topic, field)
            else:
                np.testing.assert_array_equal(got, want, err_msg=f"{topic}.{field}")
    assert np.any(tape.tau_dist != tape.tau)  # the disturbance topic is not the command
    for topic in ("/joint_states", "/reference", "/tracking_error", "/disturbance", "/tf"):
        for _, log_time, d in msgs[topic]:
            headers = [t.header for t in d.transforms] if topic == "/tf" else [d.header]
            for h in headers:
                assert h.stamp.sec * 1_000_000_000 + h.stamp.nanosec == log_time, topic
    np.testing.assert_array_equal([m[1] for m in msgs["/joint_states"]], np.round(tape.t * 1e9).astype(np.int64))


def test_each_tf_rotation_is_mujocos_body_quaternion_in_ros_order(mcap_file, tape, two_link):
    """geometry_msgs/Quaternion is (x, y, z, w), MuJoCo's xquat (w, x, y, z): each /tf rotation read back equals
    the recorded plant's xquat at the recorded q, reordered, to 1e-12 (and its translation the body's xpos)."""
    import mujoco

    plant = two_link.replace(timing=dict(duration=1.0)).plant(tape.seed)
    m = plant.model
    d = mujoco.MjData(m)
    msgs, _ = read_all(mcap_file)
    tf = msgs["/tf"]
    assert len(tf) == 100
    for i, (_, _, message) in enumerate(tf):
        d.qpos[:] = tape.q[10 * i]
        mujoco.mj_kinematics(m, d)
        assert [t.child_frame_id for t in message.transforms] == [m.body(b).name for b in range(1, m.nbody)]
        for b, t in enumerate(message.transforms, start=1):
            r, p = t.transform.rotation, t.transform.translation
            np.testing.assert_allclose([r.x, r.y, r.z, r.w], d.xquat[b][[1, 2, 3, 0]], rtol=0, atol=1e-12)
            np.testing.assert_allclose([p.x, p.y, p.z], d.xpos[b], rtol=0, atol=1e-12)
    assert np.abs(tape.q[::10]).max() > 0.1  # the links turn: the rotations are not the identity


def test_a_50_khz_recording_holds_one_joint_state_message_per_millisecond(tape, two_link, tmp_path):
    """The tape's 1000 samples as a 50 kHz run (20 ms): strided to max_rate = 1 kHz, 20 /joint_states messages,
    one per ms, each the tape's sample 50 i; /tf every 10 recorded samples, 2 messages."""
    fast = dataclasses.replace(tape, control_rate=50_000.0, t=np.arange(len(tape.t)) / 50_000.0)
    path = write_mcap(tmp_path / "fast.mcap", fast, two_link.robot, {"seed": 2})
    msgs, _ = read_all(path)
    js = msgs["/joint_states"]
    assert len(js) == 20
    np.testing.assert_array_equal([m[1] for m in js], np.arange(20) * 1_000_000)
    np.testing.assert_array_equal([m[2].position for m in js], tape.q[::50])
    assert len(msgs["/tf"]) == 2


def test_a_50_khz_recordings_link_poses_are_every_tenth_recorded_sample_and_the_file_is_in_time_order(
    tape, two_link, tmp_path
):
    """/tf every tf_every = 10 *recorded* samples: at 50 kHz strided to 1 kHz, the poses are the tape's samples
    0 and 500 (0 and 10 ms), each at the stamp of a /joint_states message and at the forward kinematics of its q,
    and the file's messages, read in file order, never go back in time."""
    fast = dataclasses.replace(tape, control_rate=50_000.0, t=np.arange(len(tape.t)) / 50_000.0)
    path = write_mcap(tmp_path / "fast.mcap", fast, two_link.robot, {"seed": 2})
    msgs, _ = read_all(path)
    tf = msgs["/tf"]
    np.testing.assert_array_equal([m[1] for m in tf], [0, 10_000_000])
    assert {m[1] for m in tf} <= {m[1] for m in msgs["/joint_states"]}
    l1 = tape.plant_parameters["l1"]
    for (_, _, message), k in zip(tf, (0, 500)):
        tip = {t.child_frame_id: t.transform.translation for t in message.transforms}["link2"]
        assert (tip.x, tip.z) == pytest.approx((l1 * np.cos(tape.q[k, 0]), l1 * np.sin(tape.q[k, 0])), abs=1e-12)
    with open(path, "rb") as f:
        times = [message.log_time for _, _, message in make_reader(f).iter_messages(log_time_order=False)]
    assert len(times) == 20 * 5 + 2 and all(np.diff(times) >= 0)


@pytest.mark.parametrize("rate, stride", [(1000.0, 1), (1400.0, 2), (2000.0, 2), (2500.0, 3), (3000.0, 3)])
def test_a_recording_is_never_denser_than_max_rate(tape, two_link, tmp_path, rate, stride):
    """max_rate is the highest rate written: the stride is the least that brings the control rate down to
    1 kHz or below (1.4 kHz every 2nd sample, 2.5 kHz every 3rd), never the nearest (which wrote 1.4 kHz
    unstrided and 2.5 kHz at 1.25 kHz), and a rate that is a multiple of it records exactly at it."""
    fast = dataclasses.replace(tape, control_rate=rate, t=np.arange(len(tape.t)) / rate)
    msgs, _ = read_all(write_mcap(tmp_path / "r.mcap", fast, two_link.robot, {"seed": 2}))
    js = msgs["/joint_states"]
    np.testing.assert_array_equal([m[2].position for m in js], tape.q[::stride])
    assert rate / stride <= 1000.0 < rate / (stride - 1) if stride > 1 else rate <= 1000.0


def test_the_measured_joint_states_are_what_the_controller_read_and_differ_from_the_true_state(
    two_link, two_link_design, tmp_path, monkeypatch
):
    """With position noise and a filtered velocity, /joint_states_measured carries exactly the q, qd that the
    controller was given, and /joint_states the plant's true state, which differs from it by the noise."""
    from nlhinf.control.controllers import CONTROLLERS
    from nlhinf.model.scenario import Realism

    seen = []

    class Spy(CONTROLLERS["pid"]):
        def compute(self, q, qd, q_r, qd_r, qdd_r):
            seen.append((q.copy(), qd.copy()))
            return super().compute(q, qd, q_r, qd_r, qdd_r)

    monkeypatch.setitem(CONTROLLERS, "spy", Spy)
    realism = Realism(position_noise=1e-3, velocity="difference", velocity_cutoff=100.0)
    sc = dataclasses.replace(two_link.replace(timing=dict(duration=0.2)), realism=realism)
    run = simulate(scenario=sc, controller="spy", seed=1, design=two_link_design)
    msgs, _ = read_all(write_mcap(tmp_path / "noisy.mcap", run, two_link.robot, {"seed": 1}))
    measured = [m[2] for m in msgs["/joint_states_measured"]]
    true = [m[2] for m in msgs["/joint_states"]]
    assert len(measured) == len(true) == len(seen) == 200
    np.testing.assert_array_equal([m.position for m in measured], [q for q, _ in seen])
    np.testing.assert_array_equal([m.velocity for m in measured], [qd for _, qd in seen])
    np.testing.assert_array_equal([m.position for m in true], run.q)
    gap = np.array([m.position for m in measured]) - run.q
    assert 0.5e-3 < np.std(gap) < 2e-3  # the noise of sigma 1e-3 rad stands between them
    # without realism there is no second topic: the controller reads the true state
    plain = simulate(
        scenario=two_link.replace(timing=dict(duration=0.05)), controller="pid", seed=1, design=two_link_design
    )
    assert plain.q_meas is None
    assert "/joint_states_measured" not in read_all(write_mcap(tmp_path / "plain.mcap", plain, two_link.robot, {}))[0]


def test_a_plugin_that_declares_a_robust_term_gets_its_channel_and_one_that_does_not_gets_none(
    two_link, two_link_design, tmp_path
):
    """The /robust_term channel follows the class's ``robust_term``, not the controller's name."""
    from ..control.test_plugins import capable_plugins

    robust, plain = capable_plugins(tmp_path)
    sc = two_link.replace(timing=dict(duration=0.2))
    for name, channel in ((robust, True), (plain, False)):
        tape = simulate(scenario=sc, controller=name, seed=1, design=two_link_design)
        # the value the plugin's compute left in robust_norm at each step: 1 + ||q - q_r|| of that sample
        np.testing.assert_allclose(tape.robust, 1.0 + np.linalg.norm(tape.e, axis=1), rtol=1e-15, atol=0)
        path = write_mcap(tmp_path / f"{name}.mcap", tape, sc.robot, {"scenario": sc.name, "seed": 1})
        msgs, _ = read_all(path)
        assert ("/robust_term" in msgs) is channel and len(msgs["/joint_states"]) == len(tape.t) == 200
        if channel:
            np.testing.assert_array_equal([m[2].data for m in msgs["/robust_term"]], tape.robust)


def test_a_sweeps_recordings_carry_a_plugins_robust_term_and_only_where_it_declares_one(two_link, tmp_path):
    """The recordings a sweep writes (in its worker, where the plugin registers from its spec) follow the class."""
    from nlhinf.sweep.bench import run_sweep

    from ..control.test_plugins import capable_plugins

    robust, plain = capable_plugins(tmp_path)
    sc = two_link.replace(timing=dict(duration=0.1))
    sweep = run_sweep([sc], lambda s: (0,), controllers=[robust, plain, "nlpid"], out=tmp_path / "out", workers=1)
    topics = {}
    for row in sweep.rows:
        msgs, _ = read_all(tmp_path / "out" / row.mcap)
        topics[row.controller] = msgs
    assert {c for c, msgs in topics.items() if "/robust_term" in msgs} == {robust}
    values = np.array([m[2].data for m in topics[robust]["/robust_term"]])
    e = np.array([m[2].position for m in topics[robust]["/tracking_error"]])
    np.testing.assert_allclose(values, 1.0 + np.linalg.norm(e, axis=1), rtol=1e-15, atol=0)


def mcap_writers_file(path, compression) -> bytes:
    """What mcap's own Writer writes when fed the schemas, channels, messages and metadata of the file at ``path``,
    in the file's order, with its default chunk rule at ``recording.CHUNK_SIZE``: the reference for the layout."""
    import io

    from mcap.records import Channel, Header, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader
    from mcap.writer import Writer

    with open(path, "rb") as f:
        records = list(StreamReader(f).records)  # chunks opened: their records in file order
    out = io.BytesIO()
    writer = Writer(out, chunk_size=recording.CHUNK_SIZE, compression=compression)
    header = next(r for r in records if isinstance(r, Header))
    writer.start(profile=header.profile, library=header.library)
    registered = set()
    for r in records:
        if isinstance(r, (Schema, Channel)) and (type(r), r.id) not in registered:  # the summary repeats them
            registered.add((type(r), r.id))
            if isinstance(r, Schema):
                assert writer.register_schema(r.name, r.encoding, r.data) == r.id
            else:
                assert writer.register_channel(r.topic, r.message_encoding, r.schema_id, r.metadata) == r.id
        elif isinstance(r, Message):
            writer.add_message(r.channel_id, r.log_time, r.data, r.publish_time, r.sequence)
    for r in records:
        if isinstance(r, Metadata):
            writer.add_metadata(r.name, r.metadata)
    writer.finish()
    return out.getvalue()


def file_messages(path) -> list[tuple[int, int, int, int, bytes]]:
    """(channel, log time, publish time, sequence, data) of every message, in file order."""
    from mcap.records import Message
    from mcap.stream_reader import StreamReader

    with open(path, "rb") as f:
        return [
            (r.channel_id, r.log_time, r.publish_time, r.sequence, r.data)
            for r in StreamReader(f).records
            if isinstance(r, Message)
        ]


@pytest.mark.parametrize(("samples", "rate"), [(1000, 1000.0), (15, 1000.0), (3, 1000.0), (0, 1000.0), (120, 50_000.0)])
def test_the_file_is_byte_for_byte_what_mcaps_own_writer_writes_for_the_same_messages(
    tape, two_link, tmp_path, monkeypatch, samples, rate
):
    """The numpy-built chunks, message indexes, statistics and summary equal mcap.writer.Writer's for the same
    calls, at each compression (zstd at the Writer's level 3), across chunk boundaries (chunks of 64 KiB: 10 of
    them for 1000 samples), for runs shorter than a pose interval or a whole number of them, without a sample,
    and strided (a 50 kHz tape recorded at 1 kHz: 3 samples); and the messages are in time order in the file
    (poses after their sample's joint states), as a live recorder writes them."""
    from mcap.reader import make_reader
    from mcap.writer import CompressionType

    monkeypatch.setattr(recording, "CHUNK_SIZE", 64 * 1024)
    monkeypatch.setattr(recording, "ZSTD_LEVEL", 3)  # zstandard.compress's level, which the Writer uses
    rows = ("t", "q", "qd", "q_r", "qd_r", "tau", "tau_dist", "robust")
    run = dataclasses.replace(tape, control_rate=rate, **{k: getattr(tape, k)[:samples] for k in rows})
    run = dataclasses.replace(run, t=np.arange(samples) / rate)
    kinds = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
    for name, kind in kinds.items():
        path = write_mcap(tmp_path / f"{name}.mcap", run, two_link.robot, {"seed": 2, "x": [1.5]}, compression=name)
        assert path.read_bytes() == mcap_writers_file(path, kind), name
    recorded = len(run.t[:: int(rate / 1000)])
    messages = file_messages(tmp_path / "zstd.mcap")
    assert len(messages) == 5 * recorded + len(range(0, recorded, 10))
    assert all(a[1] <= b[1] for a, b in zip(messages, messages[1:]))
    with open(tmp_path / "zstd.mcap", "rb") as f:
        assert make_reader(f).get_summary().statistics.chunk_count == {1000: 10, 0: 0}.get(samples, 1)


def test_the_same_tape_writes_the_same_bytes(tape, two_link, tmp_path):
    """Per-run determinism: two writes of one tape are the same file, at each compression."""
    meta = {"scenario": "two_link", "seed": 2, "plant_parameters": tape.plant_parameters}
    for name in recording.COMPRESSIONS:
        first = write_mcap(tmp_path / f"a-{name}.mcap", tape, two_link.robot, meta, compression=name).read_bytes()
        second = write_mcap(tmp_path / f"b-{name}.mcap", tape, two_link.robot, meta, compression=name).read_bytes()
        assert first == second, name


def test_each_compression_holds_the_same_messages_and_reads_back_the_tape(mcap_file, tape, two_link, tmp_path):
    """zstd (the default), lz4 and none differ only in their chunks' compression: every message's channel,
    stamps, sequence and bytes are the same, and the mcap_ros2 decoder reads the tape back from each."""
    from mcap.reader import make_reader

    assert recording.DEFAULT_COMPRESSION == "zstd"
    reference = file_messages(mcap_file)
    assert len(reference) == 5100
    for name, label in (("zstd", "zstd"), ("lz4", "lz4"), ("none", "")):
        path = write_mcap(tmp_path / f"{name}.mcap", tape, two_link.robot, {"seed": 2}, compression=name)
        with open(path, "rb") as f:
            assert {c.compression for c in make_reader(f).get_summary().chunk_indexes} == {label}
        assert file_messages(path) == reference, name
        msgs, _ = read_all(path)
        np.testing.assert_array_equal([m[2].position for m in msgs["/joint_states"]], tape.q)
        np.testing.assert_array_equal([m[2].data for m in msgs["/robust_term"]], tape.robust)


def test_an_unknown_compression_is_refused_before_any_file_is_written(tape, two_link, tmp_path):
    with pytest.raises(ValueError, match="compression must be one of zstd, lz4, none, not 'brotli'"):
        write_mcap(tmp_path / "x.mcap", tape, two_link.robot, {}, compression="brotli")
    assert list(tmp_path.iterdir()) == []


def test_rosbags_reads_every_message_of_each_compression_with_the_tapes_values(tape, two_link, tmp_path):
    """A reader of another family (rosbags, pure Python, its own MCAP index reader and CDR decoder from the
    embedded message definitions) reads every message, by the chunk and message indexes, with the tape's values."""
    pytest.importorskip("rosbags", reason="rosbags is in the test extra")
    from rosbags.highlevel import AnyReader

    for name in recording.COMPRESSIONS:
        path = write_mcap(tmp_path / f"{name}.mcap", tape, two_link.robot, {"seed": 2}, compression=name)
        with AnyReader([path]) as reader:
            got: dict[str, list] = {}
            for connection, timestamp, raw in reader.messages():
                got.setdefault(connection.topic, []).append((timestamp, reader.deserialize(raw, connection.msgtype)))
            assert reader.message_count == 5100
        assert {t: len(v) for t, v in got.items()} == {
            "/joint_states": 1000,
            "/reference": 1000,
            "/tracking_error": 1000,
            "/disturbance": 1000,
            "/robust_term": 1000,
            "/tf": 100,
        }
        js = got["/joint_states"]
        np.testing.assert_array_equal([ts for ts, _ in js], np.round(tape.t * 1e9).astype(np.int64))
        np.testing.assert_array_equal([m.position for _, m in js], tape.q)
        np.testing.assert_array_equal([m.effort for _, m in js], tape.tau)
        np.testing.assert_array_equal([m.effort for _, m in got["/disturbance"]], tape.tau_dist)
        np.testing.assert_array_equal([m.data for _, m in got["/robust_term"]], tape.robust)
        assert [t.child_frame_id for t in got["/tf"][0][1].transforms] == ["link1", "link2"]


def test_the_messages_are_those_the_per_message_writer_wrote_before(tape, two_link, tmp_path):
    """Same topics, same messages: the log and publish times, sequence numbers and CDR bytes of every message on
    each per-sample topic of a synthetic 300-sample tape (exact ramps, no simulation) hash to what the writer of
    mcap.writer.Writer.add_message per message wrote (SHA-256, first 16 hex digits, computed with it before
    issue 22). The /tf poses come from MuJoCo's kinematics and are checked against it above instead."""
    n = 300
    ramp = np.arange(2 * n, dtype=float).reshape(n, 2)
    synthetic = dataclasses.replace(
        tape,
        t=np.arange(n) / 1000.0,
        q=ramp * 1e-3,
        qd=ramp * 2e-3,
        q_r=ramp * 0.5e-3,
        qd_r=-ramp * 1e-3,
        tau=ramp * 0.25,
        tau_dist=-ramp,
        robust=np.arange(n) * 0.125,
    )
    path = write_mcap(tmp_path / "synthetic.mcap", synthetic, two_link.robot, {"seed": 2})
    digests: dict = {}
    with open(path, "rb") as f:
        for _, channel, m in make_reader(f).iter_messages(log_time_order=False):
            if channel.topic != "/tf":
                stamps = np.array([m.log_time, m.publish_time, m.sequence], dtype="<u8").tobytes()
                digests.setdefault(channel.topic, hashlib.sha256()).update(stamps + m.data)
    assert {topic: h.hexdigest()[:16] for topic, h in digests.items()} == {
        "/joint_states": "7419f5449818d588",
        "/reference": "d84f73d3b78ceb7b",
        "/tracking_error": "7594cb8d44443506",
        "/disturbance": "18d0d1df3945f95a",
        "/robust_term": "6fa25b5dec7622c1",
    }


@pytest.mark.parametrize(("chunk_size", "full"), [(99, True), (100, False), (101, False)])
def test_a_chunk_of_exactly_chunk_size_bytes_is_not_full(chunk_size, full):
    """_McapFile._bounds' ends - base > chunk_size, mcap's Writer's rule (count > chunk_size): two messages of 40
    and 60 bytes fill a chunk of 100 bytes exactly and it stays open (written after the metadata, as the
    Writer's open chunk is flushed at finish); at 99 it is past, full and written before; at 101 open."""
    from types import SimpleNamespace

    chunks = recording._McapFile._bounds(
        SimpleNamespace(chunk_size=chunk_size), SimpleNamespace(size=np.array([40, 60])), 0
    )
    assert chunks == [(0, 2, full)]

#!/usr/bin/env python3
"""Writes the robotics-log test files of tests/data/logs/ and the values the tests compare with.

Every file is written by the ecosystem's own writer (rosbags for ROS 1 bags and a ROS 2 bag in
MCAP storage; mcap + mcap-ros2-support's CDR encoder for the MCAP variants), except the ULog file,
which this script writes to PX4's ULog specification and then reads back with pyulog (the
oracle): the values stored in expected.json are pyulog's.

    python3 -m venv target/venv
    target/venv/bin/pip install rosbags mcap mcap-ros2-support pyulog numpy zstandard lz4
    target/venv/bin/python tests/data/logs/make_logs.py            # the small test files
    target/venv/bin/python tests/data/logs/make_logs.py --big target/logs/imu-400hz.mcap 300 [zstd|lz4|none]
                                                  # a ~300 MB MCAP of 400 Hz IMU for benches/

expected.json: "series" holds each IMU series as written (stamps in ns as integers, values as
float64 or, for ULog, the float32 values widened); "files" says per file its format, its topics
(name, type, message count), the default topic and which series each IMU topic holds.
"""

import io
import json
import os
import pathlib
import shutil
import struct
import sys
import tempfile

import numpy as np
from mcap.writer import CompressionType, IndexType, Writer as McapWriter
from mcap_ros2._dynamic import serialize_dynamic
from rosbags.rosbag1 import Writer as Bag1Writer
from rosbags.rosbag2 import StoragePlugin, Writer as Bag2Writer
from rosbags.typesys import Stores, get_typestore

OUT = pathlib.Path(__file__).resolve().parent
T0 = 1_700_000_000_123_456_789  # ns, the first header stamp
STEP = 2_500_000  # ns: 400 Hz
LATENCY = 1_000_000  # ns: log (receive) time = stamp + 1 ms + 7 ns per message
TS1 = get_typestore(Stores.ROS1_NOETIC)
TS2 = get_typestore(Stores.ROS2_HUMBLE)
IMU = "sensor_msgs/msg/Imu"


def series(seed, n, gap_at=None, swap_at=None, t0=T0):
    """An IMU series: stamps (a 5-sample gap or one swapped pair if asked) and random values."""
    rng = np.random.default_rng(seed)
    stamps = [t0 + i * STEP for i in range(n)]
    if gap_at is not None:
        stamps = stamps[:gap_at] + [s + 5 * STEP for s in stamps[gap_at:]]
    # The recorder's log time increases in file order; a swapped pair of sensor stamps stays
    # swapped in the file (the writers order messages by log time).
    log_ns = [s + LATENCY + 7 * i for i, s in enumerate(stamps)]
    if swap_at is not None:
        stamps[swap_at], stamps[swap_at + 1] = stamps[swap_at + 1], stamps[swap_at]
    return {
        "stamp_ns": stamps,
        "log_ns": log_ns,
        "gyro": rng.normal(0.0, 0.01, (n, 3)).tolist(),
        "accel": rng.normal([0.0, 0.0, 9.81], 0.05, (n, 3)).tolist(),
        "orientation": rng.normal(0.0, 1.0, (n, 4)).tolist(),
        # one covariance per series (distinct values, so a misplaced offset shows; positive, so
        # that the diagonals are variances)
        "covariance": [np.abs(rng.normal(0.0, 1e-3, 27)).tolist()] * n,
    }


# A driver without an accelerometer, whose gyro drops out for a few messages: element 0 of a
# covariance at -1 says "not provided" (sensor_msgs/Imu), the values are then zero.
FLAGGED_GYRO = [40, 41, 42, 43, 44, 150, 151]
GYRO_VARIANCE = [1e-6, 2e-6, 3e-6]  # the driver's stated diagonal, (rad/s)^2


def flagged_series(seed, n):
    """A series whose every message flags the linear acceleration as not provided and whose
    messages FLAGGED_GYRO flag the angular velocity; the others state GYRO_VARIANCE."""
    s = series(seed, n)
    s["covariance"] = []
    for i in range(n):
        c = [0.0] * 27
        c[0] = -1.0  # no orientation either
        for k, v in enumerate(GYRO_VARIANCE):
            c[9 + 4 * k] = v
        if i in FLAGGED_GYRO:
            c[9:18] = [-1.0] + [0.0] * 8
            s["gyro"][i] = [0.0, 0.0, 0.0]
        c[18] = -1.0
        s["accel"][i] = [0.0, 0.0, 0.0]
        s["covariance"].append(c)
    s["flagged_gyro"] = FLAGGED_GYRO
    s["flagged_accel"] = list(range(n))
    s["gyro_variance"] = GYRO_VARIANCE
    return s


def imu_msg(ts, s, i, ros1):
    """The i-th message of series s as a rosbags message object."""
    t = ts.types
    sec, nsec = divmod(s["stamp_ns"][i], 1_000_000_000)
    header_args = {"stamp": t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec), "frame_id": f"imu_link{i % 3}"}
    if ros1:
        header_args["seq"] = i
    v3 = t["geometry_msgs/msg/Vector3"]
    q = s["orientation"][i]
    c = np.array(s["covariance"][i])
    return t[IMU](
        header=t["std_msgs/msg/Header"](**header_args),
        orientation=t["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
        orientation_covariance=c[0:9],
        angular_velocity=v3(x=s["gyro"][i][0], y=s["gyro"][i][1], z=s["gyro"][i][2]),
        angular_velocity_covariance=c[9:18],
        linear_acceleration=v3(x=s["accel"][i][0], y=s["accel"][i][1], z=s["accel"][i][2]),
        linear_acceleration_covariance=c[18:27],
    )


def interleave(streams):
    """(log time, topic, index) of every message of every topic, in log-time order."""
    events = [(s["log_ns"][i], topic, i) for topic, s in streams.items() for i in range(len(s["log_ns"]))]
    return sorted(events)


def status_series(n):
    return {"log_ns": [T0 + LATENCY + 100_000_000 * i + 3 for i in range(n)]}


def write_ros1(path, compression, imus, status):
    path.unlink(missing_ok=True)
    writer = Bag1Writer(path)
    if compression:
        writer.set_compression(compression)
    writer.chunk_threshold = 16 * 1024  # several chunks in a small file
    with writer:
        conns = {topic: writer.add_connection(topic, IMU, typestore=TS1) for topic in imus}
        conns["/status"] = writer.add_connection("/status", "std_msgs/msg/String", typestore=TS1)
        streams = dict(imus, **{"/status": status})
        for log_ns, topic, i in interleave(streams):
            if topic == "/status":
                data = TS1.serialize_ros1(TS1.types["std_msgs/msg/String"](data=f"ok {i}"), "std_msgs/msg/String")
            else:
                data = TS1.serialize_ros1(imu_msg(TS1, imus[topic], i, True), IMU)
            writer.write(conns[topic], log_ns, data)


def write_rosbags_mcap(path, imus, status):
    """A ROS 2 bag in MCAP storage, written by rosbags; the .mcap inside is the test file."""
    tmp = pathlib.Path(tempfile.mkdtemp()) / "bag"
    with Bag2Writer(tmp, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {topic: writer.add_connection(topic, IMU, typestore=TS2) for topic in imus}
        conns["/status"] = writer.add_connection("/status", "std_msgs/msg/String", typestore=TS2)
        streams = dict(imus, **{"/status": status})
        for log_ns, topic, i in interleave(streams):
            if topic == "/status":
                data = TS2.serialize_cdr(TS2.types["std_msgs/msg/String"](data=f"ok {i}"), "std_msgs/msg/String")
            else:
                data = TS2.serialize_cdr(imu_msg(TS2, imus[topic], i, False), IMU)
            writer.write(conns[topic], log_ns, data)
    (mcap_file,) = tmp.glob("*.mcap")
    shutil.copyfile(mcap_file, path)
    shutil.rmtree(tmp.parent)


def ros2_imu_dict(s, i):
    sec, nsec = divmod(s["stamp_ns"][i], 1_000_000_000)
    g, a, q, c = s["gyro"][i], s["accel"][i], s["orientation"][i], s["covariance"][i]
    return {
        "header": {"stamp": {"sec": sec, "nanosec": nsec}, "frame_id": f"imu_link{i % 3}"},
        "orientation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
        "orientation_covariance": c[0:9],
        "angular_velocity": {"x": g[0], "y": g[1], "z": g[2]},
        "angular_velocity_covariance": c[9:18],
        "linear_acceleration": {"x": a[0], "y": a[1], "z": a[2]},
        "linear_acceleration_covariance": c[18:27],
    }


def mcap_writer(out, compression, summary, chunked, chunk_size=4096):
    kwargs = {"chunk_size": chunk_size, "compression": compression, "use_chunking": chunked}
    if not summary:
        kwargs.update(index_types=IndexType.NONE, repeat_channels=False, repeat_schemas=False,
                      use_statistics=False, use_summary_offsets=False)
    return McapWriter(out, **kwargs)


def write_mcap_ros2(path, compression, summary, chunked, imus, status):
    """MCAP written by the mcap library, messages CDR-encoded by mcap-ros2-support."""
    imu_def = TS2.generate_msgdef(IMU, ros_version=2)[0]
    str_def = TS2.generate_msgdef("std_msgs/msg/String", ros_version=2)[0]
    encode_imu = serialize_dynamic("sensor_msgs/msg/Imu", imu_def)["sensor_msgs/msg/Imu"]
    encode_str = serialize_dynamic("std_msgs/msg/String", str_def)["std_msgs/msg/String"]
    with open(path, "wb") as f:
        w = mcap_writer(f, compression, summary, chunked)
        w.start(profile="ros2", library="gyrokit make_logs.py")
        imu_schema = w.register_schema("sensor_msgs/msg/Imu", "ros2msg", imu_def.encode())
        str_schema = w.register_schema("std_msgs/msg/String", "ros2msg", str_def.encode())
        chans = {topic: w.register_channel(topic, "cdr", imu_schema) for topic in imus}
        chans["/status"] = w.register_channel("/status", "cdr", str_schema)
        streams = dict(imus, **{"/status": status})
        for seq, (log_ns, topic, i) in enumerate(interleave(streams)):
            if topic == "/status":
                data = encode_str({"data": f"ok {i}"})
            else:
                data = encode_imu(ros2_imu_dict(imus[topic], i))
            w.add_message(chans[topic], log_time=log_ns, data=data, publish_time=log_ns - 10, sequence=seq)
        w.finish()


def write_mcap_variant(path, imus, variant):
    """The summaries and layouts the mcap library writes when asked, that an indexed read must
    not trust blindly: "norepeat" (statistics and chunk index, no channels or schemas in the
    summary), "chunkindex" (chunk index without message indexes), "tail" (the last 50 messages
    after the last chunk, outside any chunk, while the chunk index lists the chunks)."""
    imu_def = TS2.generate_msgdef(IMU, ros_version=2)[0]
    encode_imu = serialize_dynamic("sensor_msgs/msg/Imu", imu_def)["sensor_msgs/msg/Imu"]
    kwargs = {"chunk_size": 4096, "compression": CompressionType.ZSTD}
    if variant == "norepeat":
        kwargs.update(repeat_channels=False, repeat_schemas=False)
    if variant == "chunkindex":
        kwargs.update(index_types=IndexType.CHUNK)
    msgs = list(interleave(imus))
    with open(path, "wb") as f:
        w = McapWriter(f, **kwargs)
        w.start(profile="ros2", library="gyrokit make_logs.py")
        schema = w.register_schema(IMU, "ros2msg", imu_def.encode())
        chans = {topic: w.register_channel(topic, "cdr", schema) for topic in imus}
        for seq, (log_ns, topic, i) in enumerate(msgs):
            if variant == "tail" and seq == len(msgs) - 50:
                # The writer has no public switch for this: close the open chunk and write the
                # rest unchunked, as a writer that stops chunking (or appends) does.
                w._Writer__finalize_chunk()
                w._Writer__chunk_builder = None
            data = encode_imu(ros2_imu_dict(imus[topic], i))
            w.add_message(chans[topic], log_time=log_ns, data=data, publish_time=log_ns, sequence=seq)
        w.finish()


def write_mcap_ros1(path, imus):
    """ROS 1 messages in MCAP: rosbags' ROS 1 serializer, the mcap library's writer."""
    imu_def = TS1.generate_msgdef(IMU, ros_version=1)[0]
    with open(path, "wb") as f:
        w = mcap_writer(f, CompressionType.LZ4, True, True)
        w.start(profile="ros1", library="gyrokit make_logs.py")
        schema = w.register_schema("sensor_msgs/Imu", "ros1msg", imu_def.encode())
        chans = {topic: w.register_channel(topic, "ros1", schema) for topic in imus}
        for log_ns, topic, i in interleave(imus):
            data = TS1.serialize_ros1(imu_msg(TS1, imus[topic], i, True), IMU)
            w.add_message(chans[topic], log_time=log_ns, data=data, publish_time=log_ns)
        w.finish()


# --- ROS 2 bags in SQLite (.db3), rosbag2's storage up to Humble ---------------------------

def db3_streams(imus, status, camera):
    """(log time, topic, index) of every message, and the serializer of each topic."""
    streams = dict(imus, **{"/status": status, "/camera": camera})
    return interleave(streams)


def camera_series(n):
    """A topic of messages larger than a page (their rows spill onto overflow pages)."""
    return {"log_ns": [T0 + LATENCY + 50_000_000 * i + 5 for i in range(n)]}


def db3_payload(topic, i, imus, long_frames):
    """The CDR bytes of message i of `topic` (rosbags' serializer)."""
    if topic == "/status":
        return TS2.serialize_cdr(TS2.types["std_msgs/msg/String"](data=f"ok {i}"), "std_msgs/msg/String")
    if topic == "/camera":
        t = TS2.types
        sec, nsec = divmod(T0 + 50_000_000 * i, 1_000_000_000)
        img = t["sensor_msgs/msg/CompressedImage"](
            header=t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec), frame_id="cam"),
            format="jpeg", data=np.frombuffer(bytes((i * 7 + k) % 251 for k in range(6000)), dtype=np.uint8))
        return TS2.serialize_cdr(img, "sensor_msgs/msg/CompressedImage")
    msg = imu_msg(TS2, imus[topic], i, False)
    if topic in long_frames:
        # A frame id longer than a page: the IMU message itself spills onto overflow pages.
        msg.header.frame_id = f"imu_link{i % 3}_" + "x" * (1500 + 37 * (i % 5))
    return TS2.serialize_cdr(msg, IMU)


def write_ros2_bag(path, imus, status, camera, storage, long_frames=(), compression=False):
    """A ROS 2 bag written by rosbags (`storage`: SQLITE3 or MCAP); its one storage file is
    copied to `path`."""
    tmp = pathlib.Path(tempfile.mkdtemp()) / "bag"
    writer = Bag2Writer(tmp, version=9, storage_plugin=storage)
    if compression:
        from rosbags.rosbag2 import CompressionFormat, CompressionMode

        writer.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
    with writer:
        conns = {topic: writer.add_connection(topic, IMU, typestore=TS2) for topic in imus}
        conns["/status"] = writer.add_connection("/status", "std_msgs/msg/String", typestore=TS2)
        conns["/camera"] = writer.add_connection("/camera", "sensor_msgs/msg/CompressedImage", typestore=TS2)
        for log_ns, topic, i in db3_streams(imus, status, camera):
            writer.write(conns[topic], log_ns, db3_payload(topic, i, imus, long_frames))
    (stored,) = [f for f in tmp.iterdir() if f.suffix in (".db3", ".mcap")]
    shutil.copyfile(stored, path)
    shutil.rmtree(tmp.parent)


def db3_rewrite(path, page_size=None, humble=False):
    """Rewrites a .db3 as SQLite lays it out anew (VACUUM): with another page size, or as ROS 2
    Humble's rosbag2 writes it (no message_definitions or metadata tables, no
    type_description_hash column)."""
    import sqlite3

    con = sqlite3.connect(path)
    if humble:
        con.executescript("DROP TABLE message_definitions; DROP TABLE metadata; "
                          "ALTER TABLE topics DROP COLUMN type_description_hash;")
    if page_size:
        con.execute(f"PRAGMA page_size={page_size}")
    con.commit()
    con.execute("VACUUM")
    con.close()


def db3_late_topics(src, path, extra):
    """The rows of `src` written again with the messages first and the topics after them, with
    `extra` more topics whose QoS text is long: the topics table outgrows its root page, and
    its leaves come after every message page (a reader in file order meets the messages before
    it knows their topics)."""
    import sqlite3

    path.unlink(missing_ok=True)
    old = sqlite3.connect(src)
    con = sqlite3.connect(path)
    for (sql,) in old.execute("SELECT sql FROM sqlite_schema WHERE sql IS NOT NULL"):
        con.execute(sql)
    con.executemany("INSERT INTO messages VALUES (?, ?, ?, ?)", old.execute("SELECT * FROM messages ORDER BY id"))
    topics = old.execute("SELECT * FROM topics ORDER BY id").fetchall()
    qos = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n" * 12
    topics += [(len(topics) + 1 + k, f"/unused{k}", "std_msgs/msg/String", "cdr", qos) for k in range(extra)]
    con.executemany("INSERT INTO topics VALUES (?, ?, ?, ?, ?)", topics)
    con.execute("INSERT INTO schema SELECT * FROM (SELECT 3, 'humble')")
    con.commit()
    con.close()
    old.close()


# --- ULog, written to PX4's spec (docs.px4.io, "ULog File Format") -------------------------

ULOG_FORMATS = {
    "sensor_combined": "uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
    "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;"
    "uint32_t accelerometer_integral_dt;uint8_t accelerometer_clipping;uint8_t gyro_clipping;"
    "uint8_t accel_calibration_count;uint8_t gyro_calibration_count;",
    "sensor_gyro": "uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;"
    "float z;float temperature;uint32_t error_count;uint8_t[3] clip_counter;uint8_t samples;"
    "uint8_t[4] _padding0;",
    "sensor_accel": "uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;"
    "float y;float z;float temperature;uint32_t error_count;uint8_t[3] clip_counter;"
    "uint8_t samples;uint8_t[4] _padding0;",
    "vehicle_imu": "uint64_t timestamp;uint64_t timestamp_sample;uint32_t accel_device_id;"
    "uint32_t gyro_device_id;float[3] delta_angle;float[3] delta_velocity;uint16_t delta_angle_dt;"
    "uint16_t delta_velocity_dt;uint8_t delta_angle_clipping;uint8_t delta_velocity_clipping;"
    "uint8_t accel_calibration_count;uint8_t gyro_calibration_count;",
    "sensor_gyro_fifo": "uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float dt;"
    "float scale;uint8_t samples;uint8_t[1] _padding0;int16_t[32] x;int16_t[32] y;int16_t[32] z;",
    "sensor_accel_fifo": "uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float dt;"
    "float scale;uint8_t samples;uint8_t[1] _padding0;int16_t[32] x;int16_t[32] y;int16_t[32] z;",
    "vehicle_status": "uint64_t timestamp;uint8_t arming_state;uint8_t[7] _padding0;",
}


def ulog_msg(kind, payload):
    return struct.pack("<HB", len(payload), ord(kind)) + payload


def ulog_records(rng):
    """(timestamp µs, subscription index, payload) for every data message."""
    recs = []
    t0 = 5_000_000
    for i in range(200):  # sensor_combined, 250 Hz
        t = t0 + 4000 * i
        g = rng.normal(0, 0.01, 3).astype("<f4")
        a = rng.normal([0, 0, -9.81], 0.05).astype("<f4")
        p = struct.pack("<Q", t) + g.tobytes() + struct.pack("<Ii", 4000, -120) + a.tobytes()
        recs.append((t, 0, p + struct.pack("<IBBBB", 4000, 0, 0, 1, 1)))
    for sub, n, step, dev in ((1, 300, 2500, 1), (2, 100, 10000, 2)):  # sensor_gyro 0 and 1
        for i in range(n):
            t = t0 + 300 + step * i
            v = rng.normal(0, 0.01, 3).astype("<f4")
            p = struct.pack("<QQI", t + 150, t, dev) + v.tobytes() + struct.pack("<fI", 41.5, 0)
            recs.append((t + 150, sub, p + bytes([0, 0, 0, 1])))  # trailing padding not logged
    for i in range(300):  # sensor_accel
        t = t0 + 310 + 2500 * i
        v = rng.normal([0, 0, -9.81], 0.05).astype("<f4")
        p = struct.pack("<QQI", t + 100, t, 7) + v.tobytes() + struct.pack("<fI", 40.0, 0)
        recs.append((t + 100, 3, p + bytes([0, 0, 0, 1])))
    for i in range(100):  # vehicle_imu: increments over 4000 µs (5000 µs for one)
        t = t0 + 900 + 4000 * i
        dt = 5000 if i == 40 else 4000
        da = (rng.normal(0, 0.01, 3) * dt * 1e-6).astype("<f4")
        dv = (rng.normal([0, 0, -9.81], 0.05) * dt * 1e-6).astype("<f4")
        p = struct.pack("<QQII", t + 50, t, 7, 1) + da.tobytes() + dv.tobytes()
        recs.append((t + 50, 4, p + struct.pack("<HHBBBB", dt, dt, 0, 0, 1, 1)))
    for sub, scale, centre in ((5, np.float32(0.00106526), 0), (6, np.float32(0.0047884), -2048)):
        for i in range(50):  # sensor_*_fifo: 16 samples at 8 kHz (125 µs) per message
            t = t0 + 1000 + 2000 * i
            xyz = rng.integers(-300, 300, (3, 32)).astype("<i2") + np.int16(centre)
            n = 16
            p = struct.pack("<QQIffBB", t + 40, t, 3, 125.0, scale, n, 0)
            recs.append((t + 40, sub, p + xyz.tobytes()))
    for i in range(5):
        t = t0 + 1_000_000 * i
        recs.append((t, 7, struct.pack("<QB", t, 1)))  # trailing padding not logged
    recs.sort(key=lambda r: r[0])
    return recs


SUBSCRIPTIONS = [  # (multi_id, name), index = msg_id
    (0, "sensor_combined"), (0, "sensor_gyro"), (1, "sensor_gyro"), (0, "sensor_accel"),
    (0, "vehicle_imu"), (0, "sensor_gyro_fifo"), (0, "sensor_accel_fifo"), (0, "vehicle_status"),
]


def write_ulog(path):
    rng = np.random.default_rng(20)
    out = io.BytesIO()
    out.write(b"ULog\x01\x12\x35" + bytes([1]) + struct.pack("<Q", 4_900_000))
    out.write(ulog_msg("B", bytes(8) + bytes(8) + bytes(24)))
    for name, fields in ULOG_FORMATS.items():
        out.write(ulog_msg("F", f"{name}:{fields}".encode()))
    key = b"char[12] sys_name"
    out.write(ulog_msg("I", bytes([len(key)]) + key + b"gyrokit test"))
    key = b"int32_t BAT_N_CELLS"
    out.write(ulog_msg("P", bytes([len(key)]) + key + struct.pack("<i", 4)))
    for msg_id, (multi, name) in enumerate(SUBSCRIPTIONS):
        out.write(ulog_msg("A", struct.pack("<BH", multi, msg_id) + name.encode()))
    for k, (t, sub, payload) in enumerate(ulog_records(rng)):
        out.write(ulog_msg("D", struct.pack("<H", sub) + payload))
        if k == 500:
            out.write(ulog_msg("L", bytes([ord("6")]) + struct.pack("<Q", t) + b"a log line"))
            out.write(ulog_msg("O", struct.pack("<H", 20)))
        if k == 700:
            out.write(ulog_msg("S", bytes([0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12])))
    path.write_bytes(out.getvalue())


def ulog_head(names, subscriptions, incompat=0):
    """Header, flag bits, the formats of `names` and the subscriptions [(multi_id, name)]; the
    byte where the flag bits' appended offsets are."""
    out = bytearray(b"ULog\x01\x12\x35" + bytes([1]) + struct.pack("<Q", 1_000_000))
    appended_at = len(out) + 3 + 16
    out += ulog_msg("B", bytes(8) + bytes([incompat]) + bytes(7) + bytes(24))
    for name in names:
        out += ulog_msg("F", f"{name}:{ULOG_FORMATS[name]}".encode())
    for msg_id, (multi, name) in enumerate(subscriptions):
        out += ulog_msg("A", struct.pack("<BH", multi, msg_id) + name.encode())
    return out, appended_at


def point_sample(t, dev, v):
    """A sensor_gyro / sensor_accel payload sampled at t µs (trailing padding not logged)."""
    return struct.pack("<QQI", t + 150, t, dev) + v.astype("<f4").tobytes() + struct.pack("<fI", 41.5, 0) + bytes([0, 0, 0, 1])


def write_ulog_appended(path, reference):
    """ULog appended data (DATA_APPENDED): 50 sensor_gyro messages, the start of a 51st (the log
    cut there), then 49 more at the offset the flag bits give (the spec: appended data may be
    any message of the data section). `reference`: the same 99 whole messages without the cut
    and the flag: pyulog's values from it are the oracle, because pyulog 1.3.0 closes its
    subscriptions at the appended offset and drops the data messages after it."""
    rng = np.random.default_rng(21)
    out, appended_at = ulog_head(["sensor_gyro"], [(0, "sensor_gyro")], incompat=1)
    ref, _ = ulog_head(["sensor_gyro"], [(0, "sensor_gyro")])
    msgs = [ulog_msg("D", struct.pack("<H", 0) + point_sample(5_000_000 + 2500 * i, 1, rng.normal(0, 0.01, 3)))
            for i in range(100)]
    for m in msgs[:50]:
        out += m
    out += msgs[50][:20]
    out[appended_at:appended_at + 8] = struct.pack("<Q", len(out))
    for m in msgs[51:]:
        out += m
    for m in msgs[:50] + msgs[51:]:
        ref += m
    path.write_bytes(bytes(out))
    reference.write_bytes(bytes(ref))


def write_ulog_logged(path):
    """How PX4's default logger keeps IMU topics: vehicle_imu every 500 ms (each a 4 ms
    increment), sensor_gyro / sensor_accel every 1000 ms; sensor_combined with every other
    accelerometer sample invalid (accelerometer_timestamp_relative = 0x7fffffff, accel fields
    zero) and, as instance 1, with an accelerometer offset that varies over the step."""
    rng = np.random.default_rng(22)
    subs = [(0, "vehicle_imu"), (0, "sensor_gyro"), (0, "sensor_accel"), (0, "sensor_combined"), (1, "sensor_combined")]
    out, _ = ulog_head(["vehicle_imu", "sensor_gyro", "sensor_accel", "sensor_combined"], subs)
    recs = []
    t0 = 5_000_000
    for i in range(20):
        t = t0 + 500_000 * i
        da = (rng.normal(0, 0.01, 3) * 4e-3).astype("<f4")
        dv = (rng.normal([0, 0, -9.81], 0.05) * 4e-3).astype("<f4")
        p = struct.pack("<QQII", t + 50, t, 7, 1) + da.tobytes() + dv.tobytes()
        recs.append((t + 50, 0, p + struct.pack("<HHBBBB", 4000, 4000, 0, 0, 1, 1)))
    for i in range(10):
        t = t0 + 100 + 1_000_000 * i
        recs.append((t + 150, 1, point_sample(t, 1, rng.normal(0, 0.01, 3))))
        recs.append((t + 160, 2, point_sample(t + 10, 7, rng.normal([0, 0, -9.81], 0.05))))
    for sub in (3, 4):
        for i in range(60):
            t = t0 + 200 + 4000 * i
            g = rng.normal(0, 0.01, 3).astype("<f4")
            a = rng.normal([0, 0, -9.81], 0.05).astype("<f4")
            rel = -1000 - 30 * i if sub == 4 else (0x7FFFFFFF if i % 2 else -120)
            if rel == 0x7FFFFFFF:
                a = np.zeros(3, "<f4")
            p = struct.pack("<Q", t) + g.tobytes() + struct.pack("<Ii", 4000, rel) + a.tobytes()
            recs.append((t, sub, p + struct.pack("<IBBBB", 4000, 0, 0, 1, 1)))
    recs.sort(key=lambda r: r[0])
    for _, sub, payload in recs:
        out += ulog_msg("D", struct.pack("<H", sub) + payload)
    path.write_bytes(bytes(out))


def f32(values):
    return [float(np.float32(v)) for v in values]


def ulog_expected(path):
    """The IMU series as pyulog reads them, in gyrokit's conventions (see SOURCES.md)."""
    from pyulog import ULog

    log = ULog(str(path))
    found, topics = {}, []
    for d in log.data_list:
        name = d.name if d.multi_id == 0 else f"{d.name}:{d.multi_id}"
        x = d.data
        n = len(x["timestamp"])
        s = None
        if d.name == "sensor_combined":
            s = {"stamp_ns": [int(t) * 1000 for t in x["timestamp"]],
                 "gyro": list(zip(*(f32(x[f"gyro_rad[{k}]"]) for k in range(3)))),
                 "accel": list(zip(*(f32(x[f"accelerometer_m_s2[{k}]"]) for k in range(3))))}
        elif d.name in ("sensor_gyro", "sensor_accel"):
            key = "gyro" if d.name == "sensor_gyro" else "accel"
            s = {"stamp_ns": [int(t) * 1000 for t in x["timestamp_sample"]],
                 key: list(zip(*(f32(x[a]) for a in "xyz")))}
        elif d.name == "vehicle_imu":
            s = {"stamp_ns": [int(t) * 1000 for t in x["timestamp_sample"]],
                 "gyro": [[float(x[f"delta_angle[{k}]"][i]) / (int(x["delta_angle_dt"][i]) * 1e-6) for k in range(3)] for i in range(n)],
                 "accel": [[float(x[f"delta_velocity[{k}]"][i]) / (int(x["delta_velocity_dt"][i]) * 1e-6) for k in range(3)] for i in range(n)]}
        elif d.name.endswith("_fifo"):
            key = "gyro" if "gyro" in d.name else "accel"
            stamps, vals = [], []
            for i in range(n):
                m, dt, scale = int(x["samples"][i]), float(x["dt"][i]), float(x["scale"][i])
                for j in range(m):
                    stamps.append(int(x["timestamp_sample"][i]) * 1000 - round((m - 1 - j) * dt * 1000))
                    vals.append([float(int(x[f"{a}[{j}]"][i])) * scale for a in "xyz"])
            s = {"stamp_ns": stamps, key: vals}
        samples = len(s["stamp_ns"]) if s else 0
        topics.append({"name": name, "type": d.name, "count": n, "samples": samples})
        if s:
            found[name] = s
    return log, topics, found


def main_small():
    imu0 = series(1, 200, gap_at=100)
    imu1 = series(2, 80)
    swapped = series(3, 200, swap_at=50)
    plain = series(4, 200)
    status = status_series(20)
    all_series = {"imu0_gap": imu0, "imu1": imu1, "imu0_swap": swapped, "imu0_plain": plain}
    files = {}

    def imus_entry(fmt, imus, imu_type, status_type, names):
        topics = [{"name": t, "type": imu_type, "count": len(s["stamp_ns"])} for t, s in imus.items()]
        if status_type:
            topics.append({"name": "/status", "type": status_type, "count": len(status["log_ns"])})
        return {"format": fmt, "topics": topics, "default_topic": "/imu0", "series": names}

    two = {"/imu0": imu0, "/imu1": imu1}
    names2 = {"/imu0": "imu0_gap", "/imu1": "imu1"}
    for name, comp in (("ros1_lz4.bag", Bag1Writer.CompressionFormat.LZ4), ("ros1_bz2.bag", Bag1Writer.CompressionFormat.BZ2), ("ros1_none.bag", None)):
        imus = {"/imu0": swapped} if name == "ros1_bz2.bag" else two
        names = {"/imu0": "imu0_swap"} if name == "ros1_bz2.bag" else names2
        write_ros1(OUT / name, comp, imus, status)
        files[name] = imus_entry("ros1", imus, "sensor_msgs/Imu", "std_msgs/String", names)
    write_rosbags_mcap(OUT / "ros2_rosbags.mcap", two, status)
    files["ros2_rosbags.mcap"] = imus_entry("mcap", two, "sensor_msgs/msg/Imu", "std_msgs/msg/String", names2)
    for name, comp, summary, chunked in (
        ("ros2_zstd.mcap", CompressionType.ZSTD, True, True),
        ("ros2_lz4.mcap", CompressionType.LZ4, True, True),
        ("ros2_none.mcap", CompressionType.NONE, True, True),
        ("ros2_zstd_nosummary.mcap", CompressionType.ZSTD, False, True),
        ("ros2_unchunked.mcap", CompressionType.NONE, True, False),
        ("ros2_unchunked_nosummary.mcap", CompressionType.NONE, False, False),
    ):
        imus = {"/imu0": plain, "/imu1": imu1}
        write_mcap_ros2(OUT / name, comp, summary, chunked, imus, status)
        files[name] = imus_entry("mcap", imus, "sensor_msgs/msg/Imu", "std_msgs/msg/String", {"/imu0": "imu0_plain", "/imu1": "imu1"})
    # One topic after the other: their chunks are apart, and an indexed read skips the other's.
    late = series(5, 200, t0=T0 + 10**9)
    split = {"/imu0": late, "/imu1": imu1}
    all_series["imu0_late"] = late
    names_split = {"/imu0": "imu0_late", "/imu1": "imu1"}
    write_mcap_ros2(OUT / "ros2_zstd_split.mcap", CompressionType.ZSTD, True, True, split, status)
    files["ros2_zstd_split.mcap"] = imus_entry("mcap", split, "sensor_msgs/msg/Imu", "std_msgs/msg/String", names_split)
    write_ros1(OUT / "ros1_lz4_split.bag", Bag1Writer.CompressionFormat.LZ4, split, status)
    files["ros1_lz4_split.bag"] = imus_entry("ros1", split, "sensor_msgs/Imu", "std_msgs/String", names_split)
    for variant in ("norepeat", "chunkindex", "tail"):
        name = f"ros2_{variant}.mcap"
        write_mcap_variant(OUT / name, {"/imu0": plain}, variant)
        files[name] = imus_entry("mcap", {"/imu0": plain}, "sensor_msgs/msg/Imu", None, {"/imu0": "imu0_plain"})
    write_mcap_ros1(OUT / "ros1_in.mcap", two)
    files["ros1_in.mcap"] = imus_entry("mcap", two, "sensor_msgs/Imu", None, names2)
    # Covariances flagging "not provided": not in `files` (their tables leave out what is
    # flagged), listed under "flagged" with the series they were written from.
    flagged = flagged_series(6, 200)
    all_series["imu0_flagged"] = flagged
    only = {"/imu0": flagged}
    write_ros1(OUT / "ros1_flagged.bag", Bag1Writer.CompressionFormat.LZ4, only, status)
    write_mcap_ros2(OUT / "ros2_flagged.mcap", CompressionType.LZ4, True, True, only, status)
    write_mcap_ros1(OUT / "ros1_in_flagged.mcap", only)
    flagged_files = {name: {"topic": "/imu0", "series": "imu0_flagged"}
                     for name in ("ros1_flagged.bag", "ros2_flagged.mcap", "ros1_in_flagged.mcap")}

    # ROS 2 bags in SQLite: as Humble writes them (no definitions), as rosbags (Iron-like, with
    # definitions; 1024-byte pages and an IMU topic of frame ids longer than a page, so that
    # IMU rows spill onto overflow pages), with messages zstd-compressed one by one; and the
    # rosbags bag's messages in MCAP, which must read the same.
    db3_imu = series(6, 2000)
    long_imu = series(7, 60, t0=T0 + 7 * STEP // 3)
    all_series["db3_imu0"] = db3_imu
    all_series["db3_long"] = long_imu
    camera = camera_series(12)
    camera_topic = {"name": "/camera", "type": "sensor_msgs/msg/CompressedImage", "count": 12}
    db3_sets = (
        ("ros2_humble.db3", {"/imu0": db3_imu, "/imu1": imu1}, {"/imu0": "db3_imu0", "/imu1": "imu1"}, (), False),
        ("ros2_rosbags.db3", {"/imu0": db3_imu, "/imu_long": long_imu}, {"/imu0": "db3_imu0", "/imu_long": "db3_long"}, ("/imu_long",), False),
        ("ros2_zstd_msg.db3", {"/imu0": db3_imu}, {"/imu0": "db3_imu0"}, (), True),
    )
    for name, imus, names, long_frames, compression in db3_sets:
        write_ros2_bag(OUT / name, imus, status, camera, StoragePlugin.SQLITE3, long_frames, compression)
        if name == "ros2_humble.db3":
            db3_rewrite(OUT / name, humble=True)
        if name == "ros2_rosbags.db3":
            db3_rewrite(OUT / name, page_size=1024)
        files[name] = imus_entry("ros2-db3", imus, "sensor_msgs/msg/Imu", "std_msgs/msg/String", names)
        files[name]["topics"].append(camera_topic)
    db3_late_topics(OUT / "ros2_humble.db3", OUT / "ros2_late_topics.db3", 30)
    late_entry = json.loads(json.dumps(files["ros2_humble.db3"]))
    late_entry["topics"] += [{"name": f"/unused{k}", "type": "std_msgs/msg/String", "count": 0} for k in range(30)]
    files["ros2_late_topics.db3"] = late_entry
    twin = db3_sets[1]
    write_ros2_bag(OUT / "ros2_db3_twin.mcap", twin[1], status, camera, StoragePlugin.MCAP, twin[3])
    files["ros2_db3_twin.mcap"] = imus_entry("mcap", twin[1], "sensor_msgs/msg/Imu", "std_msgs/msg/String", twin[2])
    files["ros2_db3_twin.mcap"]["topics"].append(camera_topic)
    # The flagged messages in a .db3 too (its reader keeps the covariances' flags as the others).
    write_ros2_bag(OUT / "ros2_flagged.db3", only, status, camera_series(0), StoragePlugin.SQLITE3)
    flagged_files["ros2_flagged.db3"] = {"topic": "/imu0", "series": "imu0_flagged"}

    write_ulog(OUT / "px4.ulg")
    _, topics, found = ulog_expected(OUT / "px4.ulg")
    for name, s in found.items():
        all_series["ulog:" + name] = s
    files["px4.ulg"] = {"format": "ulog", "topics": topics, "default_topic": "sensor_gyro_fifo",
                        "series": {name: "ulog:" + name for name in found}}
    with tempfile.TemporaryDirectory() as tmp:
        reference = pathlib.Path(tmp) / "appended_reference.ulg"
        write_ulog_appended(OUT / "px4_appended.ulg", reference)
        oracle = {"px4_appended.ulg": ulog_expected(reference)}
    write_ulog_logged(OUT / "px4_logged.ulg")
    oracle["px4_logged.ulg"] = ulog_expected(OUT / "px4_logged.ulg")
    for name, default in (("px4_appended.ulg", "sensor_gyro"), ("px4_logged.ulg", "sensor_combined")):
        _, topics, found = oracle[name]
        stem = name.split(".")[0]
        if name == "px4_logged.ulg":
            # Its accelerometer samples are half invalid: gyrokit reads the gyro alone.
            found["sensor_combined"].pop("accel")
        for topic, s in found.items():
            all_series[f"{stem}:{topic}"] = s
        files[name] = {"format": "ulog", "topics": topics, "default_topic": default,
                       "series": {topic: f"{stem}:{topic}" for topic in found}}
    for s in all_series.values():
        s.pop("orientation", None)
        s.pop("covariance", None)
    (OUT / "expected.json").write_text(json.dumps({"series": all_series, "files": files, "flagged": flagged_files},
                                                  separators=(",", ":")))
    for name in sorted(files) + sorted(flagged_files):
        print(f"{name}: {os.path.getsize(OUT / name)} bytes")


def main_big(path, megabytes, compression="zstd"):
    """A large MCAP of one 400 Hz ROS 2 IMU topic, zstd chunks of 1 MiB (the writer's default).

    Values as a MEMS IMU driver gives them: gyro and accel quantized (int16 counts times a scale,
    as float64), orientation from a filter (full float64), constant covariances; each message
    differs, so the chunks compress as real IMU data does (about 2:1).
    """
    imu_def = TS2.generate_msgdef(IMU, ros_version=2)[0]
    encode = serialize_dynamic("sensor_msgs/msg/Imu", imu_def)["sensor_msgs/msg/Imu"]
    s = series(9, 3)
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    templates = [bytearray(encode(ros2_imu_dict(s, i))) for i in range(3)]
    # CDR offsets (after the 4-byte header): stamp 0, frame_id 8 ("imu_linkN" + NUL, 14 bytes),
    # orientation 24, angular_velocity 128, linear_acceleration 224.
    rng = np.random.default_rng(9)
    with open(path, "wb") as f:
        w = McapWriter(f, compression=CompressionType[compression.upper()])
        w.start(profile="ros2", library="gyrokit make_logs.py")
        schema = w.register_schema("sensor_msgs/msg/Imu", "ros2msg", imu_def.encode())
        chan = w.register_channel("/imu0", "cdr", schema)
        i = 0
        while f.tell() < megabytes * 1_000_000:
            gyro = np.round(rng.normal(0, 0.01, (10_000, 3)) / 1.0653e-3) * 1.0653e-3
            accel = np.round(rng.normal([0, 0, 9.81], 0.05, (10_000, 3)) / 2.394e-3) * 2.394e-3
            quat = rng.normal(0, 1, (10_000, 4))
            for k in range(10_000):
                t = T0 + STEP * i
                data = templates[i % 3]
                struct.pack_into("<iI", data, 4, *divmod(t, 1_000_000_000))
                struct.pack_into("<4d", data, 4 + 24, *quat[k])
                struct.pack_into("<3d", data, 4 + 128, *gyro[k])
                struct.pack_into("<3d", data, 4 + 224, *accel[k])
                w.add_message(chan, log_time=t + LATENCY, data=bytes(data), publish_time=t + LATENCY)
                i += 1
        w.finish()
    print(f"{path}: {os.path.getsize(path)} bytes, {i} messages")


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "--big":
        main_big(sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 300,
                 sys.argv[4] if len(sys.argv) > 4 else "zstd")
    else:
        main_small()

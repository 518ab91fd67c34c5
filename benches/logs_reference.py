"""Times the Python readers on an MCAP of ROS 2 IMU messages: each reads the file and keeps the
header stamp, angular_velocity and linear_acceleration of every message of one topic (what
gyrokit's parse_log gives). Prints one JSON line per reader: {"reader", "version", "seconds",
"messages", "mb_per_s", "checksum"}.

    target/venv/bin/python benches/logs_reference.py FILE.mcap [TOPIC] [READER ...]

READER: rosbags (rosbags.rosbag2.Reader + its CDR deserializer) and mcap (mcap's make_reader
with mcap-ros2-support's DecoderFactory, iter_decoded_messages); both by default. The file is
made by tests/data/logs/make_logs.py --big.

READER czstd is no reader: the C reference decoder (libzstd, through python-zstandard) alone,
decompressing every zstd chunk of the file held in memory, no message read, best of 3. It
prints {"reader", "version", "seconds", "mb_per_s" (of the file), "out_mb_per_s"}: the speed a
decoder as fast as C reaches on the file in one thread, natively.
"""

import json
import os
import sys
import time
from importlib.metadata import version


def with_rosbags(path, topic):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    stamps, gx, gy, gz, ax, ay, az = [], [], [], [], [], [], []
    with Reader(path) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        for conn, _, raw in reader.messages(connections=conns):
            m = store.deserialize_cdr(raw, conn.msgtype)
            s = m.header.stamp
            stamps.append(s.sec * 1_000_000_000 + s.nanosec)
            w, a = m.angular_velocity, m.linear_acceleration
            gx.append(w.x), gy.append(w.y), gz.append(w.z)
            ax.append(a.x), ay.append(a.y), az.append(a.z)
    return version("rosbags"), stamps, gx, az


def with_mcap(path, topic):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    stamps, gx, gy, gz, ax, ay, az = [], [], [], [], [], [], []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, _, _, m in reader.iter_decoded_messages(topics=[topic]):
            s = m.header.stamp
            stamps.append(s.sec * 1_000_000_000 + s.nanosec)
            w, a = m.angular_velocity, m.linear_acceleration
            gx.append(w.x), gy.append(w.y), gz.append(w.z)
            ax.append(a.x), ay.append(a.y), az.append(a.z)
    return version("mcap") + " + mcap-ros2-support " + version("mcap-ros2-support"), stamps, gx, az


def with_czstd(path):
    import zstandard
    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader

    chunks = []
    with open(path, "rb") as f:
        for rec in StreamReader(f, emit_chunks=True).records:
            if isinstance(rec, Chunk) and rec.compression == "zstd":
                chunks.append((rec.data, rec.uncompressed_size))
    d = zstandard.ZstdDecompressor()
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        for data, size in chunks:
            d.decompress(data, max_output_size=size)
        best = min(best, time.perf_counter() - t)
    out = sum(size for _, size in chunks)
    return {
        "reader": "czstd", "version": "libzstd " + ".".join(map(str, zstandard.ZSTD_VERSION)) + f" (python-zstandard {version('zstandard')})",
        "seconds": best, "chunks": len(chunks), "mb_per_s": os.path.getsize(path) / 1e6 / best,
        "out_mb_per_s": out / 1e6 / best,
    }


def main():
    path = sys.argv[1]
    topic = sys.argv[2] if len(sys.argv) > 2 else "/imu0"
    readers = sys.argv[3:] or ["rosbags", "mcap"]
    size = os.path.getsize(path)
    for name in readers:
        if name == "czstd":
            print(json.dumps(with_czstd(path)), flush=True)
            continue
        fn = {"rosbags": with_rosbags, "mcap": with_mcap}[name]
        t = time.perf_counter()
        version, stamps, gx, az = fn(path, topic)
        seconds = time.perf_counter() - t
        print(json.dumps({
            "reader": name, "version": version, "seconds": seconds, "messages": len(stamps),
            "mb_per_s": size / 1e6 / seconds,
            "checksum": [stamps[-1] - stamps[0], sum(gx), sum(az)],
        }), flush=True)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Re-writes a ROS 2 bag (MCAP) with writers that are not mimesis's: the `mcap` package's
Writer (Foxglove's reference implementation) with zstd or lz4 chunk compression, every message
decoded and encoded again by the `rosbags` CDR serializer and its ROS 2 Humble types, the schemas
being rosbags' own message definitions. What the fixtures beside it are (SOURCES.md) and docs/formats.md measures.

    pip install --user mcap zstandard lz4 rosbags
    python3 outside_writer.py SRC.mcap DST.mcap {zstd,lz4} [--frames N] [--chunk-size BYTES]

`--frames N` keeps the first N messages of each topic (a small fixture).
"""

import argparse
import sys

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from rosbags.typesys import Stores, get_typestore

QOS = (
    "- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n"
    "  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n"
    "  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n"
    "  liveliness: 1\n"
    "  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n"
    "  avoid_ros_namespace_conventions: false"
)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("compression", choices=["zstd", "lz4"])
    ap.add_argument("--frames", type=int, default=None)
    ap.add_argument("--chunk-size", type=int, default=1024 * 1024)
    a = ap.parse_args()
    ts = get_typestore(Stores.ROS2_HUMBLE)
    comp = CompressionType.ZSTD if a.compression == "zstd" else CompressionType.LZ4
    with open(a.src, "rb") as f, open(a.dst, "wb") as out:
        w = Writer(out, chunk_size=a.chunk_size, compression=comp)
        w.start(profile="ros2", library="mcap python + rosbags (outside_writer.py)")
        channels, counts = {}, {}
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            topic, msgtype = channel.topic, schema.name
            n = counts.get(topic, 0)
            if a.frames is not None and n >= a.frames:
                continue
            counts[topic] = n + 1
            if topic not in channels:
                msgdef, _ = ts.generate_msgdef(msgtype, ros_version=2)
                sid = w.register_schema(name=msgtype, encoding="ros2msg", data=msgdef.encode())
                channels[topic] = w.register_channel(
                    topic=topic,
                    message_encoding="cdr",
                    schema_id=sid,
                    metadata={"offered_qos_profiles": QOS},
                )
            msg = ts.deserialize_cdr(message.data, msgtype)
            w.add_message(
                channel_id=channels[topic],
                log_time=message.log_time,
                data=bytes(ts.serialize_cdr(msg, msgtype)),
                publish_time=message.publish_time,
                sequence=n,
            )
        w.add_metadata("rosbag2", {"serialized_bag_info": "", "ROS_DISTRO": "humble"})
        w.finish()
    print(f"{a.dst}: {a.compression} chunks, messages per topic {counts}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

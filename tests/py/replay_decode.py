"""Decodes every message of every channel of an MCAP file with the Python `mcap` reader and
`mcap-ros2-support` (from the schema text stored in the file alone) and prints, as JSON, what
the Rust tests compare with the engine's own results.

Usage: replay_decode.py FILE.mcap  ->  JSON on stdout:
Floats of our messages are given as their IEEE bit patterns, so comparisons are exact.
  {"profile", "library", "statistics": {...}, "channels": [{topic, schema, encoding, metadata,
   count}], "messages": {topic: [decoded summary per message, in file order]}}
"""

import json
import struct
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def bits(x):
    """A float64 as its IEEE bit pattern (exact through JSON)."""
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def stamp(header):
    return [header.stamp.sec, header.stamp.nanosec, header.frame_id]


def summarise(schema_name, msg, log_time, publish_time):
    """What the tests compare: times, header, and the payload fields that matter."""
    out = {"log_time": log_time, "publish_time": publish_time}
    if hasattr(msg, "header"):
        out["header"] = stamp(msg.header)
    if schema_name == "contour_grouping_msgs/msg/ContourArray":
        out["width"] = msg.width
        out["height"] = msg.height
        out["detections"] = [
            {
                "model": d.model,
                "score": bits(d.score),
                "bbox": [bits(v) for v in d.bbox],
                "segments": [
                    [[bits(v) for v in s.a], [bits(v) for v in s.b], s.support, bits(s.strength)]
                    for s in d.segments
                ],
                "skeleton": [[bits(p.x), bits(p.y), bits(p.r)] for p in d.skeleton],
            }
            for d in msg.detections
        ]
    elif schema_name == "visualization_msgs/msg/MarkerArray":
        out["markers"] = [
            {"ns": m.ns, "id": m.id, "type": m.type, "action": m.action,
             "points": len(m.points), "header": stamp(m.header), "text": m.text}
            for m in msg.markers
        ]
    elif schema_name == "sensor_msgs/msg/Image":
        out["image"] = [msg.width, msg.height, msg.encoding, msg.step, len(msg.data)]
    elif schema_name == "sensor_msgs/msg/CompressedImage":
        out["image"] = [msg.format, len(msg.data)]
    elif schema_name == "geometry_msgs/msg/PoseStamped":
        out["pose"] = [msg.pose.position.x, msg.pose.position.y]
    return out


def main(path):
    result = {"channels": [], "messages": {}}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        result["profile"] = header.profile
        result["library"] = header.library
        summary = reader.get_summary()
        stats = summary.statistics
        result["statistics"] = {
            "message_count": stats.message_count,
            "channel_count": stats.channel_count,
            "chunk_count": stats.chunk_count,
            "metadata_count": stats.metadata_count,
            "channel_message_counts": {
                summary.channels[k].topic: v for k, v in stats.channel_message_counts.items()
            },
        }
        for cid, ch in sorted(summary.channels.items()):
            schema = summary.schemas.get(ch.schema_id)
            result["channels"].append({
                "topic": ch.topic,
                "schema": schema.name if schema else "",
                "schema_encoding": schema.encoding if schema else "",
                "encoding": ch.message_encoding,
                "metadata": dict(ch.metadata),
            })
        result["metadata"] = {
            m.name: dict(m.metadata) for m in reader.iter_metadata()
        }
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            result["messages"].setdefault(channel.topic, []).append(
                summarise(schema.name, decoded, message.log_time, message.publish_time)
            )
    json.dump(result, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])

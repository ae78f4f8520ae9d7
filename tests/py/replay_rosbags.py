"""Opens a bag with `rosbags` (as a rosbag2 bag: a directory with metadata.yaml, or a .mcap
file), registers every message type from the definitions stored in the bag, deserialises
every message with rosbags' own CDR code and prints a JSON summary:
  {"topics": {topic: {"type", "count"}}, "message_count",
   "contours": [[log_time, sec, nanosec, frame_id, [[model, score, bbox, n_segments,
                 n_skeleton], ...]], ...],
   "images": [[topic, log_time, sec, nanosec, width, height], ...]}

Usage: replay_rosbags.py BAG
"""

import json
import sys
from pathlib import Path

from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore, get_types_from_msg


def main(path):
    store = get_typestore(Stores.ROS2_JAZZY)
    out = {"topics": {}, "contours": [], "images": []}
    with Reader(Path(path)) as reader:
        types = {}
        for c in reader.connections:
            if c.msgdef.data and c.msgtype not in store.types:
                types.update(get_types_from_msg(c.msgdef.data.split("=" * 80)[0], c.msgtype))
                # The dependencies follow the main definition, each after a separator line.
                for part in c.msgdef.data.split("=" * 80)[1:]:
                    head, _, body = part.strip("\n").partition("\n")
                    name = head.removeprefix("MSG: ").strip()
                    pkg, _, msg = name.partition("/")
                    full = f"{pkg}/msg/{msg}"
                    if full not in store.types:
                        types.update(get_types_from_msg(body, full))
        store.register(types)
        out["message_count"] = reader.message_count
        for c in reader.connections:
            t = out["topics"].setdefault(c.topic, {"type": c.msgtype, "count": 0})
            t["count"] += c.msgcount
        for conn, timestamp, raw in reader.messages():
            msg = store.deserialize_cdr(raw, conn.msgtype)
            if conn.msgtype == "contour_grouping_msgs/msg/ContourArray":
                out["contours"].append([
                    timestamp, msg.header.stamp.sec, msg.header.stamp.nanosec,
                    msg.header.frame_id,
                    [[d.model, d.score, d.bbox.tolist(), len(d.segments), len(d.skeleton)]
                     for d in msg.detections],
                ])
            elif conn.msgtype in ("sensor_msgs/msg/Image",):
                out["images"].append([conn.topic, timestamp, msg.header.stamp.sec,
                                      msg.header.stamp.nanosec, msg.width, msg.height])
            elif conn.msgtype == "sensor_msgs/msg/CompressedImage":
                out["images"].append([conn.topic, timestamp, msg.header.stamp.sec,
                                      msg.header.stamp.nanosec, msg.format, len(msg.data)])
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])

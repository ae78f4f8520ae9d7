"""A real ROS 2 Jazzy rclpy peer of the contour_grouping node, driven by a JSON manifest.

Usage: python node_peer.py MANIFEST.json OUT.json

The manifest (written by the Rust test) lists frames to publish, as sensor_msgs/Image or
sensor_msgs/CompressedImage with every field given (so bad frames are bad on purpose), and
the node's output topics to listen to. The peer waits until the node is discovered, then
publishes the frames in order at most `rate_hz` per second; after a frame marked
`expect_reply` it waits for the node's markers with that frame's stamp (republishing it up to
`retries` times if a best-effort frame was lost) before the next one.

OUT.json gets everything received, field by field, for the Rust side to check:
  markers:   [{stamp, markers: [{frame_id, stamp, ns, id, type, action, pose, scale,
                                  points, text}]}]
  contours:  [{stamp, frame_id, width, height, processing_ms, detections: [{model, score,
                bbox, segments: [{a, b, support, strength}], skeleton: [[x, y, r]]}]}]
  particles: [{stamp, frame_id, poses: [[x, y, z, qx, qy, qz, qw]]}]
  path:      [{stamp, frame_id, poses: [[x, y, z, qx, qy, qz, qw]]}]
  topics:    the node's topic names and types as the ROS graph shows them
"""

import json
import sys
import time

import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Path
from sensor_msgs.msg import CompressedImage, Image
from visualization_msgs.msg import MarkerArray


def stamp_of(header):
    return [header.stamp.sec, header.stamp.nanosec]


def pose7(p):
    return [p.position.x, p.position.y, p.position.z,
            p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w]


def marker_dict(m):
    return {
        "frame_id": m.header.frame_id, "stamp": stamp_of(m.header), "ns": m.ns, "id": m.id,
        "type": m.type, "action": m.action, "pose": pose7(m.pose),
        "scale": [m.scale.x, m.scale.y, m.scale.z],
        "points": [[p.x, p.y, p.z] for p in m.points], "text": m.text,
    }


def contours_dict(msg):
    return {
        "stamp": stamp_of(msg.header), "frame_id": msg.header.frame_id,
        "width": msg.width, "height": msg.height, "processing_ms": msg.processing_ms,
        "detections": [{
            "model": d.model, "score": d.score, "bbox": [float(v) for v in d.bbox],
            "segments": [{"a": [float(v) for v in s.a], "b": [float(v) for v in s.b],
                          "support": s.support, "strength": s.strength} for s in d.segments],
            "skeleton": [[p.x, p.y, p.r] for p in d.skeleton],
        } for d in msg.detections],
    }


def build(frame):
    data = open(frame["file"], "rb").read()
    if frame["kind"] == "compressed":
        msg = CompressedImage()
        msg.format = frame["format"]
    else:
        msg = Image()
        msg.width, msg.height = frame["width"], frame["height"]
        msg.encoding, msg.step = frame["encoding"], frame["step"]
        msg.is_bigendian = frame.get("is_bigendian", 0)
    msg.data = data
    msg.header.frame_id = frame["frame_id"]
    msg.header.stamp = Time(sec=frame["sec"], nanosec=frame["nanosec"])
    return msg


def main():
    manifest = json.load(open(sys.argv[1]))
    out_path = sys.argv[2]
    rclpy.init()
    node = rclpy.create_node(manifest.get("peer_name", "cg_test_peer"))
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                          history=HistoryPolicy.KEEP_LAST)
    got = {"markers": [], "contours": [], "particles": [], "path": []}
    listen = manifest["listen"]
    subs = []
    if "markers" in listen:
        subs.append(node.create_subscription(MarkerArray, listen["markers"], lambda m: got["markers"].append(
            {"stamp": stamp_of(m.markers[0].header) if m.markers else None,
             "markers": [marker_dict(x) for x in m.markers]}), reliable))
    if "contours" in listen:
        from contour_grouping_msgs.msg import ContourArray
        subs.append(node.create_subscription(ContourArray, listen["contours"],
                                             lambda m: got["contours"].append(contours_dict(m)), reliable))
    for key, ty in (("particles", PoseArray), ("path", Path)):
        if key in listen:
            def cb(m, key=key):
                poses = [pose7(p) if key == "particles" else pose7(p.pose) for p in m.poses]
                got[key].append({"stamp": stamp_of(m.header), "frame_id": m.header.frame_id,
                                 "poses": poses})
            subs.append(node.create_subscription(ty, listen[key], cb, reliable))
    pubs = {
        "raw": node.create_publisher(Image, manifest["image_topic"], reliable),
        "compressed": node.create_publisher(CompressedImage, manifest.get("compressed_topic", "unused_compressed"), reliable),
    }
    kinds = {f["kind"] for f in manifest["frames"]}

    # Discovery: the node subscribes to what we publish and publishes what we listen to.
    deadline = time.monotonic() + manifest.get("discovery_timeout_s", 60)
    def discovered():
        ok = all(pubs[k].get_subscription_count() > 0 for k in kinds)
        return ok and all(node.count_publishers(t) > 0 for t in listen.values())
    while not discovered():
        if time.monotonic() > deadline:
            print("peer: node not discovered", file=sys.stderr)
            sys.exit(2)
        rclpy.spin_once(node, timeout_sec=0.1)
    for _ in range(10):  # let the matching settle on both sides
        rclpy.spin_once(node, timeout_sec=0.05)

    period = 1.0 / manifest.get("rate_hz", 10.0)
    last = 0.0
    unanswered = []
    for frame in manifest["frames"]:
        msg = build(frame)
        stamp = [frame["sec"], frame["nanosec"]]
        tries = 0
        while True:
            wait = last + period - time.monotonic()
            if wait > 0:
                rclpy.spin_once(node, timeout_sec=wait)
                continue
            pubs[frame["kind"]].publish(msg)
            last = time.monotonic()
            tries += 1
            if not frame.get("expect_reply"):
                break
            until = last + manifest.get("reply_timeout_s", 20)
            while time.monotonic() < until and not any(m["stamp"] == stamp for m in got["markers"]):
                rclpy.spin_once(node, timeout_sec=0.05)
            if any(m["stamp"] == stamp for m in got["markers"]) or tries > manifest.get("retries", 2):
                break
        if frame.get("expect_reply") and not any(m["stamp"] == stamp for m in got["markers"]):
            unanswered.append(stamp)
    end = time.monotonic() + manifest.get("linger_s", 1.0)
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    got["unanswered"] = unanswered
    got["topics"] = sorted([name, types] for name, types in node.get_topic_names_and_types())
    json.dump(got, open(out_path, "w"))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()

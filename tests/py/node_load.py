"""Load measurement of the contour_grouping node (not a test): an rclpy publisher sends
WIDTHxHEIGHT mono8 frames (a PNG file's pixels, or a moving synthetic pattern) at RATE Hz for
SECONDS, stamped with the publish time, and counts what comes back.

Usage: python node_load.py IMAGE_TOPIC REPLY_TOPIC SECONDS RATE [--png FILE] [--pid PID]
       [--reply-type markers|image]

Prints one JSON line: published, replies, reply fraction, end-to-end latency p50/p99 (ms,
publish -> reply received, same clock), and with --pid the node's CPU seconds and peak RSS.
"""

import argparse
import json
import time

import numpy as np
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from builtin_interfaces.msg import Time
from sensor_msgs.msg import Image
from visualization_msgs.msg import MarkerArray


def proc_stats(pid):
    if pid is None:
        return None
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    ticks = __import__("os").sysconf("SC_CLK_TCK")
    cpu = (int(fields[11]) + int(fields[12])) / ticks
    rss = peak = 0
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
            if line.startswith("VmHWM:"):
                peak = int(line.split()[1])
    return cpu, rss, peak


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("image_topic")
    ap.add_argument("reply_topic")
    ap.add_argument("seconds", type=float)
    ap.add_argument("rate", type=float)
    ap.add_argument("--png")
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--pid", type=int)
    ap.add_argument("--reply-type", default="markers")
    ap.add_argument("--best-effort-reply", action="store_true")
    a = ap.parse_args()

    rclpy.init()
    node = rclpy.create_node("cg_load_peer")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(Image, a.image_topic, qos)
    sent = {}
    latencies = []

    def on_reply(header):
        key = (header.stamp.sec, header.stamp.nanosec)
        if key in sent:
            latencies.append((time.time() - sent.pop(key)) * 1e3)

    reply_qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT
                           if a.best_effort_reply else ReliabilityPolicy.RELIABLE)
    if a.reply_type == "image":
        node.create_subscription(Image, a.reply_topic, lambda m: on_reply(m.header), reply_qos)
    else:
        node.create_subscription(MarkerArray, a.reply_topic,
                                 lambda m: m.markers and on_reply(m.markers[0].header), reply_qos)
    if a.png:
        from PIL import Image as Pil  # optional
        base = np.asarray(Pil.open(a.png).convert("L"))
    else:
        yy, xx = np.mgrid[0:a.height, 0:a.width]
        base = ((xx // 16 + yy // 16) % 2 * 200 + 20).astype(np.uint8)
    h, w = base.shape
    while pub.get_subscription_count() == 0 or node.count_publishers(a.reply_topic) == 0:
        rclpy.spin_once(node, timeout_sec=0.1)
    start_stats = proc_stats(a.pid)
    t0 = time.monotonic()
    n = 0
    period = 1.0 / a.rate
    while time.monotonic() - t0 < a.seconds:
        due = t0 + n * period
        while time.monotonic() < due:
            rclpy.spin_once(node, timeout_sec=max(0.0, due - time.monotonic()))
        msg = Image()
        msg.width, msg.height, msg.encoding, msg.step = w, h, "mono8", w
        msg.data = np.roll(base, n % w, axis=1).tobytes()
        now = time.time()
        msg.header.stamp = Time(sec=int(now), nanosec=int((now % 1) * 1e9))
        msg.header.frame_id = "load"
        sent[(msg.header.stamp.sec, msg.header.stamp.nanosec)] = now
        pub.publish(msg)
        n += 1
    end = time.monotonic() + 2.0
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    end_stats = proc_stats(a.pid)
    lat = sorted(latencies)
    pct = lambda q: lat[min(len(lat) - 1, int(round(q * (len(lat) - 1))))] if lat else None
    out = {"published": n, "replies": len(lat), "reply_fraction": len(lat) / max(n, 1),
           "replies_per_s": len(lat) / a.seconds, "latency_ms_p50": pct(0.5),
           "latency_ms_p99": pct(0.99), "width": w, "height": h}
    if start_stats and end_stats:
        out["node_cpu_s"] = end_stats[0] - start_stats[0]
        out["node_cpu_percent"] = 100 * out["node_cpu_s"] / a.seconds
        out["node_rss_kb"] = end_stats[1]
        out["node_peak_rss_kb"] = end_stats[2]
    print(json.dumps(out))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()

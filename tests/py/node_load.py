"""Load measurement of the contour_grouping node (issue 6; not a test): an rclpy publisher
sends WIDTHxHEIGHT mono8 frames (a PNG file's pixels, a folder of frames, or a moving
synthetic pattern) at RATE Hz for SECONDS, stamped with the publish time, and counts what
comes back. `tests/py/node_load.sh` starts a node and runs this against it.

Usage: python node_load.py IMAGE_TOPIC REPLY_TOPIC SECONDS RATE [--png FILE | --frames DIR]
       [--pid PID] [--reply-type markers|contours|image] [--best-effort-reply]
       [--debug-topic TOPIC [--debug-best-effort]] [--rss-every S]

--frames DIR cycles through DIR/*image.png in name order (e.g. `contour_grouping synth
--frames 30 --out DIR`, a moving object). The stamp of each image is its publish time, and the
reply's header carries it back, so latency = reply received - image stamp (one clock).

Prints one JSON line: published, replies, reply fraction, end-to-end latency p50/p99/max (ms);
with --reply-type contours also the node's own processing time per frame (the message's
processing_ms) p50/p99/max; with --debug-topic the debug images received, their rate and
latency; with --pid the node's CPU seconds and percent over the run, its RSS at the end and
peak (VmHWM), and `series`: [seconds, VmRSS kB, CPU % since the previous sample] every
--rss-every seconds (flat RSS = no leak).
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


def read_png_gray(path):
    """A PNG as a uint8 gray array: with Pillow when it is there (rerun-sdk brings it),
    else decoded here (8-bit gray or RGB(A), non-interlaced; `contour_grouping synth` writes
    8-bit gray)."""
    try:
        from PIL import Image as Pil
        return np.asarray(Pil.open(path).convert("L"))
    except ImportError:
        pass
    import struct
    import zlib
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, color, _, _, interlace = ihdr
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[color]
    assert depth == 8 and interlace == 0, f"{path}: only 8-bit non-interlaced PNGs"
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + w * channels)
    bpp, out = channels, np.zeros((h, w * channels), np.int32)
    for y in range(h):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        prev = out[y - 1] if y else np.zeros(w * channels, np.int32)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) % 256
        else:
            cur = np.zeros_like(line)
            for x in range(w * channels):
                a = cur[x - bpp] if x >= bpp else 0
                b, c = prev[x], prev[x - bpp] if x >= bpp else 0
                if f == 1:
                    pred = a
                elif f == 3:
                    pred = (a + b) // 2
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + pred) % 256
        out[y] = cur
    img = out.reshape(h, w, channels)
    gray = img[..., 0] if channels < 3 else img[..., :3].mean(axis=2)
    return gray.astype(np.uint8)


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
    ap.add_argument("--frames")
    ap.add_argument("--rss-every", type=float, default=5.0)
    ap.add_argument("--debug-topic")
    ap.add_argument("--debug-best-effort", action="store_true")
    a = ap.parse_args()

    rclpy.init()
    node = rclpy.create_node("cg_load_peer")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(Image, a.image_topic, qos)
    sent = {}
    latencies = []
    processing = []
    debug_latencies = []

    def on_reply(header):
        key = (header.stamp.sec, header.stamp.nanosec)
        if key in sent:
            latencies.append((time.time() - sent.pop(key)) * 1e3)

    def on_contours(m):
        processing.append(m.processing_ms)
        on_reply(m.header)

    def on_debug(m):
        s = m.header.stamp
        debug_latencies.append((time.time() - (s.sec + s.nanosec * 1e-9)) * 1e3)

    reply_qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT
                           if a.best_effort_reply else ReliabilityPolicy.RELIABLE)
    if a.reply_type == "image":
        node.create_subscription(Image, a.reply_topic, lambda m: on_reply(m.header), reply_qos)
    elif a.reply_type == "contours":
        from contour_grouping_msgs.msg import ContourArray
        node.create_subscription(ContourArray, a.reply_topic, on_contours, reply_qos)
    else:
        node.create_subscription(MarkerArray, a.reply_topic,
                                 lambda m: m.markers and on_reply(m.markers[0].header), reply_qos)
    if a.debug_topic:
        debug_qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT
                               if a.debug_best_effort else ReliabilityPolicy.RELIABLE)
        node.create_subscription(Image, a.debug_topic, on_debug, debug_qos)
    if a.frames:
        import glob
        files = sorted(glob.glob(f"{a.frames}/*image.png"))
        assert files, f"no *image.png in {a.frames}"
        images = [read_png_gray(f) for f in files]
        base = images[0]
    elif a.png:
        base = read_png_gray(a.png)
        images = None
    else:
        yy, xx = np.mgrid[0:a.height, 0:a.width]
        base = ((xx // 16 + yy // 16) % 2 * 200 + 20).astype(np.uint8)
        images = None
    h, w = base.shape
    while pub.get_subscription_count() == 0 or node.count_publishers(a.reply_topic) == 0:
        rclpy.spin_once(node, timeout_sec=0.1)
    start_stats = proc_stats(a.pid)
    t0 = time.monotonic()
    series = []
    next_rss = t0
    last_cpu = (t0, start_stats[0]) if start_stats else None
    n = 0
    period = 1.0 / a.rate
    while time.monotonic() - t0 < a.seconds:
        due = t0 + n * period
        while time.monotonic() < due:
            rclpy.spin_once(node, timeout_sec=max(0.0, due - time.monotonic()))
        if a.pid is not None and time.monotonic() >= next_rss:
            now_m, (cpu, rss, _) = time.monotonic(), proc_stats(a.pid)
            pct_cpu = 100 * (cpu - last_cpu[1]) / max(now_m - last_cpu[0], 1e-9)
            series.append([round(now_m - t0, 1), rss, round(pct_cpu, 1)])
            last_cpu = (now_m, cpu)
            next_rss += a.rss_every
        msg = Image()
        msg.width, msg.height, msg.encoding, msg.step = w, h, "mono8", w
        if images:
            msg.data = images[n % len(images)].tobytes()
        else:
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
    def pct(values, q):
        v = sorted(values)
        return round(v[min(len(v) - 1, int(round(q * (len(v) - 1))))], 2) if v else None

    lat = latencies
    out = {"published": n, "replies": len(lat), "reply_fraction": len(lat) / max(n, 1),
           "replies_per_s": len(lat) / a.seconds, "latency_ms_p50": pct(lat, 0.5),
           "latency_ms_p99": pct(lat, 0.99), "latency_ms_max": pct(lat, 1.0),
           "width": w, "height": h}
    if processing:
        out.update({"processing_ms_p50": pct(processing, 0.5),
                    "processing_ms_p99": pct(processing, 0.99),
                    "processing_ms_max": pct(processing, 1.0)})
    if a.debug_topic:
        out.update({"debug_images": len(debug_latencies),
                    "debug_images_per_s": len(debug_latencies) / a.seconds,
                    "debug_latency_ms_p50": pct(debug_latencies, 0.5),
                    "debug_latency_ms_p99": pct(debug_latencies, 0.99)})
    if start_stats and end_stats:
        out["node_cpu_s"] = end_stats[0] - start_stats[0]
        out["node_cpu_percent"] = 100 * out["node_cpu_s"] / a.seconds
        out["node_rss_kb"] = end_stats[1]
        out["node_peak_rss_kb"] = end_stats[2]
        out["series"] = series
    print(json.dumps(out))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()

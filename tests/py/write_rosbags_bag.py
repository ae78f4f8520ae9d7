"""Writes a rosbag2 bag (MCAP storage, metadata.yaml version 9) with the `rosbags` library:
the raw 8-bit gray frames FRAME_DIR/frame_NNNN.gray (WIDTH x HEIGHT bytes each) as
sensor_msgs/msg/Image (mono8) on TOPIC, header stamp START_NS + i * STEP_NS, frame_id "cam",
each logged 1 ms after its stamp; and a std_msgs/msg/String on /notes per frame.

Usage: write_rosbags_bag.py FRAME_DIR WIDTH HEIGHT TOPIC START_NS STEP_NS OUT_DIR
"""

import sys
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore


def main(frame_dir, width, height, topic, start_ns, step_ns, out_dir):
    store = get_typestore(Stores.ROS2_JAZZY)
    Image = store.types["sensor_msgs/msg/Image"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    String = store.types["std_msgs/msg/String"]
    frames = sorted(Path(frame_dir).glob("frame_*.gray"))
    with Writer(Path(out_dir), version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        images = writer.add_connection(topic, Image.__msgtype__, typestore=store)
        notes = writer.add_connection("/notes", String.__msgtype__, typestore=store)
        for i, path in enumerate(frames):
            stamp = start_ns + i * step_ns
            data = np.frombuffer(path.read_bytes(), dtype=np.uint8)
            assert data.size == width * height, path
            msg = Image(
                header=Header(stamp=Time(sec=stamp // 10**9, nanosec=stamp % 10**9),
                              frame_id="cam"),
                height=height, width=width, encoding="mono8", is_bigendian=0, step=width,
                data=data,
            )
            log = stamp + 1_000_000
            writer.write(images, log, store.serialize_cdr(msg, Image.__msgtype__))
            note = String(data=f"frame {i}")
            writer.write(notes, log, store.serialize_cdr(note, String.__msgtype__))


if __name__ == "__main__":
    a = sys.argv[1:]
    main(a[0], int(a[1]), int(a[2]), a[3], int(a[4]), int(a[5]), a[6])

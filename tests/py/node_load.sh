#!/usr/bin/env bash
# Load measurement of the live node (issue 6; a measurement, not a test): starts
# `contour_grouping node` (debug image on unless CG_LOAD_DEBUG=0) and an rclpy peer
# (node_load.py) that publishes 640x480 mono8 `synth` frames of a moving bottle in clutter
# at RATE Hz for SECONDS and listens to ~/contours and ~/debug_image; then stops the node
# with SIGINT. Prints the peer's JSON line (rates, end-to-end latency, processing time, CPU
# and RSS series) and the node's final counters (received, processed, dropped, errors).
# Several runs at once need different ROS_DOMAIN_IDs.
#
# Usage: bash tests/py/node_load.sh [SECONDS [RATE]] [-- extra node arguments]
# Environment: CG_PYTHON (a venv with rclpy and the msgs/ package built, see .ci/test),
#   CG_BIN (default $CARGO_TARGET_DIR/release/contour_grouping: build it with
#   `cargo build --release --bin contour_grouping`), ROS_DOMAIN_ID (default 77),
#   CG_LOAD_OUT (keep the frames, node log and JSON there; default a temporary folder),
#   CG_LOAD_DEBUG=0 (debug image off), CG_LOAD_PEER_ARGS (more node_load.py options, e.g.
#   --debug-best-effort).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
seconds=60 rate=30
if [ $# -gt 0 ] && [ "$1" != "--" ]; then seconds=$1; shift; fi
if [ $# -gt 0 ] && [ "$1" != "--" ]; then rate=$1; shift; fi
[ "${1:-}" = "--" ] && shift
bin=${CG_BIN:-${CARGO_TARGET_DIR:-$root/target}/release/contour_grouping}
python=${CG_PYTHON:-$root/.venv/bin/python}
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-77} ROS_DISTRO=jazzy
if [ ! -x "$bin" ]; then
  echo "no binary at $bin (cargo build --release --bin contour_grouping)" >&2
  exit 1
fi
out=${CG_LOAD_OUT:-$(mktemp -d)}
debug=true debug_args=(--debug-topic /load/contour_grouping/debug_image)
if [ "${CG_LOAD_DEBUG:-1}" = "0" ]; then debug=false debug_args=(); fi
read -r -a peer_args <<< "${CG_LOAD_PEER_ARGS:-}"

mkdir -p "$out"

# 30 frames of a bottle moving left to right through line and shape clutter, 640x480.
[ -d "$out/frames" ] || "$bin" synth --object bottle:120,240,220 --velocity 12,0 \
  --frames 30 --width 640 --height 480 --seed 5 --out "$out/frames" > /dev/null

"$bin" --log info,rustdds=warn,ros2_client=warn node --model bottle "$@" \
  --ros-args -r __ns:=/load -p enable_debug_image:=$debug 2> "$out/node.log" &
node=$!
trap 'kill -INT $node 2> /dev/null || true' EXIT
"$python" "$root/tests/py/node_load.py" /load/image /load/contour_grouping/contours \
  "$seconds" "$rate" --frames "$out/frames" --reply-type contours --pid "$node" \
  "${debug_args[@]}" "${peer_args[@]}" | tee "$out/load.json"
kill -INT "$node"
wait "$node"
trap - EXIT
grep "final counters" "$out/node.log" | sed 's/^.*final counters/node final counters/'
echo "frames, node log and load.json in $out"

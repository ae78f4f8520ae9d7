# A camera-rate preset: config/default.yaml with fewer particles and fewer walks, for live use
# (`detect --config config/fast.yaml`, `eval --config ...`; on the node, the same keys with -p
# or in its params file). Every key not given here keeps its default.
#
# Measured on the ETHZ development split (eval --jobs 2, idle 2-core machine, 2026-12-15):
#   defaults:     mean DR@0.4 FPPI 0.683, median 82 ms / p95 225 ms per image-model pair
#   this preset:  mean DR@0.4 FPPI 0.678, median 53 ms / p95 137 ms per image-model pair
filter:
  particles: 50             # the paper's 100 halved: the walks start from verified placements
detection:
  walk_top: 5               # the particle filter walks from the 5 best verified placements

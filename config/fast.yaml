# A camera-rate preset: config/default.yaml with fewer particles, fewer walks and no Hough
# vote seeds, for live use (`detect --config config/fast.yaml`, `eval --config ...`; on the
# node, the same keys with -p or in its params file). Every key not given here keeps its
# default.
#
# Measured on the ETHZ development split (eval --jobs 1: one core, idle 2-core machine,
# 2026-12-18; accuracy on seeds 1 / 2 / 3):
#   defaults:     mean DR@0.4 FPPI 0.906 / 0.903 / 0.903, median 56-76 ms / p95 149-224 ms
#                 per image-model pair
#   this preset:  mean DR@0.4 FPPI 0.891 on all three, median 39-45 ms / p95 99-126 ms
#   (the spread is this VM's speed drifting between runs; with 5 walks instead of 6, on an
#   earlier build: 0.873; with 12 vote seeds and 40 particles, the defaults' 0.906 / 0.903 /
#   0.903 at a median of 44-51 ms)
filter:
  particles: 50             # the paper's 100 halved: the walks start from verified placements
detection:
  walk_top: 6               # the particle filter walks from the 6 best verified placements
  vote_seeds: 0             # seeds from symmetric pairs only (the votes cost about 8 ms a pair)

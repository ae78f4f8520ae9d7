# A camera-rate preset: config/default.yaml with fewer particles, fewer walks and no Hough
# vote seeds, for live use (`detect --config config/fast.yaml`, `eval --config ...`; on the
# node, the same keys with -p or in its params file). Every key not given here keeps its
# default.
#
# Measured on the ETHZ development split (eval, idle 2-core machine, 2026-12-16):
#   defaults:     mean DR@0.4 FPPI 0.903, median 78 ms / p95 210 ms per image-model pair
#   this preset:  mean DR@0.4 FPPI 0.873, median 43 ms / p95 107 ms per image-model pair
#                 (--jobs 1: one core; with one seed per symmetric pair instead of three,
#                 detection.seeds_per_pair 1: 0.835 at 41 ms, measured before the release
#                 build compiled the crate in one codegen unit)
filter:
  particles: 50             # the paper's 100 halved: the walks start from verified placements
detection:
  walk_top: 5               # the particle filter walks from the 5 best verified placements
  vote_seeds: 0             # seeds from symmetric pairs only (the votes cost a fifth of the time)

# A camera-rate preset: config/default.yaml with fewer particles, fewer walks, one seed per
# symmetric pair and no Hough vote seeds, for live use (`detect --config config/fast.yaml`,
# `eval --config ...`; on the node, the same keys with -p or in its params file). Every key
# not given here keeps its default.
#
# Measured on the ETHZ development split (eval --jobs 2, idle 2-core machine, 2026-12-16):
#   defaults:     mean DR@0.4 FPPI 0.864, median 104 ms / p95 282 ms per image-model pair
#   this preset:  mean DR@0.4 FPPI 0.826, median 49 ms / p95 116 ms per image-model pair
filter:
  particles: 50             # the paper's 100 halved: the walks start from verified placements
detection:
  walk_top: 5               # the particle filter walks from the 5 best verified placements
  vote_seeds: 0             # seeds from symmetric pairs only (the votes cost a fifth of the time)
  seeds_per_pair: 1         # one seed per symmetric pair, at its middle center point

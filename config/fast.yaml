# A camera-rate preset: config/default.yaml with half the particles and no Hough vote seeds,
# for live use (`detect --config config/fast.yaml`, `eval --config ...`; on the node, the
# same keys with -p or in its params file). Every key not given here keeps its default.
#
# Measured on the ETHZ development split (eval --jobs 1: one core, 2026-12-18/19; accuracy
# on seeds 1 / 2 / 3):
#   defaults:     mean DR@0.4 FPPI 0.914 / 0.914 / 0.914 (2026-12-20, nms_containment 0.9;
#                 0.910 / 0.907 / 0.907 with 0.8)
#   this preset:  mean DR@0.4 FPPI 0.893 / 0.899 / 0.896 (2026-12-20, the same with
#                 overshoot_weight 0.45: DR@0.3 0.888 / 0.894 / 0.891; 0.890 / 0.899 / 0.893
#                 with nms_containment 0.8), median 39-45 ms / p95 99-126 ms per
#                 image-model pair on the quieter VMs of 2026-12-18 (then with 2 elastic
#                 steps: 0.891 on all three)
#   (the README's "Where it stands" gives the defaults' time; with 5 walks instead of 6, on
#   an earlier build: 0.873; with 12 vote seeds and 40 particles, the defaults' 0.907 on
#   seed 1)
filter:
  particles: 50             # the paper's 100 halved: the walks start from verified placements
detection:
  vote_seeds: 0             # seeds from symmetric pairs only (the votes cost about 8 ms a pair)

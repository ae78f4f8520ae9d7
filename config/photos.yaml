# A preset for Canny on photographs of cluttered scenes (`--edges canny`, the node and
# `replay` on camera images): config/default.yaml with more smoothing before Canny, so that
# fine texture (foliage, a giraffe's spots, a mug's print) leaves fewer edges and segments.
# Every key not given here keeps its default. Use it with `detect --config config/photos.yaml`,
# `eval --edges canny --config ...`, `replay --config ...`, or on the node with the same
# keys (`-p edges.blur_sigma:=3.2`).
#
# Measured on the ETHZ development split with Canny on the photographs (eval --edges canny,
# seed 1, 2026-12-21, both runs side by side, one core each):
#   defaults (blur 1.4): mean DR@0.4 FPPI 0.730, AP 0.611, boundary P / R 0.775 / 0.716,
#                        median 322 ms per image-model pair on that (slow) VM
#   this preset:         mean DR@0.4 FPPI 0.762, AP 0.658, boundary P / R 0.769 / 0.664,
#                        median 142 ms per pair (seeds 2 and 3, earlier: 0.764, 0.767)
#   with the region contrast of the detections (detection.region_power, which eval uses
#   with the photographs' colours; later the same night, side by side again):
#     defaults 0.742, AP 0.653, 266 ms a pair; this preset 0.773, AP 0.695, 123 ms
# It is not the default because the synthetic scenes' small or faint objects lose edges to
# it: with blur 3.2 as the default, two tests of tests/engine_synth.rs fail (the bottle at
# half scale, and the bottles with 30% of the outline faded; checked 2026-12-21). ETHZ's own
# protocol (the given Berkeley edge maps) does not run Canny at all.
edges:
  blur_sigma: 3.2           # the default 1.4; 2.8 gave 0.747 and 4.0 0.695 on the same split

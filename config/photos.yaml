# A preset for Canny on photographs of cluttered scenes (`--edges canny`, the node and
# `replay` on camera images): config/default.yaml with a median filter before Canny's
# smoothing, so that texture finer than its 9x9 window (grass and foliage, a mug's print,
# wood grain) leaves no edges and no segments, while the steps between larger regions (an
# object and its ground) stay where they are; with the texture gone, a lower derived Canny
# threshold, so that the objects' weaker edges count; and on colour frames Canny on the
# colour channels, so that a boundary between two colours of one brightness is an edge too
# (mono8 frames are filtered as before). Every key not given here keeps its default. Use it
# with `detect --config config/photos.yaml`, `eval --edges canny --config ...`,
# `replay --config ...`, or on the node with the same keys (`-p edges.colour:=true
# -p edges.median_radius:=4 -p edges.canny_high_quantile:=0.7`).
#
# Measured on the ETHZ development split with Canny on the photographs (eval --edges canny;
# the detections weighed by the photographs' colours):
#   defaults:     mean DR@0.4 FPPI 0.744 / 0.744 / 0.744 on seeds 1 / 2 / 3, AP 0.651,
#                 boundary P / R 0.811 / 0.731 (2026-12-24, evening, --jobs 2)
#   this preset:  mean DR@0.4 FPPI 0.818 / 0.818 / 0.824 on seeds 1 / 2 / 3, DR@0.3 0.811 /
#                 0.811 / 0.818, AP 0.757 / 0.756 / 0.768, boundary P / R (seed 1) 0.820 /
#                 0.728 (2026-12-25, --jobs 2)
#   without the colours (`colour: false`): 0.822 / 0.818 / 0.818, DR@0.3 0.801 / 0.798 /
#                 0.798, AP 0.722 (seed 1), boundary P / R 0.805 / 0.702. The colours rank
#                 the detections better (AP +0.035) and group better contours, for 42% more
#                 time a pair: side by side on one core each, a median of 143.3 against
#                 100.9 ms (p95 546.1 against 375.0; front end 39.1 against 21.2 ms: the
#                 filters run on three channels, and the colours' edges give more segments),
#                 peak RSS 182 against 133 MB (2026-12-25).
#   the median alone (quantile 0.8, gray): 0.808 / 0.804 / 0.804, AP 0.716; radius 2, 3, 5, 6
#   rather than 4: 0.743, 0.770, 0.785, 0.738; radius 4 with the blur at 2.0 or 3.2 rather
#   than 1.4: 0.762 and 0.710. Quantile 0.6 / 0.9: 0.825 (AP 0.721, a third more time) /
#   0.737. The preset before, the blur alone at 3.2 (edges.blur_sigma), gave 0.784, AP 0.697,
#   boundary P / R 0.787 / 0.675.
# It is not the default because one of the synthetic scenes' tests fails with it
# (tests/engine_synth.rs, the bottles with 30% of their outline faded: 7 of 10 scenes
# grouped, 8 needed), and because it costs time: the median filter about 2.4 ms a 640x480
# gray frame (`cargo bench --bench segments -- canny`: 9.4 against 7.0 ms for Canny alone;
# since the branch-free suppression of 2026-12-25, about 9 against 4.6, Canny alone being
# quicker on the unfiltered frame's texture), Canny on the colours with it 26-29 ms. ETHZ's own protocol (the given Berkeley edge maps)
# does not run Canny at all.
edges:
  colour: true              # the default false (the gray image)
  median_radius: 4          # the default 0 (none)
  canny_high_quantile: 0.7  # the default 0.8: with the texture gone, the object's weaker edges count
